//! The evaluation kernel against the general path (fixed seeds, random scenes of boxes and
//! cards, a wall beside the light so that its horizon clips the light, and a second light):
//! every value from a cell's list within 1e-9 of the brightest, the unrefined meshes the same
//! cells with the same corner values to that bound, and the refined meshes within twice the
//! refinement's tolerance of each other.

mod common;

use common::{config, scene_strategy};
use glam::DVec3;
use proptest::prelude::*;
use shadow_dm::{
    DiscontinuityMesh, DmOptions, Evaluation, ExactReference, LightDesc, SamplePoint, Scene,
    SceneDesc, sample_receivers,
};

fn with_second_light(mut desc: SceneDesc, second: bool) -> SceneDesc {
    if second {
        desc.lights.push(LightDesc::rectangle(
            DVec3::new(-0.8, 2.6, 0.9),
            DVec3::new(0.3, 0.05, 0.0),
            DVec3::new(0.0, 0.0, 0.4),
            2.0,
        ));
    }
    desc
}

fn opts(evaluation: Evaluation, refined: bool) -> DmOptions {
    let base = if refined {
        DmOptions::default()
    } else {
        DmOptions::unrefined()
    };
    DmOptions { evaluation, ..base }.on_one_thread()
}

proptest! {
    #![proptest_config(config(16, 0xe7a1))]

    #[test]
    fn the_kernel_gives_the_general_path_values(
        desc in scene_strategy(6, 3.0, true, 0.5),
        second in any::<bool>(),
    ) {
        let scene = Scene::try_new(&with_second_light(desc, second)).unwrap();
        let general = ExactReference::new(&scene);
        let kernel = ExactReference::new(&scene).with_evaluation(Evaluation::Kernel);
        let (a, b) = (
            DiscontinuityMesh::build(&scene, opts(Evaluation::Kernel, false)),
            DiscontinuityMesh::build(&scene, opts(Evaluation::General, false)),
        );
        let e_max = b
            .receivers()
            .flat_map(|r| r.corner_values().iter().flatten().copied())
            .fold(0.0, f64::max);
        prop_assume!(e_max > 0.0);
        let bar = 1e-9 * e_max;
        // The same cells and triangles, every corner value within the bar.
        prop_assert_eq!(a.receiver_count(), b.receiver_count());
        let mut compared = 0;
        for (ra, rb) in a.receivers().zip(b.receivers()) {
            prop_assert_eq!(ra.face(), rb.face());
            prop_assert_eq!(ra.triangles(), rb.triangles());
            for (ca, cb) in ra.corner_values().iter().zip(rb.corner_values()) {
                for k in 0..3 {
                    prop_assert!((ca[k] - cb[k]).abs() <= bar, "{} vs {}", ca[k], cb[k]);
                    compared += 1;
                }
            }
            // Each triangle's centroid with its cell's list, as a probe evaluates it.
            let face = scene.face(rb.face());
            for (t, &c) in rb.triangles().iter().zip(rb.triangle_cells()) {
                let cell = rb.cell(c);
                if cell.is_dark() {
                    continue;
                }
                let q = t.iter().map(|&v| rb.positions()[v as usize]).sum::<glam::DVec2>() / 3.0;
                let p = SamplePoint {
                    face: Some(rb.face()),
                    position: rb.frame().to_3d(q),
                    normal: face.plane.normal,
                };
                let list = || cell.occluders().iter().map(|o| o.face);
                let (ek, eg) = (
                    kernel.irradiance_with_occluders(&p, list()),
                    general.irradiance_with_occluders(&p, list()),
                );
                prop_assert!((ek - eg).abs() <= bar, "probe {}: {} vs {}", p.position, ek, eg);
            }
        }
        prop_assert!(compared > 0);
        // Refined, the meshes may split other edges where a probe's error sits at the
        // tolerance; what they show stays within twice the tolerance of each other.
        let (ra, rb) = (
            DiscontinuityMesh::build(&scene, opts(Evaluation::Kernel, true)),
            DiscontinuityMesh::build(&scene, opts(Evaluation::General, true)),
        );
        let tol = rb.refine_tolerance().unwrap();
        for p in sample_receivers(&scene, 300, 5) {
            let f = p.face.unwrap();
            let (x, y) = (ra.irradiance_at(f, p.position), rb.irradiance_at(f, p.position));
            prop_assert!((x - y).abs() <= 2.0 * tol, "{}: {} vs {}", p.position, x, y);
        }
    }
}
