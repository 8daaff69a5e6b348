//! Helpers shared by the workspace integration tests.

use std::path::PathBuf;

use engine::scene_io::load_scene;
use shadow_dm::Scene;

/// The workspace root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// `assets/scenes/NAME.gltf`.
pub fn scene_path(name: &str) -> PathBuf {
    root()
        .join("assets")
        .join("scenes")
        .join(format!("{name}.gltf"))
}

/// Loads and validates `assets/scenes/NAME.gltf`.
pub fn load(name: &str) -> Scene {
    load_scene(&scene_path(name))
        .unwrap_or_else(|e| panic!("{e}"))
        .0
}

/// Says on the terminal that `test` is skipped and why, in one line (to stderr directly, so
/// that `cargo test` shows it). Under `CI=true` a skip fails the test: CI installs what every
/// test needs.
pub fn skip(test: &str, why: &str) {
    use std::io::Write as _;
    let _ = writeln!(std::io::stderr(), "SKIPPED {test}: {why}");
    assert!(
        std::env::var("CI").as_deref() != Ok("true"),
        "{test} was skipped under CI=true: {why}"
    );
}

/// `../shared/external/...` beside the checkout, if present.
pub fn external(rel: &str) -> Option<PathBuf> {
    let p = root().join("..").join("shared").join("external").join(rel);
    p.exists().then_some(p)
}

/// The mesh's guard ([`shadow_dm::check_mesh`]): every umbra cell dark inside, every vertex
/// value exact. Every accuracy run of these tests calls it.
///
/// # Panics
/// With the guard's error (the receiver, the cell, its class and its occluders).
pub fn guard(
    name: &str,
    dm: &shadow_dm::DiscontinuityMesh,
    reference: &shadow_dm::ExactReference<'_>,
) -> shadow_dm::GuardReport {
    match shadow_dm::check_mesh(dm, reference) {
        Ok(r) => r,
        Err(e) => panic!("{name}: {e}"),
    }
}
