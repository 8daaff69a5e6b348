//! The scene as one of its lights lights it, borrowed: what that light's discontinuity mesh
//! reads. The faces, objects, bounds and tolerances are the scene's own (no copy); the light,
//! which faces it reaches and which objects it is clear of are that light's.

use glam::DVec3;

use super::Scene;
use crate::geom::tolerances::{ShadowTolerances, Tolerances};
use crate::model::{AreaLight, Face, FaceId, Object, ObjectId};

/// Scene `scene` under light `index` alone ([`Scene::light_view`]).
#[derive(Clone, Copy)]
pub(crate) struct LightView<'a> {
    scene: &'a Scene,
    index: usize,
}

impl<'a> LightView<'a> {
    pub(super) fn new(scene: &'a Scene, index: usize) -> LightView<'a> {
        LightView { scene, index }
    }

    /// The whole scene (every light).
    pub(crate) fn scene(&self) -> &'a Scene {
        self.scene
    }

    /// The light.
    pub(crate) fn light(&self) -> &'a AreaLight {
        &self.scene.lights[self.index]
    }

    /// The light, as the one light of this view.
    pub(crate) fn lights(&self) -> &'a [AreaLight] {
        std::slice::from_ref(self.light())
    }

    /// Whether the light is (at least partly) strictly in front of face `f`.
    pub(crate) fn receives(&self, f: FaceId) -> bool {
        self.scene.lit[self.index].receives[f.0 as usize]
    }

    /// The faces the light reaches.
    pub(crate) fn receivers(&self) -> impl Iterator<Item = FaceId> + 'a {
        let flags = &self.scene.lit[self.index].receives;
        (0..flags.len() as u32)
            .map(FaceId)
            .filter(|f| flags[f.0 as usize])
    }

    /// Whether the light lies outside object `o`'s bounding box: then, if the object is
    /// closed, its back faces block nothing its front faces do not.
    pub(crate) fn light_clear(&self, o: ObjectId) -> bool {
        self.scene.lit[self.index].clear[o.0 as usize]
    }

    /// Whether object `o`'s back faces (the light wholly behind them) may be dropped as
    /// occluders: it is closed and clear of the light.
    pub(crate) fn culls_back_faces(&self, o: ObjectId) -> bool {
        self.scene.object(o).closed && self.light_clear(o)
    }

    /// All faces ([`Scene::faces`]).
    pub(crate) fn faces(&self) -> &'a [Face] {
        self.scene.faces()
    }

    /// One face.
    pub(crate) fn face(&self, id: FaceId) -> &'a Face {
        self.scene.face(id)
    }

    /// One object.
    pub(crate) fn object(&self, id: ObjectId) -> &'a Object {
        self.scene.object(id)
    }

    /// The scene's tolerances.
    pub(crate) fn tolerances(&self) -> &'a Tolerances {
        self.scene.tolerances()
    }

    /// The scene's bounds (every light's included, so every light's mesh has the same
    /// scale-relative tolerances).
    pub(crate) fn bounds(&self) -> (DVec3, DVec3) {
        self.scene.bounds()
    }

    /// The scene's size.
    pub(crate) fn size(&self) -> f64 {
        self.scene.size()
    }

    /// The scene's shadow tolerances.
    pub(crate) fn shadow_tolerances(&self) -> ShadowTolerances {
        self.scene.shadow_tolerances()
    }

    /// The scene's scan-conversion tolerances.
    pub(crate) fn scan_tolerances(&self) -> ShadowTolerances {
        self.scene.scan_tolerances()
    }
}
