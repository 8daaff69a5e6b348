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

use crate::cells::dcel::{CellId, OUTSIDE, VertexId};
use crate::cells::dm_tree::ReceiverDm;
use crate::geom::tolerances::{CONTACT_EPS, INSIDE_STEP, NEAR_PLANE_CONTACTS};
use crate::mesh::triangles::ReceiverMesh;
use crate::model::FaceId;
use crate::reference::exact::{ExactReference, ReferenceScratch};

mod cache;
pub(crate) mod refine;

pub(crate) use cache::{
    CacheLog, Lookup, SharedLookup, ValueCache, cached_value, exact_value, lookup_value, value_key,
};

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
pub(crate) fn vertex_values(
    dm: &ReceiverDm,
    reference: &ExactReference,
    v: VertexId,
) -> (Vec<(CellId, f64)>, usize) {
    vertex_values_scratch(dm, reference, v, &mut ReferenceScratch::default())
}

/// As [`vertex_values`], reusing `scratch`.
pub(crate) fn vertex_values_scratch(
    dm: &ReceiverDm,
    reference: &ExactReference,
    v: VertexId,
    scratch: &mut ReferenceScratch,
) -> (Vec<(CellId, f64)>, usize) {
    let (values, comparisons, _) = vertex_values_cached(dm, reference, v, scratch, None);
    (values, comparisons)
}

/// As [`vertex_values_scratch`], looking the shared value up in (and storing it into)
/// `cache`; returns how many light clippings were made.
pub(crate) fn vertex_values_cached(
    dm: &ReceiverDm,
    reference: &ExactReference,
    v: VertexId,
    scratch: &mut ReferenceScratch,
    cache: Option<&mut ValueCache>,
) -> (Vec<(CellId, f64)>, usize, bool) {
    let mut work = VertexWork::default();
    let (comparisons, computed) =
        vertex_values_into(dm, reference, v, scratch, &mut { cache }, None, &mut work);
    (work.out, comparisons, computed)
}

/// Buffers reused from vertex to vertex.
#[derive(Default)]
struct VertexWork {
    out: Vec<(CellId, f64)>,
    cells: Vec<CellId>,
    shared: Vec<CellId>,
    contact: Vec<FaceId>,
    list: Vec<FaceId>,
}

/// The faces among `dm`'s cell lists and contact edges that come within a few tolerances of
/// its plane.
fn faces_near_plane(dm: &ReceiverDm, scene: &crate::scene::Scene) -> Vec<FaceId> {
    // Deduplicated as they come in a bit per face of the scene (a receiver's lists hold
    // thousands of entries, of a few faces; a hash set was 5 % of a drag frame), then sorted:
    // neither a sort of every entry nor a pass over every face of the scene per receiver (that
    // was a tenth of cubes_10k's build).
    let mut seen = vec![0u64; scene.faces().len().div_ceil(64)];
    let mut all: Vec<FaceId> = dm
        .cells
        .iter()
        .flat_map(|c| c.occluders.iter().map(|o| o.face))
        .chain(dm.carriers.iter().filter_map(|c| c.occluder))
        .filter(|&f| {
            let (w, b) = (f.0 as usize / 64, 1u64 << (f.0 % 64));
            let new = seen[w] & b == 0;
            seen[w] |= b;
            new
        })
        .collect();
    all.sort_unstable();
    let margin = NEAR_PLANE_CONTACTS * dm.eps() * CONTACT_EPS;
    let plane = &dm.frame.plane;
    all.retain(|&f| {
        let (lo, hi) = scene.face(f).vertices.iter().fold(
            (f64::INFINITY, f64::NEG_INFINITY),
            |(lo, hi), &p| {
                let d = plane.distance(p);
                (lo.min(d), hi.max(d))
            },
        );
        lo <= margin && hi >= -margin
    });
    all
}

/// The values at vertex `v` into `work.out`, through `cache`; `near` (sorted) holds the faces
/// that come near the receiver's plane (only those can touch it at a vertex; `None`: any
/// face may). Returns (clippings made, whether a value was computed).
fn vertex_values_into(
    dm: &ReceiverDm,
    reference: &ExactReference,
    v: VertexId,
    scratch: &mut ReferenceScratch,
    cache: &mut impl Lookup,
    near: Option<&[FaceId]>,
    work: &mut VertexWork,
) -> (usize, bool) {
    let VertexWork {
        out,
        cells,
        shared,
        contact,
        list,
    } = work;
    out.clear();
    cells.clear();
    shared.clear();
    contact.clear();
    cells.extend(dm.dcel.vertex_cells(v).filter(|&c| c != OUTSIDE));
    let x2 = dm.dcel.position(v);
    let x = dm.frame.to_3d(x2);
    let scene = reference.scene();
    let eps = dm.eps() * CONTACT_EPS;
    let mut comparisons = 0;
    let mut computed = false;
    // Faces touching the receiver at this vertex: from the contact edges around it.
    contact.extend(dm.dcel.vertex_halves(v).filter_map(|h| {
        let c = &dm.carriers[dm.dcel.half(h).carrier as usize];
        (c.kind == crate::volumes::shadow::EdgeKind::D0)
            .then_some(c.occluder)
            .flatten()
    }));
    let touches = |f: FaceId| {
        near.is_none_or(|n| n.binary_search(&f).is_ok()) && scene.face(f).is_near(x, eps)
    };
    let at_contact = contact.iter().any(|&f| touches(f));
    for &c in cells.iter() {
        let value = &dm.cells[c.0 as usize];
        if value.is_dark() {
            out.push((c, 0.0));
            continue;
        }
        let touching = at_contact || value.occluders.iter().any(|o| touches(o.face));
        if touching {
            let poly = dm.dcel.cell_polygon(c);
            let centroid = poly.iter().copied().sum::<glam::DVec2>() / poly.len() as f64;
            let inside = x2 + (centroid - x2) * INSIDE_STEP;
            list.clear();
            list.extend(value.occluders.iter().map(|o| o.face));
            let mut fresh = false;
            let e = lookup_value(dm, reference, inside, list, scratch, cache, &mut fresh);
            if fresh {
                comparisons += list.len();
                computed = true;
            }
            out.push((c, e));
        } else {
            shared.push(c);
        }
    }
    if !shared.is_empty() {
        let lit = shared.iter().any(|c| dm.cells[c.0 as usize].is_lit());
        list.clear();
        if !lit {
            // The occluders listed around the vertex. The paper intersects the lists (an
            // occluder missing from one cell around the vertex has its penumbra boundary
            // through it and hides nothing there); the union gives the same value when the
            // lists are exact, and stays exact where a cell missed an occluder by a sliver
            // thinner than the tolerance.
            list.extend(
                shared
                    .iter()
                    .flat_map(|c| dm.cells[c.0 as usize].occluders.iter().map(|o| o.face)),
            );
            list.sort_unstable();
            list.dedup();
        }
        let mut fresh = false;
        let e = lookup_value(dm, reference, x2, list, scratch, cache, &mut fresh);
        if fresh {
            comparisons += list.len();
            computed = true;
        }
        out.extend(shared.iter().map(|&c| (c, e)));
    }
    (comparisons, computed)
}

/// As [`illuminate`], reusing and filling `cache` (in the pass the caller began);
/// `computed` counts the vertices whose value had to be computed. Where `parallel`, the
/// vertices are shared out to every thread (the same values, and the cache as one thread
/// leaves it).
pub(crate) fn illuminate_cached(
    dm: &ReceiverDm,
    mesh: &mut ReceiverMesh,
    reference: &ExactReference,
    cache: Option<&mut ValueCache>,
    parallel: bool,
) -> IllumStats {
    let mut used = vec![false; mesh.positions.len()];
    for t in &mesh.triangles {
        for &v in t {
            used[v as usize] = true;
        }
    }
    illuminate_marked(dm, mesh, reference, (cache, parallel), &used, None)
}

/// As [`illuminate_cached`], for a mesh whose corner values are right already except at the
/// vertices of the cells `dirty` marks (a drag frame: the tree of the frame before the dragged
/// object's shadows were merged, whose values are known, and the cells those shadows split,
/// cut or listed in). Only the vertices of dirty cells are illuminated, and only the corners
/// at them (in any cell) are written; a vertex all of whose cells are clean has the cells,
/// lists, contacts and position it had, so its value cannot have changed.
pub(crate) fn illuminate_dirty(
    dm: &ReceiverDm,
    mesh: &mut ReceiverMesh,
    reference: &ExactReference,
    (cache, parallel): (Option<&mut ValueCache>, bool),
    dirty: &[bool],
) -> IllumStats {
    let mut marked = vec![false; mesh.positions.len()];
    for (c, &d) in dirty.iter().enumerate() {
        if d && c != OUTSIDE.0 as usize {
            for v in dm.dcel.cell_vertices(CellId(c as u32)) {
                marked[v.0 as usize] = true;
            }
        }
    }
    // Only the triangles of cells around a marked vertex have corners to write.
    let mut near = vec![false; mesh.cell_triangles.len()];
    for (v, _) in marked.iter().enumerate().filter(|(_, m)| **m) {
        for c in dm.dcel.vertex_cells(VertexId(v as u32)) {
            near[c.0 as usize] = true;
        }
    }
    let mut tris: Vec<u32> = near
        .iter()
        .enumerate()
        .filter(|(c, n)| **n && *c != OUTSIDE.0 as usize)
        .flat_map(|(c, _)| mesh.cell_triangles[c].iter().copied())
        .collect();
    tris.sort_unstable();
    illuminate_marked(dm, mesh, reference, (cache, parallel), &marked, Some(&tris))
}

/// Fewest vertices worth sharing out to several threads.
const PARALLEL_VERTICES: usize = 512;
/// Vertices a thread takes at a time.
const VERTEX_CHUNK: usize = 256;

/// The values of vertices `ids`, in order: all of them in `values`, vertex `ids[k]`'s at
/// `values[ends[k - 1]..ends[k]]`.
#[derive(Default)]
struct VertexValues {
    values: Vec<(CellId, f64)>,
    ends: Vec<u32>,
    stats: IllumStats,
}

/// The values of vertices `ids` through `cache`.
fn values_of(
    dm: &ReceiverDm,
    reference: &ExactReference,
    ids: &[u32],
    near: &[FaceId],
    cache: &mut impl Lookup,
) -> VertexValues {
    let mut out = VertexValues::default();
    let mut scratch = ReferenceScratch::default();
    let mut work = VertexWork::default();
    let stats = &mut out.stats;
    for &i in ids {
        let v = VertexId(i);
        let (comparisons, computed) =
            vertex_values_into(dm, reference, v, &mut scratch, cache, Some(near), &mut work);
        stats.vertices += 1;
        stats.computed += computed as usize;
        stats.comparisons += comparisons;
        let vals = &work.out;
        if vals.iter().all(|(c, _)| dm.cells[c.0 as usize].is_dark()) {
            stats.dark += 1;
        } else if vals.iter().any(|(c, _)| dm.cells[c.0 as usize].is_lit()) {
            stats.lit += 1;
        }
        out.values.extend_from_slice(vals);
        out.ends.push(out.values.len() as u32);
    }
    out
}

/// [`values_of`] on every thread, a chunk of vertices at a time, the cache shared: each
/// chunk's hits and new values are applied to it afterwards, in order.
fn values_at_once(
    dm: &ReceiverDm,
    reference: &ExactReference,
    ids: &[u32],
    near: &[FaceId],
    cache: Option<&mut ValueCache>,
) -> VertexValues {
    use rayon::prelude::*;
    let shared = cache.as_deref();
    let chunks: Vec<(VertexValues, CacheLog)> = ids
        .par_chunks(VERTEX_CHUNK)
        .map(|chunk| {
            let mut lookup = SharedLookup {
                cache: shared,
                log: CacheLog::default(),
            };
            (
                values_of(dm, reference, chunk, near, &mut lookup),
                lookup.log,
            )
        })
        .collect();
    let mut out = VertexValues::default();
    let mut cache = cache;
    for (part, log) in chunks {
        if let Some(c) = cache.as_deref_mut() {
            c.apply(&log);
        }
        let base = out.values.len() as u32;
        out.values.extend(part.values);
        out.ends.extend(part.ends.iter().map(|e| e + base));
        let (s, p) = (&mut out.stats, part.stats);
        s.vertices += p.vertices;
        s.lit += p.lit;
        s.dark += p.dark;
        s.comparisons += p.comparisons;
        s.computed += p.computed;
    }
    out
}

/// Illuminates the marked vertices (in order; on every thread where `parallel` and they are
/// many) and writes the corners at them, in `tris` (all triangles if `None`).
fn illuminate_marked(
    dm: &ReceiverDm,
    mesh: &mut ReceiverMesh,
    reference: &ExactReference,
    (cache, parallel): (Option<&mut ValueCache>, bool),
    marked: &[bool],
    tris: Option<&[u32]>,
) -> IllumStats {
    let near = faces_near_plane(dm, reference.scene());
    let ids: Vec<u32> = (0..marked.len() as u32)
        .filter(|&i| marked[i as usize])
        .collect();
    let all = if parallel && ids.len() >= PARALLEL_VERTICES {
        values_at_once(dm, reference, &ids, &near, cache)
    } else {
        values_of(dm, reference, &ids, &near, &mut { cache })
    };
    // Per vertex, its values (a range of `all.values`).
    let mut range = vec![(0u32, 0u32); mesh.positions.len()];
    let mut start = 0;
    for (&i, &end) in ids.iter().zip(&all.ends) {
        range[i as usize] = (start, end);
        start = end;
    }
    let values = &all.values;
    let mut write = |t: usize| {
        let cell = mesh.tri_cell[t];
        for (k, &v) in mesh.triangles[t].iter().enumerate() {
            if marked[v as usize] {
                let (a, b) = range[v as usize];
                mesh.corner_values[t][k] = values[a as usize..b as usize]
                    .iter()
                    .find(|(c, _)| *c == cell)
                    .map_or(0.0, |(_, e)| *e);
            }
        }
    };
    match tris {
        Some(tris) => tris.iter().for_each(|&t| write(t as usize)),
        None => (0..mesh.triangles.len()).for_each(write),
    }
    all.stats
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dm::{DiscontinuityMesh, DmOptions};
    use crate::model::desc::ObjectDesc;
    use crate::reference::exact::SamplePoint;
    use crate::scene::Scene;
    use glam::DVec3;

    /// A floor under a light, with a plate floating over it and a box standing on it.
    fn scene() -> Scene {
        Scene::under_square_light(
            vec![
                ObjectDesc::cuboid(
                    "plate",
                    DVec3::new(-1.5, 1.0, -1.0),
                    DVec3::new(0.0, 1.1, 1.0),
                ),
                ObjectDesc::cuboid("box", DVec3::new(1.0, 0.0, -0.5), DVec3::new(2.0, 0.8, 0.5)),
            ],
            0.4,
        )
    }

    /// A vertex of the floor: where it is, its value per cell around it, and those cells.
    type FloorVertex = (DVec3, Vec<(CellId, f64)>, Vec<CellValue>);

    /// Every value at every vertex of the floor's unrefined mesh, per cell.
    fn floor_values(scene: &Scene) -> Vec<FloorVertex> {
        let dm = DiscontinuityMesh::build(scene, DmOptions::unrefined());
        let reference = ExactReference::of_light(scene.light_view(0));
        let r = dm.receiver(FaceId(0)).unwrap();
        (0..r.dm.dcel.vertex_count() as u32)
            .map(|v| {
                let (values, _) = vertex_values(&r.dm, &reference, VertexId(v));
                let cells = values
                    .iter()
                    .map(|&(c, _)| r.dm.cells[c.0 as usize].clone())
                    .collect();
                let x = r.dm.frame.to_3d(r.dm.dcel.position(VertexId(v)));
                (x, values, cells)
            })
            .collect()
    }

    use crate::cells::dm_tree::CellValue;

    /// The paper's three cases (Section 3.4): a vertex of a lit cell sees the whole light, a
    /// cell in an umbra is dark at its corner, and any other corner has the light clipped by
    /// the occluders its cell lists, which is `E*` there (away from contacts, where each cell
    /// has its own limit).
    #[test]
    fn vertices_follow_the_three_cases() {
        let scene = scene();
        let reference = ExactReference::new(&scene);
        let (mut lit, mut dark, mut penumbra) = (0, 0, 0);
        for (x, values, cells) in floor_values(&scene) {
            let p = SamplePoint {
                face: Some(FaceId(0)),
                position: x,
                normal: DVec3::Y,
            };
            let touching = scene.faces()[1..].iter().any(|f| f.is_near(x, 1e-6));
            for ((_, e), cell) in values.iter().zip(&cells) {
                if cell.is_dark() {
                    assert_eq!(*e, 0.0, "dark cell at {x}");
                    dark += 1;
                } else if cell.is_lit() && !touching {
                    let full = reference.irradiance_with_occluders(&p, []);
                    assert!(
                        (e - full).abs() <= 1e-12 * full,
                        "lit at {x}: {e} vs {full}"
                    );
                    lit += 1;
                } else if !touching {
                    let exact = reference.irradiance_on(FaceId(0), x);
                    assert!(
                        (e - exact).abs() <= 1e-9,
                        "penumbra at {x}: {e} vs E* {exact}"
                    );
                    penumbra += 1;
                }
            }
        }
        assert!(
            lit > 0 && dark > 0 && penumbra > 10,
            "{lit} {dark} {penumbra}"
        );
    }

    /// A corner of the box's footprint on the floor carries, per cell around it, the limit
    /// from inside that cell: dark under the box, light outside it.
    #[test]
    fn a_contact_corner_has_a_limit_per_cell() {
        let scene = scene();
        let corner = DVec3::new(1.0, 0.0, -0.5);
        let (_, values, cells) = floor_values(&scene)
            .into_iter()
            .find(|(x, ..)| (*x - corner).length() < 1e-9)
            .expect("the footprint's corner is a vertex");
        assert!(cells.iter().any(|c| c.is_dark()));
        let brightest = values.iter().map(|v| v.1).fold(0.0, f64::max);
        assert!(brightest > 0.1, "{values:?}");
    }

    /// A value cache gives the same values a second time without clipping the light again.
    #[test]
    fn a_cache_answers_what_it_holds() {
        let scene = scene();
        let dm = DiscontinuityMesh::build(&scene, DmOptions::unrefined());
        let reference = ExactReference::of_light(scene.light_view(0));
        let r = dm.receiver(FaceId(0)).unwrap();
        let mut cache = ValueCache::new();
        cache.begin(None);
        let mut s = ReferenceScratch::default();
        let mut first = Vec::new();
        let mut computed = 0;
        for v in 0..r.dm.dcel.vertex_count() as u32 {
            let (values, _, c) =
                vertex_values_cached(&r.dm, &reference, VertexId(v), &mut s, Some(&mut cache));
            computed += c as usize;
            first.push(values);
        }
        cache.end();
        cache.begin(None);
        for v in 0..r.dm.dcel.vertex_count() as u32 {
            let (values, comparisons, c) =
                vertex_values_cached(&r.dm, &reference, VertexId(v), &mut s, Some(&mut cache));
            assert!(!c && comparisons == 0, "vertex {v} computed again");
            assert_eq!(values, first[v as usize]);
        }
        assert!(computed > 10);
    }
}
