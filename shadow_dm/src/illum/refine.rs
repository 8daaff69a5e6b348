//! Refinement where the illumination needs it: a triangle is split (edge bisection, conforming)
//! only while linear interpolation of its corner values misses the exact irradiance at an edge
//! midpoint or at its centroid by more than the tolerance. Dark cells (umbra, behind the light)
//! are exact already and are never refined; nor are edges shorter than the minimum length.

use glam::DVec2;
use rustc_hash::FxHashMap as HashMap;

use crate::cells::dcel::CellId;
use crate::cells::dm_tree::ReceiverDm;
use crate::geom::tolerances::{CONTACT_EPS, INSIDE_STEP, REFINE_FLOOR_REL, REFINE_PENUMBRA_SHARE};
use crate::illum::{ValueCache, cached_value, exact_value, value_key};
use crate::mesh::triangles::ReceiverMesh;
use crate::reference::exact::{ExactReference, ReferenceScratch};

/// Refinement settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RefineOptions {
    /// Split while the interpolation error at a probe exceeds `tolerance_rel * E_max`.
    pub tolerance_rel: f64,
    /// Never split an edge shorter than `min_edge_rel` times the receiver's size, or times
    /// `REFINE_OCCLUDER_SPAN` of the largest
    /// face listed on it if that is less (a floor much larger than what stands on it has
    /// penumbrae the size of what stands on it, not its own).
    pub min_edge_rel: f64,
    /// At most this many passes over the mesh.
    pub max_passes: usize,
}

impl Default for RefineOptions {
    fn default() -> Self {
        RefineOptions {
            tolerance_rel: crate::geom::tolerances::REFINE_TOLERANCE_REL,
            min_edge_rel: crate::geom::tolerances::REFINE_MIN_EDGE_REL,
            max_passes: 12,
        }
    }
}

/// What refinement did on one receiver.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct RefineStats {
    /// Vertices added.
    pub vertices: usize,
    /// Exact evaluations made to probe the interpolation.
    pub probes: usize,
}

/// What refinement probes: the exact value at a point of a triangle of a cell, and whether a
/// cell is dark there (then exact already, and never refined).
pub(crate) trait Probe {
    /// The irradiance at `p` seen from inside cell `cell`; `inside` is a point well inside
    /// the triangle probed. The second value says whether it had to be computed.
    fn value(&self, cell: CellId, p: DVec2, inside: DVec2) -> (f64, bool);
    /// Whether the cell is dark at `inside` (every value there 0).
    fn is_dark(&self, cell: CellId, inside: DVec2) -> bool;
    /// The shortest edge refinement splits in `cell` (at `inside`, a point of the triangle),
    /// given the receiver's (`receiver_min`).
    fn min_len(&self, _cell: CellId, _inside: DVec2, receiver_min: f64) -> f64 {
        receiver_min
    }
    /// Whether refinement may split triangles of `cell` (all cells unless the probe says
    /// otherwise; dark ones are left out besides). A triangle of a cell not wanted is still
    /// split where a neighbour's split edge is its own, as the mesh must conform.
    fn wanted(&self, _cell: CellId) -> bool {
        true
    }
    /// The cell whose value at `p`, a point of the edge between a triangle of `cell` and one
    /// of `other`, stands for both (the irradiance is continuous there), or `None` if each
    /// side needs its own (by default: always).
    fn shared(&self, _cell: CellId, _other: CellId, _p: DVec2) -> Option<CellId> {
        None
    }
    /// [`Probe::value`] of each query `(cell, p, inside)` in turn, into `out` (cleared first);
    /// an implementation may compute them at once (on several threads), with the same values
    /// and the same counts.
    fn values(&self, queries: &[(CellId, DVec2, DVec2)], out: &mut Vec<(f64, bool)>) {
        out.clear();
        out.extend(
            queries
                .iter()
                .map(|&(c, p, inside)| self.value(c, p, inside)),
        );
    }
}

impl Probe for CellLight<'_> {
    fn value(&self, cell: CellId, p: DVec2, inside: DVec2) -> (f64, bool) {
        CellLight::value(self, cell, p, inside)
    }

    fn is_dark(&self, cell: CellId, _inside: DVec2) -> bool {
        self.dm.cells[cell.0 as usize].is_dark()
    }

    fn min_len(&self, cell: CellId, _inside: DVec2, receiver_min: f64) -> f64 {
        min_len_for(self.penumbra_width[cell.0 as usize], receiver_min)
    }

    fn wanted(&self, cell: CellId) -> bool {
        wanted_by(&self.dm.cells[cell.0 as usize], self.only)
    }

    /// Two bright cells share their value on an edge between them (the lower id's list
    /// computes it) unless `p` is on a contact, where the irradiance jumps and each side takes
    /// its own one-sided limit. Each list is a superset of the faces that hide light anywhere
    /// in its cell, hence, by continuity, of those that hide any at `p` on its rim: both give
    /// `E(p)`.
    fn shared(&self, cell: CellId, other: CellId, p: DVec2) -> Option<CellId> {
        let cells = &self.dm.cells;
        (cell != other
            && !cells[cell.0 as usize].is_dark()
            && !cells[other.0 as usize].is_dark()
            && !self.contacts.touches(p))
        .then(|| cell.min(other))
    }

    fn values(&self, queries: &[(CellId, DVec2, DVec2)], out: &mut Vec<(f64, bool)>) {
        if self.parallel && queries.len() >= PARALLEL_PROBES {
            self.values_at_once(queries, out);
        } else {
            out.clear();
            out.extend(
                queries
                    .iter()
                    .map(|&(c, p, inside)| self.value(c, p, inside)),
            );
        }
    }
}

/// Fewest probes of one batch worth computing on several threads.
const PARALLEL_PROBES: usize = 64;

/// Evaluates the exact irradiance in one cell, from its occluder list only (through a value
/// cache when given one).
pub(crate) struct CellLight<'a> {
    scratch: std::cell::RefCell<ReferenceScratch>,
    dm: &'a ReceiverDm,
    reference: &'a ExactReference<'a>,
    /// The receiver's contact (D0) segments: on them the value is a one-sided limit.
    contacts: ContactGrid,
    cache: std::cell::RefCell<Option<&'a mut ValueCache>>,
    list: std::cell::RefCell<Vec<crate::model::FaceId>>,
    /// Batches of probes are computed on every thread.
    parallel: bool,
    /// Per cell, the narrowest penumbra its listed faces can cast (see [`penumbra_widths`]).
    penumbra_width: Vec<f64>,
    /// Only cells that list a face of this object are refined (a drag frame's).
    only: Option<crate::model::ObjectId>,
}

impl<'a> CellLight<'a> {
    /// For the cells of `dm`, looking values up in `cache` and storing them there; with
    /// `only`, refining just the cells that list a face of that object.
    pub(crate) fn with_cache(
        dm: &'a ReceiverDm,
        reference: &'a ExactReference<'a>,
        cache: Option<&'a mut ValueCache>,
        only: Option<crate::model::ObjectId>,
    ) -> CellLight<'a> {
        let contacts = ContactGrid::new(
            dm.carriers
                .iter()
                .filter(|c| c.kind == crate::volumes::shadow::EdgeKind::D0)
                .filter_map(|c| c.segment)
                .collect(),
            CONTACT_EPS * dm.eps(),
        );
        CellLight {
            scratch: Default::default(),
            dm,
            reference,
            contacts,
            cache: std::cell::RefCell::new(cache),
            list: Default::default(),
            parallel: false,
            penumbra_width: penumbra_widths(dm, &reference.view(), only),
            only,
        }
    }

    /// Computes batches of probes on every thread (the same values and counts).
    pub(crate) fn parallel(mut self, on: bool) -> Self {
        self.parallel = on;
        self
    }

    /// Where `p` is probed from inside a cell: a step towards `inside` where `p` is on a
    /// contact segment (the one-sided limit), else `p`.
    fn probe_point(&self, p: DVec2, inside: DVec2) -> DVec2 {
        if self.contacts.touches(p) {
            p + (inside - p) * INSIDE_STEP
        } else {
            p
        }
    }

    /// [`Probe::values`] on every thread: the cache is asked first, in order; the values it
    /// lacks (each distinct key once, as the cache would give a repeat) are computed at once,
    /// then stored, so values and counts are those of asking one at a time.
    fn values_at_once(&self, queries: &[(CellId, DVec2, DVec2)], out: &mut Vec<(f64, bool)>) {
        use rayon::prelude::*;
        use std::collections::hash_map::Entry;
        enum Slot {
            Known(f64),
            Missing(usize, bool),
        }
        let scene = self.reference.scene();
        let mut cache = self.cache.borrow_mut();
        let mut misses: Vec<(DVec2, CellId, Option<u128>)> = Vec::new();
        let mut first: HashMap<u128, usize> = HashMap::default();
        let mut slots = Vec::with_capacity(queries.len());
        for &(cell, p, inside) in queries {
            let v = &self.dm.cells[cell.0 as usize];
            if v.is_dark() {
                slots.push(Slot::Known(0.0));
                continue;
            }
            let x = self.probe_point(p, inside);
            let list = || v.occluders.iter().map(|o| o.face);
            let c = cache.as_deref_mut().filter(|c| c.trusts(scene, list()));
            let Some(c) = c else {
                slots.push(Slot::Missing(misses.len(), true));
                misses.push((x, cell, None));
                continue;
            };
            let key = value_key(x, list());
            if let Some(e) = c.get(key) {
                slots.push(Slot::Known(e));
                continue;
            }
            match first.entry(key) {
                Entry::Occupied(o) => slots.push(Slot::Missing(*o.get(), false)),
                Entry::Vacant(e) => {
                    e.insert(misses.len());
                    slots.push(Slot::Missing(misses.len(), true));
                    misses.push((x, cell, Some(key)));
                }
            }
        }
        let computed: Vec<f64> = misses
            .par_iter()
            .map_init(
                || (ReferenceScratch::default(), Vec::new()),
                |(scratch, list), &(x, cell, _)| {
                    list.clear();
                    list.extend(
                        self.dm.cells[cell.0 as usize]
                            .occluders
                            .iter()
                            .map(|o| o.face),
                    );
                    exact_value(self.dm, self.reference, x, list, scratch)
                },
            )
            .collect();
        if let Some(c) = cache.as_deref_mut() {
            for (&(_, cell, key), &e) in misses.iter().zip(&computed) {
                if let Some(key) = key {
                    let list = &self.dm.cells[cell.0 as usize].occluders;
                    c.put(key, e, list.iter().map(|o| scene.face(o.face).object));
                }
            }
        }
        out.clear();
        out.extend(slots.into_iter().map(|s| match s {
            Slot::Known(e) => (e, false),
            Slot::Missing(i, first) => (computed[i], first),
        }));
    }

    /// The irradiance at `p` seen from inside cell `cell`; `inside` is a point well inside the
    /// cell (used to take the limit where a face touches the receiver at `p`). The second
    /// value says whether it had to be computed.
    pub(crate) fn value(&self, cell: CellId, p: DVec2, inside: DVec2) -> (f64, bool) {
        let v = &self.dm.cells[cell.0 as usize];
        if v.is_dark() {
            return (0.0, false);
        }
        let x = self.probe_point(p, inside);
        let mut list = self.list.borrow_mut();
        list.clear();
        list.extend(v.occluders.iter().map(|o| o.face));
        let mut computed = false;
        let e = cached_value(
            self.dm,
            self.reference,
            x,
            &list,
            &mut self.scratch.borrow_mut(),
            self.cache.borrow_mut().as_deref_mut(),
            &mut computed,
        );
        (e, computed)
    }
}

/// Contact segments bucketed in a uniform grid over their bounds, so that a probe tests only
/// the few whose box (grown by the tolerance) covers its bucket; the answer is that of testing
/// them all.
struct ContactGrid {
    segments: Vec<(DVec2, DVec2)>,
    eps: f64,
    lo: DVec2,
    hi: DVec2,
    /// Buckets per unit length, per axis.
    scale: DVec2,
    n: usize,
    /// Per bucket (row-major), the segments whose grown box meets it.
    buckets: Vec<Vec<u32>>,
}

impl ContactGrid {
    fn new(segments: Vec<(DVec2, DVec2)>, eps: f64) -> ContactGrid {
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for &(a, b) in &segments {
            lo = lo.min(a.min(b) - eps);
            hi = hi.max(a.max(b) + eps);
        }
        let n = if segments.len() < 8 { 1 } else { 16 };
        let ext = (hi - lo).max(DVec2::splat(f64::MIN_POSITIVE));
        let scale = DVec2::splat(n as f64) / ext;
        let mut g = ContactGrid {
            segments,
            eps,
            lo,
            hi,
            scale,
            n,
            buckets: vec![Vec::new(); n * n],
        };
        for (i, &(a, b)) in g.segments.iter().enumerate() {
            let (i0, j0) = g.bucket(a.min(b) - eps);
            let (i1, j1) = g.bucket(a.max(b) + eps);
            for j in j0..=j1 {
                for i2 in i0..=i1 {
                    g.buckets[j * n + i2].push(i as u32);
                }
            }
        }
        g
    }

    fn bucket(&self, p: DVec2) -> (usize, usize) {
        let q = (p - self.lo) * self.scale;
        let c = |x: f64| (x.max(0.0) as usize).min(self.n - 1);
        (c(q.x), c(q.y))
    }

    /// Whether `p` lies within the tolerance of a contact segment.
    fn touches(&self, p: DVec2) -> bool {
        if self.segments.is_empty()
            || p.x < self.lo.x
            || p.y < self.lo.y
            || p.x > self.hi.x
            || p.y > self.hi.y
        {
            return false;
        }
        let (i, j) = self.bucket(p);
        self.buckets[j * self.n + i].iter().any(|&k| {
            let (a, b) = self.segments[k as usize];
            crate::geom::poly2d::segment_distance(p, a, b) <= self.eps
        })
    }
}

fn key(a: u32, b: u32) -> (u32, u32) {
    if a < b { (a, b) } else { (b, a) }
}

/// As [`refine`], looking the exact values up in `cache` (in the pass the caller began) and
/// storing them there; `probes` counts only the values computed. Each pass's probes are
/// computed on every thread where `parallel` (the same mesh either way). With `only`, just
/// the cells that list a face of that object are refined (and where their splits reach a
/// neighbour): a drag frame's, whose other cells keep its base's refinement.
#[allow(clippy::too_many_arguments)]
pub(crate) fn refine_cached(
    dm: &ReceiverDm,
    mesh: &mut ReceiverMesh,
    reference: &ExactReference,
    tolerance: f64,
    opts: &RefineOptions,
    cache: Option<&mut ValueCache>,
    parallel: bool,
    only: Option<crate::model::ObjectId>,
) -> RefineStats {
    let light = CellLight::with_cache(dm, reference, cache, only).parallel(parallel);
    let span = occluder_span(dm, reference.scene());
    refine_with(&dm.frame.poly, span, mesh, &light, tolerance, opts)
}

/// What `min_edge_rel` applies to on receiver `dm` besides its own size:
/// `REFINE_OCCLUDER_SPAN` times the diameter of
/// the largest face its cells list (none: nothing shadows it).
pub(crate) fn occluder_span(dm: &ReceiverDm, scene: &crate::scene::Scene) -> Option<f64> {
    dm.cells
        .iter()
        .flat_map(|c| c.occluders.iter())
        .map(|o| scene.face(o.face).diameter)
        .reduce(f64::max)
        .map(|d| crate::geom::tolerances::REFINE_OCCLUDER_SPAN * d)
}

/// The shortest edge to split where the narrowest penumbra is `width` wide, given the
/// receiver's (`receiver_min`).
pub(crate) fn min_len_for(width: f64, receiver_min: f64) -> f64 {
    receiver_min.min((REFINE_PENUMBRA_SHARE * width).max(REFINE_FLOOR_REL * receiver_min))
}

/// Per cell of `dm`, the narrowest penumbra a face it lists can cast on the receiver: a face
/// whose lowest point is `h` over the receiver's plane, under a light of diameter `l` whose
/// centre is `d` away, casts penumbrae about `h l / (d - h)` wide there (a rug a centimetre
/// thick, a shelf's boards a few centimetres from the wall: millimetres, where the receiver's
/// shortest edge is a tenth of a metre). Faces that touch the plane or reach behind it (their
/// penumbrae end in a contact, which the mesh has), and cells listing none, give infinity; so
/// do cells that list no face of `only`, where given (refinement leaves them alone).
pub(crate) fn penumbra_widths(
    dm: &ReceiverDm,
    scene: &crate::scene::LightView<'_>,
    only: Option<crate::model::ObjectId>,
) -> Vec<f64> {
    let plane = dm.frame.plane;
    let lights: Vec<(f64, f64)> = scene
        .lights()
        .iter()
        .map(|l| {
            let c = l.vertices.iter().sum::<glam::DVec3>() / l.vertices.len() as f64;
            let diameter = l
                .vertices
                .iter()
                .flat_map(|a| l.vertices.iter().map(move |b| a.distance(*b)))
                .fold(0.0, f64::max);
            (diameter, plane.distance(c))
        })
        .collect();
    let mut by_face: HashMap<u32, f64> = HashMap::default();
    let mut width = |f: crate::model::FaceId| -> f64 {
        *by_face.entry(f.0).or_insert_with(|| {
            let h = scene
                .face(f)
                .vertices
                .iter()
                .map(|v| plane.distance(*v))
                .fold(f64::INFINITY, f64::min);
            if h <= CONTACT_EPS * dm.eps() {
                return f64::INFINITY;
            }
            lights
                .iter()
                .filter(|&&(_, d)| d > h)
                .map(|&(l, d)| h * l / (d - h))
                .fold(f64::INFINITY, f64::min)
        })
    };
    dm.cells
        .iter()
        .map(|c| {
            if !wanted_by(c, only) {
                return f64::INFINITY;
            }
            c.occluders
                .iter()
                .map(|o| width(o.face))
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

/// Whether refinement through a probe restricted to `only` refines cell `c`: every cell
/// without a restriction, else those listing a face of that object.
fn wanted_by(c: &crate::cells::dm_tree::CellValue, only: Option<crate::model::ObjectId>) -> bool {
    only.is_none_or(|x| c.occluders.iter().any(|o| o.object == x))
}

/// Midpoint values computed, per (edge, cell).
type MidCache = HashMap<((u32, u32), CellId), f64>;

/// What a pass splits: edges at least `min_len` long whose interpolation misses by more than
/// `tolerance`.
#[derive(Clone, Copy)]
struct Limits {
    min_len: f64,
    tolerance: f64,
}

/// One pass's probes over the triangles `todo`: each edge at least `min_len` long is probed at
/// its midpoint (once per cell, the first triangle's centroid as the inside point; once for
/// both cells where [`Probe::shared`] says one value stands for both), and a
/// triangle none of whose edges misses is probed at its centroid; all at once, in two
/// batches. Returns the edges to split: those whose midpoint misses the interpolation by more
/// than `tolerance`, and the longest edge of a triangle whose centroid misses.
fn probe_pass(
    mesh: &ReceiverMesh,
    light: &impl Probe,
    todo: &[u32],
    Limits { min_len, tolerance }: Limits,
    edges: &EdgeMap,
    mid_cache: &mut MidCache,
    stats: &mut RefineStats,
) -> Vec<(u32, u32)> {
    let corners = |t: u32| mesh.triangles[t as usize].map(|i| mesh.positions[i as usize]);
    // Per query, the (edge, cell) it answers and the neighbour's cell that shares it.
    let mut asked: Vec<((u32, u32), CellId, Option<CellId>)> = Vec::new();
    let mut queries: Vec<(CellId, DVec2, DVec2)> = Vec::new();
    let mut answers = Vec::new();
    // Each triangle's shortest edge to split, once (both loops below need it).
    let mut shortest = Vec::with_capacity(todo.len());
    for &t in todo {
        let (tri, cell, p) = (
            mesh.triangles[t as usize],
            mesh.tri_cell[t as usize],
            corners(t),
        );
        let centroid = (p[0] + p[1] + p[2]) / 3.0;
        let min_len = light.min_len(cell, centroid, min_len);
        shortest.push(min_len);
        for k in 0..3 {
            let (a, b) = (k, (k + 1) % 3);
            let e = key(tri[a], tri[b]);
            if (p[b] - p[a]).length() < min_len || mid_cache.contains_key(&(e, cell)) {
                continue;
            }
            let m = 0.5 * (p[a] + p[b]);
            let shared = edges
                .get(&e)
                .and_then(|on| shared_by(mesh, light, on, cell, m));
            let (by, also) = match shared {
                Some((by, other)) => (by, Some(other)),
                None => (cell, None),
            };
            mid_cache.insert((e, cell), f64::NAN);
            if let Some(other) = also {
                mid_cache.insert((e, other), f64::NAN);
            }
            asked.push((e, cell, also));
            queries.push((by, m, centroid));
        }
    }
    light.values(&queries, &mut answers);
    for (&(e, cell, also), &(v, computed)) in asked.iter().zip(&answers) {
        mid_cache.insert((e, cell), v);
        if let Some(other) = also {
            mid_cache.insert((e, other), v);
        }
        stats.probes += computed as usize;
    }
    let mut split: Vec<(u32, u32)> = Vec::new();
    let mut centroid_of: Vec<(u32, usize)> = Vec::new();
    queries.clear();
    for (&t, &min_len) in todo.iter().zip(&shortest) {
        let (tri, cell, p) = (
            mesh.triangles[t as usize],
            mesh.tri_cell[t as usize],
            corners(t),
        );
        let cv = mesh.corner_values[t as usize];
        let mut longest = (0usize, 0.0f64);
        let mut marked = false;
        for k in 0..3 {
            let (a, b) = (k, (k + 1) % 3);
            let len = (p[b] - p[a]).length();
            if len > longest.1 {
                longest = (k, len);
            }
            if len < min_len {
                continue;
            }
            let e = key(tri[a], tri[b]);
            if (mid_cache[&(e, cell)] - 0.5 * (cv[a] + cv[b])).abs() > tolerance {
                split.push(e);
                marked = true;
            }
        }
        if !marked && longest.1 >= min_len {
            let centroid = (p[0] + p[1] + p[2]) / 3.0;
            centroid_of.push((t, longest.0));
            queries.push((cell, centroid, centroid));
        }
    }
    light.values(&queries, &mut answers);
    for (&(t, k), &(exact, computed)) in centroid_of.iter().zip(&answers) {
        stats.probes += computed as usize;
        let (tri, cv) = (mesh.triangles[t as usize], mesh.corner_values[t as usize]);
        if (exact - (cv[0] + cv[1] + cv[2]) / 3.0).abs() > tolerance {
            split.push(key(tri[k], tri[(k + 1) % 3]));
        }
    }
    split
}

/// Where the midpoint `m` of an edge, with the triangles `on` it, has one value for `cell`'s
/// side and the other: the cell that computes it and the other side's cell.
fn shared_by(
    mesh: &ReceiverMesh,
    light: &impl Probe,
    on: &[u32],
    cell: CellId,
    m: DVec2,
) -> Option<(CellId, CellId)> {
    let other = on
        .iter()
        .map(|&u| mesh.tri_cell[u as usize])
        .find(|&c| c != cell)?;
    Some((light.shared(cell, other, m)?, other))
}

/// Refines `mesh` (of a face whose 2-D polygon is `poly`, with `span` capping the size that
/// `min_edge_rel` applies to) where linear interpolation misses what `light` says by more than
/// `tolerance`.
pub(crate) fn refine_with(
    poly: &[DVec2],
    span: Option<f64>,
    mesh: &mut ReceiverMesh,
    light: &impl Probe,
    tolerance: f64,
    opts: &RefineOptions,
) -> RefineStats {
    let mut stats = RefineStats::default();
    let size = {
        let (lo, hi) = crate::geom::poly2d::bounds(poly);
        (hi - lo).length()
    };
    let min_len = opts.min_edge_rel * span.map_or(size, |s| s.min(size));
    let mut edges = edge_map(mesh, light);
    let centroid_of = |mesh: &ReceiverMesh, t: u32| {
        let p = mesh.triangles[t as usize].map(|i| mesh.positions[i as usize]);
        (p[0] + p[1] + p[2]) / 3.0
    };
    let mut todo: Vec<u32> = (0..mesh.triangles.len() as u32)
        .filter(|&t| {
            let cell = mesh.tri_cell[t as usize];
            light.wanted(cell) && !light.is_dark(cell, centroid_of(mesh, t))
        })
        .collect();
    // Midpoint values already computed, per (edge, cell).
    let mut mid_cache = MidCache::default();
    for _ in 0..opts.max_passes {
        if todo.is_empty() {
            break;
        }
        let mut split = probe_pass(
            mesh,
            light,
            &todo,
            Limits { min_len, tolerance },
            &edges,
            &mut mid_cache,
            &mut stats,
        );
        split.sort();
        split.dedup();
        if split.is_empty() {
            break;
        }
        let mut next: Vec<u32> = Vec::new();
        for e in split {
            split_edge(
                mesh,
                light,
                e,
                &mut edges,
                &mut mid_cache,
                &mut stats,
                &mut next,
            );
        }
        next.sort();
        next.dedup();
        next.retain(|&t| light.wanted(mesh.tri_cell[t as usize]));
        todo = next;
    }
    stats
}

/// Edge (its vertices, lower first) -> the triangles on it (two inside, one on the rim).
type EdgeMap = HashMap<(u32, u32), smallvec::SmallVec<[u32; 2]>>;

/// The edges of `mesh` that refinement through `light` may split, with both triangles on
/// each: those of the triangles of the cells it refines and of every triangle with two
/// corners among theirs (a neighbour across an edge). Only the edges of triangles it refines
/// are ever split, so a refinement restricted to one object's shadows (a drag frame) maps a
/// few hundred triangles of a floor of thousands.
fn edge_map(mesh: &ReceiverMesh, light: &impl Probe) -> EdgeMap {
    let wanted: Vec<bool> = mesh.tri_cell.iter().map(|&c| light.wanted(c)).collect();
    // The corners of the wanted triangles, where some are not (else every triangle is kept).
    let near = (!wanted.iter().all(|&w| w)).then(|| {
        let mut near = vec![false; mesh.positions.len()];
        for (tri, _) in mesh.triangles.iter().zip(&wanted).filter(|(_, w)| **w) {
            tri.iter().for_each(|&v| near[v as usize] = true);
        }
        near
    });
    let mut edges = EdgeMap::default();
    for (t, tri) in mesh.triangles.iter().enumerate() {
        if let Some(near) = &near
            && !wanted[t]
            && tri.iter().filter(|&&v| near[v as usize]).count() < 2
        {
            continue;
        }
        for k in 0..3 {
            edges
                .entry(key(tri[k], tri[(k + 1) % 3]))
                .or_default()
                .push(t as u32);
        }
    }
    edges
}

/// Splits edge `e` at its midpoint, and each triangle on it in two (the new triangles and the
/// old ones, changed, are appended to `next`); nothing if one of them was split already this
/// pass through another edge. The midpoint's value in each cell comes from `mid_cache` or is
/// computed (dark cells: 0).
fn split_edge(
    mesh: &mut ReceiverMesh,
    light: &impl Probe,
    e: (u32, u32),
    edges: &mut EdgeMap,
    mid_cache: &mut MidCache,
    stats: &mut RefineStats,
    next: &mut Vec<u32>,
) {
    let Some(tris) = edges.get(&e).cloned() else {
        return;
    };
    if tris.iter().any(|&t| {
        let tri = mesh.triangles[t as usize];
        !(tri.contains(&e.0) && tri.contains(&e.1))
    }) {
        return;
    }
    let m = 0.5 * (mesh.positions[e.0 as usize] + mesh.positions[e.1 as usize]);
    let vm = mesh.positions.len() as u32;
    mesh.positions.push(m);
    stats.vertices += 1;
    edges.remove(&e);
    for &t in &tris {
        let tri = mesh.triangles[t as usize];
        let cell = mesh.tri_cell[t as usize];
        let cv = mesh.corner_values[t as usize];
        // Rotate so that the split edge is (k0 -> k1) and k2 is the apex.
        let k0 = (0..3)
            .find(|&k| key(tri[k], tri[(k + 1) % 3]) == e)
            .expect("edge of triangle");
        let (k1, k2) = ((k0 + 1) % 3, (k0 + 2) % 3);
        let (a, b, c) = (tri[k0], tri[k1], tri[k2]);
        let centroid =
            (mesh.positions[a as usize] + mesh.positions[b as usize] + mesh.positions[c as usize])
                / 3.0;
        let value = match mid_cache.get(&(e, cell)) {
            Some(&v) => v,
            None => {
                let by = shared_by(mesh, light, &tris, cell, m);
                let (v, computed) = light.value(by.map_or(cell, |b| b.0), m, centroid);
                stats.probes += computed as usize;
                mid_cache.insert((e, cell), v);
                if let Some((_, o)) = by {
                    mid_cache.insert((e, o), v);
                }
                v
            }
        };
        let value = if light.is_dark(cell, centroid) {
            0.0
        } else {
            value
        };
        // t becomes (a, m, c); the new triangle is (m, b, c).
        mesh.triangles[t as usize] = [a, vm, c];
        mesh.corner_values[t as usize] = [cv[k0], value, cv[k2]];
        let nt = mesh.triangles.len() as u32;
        mesh.triangles.push([vm, b, c]);
        mesh.corner_values.push([value, cv[k1], cv[k2]]);
        mesh.tri_cell.push(cell);
        mesh.cell_triangles[cell.0 as usize].push(nt);
        // Update the edge map.
        if let Some(v) = edges.get_mut(&key(b, c)) {
            for x in v.iter_mut() {
                if *x == t {
                    *x = nt;
                }
            }
        }
        edges.entry(key(a, vm)).or_default().push(t);
        edges.entry(key(vm, b)).or_default().push(nt);
        edges.entry(key(vm, c)).or_default().extend([t, nt]);
        next.push(t);
        next.push(nt);
    }
}

#[cfg(test)]
mod tests {
    use crate::dm::{DiscontinuityMesh, DmOptions};
    use crate::model::FaceId;
    use crate::model::desc::ObjectDesc;
    use crate::scene::Scene;
    use glam::DVec3;

    fn scene() -> Scene {
        let plate = ObjectDesc::cuboid(
            "plate",
            DVec3::new(-1.0, 1.0, -1.0),
            DVec3::new(0.5, 1.1, 0.6),
        );
        Scene::under_square_light(vec![plate], 0.6)
    }

    /// Refinement only adds vertices: the discontinuity mesh's vertices keep their places and
    /// values, no added vertex lies inside a dark cell (they are exact already), and some are
    /// added in the penumbra, where interpolation misses.
    #[test]
    fn refinement_adds_vertices_only_where_interpolation_can_miss() {
        let scene = scene();
        let plain = DiscontinuityMesh::build(&scene, DmOptions::unrefined());
        let refined = DiscontinuityMesh::build(&scene, DmOptions::default());
        let (a, b) = (
            plain.receiver(FaceId(0)).unwrap(),
            refined.receiver(FaceId(0)).unwrap(),
        );
        let n = a.dm_vertex_count();
        assert_eq!(n, b.dm_vertex_count());
        assert_eq!(a.positions()[..n], b.positions()[..n]);
        let corner_values = |r: &crate::dm::ReceiverResult, v: u32| -> Vec<f64> {
            let mut out: Vec<f64> = r
                .triangles()
                .iter()
                .zip(r.corner_values())
                .flat_map(|(t, c)| (0..3).filter(move |&k| t[k] == v).map(move |k| c[k]))
                .collect();
            out.sort_by(f64::total_cmp);
            out.dedup();
            out
        };
        for v in 0..n as u32 {
            assert_eq!(corner_values(a, v), corner_values(b, v), "vertex {v}");
        }
        assert!(
            b.positions().len() > n + 10,
            "{} added",
            b.positions().len() - n
        );
        for v in n as u32..b.positions().len() as u32 {
            let around: Vec<bool> = b
                .triangles()
                .iter()
                .zip(b.triangle_cells())
                .filter(|(t, _)| t.contains(&v))
                .map(|(_, &c)| b.cell(c).is_dark())
                .collect();
            assert!(around.iter().any(|d| !d), "vertex {v} inside a dark cell");
        }
    }
}
