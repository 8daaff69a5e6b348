//! The main job without a display: the discontinuity mesh of a built-in scene scored against
//! the exact reference, pictures of both, a Monte Carlo cross-check of the reference, and a JSON
//! report.

use std::path::PathBuf;

use anyhow::{Context, Result};
use rand::SeedableRng;
use serde::Serialize;
use shadow_dm::{
    DiscontinuityMesh, DmOptions, ExactReference, evaluate, irradiance_mc, sample_receivers,
};

use crate::common;
use crate::picture::{self, PictureStats};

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
}

impl Default for DemoArgs {
    fn default() -> Self {
        DemoArgs {
            scene: "15cubes".into(),
            out: "out".into(),
            width: 640,
            height: 400,
            mc_points: 64,
        }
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
    build_ms: f64,
    receivers: usize,
    cells: usize,
    dm_vertices: usize,
    refinement_vertices: usize,
    triangles: usize,
    pairs_examined: usize,
    pairs_interacting: usize,
    accuracy_points: usize,
    rms_rel: f64,
    max_rel: f64,
    leaks: usize,
    losses: usize,
}

#[derive(Serialize)]
struct Report {
    scene: String,
    objects: usize,
    faces: usize,
    receivers: usize,
    discontinuity_mesh: DmReport,
    picture: PictureStats,
    monte_carlo_check: McReport,
}

pub fn run(a: &DemoArgs) -> Result<()> {
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("{}: cannot create", a.out.display()))?;
    let png = a.out.join("demo.png");
    let json = a.out.join("demo.json");
    common::check_writable(&png)?;
    let l = common::load(&a.scene)?;
    let scene = &l.scene;
    println!(
        "{}: {} objects, {} faces ({} receive light); no display here: headless run",
        l.label,
        scene.objects().len(),
        scene.faces().len(),
        scene.receivers().count()
    );
    let reference = ExactReference::new(scene);
    // The discontinuity mesh, scored against the exact reference.
    let t = std::time::Instant::now();
    let dm = DiscontinuityMesh::build(scene, DmOptions::default());
    let build_ms = t.elapsed().as_secs_f64() * 1e3;
    let points = sample_receivers(scene, 20_000, 1);
    let acc = evaluate(&reference, &points, |p| {
        dm.irradiance_at(p.face.expect("receiver"), p.position)
    });
    let st = &dm.stats;
    println!(
        "discontinuity mesh: {:.1} ms on {} threads, {} cells, {} DM + {} refinement vertices; vs E* over {} points: rms_rel {:.3}%, max_rel {:.2}%, {} leaks, {} losses",
        build_ms,
        rayon::current_num_threads(),
        st.cells,
        st.dm_vertices,
        st.refinement_vertices,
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
        pairs_examined: st.pairs_examined,
        pairs_interacting: st.pairs_interacting,
        accuracy_points: acc.points,
        rms_rel: acc.rms_rel,
        max_rel: acc.max_rel,
        leaks: acc.leaks,
        losses: acc.losses,
    };
    // Pictures: as the mesh shows it, and as the exact reference has it.
    let cam = picture::auto_camera(scene, &reference);
    let (rgb, _) = picture::render_with(scene, &reference, &cam, a.width, a.height, |f, p| {
        dm.irradiance_at(f, p)
    });
    picture::write_png(&png, a.width, a.height, &rgb)?;
    let exact_png = a.out.join("demo_exact.png");
    let (rgb, stats) = picture::render(scene, &reference, &cam, a.width, a.height);
    picture::write_png(&exact_png, a.width, a.height, &rgb)?;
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
