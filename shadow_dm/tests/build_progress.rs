//! A build watched through `BuildProgress`: its steps add up, it gives the mesh `build`
//! gives, and a cancelled one returns nothing.

use glam::DVec3;
use shadow_dm::{
    BuildProgress, DiscontinuityMesh, DmOptions, LightDesc, ObjectDesc, Scene, SceneDesc,
};

fn scene() -> Scene {
    let floor = ObjectDesc::quad(
        "floor",
        [
            DVec3::new(-2.0, 0.0, -2.0),
            DVec3::new(-2.0, 0.0, 2.0),
            DVec3::new(2.0, 0.0, 2.0),
            DVec3::new(2.0, 0.0, -2.0),
        ],
    )
    .fixed();
    let cubes = (0..3).map(|i| {
        let x = i as f64 * 0.8 - 0.8;
        ObjectDesc::cuboid(
            format!("cube{i}"),
            DVec3::new(x, 0.3 * i as f64, -0.2),
            DVec3::new(x + 0.4, 0.3 * i as f64 + 0.4, 0.2),
        )
    });
    let light = LightDesc::rectangle(
        DVec3::new(0.0, 2.5, 0.0),
        DVec3::new(0.6, 0.0, 0.0),
        DVec3::new(0.0, 0.0, 0.4),
        1.0,
    );
    Scene::try_new(&SceneDesc {
        objects: std::iter::once(floor).chain(cubes).collect(),
        lights: vec![light],
    })
    .unwrap()
}

#[test]
fn a_watched_build_counts_every_receiver_twice_and_meshes_as_build_does() {
    let s = scene();
    for parallel in [false, true] {
        let opts = DmOptions {
            parallel,
            ..Default::default()
        };
        let progress = BuildProgress::default();
        assert!(!progress.is_finished());
        let dm = DiscontinuityMesh::build_observed(&s, opts, &progress).expect("not cancelled");
        let receivers = s.receivers().count();
        // Meshed, then refined.
        assert_eq!(progress.steps(), (2 * receivers, 2 * receivers));
        assert!(progress.is_finished());
        assert_eq!(
            dm.content_hash(),
            DiscontinuityMesh::build(&s, opts).content_hash()
        );
    }
}

#[test]
fn a_cancelled_build_returns_nothing() {
    let progress = BuildProgress::default();
    progress.cancel();
    let dm = DiscontinuityMesh::build_observed(&scene(), DmOptions::default(), &progress);
    assert!(dm.is_none());
    assert!(progress.is_finished());
}
