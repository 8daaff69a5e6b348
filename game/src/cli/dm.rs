//! `game dm`: builds the discontinuity mesh of a scene and scores it against the exact reference.

use std::time::Instant;

use anyhow::Result;
use shadow_dm::{DiscontinuityMesh, DmOptions, ExactReference, evaluate, sample_receivers};

use crate::common;

/// Arguments of `game dm`.
#[derive(clap::Args, Clone, Debug)]
pub struct DmArgs {
    /// A glTF/GLB file, or the name of a built-in scene.
    #[arg(long, default_value = "15cubes")]
    pub scene: String,
    /// Evaluation points (area-uniform over the receivers, fixed seed).
    #[arg(long, default_value_t = 20_000)]
    pub points: usize,
    /// Build on one thread.
    #[arg(long)]
    pub single_thread: bool,
    /// No refinement: the discontinuity mesh alone.
    #[arg(long)]
    pub no_refine: bool,
    /// Refinement tolerance, relative to the brightest vertex.
    #[arg(long)]
    pub tolerance: Option<f64>,
    /// Refinement: shortest edge to split, relative to the receiver's size.
    #[arg(long)]
    pub min_edge: Option<f64>,
    /// Also print the N points where the mesh is furthest from the exact reference.
    #[arg(long, default_value_t = 0)]
    pub worst: usize,
    /// Stop the build (with an error) when this process holds more memory, in MiB (default:
    /// 80 % of what the machine has available at the start).
    #[arg(long)]
    pub max_memory: Option<f64>,
    /// How each receiver's shadows become its cells: `arrangement` (the discontinuity segments
    /// triangulated) or `tree` (the paper's DM-tree, cells cut by whole lines).
    #[arg(long, value_enum, default_value_t = StructureArg::Arrangement)]
    pub structure: StructureArg,
    /// Check the mesh against the exact reference before scoring it: every umbra cell dark
    /// inside, every vertex value exact; a violation ends the run with an error naming the
    /// receiver, the cell, its class and its occluders.
    #[arg(long)]
    pub check: bool,
    /// How vertex values and refinement probes are computed: `kernel` (the evaluation
    /// kernel, the default) or `general` (the exact reference's path), to compare and time.
    #[arg(long, value_enum, default_value_t = common::EvaluationArg::Kernel)]
    pub evaluation: common::EvaluationArg,
}

/// `--structure`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum StructureArg {
    /// The arrangement of the true discontinuity segments, triangulated.
    Arrangement,
    /// The paper's DM-tree.
    Tree,
}

impl From<StructureArg> for shadow_dm::Structure {
    fn from(s: StructureArg) -> Self {
        match s {
            StructureArg::Arrangement => shadow_dm::Structure::Arrangement,
            StructureArg::Tree => shadow_dm::Structure::Tree,
        }
    }
}

/// Runs `game dm`.
pub fn run(a: &DmArgs) -> Result<()> {
    common::check_points(a.points)?;
    let l = common::load(&a.scene)?;
    let scene = &l.scene;
    let t = Instant::now();
    let mut opts = DmOptions {
        parallel: !a.single_thread,
        structure: a.structure.into(),
        evaluation: a.evaluation.into(),
        ..Default::default()
    };
    if let (Some(t), Some(r)) = (a.tolerance, opts.refine.as_mut()) {
        r.tolerance_rel = t;
    }
    if let (Some(m), Some(r)) = (a.min_edge, opts.refine.as_mut()) {
        r.min_edge_rel = m;
    }
    if a.no_refine {
        opts.refine = None;
    }
    if let Some(m) = a.max_memory
        && !(m.is_finite() && m > 0.0)
    {
        anyhow::bail!("--max-memory must be a positive number of MiB, got {m}");
    }
    shadow_dm::EvaluationCounts::take();
    let dm = common::build_watched(scene, opts, a.max_memory, &l.label)?;
    let counts = shadow_dm::EvaluationCounts::take();
    let wall = t.elapsed();
    let s = dm.build_stats();
    let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
    let lights = scene.lights().len();
    println!(
        "{}: {} receivers, {} faces{}",
        l.label,
        s.receivers,
        scene.faces().len(),
        if lights > 1 {
            format!(
                ", {lights} lights (a mesh each, overlaid: {:.2} ms wall)",
                ms(s.times.overlay)
            )
        } else {
            String::new()
        }
    );
    println!(
        "  build {:.2} ms wall; phases (cpu ms): ordering BSP {:.2}, make SVs {:.2}, add to tiling cube {:.2}, single DM {:.2}, merge {:.2}, mesh {:.2}, illuminate {:.2}, refine {:.2}",
        ms(wall),
        ms(s.times.order),
        ms(s.times.make_svs),
        ms(s.times.add_to_tc),
        ms(s.times.single_dm),
        ms(s.times.merge_dms),
        ms(s.times.mesh),
        ms(s.times.illuminate),
        ms(s.times.refine)
    );
    println!(
        "  pairs examined {}, interacting {}; cells {}, DM vertices {}, refinement vertices {} ({} probes), triangles {}; comparisons/vertex {:.2}",
        s.pairs_examined,
        s.pairs_interacting,
        s.cells,
        s.dm_vertices,
        s.refinement_vertices,
        s.refinement_probes,
        s.triangles,
        s.illum.comparisons as f64 / s.illum.vertices.max(1) as f64
    );
    println!(
        "  exact values ({}): {} vertices valued from their cells' lists ({} lit, {} dark), {} refinement probes",
        match a.evaluation {
            common::EvaluationArg::Kernel => "the evaluation kernel",
            common::EvaluationArg::General => "the general path",
        },
        s.illum.vertices - s.illum.lit - s.illum.dark,
        s.illum.lit,
        s.illum.dark,
        s.refinement_probes
    );
    for line in counts.to_string().lines() {
        println!("  {line}");
    }
    let order = if s.order_fragments == 0 {
        "no ordering BSP (pairs: penumbra volumes that meet)".to_string()
    } else {
        format!(
            "ordering BSP: {} fragments, {} in priority cycles, {} in crowded cells",
            s.order_fragments, s.order_cycles, s.order_unordered
        )
    };
    println!(
        "  {order}; tiling cube {}x{} per side: {} sides visited, {} cells covered, {} candidate pairs",
        s.tiling.resolution,
        s.tiling.resolution,
        s.tiling.sides_visited,
        s.tiling.cells_covered,
        s.tiling.pairs
    );
    if let Some(peak) = common::memory().peak {
        println!("  memory: peak {peak:.0} MiB resident (loading and building)");
    }
    let reference = ExactReference::new(scene);
    if a.check {
        common::check_mesh(&dm, &reference)?;
    }
    let points = sample_receivers(scene, a.points, 1);
    let acc = evaluate(&reference, &points, |p| {
        dm.irradiance_at(p.face.expect("receiver"), p.position)
    });
    println!("  accuracy over {} points: {acc}", acc.points);
    if a.worst > 0 {
        println!("  worst points:");
        let exact = reference.irradiance_many(&points);
        worst(scene, &dm, &points, &exact, a.worst);
    }
    Ok(())
}

/// Prints the `n` points where the mesh is furthest from `E*`.
fn worst(
    scene: &shadow_dm::Scene,
    dm: &DiscontinuityMesh,
    points: &[shadow_dm::SamplePoint],
    exact: &[f64],
    n: usize,
) {
    let mut v: Vec<(f64, usize)> = points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            (
                (dm.irradiance_at(p.face.expect("receiver"), p.position) - exact[i]).abs(),
                i,
            )
        })
        .collect();
    v.sort_by(|a, b| b.0.total_cmp(&a.0));
    for &(d, i) in v.iter().take(n) {
        let p = &points[i];
        let f = p.face.expect("receiver");
        let obj = scene.object(scene.face(f).object);
        println!(
            "    |E - E*| = {d:.5} at {:.4} on {} (face {}): E* {:.5}, mesh {:.5}",
            p.position,
            obj.name,
            f.0 - obj.first_face,
            exact[i],
            dm.irradiance_at(f, p.position)
        );
    }
}
