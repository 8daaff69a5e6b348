//! Property tests (fixed seed) of the discontinuity mesh over random scenes of boxes and cards:
//! the subdivision stays valid after every merge (strict checks), every DM vertex's value is
//! `E*` there (relative 1e-9; contact vertices carry one-sided limits and are counted apart),
//! the cells tile each receiver, and the irradiance shown is finite and within
//! `[0, unoccluded]`; on an edge between two bright cells (off any contact) each cell's list
//! gives `E*`, which is why refinement probes such a midpoint once for both.

mod common;

use common::{config, scene_strategy};
use proptest::prelude::*;
use shadow_dm::VertexId;
use shadow_dm::{
    CellId, DiscontinuityMesh, DmOptions, ExactReference, SamplePoint, Scene, sample_receivers,
};

proptest! {
    #![proptest_config(config(24, 0xd1c0))]

    #[test]
    fn vertex_values_are_exact_and_irradiance_is_bounded(desc in scene_strategy(6, 3.0, false, 0.0)) {
        let scene = Scene::try_new(&desc).unwrap();
        let reference = ExactReference::new(&scene);
        let dm = DiscontinuityMesh::build(&scene, DmOptions::unrefined());
        let (mut exact_vertices, mut contact) = (0, 0);
        for r in dm.receivers() {
            r.sanity_check();
            let face = scene.face(r.face());
            let area: f64 = r.cell_ids().map(|c| r.cell_area(c)).sum();
            prop_assert!((area - face.area).abs() <= 1e-9 * face.area);
            for v in 0..r.dm_vertex_count() as u32 {
                let vid = VertexId(v);
                let x = r.frame().to_3d(r.vertex_position(vid));
                if scene.faces().iter().enumerate().any(|(i, f)| i as u32 != r.face().0 && f.is_near(x, 1e-8 * scene.size())) {
                    contact += 1;
                    continue;
                }
                let sp = SamplePoint { face: Some(r.face()), position: x, normal: face.plane.normal };
                let exact = reference.irradiance_with_scratch(&sp, &mut Default::default()).0;
                let full = reference.unoccluded(x, face.plane.normal);
                let values = r.vertex_values(&reference, vid);
                for (c, e) in values {
                    let want = if r.cell(c).is_dark() { 0.0 } else { exact };
                    prop_assert!((e - want).abs() <= 1e-9 * full + 1e-12 * full.max(1.0) || (r.cell(c).is_dark() && exact <= 1e-9 * full),
                        "vertex {x}: {e} vs E* {exact} (full {full})");
                }
                exact_vertices += 1;
            }
        }
        prop_assert!(exact_vertices + contact > 0);
        // What the mesh shows is a convex combination of exact, bounded corner values: finite,
        // non-negative, and above the unoccluded value by no more than the interpolation error.
        let refined = DiscontinuityMesh::build(&scene, DmOptions::default());
        let points = sample_receivers(&scene, 300, 4);
        let fulls: Vec<f64> = points.iter().map(|p| reference.unoccluded(p.position, p.normal)).collect();
        let e_max = refined
            .receivers()
            .flat_map(|r| r.corner_values().iter().flatten().copied())
            .fold(0.0, f64::max);
        for (p, full) in points.iter().zip(fulls) {
            let e = refined.irradiance_at(p.face.unwrap(), p.position);
            prop_assert!(e.is_finite() && e >= 0.0 && e <= full + 0.01 * e_max, "{e} outside [0, {full}]");
        }
    }

    #[test]
    fn either_bright_cell_beside_an_edge_gives_its_exact_value(desc in scene_strategy(6, 3.0, false, 0.0)) {
        let scene = Scene::try_new(&desc).unwrap();
        let reference = ExactReference::new(&scene);
        let dm = DiscontinuityMesh::build(&scene, DmOptions::default());
        let mut checked = 0;
        for r in dm.receivers() {
            let face = scene.face(r.face());
            let (tris, cells, pos) = (r.triangles(), r.triangle_cells(), r.positions());
            let mut by_edge: std::collections::HashMap<(u32, u32), Vec<CellId>> = Default::default();
            for (tri, &c) in tris.iter().zip(cells) {
                for k in 0..3 {
                    let (a, b) = (tri[k], tri[(k + 1) % 3]);
                    by_edge.entry((a.min(b), a.max(b))).or_default().push(c);
                }
            }
            let mut edges: Vec<_> = by_edge.into_iter().collect();
            edges.sort_by_key(|(e, _)| *e);
            for ((a, b), around) in edges {
                let [c0, c1] = around[..] else { continue };
                if c0 == c1 || r.cell(c0).is_dark() || r.cell(c1).is_dark() {
                    continue;
                }
                let x = r.frame().to_3d(0.5 * (pos[a as usize] + pos[b as usize]));
                if scene.faces().iter().enumerate().any(|(i, f)| i as u32 != r.face().0 && f.is_near(x, 1e-8 * scene.size())) {
                    continue; // a contact: each side has its own one-sided limit
                }
                let sp = SamplePoint { face: Some(r.face()), position: x, normal: face.plane.normal };
                let exact = reference.irradiance_with_scratch(&sp, &mut Default::default()).0;
                let full = reference.unoccluded(x, face.plane.normal);
                for c in [c0, c1] {
                    let e = reference.irradiance_with_occluders(&sp, r.cell(c).occluders().iter().map(|o| o.face));
                    prop_assert!((e - exact).abs() <= 1e-9 * full.max(1e-300),
                        "edge midpoint {x}, cell {c:?}: {e} vs E* {exact} (full {full})");
                }
                checked += 1;
            }
        }
        prop_assert!(checked > 0 || dm.receivers().all(|r| r.cell_count() < 2));
    }
}
