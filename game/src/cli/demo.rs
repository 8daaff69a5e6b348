//! The main job without a display: a replay on a built-in scene (by default a drag of cube3
//! across `15cubes` and its release), then the mesh it ends with scored against the exact
//! reference, pictures of both, a Monte Carlo cross-check of the reference, and a JSON report.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use engine::replay::{FrameRecord, Percentiles, Replay, ReplayRun};
use rand::SeedableRng;
use serde::Serialize;
use shadow_dm::{DmOptions, ExactReference, evaluate, irradiance_mc, sample_receivers};

use crate::common;
use crate::raycast::{self, PictureStats};

/// Arguments of `game demo`.
#[derive(clap::Args, Clone, Debug)]
pub struct DemoArgs {
    /// A built-in scene name or a glTF/GLB file.
    #[arg(long, default_value = "15cubes")]
    pub scene: String,
    /// Output folder for demo.png and demo.json.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Picture width.
    #[arg(long, default_value_t = 640)]
    pub width: u32,
    /// Picture height.
    #[arg(long, default_value_t = 400)]
    pub height: u32,
    /// Random receiver points checked against Monte Carlo.
    #[arg(long, default_value_t = 64)]
    pub mc_points: usize,
    /// A replay script to run first (its scene replaces --scene); by default, on `15cubes`,
    /// the built-in drag of cube3 (assets/replays/drag_15cubes_cube3.ron).
    #[arg(long)]
    pub replay: Option<PathBuf>,
    /// Run no replay: score the scene as loaded.
    #[arg(long, conflicts_with = "replay")]
    pub no_replay: bool,
}

/// The replay the main job runs on `15cubes`.
const BUILT_IN_REPLAY: &str = include_str!("../../../assets/replays/drag_15cubes_cube3.ron");

impl Default for DemoArgs {
    /// The arguments of a bare `game demo`: the clap defaults above, read from clap.
    fn default() -> Self {
        #[derive(clap::Parser)]
        struct Bare {
            #[command(flatten)]
            args: DemoArgs,
        }
        <Bare as clap::Parser>::parse_from(["demo"]).args
    }
}

#[derive(Serialize)]
struct McReport {
    points: usize,
    rays_per_point: usize,
    within_3_sigma: usize,
    max_abs_z: f64,
}

#[derive(Serialize)]
struct DmReport {
    /// A build from scratch of the scene as it ends (the counts and the accuracy are of the
    /// mesh the replay ended with, or of that build without a replay; so is `pairs_examined`,
    /// which only a build counts).
    build_ms: f64,
    receivers: usize,
    cells: usize,
    dm_vertices: usize,
    refinement_vertices: usize,
    triangles: usize,
    pairs_examined: usize,
    pairs_interacting: usize,
    #[serde(flatten)]
    accuracy: shadow_dm::AccuracyReport,
}

#[derive(Serialize)]
struct ReplayReport {
    replay: String,
    frames: u32,
    frame_ms: Percentiles,
    update_frame_ms: Percentiles,
    vertices_relit: Percentiles,
    final_mesh_hash: String,
}

#[derive(Serialize)]
struct Report {
    scene: String,
    replay: Option<ReplayReport>,
    objects: usize,
    faces: usize,
    receivers: usize,
    discontinuity_mesh: DmReport,
    picture: PictureStats,
    monte_carlo_check: McReport,
}

/// Runs `game demo`.
pub fn run(a: &DemoArgs) -> Result<()> {
    // Everything that can be refused is checked before anything is written.
    common::check_size(a.width, a.height)?;
    let png = a.out.join("demo.png");
    let json = a.out.join("demo.json");
    let replay = if a.no_replay {
        None
    } else if let Some(f) = &a.replay {
        Some((Replay::load(f)?, f.to_string_lossy().into_owned()))
    } else if a.scene == "15cubes" {
        let origin = "assets/replays/drag_15cubes_cube3.ron";
        Some((
            Replay::parse(BUILT_IN_REPLAY, Path::new(origin))?,
            origin.to_string(),
        ))
    } else {
        None
    };
    let scene_name = match (&replay, &a.replay) {
        (Some((r, _)), Some(file)) => r.scene_arg(file),
        (Some((r, _)), None) => r.scene.clone(),
        (None, _) => a.scene.clone(),
    };
    let l = common::load(&scene_name)?;
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("{}: cannot create", a.out.display()))?;
    common::check_writable(&png)?;
    println!(
        "{}: {} objects, {} faces ({} receive light); no display here: headless run",
        l.label,
        l.scene.objects().len(),
        l.scene.faces().len(),
        l.scene.receivers().count()
    );
    // The replay, through the shadow system; the mesh it ends with is what is scored.
    let (replay_report, run) = match replay {
        Some((r, origin)) => {
            let mut run = ReplayRun::new(&r, l.scene.clone())?;
            let pb = common::progress(r.frames as u64, "replay");
            let mut records = Vec::with_capacity(r.frames as usize);
            while !run.done() {
                let rec = run.step();
                for why in &rec.rejected {
                    pb.suspend(|| eprintln!("frame {}: refused: {why}", rec.frame));
                }
                records.push(rec);
                pb.inc(1);
            }
            pb.finish_and_clear();
            let all: Vec<f64> = records.iter().map(|x| x.ms).collect();
            let upd: Vec<&FrameRecord> = records.iter().filter(|x| x.updates > 0).collect();
            let rep = ReplayReport {
                replay: origin,
                frames: r.frames,
                frame_ms: Percentiles::of(&all),
                update_frame_ms: Percentiles::of(&upd.iter().map(|x| x.ms).collect::<Vec<_>>()),
                vertices_relit: Percentiles::of(
                    &upd.iter()
                        .map(|x| x.vertices_relit as f64)
                        .collect::<Vec<_>>(),
                ),
                final_mesh_hash: format!("{:016x}", run.world().dm.content_hash()),
            };
            println!(
                "replay {}: {} frames, frame_ms p50 {:.2} p99 {:.2} max {:.2}; final mesh hash {}",
                rep.replay,
                rep.frames,
                rep.frame_ms.p50,
                rep.frame_ms.p99,
                rep.frame_ms.max,
                rep.final_mesh_hash
            );
            (Some(rep), Some(run))
        }
        None => (None, None),
    };
    let scene = run.as_ref().map_or(&l.scene, |r| &r.world().scene);
    let reference = ExactReference::new(scene);
    // A build from scratch of the scene as it ends, for its time; the replayed mesh (or this
    // one, without a replay) is scored against the exact reference.
    let t = std::time::Instant::now();
    let built = common::build_watched(scene, DmOptions::default(), None, &l.label)?;
    let build_ms = t.elapsed().as_secs_f64() * 1e3;
    let dm = run.as_ref().map_or(&built, |r| &r.world().dm);
    let points = sample_receivers(scene, 20_000, 1);
    let acc = evaluate(&reference, &points, |p| {
        dm.irradiance_at(p.face.expect("receiver"), p.position)
    });
    let st = dm.counts();
    println!(
        "discontinuity mesh{}: {} cells, {} DM + {} refinement vertices (a build from scratch: {:.1} ms on {} threads); vs E* over {} points: rms_rel {:.3}%, max_rel {:.2}%, {} leaks, {} losses",
        if run.is_some() {
            " after the replay"
        } else {
            ""
        },
        st.cells,
        st.dm_vertices,
        st.refinement_vertices,
        build_ms,
        rayon::current_num_threads(),
        acc.points,
        100.0 * acc.rms_rel,
        100.0 * acc.max_rel,
        acc.leaks,
        acc.losses
    );
    let dm_report = DmReport {
        build_ms,
        receivers: st.receivers,
        cells: st.cells,
        dm_vertices: st.dm_vertices,
        refinement_vertices: st.refinement_vertices,
        triangles: st.triangles,
        pairs_examined: built.build_stats().pairs_examined,
        pairs_interacting: st.pairs_interacting,
        accuracy: acc,
    };
    // Pictures: as the mesh shows it, and as the exact reference has it.
    let cam = raycast::auto_camera(scene, &reference);
    let (img, _) = raycast::render_with(scene, &reference, &cam, a.width, a.height, |f, p| {
        dm.irradiance_at(f, p)
    });
    img.save_png(&png)
        .with_context(|| format!("{}: cannot write", png.display()))?;
    let exact_png = a.out.join("demo_exact.png");
    let (img, stats) = raycast::render(scene, &reference, &cam, a.width, a.height);
    img.save_png(&exact_png)
        .with_context(|| format!("{}: cannot write", exact_png.display()))?;
    println!(
        "pictures: {} (the mesh) and {} (the exact reference: {} points in {:.2} s)",
        png.display(),
        exact_png.display(),
        stats.exact_points,
        stats.seconds
    );

    let points = sample_receivers(scene, a.mc_points, 7);
    let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
    let strata = 32;
    let mut within = 0;
    let mut max_z: f64 = 0.0;
    for p in &points {
        let e = reference.irradiance_on(p.face.expect("receiver point"), p.position);
        let mc = irradiance_mc(
            scene,
            reference.bvh(),
            p.position,
            p.normal,
            p.face,
            strata,
            &mut rng,
        );
        let diff = (e - mc.mean).abs();
        let z = if mc.std_error > 0.0 {
            diff / mc.std_error
        } else if diff <= 1e-12 * e.max(1e-300) {
            0.0
        } else {
            f64::INFINITY
        };
        if z <= 3.0 {
            within += 1;
        }
        max_z = max_z.max(z);
    }
    println!(
        "monte carlo check: {within}/{} points within 3 standard errors of E* ({} rays each, max |z| {:.2})",
        points.len(),
        strata * strata,
        max_z
    );
    let report = Report {
        scene: l.label.clone(),
        replay: replay_report,
        objects: scene.objects().len(),
        faces: scene.faces().len(),
        receivers: scene.receivers().count(),
        discontinuity_mesh: dm_report,
        picture: stats,
        monte_carlo_check: McReport {
            points: points.len(),
            rays_per_point: strata * strata,
            within_3_sigma: within,
            max_abs_z: max_z,
        },
    };
    let text = serde_json::to_string_pretty(&report)? + "\n";
    engine::scene_io::write_atomically(&json, text.as_bytes())
        .with_context(|| format!("{}: cannot write", json.display()))?;
    println!("report: {}", json.display());
    Ok(())
}
