//! The systems: drag messages, spawns and despawns, the shadow system (transform changes into
//! incremental updates of the discontinuity mesh), and the vertex buffers.

use std::sync::Arc;

use bevy_ecs::message::Messages;
use bevy_ecs::prelude::*;
use shadow_dm::{Detail, FaceId, ObjectId, Scene, UpdateStats};

use super::components::*;
use super::pending::{
    AtSwap, Completion, PendingKind, PendingWork, ShadowBudget, drop_off_the_frame,
};
use crate::lit_mesh::{receiver_mesh, unlit_mesh};

/// Drag messages add and remove [`Dragging`]; a release is remembered for the shadow system.
/// Off the frame (see [`ShadowBudget`]), a grab starts building the drag's bases on the worker.
#[allow(clippy::too_many_arguments)]
pub fn drag_messages(
    mut commands: Commands,
    mut starts: MessageReader<DragStart>,
    mut ends: MessageReader<DragEnd>,
    draggable: Query<&ShadowObject, (With<Draggable>, Without<Static>)>,
    dragging: Query<(), With<Dragging>>,
    mut released: ResMut<Released>,
    mut frame: ResMut<ShadowFrame>,
    mut world: ResMut<ShadowWorld>,
    mut pending: ResMut<PendingWork>,
    budget: Res<ShadowBudget>,
) {
    for DragStart(e) in starts.read() {
        if let Ok(&ShadowObject(id)) = draggable.get(*e) {
            let already = dragging.get(*e).is_ok();
            commands.entity(*e).insert(Dragging);
            if already {
                // Grabbed again while dragged: the drag goes on as it was.
            } else if pending.kind() == Some(PendingKind::Object(id)) {
                // Grabbed again before its release completed: the release is cancelled and the
                // drag goes on from the bases it had.
                pending.settle(PendingKind::Object(id), &mut world, &mut frame);
            } else if budget.completion() != Completion::InFrame {
                pending.settle(PendingKind::Grab(id), &mut world, &mut frame);
                pending.start(&world, PendingKind::Grab(id), move |scene, dm| {
                    dm.prepare_drag(scene, id)
                });
            }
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

/// A spawn or despawn the scene accepted, as the worker repeats it on its copy of the scene
/// (off the frame) in the frame's order.
enum SceneOp {
    /// The object as inserted (a static one already where it stands), and where a movable one
    /// is placed after.
    Spawn(Box<shadow_dm::ObjectDesc>, Option<glam::DAffine3>),
    Despawn(ObjectId),
}

impl SceneOp {
    /// Does to `scene` what the frame did (or, off the frame, will do) and updates the mesh.
    fn apply(self, scene: &mut Scene, dm: &mut shadow_dm::DiscontinuityMesh) -> UpdateStats {
        let id = match self {
            SceneOp::Spawn(desc, place) => {
                let id = scene.try_insert_object(&desc).expect("a spawn checked");
                if let Some(t) = place {
                    scene.try_set_transform(id, t).expect("a transform checked");
                }
                id
            }
            SceneOp::Despawn(id) => {
                scene.remove_object(id).expect("a despawn checked");
                id
            }
        };
        dm.update_object(scene, id, Detail::Full)
    }
}

/// Spawns and despawns objects. In the frame (the [`ShadowBudget`]'s default) each is done and
/// its shadows updated in turn; off the frame, the spawned objects are put in the scene (hidden
/// until the work is swapped in: no buffers), the despawned stay in it (shown with their
/// shadows) until the swap takes them out, and the worker does the same on its copy.
#[allow(clippy::too_many_arguments)]
pub fn spawn_and_despawn(
    mut commands: Commands,
    mut spawns: MessageReader<SpawnObject>,
    mut despawns: MessageReader<DespawnObject>,
    objects: Query<&ShadowObject>,
    mut world: ResMut<ShadowWorld>,
    mut frame: ResMut<ShadowFrame>,
    mut pending: ResMut<PendingWork>,
    budget: Res<ShadowBudget>,
) {
    // Work under way for a despawned object is cancelled (and a grab's bases: the despawn
    // ends that drag), other work swapped in first; before a spawn, likewise.
    let despawned: Vec<Entity> = despawns.read().map(|d| d.0).collect();
    if despawned.is_empty() && spawns.is_empty() {
        return;
    }
    for e in &despawned {
        if let Ok(&ShadowObject(id)) = objects.get(*e) {
            pending.settle_ending(id, &mut world, &mut frame);
        }
    }
    if !spawns.is_empty() {
        pending.settle_new(&mut world, &mut frame);
    }
    let deferring = budget.completion() != Completion::InFrame;
    let before = deferring.then(|| world.scene.clone());
    // (The mesh is changed only in the frame: off it, it stays shared with no copy made.)
    let ShadowWorld { scene, dm, .. } = &mut *world;
    let mut ops = Vec::new();
    for s in spawns.read() {
        let Some((op, id)) = accept_spawn(scene, s, &mut frame) else {
            continue;
        };
        let mut ec = commands.spawn((ShadowObject(id), ObjectName(s.desc.name.clone())));
        if s.desc.is_static {
            ec.insert((Static, Transform::default()));
        } else {
            ec.insert((Draggable, s.transform));
        }
        if deferring {
            ops.push(op);
        } else {
            frame.record(
                Some(id),
                Arc::make_mut(dm).update_object(scene, id, Detail::Full),
            );
        }
    }
    let mut removing = Vec::new();
    for e in &despawned {
        let Ok(&ShadowObject(id)) = objects.get(*e) else {
            frame
                .rejected
                .push(format!("despawn: entity {e:?} is not a shadow object"));
            continue;
        };
        if scene.object(id).removed || removing.contains(&id) {
            let err = shadow_dm::TransformError::UnknownObject(id.0);
            frame.rejected.push(format!("despawn: {err}"));
            continue;
        }
        removing.push(id);
        commands.entity(*e).despawn();
        if deferring {
            ops.push(SceneOp::Despawn(id));
        } else {
            scene.remove_object(id).expect("checked");
            frame.record(
                Some(id),
                Arc::make_mut(dm).update_object(scene, id, Detail::Full),
            );
        }
    }
    if let Some(before) = before.filter(|_| !ops.is_empty()) {
        let spawned = ops
            .iter()
            .filter(|o| matches!(o, SceneOp::Spawn(..)))
            .count();
        let kind = PendingKind::SpawnDespawn {
            spawned: spawned as u32,
            despawned: (ops.len() - spawned) as u32,
        };
        let first_new = before.objects().len() as u32;
        let mut moved: Vec<ObjectId> = (first_new..scene.objects().len() as u32)
            .map(ObjectId)
            .collect();
        moved.extend(removing.iter().copied());
        let at_swap = AtSwap {
            remove: removing,
            moved,
        };
        pending.start_on(before, &world, kind, at_swap, move |scene, dm| {
            ops.into_iter().map(|op| op.apply(scene, dm)).collect()
        });
    }
}

/// Checks spawn `s` and puts its object in `scene` (a static one where it stands, a movable
/// one at rest and then moved to its transform); a spawn the scene refuses is logged in
/// `frame` and changes nothing.
fn accept_spawn(
    scene: &mut Scene,
    s: &SpawnObject,
    frame: &mut ShadowFrame,
) -> Option<(SceneOp, ObjectId)> {
    let t = s.transform.affine();
    if let Err(e) = shadow_dm::check_transform(&s.desc.name, &t) {
        frame.rejected.push(format!("spawn '{}': {e}", s.desc.name));
        return None;
    }
    // A static object cannot move later: it is built where it stands.
    let mut desc = s.desc.clone();
    let place = (!desc.is_static && t != glam::DAffine3::IDENTITY).then_some(t);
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
            return None;
        }
    };
    if let Some(t) = place {
        scene.try_set_transform(id, t).expect("transform checked");
    }
    Some((SceneOp::Spawn(Box::new(desc), place), id))
}

/// The shadow system: every object whose [`Transform`] changed is moved in the scene and the
/// mesh updated (extremal detail while [`Dragging`], full otherwise); released objects get
/// their full detail back, in the frame or off it as the [`ShadowBudget`] says (the frames
/// meanwhile show the drag's mesh). With drags pipelined
/// ([`ShadowBudget::with_drag_lag`]), a grabbed object's move starts its drag frame off the
/// frame, or joins the next one if one is under way. A transform the scene refuses (NaN, degenerate, a static
/// object) is logged in [`ShadowFrame::rejected`], changes nothing, and the component is set
/// back to where the object is.
#[allow(clippy::type_complexity, clippy::too_many_arguments)]
pub fn shadow_system(
    mut changed: Query<
        (Entity, &ShadowObject, &mut Transform, Option<&Dragging>),
        Changed<Transform>,
    >,
    objects: Query<(&ShadowObject, Option<&Dragging>)>,
    mut released: ResMut<Released>,
    mut world: ResMut<ShadowWorld>,
    mut frame: ResMut<ShadowFrame>,
    mut pending: ResMut<PendingWork>,
    budget: Res<ShadowBudget>,
) {
    let mut done = Vec::new();
    let deferring = budget.completion() != Completion::InFrame;
    for (e, &ShadowObject(id), mut t, dragging) in &mut changed {
        let was = world.scene.object(id).transform;
        if was == t.affine() {
            continue; // spawned, set back, or set to where it is
        }
        if let Err(err) = world.scene.try_set_transform(id, t.affine()) {
            frame.rejected.push(format!("move: {err}"));
            *t.bypass_change_detection() = Transform::from_affine(&was);
            continue;
        }
        let waits = dragging.is_some() && pending.defers_move(id, &budget);
        let pipelined = !waits && dragging.is_some() && budget.pipelines_drags();
        // Released in the frame it last moved, with drags pipelined: its shadows come with
        // its release, off the frame.
        let by_release = dragging.is_none() && budget.pipelines_drags() && released.0.contains(&e);
        if waits || pipelined || by_release {
            // Its faces follow it at once, lit as the mesh has them; its shadows come with
            // the drag frame that waits (for its bases, or for the one under way), with the
            // one started now, or with its release.
            if pipelined {
                pending.settle(PendingKind::Drag(id), &mut world, &mut frame);
            }
            if world.shadows_at.is_none() {
                world.shadows_at = Some((id, was));
            }
            frame.moved.push(id);
            if pipelined {
                pending.start_drag(&mut world, id);
            }
            continue;
        }
        pending.settle(PendingKind::Object(id), &mut world, &mut frame);
        // An object released in the frame it last moved moves as a drag frame; its full
        // detail comes with its release, off the frame.
        let detail = if dragging.is_some() || (deferring && released.0.contains(&e)) {
            Detail::Extremal
        } else {
            Detail::Full
        };
        let (scene, dm) = world.parts_mut();
        frame.record(Some(id), dm.update_object(scene, id, detail));
        if detail == Detail::Full {
            done.push(e);
        }
    }
    for e in std::mem::take(&mut released.0) {
        if done.contains(&e) {
            continue;
        }
        let Ok((&ShadowObject(id), None)) = objects.get(e) else {
            continue;
        };
        pending.settle_ending(id, &mut world, &mut frame);
        if budget.completion() == Completion::InFrame {
            let (scene, dm) = world.parts_mut();
            frame.record(None, dm.update_object(scene, id, Detail::Full));
        } else {
            pending.start(&world, PendingKind::Object(id), move |scene, dm| {
                dm.update_object(scene, id, Detail::Full)
            });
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
    mut pending: ResMut<PendingWork>,
    budget: Res<ShadowBudget>,
) {
    let scene = &mut world.scene;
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
    if !changed {
        return;
    }
    // A rebuild under way is cancelled (this one subsumes it); other work swapped in first.
    pending.settle(PendingKind::Lights, &mut world, &mut frame);
    if budget.completion() == Completion::InFrame {
        let (scene, dm) = world.parts_mut();
        let st = dm.rebuild(scene);
        frame.changed = st.changed.clone();
        frame.updates.push(st);
        frame.moved = (0..scene.objects().len() as u32).map(ObjectId).collect();
    } else {
        pending.start(&world, PendingKind::Lights, |scene, dm| dm.rebuild(scene));
    }
}

/// The end of the shadow updates: deferred work that is due (by the [`ShadowBudget`]) is
/// swapped in whole, and what is still pending is said in [`ShadowFrame::pending`].
pub fn complete_due_work(
    mut world: ResMut<ShadowWorld>,
    mut frame: ResMut<ShadowFrame>,
    mut pending: ResMut<PendingWork>,
    budget: Res<ShadowBudget>,
) {
    pending.end_frame(&budget, &mut world, &mut frame);
    frame.changed.sort();
    frame.changed.dedup();
    frame.moved.sort();
    frame.moved.dedup();
}

/// Starts the shadow frame: last frame's [`ShadowFrame`] is cleared.
pub fn begin_shadow_frame(mut frame: ResMut<ShadowFrame>, mut pending: ResMut<PendingWork>) {
    pending.begin_frame();
    frame.pending = None;
    frame.completed.clear();
    frame.cancelled = 0;
    frame.updates.clear();
    frame.changed.clear();
    frame.moved.clear();
    frame.rejected.clear();
    frame.shown.clear();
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

/// Rewrites face `f`'s buffers from the scene and mesh as they are now (its receiver's as
/// the worker made it, where work off the frame just completed).
fn refresh_face(world: &ShadowWorld, b: &mut VertexBuffers, pending: &mut PendingWork, f: FaceId) {
    let scene = &world.scene;
    let i = f.0 as usize;
    let lags = world
        .shadows_at
        .is_some_and(|(x, _)| scene.face(f).object == x);
    let new = match pending.take_prepared(f) {
        Some(made) => made.map(|m| world.placed(f, m)),
        None if lags => {
            let kept = b
                .unplaced
                .iter()
                .find(|(g, _)| *g == f)
                .map(|(_, m)| m.clone());
            let m = kept.or_else(|| {
                let m = world.dm.receiver(f).map(|r| receiver_mesh(scene, r))?;
                b.unplaced.push((f, m.clone()));
                Some(m)
            });
            m.map(|m| world.placed(f, m))
        }
        None => world.shown_mesh(f),
    };
    if let Some(old) = std::mem::replace(&mut b.receivers[i], new) {
        drop_off_the_frame(old);
    }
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
    mut pending: ResMut<PendingWork>,
) {
    let scene = &world.scene;
    let n = scene.faces().len();
    let first = buffers.receivers.is_empty() && n > 0;
    buffers.receivers.resize(n, None);
    buffers.unlit.resize(n, None);
    if first {
        for f in 0..n as u32 {
            refresh_face(&world, &mut buffers, &mut pending, FaceId(f));
        }
        pending.clear_prepared();
        return;
    }
    if !frame.updates.is_empty() || !frame.completed.is_empty() {
        buffers.unplaced.clear(); // the mesh changed
    }
    let mut faces = frame.changed.clone();
    for &o in &frame.moved {
        faces.extend(scene.object(o).face_ids());
    }
    faces.sort();
    faces.dedup();
    for f in faces {
        refresh_face(&world, &mut buffers, &mut pending, f);
    }
    pending.clear_prepared();
    buffers.dirty.sort();
    buffers.dirty.dedup();
}
