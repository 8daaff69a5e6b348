//! Tubes, rods, thin slabs and trestles, as files hold them: triangles in `f32`, the floor in
//! the same node or apart. The other mesher's `eee-case` (a long 16-sided tube resting on two
//! A-shaped trestles of thin rods over a 10 x 10 floor, one node, a 3 x 3 light 7.2 above the
//! floor) came out with whole strips of the floor dark under the tube where half the light is
//! seen (rms_rel 3.46 %, max_rel 47 %, 431 losses in 20,000 points): its side faces, merged
//! from 64 triangles each, have their corners along each long edge a rounding error off the
//! edge's line, and the umbra of a face lost its bounds (`volumes/shadow.rs`; the solid's
//! umbra had the same weakness, `volumes/solid.rs`). These are our own such scenes; each
//! failed before the fix, and each passes the guard and the accuracy bar now.

use glam::{DQuat, DVec3};
use rand::{Rng, SeedableRng};
use shadow_dm::{DiscontinuityMesh, DmOptions, ExactReference, LightDesc, Scene};
use shadow_dm::{evaluate, sample_receivers};

type Faces = Vec<Vec<DVec3>>;

/// A tube as an exporter writes it: a regular `sides`-gon of radius `r` swept from `a` to `b`
/// in `segments` pieces (a quad per piece and side, which the file splits into two
/// triangles), and its two caps.
fn tube(a: DVec3, b: DVec3, r: f64, sides: usize, segments: usize) -> Faces {
    let axis = (b - a).normalize();
    let u = axis.any_orthonormal_vector();
    let w = axis.cross(u);
    let ring = |i: usize, k: usize| {
        let t = std::f64::consts::TAU * (k % sides) as f64 / sides as f64;
        a + (b - a) * (i as f64 / segments as f64) + r * (t.cos() * u + t.sin() * w)
    };
    let mut faces: Faces = Vec::new();
    for i in 0..segments {
        for k in 0..sides {
            faces.push(vec![
                ring(i, k + 1),
                ring(i + 1, k + 1),
                ring(i + 1, k),
                ring(i, k),
            ]);
        }
    }
    faces.push((0..sides).rev().map(|k| ring(0, k)).collect());
    faces.push((0..sides).map(|k| ring(segments, k)).collect());
    faces
}

/// A thin rod: an 8-sided tube in one piece.
fn rod(a: DVec3, b: DVec3, r: f64) -> Faces {
    tube(a, b, r, 8, 1)
}

/// A thin slab: a box of half-thickness `t` and half-width `h` along the segment `a`-`b`,
/// turned by `roll` about it.
fn slab(a: DVec3, b: DVec3, h: f64, t: f64, roll: f64) -> Faces {
    let axis = (b - a).normalize();
    let q = DQuat::from_axis_angle(axis, roll);
    let u = q * axis.any_orthonormal_vector();
    let w = axis.cross(u);
    let c = |p: DVec3, s: f64, r: f64| p + s * h * u + r * t * w;
    let (a0, a1, a2, a3) = (c(a, -1., -1.), c(a, 1., -1.), c(a, 1., 1.), c(a, -1., 1.));
    let (b0, b1, b2, b3) = (c(b, -1., -1.), c(b, 1., -1.), c(b, 1., 1.), c(b, -1., 1.));
    vec![
        vec![a0, a3, a2, a1],
        vec![b0, b1, b2, b3],
        vec![a0, a1, b1, b0],
        vec![a1, a2, b2, b1],
        vec![a2, a3, b3, b2],
        vec![a3, a0, b0, b3],
    ]
}

/// An A-shaped trestle at `z` across x: two legs leaning in from `spread` either side of `x`
/// to a top at height `top`, and a cross bar at half height.
fn trestle(x: f64, z: f64, top: f64, spread: f64, r: f64) -> Vec<Faces> {
    let apex = DVec3::new(x, top, z);
    let (l, rt) = (
        DVec3::new(x - spread, 0.0, z),
        DVec3::new(x + spread, 0.0, z),
    );
    vec![
        rod(l, apex, r),
        rod(rt, apex, r),
        rod(l.lerp(apex, 0.5), rt.lerp(apex, 0.5), 0.7 * r),
    ]
}

/// The 10 x 10 floor, facing up.
fn floor() -> Faces {
    vec![vec![
        DVec3::new(-5.0, 0.0, 5.0),
        DVec3::new(5.0, 0.0, 5.0),
        DVec3::new(5.0, 0.0, -5.0),
        DVec3::new(-5.0, 0.0, -5.0),
    ]]
}

/// A square light of side `side` at height `h`, facing down.
fn light(h: f64, side: f64) -> LightDesc {
    LightDesc::rectangle(
        DVec3::new(0.0, h, 0.0),
        DVec3::new(0.5 * side, 0.0, 0.0),
        DVec3::new(0.0, 0.0, 0.5 * side),
        1.0,
    )
}

/// The parts through a glTF file (`f32`), in one node (`one_node`) or a node each.
fn scene(parts: Vec<Faces>, one_node: bool, light: LightDesc) -> Scene {
    use engine::scene_io::{GenMesh, GenNode, GenScene, load_gltf_slice, scene_gltf_string};
    let groups: Vec<Faces> = if one_node {
        vec![parts.into_iter().flatten().collect()]
    } else {
        parts
    };
    let meshes: Vec<GenMesh> = groups
        .into_iter()
        .enumerate()
        .map(|(i, faces)| GenMesh {
            name: format!("part{i}"),
            faces,
            albedo: [0.8; 3],
        })
        .collect();
    let nodes = (0..meshes.len())
        .map(|i| GenNode {
            name: format!("part{i}"),
            mesh: i,
            translation: DVec3::ZERO,
            rotation: DQuat::IDENTITY,
            scale: DVec3::ONE,
            is_static: false,
        })
        .collect();
    let g = GenScene {
        meshes,
        nodes,
        lights: vec![light],
    };
    let text = scene_gltf_string(&g);
    let loaded = load_gltf_slice(text.as_bytes(), None, "model.gltf").unwrap();
    Scene::try_new(&loaded.desc).unwrap()
}

/// Builds the mesh, checks it and the guard, and scores it over `points` points:
/// (rms_rel, max_rel, leaks, losses).
fn score(name: &str, scene: &Scene, points: usize) -> (f64, f64, usize, usize) {
    let dm = DiscontinuityMesh::build(scene, DmOptions::default());
    for r in dm.receivers() {
        r.sanity_check();
    }
    let reference = ExactReference::new(scene);
    let guard = workspace_tests::guard(name, &dm, &reference);
    let points = sample_receivers(scene, points, 5);
    let acc = evaluate(&reference, &points, |p| {
        dm.irradiance_at(p.face.unwrap(), p.position)
    });
    eprintln!(
        "{name}: {} faces, {} triangles; rms_rel {:.3} %, max_rel {:.2} %, leaks {}, losses {}; \
         guard: {} dark cells, {} values",
        scene.faces().len(),
        dm.build_stats().triangles,
        100.0 * acc.rms_rel,
        100.0 * acc.max_rel,
        acc.leaks,
        acc.losses,
        guard.dark_cells,
        guard.values
    );
    (acc.rms_rel, acc.max_rel, acc.leaks, acc.losses)
}

/// The bar: rms_rel at most 0.3 %, max_rel at most `max_rel`, no leaks, no losses.
fn meets_the_bar(name: &str, scene: &Scene, points: usize, max_rel: f64) {
    let (rms, max, leaks, losses) = score(name, scene, points);
    assert!(
        rms <= 0.003 && max <= max_rel,
        "{name}: rms {rms} max {max}"
    );
    assert_eq!((leaks, losses), (0, 0), "{name}");
}

/// The tube of `eee-case`, as we rebuilt it: 16 sides, 32 pieces, from low at one end to
/// high at the other and leaning across.
fn long_tube() -> Faces {
    tube(
        DVec3::new(-0.33, 1.0, -2.72),
        DVec3::new(0.33, 1.37, 3.28),
        0.36,
        16,
        32,
    )
}

/// Two trestles under the long tube (their tops just below it).
fn trestles() -> Vec<Faces> {
    let mut t = trestle(-0.25, -1.9, 0.66, 0.55, 0.03);
    t.extend(trestle(0.25, 2.4, 0.89, 0.55, 0.03));
    t
}

#[test]
fn a_long_prism_at_a_slant_over_its_floor_in_one_node() {
    let s = scene(vec![floor(), long_tube()], true, light(7.2, 3.0));
    meets_the_bar("tube over its floor", &s, 20_000, 0.05);
}

#[test]
fn a_long_prism_on_trestles_of_rods_in_one_node() {
    let mut parts = vec![floor(), long_tube()];
    parts.extend(trestles());
    let s = scene(parts, true, light(7.2, 3.0));
    meets_the_bar("tube on trestles, one node", &s, 20_000, 0.05);
}

#[test]
fn a_long_prism_on_trestles_as_separate_objects() {
    let mut parts = vec![floor(), long_tube()];
    parts.extend(trestles());
    let s = scene(parts, false, light(7.2, 3.0));
    assert!(s.objects().len() >= 8);
    meets_the_bar("tube on trestles, apart", &s, 20_000, 0.05);
}

/// Prisms of 6 to 24 sides, rising 0.05 to 0.5 over their length, 3 or 6 long, 0.5 or 1.5
/// above the floor (each value in three cases), under the wide light and a small one.
#[test]
fn a_sweep_of_prisms_over_a_floor() {
    let cases = [
        (6, 0.05, 3.0, 0.5),
        (6, 0.2, 6.0, 1.5),
        (6, 0.5, 6.0, 0.5),
        (12, 0.05, 6.0, 1.5),
        (12, 0.2, 3.0, 0.5),
        (12, 0.5, 6.0, 1.5),
        (24, 0.05, 6.0, 0.5),
        (24, 0.2, 6.0, 1.5),
        (24, 0.5, 3.0, 1.5),
    ];
    for (i, &(sides, rise, length, height)) in cases.iter().enumerate() {
        let half = DVec3::new(0.1 * length, rise * length, length) * 0.5;
        let mid = DVec3::new(0.0, height + 0.3 + 0.5 * rise * length, 0.0);
        let t = tube(mid - half, mid + half, 0.3, sides, 24);
        let l = if i % 3 == 2 {
            light(4.0, 0.3)
        } else {
            light(7.2, 3.0)
        };
        let s = scene(vec![floor(), t], true, l);
        let name = format!("prism {sides} sides, rise {rise}, length {length}, height {height}");
        meets_the_bar(&name, &s, 4000, 0.05);
    }
}

/// Random scenes of tubes, rods, thin slabs and trestles, all in one node with the floor or a
/// node each (fixed seeds): the guard passes, the bar holds, no leaks, no losses.
#[test]
fn random_open_geometry_meets_the_bar() {
    for seed in 0..8u64 {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        let mut at = |lo: f64, hi: f64| rng.random_range(lo..hi);
        let mut parts = vec![floor()];
        for k in 0..4 {
            let a = DVec3::new(at(-3.0, 3.0), at(0.2, 2.0), at(-3.0, 3.0));
            let d = DVec3::new(at(-3.0, 3.0), at(-0.6, 0.6), at(-3.0, 3.0));
            let b = a + d;
            let b = DVec3::new(b.x, b.y.max(0.15), b.z);
            match (seed as usize + k) % 4 {
                0 => parts.push(tube(a, b, at(0.1, 0.4), 6 + 2 * (k % 6), 12)),
                1 => parts.push(rod(a, b, at(0.01, 0.05))),
                2 => parts.push(slab(a, b, at(0.1, 0.6), at(0.005, 0.03), at(0.0, 3.0))),
                _ => parts.extend(trestle(a.x, a.z, a.y, at(0.2, 0.8), at(0.01, 0.04))),
            }
        }
        let (h, side) = (at(3.5, 7.5), at(0.3, 3.5));
        let one_node = seed % 2 == 0;
        let s = scene(parts, one_node, light(h, side));
        let name = format!(
            "seed {seed} ({})",
            if one_node { "one node" } else { "apart" }
        );
        meets_the_bar(&name, &s, 4000, 0.10);
    }
}
