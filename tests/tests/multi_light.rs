//! Several area lights (`15cubes_lights`: two ceiling panels and a tilted lamp): each light's
//! own mesh is the mesh of that light alone, the overlay covers every face conformingly with
//! the exact sum at its vertices, it meets the accuracy bar, and updates, drags and light
//! changes give what a build from scratch gives.

use std::collections::{HashMap, HashSet};

use glam::{DAffine3, DVec2, DVec3};
use shadow_dm::{
    Detail, DiscontinuityMesh, DmOptions, ExactReference, SamplePoint, Scene, SceneDesc, evaluate,
    sample_receivers,
};

fn lit() -> (Scene, SceneDesc) {
    let l = engine::scenes::load_builtin("15cubes_lights")
        .unwrap()
        .unwrap();
    (Scene::try_new(&l.desc).unwrap(), l.desc)
}

/// Every receiver's triangles cover its face once, counter-clockwise, and an edge with no twin
/// lies on the face's boundary (no crack, no T-junction).
fn check_structure(scene: &Scene, dm: &DiscontinuityMesh) {
    for r in dm.receivers() {
        r.sanity_check();
        let (pos, tris) = (r.positions(), r.triangles());
        let mut area = 0.0;
        let mut edges = HashSet::new();
        for t in tris {
            let [a, b, c] = t.map(|i| pos[i as usize]);
            let x = 0.5 * (b - a).perp_dot(c - a);
            // (Rounding may leave a sliver of no area, as in a one-light mesh.)
            let face_area = scene.face(r.face()).area;
            assert!(
                x > -1e-12 * face_area,
                "face {:?}: a triangle of area {x:e}",
                r.face()
            );
            area += x;
            for k in 0..3 {
                if !edges.insert((t[k], t[(k + 1) % 3])) {
                    let users: Vec<_> = tris
                        .iter()
                        .filter(|u| {
                            (0..3).any(|j| u[j] == t[k] && u[(j + 1) % 3] == t[(k + 1) % 3])
                        })
                        .map(|u| (u, u.map(|i| pos[i as usize])))
                        .collect();
                    panic!(
                        "face {:?}: directed edge used twice: {users:?} dm verts {}",
                        r.face(),
                        r.dm_vertex_count()
                    );
                }
            }
        }
        let want = scene.face(r.face()).area;
        assert!((area - want).abs() <= 1e-9 * want, "{area} of {want}");
        let poly = &r.frame().poly;
        let on_boundary = |p: DVec2| {
            (0..poly.len()).any(|i| {
                let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
                (p - a).perp_dot(b - a).abs() / (b - a).length() <= 1e-9 * (1.0 + a.length())
            })
        };
        for &(a, b) in &edges {
            let mid = 0.5 * (pos[a as usize] + pos[b as usize]);
            assert!(
                edges.contains(&(b, a)) || on_boundary(mid),
                "face {:?}: edge {:?}-{:?} has one triangle inside the face",
                r.face(),
                pos[a as usize],
                pos[b as usize]
            );
        }
    }
}

#[test]
fn each_lights_mesh_is_the_mesh_of_that_light_alone() {
    let (scene, desc) = lit();
    let dm = DiscontinuityMesh::build(&scene, DmOptions::unrefined());
    assert_eq!(dm.light_count(), 3);
    for i in 0..3 {
        let alone = Scene::try_new(&SceneDesc {
            lights: vec![desc.lights[i].clone()],
            ..desc.clone()
        })
        .unwrap();
        // Under several lights each light's mesh is the paper's tree for now.
        let one = DiscontinuityMesh::build(
            &alone,
            DmOptions {
                structure: shadow_dm::Structure::Tree,
                ..DmOptions::unrefined()
            },
        );
        for f in 0..scene.faces().len() as u32 {
            let f = shadow_dm::FaceId(f);
            let (a, b) = (dm.light_receiver(i, f), one.receiver(f));
            assert_eq!(a.is_some(), b.is_some(), "light {i} face {f:?}");
            if let (Some(a), Some(b)) = (a, b) {
                assert_eq!(a.positions(), b.positions());
                assert_eq!(a.triangles(), b.triangles());
                assert_eq!(a.corner_values(), b.corner_values());
            }
        }
    }
}

#[test]
fn the_overlay_is_conforming_with_the_exact_sum_at_its_vertices() {
    let (scene, _) = lit();
    let dm = DiscontinuityMesh::build(&scene, DmOptions::unrefined());
    check_structure(&scene, &dm);
    let reference = ExactReference::new(&scene);
    let (mut checked, mut skipped) = (0, 0);
    for r in dm.receivers() {
        // A vertex whose corners disagree is on a contact (one-sided limits): skipped.
        let mut values: HashMap<u32, Vec<f64>> = HashMap::new();
        for (t, c) in r.triangles().iter().zip(r.corner_values()) {
            for k in 0..3 {
                values.entry(t[k]).or_default().push(c[k]);
            }
        }
        for (v, vs) in values {
            let (lo, hi) = vs
                .iter()
                .fold((f64::MAX, f64::MIN), |(l, h), &x| (l.min(x), h.max(x)));
            let x = r.frame().to_3d(r.positions()[v as usize]);
            let n = r.frame().plane.normal;
            let full = reference.unoccluded(x, n);
            if hi - lo > 1e-9 * full {
                skipped += 1;
                continue;
            }
            let p = SamplePoint {
                face: Some(r.face()),
                position: x,
                normal: n,
            };
            let exact = reference
                .irradiance_with_scratch(&p, &mut Default::default())
                .0;
            assert!(
                (lo - exact).abs() <= 1e-9 * full.max(1e-12),
                "face {:?} vertex at {x}: {lo} vs E* {exact}",
                r.face()
            );
            checked += 1;
        }
    }
    assert!(
        checked > 10_000 && skipped < checked / 10,
        "{checked} checked, {skipped} skipped"
    );
}

#[test]
fn three_lights_meet_the_accuracy_bar() {
    let (scene, _) = lit();
    let dm = DiscontinuityMesh::build(&scene, DmOptions::default());
    check_structure(&scene, &dm);
    let reference = ExactReference::new(&scene);
    let points = sample_receivers(&scene, 20_000, 1);
    workspace_tests::guard("three lights", &dm, &reference);
    let r = evaluate(&reference, &points, |p| {
        dm.irradiance_at(p.face.unwrap(), p.position)
    });
    assert!(r.rms_rel <= 0.003, "{r:?}");
    assert!(r.max_rel <= 0.05, "{r:?}");
    assert_eq!((r.leaks, r.losses), (0, 0), "{r:?}");
}

#[test]
fn drags_releases_and_a_moved_light_give_what_a_rebuild_gives() {
    for opts in [DmOptions::unrefined(), DmOptions::default()] {
        let (mut scene, _) = lit();
        let mut dm = DiscontinuityMesh::build(&scene, opts);
        let cube = scene.object_by_name("cube3").unwrap();
        for k in 1..=8 {
            let t = DAffine3::from_translation(DVec3::new(0.06 * k as f64, 0.0, -0.04 * k as f64));
            scene.try_set_transform(cube, t).unwrap();
            let st = dm.update_object(&scene, cube, Detail::Extremal);
            assert!(!st.changed.is_empty());
        }
        dm.update_object(&scene, cube, Detail::Full);
        let fresh = DiscontinuityMesh::build(&scene, opts);
        assert_eq!(
            dm.content_hash(),
            fresh.content_hash(),
            "refined: {}",
            opts.refine.is_some()
        );
        check_structure(&scene, &dm);
        // The lamp turned and moved: a rebuild, the other lights unchanged.
        let mut lamp = scene.light_desc(2);
        for v in &mut lamp.vertices {
            *v += DVec3::new(-0.5, 0.1, -1.0);
        }
        scene.try_set_light(2, &lamp).unwrap();
        let st = dm.rebuild(&scene);
        assert_eq!(st.changed.len(), scene.faces().len());
        let fresh = DiscontinuityMesh::build(&scene, opts);
        assert_eq!(dm.content_hash(), fresh.content_hash());
        assert_eq!(scene.light_desc(2), lamp);
    }
}
