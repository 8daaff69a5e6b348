//! The cases of DESIGN section 6 where other methods fail, each as a small scene: the tests
//! hold the discontinuity mesh to the accuracy bar on them and `game stability` scores every
//! method there.

use glam::DVec3;
use shadow_dm::{FaceDesc, LightDesc, ObjectDesc, SceneDesc};

/// Every case: (name, what it tests).
pub const CASES: &[(&str, &str)] = &[
    ("contact", "a box resting on the floor (D0 contact shadows)"),
    (
        "crossing_planes",
        "a box sunk into the floor, a post through the light's plane",
    ),
    (
        "low_light_walls",
        "the light below the top of a pillar, a wall beside it, a card straddling its horizon",
    ),
    (
        "coplanar",
        "the floor in two coplanar pieces, a sheet on it, a card 0.1 mm above it",
    ),
    (
        "thin_tiny_parallel",
        "a 1 mm plate with edges 1e-7 rad off the light's, a 1 cm cube, a thin card",
    ),
    ("overlapping_penumbrae", "24 cards whose penumbrae overlap"),
    ("tiny_light", "a 1 cm light over a plate"),
    ("huge_light", "a light larger than the room over a plate"),
    (
        "light_in_ceiling",
        "the light set into (coplanar with) the ceiling",
    ),
    (
        "open_geometry",
        "a bottomless box and a card facing away from the light",
    ),
    ("metres", "a box on a floor, in metres"),
    ("millimetres", "the same scene in millimetres"),
    ("through_the_light", "a thin box through the light polygon"),
    (
        "hovering",
        "a box a hair (2 mm) above the floor under a low light beside it",
    ),
    (
        "thin_slabs",
        "thin slabs stacked crosswise: dark where a slab hides the light though no face of it does",
    ),
    (
        "several_lights",
        "a box under a ceiling panel, a low lamp tilted at it and a light facing a wall, whose plane cuts the floor",
    ),
];

fn v(x: f64, y: f64, z: f64) -> DVec3 {
    DVec3::new(x, y, z)
}

fn floor(s: f64) -> ObjectDesc {
    ObjectDesc::quad(
        "floor",
        [v(-s, 0.0, s), v(s, 0.0, s), v(s, 0.0, -s), v(-s, 0.0, -s)],
    )
    .fixed()
}

fn light(c: DVec3, hx: f64, hz: f64) -> LightDesc {
    LightDesc::rectangle(c, v(hx, 0.0, 0.0), v(0.0, 0.0, hz), 1.0)
}

fn scene(objects: Vec<ObjectDesc>, light: LightDesc) -> SceneDesc {
    SceneDesc {
        objects,
        lights: vec![light],
    }
}

/// A box on a floor under a light, scaled by `k` (1: metres, 1000: millimetres).
fn box_at_scale(k: f64) -> SceneDesc {
    let floor = ObjectDesc::quad(
        "floor",
        [
            v(-3.0, 0.0, 3.0),
            v(3.0, 0.0, 3.0),
            v(3.0, 0.0, -3.0),
            v(-3.0, 0.0, -3.0),
        ]
        .map(|p| p * k),
    );
    let b = ObjectDesc::cuboid("box", v(-0.4, 0.0, -0.3) * k, v(0.5, 0.9, 0.4) * k);
    let l = LightDesc::rectangle(
        v(0.2, 2.5, 0.1) * k,
        v(0.9, 0.0, 0.0) * k,
        v(0.0, 0.0, 0.6) * k,
        1.0,
    );
    scene(vec![floor, b], l)
}

/// The case of that name.
pub fn case(name: &str) -> Option<SceneDesc> {
    let plate = || ObjectDesc::cuboid("box", v(-0.4, 0.5, -0.4), v(0.4, 0.7, 0.4));
    Some(match name {
        "contact" => scene(
            vec![
                floor(3.0),
                ObjectDesc::cuboid("box", v(-0.5, 0.0, -0.5), v(0.5, 1.0, 0.5)),
            ],
            light(v(0.3, 3.0, 0.0), 1.0, 0.7),
        ),
        "crossing_planes" => scene(
            vec![
                floor(3.0),
                ObjectDesc::cuboid("sunk", v(-1.5, -0.3, -0.5), v(-0.7, 0.4, 0.3)),
                ObjectDesc::cuboid("post", v(0.8, 0.0, 0.8), v(1.0, 4.0, 1.0)),
            ],
            light(v(0.0, 3.0, 0.0), 1.2, 1.2),
        ),
        "low_light_walls" => scene(
            vec![
                floor(3.0),
                ObjectDesc::cuboid("pillar", v(1.4, 0.0, -0.2), v(1.8, 2.5, 0.2)),
                ObjectDesc::quad(
                    "wall",
                    [
                        v(-1.0, 0.0, 3.0),
                        v(-1.0, 0.0, -3.0),
                        v(-1.0, 2.5, -3.0),
                        v(-1.0, 2.5, 3.0),
                    ],
                ),
                ObjectDesc::quad(
                    "standing",
                    [
                        v(0.2, 0.0, -1.0),
                        v(0.2, 0.0, -0.5),
                        v(0.2, 1.0, -0.5),
                        v(0.2, 1.0, -1.0),
                    ],
                ),
            ],
            light(v(0.3, 1.5, 0.0), 0.8, 0.5),
        ),
        "coplanar" => {
            let q = |name: &str, x0: f64, x1: f64, y: f64, z0: f64, z1: f64| {
                ObjectDesc::quad(
                    name,
                    [v(x0, y, z1), v(x1, y, z1), v(x1, y, z0), v(x0, y, z0)],
                )
            };
            scene(
                vec![
                    q("floor_a", -3.0, 0.0, 0.0, -3.0, 3.0),
                    q("floor_b", 0.0, 3.0, 0.0, -3.0, 3.0),
                    q("sheet", -1.0, -0.5, 0.0, 0.5, 1.0),
                    q("hover", 0.5, 1.0, 1e-4, 0.5, 1.0),
                    ObjectDesc::cuboid("box", v(-0.3, 0.0, -1.0), v(0.3, 0.6, -0.4)),
                ],
                light(v(0.0, 2.5, 0.0), 1.0, 1.0),
            )
        }
        "thin_tiny_parallel" => {
            let tilt = 1e-7;
            let plate = ObjectDesc {
                name: "plate".into(),
                faces: ObjectDesc::cuboid("p", v(-1.0, 1.0, -0.3), v(0.0, 1.001, 0.3))
                    .faces
                    .into_iter()
                    .map(|f| {
                        FaceDesc::new(
                            f.vertices
                                .iter()
                                .map(|p| v(p.x + tilt * p.z, p.y, p.z))
                                .collect(),
                        )
                    })
                    .collect(),
                is_static: false,
            };
            scene(
                vec![
                    floor(3.0),
                    plate,
                    ObjectDesc::cuboid("tiny", v(1.0, 0.5, 1.0), v(1.01, 0.51, 1.01)),
                    ObjectDesc::quad(
                        "thin",
                        [
                            v(0.5, 0.0, -1.0),
                            v(0.5, 0.0, -0.9),
                            v(0.5, 1.5, -0.9),
                            v(0.5, 1.5, -1.0),
                        ],
                    ),
                ],
                light(v(0.0, 3.0, 0.0), 1.0, 0.5),
            )
        }
        "overlapping_penumbrae" => {
            let mut objects = vec![floor(3.0)];
            for i in 0..24 {
                let a = i as f64 * 0.7;
                let (x, z, y) = (0.8 * a.cos(), 0.8 * a.sin(), 0.4 + 0.07 * i as f64);
                objects.push(ObjectDesc::quad(
                    format!("card{i}"),
                    [
                        v(x - 0.2, y, z - 0.2),
                        v(x + 0.2, y, z - 0.2),
                        v(x + 0.2, y, z + 0.2),
                        v(x - 0.2, y, z + 0.2),
                    ],
                ));
            }
            scene(objects, light(v(0.0, 3.0, 0.0), 1.5, 1.5))
        }
        "tiny_light" => scene(
            vec![floor(3.0), plate()],
            light(v(0.0, 3.0, 0.0), 0.005, 0.005),
        ),
        "huge_light" => scene(
            vec![floor(3.0), plate()],
            light(v(0.0, 3.0, 0.0), 20.0, 20.0),
        ),
        "light_in_ceiling" => scene(
            vec![
                floor(3.0),
                ObjectDesc::quad(
                    "ceiling",
                    [
                        v(-3.0, 2.5, -3.0),
                        v(3.0, 2.5, -3.0),
                        v(3.0, 2.5, 3.0),
                        v(-3.0, 2.5, 3.0),
                    ],
                ),
                ObjectDesc::cuboid("box", v(-0.4, 0.0, -0.4), v(0.4, 0.7, 0.4)),
            ],
            light(v(0.0, 2.5, 0.0), 0.5, 0.5),
        ),
        "open_geometry" => {
            let mut open = ObjectDesc::cuboid("open_box", v(0.5, 0.0, -0.5), v(1.3, 0.8, 0.3));
            open.faces.remove(2); // no bottom
            let mut flipped = ObjectDesc::quad(
                "card",
                [
                    v(-1.5, 1.0, -0.5),
                    v(-0.5, 1.0, -0.5),
                    v(-0.5, 1.0, 0.5),
                    v(-1.5, 1.0, 0.5),
                ],
            );
            flipped.faces[0].vertices.reverse(); // faces away from the light: still blocks
            scene(
                vec![floor(3.0), open, flipped],
                light(v(0.0, 3.0, 0.0), 0.05, 0.05),
            )
        }
        "metres" => box_at_scale(1.0),
        "millimetres" => box_at_scale(1000.0),
        "through_the_light" => scene(
            vec![
                floor(3.0),
                ObjectDesc::cuboid(
                    "blade",
                    v(-0.05, 0.9299568423089113, -0.38064628939636225),
                    v(0.05, 2.088417118195987, 0.38064628939636225),
                ),
            ],
            LightDesc {
                vertices: vec![
                    v(0.03372532149932883, 2.0, -0.30000000000000004),
                    v(0.5662746785006711, 2.0, -0.30000000000000004),
                    v(0.5662746785006711, 2.0, -0.1),
                    v(0.03372532149932883, 2.0, -0.1),
                ],
                radiance: 1.0,
                color: [1.0; 3],
            },
        ),
        "hovering" => scene(
            vec![
                floor(3.0),
                ObjectDesc::cuboid("box", v(-0.06, 0.002, -0.94), v(0.06, 0.85, -0.86)),
            ],
            LightDesc::rectangle(
                v(-2.47, 3.9, 0.24),
                v(0.06, 0.06, 0.0),
                v(0.0, 0.0, 0.06),
                1.0,
            ),
        ),
        "thin_slabs" => {
            // A waffle of 0.1 m slabs, four along x resting on four along z.
            let mut objects = vec![floor(3.0)];
            for i in 0..4 {
                let o = -2.0 + 1.2 * i as f64;
                objects.push(ObjectDesc::cuboid(
                    format!("x{i}"),
                    v(-2.0, 0.5, o),
                    v(2.0, 0.75, o + 0.1),
                ));
                objects.push(ObjectDesc::cuboid(
                    format!("z{i}"),
                    v(o, 0.75, -2.0),
                    v(o + 0.1, 1.0, 2.0),
                ));
            }
            scene(objects, light(v(0.3, 3.5, 0.2), 0.6, 0.6))
        }
        "several_lights" => {
            let wall = ObjectDesc::quad(
                "wall",
                [
                    v(-2.5, 0.0, 3.0),
                    v(-2.5, 0.0, -3.0),
                    v(-2.5, 2.5, -3.0),
                    v(-2.5, 2.5, 3.0),
                ],
            )
            .fixed();
            let (a, t) = (0.1, 0.6f64);
            SceneDesc {
                objects: vec![
                    floor(3.0),
                    wall,
                    ObjectDesc::cuboid("box", v(-0.3, 0.0, -0.3), v(0.3, 0.6, 0.3)),
                ],
                lights: vec![
                    light(v(0.2, 3.0, 0.1), 0.6, 0.4),
                    LightDesc::rectangle(
                        v(0.9, 0.9, 1.0),
                        v(a, 0.0, 0.0),
                        v(0.0, -a * t.sin(), a * t.cos()),
                        6.0,
                    ),
                    LightDesc::rectangle(
                        v(-2.0, 1.0, 0.0),
                        v(0.0, 0.0, 0.15),
                        v(0.0, 0.15, 0.0),
                        2.0,
                    ),
                ],
            }
        }
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_case_is_a_valid_scene() {
        for (name, _) in CASES {
            let desc = case(name).unwrap_or_else(|| panic!("{name}"));
            shadow_dm::Scene::try_new(&desc).unwrap_or_else(|e| panic!("{name}: {e}"));
        }
        assert!(case("nonesuch").is_none());
    }
}
