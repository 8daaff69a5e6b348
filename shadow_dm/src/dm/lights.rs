//! Several lights (the design's "static construction, per light"): one discontinuity mesh per
//! light, each built and updated on the scene lit by that light alone, and per receiver the
//! overlay of their triangle meshes, valued with the sum of their values
//! ([`overlay`](crate::mesh::overlay)). A scene with one light has one mesh and no overlay:
//! it is built, updated and read exactly as before.

use std::time::Instant;

use glam::{DVec2, DVec3};
use rayon::prelude::*;

use super::receiver_result::ReceiverResult;
use super::stats::{DmStats, UpdateStats};
use super::{BuildProgress, Detail, DmOptions, LightMesh};
use crate::cells::dcel::CellId;
use crate::illum::refine::{Probe, RefineOptions, refine_with};
use crate::mesh::overlay::{Memo, Regions, Stamp, overlay};
use crate::model::{FaceId, ObjectId};
use crate::reference::exact::ExactReference;
use crate::scene::Scene;

/// One light's mesh.
#[derive(Clone)]
struct LightPart {
    /// The scene lit by this light alone; `None` where the scene has this one light only.
    view: Option<Scene>,
    mesh: LightMesh,
}

/// The discontinuity mesh of a scene, kept up to date as objects move: with several lights,
/// one mesh per light, and per receiving face the overlay of the lights' triangles with the
/// sum of their values. A clone is a snapshot (benchmarks time updates from one).
///
/// With several lights, a receiver's [`cells`](ReceiverResult::cells) and
/// [`edges`](ReceiverResult::edges) are those of the first light that reaches the face
/// ([`DiscontinuityMesh::light_receiver`] gives each light's); its triangles, positions and
/// values are every light's.
#[derive(Clone)]
pub struct DiscontinuityMesh {
    parts: Vec<LightPart>,
    /// With several lights, the overlaid receivers; empty with one.
    combined: Vec<ReceiverResult>,
    /// Per face, its index in `combined`.
    by_face: Vec<Option<u32>>,
    /// Per face, what its last overlay made (reused where a drag frame changes little).
    memos: Vec<Option<Memo>>,
    parallel: bool,
    /// With several lights, the refinement of the overlaid receivers (each light's own mesh
    /// is not refined: refinement follows the sum).
    refine: Option<RefineOptions>,
    /// With several lights, the refinement tolerance in force (absolute).
    refine_tolerance: Option<f64>,
    /// Counts and timings (with several lights, summed over the lights' meshes).
    pub stats: DmStats,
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
        // Under several lights each light's mesh stays the paper's tree for now: the overlay of
        // arranged meshes (their triangles cut by one another) gave long thin pieces near
        // contacts that refinement stops short of (15cubes_lights max_rel 5.8 %, against 4.3 %).
        let each = if scene.lights().len() == 1 {
            opts
        } else {
            DmOptions {
                refine: None,
                structure: super::Structure::Tree,
                ..opts
            }
        };
        let dm = DiscontinuityMesh::from_parts(scene, opts, progress, |s| {
            LightMesh::build_observed(s, each, progress)
        });
        progress.finish();
        (!progress.is_cancelled()).then_some(dm)
    }

    /// Builds the mesh with only the extremal boundaries (umbra and penumbra) of every
    /// shadow and no refinement: what a drag shows for the dragged object, for the whole
    /// scene. A method to compare with; updates keep it extremal.
    pub fn build_extremal_only(scene: &Scene, parallel: bool) -> DiscontinuityMesh {
        let opts = DmOptions {
            parallel,
            refine: None,
            ..Default::default()
        };
        DiscontinuityMesh::from_parts(scene, opts, &BuildProgress::default(), |s| {
            LightMesh::build_extremal_only(s, parallel)
        })
    }

    fn from_parts(
        scene: &Scene,
        opts: DmOptions,
        progress: &BuildProgress,
        build: impl Fn(&Scene) -> LightMesh,
    ) -> DiscontinuityMesh {
        let start = Instant::now();
        let parts: Vec<LightPart> = if scene.lights().len() == 1 {
            vec![LightPart {
                view: None,
                mesh: build(scene),
            }]
        } else {
            (0..scene.lights().len())
                .map(|i| {
                    let view = scene.light_view(i);
                    let mesh = build(&view);
                    LightPart {
                        view: Some(view),
                        mesh,
                    }
                })
                .collect()
        };
        let mut dm = DiscontinuityMesh {
            parts,
            combined: Vec::new(),
            by_face: Vec::new(),
            memos: Vec::new(),
            parallel: opts.parallel,
            refine: opts.refine,
            refine_tolerance: None,
            stats: DmStats::default(),
        };
        if progress.is_cancelled() {
            return dm; // incomplete: the caller drops it
        }
        let all: Vec<FaceId> = (0..scene.faces().len() as u32).map(FaceId).collect();
        let overlay = dm.combine(&all, true);
        dm.sum_stats();
        dm.stats.times.overlay = overlay;
        dm.refine_combined();
        if dm.parts.len() > 1 {
            dm.stats.times.total = start.elapsed();
        }
        dm
    }

    /// Builds the mesh afresh with the same options, for a scene changed in ways an update
    /// does not follow (a light moved, resized, added or removed: every shadow changes).
    /// Every face counts as changed.
    pub fn rebuild(&mut self, scene: &Scene) -> UpdateStats {
        let start = Instant::now();
        let n = scene.lights().len();
        if n == 1 && self.parts.len() == 1 && self.parts[0].view.is_none() {
            let st = self.parts[0].mesh.rebuild(scene);
            self.sum_stats();
            return st;
        }
        let template = self.parts[0].mesh.clone();
        let mut stats = UpdateStats::default();
        let mut parts = Vec::with_capacity(n);
        for i in 0..n {
            let mut mesh = self
                .parts
                .get(i)
                .map_or_else(|| template.clone(), |p| p.mesh.clone());
            let view = (n > 1).then(|| scene.light_view(i));
            merge_update(&mut stats, mesh.rebuild(view.as_ref().unwrap_or(scene)));
            parts.push(LightPart { view, mesh });
        }
        self.parts = parts;
        let all: Vec<FaceId> = (0..scene.faces().len() as u32).map(FaceId).collect();
        stats.times.overlay = self.combine(&all, true);
        self.sum_stats();
        self.stats.times.overlay = stats.times.overlay;
        let (probes, t) = self.refine_combined();
        stats.probes += probes;
        stats.times.refine += t;
        stats.changed = all;
        stats.time = start.elapsed();
        stats
    }

    /// Brings the mesh up to date after object `x` moved (its faces in `scene` are at their new
    /// place): for each light, the object leaves the tiling cube and comes back at its new
    /// place, and every receiver it shadowed before or shadows now, and its own faces, get
    /// their DM-trees rebuilt from their candidate occluders; with several lights, the
    /// changed receivers are overlaid again. With [`Detail::Extremal`] the object's shadows
    /// carry only their extremal boundaries and the receivers it touches are not refined;
    /// [`Detail::Full`] gives exactly what a build from scratch of the same scene would.
    pub fn update_object(&mut self, scene: &Scene, x: ObjectId, detail: Detail) -> UpdateStats {
        if self.parts.len() == 1 && self.parts[0].view.is_none() {
            let st = self.parts[0].mesh.update_object(scene, x, detail);
            self.stats = self.parts[0].mesh.stats;
            return st;
        }
        let start = Instant::now();
        let mut stats = UpdateStats::default();
        for p in &mut self.parts {
            let view = p.view.as_mut().expect("a light view");
            view.sync_view(scene, x);
            merge_update(&mut stats, p.mesh.update_object(view, x, detail));
        }
        stats.changed.sort();
        stats.changed.dedup();
        stats.times.overlay = self.combine(&stats.changed, false);
        self.sum_stats();
        if detail == Detail::Full {
            let (probes, t) = self.refine_combined();
            stats.probes += probes;
            stats.times.refine += t;
        }
        stats.time = start.elapsed();
        stats
    }

    /// Recomputes the overlaid receivers of `faces` (several lights only; `fresh`: after a
    /// build, every face). Receivers stay in face order, as one light's are, so that equal
    /// meshes hash equal whatever led to them.
    fn combine(&mut self, faces: &[FaceId], fresh: bool) -> std::time::Duration {
        let start = Instant::now();
        if fresh || self.parts.len() == 1 {
            self.combined.clear();
            self.by_face.clear();
            self.memos.clear();
        }
        if self.parts.len() == 1 {
            return Default::default();
        }
        let n = self
            .parts
            .iter()
            .map(|p| p.mesh.face_slots())
            .max()
            .unwrap_or(0);
        if self.by_face.len() < n {
            self.by_face.resize(n, None);
            self.memos.resize(n, None);
        }
        let (parts, memos) = (&self.parts, &self.memos);
        let refs = &references(parts);
        let one = |&f: &FaceId| {
            let memo = memos[f.0 as usize].as_ref();
            (f, combine_face(parts, refs, f, memo))
        };
        let results: Vec<(FaceId, Option<Combined>)> = if self.parallel {
            faces.par_iter().map(one).collect()
        } else {
            faces.iter().map(one).collect()
        };
        let mut reorder = false;
        let mut dropped = false;
        for (f, r) in results {
            let slot = self.by_face.get(f.0 as usize).copied().flatten();
            let r = r.map(|(r, memo)| {
                self.memos[f.0 as usize] = memo;
                r
            });
            if r.is_none() {
                self.memos[f.0 as usize] = None;
            }
            match (slot, r) {
                (Some(i), Some(r)) => self.combined[i as usize] = r,
                (None, Some(r)) => {
                    reorder = true;
                    self.combined.push(r);
                }
                (Some(_), None) => {
                    dropped = true;
                    self.by_face[f.0 as usize] = None;
                }
                (None, None) => {}
            }
        }
        if dropped {
            let by_face = &self.by_face;
            self.combined.retain(|r| {
                by_face
                    .get(r.face().0 as usize)
                    .copied()
                    .flatten()
                    .is_some()
            });
        }
        if reorder || dropped {
            self.combined.sort_by_key(|r| r.face());
            for (i, r) in self.combined.iter().enumerate() {
                self.by_face[r.face().0 as usize] = Some(i as u32);
            }
        }
        start.elapsed()
    }

    /// `stats` from the lights' meshes.
    fn sum_stats(&mut self) {
        self.stats = self.summed(|m| m.stats);
    }

    /// `each` of the one light's mesh; with several, summed over the lights' meshes, with the
    /// overlay's receivers and triangles.
    fn summed(&self, each: impl Fn(&LightMesh) -> DmStats) -> DmStats {
        if self.parts.len() == 1 {
            return each(&self.parts[0].mesh);
        }
        let mut s = DmStats::default();
        for p in &self.parts {
            s.add_light(&each(&p.mesh));
        }
        s.receivers = self.combined.len();
        s.triangles = self.combined.iter().map(|r| r.mesh.triangles.len()).sum();
        s
    }

    /// The number of lights (one mesh each).
    pub fn light_count(&self) -> usize {
        self.parts.len()
    }

    /// Every receiver of light `light`'s own mesh.
    pub(crate) fn light_receivers(&self, light: usize) -> &[ReceiverResult] {
        self.parts[light].mesh.receivers()
    }

    /// Light `light`'s own mesh of `face`, if that light reaches it.
    pub fn light_receiver(&self, light: usize, face: FaceId) -> Option<&ReceiverResult> {
        self.parts.get(light)?.mesh.receiver(face)
    }

    /// Whether drag frames keep the triangles and vertex values of the cells the dragged
    /// object's shadows do not change (on by default). Off, every frame triangulates and
    /// illuminates each receiver it touches whole; the meshes are the same bit for bit (for
    /// tests and measurements).
    pub fn set_drag_reuse(&mut self, on: bool) {
        for p in &mut self.parts {
            p.mesh.set_drag_reuse(on);
        }
    }

    /// Counts of the mesh as it is now (after updates): receivers, cells, vertices (of the
    /// discontinuity mesh and added by the refinement), triangles. With several lights the
    /// cells and vertices are summed over the lights' meshes, the receivers and triangles are
    /// the overlay's.
    pub fn stats_now(&self) -> DmStats {
        self.summed(LightMesh::stats_now)
    }

    /// A 64-bit FNV-1a hash of the mesh as it is: per receiver, its face, triangles, vertex
    /// positions and corner values, bit for bit. Equal meshes hash equal; a replay prints it to
    /// show that it is deterministic.
    pub fn content_hash(&self) -> u64 {
        super::hash_receivers(self.receivers())
    }

    /// Gets a drag of object `x` ready before it moves (at its grab): the bases its first
    /// frame would build (the receivers it shadows without it) are built now, so a worker can
    /// build them while the frames go on. The drag's frames are the same either way, bit for
    /// bit. Nothing if `x` is being dragged already or was removed. `UpdateStats::bases` says
    /// how long it took; nothing changes that a renderer shows.
    pub fn prepare_drag(&mut self, scene: &Scene, x: ObjectId) -> UpdateStats {
        let start = Instant::now();
        let mut stats = UpdateStats::default();
        for p in &mut self.parts {
            match p.view.as_mut() {
                Some(view) => {
                    view.sync_view(scene, x);
                    stats.bases += p.mesh.prepare_drag(view, x);
                }
                None => stats.bases += p.mesh.prepare_drag(scene, x),
            }
        }
        stats.time = start.elapsed();
        stats.times.total = stats.time;
        stats
    }

    /// A copy to run a full update on ([`DiscontinuityMesh::update_object`] with
    /// [`Detail::Full`], or [`DiscontinuityMesh::rebuild`]) elsewhere, a worker thread say:
    /// what only drag frames read (a drag's bases) is left out, so it costs less than a clone
    /// while an object is dragged; the update gives on it what it gives on `self`, bit for bit.
    /// Drag frames on the copy would rebuild their bases; [`DiscontinuityMesh::prepare_drag`]
    /// on it builds a drag's bases afresh.
    pub fn clone_for_full_update(&self) -> DiscontinuityMesh {
        DiscontinuityMesh {
            parts: self
                .parts
                .iter()
                .map(|p| LightPart {
                    view: p.view.clone(),
                    mesh: p.mesh.clone_for_full_update(),
                })
                .collect(),
            combined: self.combined.clone(),
            by_face: self.by_face.clone(),
            memos: self.memos.clone(),
            parallel: self.parallel,
            refine: self.refine,
            refine_tolerance: self.refine_tolerance,
            stats: self.stats,
        }
    }

    /// Receivers last built in extremal detail (a drag touched them): the next full update
    /// rebuilds and refines them. With several lights, the most any light's mesh has.
    pub fn provisional_receivers(&self) -> usize {
        self.parts
            .iter()
            .map(|p| p.mesh.provisional_receivers())
            .max()
            .unwrap_or(0)
    }

    /// What a drag in progress holds: (receivers with a saved tree, vertex values kept),
    /// summed over the lights.
    pub fn drag_memory(&self) -> (usize, usize) {
        self.parts.iter().fold((0, 0), |(a, b), p| {
            let (x, y) = p.mesh.drag_memory();
            (a + x, b + y)
        })
    }

    /// The result for a receiving face.
    pub fn receiver(&self, face: FaceId) -> Option<&ReceiverResult> {
        if self.parts.len() == 1 {
            return self.parts[0].mesh.receiver(face);
        }
        self.by_face
            .get(face.0 as usize)
            .copied()
            .flatten()
            .map(|i| &self.combined[i as usize])
    }

    /// The refinement tolerance in force (absolute), if the mesh is refined.
    pub fn refine_tolerance(&self) -> Option<f64> {
        if self.parts.len() == 1 {
            self.parts[0].mesh.refine_tolerance()
        } else {
            self.refine_tolerance
        }
    }

    /// Every receiver's result.
    pub fn receivers(&self) -> &[ReceiverResult] {
        if self.parts.len() == 1 {
            self.parts[0].mesh.receivers()
        } else {
            &self.combined
        }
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

/// An overlaid receiver and the memo of its overlay (none where one light reaches it).
type Combined = (ReceiverResult, Option<Memo>);

/// Face `f`'s receiver under every light that reaches it: the first one's as it is where it
/// is the only one, else the first one's cells with every one's cells overlaid, each corner's
/// value the sum of every light's value there (each from its own cell); with the overlay's
/// memo (`memo`: the last one's, whose unchanged regions it reuses).
fn combine_face(
    parts: &[LightPart],
    refs: &[ExactReference],
    f: FaceId,
    memo: Option<&Memo>,
) -> Option<Combined> {
    let lit: Vec<(usize, &ReceiverResult)> = parts
        .iter()
        .enumerate()
        .filter_map(|(i, p)| p.mesh.receiver(f).map(|r| (i, r)))
        .collect();
    let (&(_, base), others) = lit.split_first()?;
    if others.is_empty() {
        return Some((base.clone(), None));
    }
    let scene = refs[0].scene();
    let regions: Vec<Regions> = lit.iter().map(|(_, r)| stamped_regions(r, scene)).collect();
    let values: Vec<LightValues> = lit
        .iter()
        .map(|&(i, r)| LightValues::new(r, &refs[i]))
        .collect();
    // A contact's limit is taken towards the region's centre: a value depends on the point
    // and its region alone.
    let centres: Vec<Vec<DVec2>> = regions
        .iter()
        .map(|r| {
            r.polygons
                .iter()
                .map(|p| p.iter().copied().sum::<DVec2>() / p.len() as f64)
                .collect()
        })
        .collect();
    let value = |k: usize, region: u32, p: DVec2| {
        let i = region as usize;
        values[k].value(regions[k].cells[i], p, centres[k][i])
    };
    let layers: Vec<&Regions> = regions[1..].iter().collect();
    let d = &base.dm.dcel;
    let (mesh, memo) = overlay(
        d.positions(),
        d.cell_count(),
        (&regions[0], &layers),
        &value,
        memo,
    );
    let mut occluders: Vec<FaceId> = lit
        .iter()
        .flat_map(|(_, r)| r.occluders.iter().copied())
        .collect();
    occluders.sort();
    occluders.dedup();
    let r = ReceiverResult {
        dm: base.dm.clone(),
        mesh,
        occluders,
        refined_to: f64::INFINITY,
    };
    Some((r, Some(memo)))
}

/// A light's cells on a receiver as overlay regions, each stamped with what its values depend
/// on: its polygon, whether it is dark, its occluders and where they are, and its triangles
/// and their corner values.
fn stamped_regions(r: &ReceiverResult, scene: &Scene) -> Regions {
    let mut regions = Regions::of_dcel(&r.dm.dcel);
    for (i, &c) in regions.cells.iter().enumerate() {
        let mut h = Stamp(regions.stamps[i]);
        let cell = &r.dm.cells[c.0 as usize];
        h.eat(cell.is_dark() as u64);
        for o in &cell.occluders {
            h.eat(o.face.0 as u64);
            // Three corners fix where a rigid face is.
            for v in scene.face(o.face).vertices.iter().take(3) {
                h.eat(v.x.to_bits());
                h.eat(v.y.to_bits());
                h.eat(v.z.to_bits());
            }
        }
        for &t in &r.mesh.cell_triangles[c.0 as usize] {
            let (tri, vals) = (
                r.mesh.triangles[t as usize],
                r.mesh.corner_values[t as usize],
            );
            for k in 0..3 {
                let p = r.mesh.positions[tri[k] as usize];
                h.eat(p.x.to_bits());
                h.eat(p.y.to_bits());
                h.eat(vals[k].to_bits());
            }
        }
        regions.stamps[i] = h.0;
    }
    regions
}

/// One light's values on a receiver, for the overlay and its refinement: at a vertex of the
/// light's own mesh, the value its mesh shows there for the cell asked (so that what the
/// overlay shows depends only on the lights' meshes, bit for bit, whatever path built them);
/// elsewhere the exact value from the cell's occluder list, taken a hair inside the piece
/// where a face of the list touches the receiver at the point (a contact's one-sided limit).
struct LightValues<'a> {
    r: &'a ReceiverResult,
    reference: &'a ExactReference<'a>,
    /// The light's mesh vertices by position.
    ids: rustc_hash::FxHashMap<[u64; 2], u32>,
    scratch: std::cell::RefCell<crate::reference::exact::ReferenceScratch>,
    list: std::cell::RefCell<Vec<FaceId>>,
    /// Per cell of the light's mesh, the narrowest penumbra its faces cast.
    penumbra_width: Vec<f64>,
}

impl<'a> LightValues<'a> {
    fn new(r: &'a ReceiverResult, reference: &'a ExactReference<'a>) -> LightValues<'a> {
        let ids = r
            .mesh
            .positions
            .iter()
            .enumerate()
            .map(|(i, p)| ([p.x.to_bits(), p.y.to_bits()], i as u32))
            .collect();
        LightValues {
            r,
            reference,
            ids,
            scratch: Default::default(),
            list: Default::default(),
            penumbra_width: crate::illum::refine::penumbra_widths(&r.dm, reference.scene(), None),
        }
    }

    /// The value at `p` seen from `cell`, `inside` a point of the piece asked for.
    fn value(&self, cell: CellId, p: DVec2, inside: DVec2) -> f64 {
        let (dm, mesh) = (&self.r.dm, &self.r.mesh);
        let c = &dm.cells[cell.0 as usize];
        if c.is_dark() {
            return 0.0;
        }
        if let Some(&v) = self.ids.get(&[p.x.to_bits(), p.y.to_bits()]) {
            for &t in &mesh.cell_triangles[cell.0 as usize] {
                if let Some(k) = mesh.triangles[t as usize].iter().position(|&w| w == v) {
                    return mesh.corner_values[t as usize][k];
                }
            }
        }
        let scene = self.reference.scene();
        let x = dm.frame.to_3d(p);
        let eps = dm.eps() * crate::geom::tolerances::CONTACT_EPS;
        let touching = c
            .occluders
            .iter()
            .any(|o| scene.face(o.face).is_near(x, eps));
        let at = if touching {
            p + (inside - p) * crate::geom::tolerances::INSIDE_STEP
        } else {
            p
        };
        let mut list = self.list.borrow_mut();
        list.clear();
        list.extend(c.occluders.iter().map(|o| o.face));
        let sp = crate::reference::exact::SamplePoint {
            face: Some(dm.face),
            position: dm.frame.to_3d(at),
            normal: dm.frame.plane.normal,
        };
        let scratch = &mut self.scratch.borrow_mut();
        self.reference
            .irradiance_with_occluders_scratch(&sp, list.iter().copied(), scratch)
    }
}

/// The sum over the lights that reach a face of each one's value, each from its own cell at
/// the point probed: what the refinement of an overlaid receiver follows.
struct SumProbe<'a> {
    lights: Vec<LightValues<'a>>,
}

impl Probe for SumProbe<'_> {
    fn value(&self, _cell: CellId, p: DVec2, inside: DVec2) -> (f64, bool) {
        let e = self
            .lights
            .iter()
            .map(|l| l.value(l.r.dm.locate(inside), p, inside))
            .sum();
        (e, true)
    }

    fn is_dark(&self, _cell: CellId, inside: DVec2) -> bool {
        self.lights.iter().all(|l| {
            let dm = &l.r.dm;
            dm.cells[dm.locate(inside).0 as usize].is_dark()
        })
    }

    fn min_len(&self, _cell: CellId, inside: DVec2, receiver_min: f64) -> f64 {
        let w = self
            .lights
            .iter()
            .map(|l| l.penumbra_width[l.r.dm.locate(inside).0 as usize])
            .fold(f64::INFINITY, f64::min);
        crate::illum::refine::min_len_for(w, receiver_min)
    }
}

impl DiscontinuityMesh {
    /// Several lights: refines every overlaid receiver refined more coarsely than the
    /// tolerance asks, relative to the brightest discontinuity-mesh vertex of them all as they
    /// are now. Returns the values computed and the time it took.
    fn refine_combined(&mut self) -> (usize, std::time::Duration) {
        let Some(ropts) = self.refine.filter(|_| self.parts.len() > 1) else {
            return (0, Default::default());
        };
        let start = Instant::now();
        let (tol, coarse) = super::refinement::tolerances(&self.combined, &ropts);
        self.refine_tolerance = Some(tol);
        let parts = &self.parts;
        let refs = &references(parts);
        let one = |r: &mut ReceiverResult| -> usize {
            if r.refined_to <= coarse {
                return 0;
            }
            let f = r.face();
            let lights = parts
                .iter()
                .zip(refs)
                .filter_map(|(p, reference)| Some(LightValues::new(p.mesh.receiver(f)?, reference)))
                .collect();
            let probe = SumProbe { lights };
            let span = parts
                .iter()
                .zip(refs)
                .filter_map(|(p, reference)| {
                    let own = p.mesh.receiver(f)?;
                    crate::illum::refine::occluder_span(&own.dm, reference.scene())
                })
                .reduce(f64::max);
            let st = refine_with(&r.dm.frame.poly, span, &mut r.mesh, &probe, tol, &ropts);
            r.refined_to = tol;
            st.probes
        };
        let probes: usize = if self.parallel {
            self.combined.par_iter_mut().map(one).sum()
        } else {
            self.combined.iter_mut().map(one).sum()
        };
        let t = start.elapsed();
        self.stats.refinement_probes += probes;
        self.stats.times.refine += t;
        let dm_vertices: usize = self.combined.iter().map(|r| r.dm.dcel.vertex_count()).sum();
        let positions: usize = self.combined.iter().map(|r| r.mesh.positions.len()).sum();
        self.stats.refinement_vertices = positions - dm_vertices;
        self.stats.triangles = self.combined.iter().map(|r| r.mesh.triangles.len()).sum();
        (probes, t)
    }
}

/// Each light's reference (for clipping it by given occluders), on its view.
fn references(parts: &[LightPart]) -> Vec<ExactReference<'_>> {
    parts
        .iter()
        .map(|p| ExactReference::without_bvh(p.view.as_ref().expect("a light view")))
        .collect()
}

/// Adds one light's update to `to`.
fn merge_update(to: &mut UpdateStats, o: UpdateStats) {
    to.changed.extend(o.changed);
    to.receivers_rebuilt += o.receivers_rebuilt;
    to.vertices_relit += o.vertices_relit;
    to.probes += o.probes;
    to.times.accumulate(&o.times);
    to.times.order += o.times.order;
    to.times.total += o.times.total;
    to.bases += o.bases;
}

#[cfg(test)]
mod tests {
    use glam::DVec3;

    use super::*;
    use crate::model::desc::{LightDesc, ObjectDesc, SceneDesc};

    /// A floor, a tilted box over it, and `n` lights around above it, each tilted.
    pub(crate) fn lit_by(n: usize) -> Scene {
        let floor = ObjectDesc::square_floor(3.0);
        let cube = ObjectDesc::cuboid(
            "cube",
            DVec3::new(-0.5, 0.3, -0.4),
            DVec3::new(0.4, 0.9, 0.6),
        );
        let lights = (0..n)
            .map(|i| {
                let a = i as f64 * 2.1;
                let c = DVec3::new(1.3 * a.cos(), 2.0 + 0.2 * i as f64, 1.3 * a.sin());
                let u = DVec3::new(0.4, 0.05 * i as f64, 0.1);
                let v = DVec3::new(-0.1, 0.03, 0.3 + 0.05 * i as f64);
                LightDesc::rectangle(c, u, v, 1.0 + i as f64)
            })
            .collect();
        Scene::try_new(&SceneDesc {
            objects: vec![floor, cube],
            lights,
        })
        .unwrap()
    }

    fn area(r: &ReceiverResult) -> f64 {
        r.triangles()
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|v| r.positions()[v as usize]);
                0.5 * (b - a).perp_dot(c - a)
            })
            .sum()
    }

    #[test]
    fn every_receiver_of_several_lights_covers_its_face() {
        let s = lit_by(3);
        let dm = DiscontinuityMesh::build(&s, DmOptions::default());
        for r in dm.receivers() {
            let want = s.face(r.face()).area;
            let got = area(r);
            let neg = r
                .triangles()
                .iter()
                .filter(|t| {
                    let [a, b, c] = t.map(|v| r.positions()[v as usize]);
                    (b - a).perp_dot(c - a) <= 0.0
                })
                .count();
            assert!(
                (got - want).abs() < 1e-9 * want,
                "face {:?}: {got} vs {want}",
                r.face()
            );
            assert_eq!(
                neg,
                0,
                "face {:?}: {neg} triangles not counter-clockwise",
                r.face()
            );
        }
    }
}
