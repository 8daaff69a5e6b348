//! Property tests (fixed seed) of the discontinuity mesh over random scenes of boxes and cards:
//! the subdivision stays valid after every merge (strict checks), every DM vertex's value is
//! `E*` there (relative 1e-9; contact vertices carry one-sided limits and are counted apart),
//! the cells tile each receiver, and the irradiance shown is finite and within
//! `[0, unoccluded]`.

mod common;

use common::{config, scene_strategy};
use proptest::prelude::*;
use shadow_dm::VertexId;
use shadow_dm::{
    DiscontinuityMesh, DmOptions, ExactReference, SamplePoint, Scene, sample_receivers,
};

proptest! {
    #![proptest_config(config(24, 0xd1c0))]

    #[test]
    fn vertex_values_are_exact_and_irradiance_is_bounded(desc in scene_strategy(6, 3.0, false, 0.0)) {
        let scene = Scene::try_new(&desc).unwrap();
        let reference = ExactReference::new(&scene);
        let dm = DiscontinuityMesh::build(&scene, DmOptions { refine: None, ..Default::default() });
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
            .iter()
            .flat_map(|r| r.corner_values().iter().flatten().copied())
            .fold(0.0, f64::max);
        for (p, full) in points.iter().zip(fulls) {
            let e = refined.irradiance_at(p.face.unwrap(), p.position);
            prop_assert!(e.is_finite() && e >= 0.0 && e <= full + 0.01 * e_max, "{e} outside [0, {full}]");
        }
    }
}
