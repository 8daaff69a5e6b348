//! The ordering BSP and the tiling cube miss no interacting pair: every (occluder, receiver)
//! pair whose penumbra meets the receiver, found by testing all pairs, is among the tiling
//! cube's candidates. Random scenes with a fixed seed.

use glam::DVec3;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use shadow_dm::order::bsp::OrderingBsp;
use shadow_dm::tiling::cube::TilingCube;
use shadow_dm::{FaceDesc, LightDesc, ObjectDesc, Scene, SceneDesc};

fn occluder() -> impl Strategy<Value = ObjectDesc> {
    prop_oneof![
        (
            -2.0..2.0f64,
            0.0..2.5f64,
            -2.0..2.0f64,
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
            -2.0..2.0f64,
            0.1..3.4f64,
            -2.0..2.0f64,
            -1.0..1.0f64,
            -1.0..1.0f64,
            0.2..1.5f64,
            any::<bool>()
        )
            .prop_map(|(x, y, z, tx, tz, s, flip)| {
                let u = DVec3::new(s, tx * s, 0.0);
                let v = DVec3::new(0.0, tz * s, s);
                let c = DVec3::new(x, y, z);
                let mut verts = vec![c, c + u, c + u + v, c + v];
                if flip {
                    verts.reverse();
                }
                ObjectDesc {
                    name: "card".into(),
                    faces: vec![FaceDesc::new(verts)],
                    is_static: false,
                }
            }),
    ]
}

fn scene_strategy() -> impl Strategy<Value = SceneDesc> {
    (
        prop::collection::vec(occluder(), 1..10),
        0.2..3.0f64,
        0.2..3.0f64,
        2.0..3.5f64,
        -0.4..0.4f64,
    )
        .prop_map(|(mut objects, lx, lz, h, tilt)| {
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
                ),
            );
            objects.push(ObjectDesc::quad(
                "wall",
                [
                    DVec3::new(-4.0, 0.0, -4.0),
                    DVec3::new(-4.0, 0.0, 4.0),
                    DVec3::new(-4.0, 3.5, 4.0),
                    DVec3::new(-4.0, 3.5, -4.0),
                ],
            ));
            SceneDesc {
                objects,
                light: Some(LightDesc::rectangle(
                    DVec3::new(0.3, h, -0.2),
                    DVec3::new(0.5 * lx, 0.5 * lx * tilt, 0.0),
                    DVec3::new(0.0, 0.0, 0.5 * lz),
                    1.0,
                )),
            }
        })
}

/// Every interacting pair is a candidate; returns (interacting, candidates).
pub fn check_complete(scene: &Scene) -> (usize, usize) {
    let order = OrderingBsp::build(scene);
    order.sanity_check(scene);
    let cube = TilingCube::build(scene, &order, 16);
    (cube.sanity_check(scene), cube.stats.pairs)
}

proptest! {
    #![proptest_config(Config { cases: 64, rng_seed: RngSeed::Fixed(0xb5b), failure_persistence: None, ..Config::default() })]

    #[test]
    fn the_tiling_cube_finds_every_interacting_pair(desc in scene_strategy()) {
        let scene = Scene::try_new(&desc).unwrap();
        let (interacting, candidates) = check_complete(&scene);
        prop_assert!(candidates >= interacting);
    }
}
