//! Triangles of a receiver's cells, with a value per triangle corner.

use glam::DVec2;

use crate::cells::dcel::{CellId, Dcel, OUTSIDE, VertexId};
use crate::geom::predicates::{Sign, orient2d};
use crate::geom::tolerances::EAR_SLIVER_REL;

/// The triangle mesh of one receiver. Vertices are the subdivision's vertices (shared by all
/// cells around them, so the mesh is conforming); corner values may differ across a D0 edge.
#[derive(Clone, Debug, Default)]
pub(crate) struct ReceiverMesh {
    /// 2-D positions in the receiver's frame (one per subdivision vertex).
    pub positions: Vec<DVec2>,
    /// Triangles (counter-clockwise), as vertex indices.
    pub triangles: Vec<[u32; 3]>,
    /// The cell of each triangle.
    pub tri_cell: Vec<CellId>,
    /// Irradiance at each triangle corner.
    pub corner_values: Vec<[f64; 3]>,
    /// Per cell, its triangles (inline up to four, so that building a mesh allocates less).
    pub cell_triangles: Vec<smallvec::SmallVec<[u32; 4]>>,
}

/// Triangulates a convex loop (possibly with collinear vertices) by ear clipping: at each step
/// the strictly convex ear of largest area whose removal leaves a polygon with area (so that no
/// collinear vertex is left stranded on a long edge: every vertex ends up in a triangle and the
/// mesh stays conforming). Never emits a degenerate triangle.
pub(crate) fn triangulate_convex(
    verts: &[VertexId],
    pos: impl Fn(VertexId) -> DVec2,
) -> Vec<[VertexId; 3]> {
    // Start at the lowest corner (by x, then y), so that a cell triangulates the same way
    // whatever its loop starts at: a rebuilt tree gives the same triangles, and refinement
    // probes the same points.
    let start = (0..verts.len())
        .min_by(|&i, &j| {
            let (p, q) = (pos(verts[i]), pos(verts[j]));
            p.x.total_cmp(&q.x).then(p.y.total_cmp(&q.y))
        })
        .unwrap_or(0);
    let mut v: Vec<VertexId> = verts[start..]
        .iter()
        .chain(&verts[..start])
        .copied()
        .collect();
    let mut out = Vec::with_capacity(v.len().saturating_sub(2));
    let area_of = |v: &[VertexId]| {
        crate::geom::poly2d::signed_area(&v.iter().map(|&x| pos(x)).collect::<Vec<_>>())
    };
    let mut area = area_of(&v);
    while v.len() >= 3 {
        let n = v.len();
        let mut best: Option<(usize, f64, bool)> = None;
        for i in 0..n {
            let (a, b, c) = (v[(i + n - 1) % n], v[i], v[(i + 1) % n]);
            let (pa, pb, pc) = (pos(a), pos(b), pos(c));
            if orient2d(pa, pb, pc) != Sign::Positive {
                continue;
            }
            let ear = 0.5 * (pb - pa).perp_dot(pc - pa);
            let safe = n == 3 || area - ear > EAR_SLIVER_REL * area;
            let better = match best {
                None => true,
                Some((_, ba, bs)) => (safe && !bs) || (safe == bs && ear > ba),
            };
            if better {
                best = Some((i, ear, safe));
            }
        }
        let Some((i, ear, _)) = best else {
            // Rounding left a remainder with no strictly convex corner (all of it within
            // rounding of a line): fan it, so that every vertex stays in a triangle and the
            // mesh stays conforming; these triangles have (almost) no area.
            for k in 1..v.len() - 1 {
                out.push([v[0], v[k], v[k + 1]]);
            }
            break;
        };
        out.push([v[(i + n - 1) % n], v[i], v[(i + 1) % n]]);
        v.remove(i);
        area -= ear;
    }
    out
}

impl ReceiverMesh {
    /// Triangulates every inner cell of `dcel`; corner values are filled in later.
    pub(crate) fn from_dcel(dcel: &Dcel) -> ReceiverMesh {
        let mut m = ReceiverMesh {
            positions: dcel.positions().to_vec(),
            cell_triangles: vec![Default::default(); dcel.cell_count()],
            ..Default::default()
        };
        for c in 1..dcel.cell_count() as u32 {
            m.triangulate_cell(dcel, CellId(c));
        }
        m
    }

    /// As [`ReceiverMesh::from_dcel`], for a subdivision made from `base`'s by splitting
    /// cells: the cells `dirty` (one flag per cell) does not mark, and `base` has, kept their
    /// loops, so they keep `base`'s triangles and corner values; the others are triangulated
    /// afresh with zero corner values. The triangles come in the same order.
    pub(crate) fn from_dcel_reusing(
        dcel: &Dcel,
        base: &ReceiverMesh,
        dirty: &[bool],
    ) -> ReceiverMesh {
        let nc = dcel.cell_count();
        // Room for the new cells' triangles too (a drag frame's shadows split hundreds of a
        // refined base's cells: growing the vectors copied them whole, twice).
        let room = base.triangles.len() + 3 * nc.saturating_sub(base.cell_triangles.len()) + 16;
        let mut m = ReceiverMesh {
            positions: dcel.positions().to_vec(),
            cell_triangles: vec![Default::default(); nc],
            triangles: Vec::with_capacity(room),
            tri_cell: Vec::with_capacity(room),
            corner_values: Vec::with_capacity(room),
        };
        for (c, &changed) in dirty.iter().enumerate().take(nc).skip(1) {
            if c < base.cell_triangles.len() && !changed {
                for &t in &base.cell_triangles[c] {
                    m.cell_triangles[c].push(m.triangles.len() as u32);
                    m.triangles.push(base.triangles[t as usize]);
                    m.tri_cell.push(CellId(c as u32));
                    m.corner_values.push(base.corner_values[t as usize]);
                }
            } else {
                m.triangulate_cell(dcel, CellId(c as u32));
            }
        }
        m
    }

    fn triangulate_cell(&mut self, dcel: &Dcel, cell: CellId) {
        debug_assert_ne!(cell, OUTSIDE);
        let loop_: Vec<VertexId> = dcel.cell_vertices(cell).collect();
        for t in triangulate_convex(&loop_, |v| dcel.position(v)) {
            self.cell_triangles[cell.0 as usize].push(self.triangles.len() as u32);
            self.triangles.push(t.map(|v| v.0));
            self.tri_cell.push(cell);
            self.corner_values.push([0.0; 3]);
        }
    }

    /// Linear interpolation of the corner values at `p`, in cell `cell` (the triangle of the
    /// cell whose barycentric coordinates at `p` are least negative).
    pub(crate) fn interpolate(&self, cell: CellId, p: DVec2) -> f64 {
        let mut best: Option<(f64, f64)> = None;
        for &t in &self.cell_triangles[cell.0 as usize] {
            let [a, b, c] = self.triangles[t as usize].map(|i| self.positions[i as usize]);
            let area = (b - a).perp_dot(c - a);
            if area <= 0.0 {
                continue;
            }
            let wa = (b - p).perp_dot(c - p) / area;
            let wb = (c - p).perp_dot(a - p) / area;
            let wc = 1.0 - wa - wb;
            let worst = wa.min(wb).min(wc);
            if best.is_none_or(|(bw, _)| worst > bw) {
                let [va, vb, vc] = self.corner_values[t as usize];
                let (wa, wb, wc) = (wa.clamp(0.0, 1.0), wb.clamp(0.0, 1.0), wc.clamp(0.0, 1.0));
                let s = wa + wb + wc;
                best = Some((worst, (wa * va + wb * vb + wc * vc) / s));
            }
        }
        best.map_or(0.0, |b| b.1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn convex_loops_with_collinear_vertices_triangulate_without_slivers() {
        let pts = [
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(2.0, 0.0),
            DVec2::new(3.0, 0.0),
            DVec2::new(3.0, 1.0),
            DVec2::new(1.5, 1.0),
            DVec2::new(0.0, 1.0),
        ];
        let ids: Vec<VertexId> = (0..pts.len() as u32).map(VertexId).collect();
        let tris = triangulate_convex(&ids, |v| pts[v.0 as usize]);
        assert_eq!(tris.len(), pts.len() - 2);
        let mut area = 0.0;
        for t in &tris {
            let [a, b, c] = t.map(|v| pts[v.0 as usize]);
            let x = (b - a).perp_dot(c - a);
            assert!(x > 0.0);
            area += 0.5 * x;
        }
        assert!((area - 3.0).abs() < 1e-12);
    }
}
