//! Property tests (fixed seed) of the exact reference over random scenes of boxes and cards:
//! bounded, independent of occluder order, monotone in the occluder set, scale-free, and in
//! agreement with Monte Carlo.

use glam::DVec3;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use rand::SeedableRng;
use shadow_dm::{
    ExactReference, FaceDesc, FaceId, LightDesc, ObjectDesc, SamplePoint, Scene, SceneDesc,
    irradiance_mc, sample_receivers,
};

fn config(cases: u32) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(0x5eed),
        failure_persistence: None,
        ..Config::default()
    }
}

/// A random occluder: an axis-aligned box (possibly on the floor, possibly crossing the light's
/// plane) or a tilted card.
fn occluder() -> impl Strategy<Value = ObjectDesc> {
    let coord = -2.0..2.0f64;
    prop_oneof![
        (
            coord.clone(),
            0.0..2.5f64,
            coord.clone(),
            0.1..1.2f64,
            0.05..1.5f64,
            0.1..1.2f64,
            any::<bool>()
        )
            .prop_map(|(x, y, z, sx, sy, sz, on_floor)| {
                let y0 = if on_floor { 0.0 } else { y };
                ObjectDesc::cuboid(
                    "box",
                    DVec3::new(x, y0, z),
                    DVec3::new(x + sx, y0 + sy, z + sz),
                )
            }),
        (
            coord.clone(),
            0.1..2.9f64,
            coord,
            -1.0..1.0f64,
            -1.0..1.0f64,
            0.2..1.5f64
        )
            .prop_map(|(x, y, z, tx, tz, s)| {
                let u = DVec3::new(s, tx * s, 0.0);
                let v = DVec3::new(0.0, tz * s, s);
                let c = DVec3::new(x, y, z);
                ObjectDesc {
                    name: "card".into(),
                    faces: vec![FaceDesc::new(vec![c, c + u, c + u + v, c + v])],
                    is_static: false,
                }
            }),
    ]
}

fn scene_strategy() -> impl Strategy<Value = SceneDesc> {
    (
        prop::collection::vec(occluder(), 1..7),
        0.2..2.5f64,
        0.2..2.5f64,
        2.0..3.5f64,
    )
        .prop_map(|(mut objects, lx, lz, h)| {
            objects.insert(
                0,
                ObjectDesc::quad(
                    "floor",
                    [
                        DVec3::new(-4.0, 0.0, 4.0),
                        DVec3::new(4.0, 0.0, 4.0),
                        DVec3::new(4.0, 0.0, -4.0),
                        DVec3::new(-4.0, 0.0, -4.0),
                    ],
                )
                .fixed(),
            );
            SceneDesc {
                objects,
                light: Some(LightDesc::rectangle(
                    DVec3::new(0.3, h, -0.2),
                    DVec3::new(0.5 * lx, 0.0, 0.0),
                    DVec3::new(0.0, 0.0, 0.5 * lz),
                    1.0,
                )),
            }
        })
}

fn scaled(desc: &SceneDesc, k: f64) -> SceneDesc {
    let mut d = desc.clone();
    for o in &mut d.objects {
        for f in &mut o.faces {
            for v in &mut f.vertices {
                *v *= k;
            }
        }
    }
    for v in &mut d.light.as_mut().unwrap().vertices {
        *v *= k;
    }
    d
}

proptest! {
    #![proptest_config(config(48))]

    #[test]
    fn bounded_order_free_monotone_and_scale_free(desc in scene_strategy()) {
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
    #![proptest_config(config(12))]

    #[test]
    fn agrees_with_monte_carlo(desc in scene_strategy()) {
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
