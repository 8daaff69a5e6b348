//! Building the discontinuity mesh of a static scene (the paper's Section 3), with the phase
//! timings of its Table 1.

use std::time::{Duration, Instant};

use glam::DVec3;
use rayon::prelude::*;

use crate::dmtree::receiver::ReceiverDm;
use crate::dmtree::single::SingleTree;
use crate::illum::{IllumStats, ValueCache};
use crate::mesh::refine::{RefineOptions, RefineStats, refine_cached};
use crate::mesh::triangles::ReceiverMesh;
use crate::model::{FaceId, ObjectId};
use crate::order::bsp::{LightSide, OrderingBsp, light_side};
use crate::reference::exact::ExactReference;
use crate::scene::Scene;
use crate::tiling::cube::{TilingCube, TilingStats};
use crate::volumes::frame::ReceiverFrame;
use crate::volumes::shadow::{ShadowTolerances, contact_segments, single_shadow};

/// Time spent in each phase (summed over threads).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PhaseTimes {
    /// The ordering BSP (the paper counts it under "misc").
    pub order: Duration,
    /// Shadow volumes (the EV planes and their traces).
    pub make_svs: Duration,
    /// Broad phase: finding candidate (occluder, receiver) pairs.
    pub add_to_tc: Duration,
    /// Single DM-trees.
    pub single_dm: Duration,
    /// Merging into receivers' trees.
    pub merge_dms: Duration,
    /// Triangulating the cells.
    pub mesh: Duration,
    /// Vertex illumination.
    pub illuminate: Duration,
    /// Refinement.
    pub refine: Duration,
    /// Wall-clock total.
    pub total: Duration,
}

impl PhaseTimes {
    /// Adds `o`'s per-receiver phases (not the ordering, nor the total).
    fn accumulate(&mut self, o: &PhaseTimes) {
        self.make_svs += o.make_svs;
        self.add_to_tc += o.add_to_tc;
        self.single_dm += o.single_dm;
        self.merge_dms += o.merge_dms;
        self.mesh += o.mesh;
        self.illuminate += o.illuminate;
        self.refine += o.refine;
    }
}

impl DmStats {
    fn add(&mut self, p: &Partial) {
        self.times.accumulate(&p.times);
        self.refinement_vertices += p.refined.vertices;
        self.refinement_probes += p.refined.probes;
        self.pairs_examined += p.examined;
        self.pairs_interacting += p.interacting;
        self.cells += p.result.dm.dcel.cell_count() - 1;
        self.dm_vertices += p.illum.vertices;
        self.triangles += p.result.mesh.triangles.len();
        self.illum.vertices += p.illum.vertices;
        self.illum.lit += p.illum.lit;
        self.illum.dark += p.illum.dark;
        self.illum.comparisons += p.illum.comparisons;
    }
}

/// Counts for a build.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DmStats {
    /// Receiving faces.
    pub receivers: usize,
    /// Fragments in the ordering BSP.
    pub order_fragments: usize,
    /// Offending fragments left unordered (in priority cycles).
    pub order_cycles: usize,
    /// Offending fragments in cells too crowded for a priority graph.
    pub order_unordered: usize,
    /// The tiling cube's counts.
    pub tiling: TilingStats,
    /// (occluder, receiver) pairs examined.
    pub pairs_examined: usize,
    /// Pairs whose penumbra meets the receiver.
    pub pairs_interacting: usize,
    /// Cells.
    pub cells: usize,
    /// Mesh vertices made by the discontinuity mesh.
    pub dm_vertices: usize,
    /// Mesh vertices added by refinement.
    pub refinement_vertices: usize,
    /// Exact evaluations made by refinement's probes.
    pub refinement_probes: usize,
    /// Triangles.
    pub triangles: usize,
    /// Vertex illumination counts.
    pub illum: IllumStats,
    /// Timings.
    pub times: PhaseTimes,
}

/// One receiver's result.
#[derive(Clone, Debug)]
pub struct ReceiverResult {
    /// Its DM-tree and cells.
    pub dm: ReceiverDm,
    /// Its triangles and corner values.
    pub mesh: ReceiverMesh,
    /// The faces whose shadows were merged into it (those whose penumbra meets it).
    pub occluders: Vec<FaceId>,
    /// The refinement tolerance its mesh was refined to (infinite: not refined).
    pub refined_to: f64,
}

impl ReceiverResult {
    /// The brightest corner value at a vertex of the discontinuity mesh (refinement's vertices
    /// left out, so that it does not depend on how far the mesh was refined).
    pub fn dm_vertex_max(&self) -> f64 {
        let n = self.dm.dcel.vertex_count() as u32;
        self.mesh
            .triangles
            .iter()
            .zip(&self.mesh.corner_values)
            .flat_map(|(t, c)| (0..3).filter(move |&k| t[k] < n).map(move |k| c[k]))
            .fold(0.0, f64::max)
    }
}

/// Build options.
#[derive(Clone, Copy, Debug)]
pub struct DmOptions {
    /// Use all threads (over receivers).
    pub parallel: bool,
    /// Refinement (`None`: the discontinuity mesh only).
    pub refine: Option<RefineOptions>,
}

impl Default for DmOptions {
    fn default() -> Self {
        DmOptions {
            parallel: true,
            refine: Some(RefineOptions::default()),
        }
    }
}

/// How much of a moved object's shadows to build.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Detail {
    /// Only the extremal boundaries (penumbra and umbra) of its shadows, and no refinement of
    /// the receivers it touches: for frames of a drag.
    Extremal,
    /// Everything, refined: the static mesh.
    Full,
}

/// What one incremental update did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct UpdateStats {
    /// The receiving faces whose mesh changed (rebuilt, added or dropped).
    pub changed: Vec<FaceId>,
    /// Receivers whose DM-tree was rebuilt.
    pub receivers_rebuilt: usize,
    /// Vertices illuminated (values computed, not found in a value cache).
    pub vertices_relit: usize,
    /// Exact values computed to probe the refinement (not found in a value cache).
    pub probes: usize,
    /// Time per phase, summed over threads: shadow volumes, single trees, merges, meshes,
    /// illumination, refinement; `order` holds the building of a drag's base trees (each
    /// touched receiver's tree without the dragged object, once per drag and receiver).
    pub times: PhaseTimes,
    /// Wall-clock time.
    pub time: Duration,
}

/// The discontinuity mesh of a scene, kept up to date as objects move. A clone is a snapshot
/// (benchmarks time updates from one).
#[derive(Clone)]
pub struct DiscontinuityMesh {
    receivers: Vec<ReceiverResult>,
    /// Per face, its index in `receivers`.
    by_face: Vec<Option<u32>>,
    cube: TilingCube,
    /// Per face, its candidate occluders.
    candidates: Vec<Vec<FaceId>>,
    opts: DmOptions,
    tol: ShadowTolerances,
    /// The refinement tolerance (absolute), fixed by the first build.
    refine_tolerance: Option<f64>,
    /// Receivers last built in extremal detail (without refinement): rebuilt in full on the
    /// next full update.
    provisional: Vec<FaceId>,
    /// Every shadow extremal ([`DiscontinuityMesh::build_extremal_only`]).
    extremal_only: bool,
    /// The drag in progress, if any.
    drag: Option<DragState>,
    /// Per face, the exact values its mesh used (vertex values, refinement probes), reused by
    /// its next rebuild where nothing they depend on moved.
    caches: Vec<ValueCache>,
    /// Drag frames reuse the base trees' triangles and vertex values where the dragged
    /// object's shadows change nothing ([`DiscontinuityMesh::set_drag_reuse`]).
    drag_reuse: bool,
    /// Counts and timings.
    pub stats: DmStats,
}

struct Partial {
    result: ReceiverResult,
    cache: ValueCache,
    times: PhaseTimes,
    examined: usize,
    interacting: usize,
    illum: IllumStats,
    refined: crate::mesh::refine::RefineStats,
}

/// What an update did with one receiver.
enum Job {
    /// Rebuilt.
    Built(Box<Partial>),
    /// No longer receives.
    Dropped,
    /// Left as it was (a drag frame in which the object's shadows miss it); its cache back.
    Kept(ValueCache),
}

/// Whose shadows carry only their extremal boundaries (no internal edges).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Extremal {
    /// Nobody's.
    None,
    /// One object's (a drag).
    Object(ObjectId),
    /// Everybody's (the extremal-only mesh, a method to compare with).
    All,
}

impl Extremal {
    fn covers(self, o: ObjectId) -> bool {
        match self {
            Extremal::None => false,
            Extremal::Object(x) => x == o,
            Extremal::All => true,
        }
    }
}

/// Merges the shadows of `occluders` (those whose penumbra meets the receiver) into `dm`, in
/// the given order; the shadows of `extremal`'s faces carry no internal edges. Appends the
/// faces merged to `merged`.
#[allow(clippy::too_many_arguments)]
fn merge_occluders(
    scene: &Scene,
    tol: &ShadowTolerances,
    dm: &mut ReceiverDm,
    occluders: impl Iterator<Item = FaceId>,
    extremal: Extremal,
    merged: &mut Vec<FaceId>,
    times: &mut PhaseTimes,
) {
    for o in occluders {
        if let Some(shadow) = shadow_of(scene, tol, &dm.frame, o, extremal, times) {
            merge_shadow(tol, dm, o, scene.face(o).object, &shadow, merged, times);
        }
    }
}

/// The shadow of occluder `o` on the receiver of `frame`, if its penumbra meets it; only its
/// extremal edges (and contacts) if `extremal` covers its object.
fn shadow_of(
    scene: &Scene,
    tol: &ShadowTolerances,
    frame: &ReceiverFrame,
    o: FaceId,
    extremal: Extremal,
    times: &mut PhaseTimes,
) -> Option<crate::volumes::shadow::SingleShadow> {
    let light = scene.light();
    let t = Instant::now();
    let shadow = single_shadow(
        frame,
        &light.vertices,
        &light.plane,
        o,
        &scene.face(o).vertices,
        tol,
    );
    times.make_svs += t.elapsed();
    let mut shadow = shadow?;
    if extremal.covers(scene.face(o).object) {
        shadow
            .internal
            .retain(|e| e.kind == crate::volumes::shadow::EdgeKind::D0);
    }
    Some(shadow)
}

/// Merges the shadow of `o` (of `object`) into `dm` and appends `o` to `merged`.
fn merge_shadow(
    tol: &ShadowTolerances,
    dm: &mut ReceiverDm,
    o: FaceId,
    object: ObjectId,
    shadow: &crate::volumes::shadow::SingleShadow,
    merged: &mut Vec<FaceId>,
    times: &mut PhaseTimes,
) {
    merged.push(o);
    let t = Instant::now();
    let tree = SingleTree::new(shadow, tol.eps2);
    times.single_dm += t.elapsed();
    let t = Instant::now();
    dm.merge(shadow, &tree, object);
    times.merge_dms += t.elapsed();
}

/// Adds the contact edges of `faces` (back faces of closed solids touching the receiver).
fn add_contact_faces(
    scene: &Scene,
    tol: &ShadowTolerances,
    dm: &mut ReceiverDm,
    faces: impl Iterator<Item = FaceId>,
    times: &mut PhaseTimes,
) {
    let t = Instant::now();
    for o in faces {
        let segs = contact_segments(&dm.frame, &scene.face(o).vertices, tol);
        dm.add_contacts(o, scene.face(o).object, &segs);
    }
    times.merge_dms += t.elapsed();
}

/// Triangulates and illuminates a receiver's finished tree. With `base` (a drag frame: `dm`
/// is `base`'s tree with the dragged object's shadows merged, its change log on since the
/// clone), the cells the merge did not change keep the base's triangles and values and only
/// the vertices of changed cells are illuminated: the same mesh, bit for bit (a test holds
/// them equal), in time that follows the object's shadows rather than the receiver.
fn finish_receiver(
    mut dm: ReceiverDm,
    base: Option<&DragBase>,
    occluders: Vec<FaceId>,
    reference: &ExactReference,
    mut times: PhaseTimes,
    examined: usize,
    mut cache: ValueCache,
) -> Partial {
    let t = Instant::now();
    let log = dm.dcel.take_log();
    let (mut mesh, dirty) = match base {
        Some(b) => {
            let mut dirty = vec![false; dm.dcel.cell_count()];
            for c in log {
                dirty[c.0 as usize] = true;
            }
            (
                ReceiverMesh::from_dcel_reusing(&dm.dcel, &b.mesh, &dirty),
                Some(dirty),
            )
        }
        None => (ReceiverMesh::from_dcel(&dm.dcel), None),
    };
    times.mesh += t.elapsed();
    let t = Instant::now();
    let cache_ref = Some(&mut cache);
    let illum = match &dirty {
        Some(d) => crate::illum::illuminate_dirty(&dm, &mut mesh, reference, cache_ref, d),
        None => crate::illum::illuminate_cached(&dm, &mut mesh, reference, cache_ref),
    };
    times.illuminate += t.elapsed();
    Partial {
        interacting: occluders.len(),
        result: ReceiverResult {
            dm,
            mesh,
            occluders,
            refined_to: f64::INFINITY,
        },
        cache,
        times,
        examined,
        illum,
        refined: Default::default(),
    }
}

/// Builds one receiver's DM-tree, mesh and vertex values from its candidate occluders, in
/// their (sorted) order; the shadows of `extremal`'s faces carry no internal edges.
#[allow(clippy::too_many_arguments)]
fn build_receiver(
    scene: &Scene,
    reference: &ExactReference,
    tol: &ShadowTolerances,
    rid: FaceId,
    cand: &[FaceId],
    extremal: Extremal,
    contacts: &mut Vec<FaceId>,
    cache: ValueCache,
) -> Partial {
    let dm = ReceiverDm::new(
        rid,
        ReceiverFrame::new(scene.face(rid)),
        &scene.light().plane,
        tol.eps2,
    );
    build_from(
        scene,
        reference,
        tol,
        rid,
        cand,
        0,
        dm,
        Vec::new(),
        extremal,
        contacts,
        cache,
    )
}

/// As [`build_receiver`], from `dm`, the tree its first `done` candidates made (`merged`, the
/// faces merged so far).
#[allow(clippy::too_many_arguments)]
fn build_from(
    scene: &Scene,
    reference: &ExactReference,
    tol: &ShadowTolerances,
    rid: FaceId,
    cand: &[FaceId],
    done: usize,
    mut dm: ReceiverDm,
    mut occluders: Vec<FaceId>,
    extremal: Extremal,
    contacts: &mut Vec<FaceId>,
    cache: ValueCache,
) -> Partial {
    let mut times = PhaseTimes::default();
    contact_faces(scene, rid, cand, contacts);
    merge_occluders(
        scene,
        tol,
        &mut dm,
        cand[done..].iter().copied(),
        extremal,
        &mut occluders,
        &mut times,
    );
    add_contact_faces(scene, tol, &mut dm, contacts.iter().copied(), &mut times);
    finish_receiver(dm, None, occluders, reference, times, cand.len(), cache)
}

/// A drag in progress: for each receiver it touched, its tree with everything but the dragged
/// object (the object's nodes then sit at the leaves: a frame clones this and merges only the
/// object's new shadows), and the values of its vertices.
#[derive(Clone)]
struct DragState {
    object: ObjectId,
    bases: std::collections::HashMap<FaceId, DragBase>,
}

/// A receiver's tree without the dragged object, the faces merged into it, and its mesh with
/// the values of its vertices: a drag frame triangulates and illuminates again only the cells
/// the object's shadows change.
#[derive(Clone)]
struct DragBase {
    dm: ReceiverDm,
    merged: Vec<FaceId>,
    mesh: ReceiverMesh,
    /// The tree (and faces merged) after the candidates that come before the dragged object's
    /// first face in the canonical order: the release starts from it and merges the rest in
    /// order, which is what a rebuild does from that point on.
    prefix: (ReceiverDm, Vec<FaceId>),
}

/// Back faces of closed solids among `candidates`' objects that touch the receiver: not
/// occluders, but where they touch it their edges are value discontinuities.
fn contact_faces(scene: &Scene, receiver: FaceId, candidates: &[FaceId], out: &mut Vec<FaceId>) {
    out.clear();
    let r = scene.face(receiver);
    let eps = scene.tolerances().dm_eps_rel * scene.size();
    let mut objects: Vec<_> = candidates.iter().map(|&f| scene.face(f).object).collect();
    objects.sort();
    objects.dedup();
    for o in objects {
        let obj = scene.object(o);
        if !obj.culls_back_faces() {
            continue;
        }
        for f in obj.face_ids() {
            let face = scene.face(f);
            if f == receiver || candidates.binary_search(&f).is_ok() {
                continue;
            }
            let behind = light_side(scene, &face.plane, eps) == LightSide::Back;
            let touching = face
                .vertices
                .iter()
                .filter(|v| r.plane.distance(**v).abs() <= eps)
                .count()
                >= 2;
            if behind && touching {
                out.push(f);
            }
        }
    }
}

impl DiscontinuityMesh {
    /// Builds the mesh of every receiving face.
    pub fn build(scene: &Scene, opts: DmOptions) -> DiscontinuityMesh {
        DiscontinuityMesh::build_as(scene, opts, false)
    }

    /// Builds the mesh with only the extremal boundaries (umbra and penumbra) of every
    /// shadow and no refinement: what a drag shows for the dragged object, for the whole
    /// scene. A method to compare with; updates keep it extremal.
    pub fn build_extremal_only(scene: &Scene, parallel: bool) -> DiscontinuityMesh {
        let opts = DmOptions {
            parallel,
            refine: None,
        };
        DiscontinuityMesh::build_as(scene, opts, true)
    }

    fn build_as(scene: &Scene, opts: DmOptions, extremal_only: bool) -> DiscontinuityMesh {
        let base_extremal = if extremal_only {
            Extremal::All
        } else {
            Extremal::None
        };
        let start = Instant::now();
        let reference = ExactReference::without_bvh(scene);
        let tol = ShadowTolerances::for_scene(scene);
        let receivers: Vec<FaceId> = scene.receivers().collect();
        // Ordering BSP, then the tiling cube in that order: the candidate pairs.
        let t = Instant::now();
        let g = ((2.0 * (scene.faces().len() as f64).sqrt()) as usize).clamp(8, 256);
        let mut cube = TilingCube::new(scene, g);
        let mut tc_time = t.elapsed();
        let t = Instant::now();
        let order = OrderingBsp::build_filtered(scene, |a, b| cube.overlap(a, b));
        let order_time = t.elapsed();
        let t = Instant::now();
        cube.pair(scene, &order);
        tc_time += t.elapsed();
        let candidates = std::mem::take(&mut cube.candidates);
        let build_one = |contacts: &mut Vec<FaceId>, rid: FaceId| {
            build_receiver(
                scene,
                &reference,
                &tol,
                rid,
                &candidates[rid.0 as usize],
                base_extremal,
                contacts,
                ValueCache::new(),
            )
        };
        let mut parts: Vec<Partial> = if opts.parallel {
            receivers
                .par_iter()
                .map_init(Vec::new, |c, &r| build_one(c, r))
                .collect()
        } else {
            let mut c = Vec::new();
            receivers.iter().map(|&r| build_one(&mut c, r)).collect()
        };
        let mut refine_tolerance = None;
        if let Some(ropts) = opts.refine {
            // The tolerance is relative to the brightest vertex of the whole scene.
            let e_max = parts
                .iter()
                .map(|p| p.result.dm_vertex_max())
                .fold(0.0, f64::max);
            let tolerance = ropts.tolerance_rel * e_max;
            refine_tolerance = Some(tolerance);
            let refine_one = |p: &mut Partial| {
                let t = Instant::now();
                p.refined = refine_cached(
                    &p.result.dm,
                    &mut p.result.mesh,
                    &reference,
                    tolerance,
                    &ropts,
                    Some(&mut p.cache),
                );
                p.result.refined_to = tolerance;
                p.times.refine += t.elapsed();
            };
            if opts.parallel {
                parts.par_iter_mut().for_each(refine_one);
            } else {
                parts.iter_mut().for_each(refine_one);
            }
        }
        let mut stats = DmStats {
            receivers: receivers.len(),
            tiling: cube.stats,
            order_fragments: order.fragments.len(),
            order_cycles: order.cycles,
            order_unordered: order.unordered,
            ..Default::default()
        };
        stats.times.order = order_time;
        stats.times.add_to_tc = tc_time;
        let mut by_face = vec![None; scene.faces().len()];
        let mut caches = vec![ValueCache::new(); scene.faces().len()];
        let mut results = Vec::with_capacity(parts.len());
        for (i, mut p) in parts.into_iter().enumerate() {
            by_face[receivers[i].0 as usize] = Some(i as u32);
            stats.add(&p);
            p.cache.end();
            caches[receivers[i].0 as usize] = std::mem::take(&mut p.cache);
            results.push(p.result);
        }
        stats.times.total = start.elapsed();
        DiscontinuityMesh {
            receivers: results,
            by_face,
            cube,
            candidates,
            opts,
            tol,
            refine_tolerance,
            provisional: Vec::new(),
            drag: None,
            caches,
            stats,
            extremal_only,
            drag_reuse: true,
        }
    }

    /// Builds the mesh afresh with the same options, for a scene changed in ways an update
    /// does not follow (the light moved or resized: every shadow changes). Every face counts
    /// as changed.
    pub fn rebuild(&mut self, scene: &Scene) -> UpdateStats {
        let start = Instant::now();
        let (opts, reuse) = (self.opts, self.drag_reuse);
        *self = DiscontinuityMesh::build_as(scene, opts, self.extremal_only);
        self.drag_reuse = reuse;
        UpdateStats {
            changed: (0..scene.faces().len() as u32).map(FaceId).collect(),
            receivers_rebuilt: self.receivers.len(),
            vertices_relit: self.stats.illum.vertices,
            probes: self.stats.refinement_probes,
            times: self.stats.times,
            time: start.elapsed(),
        }
    }

    /// Brings the mesh up to date after object `x` moved (its faces in `scene` are at their new
    /// place): the object leaves the tiling cube and comes back at its new place, and every
    /// receiver it shadowed before or shadows now, and its own faces, get their DM-trees
    /// rebuilt from their candidate occluders. With [`Detail::Extremal`] the object's shadows
    /// carry only their extremal boundaries and the receivers it touches are not refined;
    /// [`Detail::Full`] gives exactly what a build from scratch of the same scene would.
    pub fn update_object(&mut self, scene: &Scene, x: ObjectId, detail: Detail) -> UpdateStats {
        let start = Instant::now();
        let eps = self.tol.eps3;
        let xfaces: Vec<FaceId> = scene.object(x).face_ids().collect();
        // Faces added since the build (an inserted object).
        let nf = scene.faces().len();
        if self.by_face.len() < nf {
            self.by_face.resize(nf, None);
            self.candidates.resize(nf, Vec::new());
            self.caches.resize(nf, ValueCache::new());
            self.cube.grow(nf);
        }
        // Left the tiling cube (which spans where the scene was when built): start afresh.
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for &f in &xfaces {
            let (a, b) = crate::geom::polygon::bounds(&scene.face(f).vertices);
            lo = lo.min(a);
            hi = hi.max(b);
        }
        if !scene.object(x).removed && !self.cube.contains(lo, hi) {
            return self.rebuild(scene);
        }
        // Out of the tiling cube, back in at the new place; the faces whose cells the object
        // left or entered may change candidates.
        let mut touched: Vec<FaceId> = Vec::new();
        for &f in &xfaces {
            touched.extend(self.cube.faces_sharing_cells(f));
            self.cube.rescan(scene, f);
            touched.extend(self.cube.faces_sharing_cells(f));
        }
        touched.sort();
        touched.dedup();
        let is_x = |f: FaceId| scene.face(f).object == x;
        let takes = |f: FaceId| crate::order::bsp::takes_part(scene, scene.face(f), eps);
        // Candidates: the object's faces against everything they share cells with, both ways.
        for &g in &touched {
            if is_x(g) {
                continue;
            }
            let c = &mut self.candidates[g.0 as usize];
            c.retain(|&f| !is_x(f));
            for &f in &xfaces {
                if takes(f) && self.cube.overlap(f, g) {
                    c.push(f);
                }
            }
            c.sort();
        }
        for &f in &xfaces {
            let mut c: Vec<FaceId> = self
                .cube
                .faces_sharing_cells(f)
                .into_iter()
                .filter(|&g| g != f && takes(g))
                .collect();
            c.sort();
            c.dedup();
            self.candidates[f.0 as usize] = c;
        }
        // Receivers to rebuild: those the object shadowed, those it may shadow now, its own.
        let mut affected: Vec<FaceId> = self
            .receivers
            .iter()
            .filter(|r| r.occluders.iter().any(|&o| is_x(o)))
            .map(|r| r.dm.face)
            .collect();
        affected.extend(
            touched
                .iter()
                .copied()
                .filter(|&g| self.candidates[g.0 as usize].iter().any(|&o| is_x(o))),
        );
        affected.extend(xfaces.iter().copied());
        if detail == Detail::Full {
            // Everything a drag left in extremal detail gets its full detail back.
            affected.append(&mut self.provisional);
        }
        affected.sort();
        affected.dedup();
        if detail == Detail::Extremal {
            self.provisional.extend(affected.iter().copied());
            self.provisional.sort();
            self.provisional.dedup();
        }
        let reference = ExactReference::without_bvh(scene);
        let extremal = if self.extremal_only {
            Extremal::All
        } else if detail == Detail::Extremal {
            Extremal::Object(x)
        } else {
            Extremal::None
        };
        let refine_opts = if detail == Detail::Full {
            self.opts.refine
        } else {
            None
        };
        let tolerance = self.refine_tolerance;
        // A drag keeps, per receiver, its tree without the dragged object; a release (or a drag
        // of another object) drops them.
        let drag_ends = detail == Detail::Full || self.drag.as_ref().is_some_and(|d| d.object != x);
        // The release of a drag keeps its bases for this update: receivers rebuild from their
        // prefixes.
        let mut released: Option<DragState> = None;
        if drag_ends && let Some(d) = self.drag.take() {
            if d.object != x {
                // Another object is dragged (or moved) while this one was never released:
                // values its drag frames left behind go (the receivers it touched keep
                // extremal detail until the next full update).
                for &r in &self.provisional {
                    self.caches[r.0 as usize].forget(d.object);
                }
            } else if self.drag_reuse {
                released = Some(d);
            }
        }
        let xmin = xfaces.iter().copied().min().unwrap_or(FaceId(u32::MAX));
        if detail == Detail::Extremal && self.drag.is_none() {
            self.drag = Some(DragState {
                object: x,
                bases: Default::default(),
            });
        }
        let mut bases_time = Duration::ZERO;
        // Bases for receivers the drag meets for the first time (built in parallel).
        if let Some(drag) = self.drag.as_mut() {
            let missing: Vec<FaceId> = affected
                .iter()
                .copied()
                .filter(|&r| !is_x(r) && scene.face(r).receives && !drag.bases.contains_key(&r))
                .collect();
            let tol = &self.tol;
            let candidates = &self.candidates;
            let base_extremal = if self.extremal_only {
                Extremal::All
            } else {
                Extremal::None
            };
            let reference = ExactReference::without_bvh(scene);
            let make = |contacts: &mut Vec<FaceId>, (rid, mut cache): (FaceId, ValueCache)| {
                let cand: Vec<FaceId> = candidates[rid.0 as usize]
                    .iter()
                    .copied()
                    .filter(|&o| !is_x(o))
                    .collect();
                contact_faces(scene, rid, &candidates[rid.0 as usize], contacts);
                let mut dm = ReceiverDm::new(
                    rid,
                    ReceiverFrame::new(scene.face(rid)),
                    &scene.light().plane,
                    tol.eps2,
                );
                let mut merged = Vec::new();
                let mut times = PhaseTimes::default();
                let split = cand.partition_point(|&o| o < xmin);
                merge_occluders(
                    scene,
                    tol,
                    &mut dm,
                    cand[..split].iter().copied(),
                    base_extremal,
                    &mut merged,
                    &mut times,
                );
                let prefix = (dm.clone(), merged.clone());
                merge_occluders(
                    scene,
                    tol,
                    &mut dm,
                    cand[split..].iter().copied(),
                    base_extremal,
                    &mut merged,
                    &mut times,
                );
                add_contact_faces(
                    scene,
                    tol,
                    &mut dm,
                    contacts.iter().copied().filter(|&o| !is_x(o)),
                    &mut times,
                );
                let mut mesh = ReceiverMesh::from_dcel(&dm.dcel);
                cache.begin(Some(x));
                crate::illum::illuminate_cached(&dm, &mut mesh, &reference, Some(&mut cache));
                let base = DragBase {
                    dm,
                    merged,
                    mesh,
                    prefix,
                };
                (rid, base, cache)
            };
            let t_bases = Instant::now();
            let jobs: Vec<(FaceId, ValueCache)> = missing
                .iter()
                .map(|&r| (r, std::mem::take(&mut self.caches[r.0 as usize])))
                .collect();
            let built: Vec<(FaceId, DragBase, ValueCache)> = if self.opts.parallel {
                jobs.into_par_iter()
                    .map_init(Vec::new, |c, j| make(c, j))
                    .collect()
            } else {
                let mut c = Vec::new();
                jobs.into_iter().map(|j| make(&mut c, j)).collect()
            };
            for (r, base, cache) in built {
                self.caches[r.0 as usize] = cache;
                drag.bases.insert(r, base);
            }
            bases_time = t_bases.elapsed();
        }
        let _ = tolerance;
        let tol = &self.tol;
        let candidates = &self.candidates;
        // Each receiver's value cache travels with its job; the object's own faces moved, so
        // their values (in their own frames) are all stale.
        for &f in &xfaces {
            self.caches[f.0 as usize] = ValueCache::new();
        }
        let caches: Vec<ValueCache> = affected
            .iter()
            .map(|r| {
                let mut c = std::mem::take(&mut self.caches[r.0 as usize]);
                c.begin(Some(x));
                c
            })
            .collect();
        let drag_bases = self.drag.as_ref().map(|d| &d.bases);
        // A release takes each base's prefix (the bases go with the drag).
        let mut prefixes: std::collections::HashMap<FaceId, (ReceiverDm, Vec<FaceId>)> = released
            .map(|d| d.bases.into_iter().map(|(f, b)| (f, b.prefix)).collect())
            .unwrap_or_default();
        let reuse = self.drag_reuse;
        let (receivers, by_face) = (&self.receivers, &self.by_face);
        // Whether the receiver's mesh as it stands holds a shadow of the object.
        let shows_x = |rid: FaceId| {
            by_face[rid.0 as usize]
                .is_some_and(|i| receivers[i as usize].occluders.iter().any(|&o| is_x(o)))
        };
        type Prefix = Option<(ReceiverDm, Vec<FaceId>)>;
        let build = |contacts: &mut Vec<FaceId>,
                     (rid, cache, prefix): (FaceId, ValueCache, Prefix)|
         -> Job {
            if !scene.face(rid).receives {
                return Job::Dropped;
            }
            if let Some(base) = drag_bases.and_then(|b| b.get(&rid)) {
                // A frame of a drag: the tree without the object, plus the object's shadows.
                let mut times = PhaseTimes::default();
                let all = &candidates[rid.0 as usize];
                let shadows: Vec<_> = all
                    .iter()
                    .copied()
                    .filter(|&o| is_x(o))
                    .filter_map(|o| {
                        shadow_of(scene, tol, &base.dm.frame, o, extremal, &mut times)
                            .map(|s| (o, s))
                    })
                    .collect();
                contact_faces(scene, rid, all, contacts);
                let touching = contacts.iter().any(|&o| is_x(o));
                if shadows.is_empty() && !touching && !shows_x(rid) {
                    // The object neither shadows nor touches it, now or in the mesh it has:
                    // that mesh stays.
                    return Job::Kept(cache);
                }
                let mut dm = base.dm.clone_with_room(256 + base.dm.dcel.cell_count() / 2);
                dm.dcel.start_log();
                let mut occluders = base.merged.clone();
                for (o, shadow) in &shadows {
                    let object = scene.face(*o).object;
                    merge_shadow(tol, &mut dm, *o, object, shadow, &mut occluders, &mut times);
                }
                add_contact_faces(
                    scene,
                    tol,
                    &mut dm,
                    contacts.iter().copied().filter(|&o| is_x(o)),
                    &mut times,
                );
                occluders.sort();
                return Job::Built(Box::new(finish_receiver(
                    dm,
                    reuse.then_some(base),
                    occluders,
                    &reference,
                    times,
                    all.len(),
                    cache,
                )));
            }
            let cand = &candidates[rid.0 as usize];
            if let Some((dm, merged)) = prefix {
                // A release: the rebuild's own steps, from the tree its first steps made.
                let k = cand.partition_point(|&o| o < xmin);
                return Job::Built(Box::new(build_from(
                    scene, &reference, tol, rid, cand, k, dm, merged, extremal, contacts, cache,
                )));
            }
            Job::Built(Box::new(build_receiver(
                scene, &reference, tol, rid, cand, extremal, contacts, cache,
            )))
        };
        let jobs: Vec<(FaceId, ValueCache, Prefix)> = affected
            .iter()
            .copied()
            .zip(caches)
            .map(|(r, c)| (r, c, prefixes.remove(&r)))
            .collect();
        let parts: Vec<(FaceId, Job)> = if self.opts.parallel {
            jobs.into_par_iter()
                .map_init(Vec::new, |c, j| (j.0, build(c, j)))
                .collect()
        } else {
            let mut c = Vec::new();
            jobs.into_iter().map(|j| (j.0, build(&mut c, j))).collect()
        };
        let mut stats = UpdateStats::default();
        stats.times.order = bases_time;
        for (rid, job) in parts {
            let slot = self.by_face[rid.0 as usize];
            let p = match job {
                Job::Kept(cache) => {
                    self.caches[rid.0 as usize] = cache;
                    continue;
                }
                Job::Dropped => None,
                Job::Built(mut p) => {
                    self.caches[rid.0 as usize] = std::mem::take(&mut p.cache);
                    stats.times.accumulate(&p.times);
                    Some(*p)
                }
            };
            match (slot, p) {
                (Some(i), Some(p)) => {
                    stats.vertices_relit += p.illum.computed;
                    self.receivers[i as usize] = p.result;
                }
                (None, Some(p)) => {
                    stats.vertices_relit += p.illum.computed;
                    self.by_face[rid.0 as usize] = Some(self.receivers.len() as u32);
                    self.receivers.push(p.result);
                }
                (Some(i), None) => {
                    // No longer receives: drop it (swap-remove and fix the moved entry).
                    let i = i as usize;
                    self.receivers.swap_remove(i);
                    self.by_face[rid.0 as usize] = None;
                    if i < self.receivers.len() {
                        let moved = self.receivers[i].dm.face;
                        self.by_face[moved.0 as usize] = Some(i as u32);
                    }
                }
                (None, None) => {}
            }
            stats.changed.push(rid);
            stats.receivers_rebuilt += 1;
        }
        // Refinement, relative to the brightest vertex of the scene as it is now: the
        // rebuilt receivers, and any other whose refinement is coarser than that asks.
        if let (Some(ropts), Some(_)) = (refine_opts, tolerance) {
            let e_max = self
                .receivers
                .iter()
                .map(|r| r.dm_vertex_max())
                .fold(0.0, f64::max);
            let tol = ropts.tolerance_rel * e_max;
            self.refine_tolerance = Some(tol);
            let t_refine = Instant::now();
            let mut caches: Vec<ValueCache> = self
                .receivers
                .iter()
                .map(|r| std::mem::take(&mut self.caches[r.dm.face.0 as usize]))
                .collect();
            let refine_one =
                |(r, c): (&mut ReceiverResult, &mut ValueCache)| -> Option<(FaceId, RefineStats)> {
                    if r.refined_to > tol * (1.0 + 1e-9) {
                        let st =
                            refine_cached(&r.dm, &mut r.mesh, &reference, tol, &ropts, Some(c));
                        r.refined_to = tol;
                        Some((r.dm.face, st))
                    } else {
                        None
                    }
                };
            let refined: Vec<(FaceId, RefineStats)> = if self.opts.parallel {
                self.receivers
                    .par_iter_mut()
                    .zip(caches.par_iter_mut())
                    .filter_map(refine_one)
                    .collect()
            } else {
                self.receivers
                    .iter_mut()
                    .zip(caches.iter_mut())
                    .filter_map(refine_one)
                    .collect()
            };
            for (r, c) in self.receivers.iter().zip(caches) {
                self.caches[r.dm.face.0 as usize] = c;
            }
            let refined: Vec<FaceId> = refined
                .into_iter()
                .map(|(f, st)| {
                    stats.probes += st.probes;
                    f
                })
                .collect();
            stats.changed.extend(refined);
            stats.changed.sort();
            stats.changed.dedup();
            stats.times.refine = t_refine.elapsed();
        }
        // The passes end: a full one keeps what the meshes use now; a drag frame also what
        // the release will want back.
        for &r in &affected {
            let c = &mut self.caches[r.0 as usize];
            if detail == Detail::Full {
                c.end();
            } else {
                c.end_partial();
            }
        }
        stats.time = start.elapsed();
        stats.times.total = stats.time;
        stats
    }

    /// Whether drag frames keep the triangles and vertex values of the cells the dragged
    /// object's shadows do not change (on by default). Off, every frame triangulates and
    /// illuminates each receiver it touches whole; the meshes are the same bit for bit (for
    /// tests and measurements).
    pub fn set_drag_reuse(&mut self, on: bool) {
        self.drag_reuse = on;
    }

    /// Counts of the mesh as it is now (after updates): receivers, cells, vertices (of the
    /// discontinuity mesh and added by the refinement), triangles.
    pub fn stats_now(&self) -> DmStats {
        let mut s = DmStats {
            receivers: self.receivers.len(),
            ..Default::default()
        };
        for r in &self.receivers {
            s.cells += r.dm.dcel.cell_count() - 1;
            s.dm_vertices += r.dm.dcel.vertex_count();
            s.refinement_vertices += r.mesh.positions.len() - r.dm.dcel.vertex_count();
            s.triangles += r.mesh.triangles.len();
            s.pairs_interacting += r.occluders.len();
        }
        s
    }

    /// A 64-bit FNV-1a hash of the mesh as it is: per receiver, its face, triangles, vertex
    /// positions and corner values, bit for bit. Equal meshes hash equal; a replay prints it to
    /// show that it is deterministic.
    pub fn content_hash(&self) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut eat = |x: u64| {
            for b in x.to_le_bytes() {
                h ^= b as u64;
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        };
        for r in &self.receivers {
            eat(r.dm.face.0 as u64);
            eat(r.mesh.triangles.len() as u64);
            for (t, c) in r.mesh.triangles.iter().zip(&r.mesh.corner_values) {
                for k in 0..3 {
                    let p = r.mesh.positions[t[k] as usize];
                    eat(p.x.to_bits());
                    eat(p.y.to_bits());
                    eat(c[k].to_bits());
                }
            }
        }
        h
    }

    /// What a drag in progress holds: (receivers with a saved tree, vertex values kept).
    pub fn drag_memory(&self) -> (usize, usize) {
        self.drag.as_ref().map_or((0, 0), |d| {
            (d.bases.len(), self.caches.iter().map(|c| c.len()).sum())
        })
    }

    /// The result for a receiving face.
    pub fn receiver(&self, face: FaceId) -> Option<&ReceiverResult> {
        self.by_face
            .get(face.0 as usize)
            .copied()
            .flatten()
            .map(|i| &self.receivers[i as usize])
    }

    /// The refinement tolerance in force (absolute), if the mesh is refined.
    pub fn refine_tolerance(&self) -> Option<f64> {
        self.refine_tolerance
    }

    /// Every receiver's result.
    pub fn receivers(&self) -> &[ReceiverResult] {
        &self.receivers
    }

    /// The irradiance the mesh shows at `x` on `face` (linear interpolation over its
    /// triangles); 0 for a face that receives nothing.
    pub fn irradiance_at(&self, face: FaceId, x: DVec3) -> f64 {
        let Some(r) = self.receiver(face) else {
            return 0.0;
        };
        let p = r.dm.frame.to_2d(x);
        let cell = r.dm.locate(p);
        r.mesh.interpolate(cell, p)
    }
}
