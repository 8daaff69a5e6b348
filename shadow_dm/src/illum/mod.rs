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
        let e = if shared.iter().any(|c| dm.cells[c.0 as usize].is_lit()) {
            reference.irradiance_with_occluders_scratch(&sample(x), [], scratch)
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
            comparisons += common.len();
            reference.irradiance_with_occluders_scratch(&sample(x), common, scratch)
        };
        out.extend(shared.into_iter().map(|c| (c, e)));
    }
    (out, comparisons)
}

/// Fills the corner values of `mesh` (dark cells get 0).
pub fn illuminate(
    dm: &ReceiverDm,
    mesh: &mut ReceiverMesh,
    reference: &ExactReference,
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
        let (values, comparisons) =
            vertex_values_scratch(dm, reference, VertexId(i as u32), &mut scratch);
        stats.vertices += 1;
        stats.comparisons += comparisons;
        if values.iter().all(|(c, _)| dm.cells[c.0 as usize].is_dark()) {
            stats.dark += 1;
        } else if values.iter().any(|(c, _)| dm.cells[c.0 as usize].is_lit()) {
            stats.lit += 1;
        }
        per_vertex[i] = values;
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
