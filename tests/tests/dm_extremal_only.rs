//! The extremal-only mesh (umbra and penumbra boundaries of every shadow, no refinement), a
//! method the charts compare with: fewer cells than the full mesh, its updates keep it
//! extremal-only, and the content hash tells meshes apart.

use glam::{DAffine3, DVec3};
use shadow_dm::{Detail, DiscontinuityMesh, DmOptions, ExactReference, evaluate, sample_receivers};

#[test]
fn extremal_only_has_fewer_cells_and_is_coarser() {
    let scene = workspace_tests::load("15cubes");
    let full = DiscontinuityMesh::build(&scene, DmOptions::unrefined());
    let ext = DiscontinuityMesh::build_extremal_only(&scene, true);
    for r in ext.receivers() {
        r.sanity_check();
    }
    let (sf, se) = (full.counts(), ext.counts());
    assert!(se.cells < sf.cells, "{} vs {} cells", se.cells, sf.cells);
    assert!(se.dm_vertices < sf.dm_vertices);
    assert_eq!(se.refinement_vertices, 0);
    let reference = ExactReference::new(&scene);
    let points = sample_receivers(&scene, 3000, 11);
    let score = |dm: &DiscontinuityMesh| {
        workspace_tests::guard("15cubes", dm, &reference);
        evaluate(&reference, &points, |p| {
            dm.irradiance_at(p.face.unwrap(), p.position)
        })
    };
    let (a, b) = (score(&full), score(&ext));
    // Interior (non-extremal) boundaries are where the full mesh bends the interpolation.
    assert!(b.rms_rel > a.rms_rel, "{b:?} vs {a:?}");
    assert!(b.rms_rel < 0.2, "{b:?}");
}

#[test]
fn updates_keep_the_mesh_extremal_only() {
    let mut scene = workspace_tests::load("15cubes");
    let mut dm = DiscontinuityMesh::build_extremal_only(&scene, false);
    let cube = scene.object_by_name("cube5").unwrap();
    for k in 1..=4 {
        let t = DAffine3::from_translation(DVec3::new(0.1 * k as f64, 0.0, 0.05 * k as f64));
        scene.try_set_transform(cube, t).unwrap();
        dm.update_object(&scene, cube, Detail::Extremal);
    }
    dm.update_object(&scene, cube, Detail::Full);
    for r in dm.receivers() {
        r.sanity_check();
    }
    let fresh = DiscontinuityMesh::build_extremal_only(&scene, false);
    let mut worst: f64 = 0.0;
    for p in sample_receivers(&scene, 3000, 2) {
        let f = p.face.unwrap();
        worst =
            worst.max((dm.irradiance_at(f, p.position) - fresh.irradiance_at(f, p.position)).abs());
    }
    assert!(worst <= 1e-12, "updated and rebuilt differ by {worst}");
    assert_eq!(dm.counts().cells, fresh.counts().cells);
    assert_eq!(dm.counts().refinement_vertices, 0);
}

#[test]
fn the_content_hash_is_repeatable_and_tells_meshes_apart() {
    let mut scene = workspace_tests::load("15cubes");
    let serial = DiscontinuityMesh::build(
        &scene,
        DmOptions {
            parallel: false,
            ..Default::default()
        },
    );
    let parallel = DiscontinuityMesh::build(&scene, DmOptions::default());
    assert_eq!(serial.content_hash(), parallel.content_hash());
    let ext = DiscontinuityMesh::build_extremal_only(&scene, true);
    assert_ne!(ext.content_hash(), parallel.content_hash());
    let cube = scene.object_by_name("cube5").unwrap();
    scene
        .try_set_transform(cube, DAffine3::from_translation(DVec3::new(1e-3, 0.0, 0.0)))
        .unwrap();
    let moved = DiscontinuityMesh::build(&scene, DmOptions::default());
    assert_ne!(moved.content_hash(), parallel.content_hash());
}
