//! Components, messages and resources of the shadow system.

use bevy_ecs::prelude::*;
use glam::{DAffine3, DQuat, DVec3};
use shadow_dm::{DiscontinuityMesh, FaceId, ObjectDesc, ObjectId, Scene, UpdateStats};

use crate::scene_io::ExportMesh;

/// Where an object is, relative to its rest position (f64).
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// Translation.
    pub translation: DVec3,
    /// Rotation.
    pub rotation: DQuat,
    /// Scale.
    pub scale: DVec3,
}

impl Default for Transform {
    fn default() -> Self {
        Transform {
            translation: DVec3::ZERO,
            rotation: DQuat::IDENTITY,
            scale: DVec3::ONE,
        }
    }
}

impl Transform {
    /// A translation.
    pub fn from_translation(t: DVec3) -> Transform {
        Transform {
            translation: t,
            ..Default::default()
        }
    }

    /// The transform of an affine map without shear (the scene's transforms are made of
    /// these).
    pub fn from_affine(a: &DAffine3) -> Transform {
        let (scale, rotation, translation) = a.to_scale_rotation_translation();
        Transform {
            translation,
            rotation,
            scale,
        }
    }

    /// As an affine map.
    pub fn affine(&self) -> DAffine3 {
        DAffine3::from_scale_rotation_translation(self.scale, self.rotation, self.translation)
    }
}

/// Links an entity to its object in the shadow scene.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShadowObject(pub ObjectId);

/// The object's name.
#[derive(Component, Clone, Debug, PartialEq, Eq)]
pub struct ObjectName(pub String);

/// The object can be dragged.
#[derive(Component, Clone, Copy, Debug, Default)]
pub struct Draggable;

/// The object is being dragged: its shadows carry only extremal edges until it is released.
#[derive(Component, Clone, Copy, Debug, Default)]
pub struct Dragging;

/// The object never moves (room parts).
#[derive(Component, Clone, Copy, Debug, Default)]
pub struct Static;

/// An area light entity (one per light of the scene, with its [`LightIndex`]). Changing it
/// (moved, resized, dimmed) replaces that light of the scene and rebuilds the mesh.
#[derive(Component, Clone, Debug, PartialEq)]
pub struct AreaLight(pub shadow_dm::LightDesc);

/// Which of the scene's lights an [`AreaLight`] entity is (the scene's order).
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct LightIndex(pub usize);

/// Start dragging an entity.
#[derive(Message, Clone, Copy, Debug)]
pub struct DragStart(pub Entity);

/// Release a dragged entity: its full shadows and refinement come back.
#[derive(Message, Clone, Copy, Debug)]
pub struct DragEnd(pub Entity);

/// Add an object to the scene (its faces at rest, placed by `transform`).
#[derive(Message, Clone, Debug)]
pub struct SpawnObject {
    /// The object.
    pub desc: ObjectDesc,
    /// Where.
    pub transform: Transform,
}

/// Take an object out of the scene (its entity is despawned).
#[derive(Message, Clone, Copy, Debug)]
pub struct DespawnObject(pub Entity);

/// The shadow scene and its discontinuity mesh.
#[derive(Resource)]
pub struct ShadowWorld {
    /// The scene (objects at their current transforms).
    pub scene: Scene,
    /// Its mesh, shared with work off the frame while it copies what it needs (on its own
    /// thread: the frame copies nothing); [`ShadowWorld::dm_mut`] to change it.
    pub dm: std::sync::Arc<DiscontinuityMesh>,
    /// An object the mesh shows at another place than the scene's (a grabbed object whose
    /// drag frame is under way off the frame), and its transform there: its own faces'
    /// buffers are moved from there to where it is, lit as the mesh has them.
    pub shadows_at: Option<(ObjectId, glam::DAffine3)>,
}

impl ShadowWorld {
    /// The scene and `dm` (the mesh, for `dm.update_object(scene, ..)` and the like).
    pub fn new(scene: Scene, dm: DiscontinuityMesh) -> ShadowWorld {
        ShadowWorld {
            scene,
            dm: std::sync::Arc::new(dm),
            shadows_at: None,
        }
    }

    /// The scene, and the mesh to change. Work off the frame is settled before anything
    /// changes the mesh, so it is no longer shared then (else it is copied first).
    pub fn parts_mut(&mut self) -> (&mut Scene, &mut DiscontinuityMesh) {
        (&mut self.scene, std::sync::Arc::make_mut(&mut self.dm))
    }

    /// The mesh to change (see [`ShadowWorld::parts_mut`]).
    pub fn dm_mut(&mut self) -> &mut DiscontinuityMesh {
        std::sync::Arc::make_mut(&mut self.dm)
    }

    /// The scene the mesh was made for: the scene, with the object of
    /// [`ShadowWorld::shadows_at`] where the mesh has it (what a score of the mesh against
    /// `E*` at the place it was computed for takes).
    pub fn scene_of_mesh(&self) -> std::borrow::Cow<'_, Scene> {
        match self.shadows_at {
            Some((x, at)) if self.scene.object(x).transform != at => {
                let mut s = self.scene.clone();
                s.try_set_transform(x, at)
                    .expect("a transform the scene had");
                std::borrow::Cow::Owned(s)
            }
            _ => std::borrow::Cow::Borrowed(&self.scene),
        }
    }

    /// The irradiance a frame shows at `p` on face `f` (as the scene has it now): the mesh's,
    /// at the same point of the face where the mesh has it (see [`ShadowWorld::placed`]).
    pub fn shown_irradiance(&self, f: FaceId, p: DVec3) -> f64 {
        let q = match self.shadows_at {
            Some((x, at)) if self.scene.face(f).object == x => {
                (at * self.scene.object(x).transform.inverse()).transform_point3(p)
            }
            _ => p,
        };
        self.dm.irradiance_at(f, q)
    }

    /// Face `f`'s lit triangles as a frame shows them (its vertex buffer): its receiver's
    /// mesh, placed where the face is (see [`ShadowWorld::placed`]).
    pub fn shown_mesh(&self, f: FaceId) -> Option<ExportMesh> {
        let r = self.dm.receiver(f)?;
        Some(self.placed(f, crate::lit_mesh::receiver_mesh(&self.scene, r)))
    }

    /// `m`, face `f`'s mesh as the mesh has it, moved to where the scene has the face: for
    /// the object of [`ShadowWorld::shadows_at`], from its transform there (lit as the mesh
    /// has it); as it is for any other face.
    pub fn placed(&self, f: FaceId, mut m: ExportMesh) -> ExportMesh {
        let Some((x, at)) = self.shadows_at else {
            return m;
        };
        let now = self.scene.object(x).transform;
        if self.scene.face(f).object != x || now == at {
            return m;
        }
        let to = now * at.inverse();
        for p in &mut m.positions {
            let q = to.transform_point3(DVec3::from(p.map(f64::from)));
            *p = q.as_vec3().to_array();
        }
        // A face is flat: every normal is its plane's, as it is now.
        let n = self.scene.face(f).plane.normal.as_vec3().to_array();
        m.normals.fill(n);
        m.polygon = crate::lit_mesh::face_polygon(&self.scene, f);
        m
    }
}

/// What the shadow system did in the last frame.
#[derive(Resource, Clone, Debug, Default)]
pub struct ShadowFrame {
    /// One entry per object update.
    pub updates: Vec<UpdateStats>,
    /// Receivers whose mesh changed.
    pub changed: Vec<FaceId>,
    /// Objects moved, spawned or despawned (all of them when the light changed): their faces
    /// moved, those that receive no light included.
    pub moved: Vec<ObjectId>,
    /// Requests refused (with why); the scene and its mesh stayed as they were.
    pub rejected: Vec<String>,
    /// Work under way off the frame after this frame's updates (see
    /// [`ShadowBudget`](super::pending::ShadowBudget)): its receivers show their last complete
    /// mesh meanwhile.
    pub pending: Option<super::pending::PendingInfo>,
    /// Deferred work swapped in this frame (its updates are in `updates`, its receivers in
    /// `changed`).
    pub completed: Vec<super::pending::CompletedInfo>,
    /// Deferred work cancelled this frame (a newer update of the same thing subsumed it).
    pub cancelled: usize,
    /// Objects whose shadows this frame starts to show at a newer place.
    pub shown: Vec<Shown>,
}

/// An object whose shadows a frame starts to show at a newer place.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shown {
    /// The object.
    pub object: ObjectId,
    /// How many frames ago the object was there (0: an update in this frame; `k` for work
    /// off the frame swapped in `k` frames after it started).
    pub frames_ago: u32,
    /// By its release's full update (else by a drag frame or a move's update).
    pub release: bool,
}

impl ShadowFrame {
    /// Records an update of object `moved` (its faces' buffers are rewritten), or of no
    /// object in particular: the receivers it changed, and its stats.
    pub(crate) fn record(&mut self, moved: Option<ObjectId>, st: shadow_dm::UpdateStats) {
        self.changed.extend(st.changed.iter().copied());
        self.updates.push(st);
        self.moved.extend(moved);
        self.shown.extend(moved.map(|object| Shown {
            object,
            frames_ago: 0,
            release: false,
        }));
    }

    /// Vertices illuminated this frame.
    pub fn vertices_relit(&self) -> usize {
        self.updates.iter().map(|u| u.vertices_relit).sum()
    }
}

/// CPU-side vertex buffers, one per receiving face: position, normal and irradiance per
/// vertex, triangles; and which were rewritten since the renderer last looked, so that it
/// uploads only those. Faces that receive no light (turned away from it, or behind its plane)
/// get a buffer too, with irradiance 0, so that a renderer can draw the whole scene from here.
#[derive(Resource, Clone, Debug, Default)]
pub struct VertexBuffers {
    /// Per face (indexed by face id): its buffer, if it receives light.
    pub receivers: Vec<Option<ExportMesh>>,
    /// Per face: its polygon (irradiance 0) if it belongs to an object in the scene but
    /// receives no light.
    pub unlit: Vec<Option<ExportMesh>>,
    /// Faces whose buffer (either kind) was rewritten or dropped since the last
    /// [`VertexBuffers::take_dirty`] (sorted, each once; all of them at startup).
    pub dirty: Vec<FaceId>,
    /// The lit meshes of the faces of the object whose shadows lag behind it
    /// ([`ShadowWorld::shadows_at`]) as the mesh has them, kept while the mesh does not
    /// change: each frame places them where the object is without making them again.
    pub(super) unplaced: Vec<(FaceId, ExportMesh)>,
}

impl VertexBuffers {
    /// The faces whose buffer changed since the last call; a renderer uploads these.
    pub fn take_dirty(&mut self) -> Vec<FaceId> {
        std::mem::take(&mut self.dirty)
    }

    /// The buffer of face `f`, of either kind.
    pub fn face(&self, f: FaceId) -> Option<&ExportMesh> {
        let i = f.0 as usize;
        self.receivers
            .get(i)
            .and_then(Option::as_ref)
            .or_else(|| self.unlit.get(i).and_then(Option::as_ref))
    }

    /// Triangles in the receivers' buffers.
    pub fn triangles(&self) -> usize {
        self.receivers
            .iter()
            .flatten()
            .map(|m| m.indices.len() / 3)
            .sum()
    }
}
