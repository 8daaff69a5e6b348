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
}

pub fn run(a: &DmArgs) -> Result<()> {
    let l = common::load(&a.scene)?;
    let scene = &l.scene;
    let t = Instant::now();
    let dm = DiscontinuityMesh::build(
        scene,
        DmOptions {
            parallel: !a.single_thread,
        },
    );
    let wall = t.elapsed();
    let s = &dm.stats;
    let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
    println!(
        "{}: {} receivers, {} faces",
        l.label,
        s.receivers,
        scene.faces().len()
    );
    println!(
        "  build {:.2} ms wall; phases (cpu ms): make SVs {:.2}, broad phase {:.2}, single DM {:.2}, merge {:.2}, mesh {:.2}, illuminate {:.2}",
        ms(wall),
        ms(s.times.make_svs),
        ms(s.times.add_to_tc),
        ms(s.times.single_dm),
        ms(s.times.merge_dms),
        ms(s.times.mesh),
        ms(s.times.illuminate)
    );
    println!(
        "  pairs examined {}, interacting {}; cells {}, vertices {}, triangles {}; comparisons/vertex {:.2}",
        s.pairs_examined,
        s.pairs_interacting,
        s.cells,
        s.dm_vertices,
        s.triangles,
        s.illum.comparisons as f64 / s.illum.vertices.max(1) as f64
    );
    let reference = ExactReference::new(scene);
    let points = sample_receivers(scene, a.points, 1);
    let acc = evaluate(&reference, &points, |p| {
        dm.irradiance_at(p.face.expect("receiver"), p.position)
    });
    println!(
        "  accuracy over {} points: rms_rel {:.4}%, max_rel {:.3}%, leaks {}, losses {}",
        acc.points,
        100.0 * acc.rms_rel,
        100.0 * acc.max_rel,
        acc.leaks,
        acc.losses
    );
    if std::env::var("DM_WORST").is_ok() {
        worst(scene, &dm, 12);
    }
    Ok(())
}

/// Debug: print the worst points.
pub fn worst(scene: &shadow_dm::Scene, dm: &DiscontinuityMesh, n: usize) {
    for f in 56..64u32 {
        let face = scene.face(shadow_dm::FaceId(f));
        println!(
            "face {f}: obj {:?} normal {:.3} verts {:.4?} receives {}",
            face.object, face.plane.normal, face.vertices, face.receives
        );
    }
    let reference = ExactReference::new(scene);
    let points = sample_receivers(scene, 20000, 1);
    let ex = reference.irradiance_many(&points);
    let mut v: Vec<(f64, usize)> = points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            (
                (dm.irradiance_at(p.face.unwrap(), p.position) - ex[i]).abs(),
                i,
            )
        })
        .filter(|&(_, i)| std::env::var("DM_WORST").as_deref() != Ok("leaks") || ex[i] == 0.0)
        .collect();
    v.sort_by(|a, b| b.0.total_cmp(&a.0));
    for &(d, i) in v.iter().take(n) {
        let p = &points[i];
        let r = dm.receiver(p.face.unwrap()).unwrap();
        let p2 = r.dm.frame.to_2d(p.position);
        let cell = r.dm.locate(p2);
        let obj = scene.object(scene.face(p.face.unwrap()).object);
        let with_list = reference.irradiance_with_occluders(
            p,
            r.dm.cells[cell.0 as usize].occluders.iter().map(|o| o.face),
        );
        let full = reference.irradiance_with_occluders(p, []);
        let blockers: Vec<u32> = (0..scene.faces().len() as u32)
            .filter(|&f| {
                reference.irradiance_with_occluders(p, [shadow_dm::FaceId(f)]) < full * (1.0 - 1e-9)
            })
            .collect();
        let tris = &r.mesh.cell_triangles[cell.0 as usize];
        let corners: Vec<_> = tris
            .iter()
            .map(|&t| r.mesh.corner_values[t as usize])
            .collect();
        println!(
            "    E with cell list {with_list:.4}; blockers {blockers:?}; corners {corners:.3?}"
        );
        for &t in tris.iter().take(1) {
            for (k, &v) in r.mesh.triangles[t as usize].iter().enumerate() {
                let vid = shadow_dm::mesh::dcel::VertexId(v);
                let x3 = r.dm.frame.to_3d(r.dm.dcel.position(vid));
                let cells: Vec<_> =
                    r.dm.dcel
                        .vertex_cells(vid)
                        .map(|c| {
                            (
                                c.0,
                                r.dm.cells[c.0 as usize]
                                    .occluders
                                    .iter()
                                    .map(|o| o.face.0)
                                    .collect::<Vec<_>>(),
                            )
                        })
                        .collect();
                let through: Vec<(u32, f64)> = (0..scene.faces().len() as u32)
                    .map(|f| (f, scene.face(shadow_dm::FaceId(f)).plane.distance(x3)))
                    .filter(|(_, d)| d.abs() < 1e-6)
                    .collect();
                let carriers: Vec<_> =
                    r.dm.dcel
                        .vertex_halves(vid)
                        .map(|h| {
                            let c = r.dm.carriers[r.dm.dcel.half(h).carrier as usize];
                            (c.kind, c.occluder.map(|f| f.0))
                        })
                        .collect();
                println!("        through {through:?}; carriers {carriers:?}");
                println!(
                    "      corner {k} value {:.4} at {x3:?}: E* {:.4}; cells {cells:?}",
                    r.mesh.corner_values[t as usize][k],
                    reference.irradiance_on(p.face.unwrap(), x3)
                );
            }
        }
        println!(
            "  diff {d:.4} at {:.3} on {}/{:?}: E* {:.4} dm {:.4}; cell {} {:?}",
            p.position,
            obj.name,
            p.face.unwrap(),
            ex[i],
            dm.irradiance_at(p.face.unwrap(), p.position),
            cell.0,
            r.dm.cells[cell.0 as usize]
        );
    }
}
