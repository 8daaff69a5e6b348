//! What the subcommands share: a scene from a file or a built-in name, progress bars, output
//! checks, and the ECS and GPU defaults (a scene's default view, moving an object through the
//! shadow system, the offscreen format).

use std::path::Path;

use anyhow::{Context, Result, bail};
use engine::prelude::{DragStart, ShadowApp, ShadowFrame, Static, Transform};
use engine::scene_io::{LoadStats, load_scene};
use engine::view::Camera;
use glam::DVec3;
use shadow_dm::Scene;

/// A scene and where it came from.
pub struct Loaded {
    /// The scene.
    pub scene: Scene,
    /// What loading it found.
    pub stats: LoadStats,
    /// Where it came from ("built-in NAME" or the path).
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

/// The default view of a scene.
pub fn default_camera(scene: &shadow_dm::Scene) -> Camera {
    let (lo, hi) = scene.bounds();
    Camera::fit(lo.as_vec3(), hi.as_vec3())
}

/// Moves `name` by `by` through the ECS, in `steps` frames (dragged while it moves if `drag`).
pub fn move_object(
    app: &mut ShadowApp,
    name: &str,
    by: DVec3,
    steps: usize,
    drag: bool,
) -> Result<()> {
    let Some(e) = app.entity(name) else {
        bail!("no object named '{name}'");
    };
    if app.world.get::<Static>(e).is_some() {
        bail!("'{name}' is static and cannot move");
    }
    if drag {
        app.send(DragStart(e));
    }
    let start = *app
        .world
        .get::<Transform>(e)
        .expect("objects have a transform");
    for k in 1..=steps {
        let mut t = app
            .world
            .get_mut::<Transform>(e)
            .expect("objects have a transform");
        t.translation = start.translation + by * (k as f64 / steps as f64);
        app.frame();
        let rejected = &app.world.resource::<ShadowFrame>().rejected;
        if !rejected.is_empty() {
            bail!("{}", rejected.join("; "));
        }
    }
    Ok(())
}

/// The format offscreen pictures are drawn in.
pub fn wgpu_format() -> engine::render::TextureFormat {
    engine::render::TextureFormat::Rgba8UnormSrgb
}
