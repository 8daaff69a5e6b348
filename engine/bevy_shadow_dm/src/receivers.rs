//! The receivers' meshes follow the engine's vertex buffers: one Bevy mesh per face, rewritten
//! only when its buffer changed.

use std::collections::HashMap;
use std::time::Instant;

use bevy::prelude::*;
use engine::prelude::{ShadowWorld, VertexBuffers};
use shadow_dm::FaceId;

use crate::convert::receiver_mesh;
use crate::{Receiver, ShadowDm, ShadowDmStats};

/// The receiver entities, by face, with their mesh and its vertex count.
#[derive(Resource, Default)]
pub(crate) struct Receivers {
    by_face: HashMap<FaceId, (Entity, Handle<Mesh>, usize, Entity)>,
    /// Frames the shown shadows of a dragged caster have lagged behind it.
    lag: u32,
}

/// Rewrites the receiver meshes whose buffer changed, spawns those of new faces and despawns
/// those of faces gone.
pub(crate) fn receivers(
    mut dm: ResMut<ShadowDm>,
    mut state: ResMut<Receivers>,
    mut stats: ResMut<ShadowDmStats>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut commands: Commands,
) {
    let t0 = Instant::now();
    let state = &mut *state;
    if dm.rebuilt {
        for (_, (e, _, _, _)) in state.by_face.drain() {
            if let Ok(mut ec) = commands.get_entity(e) {
                ec.despawn();
            }
        }
    }
    let mut written = 0;
    let dirty = match dm.app_mut() {
        Some(app) => app.world.resource_mut::<VertexBuffers>().take_dirty(),
        None => Vec::new(),
    };
    for f in dirty {
        let Some(app) = dm.app() else { break };
        let buffer = app
            .world
            .resource::<VertexBuffers>()
            .face(f)
            .map(receiver_mesh);
        let sw = app.world.resource::<ShadowWorld>();
        let owner = (f.0 as usize) < sw.scene.faces().len();
        let caster = owner
            .then(|| dm.caster_of(sw.scene.face(f).object))
            .flatten();
        let material = caster.and_then(|c| dm.material_of(c));
        match (buffer, caster, material) {
            (Some(mesh), Some(caster), Some(material)) => {
                let n = mesh.count_vertices();
                let receiver = Receiver { caster, face: f };
                match state.by_face.get_mut(&f) {
                    Some((e, handle, count, owner)) => {
                        if let Some(mut m) = meshes.get_mut(handle.id()) {
                            *m = mesh;
                        }
                        *count = n;
                        if *owner != caster {
                            // The face id now belongs to another caster.
                            *owner = caster;
                            commands
                                .entity(*e)
                                .insert((receiver, MeshMaterial3d(material)));
                        }
                    }
                    None => {
                        let handle = meshes.add(mesh);
                        let e = commands
                            .spawn((
                                Mesh3d(handle.clone()),
                                MeshMaterial3d(material),
                                Transform::IDENTITY,
                                receiver,
                            ))
                            .id();
                        state.by_face.insert(f, (e, handle, n, caster));
                    }
                }
                written += 1;
            }
            _ => {
                if let Some((e, _, _, _)) = state.by_face.remove(&f)
                    && let Ok(mut ec) = commands.get_entity(e)
                {
                    ec.despawn();
                }
            }
        }
    }
    state.lag = dm.app().map_or(0, |app| lag(app, state.lag));
    stats.meshes_written = written;
    stats.lag_frames = state.lag;
    stats.vertices = state.by_face.values().map(|v| v.2).sum();
    stats.time += t0.elapsed();
}

/// Frames between the place where a dragged caster's shadows are shown and the frame: the
/// shown drag frame's age when one is swapped in, one more each frame it stays; 0 when the
/// shadows are shown where the caster is.
fn lag(app: &engine::prelude::ShadowApp, last: u32) -> u32 {
    let sw = app.world.resource::<ShadowWorld>();
    let Some((x, at)) = sw.shadows_at else {
        return 0;
    };
    if sw.scene.object(x).transform == at {
        return 0;
    }
    let frame = app.world.resource::<engine::prelude::ShadowFrame>();
    match frame.shown.iter().find(|s| s.object == x) {
        Some(s) => s.frames_ago,
        None => last + 1,
    }
}

impl Receivers {
    /// Each receiver's face and mesh.
    pub(crate) fn meshes(&self) -> impl Iterator<Item = (FaceId, &Handle<Mesh>)> {
        self.by_face.iter().map(|(f, (_, h, _, _))| (*f, h))
    }
}
