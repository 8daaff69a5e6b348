//! Our reconstructions of scenes from another discontinuity mesher's regression models, as a
//! converter from OBJ writes them: every solid and the ground in one glTF node (so the object
//! is not closed, though each solid in it is), rotated solids in `f32` (their faces flat only to
//! rounding), a small tilted octagonal light. On the originals a whole face of one cube, and
//! of one rod, was meshed at 0 where the exact value is most of the light: a face of a convex
//! solid stood a rounding error in front of its neighbour and shadowed it.

use glam::{DQuat, DVec3};
use shadow_dm::{DiscontinuityMesh, DmOptions, ExactReference, LightDesc, Scene, evaluate};
use shadow_dm::{ObjectDesc, sample_receivers};

/// A regular `n`-gon light of circumradius `r` at `c`, emitting along `normal`.
fn polygon_light(c: DVec3, normal: DVec3, r: f64, n: usize) -> LightDesc {
    let normal = normal.normalize();
    let u = normal.any_orthonormal_vector();
    let w = normal.cross(u);
    let vertices = (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            c + r * (a.cos() * u + a.sin() * w)
        })
        .collect();
    LightDesc {
        vertices,
        radiance: 1000.0,
        color: [1.0; 3],
    }
}

/// A unit cube centred at `c`, rotated by `q`.
fn cube(c: DVec3, q: DQuat) -> Vec<Vec<DVec3>> {
    ObjectDesc::cuboid("", DVec3::splat(-0.5), DVec3::splat(0.5))
        .faces
        .into_iter()
        .map(|f| f.vertices.into_iter().map(|p| c + q * p).collect())
        .collect()
}

/// A 12-sided rod of radius `r` from `a` to `b`.
fn rod(a: DVec3, b: DVec3, r: f64) -> Vec<Vec<DVec3>> {
    let axis = (b - a).normalize();
    let u = axis.any_orthonormal_vector();
    let w = axis.cross(u);
    let ring = |o: DVec3| -> Vec<DVec3> {
        (0..12)
            .map(|k| {
                let t = std::f64::consts::TAU * k as f64 / 12.0;
                o + r * (t.cos() * u + t.sin() * w)
            })
            .collect()
    };
    let (ra, rb) = (ring(a), ring(b));
    let mut faces = vec![ra.iter().rev().copied().collect(), rb.clone()];
    for k in 0..12 {
        let j = (k + 1) % 12;
        faces.push(vec![ra[k], ra[j], rb[j], rb[k]]);
    }
    faces
}

/// The ground and `solids` as one object, through a glTF file (f32), lit by `light`.
fn one_node_scene(solids: Vec<Vec<Vec<DVec3>>>, light: LightDesc) -> Scene {
    let ground = vec![
        DVec3::new(-4.5, 0.0, 1.9),
        DVec3::new(3.9, 0.0, 3.5),
        DVec3::new(1.1, 0.0, -4.6),
    ];
    one_node_scene_on(ground, solids, light)
}

/// `ground` (a polygon facing up) and `solids` as one object, through a glTF file (f32).
fn one_node_scene_on(ground: Vec<DVec3>, solids: Vec<Vec<Vec<DVec3>>>, light: LightDesc) -> Scene {
    let mut faces = vec![ground];
    faces.extend(solids.into_iter().flatten());
    let scene = engine::scene_io::GenScene {
        meshes: vec![engine::scene_io::GenMesh {
            name: "scene".into(),
            faces,
            albedo: [0.8; 3],
        }],
        nodes: vec![engine::scene_io::GenNode {
            name: "scene".into(),
            mesh: 0,
            translation: DVec3::ZERO,
            rotation: DQuat::IDENTITY,
            scale: DVec3::ONE,
            is_static: false,
        }],
        lights: vec![light],
    };
    let text = engine::scene_io::scene_gltf_string(&scene);
    let loaded = engine::scene_io::load_gltf_slice(text.as_bytes(), None, "model.gltf").unwrap();
    Scene::try_new(&loaded.desc).unwrap()
}

/// The mesh against the exact reference over 4000 points: (rms_rel, max_rel, leaks, losses).
fn score(scene: &Scene) -> (f64, f64, usize, usize) {
    let dm = DiscontinuityMesh::build(scene, DmOptions::default());
    for r in dm.receivers() {
        r.sanity_check();
    }
    let reference = ExactReference::new(scene);
    let points = sample_receivers(scene, 4000, 7);
    workspace_tests::guard("model", &dm, &reference);
    let acc = evaluate(&reference, &points, |p| {
        dm.irradiance_at(p.face.unwrap(), p.position)
    });
    (acc.rms_rel, acc.max_rel, acc.leaks, acc.losses)
}

fn q(axis: DVec3, angle: f64) -> DQuat {
    DQuat::from_axis_angle(axis.normalize(), angle)
}

#[test]
fn eight_tumbling_cubes_in_one_node() {
    let cubes = vec![
        cube(
            DVec3::new(0.0, 1.72, 0.0),
            q(DVec3::new(1.0, 0.1, 0.8), 0.12),
        ),
        cube(
            DVec3::new(1.24, 1.72, 0.0),
            q(DVec3::new(0.1, 1.0, 0.2), 0.43),
        ),
        cube(
            DVec3::new(1.28, 1.01, 1.77),
            q(DVec3::new(0.5, 0.9, 0.3), 0.36),
        ),
        cube(DVec3::new(-0.61, 1.72, 1.64), q(DVec3::X, 0.83)),
        cube(
            DVec3::new(-0.61, 3.16, 1.64),
            q(DVec3::new(0.0, 1.0, 0.01), 0.38),
        ),
        cube(
            DVec3::new(1.2, 2.94, 1.64),
            q(DVec3::new(0.003, 0.0, 1.0), 0.24),
        ),
        cube(DVec3::new(1.2, 2.94, 0.06), q(DVec3::Z, 0.15)),
        cube(
            DVec3::new(-0.34, 2.94, 0.06),
            q(DVec3::new(0.002, 0.001, 1.0), 0.34),
        ),
    ];
    let light = polygon_light(
        DVec3::new(2.38, 6.53, 3.99),
        DVec3::new(-0.389, -0.679, -0.622),
        0.148,
        8,
    );
    let scene = one_node_scene(cubes, light);
    // Each cube is a convex solid though its faces are flat only to f32 rounding.
    let solids: std::collections::HashSet<_> =
        scene.faces().iter().filter_map(|f| f.solid).collect();
    assert_eq!(solids.len(), 8);
    let (rms, max, leaks, losses) = score(&scene);
    eprintln!(
        "eight cubes: rms {:.3}% max {:.2}% leaks {leaks} losses {losses}",
        100.0 * rms,
        100.0 * max
    );
    assert!(rms <= 0.005 && max <= 0.05, "rms {rms} max {max}");
    assert_eq!((leaks, losses), (0, 0));
}

#[test]
fn two_crossed_layers_of_rods_in_one_node() {
    let mut rods = Vec::new();
    for k in 0..7 {
        let o = -1.2 + 0.4 * k as f64;
        rods.push(rod(
            DVec3::new(-1.27, 1.0, o),
            DVec3::new(1.27, 1.3, o + 0.1),
            0.1,
        ));
        rods.push(rod(
            DVec3::new(o, 1.6, -1.27),
            DVec3::new(o + 0.15, 1.9, 1.27),
            0.1,
        ));
    }
    let light = polygon_light(
        DVec3::new(0.3, 4.5, 0.2),
        DVec3::new(0.05, -1.0, 0.03),
        0.2,
        8,
    );
    let scene = one_node_scene(rods, light);
    let (rms, max, leaks, losses) = score(&scene);
    eprintln!(
        "rods: rms {:.3}% max {:.2}% leaks {leaks} losses {losses}",
        100.0 * rms,
        100.0 * max
    );
    assert!(rms <= 0.005 && max <= 0.05, "rms {rms} max {max}");
    assert_eq!((leaks, losses), (0, 0));
}

/// A ring of wall (a well: 16 outer and inner facets, the rim's inner edge a millimetre higher)
/// in one node with the ground: not convex, so only rounding tells its faces apart where they
/// meet. On the original an outer facet's neighbour on the rim stood a rounding error in front
/// of it and darkened it whole (9 losses in 1,000 points; the rounding of this reconstruction
/// happens not to do it: `volumes::shadow`'s unit test pins the rule).
#[test]
fn a_well_whose_rim_meets_its_wall_at_a_rounding_error() {
    let n = 16;
    let at = |r: f64, k: usize, y: f64| {
        let a = std::f64::consts::TAU * k as f64 / n as f64 + 0.3;
        DVec3::new(r * a.cos(), y, r * a.sin())
    };
    let (ro, ri) = (0.8, 0.7);
    let mut faces = Vec::new();
    for k in 0..n {
        let j = (k + 1) % n;
        // Outer facet (outward), inner facet (facing the axis), the rim on top.
        faces.push(vec![
            at(ro, k, 0.3),
            at(ro, k, 1.0),
            at(ro, j, 1.0),
            at(ro, j, 0.3),
        ]);
        faces.push(vec![
            at(ri, j, 0.3),
            at(ri, j, 1.001),
            at(ri, k, 1.001),
            at(ri, k, 0.3),
        ]);
        faces.push(vec![
            at(ro, j, 1.0),
            at(ro, k, 1.0),
            at(ri, k, 1.001),
            at(ri, j, 1.001),
        ]);
        faces.push(vec![
            at(ro, k, 0.3),
            at(ro, j, 0.3),
            at(ri, j, 0.3),
            at(ri, k, 0.3),
        ]);
    }
    let light = polygon_light(
        DVec3::new(4.32, 6.49, 3.04),
        DVec3::new(-0.62, -0.636, -0.458),
        0.305,
        8,
    );
    let scene = one_node_scene(vec![faces], light);
    let (rms, max, leaks, losses) = score(&scene);
    eprintln!(
        "well: rms {:.3}% max {:.2}% leaks {leaks} losses {losses}",
        100.0 * rms,
        100.0 * max
    );
    assert!(rms <= 0.005 && max <= 0.05, "rms {rms} max {max}");
    assert_eq!((leaks, losses), (0, 0));
}

/// A point of a surface of revolution about the y axis: radius `r` at height `y`, `k` of `n`
/// steps around.
fn around(r: f64, y: f64, k: usize, n: usize) -> DVec3 {
    let a = std::f64::consts::TAU * (k % n) as f64 / n as f64;
    DVec3::new(r * a.cos(), y, -r * a.sin())
}

/// A closed surface of revolution through `profile` ((radius, height), from the bottom pole to
/// the top one), as an OBJ's triangles (each quad two, a triangle at each pole), facing out.
fn lathe(profile: &[(f64, f64)], n: usize) -> Vec<Vec<DVec3>> {
    let mut tris = Vec::new();
    for w in profile.windows(2) {
        let ((r0, y0), (r1, y1)) = (w[0], w[1]);
        for k in 0..n {
            let (a, b) = (around(r0, y0, k, n), around(r0, y0, k + 1, n));
            let (c, d) = (around(r1, y1, k + 1, n), around(r1, y1, k, n));
            if r0 > 0.0 {
                tris.push(vec![a, b, c]);
            }
            if r1 > 0.0 {
                tris.push(vec![a, c, d]);
            }
        }
    }
    tris
}

/// An open tube of `n` sides along the plane curve `centre(t)` (in z = 0), `t` in 0..=1 in
/// `steps`, of radius `radius(t)`, as triangles facing out.
fn tube(
    centre: impl Fn(f64) -> DVec3,
    radius: impl Fn(f64) -> f64,
    steps: usize,
    n: usize,
) -> Vec<Vec<DVec3>> {
    let ring = |i: usize| -> Vec<DVec3> {
        let t = i as f64 / steps as f64;
        let h = 1e-4;
        let tangent = (centre((t + h).min(1.0)) - centre((t - h).max(0.0))).normalize();
        let side = tangent.cross(DVec3::Z);
        (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                centre(t) + radius(t) * (a.cos() * side + a.sin() * DVec3::Z)
            })
            .collect()
    };
    let mut tris = Vec::new();
    for i in 0..steps {
        let (p, q) = (ring(i), ring(i + 1));
        for k in 0..n {
            let j = (k + 1) % n;
            tris.push(vec![p[k], q[k], q[j]]);
            tris.push(vec![p[k], q[j], p[j]]);
        }
    }
    tris
}

/// A teapot of 1,808 small triangles on a ground quad, in one node, under a square light
/// placed as `game add-light` places it (the other mesher's 6,322-triangle teapot, after 25
/// minutes unfinished once, now scores clean in about a minute: this is it smaller). A body of
/// revolution with its lid and knob, a spout and a handle that run into it (the patches of the
/// original are not trimmed either): a non-convex surface that shadows itself, and points under
/// it that see hundreds of its faces between them and the light.
#[test]
fn a_teapot_of_small_triangles_over_its_ground() {
    let body = [
        (0.0, 0.0),
        (1.2, 0.0),
        (1.5, 0.05),
        (1.75, 0.2),
        (1.92, 0.5),
        (2.0, 0.9),
        (1.96, 1.3),
        (1.8, 1.75),
        (1.6, 2.1),
        (1.45, 2.3),
        (1.4, 2.4),
        (1.2, 2.45),
        (0.8, 2.6),
        (0.3, 2.75),
        (0.2, 2.85),
        (0.5, 2.98),
        (0.45, 3.1),
        (0.0, 3.15),
    ];
    let mut teapot = lathe(&body, 36);
    let bezier = |a: DVec3, b: DVec3, c: DVec3| {
        move |t: f64| (1.0 - t) * (1.0 - t) * a + 2.0 * t * (1.0 - t) * b + t * t * c
    };
    teapot.extend(tube(
        bezier(
            DVec3::new(1.5, 0.8, 0.0),
            DVec3::new(2.9, 0.8, 0.0),
            DVec3::new(3.2, 2.4, 0.0),
        ),
        |t| 0.45 - 0.3 * t,
        14,
        12,
    ));
    teapot.extend(tube(
        |t| {
            let a = std::f64::consts::PI * (0.6 - 1.2 * t);
            DVec3::new(-1.9 - 0.95 * a.cos(), 1.45 + 0.75 * a.sin(), 0.0)
        },
        |_| 0.13,
        16,
        10,
    ));
    let ground = vec![
        DVec3::new(-5.0, 0.0, 5.0),
        DVec3::new(5.0, 0.0, 5.0),
        DVec3::new(5.0, 0.0, -5.0),
        DVec3::new(-5.0, 0.0, -5.0),
    ];
    let light = polygon_light(
        DVec3::new(0.0, 6.772, 0.0),
        DVec3::NEG_Y,
        3.622 / std::f64::consts::SQRT_2,
        4,
    );
    let triangles = teapot.len();
    let scene = one_node_scene_on(ground, vec![teapot], light);
    let start = std::time::Instant::now();
    let (rms, max, leaks, losses) = score(&scene);
    eprintln!(
        "teapot: {triangles} triangles, {} faces; rms {:.3}% max {:.2}% leaks {leaks} \
         losses {losses} ({:.1} s)",
        scene.faces().len(),
        100.0 * rms,
        100.0 * max,
        start.elapsed().as_secs_f64()
    );
    assert!(rms <= 0.005 && max <= 0.05, "rms {rms} max {max}");
    assert_eq!((leaks, losses), (0, 0));
}
