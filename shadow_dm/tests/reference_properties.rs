//! Property tests (fixed seed) of the exact reference over random scenes of boxes and cards:
//! bounded, independent of occluder order, monotone in the occluder set, scale-free, and in
//! agreement with Monte Carlo.

mod common;

use common::{config, scene_strategy};
use proptest::prelude::*;
use rand::SeedableRng;
use shadow_dm::{
    ExactReference, FaceId, SamplePoint, Scene, SceneDesc, irradiance_mc, sample_receivers,
};

fn scaled(desc: &SceneDesc, k: f64) -> SceneDesc {
    let mut d = desc.clone();
    for o in &mut d.objects {
        for f in &mut o.faces {
            for v in &mut f.vertices {
                *v *= k;
            }
        }
    }
    for v in &mut d.lights[0].vertices {
        *v *= k;
    }
    d
}

proptest! {
    #![proptest_config(config(48, 0x5eed))]

    #[test]
    fn bounded_order_free_monotone_and_scale_free(desc in scene_strategy(7, 4.0, false, 0.0)) {
        let scene = Scene::try_new(&desc).unwrap();
        let r = ExactReference::new(&scene);
        let mm = Scene::try_new(&scaled(&desc, 1000.0)).unwrap();
        let rm = ExactReference::new(&mm);
        let faces: Vec<FaceId> = (0..scene.faces().len() as u32).map(FaceId).collect();
        for p in sample_receivers(&scene, 24, 11) {
            let e = r.irradiance_on(p.face.unwrap(), p.position);
            let full = r.unoccluded(p.position, p.normal);
            prop_assert!(e.is_finite() && e >= 0.0 && e <= full * (1.0 + 1e-12), "{e} vs {full}");
            // The BVH-culled evaluation equals clipping by every face, in either order.
            let fwd = r.irradiance_with_occluders(&p, faces.iter().copied());
            let rev = r.irradiance_with_occluders(&p, faces.iter().rev().copied());
            prop_assert!((e - fwd).abs() <= 1e-9 * full, "{e} vs {fwd}");
            prop_assert!((fwd - rev).abs() <= 1e-9 * full, "{fwd} vs {rev}");
            // Removing an occluder never darkens.
            for skip in 1..faces.len().min(6) {
                let fewer = r.irradiance_with_occluders(&p, faces.iter().copied().filter(|f| f.0 as usize != skip));
                prop_assert!(fewer >= fwd - 1e-9 * full);
            }
            // Millimetres and metres give the same irradiance.
            let q = SamplePoint { position: p.position * 1000.0, ..p };
            let em = rm.irradiance_on(q.face.unwrap(), q.position);
            prop_assert!((em - e).abs() <= 1e-9 * full, "m {e} vs mm {em}");
        }
    }
}

proptest! {
    #![proptest_config(config(12, 0x5eed))]

    #[test]
    fn agrees_with_monte_carlo(desc in scene_strategy(7, 4.0, false, 0.0)) {
        let scene = Scene::try_new(&desc).unwrap();
        let r = ExactReference::new(&scene);
        let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
        for p in sample_receivers(&scene, 6, 3) {
            let e = r.irradiance_on(p.face.unwrap(), p.position);
            let mc = irradiance_mc(&scene, r.bvh(), p.position, p.normal, p.face, 32, &mut rng);
            prop_assert!((e - mc.mean).abs() <= 3.0 * mc.std_error, "{:?}: {e} vs {mc:?}", p.position);
        }
    }
}
