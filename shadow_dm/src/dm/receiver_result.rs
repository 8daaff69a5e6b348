//! One receiver's result: its cells, edges, triangles and corner values, read through
//! accessors (the half-edge structure stays inside).

use crate::cells::dcel::{CellId, HalfEdgeId, OUTSIDE, VertexId};
use crate::cells::dm_tree::{Carrier, CellValue, ReceiverDm};
use crate::mesh::triangles::ReceiverMesh;
use crate::model::FaceId;
use crate::reference::exact::ExactReference;
use crate::volumes::frame::ReceiverFrame;
use crate::volumes::shadow::EdgeKind;
use glam::DVec2;

/// One receiving face's discontinuity mesh: its cells (each lit, in penumbra with its occluder
/// list, or in umbra), the edges between them with what made each, and the conforming
/// triangles with an exact value at every corner that a renderer interpolates.
///
/// Positions are 2-D, in the receiver's [`frame`](ReceiverResult::frame) (`to_3d` maps them
/// back). Vertices `0 .. dm_vertex_count()` are the discontinuity mesh's; the rest were
/// added by refinement.
#[derive(Clone, Debug)]
pub struct ReceiverResult {
    /// Its DM-tree and cells.
    pub(crate) dm: ReceiverDm,
    /// Its triangles and corner values.
    pub(crate) mesh: ReceiverMesh,
    /// The faces whose shadows were merged into it (those whose penumbra meets it).
    pub(crate) occluders: Vec<FaceId>,
    /// The refinement tolerance its mesh was refined to (infinite: not refined).
    pub(crate) refined_to: f64,
}

/// An edge of a receiver's discontinuity mesh (between two cells, or a cell and the outside),
/// with what made it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DmEdge {
    /// Its end vertices (`a < b`).
    pub a: VertexId,
    /// See `a`.
    pub b: VertexId,
    /// Their positions (2-D, the receiver's frame).
    pub from: DVec2,
    /// See `from`.
    pub to: DVec2,
    /// The kind of discontinuity; `Construction` where the line that made it runs on past
    /// the true discontinuity (the BSP splits cells by whole lines).
    pub kind: EdgeKind,
    /// The occluding face that cast it, if any.
    pub occluder: Option<FaceId>,
}

impl ReceiverResult {
    /// The receiving face.
    pub fn face(&self) -> FaceId {
        self.dm.face
    }

    /// The face's 2-D frame (its plane, axes, and polygon in 2-D).
    pub fn frame(&self) -> &ReceiverFrame {
        &self.dm.frame
    }

    /// The faces whose shadows were merged into it (those whose penumbra meets it).
    pub fn occluders(&self) -> &[FaceId] {
        &self.occluders
    }

    /// The refinement tolerance (absolute) its mesh was refined to; infinite: not refined.
    pub fn refined_to(&self) -> f64 {
        self.refined_to
    }

    /// Vertex positions (2-D): the discontinuity mesh's first, then refinement's.
    pub fn positions(&self) -> &[DVec2] {
        &self.mesh.positions
    }

    /// How many of [`positions`](ReceiverResult::positions) are the discontinuity mesh's.
    pub fn dm_vertex_count(&self) -> usize {
        self.dm.dcel.vertex_count()
    }

    /// Triangles (counter-clockwise in the frame), as indices into the positions.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.mesh.triangles
    }

    /// The irradiance at each triangle's corners (a vertex on a contact edge carries a
    /// different value on either side).
    pub fn corner_values(&self) -> &[[f64; 3]] {
        &self.mesh.corner_values
    }

    /// The cell of each triangle.
    pub fn triangle_cells(&self) -> &[CellId] {
        &self.mesh.tri_cell
    }

    /// Number of cells (the outside not counted).
    pub fn cell_count(&self) -> usize {
        self.dm.dcel.cell_count() - 1
    }

    /// The ids of its cells (the outside, `CellId(0)`, not among them).
    pub fn cell_ids(&self) -> impl Iterator<Item = CellId> + use<> {
        (1..self.dm.dcel.cell_count() as u32).map(CellId)
    }

    /// What each cell is, in [`cell_ids`](ReceiverResult::cell_ids) order.
    pub fn cells(&self) -> impl Iterator<Item = &CellValue> + '_ {
        self.dm.cells.iter().skip(1)
    }

    /// What cell `c` is: lit, or its occluder list (umbra occluders first).
    pub fn cell(&self, c: CellId) -> &CellValue {
        &self.dm.cells[c.0 as usize]
    }

    /// Cell `c`'s polygon (counter-clockwise, 2-D).
    pub fn cell_polygon(&self, c: CellId) -> Vec<DVec2> {
        self.dm.dcel.cell_polygon(c)
    }

    /// Cell `c`'s area.
    pub fn cell_area(&self, c: CellId) -> f64 {
        self.dm.dcel.cell_area(c)
    }

    /// The cell containing 2-D point `p`.
    pub fn locate(&self, p: DVec2) -> CellId {
        self.dm.locate(p)
    }

    /// The position of vertex `v` of the discontinuity mesh.
    pub fn vertex_position(&self, v: VertexId) -> DVec2 {
        self.dm.dcel.position(v)
    }

    /// The cells around vertex `v` of the discontinuity mesh (not the outside).
    pub fn vertex_cells(&self, v: VertexId) -> impl Iterator<Item = CellId> + '_ {
        self.dm.dcel.vertex_cells(v).filter(|&c| c != OUTSIDE)
    }

    /// The exact value at vertex `v` of the discontinuity mesh for each cell around it, as
    /// the mesh computes it from the cells' occluder lists (the paper's three cases; dark
    /// cells 0, a contact's one-sided limits apart).
    pub fn vertex_values(&self, reference: &ExactReference, v: VertexId) -> Vec<(CellId, f64)> {
        crate::illum::vertex_values(&self.dm, reference, v).0
    }

    /// Every edge of the discontinuity mesh, once, with its kind and occluder.
    pub fn edges(&self) -> impl Iterator<Item = DmEdge> + '_ {
        let d = &self.dm.dcel;
        (0..d.half_count() as u32).filter_map(move |h| {
            let he = d.half(HalfEdgeId(h));
            let tw = d.half(he.twin);
            if he.origin.0 > tw.origin.0 {
                return None;
            }
            let (from, to) = (d.position(he.origin), d.position(tw.origin));
            Some(DmEdge {
                a: he.origin,
                b: tw.origin,
                from,
                to,
                kind: self.dm.edge_kind(he.carrier, from, to),
                occluder: self.dm.carriers[he.carrier as usize].occluder,
            })
        })
    }

    /// The lines that made its edges: the discontinuities merged (kind, occluder, true
    /// extent).
    pub fn carriers(&self) -> &[Carrier] {
        &self.dm.carriers
    }

    /// Checks the receiver's tree and cells (the DM-tree's sanity check: half-edge
    /// invariants, every leaf reachable, cells on the right side of every line above them,
    /// areas summing to the face's).
    ///
    /// # Panics
    /// On the first broken invariant.
    #[cfg(any(test, feature = "strict-checks"))]
    pub fn sanity_check(&self) {
        self.dm.sanity_check();
    }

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
