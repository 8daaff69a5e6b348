//! The systems: drag messages, spawns and despawns, the shadow system (transform changes into
//! incremental updates of the discontinuity mesh), and the vertex buffers.

use bevy_ecs::message::Messages;
use bevy_ecs::prelude::*;
use shadow_dm::{Detail, FaceId, ObjectId, Scene};

use super::components::*;
use crate::lit_mesh::{receiver_mesh, unlit_mesh};

/// Drag messages add and remove [`Dragging`]; a release is remembered for the shadow system.
pub fn drag_messages(
    mut commands: Commands,
    mut starts: MessageReader<DragStart>,
    mut ends: MessageReader<DragEnd>,
    draggable: Query<(), (With<Draggable>, Without<Static>)>,
    dragging: Query<(), With<Dragging>>,
    mut released: ResMut<Released>,
    mut frame: ResMut<ShadowFrame>,
) {
    for DragStart(e) in starts.read() {
        if draggable.get(*e).is_ok() {
            commands.entity(*e).insert(Dragging);
        } else {
            frame
                .rejected
                .push(format!("drag start: entity {e:?} is not draggable"));
        }
    }
    for DragEnd(e) in ends.read() {
        if dragging.get(*e).is_ok() {
            commands.entity(*e).remove::<Dragging>();
            released.0.push(*e);
        } else {
            frame
                .rejected
                .push(format!("drag end: entity {e:?} is not being dragged"));
        }
    }
}

/// Entities released this frame (their full detail comes back in the shadow system).
#[derive(Resource, Clone, Debug, Default)]
pub struct Released(pub Vec<Entity>);

/// Spawns and despawns objects.
pub fn spawn_and_despawn(
    mut commands: Commands,
    mut spawns: MessageReader<SpawnObject>,
    mut despawns: MessageReader<DespawnObject>,
    objects: Query<&ShadowObject>,
    mut world: ResMut<ShadowWorld>,
    mut frame: ResMut<ShadowFrame>,
) {
    let ShadowWorld { scene, dm } = &mut *world;
    for s in spawns.read() {
        let t = s.transform.affine();
        if let Err(e) = shadow_dm::check_transform(&s.desc.name, &t) {
            frame.rejected.push(format!("spawn '{}': {e}", s.desc.name));
            continue;
        }
        // A static object cannot move later: it is built where it stands.
        let mut desc = s.desc.clone();
        let place_after = !desc.is_static && t != glam::DAffine3::IDENTITY;
        if desc.is_static {
            for f in &mut desc.faces {
                for v in &mut f.vertices {
                    *v = t.transform_point3(*v);
                }
            }
        }
        let id = match scene.try_insert_object(&desc) {
            Ok(id) => id,
            Err(e) => {
                frame.rejected.push(format!("spawn '{}': {e}", s.desc.name));
                continue;
            }
        };
        if place_after {
            scene.try_set_transform(id, t).expect("transform checked");
        }
        let st = dm.update_object(scene, id, Detail::Full);
        frame.changed.extend(st.changed.iter().copied());
        frame.updates.push(st);
        frame.moved.push(id);
        let placed = if desc.is_static {
            Transform::default()
        } else {
            s.transform
        };
        let mut ec = commands.spawn((ShadowObject(id), ObjectName(s.desc.name.clone()), placed));
        if s.desc.is_static {
            ec.insert(Static);
        } else {
            ec.insert(Draggable);
        }
    }
    for DespawnObject(e) in despawns.read() {
        let Ok(&ShadowObject(id)) = objects.get(*e) else {
            frame
                .rejected
                .push(format!("despawn: entity {e:?} is not a shadow object"));
            continue;
        };
        if let Err(err) = scene.remove_object(id) {
            frame.rejected.push(format!("despawn: {err}"));
            continue;
        }
        let st = dm.update_object(scene, id, Detail::Full);
        frame.changed.extend(st.changed.iter().copied());
        frame.updates.push(st);
        frame.moved.push(id);
        commands.entity(*e).despawn();
    }
}

/// The shadow system: every object whose [`Transform`] changed is moved in the scene and the
/// mesh updated (extremal detail while [`Dragging`], full otherwise); released objects get
/// their full detail back. A transform the scene refuses (NaN, degenerate, a static object) is
/// logged in [`ShadowFrame::rejected`], changes nothing, and the component is set back to
/// where the object is.
#[allow(clippy::type_complexity)]
pub fn shadow_system(
    mut changed: Query<
        (Entity, &ShadowObject, &mut Transform, Option<&Dragging>),
        Changed<Transform>,
    >,
    objects: Query<(&ShadowObject, Option<&Dragging>)>,
    mut released: ResMut<Released>,
    mut world: ResMut<ShadowWorld>,
    mut frame: ResMut<ShadowFrame>,
) {
    let ShadowWorld { scene, dm } = &mut *world;
    let mut done = Vec::new();
    for (e, &ShadowObject(id), mut t, dragging) in &mut changed {
        if scene.object(id).transform == t.affine() {
            continue; // spawned, set back, or set to where it is
        }
        if let Err(err) = scene.try_set_transform(id, t.affine()) {
            frame.rejected.push(format!("move: {err}"));
            *t.bypass_change_detection() = Transform::from_affine(&scene.object(id).transform);
            continue;
        }
        let detail = if dragging.is_some() {
            Detail::Extremal
        } else {
            Detail::Full
        };
        let st = dm.update_object(scene, id, detail);
        frame.changed.extend(st.changed.iter().copied());
        frame.updates.push(st);
        frame.moved.push(id);
        if detail == Detail::Full {
            done.push(e);
        }
    }
    for e in std::mem::take(&mut released.0) {
        if done.contains(&e) {
            continue;
        }
        if let Ok((&ShadowObject(id), dragging)) = objects.get(e)
            && dragging.is_none()
        {
            let st = dm.update_object(scene, id, Detail::Full);
            frame.changed.extend(st.changed.iter().copied());
            frame.updates.push(st);
        }
    }
    frame.changed.sort();
    frame.changed.dedup();
    frame.moved.sort();
    frame.moved.dedup();
}

/// A changed [`AreaLight`] replaces its light of the scene (by its [`LightIndex`]); the mesh
/// is rebuilt once for all the lights changed in a frame (every shadow changes). A light the
/// scene refuses (degenerate, not planar, radiance not positive, no such index) is logged in
/// [`ShadowFrame::rejected`], changes nothing, and the component is set back.
pub fn light_system(
    mut lights: Query<(&mut AreaLight, &LightIndex), Changed<AreaLight>>,
    mut world: ResMut<ShadowWorld>,
    mut frame: ResMut<ShadowFrame>,
) {
    let ShadowWorld { scene, dm } = &mut *world;
    let mut changed = false;
    for (mut light, &LightIndex(i)) in &mut lights {
        let Some(now) = (i < scene.lights().len()).then(|| scene.light_desc(i)) else {
            frame
                .rejected
                .push(format!("light {i}: the scene has no such light"));
            continue;
        };
        if light.0 == now {
            continue;
        }
        if let Err(err) = scene.try_set_light(i, &light.0) {
            frame.rejected.push(format!("light: {err}"));
            light.bypass_change_detection().0 = now;
            continue;
        }
        changed = true;
    }
    if changed {
        let st = dm.rebuild(scene);
        frame.changed = st.changed.clone();
        frame.updates.push(st);
        frame.moved = (0..scene.objects().len() as u32).map(ObjectId).collect();
    }
}

/// Starts the shadow frame: last frame's [`ShadowFrame`] is cleared.
pub fn begin_shadow_frame(mut frame: ResMut<ShadowFrame>) {
    frame.updates.clear();
    frame.changed.clear();
    frame.moved.clear();
    frame.rejected.clear();
}

/// Advances the shadow system's message queues (a message lives two frames, and every reader
/// sees it once).
pub fn update_shadow_messages(
    mut a: ResMut<Messages<DragStart>>,
    mut b: ResMut<Messages<DragEnd>>,
    mut c: ResMut<Messages<SpawnObject>>,
    mut d: ResMut<Messages<DespawnObject>>,
) {
    a.update();
    b.update();
    c.update();
    d.update();
}

/// Rewrites face `f`'s buffers from the scene and mesh as they are now.
fn refresh_face(
    scene: &Scene,
    dm: &shadow_dm::DiscontinuityMesh,
    b: &mut VertexBuffers,
    f: FaceId,
) {
    let i = f.0 as usize;
    b.receivers[i] = dm.receiver(f).map(|r| receiver_mesh(scene, r));
    let live = !scene.object(scene.face(f).object).removed;
    b.unlit[i] = (b.receivers[i].is_none() && live).then(|| unlit_mesh(scene, f));
    b.dirty.push(f);
}

/// Rewrites the vertex buffers of the receivers that changed this frame, and of every face of
/// the objects that moved, and marks them dirty; the first time, fills them all.
pub fn vertex_buffers(
    world: Res<ShadowWorld>,
    frame: Res<ShadowFrame>,
    mut buffers: ResMut<VertexBuffers>,
) {
    let ShadowWorld { scene, dm } = &*world;
    let n = scene.faces().len();
    let first = buffers.receivers.is_empty() && n > 0;
    buffers.receivers.resize(n, None);
    buffers.unlit.resize(n, None);
    if first {
        for f in 0..n as u32 {
            refresh_face(scene, dm, &mut buffers, FaceId(f));
        }
        return;
    }
    for &f in &frame.changed {
        refresh_face(scene, dm, &mut buffers, f);
    }
    for &o in &frame.moved {
        let obj = scene.object(o);
        for f in obj.first_face..obj.first_face + obj.face_count {
            refresh_face(scene, dm, &mut buffers, FaceId(f));
        }
    }
    buffers.dirty.sort();
    buffers.dirty.dedup();
}
