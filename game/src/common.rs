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
    let (scene, stats) = load_scene(path).map_err(|e| match &e {
        engine::scene_io::LoadError::Scene {
            error: shadow_dm::SceneError::NoLight,
            ..
        } => anyhow::anyhow!("{e}; add one with `game add-light --scene {arg} --out lit.glb`"),
        _ => e.into(),
    })?;
    warn_if_unlit(&scene, arg);
    Ok(Loaded {
        scene,
        stats,
        label: arg.to_string(),
    })
}

/// Warns, in one line on stderr, when the lights face away from every face (a light emits
/// from its front, counter-clockwise, side): the scene loads, but everything is black.
pub fn warn_if_unlit(scene: &Scene, label: &str) {
    let eps = scene.tolerances().dm_eps_rel * scene.size();
    let lit = scene.lights().iter().any(|light| {
        scene.receivers().any(|f| {
            let face = &scene.face(f).vertices;
            face.iter().any(|v| light.plane.distance(*v) > eps)
        })
    });
    if !lit {
        let n = scene.light().plane.normal;
        let which = if scene.lights().len() == 1 {
            "the light faces"
        } else {
            "every light faces"
        };
        eprintln!(
            "warning: {label}: {which} away from every face (the first emits towards \
             ({:.2}, {:.2}, {:.2}), from its counter-clockwise side); nothing will be lit",
            n.x, n.y, n.z
        );
    }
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
        let sw = app.world.resource::<engine::prelude::ShadowWorld>();
        let names = sw.scene.objects().iter().map(|o| o.name.as_str());
        bail!("{}", engine::names::no_object_named(name, names));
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

/// A device for the shadow-map method, or none: without an adapter, or on one that cannot
/// render the maps, one line on stderr says why they are left out of the comparison.
pub fn shadow_map_gpu() -> Option<engine::render::Gpu> {
    let gpu = match engine::render::Gpu::headless() {
        Ok(g) => g,
        Err(e) => {
            eprintln!("shadow maps skipped: {e}");
            return None;
        }
    };
    match gpu.check_renderable(engine::render::TextureFormat::R32Float) {
        Ok(()) => {
            eprintln!("shadow maps on {}", gpu.describe());
            Some(gpu)
        }
        Err(e) => {
            eprintln!("shadow maps skipped: {e}");
            None
        }
    }
}

/// `--check`: the mesh's guard ([`shadow_dm::check_mesh`]); prints what it checked, or
/// fails with its violation (before anything is written).
pub fn check_mesh(
    dm: &shadow_dm::DiscontinuityMesh,
    reference: &shadow_dm::ExactReference<'_>,
) -> Result<()> {
    let t = std::time::Instant::now();
    let r = shadow_dm::check_mesh(dm, reference)?;
    println!(
        "  guard: {} dark cells dark at {} points, {} vertex values exact (worst {:.2e} of the \
         brightest E*, dark {:.2e}; {} left out at contacts) in {:.0} ms",
        r.dark_cells,
        r.dark_points,
        r.values,
        r.worst_value_rel,
        r.worst_dark_rel,
        r.values_left_out,
        t.elapsed().as_secs_f64() * 1e3
    );
    Ok(())
}

/// Refuses a `--points` of 0 (an accuracy over no points says nothing).
pub fn check_points(points: usize) -> Result<()> {
    if points == 0 {
        bail!("--points 0: accuracy needs at least one point");
    }
    Ok(())
}

/// Refuses a picture size of 0 or more than 8192 on a side, naming the option.
pub fn check_size(width: u32, height: u32) -> Result<()> {
    for (name, v) in [("--width", width), ("--height", height)] {
        if v == 0 || v > 8192 {
            bail!("{name} {v}: a picture side must be 1..=8192 pixels");
        }
    }
    Ok(())
}

/// Makes `path`'s folder if need be and checks that it can take the file: called once
/// everything that can be refused has been checked, so that a refused run writes nothing.
pub fn prepare_output(path: &Path) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("{}: cannot create", dir.display()))?;
    }
    check_writable(path)
}

/// The unique name of the object `name` means in `scene`: its own name, or the node's name
/// where only one object has it (see [`engine::names::resolve`]); else an error listing the
/// namesakes or naming the near ones.
pub fn canonical(scene: &Scene, name: &str) -> Result<String> {
    let names: Vec<&str> = scene
        .objects()
        .iter()
        .filter(|o| !o.removed)
        .map(|o| o.name.as_str())
        .collect();
    engine::names::resolve(name, &names)
        .map(str::to_string)
        .map_err(|e| anyhow::anyhow!("{e}"))
}

/// `--move`/`--drag` pairs with each name made [`canonical`].
pub fn canonical_moves(scene: &Scene, moves: &[(String, DVec3)]) -> Result<Vec<(String, DVec3)>> {
    moves
        .iter()
        .map(|(n, d)| Ok((canonical(scene, n)?, *d)))
        .collect()
}

/// The object `name` means in `scene` (see [`canonical`]).
pub fn object_named(scene: &Scene, name: &str) -> Result<shadow_dm::ObjectId> {
    let name = canonical(scene, name)?;
    Ok(scene.object_by_name(&name).expect("resolved"))
}

/// This process's resident memory now and at its peak, and the machine's available memory,
/// in MiB (Linux's `/proc`; `None` where it cannot be read).
#[derive(Clone, Copy, Debug, Default)]
pub struct Memory {
    /// Resident now (`VmRSS`).
    pub resident: Option<f64>,
    /// Resident at the peak (`VmHWM`).
    pub peak: Option<f64>,
    /// Available to new allocations (`MemAvailable`).
    pub available: Option<f64>,
}

/// Reads [`Memory`].
pub fn memory() -> Memory {
    let field = |text: &str, key: &str| -> Option<f64> {
        let line = text.lines().find(|l| l.starts_with(key))?;
        let kib: f64 = line[key.len()..]
            .trim()
            .trim_end_matches("kB")
            .trim()
            .parse()
            .ok()?;
        Some(kib / 1024.0)
    };
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let meminfo = std::fs::read_to_string("/proc/meminfo").unwrap_or_default();
    Memory {
        resident: field(&status, "VmRSS:"),
        peak: field(&status, "VmHWM:"),
        available: field(&meminfo, "MemAvailable:"),
    }
}

/// Builds the discontinuity mesh watched from another thread: a progress bar once the build
/// has taken a second, and the build stopped, with a one-line error naming how far it got, when
/// this process's memory passes `max_mib` (by default 80 % of what was available at the start
/// plus what it held then), instead of the machine running out.
pub fn build_watched(
    scene: &shadow_dm::Scene,
    opts: shadow_dm::DmOptions,
    max_mib: Option<f64>,
    label: &str,
) -> Result<shadow_dm::DiscontinuityMesh> {
    use std::time::{Duration, Instant};
    let m = memory();
    let limit = max_mib.or_else(|| Some(0.8 * m.available? + m.resident.unwrap_or(0.0)));
    if let (Some(limit), Some(now)) = (limit, m.resident)
        && now > limit
    {
        bail!(
            "{label}: already {now:.0} MiB resident, over the {limit:.0} MiB allowed (--max-memory)"
        );
    }
    let watch = shadow_dm::BuildProgress::default();
    let start = Instant::now();
    let over = std::thread::scope(|s| {
        let watcher = s.spawn(|| {
            let mut bar: Option<indicatif::ProgressBar> = None;
            while !watch.is_finished() {
                let (done, total) = watch.steps();
                if let (Some(limit), Some(now)) = (limit, memory().resident)
                    && now > limit
                {
                    watch.cancel();
                    if let Some(b) = &bar {
                        b.abandon();
                    }
                    return Some((now, limit, done, total));
                }
                if bar.is_none() && start.elapsed() > Duration::from_secs(1) {
                    bar = Some(progress(total as u64, "meshing and refining receivers"));
                }
                if let Some(b) = &bar {
                    b.set_length(total as u64);
                    b.set_position(done as u64);
                }
                // Woken at once when the build finishes (its time is not the watcher's).
                std::thread::park_timeout(Duration::from_millis(50));
            }
            if let Some(b) = bar {
                b.finish_and_clear();
            }
            None
        });
        let dm = shadow_dm::DiscontinuityMesh::build_observed(scene, opts, &watch);
        watcher.thread().unpark();
        (dm, watcher.join().expect("the watcher does not panic"))
    });
    match over {
        (Some(dm), _) => Ok(dm),
        (None, Some((now, limit, done, total))) => bail!(
            "{label}: too big to mesh here: {now:.0} MiB resident after {done} of {total} \
             receiver steps, over the {limit:.0} MiB allowed (--max-memory); the build was \
             stopped"
        ),
        (None, None) => bail!("{label}: the build was cancelled"),
    }
}

/// `--evaluation`: how the mesh computes its exact values.
#[derive(clap::ValueEnum, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum EvaluationArg {
    /// The general path, as the exact reference computes E* (to compare and time).
    General,
    /// The evaluation kernel (the default): the same values to rounding, cheaper.
    #[default]
    Kernel,
}

impl From<EvaluationArg> for shadow_dm::Evaluation {
    fn from(e: EvaluationArg) -> Self {
        match e {
            EvaluationArg::Kernel => shadow_dm::Evaluation::Kernel,
            EvaluationArg::General => shadow_dm::Evaluation::General,
        }
    }
}
