//! The discontinuity mesh of a scene under any number of lights (the design's "static
//! construction, per light"): one [`LightMesh`] per light, each built and updated on the
//! scene's view for that light ([`Scene::light_view`], borrowed: no copy of the faces), and
//! per receiving face what a renderer shows: the one light's mesh where one light reaches it
//! and that mesh is refined, else the overlay of every light's cells valued with the sum of
//! their values and refined against it ([`combine`](super::combine)).

use std::time::Instant;

use glam::DVec3;

use super::combine::{Combined, combine_face, refine_overlaid};
use super::receiver_result::ReceiverResult;
use super::stats::{DmStats, MeshCounts, UpdateStats};
use super::{BuildProgress, Detail, DmOptions, LightMesh, Structure};
use crate::illum::refine::RefineOptions;
use crate::mesh::overlay::Memo;
use crate::model::{FaceId, ObjectId};
use crate::scene::Scene;

/// What a face shows.
#[derive(Clone)]
enum Shown {
    /// No light reaches it.
    Nothing,
    /// Light `k`'s own mesh of it, as it is.
    Own(u32),
    /// The overlay of the lights that reach it, with what its next overlay may reuse.
    Overlay(Box<ReceiverResult>, Option<Memo>),
}

/// The discontinuity mesh of a scene, kept up to date as objects move: one mesh per light,
/// and per receiving face the overlay of the lights that reach it, with the sum of their
/// values (under one light, its mesh as it is). A clone is a snapshot (benchmarks time
/// updates from one).
///
/// Where several lights reach a face, its [`cells`](ReceiverResult::cells) and
/// [`edges`](ReceiverResult::edges) are those of the first of them
/// ([`DiscontinuityMesh::light_receiver`] gives each light's); its triangles, positions and
/// values are every light's.
#[derive(Clone)]
pub struct DiscontinuityMesh {
    /// One mesh per light, in the scene's order.
    lights: Vec<LightMesh>,
    /// Per face, what it shows.
    shown: Vec<Shown>,
    /// How many faces show something.
    shown_count: usize,
    parallel: bool,
    /// The overlay's refinement, where the lights' own meshes are not refined (several
    /// lights: refinement follows the sum).
    overlay_refine: Option<RefineOptions>,
    /// The overlay's refinement tolerance in force (absolute).
    overlay_tolerance: Option<f64>,
    /// What the last build or rebuild did.
    stats: DmStats,
}

/// The options of each light's mesh for `lights` lights, and the overlay's refinement. One
/// light: its mesh is refined and shown as it is. Several: each light's mesh is the paper's
/// tree, unrefined, and the overlay is refined against the sum (the overlay of arranged
/// meshes, their triangles cut by one another, gave long thin pieces near contacts that
/// refinement stops short of: 15cubes_lights max_rel 5.8 % against 4.3 %).
fn light_options(opts: DmOptions, lights: usize) -> (DmOptions, Option<RefineOptions>) {
    if lights == 1 {
        return (opts, None);
    }
    let each = DmOptions {
        refine: None,
        structure: Structure::Tree,
        ..opts
    };
    (each, opts.refine)
}

impl DiscontinuityMesh {
    /// Builds the mesh of every receiving face, for every light.
    pub fn build(scene: &Scene, opts: DmOptions) -> DiscontinuityMesh {
        DiscontinuityMesh::build_observed(scene, opts, &BuildProgress::default())
            .expect("nothing cancels this build")
    }

    /// As [`DiscontinuityMesh::build`], reporting each receiver meshed and refined to
    /// `progress`, which another thread may read (a progress bar) or cancel (the scene has
    /// outgrown the machine): then `None`, as soon as the build notices (between receivers,
    /// and between the occluders merged into one).
    pub fn build_observed(
        scene: &Scene,
        opts: DmOptions,
        progress: &BuildProgress,
    ) -> Option<DiscontinuityMesh> {
        let (each, overlay_refine) = light_options(opts, scene.lights().len());
        let dm = DiscontinuityMesh::from_lights(scene, opts.parallel, overlay_refine, |v| {
            LightMesh::build_observed(v, each, progress)
        });
        progress.finish();
        (!progress.is_cancelled()).then_some(dm)
    }

    /// Builds the mesh with only the extremal boundaries (umbra and penumbra) of every
    /// shadow and no refinement: what a drag shows for the dragged object, for the whole
    /// scene. A method to compare with; updates keep it extremal.
    pub fn build_extremal_only(scene: &Scene, parallel: bool) -> DiscontinuityMesh {
        DiscontinuityMesh::from_lights(scene, parallel, None, |v| {
            LightMesh::build_extremal_only(v, parallel)
        })
    }

    fn from_lights(
        scene: &Scene,
        parallel: bool,
        overlay_refine: Option<RefineOptions>,
        build: impl Fn(&crate::scene::LightView<'_>) -> LightMesh,
    ) -> DiscontinuityMesh {
        let start = Instant::now();
        let lights = (0..scene.lights().len())
            .map(|k| build(&scene.light_view(k)))
            .collect();
        let mut dm = DiscontinuityMesh {
            lights,
            shown: Vec::new(),
            shown_count: 0,
            parallel,
            overlay_refine,
            overlay_tolerance: None,
            stats: DmStats::default(),
        };
        let all: Vec<FaceId> = (0..scene.faces().len() as u32).map(FaceId).collect();
        let overlay = dm.combine(scene, &all);
        dm.stats = dm.summed_stats();
        dm.stats.times.overlay = overlay;
        dm.refine_overlay(scene);
        dm.stats.times.total = start.elapsed();
        dm
    }

    /// Builds the mesh afresh with the same options, for a scene changed in ways an update
    /// does not follow (a light moved, resized, added or removed: every shadow changes).
    /// Every face counts as changed.
    pub fn rebuild(&mut self, scene: &Scene) -> UpdateStats {
        let start = Instant::now();
        let template = self.lights[0].clone();
        let mut stats = UpdateStats::default();
        let mut lights = Vec::with_capacity(scene.lights().len());
        for k in 0..scene.lights().len() {
            let mut mesh = self.lights.get(k).unwrap_or(&template).clone();
            stats.add_light(mesh.rebuild(&scene.light_view(k)));
            lights.push(mesh);
        }
        self.lights = lights;
        let all: Vec<FaceId> = (0..scene.faces().len() as u32).map(FaceId).collect();
        self.shown.clear();
        self.shown_count = 0;
        stats.times.overlay = self.combine(scene, &all);
        self.stats = self.summed_stats();
        self.stats.times.overlay = stats.times.overlay;
        let (probes, t) = self.refine_overlay(scene);
        stats.probes += probes;
        stats.times.refine += t;
        stats.changed = all;
        stats.time = start.elapsed();
        stats
    }

    /// Brings the mesh up to date after object `x` moved (its faces in `scene` are at their new
    /// place): for each light, the object leaves the tiling cube and comes back at its new
    /// place, and every receiver it shadowed before or shadows now, and its own faces, get
    /// their cells rebuilt from their candidate occluders; the changed receivers reached by
    /// several lights are overlaid again. With [`Detail::Extremal`] the object's shadows
    /// carry only their extremal boundaries and the receivers it touches are not refined;
    /// [`Detail::Full`] gives exactly what a build from scratch of the same scene would.
    pub fn update_object(&mut self, scene: &Scene, x: ObjectId, detail: Detail) -> UpdateStats {
        let start = Instant::now();
        let mut stats = UpdateStats::default();
        for (k, mesh) in self.lights.iter_mut().enumerate() {
            stats.add_light(mesh.update_object(&scene.light_view(k), x, detail));
        }
        stats.changed.sort();
        stats.changed.dedup();
        stats.times.overlay = self.combine(scene, &stats.changed);
        if detail == Detail::Full {
            let (probes, t) = self.refine_overlay(scene);
            stats.probes += probes;
            stats.times.refine += t;
        }
        stats.time = start.elapsed();
        stats
    }

    /// Gets a drag of object `x` ready before it moves (at its grab): the bases its first
    /// frame would build (the receivers it shadows without it) are built now, so a worker can
    /// build them while the frames go on. The drag's frames are the same either way, bit for
    /// bit. Nothing if `x` is being dragged already or was removed. `UpdateStats::bases` says
    /// how long it took; nothing changes that a renderer shows.
    pub fn prepare_drag(&mut self, scene: &Scene, x: ObjectId) -> UpdateStats {
        let start = Instant::now();
        let mut stats = UpdateStats::default();
        for (k, mesh) in self.lights.iter_mut().enumerate() {
            stats.bases += mesh.prepare_drag(&scene.light_view(k), x);
        }
        stats.time = start.elapsed();
        stats.times.total = stats.time;
        stats
    }

    /// Recomputes what `faces` show (in any order; the receivers are read in face order
    /// whatever led to them, so that equal meshes hash equal). Returns the time it took.
    fn combine(&mut self, scene: &Scene, faces: &[FaceId]) -> std::time::Duration {
        let start = Instant::now();
        let slots = self
            .lights
            .iter()
            .map(|m| m.face_slots())
            .max()
            .unwrap_or(0);
        if self.shown.len() < slots {
            self.shown.resize(slots, Shown::Nothing);
        }
        let (lights, shown) = (&self.lights, &self.shown);
        let refined = self.overlay_refine.is_none();
        let refs = &super::combine::references(scene, lights);
        let one = |&f: &FaceId| -> (FaceId, Shown) {
            let lit: Vec<u32> = (0..lights.len() as u32)
                .filter(|&k| lights[k as usize].receiver(f).is_some())
                .collect();
            let s = match lit[..] {
                [] => Shown::Nothing,
                [k] if refined => Shown::Own(k),
                _ => {
                    let memo = match &shown[f.0 as usize] {
                        Shown::Overlay(_, m) => m.as_ref(),
                        _ => None,
                    };
                    let (r, memo): Combined = combine_face(lights, refs, f, memo);
                    Shown::Overlay(Box::new(r), memo)
                }
            };
            (f, s)
        };
        let results: Vec<(FaceId, Shown)> = if self.parallel {
            use rayon::prelude::*;
            faces.par_iter().map(one).collect()
        } else {
            faces.iter().map(one).collect()
        };
        for (f, s) in results {
            let slot = &mut self.shown[f.0 as usize];
            self.shown_count += !matches!(s, Shown::Nothing) as usize;
            self.shown_count -= !matches!(slot, Shown::Nothing) as usize;
            *slot = s;
        }
        start.elapsed()
    }

    /// Refines every overlaid receiver refined more coarsely than the overlay's tolerance
    /// asks (relative to the brightest vertex of them all as they are now). Returns the
    /// values computed and the time it took.
    fn refine_overlay(&mut self, scene: &Scene) -> (usize, std::time::Duration) {
        let Some(ropts) = self.overlay_refine else {
            return (0, Default::default());
        };
        let start = Instant::now();
        let mut overlaid: Vec<&mut ReceiverResult> = self
            .shown
            .iter_mut()
            .filter_map(|s| match s {
                Shown::Overlay(r, _) => Some(&mut **r),
                _ => None,
            })
            .collect();
        let (tol, probes) =
            refine_overlaid(&mut overlaid, &self.lights, scene, &ropts, self.parallel);
        self.overlay_tolerance = Some(tol);
        let t = start.elapsed();
        self.stats.refinement_probes += probes;
        self.stats.times.refine += t;
        let dm_vertices: usize = overlaid.iter().map(|r| r.dm.dcel.vertex_count()).sum();
        let positions: usize = overlaid.iter().map(|r| r.mesh.positions.len()).sum();
        self.stats.refinement_vertices = positions - dm_vertices;
        self.stats.triangles = self.receivers().map(|r| r.mesh.triangles.len()).sum();
        (probes, t)
    }

    /// The lights' build counts and times summed, with the receivers and triangles shown.
    fn summed_stats(&self) -> DmStats {
        let mut s = DmStats::default();
        for m in &self.lights {
            s.add_light(&m.stats);
        }
        s.receivers = self.shown_count;
        s.triangles = self.receivers().map(|r| r.mesh.triangles.len()).sum();
        s
    }

    /// What the last build or [`DiscontinuityMesh::rebuild`] did: its phase times and
    /// counts, summed over the lights (the receivers and triangles are those shown). Updates
    /// leave it alone; [`DiscontinuityMesh::counts`] counts the mesh as it is.
    pub fn build_stats(&self) -> &DmStats {
        &self.stats
    }

    /// Counts of the mesh as it is now (after updates).
    pub fn counts(&self) -> MeshCounts {
        let mut c = MeshCounts {
            receivers: self.shown_count,
            ..Default::default()
        };
        for m in &self.lights {
            c.add_light(&m.counts());
        }
        c.triangles = 0;
        c.refinement_vertices = 0;
        for r in self.receivers() {
            c.triangles += r.mesh.triangles.len();
            c.refinement_vertices += r.mesh.positions.len() - r.dm.dcel.vertex_count();
        }
        c
    }

    /// The number of lights (one mesh each).
    pub fn light_count(&self) -> usize {
        self.lights.len()
    }

    /// Every receiver of light `light`'s own mesh.
    pub(crate) fn light_receivers(&self, light: usize) -> &[ReceiverResult] {
        self.lights[light].receivers()
    }

    /// Light `light`'s own mesh of `face`, if that light reaches it.
    pub fn light_receiver(&self, light: usize, face: FaceId) -> Option<&ReceiverResult> {
        self.lights.get(light)?.receiver(face)
    }

    /// Whether drag frames keep the triangles and vertex values of the cells the dragged
    /// object's shadows do not change (on by default). Off, every frame triangulates and
    /// illuminates each receiver it touches whole; the meshes are the same bit for bit (the
    /// tests hold them so).
    #[cfg(test)]
    pub(crate) fn set_drag_reuse(&mut self, on: bool) {
        for m in &mut self.lights {
            m.set_drag_reuse(on);
        }
    }

    /// A 64-bit FNV-1a hash of the mesh as it is: per receiver, its face, triangles, vertex
    /// positions and corner values, bit for bit. Equal meshes hash equal; a replay prints it to
    /// show that it is deterministic.
    pub fn content_hash(&self) -> u64 {
        super::hash_receivers(self.receivers())
    }

    /// A copy to run a full update on ([`DiscontinuityMesh::update_object`] with
    /// [`Detail::Full`], or [`DiscontinuityMesh::rebuild`]) elsewhere, a worker thread say:
    /// what only drag frames read (a drag's bases) is left out, so it costs less than a clone
    /// while an object is dragged; the update gives on it what it gives on `self`, bit for bit.
    /// Drag frames on the copy would rebuild their bases; [`DiscontinuityMesh::prepare_drag`]
    /// on it builds a drag's bases afresh.
    pub fn clone_for_full_update(&self) -> DiscontinuityMesh {
        DiscontinuityMesh {
            lights: self
                .lights
                .iter()
                .map(|m| m.clone_for_full_update())
                .collect(),
            shown: self.shown.clone(),
            shown_count: self.shown_count,
            parallel: self.parallel,
            overlay_refine: self.overlay_refine,
            overlay_tolerance: self.overlay_tolerance,
            stats: self.stats,
        }
    }

    /// Receivers last built in extremal detail (a drag touched them): the next full update
    /// rebuilds and refines them. With several lights, the most any light's mesh has.
    pub fn provisional_receivers(&self) -> usize {
        self.lights
            .iter()
            .map(|m| m.provisional_receivers())
            .max()
            .unwrap_or(0)
    }

    /// The result for a receiving face.
    pub fn receiver(&self, face: FaceId) -> Option<&ReceiverResult> {
        match self.shown.get(face.0 as usize)? {
            Shown::Nothing => None,
            Shown::Own(k) => self.lights[*k as usize].receiver(face),
            Shown::Overlay(r, _) => Some(r),
        }
    }

    /// Every receiver's result, in face order.
    pub fn receivers(&self) -> impl Iterator<Item = &ReceiverResult> + '_ {
        (0..self.shown.len() as u32).filter_map(|f| self.receiver(FaceId(f)))
    }

    /// How many faces have a result ([`DiscontinuityMesh::receivers`]).
    pub fn receiver_count(&self) -> usize {
        self.shown_count
    }

    /// The refinement tolerance in force (absolute), if the mesh is refined.
    pub fn refine_tolerance(&self) -> Option<f64> {
        self.overlay_tolerance
            .or_else(|| self.lights.iter().find_map(|m| m.refine_tolerance()))
    }

    /// The irradiance the mesh shows at `x` on `face` (linear interpolation over its
    /// triangles, every light's); 0 for a face that receives nothing.
    pub fn irradiance_at(&self, face: FaceId, x: DVec3) -> f64 {
        let Some(r) = self.receiver(face) else {
            return 0.0;
        };
        let p = r.dm.frame.to_2d(x);
        let cell = r.dm.locate(p);
        r.mesh.interpolate(cell, p)
    }
}
