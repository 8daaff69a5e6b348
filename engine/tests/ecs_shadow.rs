//! The shadow system in the ECS: messages and transform changes drive incremental updates,
//! refused requests change nothing, and the vertex buffers that are rewritten are exactly the
//! ones whose mesh changed.

mod ecs_common;

use ecs_common::assert_buffers_current;
use engine::prelude::*;
use glam::DVec3;
use shadow_dm::{DmOptions, FaceId, ObjectDesc, Scene, sample_receivers};

fn app(name: &str) -> ShadowApp {
    let loaded = engine::scenes::load_builtin(name).unwrap().unwrap();
    let scene = Scene::try_new(&loaded.desc).unwrap();
    ShadowApp::new(scene, DmOptions::unrefined().on_one_thread())
}

/// The mesh agrees with one built from scratch for the scene as it is now.
fn assert_equals_rebuild(app: &ShadowApp) {
    let d = ecs_common::against_rebuild(app, DmOptions::unrefined().on_one_thread(), 3000, 7);
    let worst = d.worst;
    assert!(
        worst <= 1e-12,
        "incremental and rebuilt meshes differ by {worst}"
    );
    assert_eq!(d.cells.0, d.cells.1);
}

#[test]
fn a_drag_through_messages_updates_only_the_receivers_it_touches() {
    let mut app = app("15cubes");
    app.frame();
    let n = app.world.resource::<ShadowWorld>().scene.faces().len();
    let first = app.world.resource_mut::<VertexBuffers>().take_dirty();
    assert_eq!(first.len(), n, "the first frame marks every buffer dirty");
    assert_buffers_current(&app);

    let cube = app.entity("cube3").unwrap();
    app.send(DragStart(cube));
    app.frame();
    assert!(app.world.get::<Dragging>(cube).is_some());
    assert!(app.world.resource::<ShadowFrame>().updates.is_empty());

    let receivers = app.world.resource::<ShadowWorld>().dm.receiver_count();
    for k in 1..=5 {
        let before = app.world.resource::<VertexBuffers>().receivers.clone();
        app.world.get_mut::<Transform>(cube).unwrap().translation =
            DVec3::new(0.04 * k as f64, 0.0, -0.02 * k as f64);
        app.frame();
        let frame = app.world.resource::<ShadowFrame>().clone();
        assert!(frame.rejected.is_empty(), "{:?}", frame.rejected);
        assert_eq!(frame.updates.len(), 1);
        assert!(!frame.changed.is_empty());
        assert!(
            frame.changed.len() < receivers,
            "a small drag touches some receivers, not all"
        );
        let dirty = app.world.resource_mut::<VertexBuffers>().take_dirty();
        assert_eq!(dirty, frame.changed);
        let after = &app.world.resource::<VertexBuffers>().receivers;
        for i in 0..n {
            if !dirty.contains(&FaceId(i as u32)) {
                assert!(
                    before[i] == after[i],
                    "face {i} was rewritten but not marked"
                );
            }
        }
        assert_buffers_current(&app);
    }

    app.send(DragEnd(cube));
    app.frame();
    assert!(app.world.get::<Dragging>(cube).is_none());
    assert_eq!(
        app.world.resource::<ShadowFrame>().updates.len(),
        1,
        "the release restores full detail"
    );
    assert_buffers_current(&app);
    assert_equals_rebuild(&app);

    // A frame with nothing to do does nothing.
    app.world.resource_mut::<VertexBuffers>().take_dirty();
    app.frame();
    assert!(app.world.resource::<ShadowFrame>().updates.is_empty());
    assert!(app.world.resource::<VertexBuffers>().dirty.is_empty());
}

#[test]
fn refused_moves_change_nothing() {
    let mut app = app("15cubes");
    app.frame();
    let cube = app.entity("cube5").unwrap();
    let id = app.world.get::<ShadowObject>(cube).unwrap().0;
    let probe: Vec<_> = sample_receivers(&app.world.resource::<ShadowWorld>().scene, 500, 3);
    let values = |app: &ShadowApp| -> Vec<f64> {
        let dm = &app.world.resource::<ShadowWorld>().dm;
        probe
            .iter()
            .map(|p| dm.irradiance_at(p.face.unwrap(), p.position))
            .collect()
    };
    let before = values(&app);
    let transform_before = app
        .world
        .resource::<ShadowWorld>()
        .scene
        .object(id)
        .transform;
    app.world.resource_mut::<VertexBuffers>().take_dirty();

    for bad in [
        Transform::from_translation(DVec3::new(f64::NAN, 0.0, 0.0)),
        Transform {
            scale: DVec3::new(1.0, 0.0, 1.0),
            ..Default::default()
        },
        Transform {
            scale: DVec3::new(-1.0, 1.0, 1.0),
            ..Default::default()
        },
    ] {
        *app.world.get_mut::<Transform>(cube).unwrap() = bad;
        app.frame();
        let frame = app.world.resource::<ShadowFrame>();
        assert_eq!(frame.rejected.len(), 1, "{bad:?} was not refused");
        assert!(frame.updates.is_empty());
        let sw = app.world.resource::<ShadowWorld>();
        assert_eq!(sw.scene.object(id).transform, transform_before);
        assert_eq!(
            *app.world.get::<Transform>(cube).unwrap(),
            Transform::default(),
            "set back"
        );
        assert!(app.world.resource::<VertexBuffers>().dirty.is_empty());
        assert_eq!(values(&app), before);
    }
    // The component was set back without counting as a change: the next frame is quiet.
    app.frame();
    assert!(app.world.resource::<ShadowFrame>().rejected.is_empty());

    // Static objects neither move nor drag.
    let floor = app.entity("floor").unwrap();
    assert!(app.world.get::<Static>(floor).is_some());
    app.world.get_mut::<Transform>(floor).unwrap().translation.y = 0.5;
    app.send(DragStart(floor));
    app.frame();
    let frame = app.world.resource::<ShadowFrame>();
    assert_eq!(frame.rejected.len(), 2, "{:?}", frame.rejected);
    assert!(frame.rejected.iter().any(|r| r.contains("static")));
    assert!(app.world.get::<Dragging>(floor).is_none());
    assert_eq!(values(&app), before);

    // Releasing what is not dragged, despawning what is not an object.
    let light = {
        let mut q = app.world.query_filtered::<Entity, With<AreaLight>>();
        q.single(&app.world).unwrap()
    };
    app.send(DragEnd(cube));
    app.send(DespawnObject(light));
    app.frame();
    assert_eq!(app.world.resource::<ShadowFrame>().rejected.len(), 2);
    assert!(app.world.get_entity(light).is_ok());
    assert_eq!(values(&app), before);
}

#[test]
fn spawns_and_despawns_equal_a_rebuild() {
    let mut app = app("15cubes");
    app.frame();
    let objects_before = app.world.resource::<ShadowWorld>().scene.objects().len();
    let crate_desc = ObjectDesc::cuboid(
        "crate",
        DVec3::new(-0.3, 0.0, -0.3),
        DVec3::new(0.3, 0.5, 0.3),
    );
    app.send(SpawnObject {
        desc: crate_desc.clone(),
        transform: Transform::from_translation(DVec3::new(0.5, 0.0, 0.5)),
    });
    // Refused: a NaN placement and a face that is not planar.
    app.send(SpawnObject {
        desc: crate_desc.clone(),
        transform: Transform::from_translation(DVec3::NAN),
    });
    let mut warped = crate_desc.clone();
    warped.name = "warped".into();
    let f = &mut warped.faces[0].vertices;
    let normal = (f[1] - f[0]).cross(f[2] - f[0]).normalize();
    f[0] += 0.2 * normal;
    app.send(SpawnObject {
        desc: warped,
        transform: Transform::default(),
    });
    app.frame();
    let frame = app.world.resource::<ShadowFrame>().clone();
    assert_eq!(frame.rejected.len(), 2, "{:?}", frame.rejected);
    assert_eq!(frame.updates.len(), 1);
    assert_eq!(
        app.world.resource::<ShadowWorld>().scene.objects().len(),
        objects_before + 1
    );
    let spawned = app.entity("crate").unwrap();
    assert_eq!(
        app.world.get::<Transform>(spawned).unwrap().translation,
        DVec3::new(0.5, 0.0, 0.5)
    );
    assert_buffers_current(&app);
    assert_equals_rebuild(&app);

    // The spawned crate moves like any other object.
    app.world
        .get_mut::<Transform>(spawned)
        .unwrap()
        .translation
        .x = -0.4;
    app.frame();
    assert_eq!(app.world.resource::<ShadowFrame>().updates.len(), 1);
    assert_equals_rebuild(&app);

    // Despawning it and a cube; despawning the cube twice refuses the second.
    let cube = app.entity("cube1").unwrap();
    app.send(DespawnObject(spawned));
    app.send(DespawnObject(cube));
    app.send(DespawnObject(cube));
    app.frame();
    let frame = app.world.resource::<ShadowFrame>().clone();
    assert_eq!(frame.updates.len(), 2);
    assert_eq!(frame.rejected.len(), 1, "{:?}", frame.rejected);
    assert!(app.world.get_entity(spawned).is_err());
    assert!(app.entity("cube1").is_none());
    assert_buffers_current(&app);
    assert_equals_rebuild(&app);
}

#[test]
fn a_moved_light_rebuilds_and_a_degenerate_one_is_refused() {
    let mut app = app("15cubes");
    app.frame();
    app.world.resource_mut::<VertexBuffers>().take_dirty();
    let light = {
        let mut q = app.world.query_filtered::<Entity, With<AreaLight>>();
        q.single(&app.world).unwrap()
    };
    let old = app.world.get::<AreaLight>(light).unwrap().clone();

    // Collapsed onto a line: refused, nothing changes.
    let mut flat = old.clone();
    let (a, b) = (flat.0.vertices[0], flat.0.vertices[1]);
    for (i, v) in flat.0.vertices.iter_mut().enumerate() {
        *v = a + (b - a) * i as f64;
    }
    *app.world.get_mut::<AreaLight>(light).unwrap() = flat;
    app.frame();
    assert_eq!(app.world.resource::<ShadowFrame>().rejected.len(), 1);
    assert_eq!(*app.world.get::<AreaLight>(light).unwrap(), old, "set back");
    assert_eq!(
        app.world.resource::<ShadowWorld>().scene.light_desc(0),
        old.0
    );
    assert!(app.world.resource::<VertexBuffers>().dirty.is_empty());

    // Moved and halved: a rebuild, every buffer rewritten.
    {
        let mut l = app.world.get_mut::<AreaLight>(light).unwrap();
        let c = l.0.vertices.iter().sum::<DVec3>() / l.0.vertices.len() as f64;
        for v in &mut l.0.vertices {
            *v = c + 0.5 * (*v - c) + DVec3::new(1.0, -0.2, 0.5);
        }
    }
    app.frame();
    let frame = app.world.resource::<ShadowFrame>();
    assert!(frame.rejected.is_empty(), "{:?}", frame.rejected);
    assert_eq!(frame.updates.len(), 1);
    let n = app.world.resource::<ShadowWorld>().scene.faces().len();
    assert_eq!(app.world.resource::<VertexBuffers>().dirty.len(), n);
    assert_buffers_current(&app);
    assert_equals_rebuild(&app);
}
