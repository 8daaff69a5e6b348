//! What the GPU tests share.

use std::io::Write as _;

use engine::render::{Gpu, RenderError, TextureFormat};

/// Says on the terminal that `test` is skipped and why, in one line. Written to stderr
/// directly, so that `cargo test` shows it (the test harness captures only what the print
/// macros write). Under `CI=true` a skip fails the test: CI installs what every test needs.
pub fn skip(test: &str, why: &str) {
    let _ = writeln!(std::io::stderr(), "SKIPPED {test}: {why}");
    assert!(
        std::env::var("CI").as_deref() != Ok("true"),
        "{test} was skipped under CI=true: {why}"
    );
}

/// A device (the software adapter where there is no GPU), or none, the test skipped, only
/// where there is no adapter at all.
pub fn gpu(test: &str) -> Option<Gpu> {
    match Gpu::headless() {
        Ok(g) => Some(g),
        Err(RenderError::NoAdapter(why)) => {
            skip(
                test,
                &format!("no graphics adapter at all, not even a software one ({why})"),
            );
            None
        }
        Err(e) => panic!("{e}"),
    }
}

/// A device that renders shadow maps (into `R32Float`), or none, the test skipped.
#[allow(dead_code)]
pub fn shadow_map_gpu(test: &str) -> Option<Gpu> {
    let g = gpu(test)?;
    match g.check_renderable(TextureFormat::R32Float) {
        Ok(()) => Some(g),
        Err(e) => {
            skip(test, &e.to_string());
            None
        }
    }
}

/// The adapter the golden images were made on (Mesa's llvmpipe through Vulkan), or none, the
/// test skipped: other rasterisers (a GPU, Mesa's GL driver) round edges and blending
/// differently, and the goldens hold only for the adapter they were made on.
#[allow(dead_code)]
pub fn golden_gpu(test: &str) -> Option<Gpu> {
    let g = gpu(test)?;
    if g.is_llvmpipe_vulkan() {
        Some(g)
    } else {
        skip(
            test,
            &format!(
                "the golden images are llvmpipe's through Vulkan, this adapter is {} \
                 (apt-get install mesa-vulkan-drivers)",
                g.describe()
            ),
        );
        None
    }
}
