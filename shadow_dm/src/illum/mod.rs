//! Vertex illumination by the paper's three cases (Section 3.4), from the cells' occluder
//! lists only: no search of the scene.
//!
//! For a vertex and the cells around it:
//! 1. a cell around it is unoccluded: the vertex sees the whole light (clipped to the horizon);
//! 2. a cell is in an umbra: that cell's corner is dark (a D0 vertex thus keeps, for its other
//!    cells, the value it has outside the occluder);
//! 3. otherwise the light is clipped by the occluders the (non-umbra) cells around it list.
//!
//! The tests are made in this order, so that a D0 vertex does not leak light into an umbra.

use crate::dmtree::receiver::ReceiverDm;
use crate::mesh::dcel::{CellId, OUTSIDE, VertexId};
use crate::mesh::triangles::ReceiverMesh;
use crate::model::FaceId;
use crate::reference::exact::{ExactReference, ReferenceScratch, SamplePoint};

/// Counts from illuminating one receiver.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct IllumStats {
    /// Vertices illuminated.
    pub vertices: usize,
    /// Of which fully lit (case 1).
    pub lit: usize,
    /// Of which dark in every cell around them.
    pub dark: usize,
    /// Light/occluder clippings made (case 3).
    pub comparisons: usize,
    /// Vertices whose value was computed (not found in a value cache).
    pub computed: usize,
}

/// The corner values of vertex `v` for each cell around it (dark cells get 0), and the number
/// of occluders clipped.
///
/// A cell whose list holds a face whose plane passes through the vertex (a contact: the face
/// touches the receiver there) gets its own value, the limit from inside the cell, evaluated
/// a hair inside it; the other bright cells share one value by the three cases.
pub fn vertex_values(
    dm: &ReceiverDm,
    reference: &ExactReference,
    v: VertexId,
) -> (Vec<(CellId, f64)>, usize) {
    vertex_values_scratch(dm, reference, v, &mut ReferenceScratch::default())
}

/// As [`vertex_values`], reusing `scratch`.
pub fn vertex_values_scratch(
    dm: &ReceiverDm,
    reference: &ExactReference,
    v: VertexId,
    scratch: &mut ReferenceScratch,
) -> (Vec<(CellId, f64)>, usize) {
    let (values, comparisons, _) = vertex_values_cached(dm, reference, v, scratch, None);
    (values, comparisons)
}

/// Values already computed, keyed by a vertex's position and the occluders around it: a
/// vertex whose place and lists did not change since they were computed keeps its value.
/// Values depending on a face of the `volatile` object (one being moved) are never kept.
/// Only values used by the last illumination are kept, so the cache does not grow over a long
/// drag.
#[derive(Clone, Debug, Default)]
pub struct ValueCache {
    values: std::collections::HashMap<u64, f64>,
    /// Values used (found or computed) by the illumination in progress.
    used: std::collections::HashMap<u64, f64>,
    /// The object whose faces move between uses.
    pub volatile: Option<crate::model::ObjectId>,
}

impl ValueCache {
    /// An empty cache for values that do not depend on `volatile`.
    pub fn new(volatile: Option<crate::model::ObjectId>) -> ValueCache {
        ValueCache {
            values: Default::default(),
            used: Default::default(),
            volatile,
        }
    }

    /// Number of values kept.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Whether it is empty.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    fn get(&mut self, key: u64) -> Option<f64> {
        let e = self.values.get(&key).copied()?;
        self.used.insert(key, e);
        Some(e)
    }

    fn put(&mut self, key: u64, e: f64) {
        self.used.insert(key, e);
    }

    /// Ends an illumination: what it did not use is forgotten.
    fn end(&mut self) {
        self.values = std::mem::take(&mut self.used);
    }
}

fn value_key(p: glam::DVec2, lit: bool, list: &[FaceId]) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    p.x.to_bits().hash(&mut h);
    p.y.to_bits().hash(&mut h);
    lit.hash(&mut h);
    list.hash(&mut h);
    h.finish()
}

/// As [`vertex_values_scratch`], looking the shared value up in (and storing it into)
/// `cache`; returns how many light clippings were made.
pub fn vertex_values_cached(
    dm: &ReceiverDm,
    reference: &ExactReference,
    v: VertexId,
    scratch: &mut ReferenceScratch,
    mut cache: Option<&mut ValueCache>,
) -> (Vec<(CellId, f64)>, usize, bool) {
    let cells: Vec<CellId> = dm.dcel.vertex_cells(v).filter(|&c| c != OUTSIDE).collect();
    let x2 = dm.dcel.position(v);
    let x = dm.frame.to_3d(x2);
    let scene = reference.scene();
    let eps = dm.eps() * 4.0;
    let sample = |p| SamplePoint {
        face: Some(dm.face),
        position: p,
        normal: dm.frame.plane.normal,
    };
    let mut out = Vec::with_capacity(cells.len());
    let mut comparisons = 0;
    let mut computed = false;
    let mut shared: Vec<CellId> = Vec::new();
    // Faces touching the receiver at this vertex: from the contact edges around it.
    let contact: Vec<FaceId> = dm
        .dcel
        .vertex_halves(v)
        .filter_map(|h| {
            let c = &dm.carriers[dm.dcel.half(h).carrier as usize];
            (c.kind == crate::volumes::shadow::EdgeKind::D0)
                .then_some(c.occluder)
                .flatten()
        })
        .collect();
    let touches = |f: FaceId| {
        let face = scene.face(f);
        crate::reference::monte_carlo::point_near_face(x, face, eps)
    };
    let at_contact = contact.iter().any(|&f| touches(f));
    for &c in &cells {
        let value = &dm.cells[c.0 as usize];
        if value.is_dark() {
            out.push((c, 0.0));
            continue;
        }
        let touching = at_contact || value.occluders.iter().any(|o| touches(o.face));
        if touching {
            let poly = dm.dcel.cell_polygon(c);
            let centroid = poly.iter().copied().sum::<glam::DVec2>() / poly.len() as f64;
            let inside = dm.frame.to_3d(x2 + (centroid - x2) * 1e-7);
            comparisons += value.occluders.len();
            computed = true;
            let e = reference.irradiance_with_occluders_scratch(
                &sample(inside),
                value.occluders.iter().map(|o| o.face),
                scratch,
            );
            out.push((c, e));
        } else {
            shared.push(c);
        }
    }
    if !shared.is_empty() {
        let lit = shared.iter().any(|c| dm.cells[c.0 as usize].is_lit());
        let e = if lit {
            let key = value_key(x2, true, &[]);
            match cache
                .as_deref_mut()
                .and_then(|c| c.values.get(&key).copied())
            {
                Some(e) => e,
                None => {
                    computed = true;
                    let e = reference.irradiance_with_occluders_scratch(&sample(x), [], scratch);
                    if let Some(c) = cache.as_deref_mut() {
                        c.values.insert(key, e);
                    }
                    e
                }
            }
        } else {
            // The occluders listed around the vertex. The paper intersects the lists (an
            // occluder missing from one cell around the vertex has its penumbra boundary
            // through it and hides nothing there); the union gives the same value when the
            // lists are exact, and stays exact where a cell missed an occluder by a sliver
            // thinner than the tolerance.
            let mut common: Vec<FaceId> = shared
                .iter()
                .flat_map(|c| dm.cells[c.0 as usize].occluders.iter().map(|o| o.face))
                .collect();
            common.sort();
            common.dedup();
            let key = value_key(x2, false, &common);
            let volatile = cache.as_deref().and_then(|c| c.volatile);
            let cache = if common
                .iter()
                .any(|&f| Some(scene.face(f).object) == volatile)
            {
                None
            } else {
                cache
            };
            let mut cache = cache;
            match cache.as_deref_mut().and_then(|c| c.get(key)) {
                Some(e) => e,
                None => {
                    computed = true;
                    comparisons += common.len();
                    let e =
                        reference.irradiance_with_occluders_scratch(&sample(x), common, scratch);
                    if let Some(c) = cache {
                        c.put(key, e);
                    }
                    e
                }
            }
        };
        out.extend(shared.into_iter().map(|c| (c, e)));
    }
    (out, comparisons, computed)
}

/// Fills the corner values of `mesh` (dark cells get 0).
pub fn illuminate(
    dm: &ReceiverDm,
    mesh: &mut ReceiverMesh,
    reference: &ExactReference,
) -> IllumStats {
    illuminate_cached(dm, mesh, reference, None)
}

/// As [`illuminate`], reusing and filling `cache`; `vertices` counts only the vertices whose
/// value had to be computed.
pub fn illuminate_cached(
    dm: &ReceiverDm,
    mesh: &mut ReceiverMesh,
    reference: &ExactReference,
    mut cache: Option<&mut ValueCache>,
) -> IllumStats {
    let mut stats = IllumStats::default();
    let mut scratch = ReferenceScratch::default();
    let mut per_vertex: Vec<Vec<(CellId, f64)>> = vec![Vec::new(); mesh.positions.len()];
    let mut used = vec![false; mesh.positions.len()];
    for t in &mesh.triangles {
        for &v in t {
            used[v as usize] = true;
        }
    }
    for (i, u) in used.iter().enumerate() {
        if !u {
            continue;
        }
        let (values, comparisons, computed) = vertex_values_cached(
            dm,
            reference,
            VertexId(i as u32),
            &mut scratch,
            cache.as_deref_mut(),
        );
        stats.vertices += 1;
        if computed {
            stats.computed += 1;
        }
        stats.comparisons += comparisons;
        if values.iter().all(|(c, _)| dm.cells[c.0 as usize].is_dark()) {
            stats.dark += 1;
        } else if values.iter().any(|(c, _)| dm.cells[c.0 as usize].is_lit()) {
            stats.lit += 1;
        }
        per_vertex[i] = values;
    }
    if let Some(c) = cache {
        c.end();
    }
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let cell = mesh.tri_cell[t];
        mesh.corner_values[t] = tri.map(|v| {
            per_vertex[v as usize]
                .iter()
                .find(|(c, _)| *c == cell)
                .map_or(0.0, |(_, e)| *e)
        });
    }
    stats
}
