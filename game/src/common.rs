//! Shared helpers: picking a scene (a file or a built-in name), progress bars.

use std::path::Path;

use anyhow::{Context, Result};
use engine::scene_io::{LoadStats, load_scene};
use shadow_dm::Scene;

/// A scene and where it came from.
pub struct Loaded {
    pub scene: Scene,
    pub stats: LoadStats,
    pub label: String,
}

/// `arg` is a glTF/GLB path, or the name of a built-in scene when no such file exists.
pub fn load(arg: &str) -> Result<Loaded> {
    let path = Path::new(arg);
    if !path.exists()
        && let Some(loaded) = engine::scenes::load_builtin(arg)
    {
        let loaded = loaded?;
        let scene =
            Scene::try_new(&loaded.desc).with_context(|| format!("built-in scene {arg}"))?;
        return Ok(Loaded {
            scene,
            stats: loaded.stats,
            label: format!("built-in {arg}"),
        });
    }
    let (scene, stats) = load_scene(path)?;
    Ok(Loaded {
        scene,
        stats,
        label: arg.to_string(),
    })
}

/// A progress bar on stderr (hidden when stderr is not a terminal).
pub fn progress(len: u64, what: &str) -> indicatif::ProgressBar {
    let pb = indicatif::ProgressBar::new(len);
    pb.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} ({eta})")
            .expect("valid template")
            .progress_chars("=> "),
    );
    pb.set_message(what.to_string());
    pb
}

/// Checks that `path`'s folder exists and can take a new file, before any long computation.
pub fn check_writable(path: &Path) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let probe = dir.join(format!(".write-probe-{}", std::process::id()));
    std::fs::write(&probe, b"")
        .with_context(|| format!("{}: cannot write there", path.display()))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}
