//! The exact reference agrees with Monte Carlo shadow rays (obvhs) within 3 standard errors at
//! seeded points of every scene: random ones, points in penumbra, on walls beside the light,
//! and next to contacts.

use glam::DVec3;
use rand::SeedableRng;
use rand_pcg::Pcg64;
use shadow_dm::{ExactReference, FaceId, SamplePoint, Scene, irradiance_mc, sample_receivers};

struct Picked {
    random: Vec<SamplePoint>,
    penumbra: Vec<SamplePoint>,
    beside_light: Vec<SamplePoint>,
    near_contact: Vec<SamplePoint>,
}

fn on_face(scene: &Scene, f: FaceId, p: DVec3) -> SamplePoint {
    SamplePoint {
        face: Some(f),
        position: p,
        normal: scene.face(f).plane.normal,
    }
}

fn pick(scene: &Scene, r: &ExactReference, seed: u64) -> Picked {
    let random = sample_receivers(scene, 10, seed);
    let penumbra: Vec<_> = sample_receivers(scene, 3000, seed + 1)
        .into_iter()
        .filter(|p| {
            let e = r.irradiance_on(p.face.unwrap(), p.position);
            let full = r.unoccluded(p.position, p.normal);
            e > 0.05 * full && e < 0.95 * full
        })
        .take(8)
        .collect();
    // Receivers whose plane cuts the light (a wall next to a ceiling light): points near the
    // top, close to the light.
    let light = scene.light();
    let eps = 1e-9 * scene.size();
    let straddling: Vec<FaceId> = scene
        .receivers()
        .filter(|&f| {
            let pl = scene.face(f).plane;
            light.vertices.iter().any(|v| pl.distance(*v) < -eps)
        })
        .collect();
    let mut beside_light = Vec::new();
    let mut rng = Pcg64::seed_from_u64(seed + 2);
    for &f in straddling.iter().take(6) {
        let face = scene.face(f);
        let mut best: Option<(f64, DVec3)> = None;
        for _ in 0..50 {
            let p = face.random_point(&mut rng);
            let d = light.plane.distance(p);
            if d > 0.0 && best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, p));
            }
        }
        if let Some((_, p)) = best {
            beside_light.push(on_face(scene, f, p));
        }
    }
    // Next to contacts: vertices of other objects' faces lying on a receiver, nudged off them.
    let mut near_contact = Vec::new();
    let step = 1e-3 * scene.size();
    'outer: for f in scene.receivers() {
        let face = scene.face(f);
        for g in scene.faces() {
            if g.object == face.object {
                continue;
            }
            for v in &g.vertices {
                if face.plane.distance(*v).abs() > eps || !face.contains(*v) {
                    continue;
                }
                let (e1, e2) = shadow_dm::orthonormal_frame(face.plane.normal);
                for d in [e1, -e1, e2, -e2] {
                    let p = *v + d * step;
                    if face.contains(p)
                        && r.irradiance_on(f, p) > 1e-9 * r.unoccluded(p, face.plane.normal)
                    {
                        near_contact.push(on_face(scene, f, p));
                        if near_contact.len() >= 8 {
                            break 'outer;
                        }
                        break;
                    }
                }
            }
        }
    }
    Picked {
        random,
        penumbra,
        beside_light,
        near_contact,
    }
}

fn check(name: &str, scene: &Scene, expect_all_kinds: bool) {
    let r = ExactReference::new(scene);
    let picked = pick(scene, &r, 17);
    if expect_all_kinds {
        assert!(
            picked.penumbra.len() >= 4,
            "{name}: {} penumbra points",
            picked.penumbra.len()
        );
        assert!(
            !picked.beside_light.is_empty(),
            "{name}: no receiver beside the light"
        );
        assert!(
            picked.near_contact.len() >= 4,
            "{name}: {} contact points",
            picked.near_contact.len()
        );
    }
    eprintln!(
        "{name}: {} random, {} penumbra, {} beside the light, {} near contacts",
        picked.random.len(),
        picked.penumbra.len(),
        picked.beside_light.len(),
        picked.near_contact.len()
    );
    let mut rng = Pcg64::seed_from_u64(99);
    let groups = [
        ("random", &picked.random),
        ("penumbra", &picked.penumbra),
        ("beside light", &picked.beside_light),
        ("near contact", &picked.near_contact),
    ];
    for (kind, points) in groups {
        for p in points.iter() {
            let e = r.irradiance_on(p.face.unwrap(), p.position);
            let full = r.unoccluded(p.position, p.normal);
            assert!(e.is_finite() && e >= 0.0 && e <= full * (1.0 + 1e-12));
            let mc = irradiance_mc(scene, r.bvh(), p.position, p.normal, p.face, 32, &mut rng);
            let tol = 3.0 * mc.std_error + 1e-12 * full;
            assert!(
                (e - mc.mean).abs() <= tol,
                "{name} {kind} point {:?}: E* = {e}, Monte Carlo = {} +- {}",
                p.position,
                mc.mean,
                mc.std_error
            );
        }
    }
}

#[test]
fn paper_scenes() {
    for name in [
        "15cubes",
        "15cubes_small",
        "officeA",
        "officeB",
        "officecubes",
    ] {
        check(name, &workspace_tests::load(name), true);
    }
}

#[test]
fn cornell_in_millimetres() {
    check("cornell", &workspace_tests::load("cornell"), true);
}

#[test]
fn scaled_cube_scenes() {
    for name in ["cubes_1k", "cubes_10k", "cubes_100k"] {
        check(name, &workspace_tests::load(name), false);
    }
}
