//! Incremental updates: moving an object and updating the mesh gives what a build from scratch
//! of the same scene gives; drags (extremal detail) stay accurate.

use glam::{DAffine3, DVec3};
use shadow_dm::{Detail, DiscontinuityMesh, DmOptions, ExactReference, evaluate, sample_receivers};

fn plain() -> DmOptions {
    DmOptions {
        refine: None,
        ..Default::default()
    }
}

#[test]
fn a_moved_cube_gives_the_same_mesh_as_a_rebuild() {
    let mut scene = workspace_tests::load("15cubes");
    let mut dm = DiscontinuityMesh::build(&scene, plain());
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
        r.dm.sanity_check();
    }
    let fresh = DiscontinuityMesh::build(&scene, plain());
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
    assert_eq!(dm.stats_now().cells, fresh.stats_now().cells);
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
    let reference_points = sample_receivers(&scene, 8000, 4);
    let during = evaluate(&reference, &reference_points, |p| {
        dm.irradiance_at(p.face.unwrap(), p.position)
    });
    dm.update_object(&scene, cursor, Detail::Full);
    let after = evaluate(&reference, &reference_points, |p| {
        dm.irradiance_at(p.face.unwrap(), p.position)
    });
    let fresh = DiscontinuityMesh::build(&scene, DmOptions::default());
    let rebuilt = evaluate(&reference, &reference_points, |p| {
        fresh.irradiance_at(p.face.unwrap(), p.position)
    });
    eprintln!("during the drag: {during:?}\nafter the release: {after:?}\nrebuilt: {rebuilt:?}");
    // During a drag the touched receivers are unrefined and the dragged object's shadows carry
    // only extremal edges: coarser, but no lost light.
    assert!(during.rms_rel <= 0.05 && during.losses == 0, "{during:?}");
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
