//! Incremental updates: moving an object and updating the mesh gives what a build from scratch
//! of the same scene gives; drags (extremal detail) stay accurate.

use glam::{DAffine3, DVec3};
use shadow_dm::{Detail, DiscontinuityMesh, DmOptions, ExactReference, evaluate, sample_receivers};

#[test]
fn a_moved_cube_gives_the_same_mesh_as_a_rebuild() {
    let mut scene = workspace_tests::load("15cubes");
    let mut dm = DiscontinuityMesh::build(&scene, DmOptions::unrefined());
    let cube = scene.object_by_name("cube3").unwrap();
    // A drag of 12 small steps (extremal detail), then the release.
    for k in 1..=12 {
        let t = DAffine3::from_translation(DVec3::new(0.05 * k as f64, 0.0, -0.03 * k as f64));
        scene.try_set_transform(cube, t).unwrap();
        let st = dm.update_object(&scene, cube, Detail::Extremal);
        assert!(st.receivers_rebuilt > 0);
    }
    dm.update_object(&scene, cube, Detail::Full);
    for r in dm.receivers() {
        r.sanity_check();
    }
    let fresh = DiscontinuityMesh::build(&scene, DmOptions::unrefined());
    let points = sample_receivers(&scene, 5000, 2);
    let mut worst: f64 = 0.0;
    for p in &points {
        let a = dm.irradiance_at(p.face.unwrap(), p.position);
        let b = fresh.irradiance_at(p.face.unwrap(), p.position);
        worst = worst.max((a - b).abs());
    }
    assert!(
        worst <= 1e-12,
        "incremental and rebuilt meshes differ by {worst}"
    );
    assert_eq!(dm.counts().cells, fresh.counts().cells);
}

#[test]
fn drag_frames_stay_accurate_and_the_release_meets_the_bar() {
    let mut scene = workspace_tests::load("officeA");
    let mut dm = DiscontinuityMesh::build(&scene, DmOptions::default());
    let cursor = scene.object_by_name("cursor").unwrap();
    for k in 1..=5 {
        let t = DAffine3::from_translation(DVec3::new(
            -0.1 * k as f64,
            -0.05 * k as f64,
            0.08 * k as f64,
        ));
        scene.try_set_transform(cursor, t).unwrap();
        dm.update_object(&scene, cursor, Detail::Extremal);
    }
    let reference = ExactReference::new(&scene);
    // Every vertex value during the drag is exact (the drag reuses values only where neither
    // the vertex nor its occluders moved).
    let mut checked = 0;
    for r in dm.receivers() {
        let face = scene.face(r.face());
        for v in 0..r.dm_vertex_count() as u32 {
            let vid = shadow_dm::VertexId(v);
            let x = r.frame().to_3d(r.vertex_position(vid));
            if scene
                .faces()
                .iter()
                .enumerate()
                .any(|(i, f)| i as u32 != r.face().0 && f.is_near(x, 1e-8 * scene.size()))
            {
                continue;
            }
            let exact = reference.irradiance_on(r.face(), x);
            let full = reference.unoccluded(x, face.plane.normal);
            let cell_values: Vec<f64> = r
                .triangles()
                .iter()
                .zip(r.corner_values())
                .filter_map(|(t, c)| t.iter().position(|&i| i == v).map(|k| (t, c[k])))
                .filter(|(t, _)| {
                    !r.cell(r.triangle_cells()[r.triangles().iter().position(|x| x == *t).unwrap()])
                        .is_dark()
                })
                .map(|(_, e)| e)
                .collect();
            for e in cell_values {
                assert!(
                    (e - exact).abs() <= 1e-9 * full + 1e-12,
                    "{} at {x}: {e} vs E* {exact}",
                    scene.object(face.object).name
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 1000, "{checked}");
    let reference_points = sample_receivers(&scene, 8000, 4);
    workspace_tests::guard("during the drag", &dm, &reference);
    let during = evaluate(&reference, &reference_points, |p| {
        dm.irradiance_at(p.face.unwrap(), p.position)
    });
    dm.update_object(&scene, cursor, Detail::Full);
    workspace_tests::guard("after the release", &dm, &reference);
    let after = evaluate(&reference, &reference_points, |p| {
        dm.irradiance_at(p.face.unwrap(), p.position)
    });
    let fresh = DiscontinuityMesh::build(&scene, DmOptions::default());
    let rebuilt = evaluate(&reference, &reference_points, |p| {
        fresh.irradiance_at(p.face.unwrap(), p.position)
    });
    eprintln!("during the drag: {during:?}\nafter the release: {after:?}\nrebuilt: {rebuilt:?}");
    // During a drag only the dragged object's shadows carry extremal edges and go unrefined;
    // the others keep their refinement (a drag's bases are refined): within 2x of a rebuild's
    // error and at most 1 %, no light lost or leaked (before the bases were refined, every
    // touched receiver went unrefined: rms_rel 2.8 % here).
    assert!(
        during.rms_rel <= (2.0 * rebuilt.rms_rel).min(0.01)
            && during.losses == 0
            && during.leaks == 0,
        "{during:?} vs {rebuilt:?}"
    );
    // After the release: what a rebuild gives.
    assert!(
        (after.rms_rel - rebuilt.rms_rel).abs() <= 0.1 * rebuilt.rms_rel,
        "{after:?} vs {rebuilt:?}"
    );
    assert!(
        after.rms_rel <= 0.01 && after.max_rel <= 0.1 && after.leaks == 0 && after.losses == 0,
        "{after:?}"
    );
}

/// A slow drag (`slow_drag_2000`'s cube3 of 15cubes, 1 mm a frame): where the dragged cube's
/// shadows lie, each frame refines them as a build does (to edges twice as long), so the mesh
/// during the drag scores close to a rebuild's: 1.08x its rms_rel at these points. Without
/// that (only the other shadows refined) it was 1.35x (and 2.1x at `game stability`'s probes).
#[test]
fn a_slow_drag_refines_the_dragged_objects_shadows() {
    let mut scene = workspace_tests::load("15cubes");
    let mut dm = DiscontinuityMesh::build(&scene, DmOptions::default());
    let cube = scene.object_by_name("cube3").unwrap();
    for k in 1..=20 {
        let t = DAffine3::from_translation(DVec3::new(0.001 * k as f64, 0.0, 0.0));
        scene.try_set_transform(cube, t).unwrap();
        dm.update_object(&scene, cube, Detail::Extremal);
    }
    for r in dm.receivers() {
        r.sanity_check();
    }
    let reference = ExactReference::new(&scene);
    let points = sample_receivers(&scene, 8000, 5);
    let fresh = DiscontinuityMesh::build(&scene, DmOptions::default());
    let [during, rebuilt] = [&dm, &fresh].map(|m| {
        workspace_tests::guard("drag", m, &reference);
        evaluate(&reference, &points, |p| {
            m.irradiance_at(p.face.unwrap(), p.position)
        })
    });
    eprintln!("during the drag: {during:?}\nrebuilt: {rebuilt:?}");
    assert!(
        during.rms_rel <= 1.2 * rebuilt.rms_rel && during.leaks == 0 && during.losses == 0,
        "{during:?} vs {rebuilt:?}"
    );
}

#[test]
fn values_kept_between_drag_frames_are_exact() {
    // A card dragged slowly above a box standing on the floor: the floor's vertices from the
    // box's shadow stay put while the card's penumbra covers them.
    use shadow_dm::{LightDesc, ObjectDesc, Scene, SceneDesc};
    let v = DVec3::new;
    let desc = SceneDesc {
        objects: vec![
            ObjectDesc::quad(
                "floor",
                [
                    v(-3.0, 0.0, 3.0),
                    v(3.0, 0.0, 3.0),
                    v(3.0, 0.0, -3.0),
                    v(-3.0, 0.0, -3.0),
                ],
            )
            .fixed(),
            ObjectDesc::cuboid("box", v(-0.4, 0.0, -0.4), v(0.4, 0.6, 0.4)),
            ObjectDesc::quad(
                "card",
                [
                    v(-1.5, 1.5, -0.5),
                    v(-0.5, 1.5, -0.5),
                    v(-0.5, 1.5, 0.5),
                    v(-1.5, 1.5, 0.5),
                ],
            ),
        ],
        lights: vec![LightDesc::rectangle(
            v(0.0, 3.0, 0.0),
            v(1.0, 0.0, 0.0),
            v(0.0, 0.0, 1.0),
            1.0,
        )],
    };
    let mut scene = Scene::try_new(&desc).unwrap();
    let mut dm = DiscontinuityMesh::build(&scene, DmOptions::unrefined());
    let card = scene.object_by_name("card").unwrap();
    let floor = shadow_dm::FaceId(0);
    for k in 1..=6 {
        scene
            .try_set_transform(
                card,
                DAffine3::from_translation(DVec3::new(0.1 * k as f64, 0.0, 0.0)),
            )
            .unwrap();
        dm.update_object(&scene, card, Detail::Extremal);
        let reference = ExactReference::new(&scene);
        let r = dm.receiver(floor).unwrap();
        for (t, tri) in r.triangles().iter().enumerate() {
            if r.cell(r.triangle_cells()[t]).is_dark() {
                continue;
            }
            for (k2, &vi) in tri.iter().enumerate() {
                let x = r.frame().to_3d(r.positions()[vi as usize]);
                if scene
                    .faces()
                    .iter()
                    .skip(1)
                    .any(|f| f.is_near(x, 1e-8 * scene.size()))
                {
                    continue;
                }
                let exact = reference.irradiance_on(floor, x);
                let e = r.corner_values()[t][k2];
                assert!(
                    (e - exact).abs() <= 1e-9 + 1e-9 * exact,
                    "frame {k}, floor vertex {x}: {e} vs E* {exact}"
                );
            }
        }
    }
}

#[test]
fn inserting_and_removing_objects_equals_a_rebuild() {
    use shadow_dm::ObjectDesc;
    let mut scene = workspace_tests::load("15cubes");
    let mut dm = DiscontinuityMesh::build(&scene, DmOptions::unrefined());
    // A new box, a removed cube, a moved cube that leaves the tiling cube's box (rebuilt).
    let id = scene
        .try_insert_object(&ObjectDesc::cuboid(
            "new box",
            DVec3::new(0.2, 0.0, 0.2),
            DVec3::new(0.9, 0.8, 0.7),
        ))
        .unwrap();
    dm.update_object(&scene, id, Detail::Full);
    let gone = scene.object_by_name("cube5").unwrap();
    scene.remove_object(gone).unwrap();
    dm.update_object(&scene, gone, Detail::Full);
    let check = |scene: &shadow_dm::Scene, dm: &DiscontinuityMesh| {
        let fresh = DiscontinuityMesh::build(scene, DmOptions::unrefined());
        let mut worst: f64 = 0.0;
        for p in sample_receivers(scene, 4000, 6) {
            worst = worst.max(
                (dm.irradiance_at(p.face.unwrap(), p.position)
                    - fresh.irradiance_at(p.face.unwrap(), p.position))
                .abs(),
            );
        }
        assert!(worst <= 1e-12, "differs from a rebuild by {worst}");
        assert!(
            (0..scene.faces().len() as u32)
                .map(shadow_dm::FaceId)
                .all(|f| scene.receives(f) == dm.receiver(f).is_some())
        );
    };
    check(&scene, &dm);
    let far = scene.object_by_name("cube7").unwrap();
    scene
        .try_set_transform(far, DAffine3::from_translation(DVec3::new(30.0, 0.0, 0.0)))
        .unwrap();
    dm.update_object(&scene, far, Detail::Full);
    check(&scene, &dm);
    // Bad input leaves everything as it was.
    assert!(
        scene
            .try_set_transform(far, DAffine3::from_scale(DVec3::new(1.0, 0.0, 1.0)))
            .is_err()
    );
    assert!(
        scene
            .try_set_transform(
                far,
                DAffine3::from_translation(DVec3::new(f64::NAN, 0.0, 0.0))
            )
            .is_err()
    );
    assert!(scene.remove_object(shadow_dm::ObjectId(9999)).is_err());
    check(&scene, &dm);
}

#[test]
fn ten_thousand_frames_of_slow_drag_neither_drift_nor_grow() {
    use shadow_dm::{LightDesc, ObjectDesc, Scene, SceneDesc};
    let v = DVec3::new;
    let desc = SceneDesc {
        objects: vec![
            ObjectDesc::quad(
                "floor",
                [
                    v(-2.0, 0.0, 2.0),
                    v(2.0, 0.0, 2.0),
                    v(2.0, 0.0, -2.0),
                    v(-2.0, 0.0, -2.0),
                ],
            )
            .fixed(),
            ObjectDesc::cuboid("box", v(-0.3, 0.0, -0.3), v(0.3, 0.5, 0.3)),
        ],
        lights: vec![LightDesc::rectangle(
            v(0.0, 2.0, 0.0),
            v(0.4, 0.0, 0.0),
            v(0.0, 0.0, 0.4),
            1.0,
        )],
    };
    let mut scene = Scene::try_new(&desc).unwrap();
    let mut dm = DiscontinuityMesh::build(&scene, DmOptions::unrefined().on_one_thread());
    let id = scene.object_by_name("box").unwrap();
    // Back and forth over 0.1 mm steps: the same place every 200 frames.
    let at = |k: usize| {
        let phase = (k % 200) as f64;
        let x = if phase < 100.0 { phase } else { 200.0 - phase };
        DAffine3::from_translation(DVec3::new(1e-4 * x, 0.0, 0.0))
    };
    let counts = |dm: &DiscontinuityMesh| {
        let s = dm.counts();
        (s.cells, s.dm_vertices, s.triangles)
    };
    let drag_memory = |dm: &DiscontinuityMesh| {
        let s = dm.counts();
        (s.drag_bases, s.cached_values)
    };
    type Snapshot = ((usize, usize, usize), (usize, usize));
    let mut first: Option<Snapshot> = None;
    for k in 1..=10_000 {
        scene.try_set_transform(id, at(k)).unwrap();
        dm.update_object(&scene, id, Detail::Extremal);
        if k % 200 == 0 {
            // Same place, same mesh; and the drag's saved trees and kept values do not pile up.
            let c = (counts(&dm), drag_memory(&dm));
            match first {
                None => first = Some(c),
                Some(f) => assert_eq!(c, f, "frame {k}: counts or drag memory changed"),
            }
        }
    }
    dm.update_object(&scene, id, Detail::Full);
    let fresh = DiscontinuityMesh::build(&scene, DmOptions::unrefined().on_one_thread());
    assert_eq!(counts(&dm), counts(&fresh));
    let mut worst: f64 = 0.0;
    for p in sample_receivers(&scene, 2000, 8) {
        worst = worst.max(
            (dm.irradiance_at(p.face.unwrap(), p.position)
                - fresh.irradiance_at(p.face.unwrap(), p.position))
            .abs(),
        );
    }
    assert!(worst <= 1e-12, "drifted by {worst}");
}

#[test]
fn a_box_dragged_through_another_stays_bounded_and_ends_as_a_rebuild() {
    // DESIGN §6: an object dragged through another. cube3 of 15cubes is dragged in 24 steps
    // straight through cube5 and out the other side; every frame the mesh passes its checks
    // and shows finite irradiance within [0, unoccluded] (up to the interpolation error of
    // the unrefined triangles); the release equals a rebuild.
    let mut scene = workspace_tests::load("15cubes");
    let mut dm = DiscontinuityMesh::build(&scene, DmOptions::unrefined());
    let a = scene.object_by_name("cube3").unwrap();
    let b = scene.object_by_name("cube5").unwrap();
    let centre = |s: &shadow_dm::Scene, o| {
        let (lo, hi) = object_bounds(s, o);
        0.5 * (lo + hi)
    };
    let (ca, cb) = (centre(&scene, a), centre(&scene, b));
    let path = DVec3::new(cb.x - ca.x, 0.0, cb.z - ca.z);
    let mut inside = 0;
    let mut worst_excess: f64 = 0.0;
    for k in 1..=24 {
        // From where it stands to as far past cube5 as it started before it.
        let t = DAffine3::from_translation(path * (2.0 * k as f64 / 24.0));
        scene.try_set_transform(a, t).unwrap();
        dm.update_object(&scene, a, Detail::Extremal);
        for r in dm.receivers() {
            r.sanity_check();
        }
        let (lo, hi) = object_bounds(&scene, b);
        let now = centre(&scene, a);
        if now.cmpge(lo).all() && now.cmple(hi).all() {
            inside += 1;
        }
        let reference = ExactReference::new(&scene);
        let points = sample_receivers(&scene, 1500, k);
        let fulls: Vec<f64> = points
            .iter()
            .map(|p| reference.unoccluded(p.position, p.normal))
            .collect();
        let e_max = fulls.iter().copied().fold(0.0, f64::max);
        for (p, full) in points.iter().zip(fulls) {
            let e = dm.irradiance_at(p.face.unwrap(), p.position);
            assert!(
                e.is_finite() && e >= 0.0,
                "frame {k}: {e} at {}",
                p.position
            );
            worst_excess = worst_excess.max((e - full) / e_max);
        }
    }
    eprintln!("worst excess over the unoccluded value: {worst_excess:.4} of the brightest");
    assert!(worst_excess <= 0.05, "{worst_excess}");
    assert!(inside > 0, "the path never went through cube5");
    dm.update_object(&scene, a, Detail::Full);
    let fresh = DiscontinuityMesh::build(&scene, DmOptions::unrefined());
    let mut worst: f64 = 0.0;
    for p in sample_receivers(&scene, 3000, 2) {
        let f = p.face.unwrap();
        worst =
            worst.max((dm.irradiance_at(f, p.position) - fresh.irradiance_at(f, p.position)).abs());
    }
    assert!(
        worst <= 1e-12,
        "incremental and rebuilt meshes differ by {worst}"
    );
}

fn object_bounds(scene: &shadow_dm::Scene, o: shadow_dm::ObjectId) -> (DVec3, DVec3) {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for f in scene.object(o).face_ids() {
        for v in &scene.face(f).vertices {
            lo = lo.min(*v);
            hi = hi.max(*v);
        }
    }
    (lo, hi)
}

#[test]
fn refined_updates_through_the_value_caches_equal_a_rebuild() {
    // With refinement on, a drag, its release and a move of another object reuse vertex values
    // and refinement probes from the value caches, and still give what a rebuild gives.
    let mut scene = workspace_tests::load("15cubes");
    let opts = DmOptions {
        parallel: false,
        ..Default::default()
    };
    let mut dm = DiscontinuityMesh::build(&scene, opts);
    let a = scene.object_by_name("cube3").unwrap();
    let b = scene.object_by_name("cube5").unwrap();
    for k in 1..=4 {
        let t = DAffine3::from_translation(DVec3::new(0.03 * k as f64, 0.0, 0.02 * k as f64));
        scene.try_set_transform(a, t).unwrap();
        dm.update_object(&scene, a, Detail::Extremal);
    }
    let release = dm.update_object(&scene, a, Detail::Full);
    scene
        .try_set_transform(b, DAffine3::from_translation(DVec3::new(-0.2, 0.0, 0.1)))
        .unwrap();
    let moved = dm.update_object(&scene, b, Detail::Full);
    let fresh = DiscontinuityMesh::build(&scene, opts);
    for st in [&release, &moved] {
        // Far fewer values computed than a rebuild of the same receivers computes.
        let rebuilt_vertices: usize = st
            .changed
            .iter()
            .filter_map(|&f| fresh.receiver(f))
            .map(|r| r.dm_vertex_count())
            .sum();
        eprintln!(
            "{} receivers: {} of {} DM vertices and {} probes computed",
            st.changed.len(),
            st.vertices_relit,
            rebuilt_vertices,
            st.probes
        );
        assert!(2 * st.vertices_relit < rebuilt_vertices, "{st:?}");
    }
    assert_eq!(dm.refine_tolerance(), fresh.refine_tolerance());
    assert_eq!(dm.receiver_count(), fresh.receiver_count());
    // The trees merge their occluders in another order than a build's (face order, not the
    // ordering BSP's): the same cells, possibly triangulated from other corners, so that
    // refinement may split other edges; both meet the tolerance, and differ far below it.
    let e_max = fresh
        .receivers()
        .map(|r| r.dm_vertex_max())
        .fold(0.0, f64::max);
    let mut worst: f64 = 0.0;
    for p in sample_receivers(&scene, 4000, 3) {
        let f = p.face.unwrap();
        worst =
            worst.max((dm.irradiance_at(f, p.position) - fresh.irradiance_at(f, p.position)).abs());
    }
    eprintln!("worst difference {worst:e} (brightest vertex {e_max})");
    assert!(
        worst <= 1e-6 * e_max,
        "incremental and rebuilt meshes differ by {worst}"
    );
}
