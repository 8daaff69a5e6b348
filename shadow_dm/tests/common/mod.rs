//! Random scenes for the property tests: boxes (on the floor or floating, turned) and cards
//! (tilted, facing either way) over a floor, optionally with a wall, under a rectangular light.

#![allow(dead_code)]

use glam::DVec3;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use shadow_dm::{FaceDesc, LightDesc, ObjectDesc, SceneDesc};

/// A fixed-seed configuration.
pub fn config(cases: u32, seed: u64) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..Config::default()
    }
}

/// A box (possibly on the floor, possibly crossing the light's plane, turned about y) or a
/// tilted card facing either way.
pub fn occluder() -> impl Strategy<Value = ObjectDesc> {
    prop_oneof![
        (
            -2.0..2.0f64,
            0.0..2.5f64,
            -2.0..2.0f64,
            0.1..1.2f64,
            0.05..1.5f64,
            0.1..1.2f64,
            any::<bool>(),
            -0.8..0.8f64
        )
            .prop_map(|(x, y, z, sx, sy, sz, on_floor, yaw)| {
                let y0 = if on_floor { 0.0 } else { y };
                let (c, s) = (yaw.cos(), yaw.sin());
                let mut b = ObjectDesc::cuboid(
                    "box",
                    DVec3::new(-sx, 0.0, -sz) * 0.5,
                    DVec3::new(sx, 2.0 * sy, sz) * 0.5,
                );
                for f in &mut b.faces {
                    for p in &mut f.vertices {
                        *p = DVec3::new(x + c * p.x - s * p.z, y0 + p.y, z + s * p.x + c * p.z);
                    }
                }
                b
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

/// 1 to `max_objects - 1` occluders over a floor of half-size `half`, a wall at `x = -half` when
/// `wall`, under a light at height 2-3.5 m whose first axis is tilted by up to `tilt`.
pub fn scene_strategy(
    max_objects: usize,
    half: f64,
    wall: bool,
    tilt: f64,
) -> impl Strategy<Value = SceneDesc> {
    (
        prop::collection::vec(occluder(), 1..max_objects),
        0.2..2.5f64,
        0.2..2.5f64,
        2.0..3.5f64,
        -1.0..1.0f64,
    )
        .prop_map(move |(mut objects, lx, lz, h, t)| {
            objects.insert(0, ObjectDesc::square_floor(half).fixed());
            if wall {
                objects.push(ObjectDesc::quad(
                    "wall",
                    [
                        DVec3::new(-half, 0.0, -half),
                        DVec3::new(-half, 0.0, half),
                        DVec3::new(-half, 3.5, half),
                        DVec3::new(-half, 3.5, -half),
                    ],
                ));
            }
            SceneDesc {
                objects,
                lights: vec![LightDesc::rectangle(
                    DVec3::new(0.3, h, -0.2),
                    DVec3::new(0.5 * lx, 0.5 * lx * tilt * t, 0.0),
                    DVec3::new(0.0, 0.0, 0.5 * lz),
                    1.0,
                )],
            }
        })
}
