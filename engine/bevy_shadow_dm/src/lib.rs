#![doc = include_str!("../README.md")]

mod convert;
mod material;
pub mod offscreen;
mod receivers;
pub mod score;
mod sync;

use std::time::Duration;

use bevy::asset::embedded_asset;
use bevy::pbr::MaterialPlugin;
use bevy::prelude::*;
use bevy::transform::TransformSystems;
use engine::prelude::{Completion, ShadowBudget};
use shadow_dm::{DmOptions, FaceId};

pub use material::{ExactDiffuse, ExactMaterial};
pub use sync::ShadowDm;

/// An entity whose `Mesh3d` casts and receives exact shadows. Its triangles are merged into
/// convex faces (as the engine's glTF loader merges them) and its `GlobalTransform` is
/// followed; the plugin draws its faces with the exact irradiance ([`Receiver`] entities) and
/// hides the entity's own mesh.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ShadowCaster {
    /// It never moves (room parts): a move is refused.
    Static,
    /// It can be moved and dragged.
    #[default]
    Movable,
}

/// While on a movable [`ShadowCaster`], it is being dragged: its shadows carry drag detail
/// (extremal edges, drag frames off the frame under the budget); full detail when it goes.
#[derive(Component, Clone, Copy, Debug, Default)]
pub struct Dragging;

/// A convex polygon emitting light from its front side (its vertices counter-clockwise seen
/// from there, in the entity's local space), for lights other than a `RectLight`. Bevy does
/// not shade with it: only the exact term does.
#[derive(Component, Clone, Debug)]
#[require(Transform)]
pub struct ShadowLight {
    /// The corners, local.
    pub vertices: Vec<Vec3>,
    /// Radiance (cd/m² when Bevy's exposure is to apply as to its lights).
    pub radiance: f32,
    /// Colour.
    pub color: Color,
}

/// A mesh the plugin keeps: one face of a caster, with its exact irradiance per vertex.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq)]
pub struct Receiver {
    /// The caster the face belongs to.
    pub caster: Entity,
    /// The face, in the engine's scene.
    pub face: FaceId,
}

/// How the shadow system runs: the mesh's options and its budget a frame. By default 2 ms a
/// frame, releases and light changes completed off the frame when done, drag frames pipelined
/// (the newest completed one shown, never waited for).
#[derive(Resource, Clone, Debug)]
pub struct ShadowDmSettings {
    /// The mesh's options.
    pub options: DmOptions,
    /// The budget.
    pub budget: ShadowBudget,
}

impl Default for ShadowDmSettings {
    fn default() -> Self {
        let budget = ShadowBudget::new(2.0, Completion::WhenDone)
            .expect("a valid budget")
            .with_drag_lag(1);
        ShadowDmSettings {
            options: DmOptions::default(),
            budget,
        }
    }
}

/// What the plugin did in the last frame.
#[derive(Resource, Clone, Debug, Default)]
pub struct ShadowDmStats {
    /// Time in the plugin's systems (the shadow system's frame and the receivers' meshes).
    pub time: Duration,
    /// Receiver meshes rewritten.
    pub meshes_written: usize,
    /// Vertices in all receiver meshes.
    pub vertices: usize,
    /// Frames the shown shadows of a dragged caster lag behind it (0 when none lags).
    pub lag_frames: u32,
}

/// Where the plugin's systems run: in `PostUpdate`, after transforms are propagated.
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ShadowDmSystems {
    /// Casters and lights into the shadow system, and its frame.
    Sync,
    /// The receivers' meshes follow.
    Receivers,
}

/// Exact soft shadows for `RectLight`s and [`ShadowLight`]s on [`ShadowCaster`]s.
pub struct ShadowDmPlugin;

impl Plugin for ShadowDmPlugin {
    fn build(&self, app: &mut App) {
        embedded_asset!(app, "exact_diffuse.wesl");
        app.add_plugins(MaterialPlugin::<ExactMaterial>::default())
            .init_resource::<ShadowDmSettings>()
            .init_resource::<ShadowDmStats>()
            .init_resource::<ShadowDm>()
            .init_resource::<receivers::Receivers>()
            .configure_sets(
                PostUpdate,
                (ShadowDmSystems::Sync, ShadowDmSystems::Receivers)
                    .chain()
                    .after(TransformSystems::Propagate),
            )
            .add_systems(PostUpdate, sync::sync.in_set(ShadowDmSystems::Sync))
            .add_systems(
                PostUpdate,
                receivers::receivers.in_set(ShadowDmSystems::Receivers),
            );
    }
}

/// The exact irradiance per vertex of a [`Receiver`]'s mesh (the red channel of its vertex
/// colour, as the plugin writes it), if it has one.
pub fn irradiance(mesh: &Mesh) -> Option<Vec<f32>> {
    match mesh.try_attribute(Mesh::ATTRIBUTE_COLOR).ok()? {
        bevy::mesh::VertexAttributeValues::Float32x4(c) => Some(c.iter().map(|c| c[0]).collect()),
        _ => None,
    }
}
