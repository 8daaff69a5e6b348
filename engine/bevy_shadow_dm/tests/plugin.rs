//! The plugin in a headless app (no GPU): the receivers' meshes carry the engine's irradiance
//! bit for bit, and follow moves, drags, light changes and despawns; bad input is ignored.

mod common;

use bevy::prelude::*;
use bevy_shadow_dm::{Dragging, ShadowCaster, ShadowDm, ShadowDmSettings, ShadowDmStats};
use common::*;
use glam::DVec3;

fn assert_meshes_are_the_engines(app: &mut App) -> usize {
    let r = receivers(app);
    assert!(!r.is_empty(), "receivers drawn");
    for (rec, mine, engine) in &r {
        assert_eq!(
            mine.iter().map(|e| e.to_bits()).collect::<Vec<_>>(),
            engine.iter().map(|e| e.to_bits()).collect::<Vec<_>>(),
            "face {:?}: the mesh's irradiance is the engine's",
            rec.face
        );
    }
    r.len()
}

const UNDER: DVec3 = DVec3::new(0.0, 0.0, 0.0);
const OPEN: DVec3 = DVec3::new(1.6, 0.0, 1.6);

#[test]
fn receivers_carry_the_engines_irradiance_and_follow_a_move() {
    let mut app = app(false, in_frame());
    let (_, cube, _) = room(&mut app, Vec3::ZERO);
    app.update();
    // The floor's one face and the cube's six.
    assert_eq!(assert_meshes_are_the_engines(&mut app), 7);
    let (under, open) = (floor_irradiance(&app, UNDER), floor_irradiance(&app, OPEN));
    assert!(
        open > 0.0 && under == 0.0,
        "umbra under the cube: {under} vs {open}"
    );
    assert!(app.world().resource::<ShadowDmStats>().vertices > 0);

    set_x(&mut app, cube, 1.2);
    app.update();
    assert_meshes_are_the_engines(&mut app);
    assert!(floor_irradiance(&app, UNDER) > 0.0, "the shadow moved off");
    assert_eq!(
        app.world().get::<Visibility>(cube),
        Some(&Visibility::Hidden),
        "the caster's own mesh is hidden: the receivers draw it"
    );
}

#[test]
fn a_drag_then_a_release_ends_equal_to_a_rebuild() {
    let mut app = app(false, ShadowDmSettings::default());
    let (_, cube, _) = room(&mut app, Vec3::ZERO);
    app.update();
    app.world_mut().entity_mut(cube).insert(Dragging);
    for k in 1..=20 {
        app.update();
        set_x(&mut app, cube, 0.05 * k as f32);
    }
    app.world_mut().entity_mut(cube).remove::<Dragging>();
    app.update();
    let dm = app.world_mut().resource_mut::<ShadowDm>();
    let dm = dm.into_inner();
    dm.app_mut().expect("an engine").complete_pending();
    app.update();
    assert_meshes_are_the_engines(&mut app);
    // The released mesh is the one a rebuild of the scene as it is now gives.
    let sw = shadow_world(&app);
    let rebuilt = shadow_dm::DiscontinuityMesh::build(&sw.scene, Default::default());
    for f in sw.scene.receivers() {
        let p = sw.scene.face(f).vertices[0] * 0.5 + sw.scene.face(f).vertices[2] * 0.5;
        assert_eq!(
            sw.dm.irradiance_at(f, p).to_bits(),
            rebuilt.irradiance_at(f, p).to_bits()
        );
    }
    let dm = app.world().resource::<ShadowDm>();
    let o = dm.object_of(cube).expect("the cube is an object");
    assert_eq!(dm.caster_of(o), Some(cube));
}

#[test]
fn a_light_moved_or_resized_updates_the_shadows() {
    let mut app = app(false, in_frame());
    let (_, _, light) = room(&mut app, Vec3::ZERO);
    app.update();
    // A point in the cube's penumbra.
    let edge = DVec3::new(0.6, 0.0, 0.0);
    let (open, before) = (floor_irradiance(&app, OPEN), floor_irradiance(&app, edge));
    app.world_mut().get_mut::<RectLight>(light).unwrap().width = 2.0;
    app.update();
    let l = shadow_world(&app).scene.light_desc(0);
    assert!(((l.vertices[0] - l.vertices[1]).length() - 2.0).abs() < 1e-6);
    // The same power over twice the area: half the radiance.
    let after = floor_irradiance(&app, edge);
    assert!(
        (after - before).abs() > 0.01 * open,
        "the penumbra changed: {before} -> {after}"
    );
    assert_meshes_are_the_engines(&mut app);
    // Moved 1.5 m along +x: the cube's shadow falls on its -x side, the +x side is lit.
    let (w0, e0) = (
        floor_irradiance(&app, DVec3::new(-0.7, 0.0, 0.0)),
        floor_irradiance(&app, DVec3::new(0.7, 0.0, 0.0)),
    );
    set_x(&mut app, light, 1.5);
    app.update();
    let (w1, e1) = (
        floor_irradiance(&app, DVec3::new(-0.7, 0.0, 0.0)),
        floor_irradiance(&app, DVec3::new(0.7, 0.0, 0.0)),
    );
    assert!(
        w1 < 0.5 * w0 && e1 > e0,
        "west {w0} -> {w1}, east {e0} -> {e1}"
    );
    assert_meshes_are_the_engines(&mut app);
}

#[test]
fn a_despawned_caster_takes_its_shadows_and_receivers_with_it() {
    let mut app = app(false, in_frame());
    let (_, cube, _) = room(&mut app, Vec3::ZERO);
    app.update();
    assert_eq!(floor_irradiance(&app, UNDER), 0.0);
    app.world_mut().despawn(cube);
    app.update();
    app.update();
    assert!(floor_irradiance(&app, UNDER) > 0.0, "no shadow left");
    assert_eq!(
        assert_meshes_are_the_engines(&mut app),
        1,
        "the floor alone"
    );
}

#[test]
fn bad_input_is_ignored_and_changes_nothing_else() {
    let mut app = app(false, in_frame());
    let (_, cube, light) = room(&mut app, Vec3::ZERO);
    app.update();
    let before = receivers(&mut app);
    // A caster with no triangles, a light of zero width, a NaN transform.
    let empty = app
        .world_mut()
        .resource_mut::<Assets<Mesh>>()
        .add(Mesh::new(
            bevy::mesh::PrimitiveTopology::TriangleList,
            Default::default(),
        ));
    let nothing = app
        .world_mut()
        .spawn((Mesh3d(empty), ShadowCaster::Movable))
        .id();
    app.world_mut().get_mut::<RectLight>(light).unwrap().width = 0.0;
    set_x(&mut app, cube, f32::NAN);
    for _ in 0..3 {
        app.update();
    }
    let after = receivers(&mut app);
    let key = |r: &Vec<(bevy_shadow_dm::Receiver, Vec<f32>, Vec<f32>)>| {
        let mut v: Vec<_> = r
            .iter()
            .map(|(r, e, _)| (r.face, e.iter().map(|x| x.to_bits()).collect::<Vec<_>>()))
            .collect();
        v.sort();
        v
    };
    assert_eq!(key(&before), key(&after), "nothing changed");
    assert_ne!(
        app.world().get::<Visibility>(nothing),
        Some(&Visibility::Hidden),
        "the ignored caster still draws itself"
    );
    // Good input again is followed.
    app.world_mut().get_mut::<RectLight>(light).unwrap().width = 1.0;
    set_x(&mut app, cube, 1.2);
    app.update();
    assert!(floor_irradiance(&app, UNDER) > 0.0);
    assert_meshes_are_the_engines(&mut app);
}
