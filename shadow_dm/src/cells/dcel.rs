//! A half-edge (winged-edge) planar subdivision of one receiver: topology only, through typed
//! `u32` handles; positions live in a separate array. Cells are convex polygons; splitting an
//! edge splits it for both cells that share it, so the subdivision is conforming (no
//! T-junctions) by construction, and every vertex finds its cells by walking around it.

use glam::DVec2;

use crate::geom::line2::Line2;
use crate::geom::predicates::Sign;

/// A vertex handle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct VertexId(pub u32);

/// A half-edge handle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) struct HalfEdgeId(pub u32);

/// A cell (face of the subdivision) handle. Cell 0 is the outside (`OUT*`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct CellId(pub u32);

/// The outside of the receiver.
pub(crate) const OUTSIDE: CellId = CellId(0);

/// One half of an edge.
#[derive(Clone, Copy, Debug)]
pub(crate) struct HalfEdge {
    /// Start vertex.
    pub origin: VertexId,
    /// The opposite half.
    pub twin: HalfEdgeId,
    /// Next half-edge around the cell (counter-clockwise for inner cells).
    pub next: HalfEdgeId,
    /// Previous half-edge around the cell.
    pub prev: HalfEdgeId,
    /// The cell on its left.
    pub cell: CellId,
    /// What made the edge (an index the owner interprets), shared by both halves and by the
    /// pieces an edge is split into.
    pub carrier: u32,
}

/// A copy of `v` with room for `extra` more items (one allocation, no growth soon after).
pub(crate) fn roomy<T: Clone>(v: &[T], extra: usize) -> Vec<T> {
    let mut out = Vec::with_capacity(v.len() + extra);
    out.extend_from_slice(v);
    out
}

/// The subdivision.
#[derive(Clone, Debug, Default)]
pub(crate) struct Dcel {
    halves: Vec<HalfEdge>,
    /// One outgoing half-edge per vertex.
    vertex_half: Vec<HalfEdgeId>,
    /// One half-edge per cell.
    cell_half: Vec<HalfEdgeId>,
    /// Vertex positions (geometry, kept apart from the topology above).
    positions: Vec<DVec2>,
    /// When on, the cells whose loop or value changed since [`Dcel::start_log`] (with
    /// repeats).
    log: Option<Vec<CellId>>,
}

/// How a cell lies against a line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Split {
    /// Wholly on the front side (or on the line).
    Front,
    /// Wholly on the back side.
    Back,
    /// Cut in two: the cell kept its id for the front part; `back` is new.
    Both {
        /// The new cell on the back side.
        back: CellId,
    },
}

impl Dcel {
    /// The subdivision of the plane by one convex counter-clockwise polygon: cell 0 outside,
    /// cell 1 inside. Every boundary edge gets `carrier`.
    pub(crate) fn from_polygon(poly: &[DVec2], carrier: impl Fn(usize) -> u32) -> Dcel {
        let n = poly.len();
        let mut d = Dcel {
            positions: poly.to_vec(),
            vertex_half: (0..n).map(|i| HalfEdgeId(2 * i as u32)).collect(),
            cell_half: vec![HalfEdgeId(1), HalfEdgeId(0)],
            halves: Vec::with_capacity(2 * n),
            log: None,
        };
        // Half 2i: inner, i -> i+1. Half 2i+1: outer, i+1 -> i.
        for i in 0..n {
            let next = (i + 1) % n;
            let prev = (i + n - 1) % n;
            d.halves.push(HalfEdge {
                origin: VertexId(i as u32),
                twin: HalfEdgeId(2 * i as u32 + 1),
                next: HalfEdgeId(2 * next as u32),
                prev: HalfEdgeId(2 * prev as u32),
                cell: CellId(1),
                carrier: carrier(i),
            });
            d.halves.push(HalfEdge {
                origin: VertexId(next as u32),
                twin: HalfEdgeId(2 * i as u32),
                next: HalfEdgeId(2 * prev as u32 + 1),
                prev: HalfEdgeId(2 * next as u32 + 1),
                cell: OUTSIDE,
                carrier: carrier(i),
            });
        }
        d
    }

    /// The subdivision of a triangulated disk: cell `t + 1` is triangle `t` (counter-clockwise
    /// vertex indices into `positions`, every vertex used), cell 0 the outside. Each edge gets
    /// `carrier(a, b)` (asked once per edge, `a` and `b` its ends in either order). `None` if
    /// the triangles do not form a disk (an edge used twice in one direction, a vertex where
    /// the boundary pinches, an unused vertex).
    pub(crate) fn from_triangles(
        positions: Vec<DVec2>,
        tris: &[[u32; 3]],
        mut carrier: impl FnMut(u32, u32) -> u32,
    ) -> Option<Dcel> {
        let n = positions.len();
        let mut halves: Vec<HalfEdge> = Vec::with_capacity(7 * tris.len());
        let mut by_ends: rustc_hash::FxHashMap<(u32, u32), u32> = Default::default();
        by_ends.reserve(3 * tris.len());
        for (t, tri) in tris.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                let h = (3 * t + k) as u32;
                if by_ends.insert((a, b), h).is_some() {
                    return None;
                }
                halves.push(HalfEdge {
                    origin: VertexId(a),
                    twin: HalfEdgeId(u32::MAX),
                    next: HalfEdgeId((3 * t + (k + 1) % 3) as u32),
                    prev: HalfEdgeId((3 * t + (k + 2) % 3) as u32),
                    cell: CellId(t as u32 + 1),
                    carrier: u32::MAX,
                });
            }
        }
        // Twins; an edge with no twin is on the boundary and gets an outside half.
        let mut out_from = vec![u32::MAX; n];
        let inner = halves.len();
        for h in 0..inner {
            if halves[h].twin.0 != u32::MAX {
                continue;
            }
            let a = halves[h].origin.0;
            let b = halves[halves[h].next.0 as usize].origin.0;
            let c = carrier(a, b);
            halves[h].carrier = c;
            match by_ends.get(&(b, a)) {
                Some(&t) => {
                    halves[h].twin = HalfEdgeId(t);
                    halves[t as usize].twin = HalfEdgeId(h as u32);
                    halves[t as usize].carrier = c;
                }
                None => {
                    let o = halves.len() as u32;
                    if out_from[b as usize] != u32::MAX {
                        return None;
                    }
                    out_from[b as usize] = o;
                    halves[h].twin = HalfEdgeId(o);
                    halves.push(HalfEdge {
                        origin: VertexId(b),
                        twin: HalfEdgeId(h as u32),
                        next: HalfEdgeId(u32::MAX),
                        prev: HalfEdgeId(u32::MAX),
                        cell: OUTSIDE,
                        carrier: c,
                    });
                }
            }
        }
        // Outside halves, clockwise: the one into `a` is followed by the one leaving it.
        for o in inner..halves.len() {
            let a = halves[halves[o].twin.0 as usize].origin.0;
            let next = *out_from.get(a as usize)?;
            if next == u32::MAX {
                return None;
            }
            halves[o].next = HalfEdgeId(next);
            halves[next as usize].prev = HalfEdgeId(o as u32);
        }
        let mut vertex_half = vec![HalfEdgeId(u32::MAX); n];
        for (h, he) in halves.iter().enumerate() {
            vertex_half[he.origin.0 as usize] = HalfEdgeId(h as u32);
        }
        if inner == halves.len() || vertex_half.iter().any(|h| h.0 == u32::MAX) {
            return None;
        }
        let mut cell_half = vec![HalfEdgeId(inner as u32)];
        cell_half.extend((0..tris.len()).map(|t| HalfEdgeId(3 * t as u32)));
        let d = Dcel {
            halves,
            vertex_half,
            cell_half,
            positions,
            log: None,
        };
        // One boundary loop (the outside is one cell).
        (d.cell_halves(OUTSIDE).count() == d.halves.len() - inner).then_some(d)
    }

    /// A copy with room for `cells` more cells (and the edges and vertices their splits
    /// make) before any array grows: a plain clone is full, so its first split would copy
    /// every array again.
    pub(crate) fn clone_with_room(&self, cells: usize) -> Dcel {
        Dcel {
            halves: roomy(&self.halves, 8 * cells),
            vertex_half: roomy(&self.vertex_half, 2 * cells),
            cell_half: roomy(&self.cell_half, cells),
            positions: roomy(&self.positions, 2 * cells),
            log: self.log.clone(),
        }
    }

    /// Starts recording which cells change (their loop: a split, a vertex inserted on an
    /// edge; or their value: [`Dcel::note_changed`]).
    pub(crate) fn start_log(&mut self) {
        self.log = Some(Vec::new());
    }

    /// The cells changed since [`Dcel::start_log`] (with repeats), and stops recording.
    pub(crate) fn take_log(&mut self) -> Vec<CellId> {
        self.log.take().unwrap_or_default()
    }

    /// Records that cell `c` changed (its value), if recording.
    pub(crate) fn note_changed(&mut self, c: CellId) {
        if let Some(l) = self.log.as_mut() {
            l.push(c);
        }
    }

    /// Number of cells (the outside included).
    pub(crate) fn cell_count(&self) -> usize {
        self.cell_half.len()
    }

    /// Number of vertices.
    pub(crate) fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Number of half-edges.
    pub(crate) fn half_count(&self) -> usize {
        self.halves.len()
    }

    /// A half-edge.
    pub(crate) fn half(&self, h: HalfEdgeId) -> &HalfEdge {
        &self.halves[h.0 as usize]
    }

    /// A vertex's position.
    pub(crate) fn position(&self, v: VertexId) -> DVec2 {
        self.positions[v.0 as usize]
    }

    /// All positions.
    pub(crate) fn positions(&self) -> &[DVec2] {
        &self.positions
    }

    /// The half-edges around a cell, in order.
    pub(crate) fn cell_halves(&self, c: CellId) -> impl Iterator<Item = HalfEdgeId> + '_ {
        let start = self.cell_half[c.0 as usize];
        let mut h = Some(start);
        std::iter::from_fn(move || {
            let cur = h?;
            let next = self.halves[cur.0 as usize].next;
            h = (next != start).then_some(next);
            Some(cur)
        })
    }

    /// The vertices around a cell, in order.
    pub(crate) fn cell_vertices(&self, c: CellId) -> impl Iterator<Item = VertexId> + '_ {
        self.cell_halves(c)
            .map(|h| self.halves[h.0 as usize].origin)
    }

    /// The cell's polygon.
    pub(crate) fn cell_polygon(&self, c: CellId) -> Vec<DVec2> {
        self.cell_vertices(c).map(|v| self.position(v)).collect()
    }

    /// Signed area of a cell (negative for the outside).
    pub(crate) fn cell_area(&self, c: CellId) -> f64 {
        crate::geom::poly2d::signed_area(&self.cell_polygon(c))
    }

    /// The half-edges leaving a vertex.
    pub(crate) fn vertex_halves(&self, v: VertexId) -> impl Iterator<Item = HalfEdgeId> + '_ {
        let start = self.vertex_half[v.0 as usize];
        let mut h = Some(start);
        std::iter::from_fn(move || {
            let cur = h?;
            let next = self.halves[self.halves[cur.0 as usize].prev.0 as usize].twin;
            h = (next != start).then_some(next);
            Some(cur)
        })
    }

    /// The cells around a vertex (each once per incident sector).
    pub(crate) fn vertex_cells(&self, v: VertexId) -> impl Iterator<Item = CellId> + '_ {
        let start = self.vertex_half[v.0 as usize];
        let mut h = Some(start);
        std::iter::from_fn(move || {
            let cur = h?;
            let cell = self.halves[cur.0 as usize].cell;
            // Next outgoing half-edge around v: twin of prev.
            let next = self.halves[self.halves[cur.0 as usize].prev.0 as usize].twin;
            h = (next != start).then_some(next);
            Some(cell)
        })
    }

    fn push_half(&mut self, h: HalfEdge) -> HalfEdgeId {
        self.halves.push(h);
        HalfEdgeId(self.halves.len() as u32 - 1)
    }

    /// Splits the edge of `h` at `pos`: both `h` and its twin get the new vertex, so both cells
    /// that share the edge see it.
    pub(crate) fn split_edge(&mut self, h: HalfEdgeId, pos: DVec2) -> VertexId {
        let v = VertexId(self.positions.len() as u32);
        self.positions.push(pos);
        let t = self.halves[h.0 as usize].twin;
        let hh = self.halves[h.0 as usize];
        let th = self.halves[t.0 as usize];
        if let Some(l) = self.log.as_mut() {
            l.extend([hh.cell, th.cell]);
        }
        // h: a -> b becomes a -> v, new h2: v -> b. t: b -> a becomes b -> v, new t2: v -> a.
        let h2 = HalfEdgeId(self.halves.len() as u32);
        let t2 = HalfEdgeId(self.halves.len() as u32 + 1);
        self.push_half(HalfEdge {
            origin: v,
            twin: t,
            next: hh.next,
            prev: h,
            cell: hh.cell,
            carrier: hh.carrier,
        });
        self.push_half(HalfEdge {
            origin: v,
            twin: h,
            next: th.next,
            prev: t,
            cell: th.cell,
            carrier: th.carrier,
        });
        self.halves[hh.next.0 as usize].prev = h2;
        self.halves[th.next.0 as usize].prev = t2;
        let hm = &mut self.halves[h.0 as usize];
        hm.next = h2;
        hm.twin = t2;
        let tm = &mut self.halves[t.0 as usize];
        tm.next = t2;
        tm.twin = h2;
        self.vertex_half.push(h2);
        v
    }

    /// Classifies the vertices of cell `c` against `line` (tolerance `eps`), grows the
    /// tolerance until the signs are those of a convex polygon (one run of each sign at most),
    /// and splits the cell if it has vertices on both sides, unless one part would have less
    /// than `min_area` (no sliver cells): the cell then goes whole to the side `prefer` names
    /// (`Some(true)`: front), or to the side of its larger part. The new edge gets `carrier`.
    pub(crate) fn split_cell(
        &mut self,
        c: CellId,
        line: &Line2,
        eps: f64,
        min_area: f64,
        prefer: Option<bool>,
        carrier: u32,
    ) -> Split {
        // Most cells a merge visits lie on one side (growing the tolerance below only turns
        // signs to zero, so a side with no vertex at `eps` stays empty): answer those first.
        let (mut any_pos, mut any_neg) = (false, false);
        for h in self.cell_halves(c) {
            match line.side(self.position(self.half(h).origin), eps) {
                Sign::Positive => any_pos = true,
                Sign::Negative => any_neg = true,
                Sign::Zero => {}
            }
        }
        if !any_neg {
            return Split::Front;
        }
        if !any_pos {
            return Split::Back;
        }
        let halves: smallvec::SmallVec<[HalfEdgeId; 16]> = self.cell_halves(c).collect();
        let n = halves.len();
        let mut tol = eps;
        let signs = loop {
            let signs: smallvec::SmallVec<[Sign; 16]> = halves
                .iter()
                .map(|&h| line.side(self.position(self.half(h).origin), tol))
                .collect();
            if runs(&signs) <= 2 {
                break signs;
            }
            tol *= 16.0;
        };
        let any_pos = signs.contains(&Sign::Positive);
        let any_neg = signs.contains(&Sign::Negative);
        if !any_neg {
            return Split::Front;
        }
        if !any_pos {
            return Split::Back;
        }
        {
            let poly = self.cell_polygon(c);
            let mut part = Vec::new();
            crate::geom::poly2d::clip_halfplane(&poly, line.n, line.c, &mut part);
            let front = crate::geom::poly2d::signed_area(&part);
            crate::geom::poly2d::clip_halfplane(&poly, -line.n, -line.c, &mut part);
            let back = crate::geom::poly2d::signed_area(&part);
            if front.min(back) < min_area {
                let to_front = prefer.unwrap_or(front >= back);
                return if to_front { Split::Front } else { Split::Back };
            }
        }
        // The negative vertices form one run a..=b (cyclically). The boundary enters the back
        // side at the last vertex on the line before the run (or at a new vertex splitting the
        // edge into the run) and leaves it at the first vertex on the line after the run (or a
        // new vertex splitting the edge out of it).
        let a = (0..n)
            .find(|&k| signs[k] == Sign::Negative && signs[(k + n - 1) % n] != Sign::Negative)
            .expect("a negative run");
        let mut b = a;
        while signs[(b + 1) % n] == Sign::Negative {
            b = (b + 1) % n;
        }
        let before = (a + n - 1) % n;
        let after = (b + 1) % n;
        let cut = |d: &mut Dcel, h: HalfEdgeId| {
            let p = d.position(d.half(h).origin);
            let q = d.position(d.half(d.half(h).next).origin);
            d.split_edge(h, line.crossing(p, q));
            d.half(h).next
        };
        // Split the exit edge first: it cannot be the entry edge (they are on either end of the
        // negative run), and splitting it does not move `halves[before]`.
        let hp = if signs[after] == Sign::Zero {
            halves[after]
        } else {
            cut(self, halves[b])
        };
        let hn = if signs[before] == Sign::Zero {
            halves[before]
        } else {
            cut(self, halves[before])
        };
        // Connect origin(hn) (entering the back side) and origin(hp) (returning to the front
        // side) with a new edge: the front cell keeps hp .. prev(hn), the back cell gets
        // hn .. prev(hp).
        let va = self.half(hn).origin;
        let vb = self.half(hp).origin;
        let hn_prev = self.half(hn).prev;
        let hp_prev = self.half(hp).prev;
        let back = CellId(self.cell_half.len() as u32);
        let e_front = HalfEdgeId(self.halves.len() as u32); // va -> vb, in the front cell
        let e_back = HalfEdgeId(self.halves.len() as u32 + 1); // vb -> va, in the back cell
        self.push_half(HalfEdge {
            origin: va,
            twin: e_back,
            next: hp,
            prev: hn_prev,
            cell: c,
            carrier,
        });
        self.push_half(HalfEdge {
            origin: vb,
            twin: e_front,
            next: hn,
            prev: hp_prev,
            cell: back,
            carrier,
        });
        self.halves[hn_prev.0 as usize].next = e_front;
        self.halves[hp.0 as usize].prev = e_front;
        self.halves[hp_prev.0 as usize].next = e_back;
        self.halves[hn.0 as usize].prev = e_back;
        self.cell_half[c.0 as usize] = e_front;
        self.cell_half.push(e_back);
        if let Some(l) = self.log.as_mut() {
            l.extend([c, back]);
        }
        let mut h = e_back;
        loop {
            self.halves[h.0 as usize].cell = back;
            h = self.halves[h.0 as usize].next;
            if h == e_back {
                break;
            }
        }
        Split::Both { back }
    }

    /// Checks the invariants: twins pair up, next/prev round-trip, every cell loop is closed
    /// and consistently assigned, every vertex's half-edge starts at it, and inner cells are
    /// counter-clockwise with their areas summing to the area inside the outer loop.
    ///
    /// # Panics
    /// On the first broken invariant.
    #[cfg(any(test, feature = "strict-checks"))]
    pub(crate) fn sanity_check(&self) {
        for (i, h) in self.halves.iter().enumerate() {
            let id = HalfEdgeId(i as u32);
            assert_eq!(self.half(h.twin).twin, id, "twin of twin, half {i}");
            assert_ne!(h.twin, id);
            assert_eq!(self.half(h.next).prev, id, "next.prev, half {i}");
            assert_eq!(self.half(h.prev).next, id, "prev.next, half {i}");
            assert_eq!(
                self.half(h.next).origin,
                self.half(h.twin).origin,
                "next starts where twin starts, half {i}"
            );
            assert_eq!(self.half(h.next).cell, h.cell, "cell loop, half {i}");
            assert_eq!(self.half(h.twin).carrier, h.carrier);
        }
        for (v, h) in self.vertex_half.iter().enumerate() {
            assert_eq!(self.half(*h).origin, VertexId(v as u32), "vertex {v}");
        }
        let mut seen = vec![false; self.halves.len()];
        for c in 0..self.cell_half.len() {
            let mut count = 0;
            for h in self.cell_halves(CellId(c as u32)) {
                assert_eq!(self.half(h).cell, CellId(c as u32));
                assert!(!seen[h.0 as usize], "half {} in two loops", h.0);
                seen[h.0 as usize] = true;
                count += 1;
                assert!(count <= self.halves.len(), "cell {c} loop does not close");
            }
            assert!(count >= 3, "cell {c} has {count} edges");
        }
        assert!(
            seen.iter().all(|&s| s),
            "a half-edge belongs to no cell loop"
        );
        let outer = -self.cell_area(OUTSIDE);
        let inner: f64 = (1..self.cell_half.len())
            .map(|c| {
                let a = self.cell_area(CellId(c as u32));
                assert!(
                    a >= -crate::geom::tolerances::CHECK_AREA_REL
                        * outer.abs().max(f64::MIN_POSITIVE),
                    "cell {c} is clockwise ({a})"
                );
                a
            })
            .sum();
        assert!(
            (inner - outer).abs() <= crate::geom::tolerances::CHECK_AREA_REL * outer.abs(),
            "cells sum to {inner}, face has {outer}"
        );
    }
}

/// Number of maximal runs of non-zero signs of one kind around a cyclic sequence, counting
/// each sign change (zeros are skipped). A convex polygon cut by a line has at most 2.
fn runs(signs: &[Sign]) -> usize {
    let nz: smallvec::SmallVec<[Sign; 16]> =
        signs.iter().copied().filter(|&s| s != Sign::Zero).collect();
    if nz.is_empty() {
        return 0;
    }
    (0..nz.len())
        .filter(|&i| nz[i] != nz[(i + 1) % nz.len()])
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> Dcel {
        Dcel::from_polygon(
            &[
                DVec2::new(0.0, 0.0),
                DVec2::new(2.0, 0.0),
                DVec2::new(2.0, 2.0),
                DVec2::new(0.0, 2.0),
            ],
            |_| 0,
        )
    }

    #[test]
    fn splits_keep_a_conforming_subdivision() {
        let mut d = square();
        d.sanity_check();
        // Vertical cut through edge interiors.
        let l = Line2::through(DVec2::new(1.0, -1.0), DVec2::new(1.0, 3.0)).unwrap();
        let Split::Both { back } = d.split_cell(CellId(1), &l, 1e-12, 0.0, None, 1) else {
            panic!("expected a split")
        };
        d.sanity_check();
        assert!((d.cell_area(CellId(1)) - 2.0).abs() < 1e-12);
        assert!((d.cell_area(back) - 2.0).abs() < 1e-12);
        // A horizontal cut of the left half only: its new vertex on the middle edge must show
        // in the right half's loop too (no T-junction).
        let h = Line2::through(DVec2::new(-1.0, 1.0), DVec2::new(3.0, 1.0)).unwrap();
        let left = if d.cell_polygon(CellId(1)).iter().all(|p| p.x <= 1.0) {
            CellId(1)
        } else {
            back
        };
        let right = if left == back { CellId(1) } else { back };
        assert!(matches!(
            d.split_cell(left, &h, 1e-12, 0.0, None, 2),
            Split::Both { .. }
        ));
        d.sanity_check();
        assert_eq!(d.cell_vertices(right).count(), 5);
        // A cut through two existing vertices (the diagonal of the right half's corners).
        let diag = Line2::through(DVec2::new(1.0, 0.0), DVec2::new(2.0, 2.0)).unwrap();
        assert!(matches!(
            d.split_cell(right, &diag, 1e-12, 0.0, None, 3),
            Split::Both { .. }
        ));
        d.sanity_check();
        // A line missing the cell.
        let far = Line2::through(DVec2::new(5.0, 0.0), DVec2::new(5.0, 1.0)).unwrap();
        assert_eq!(d.split_cell(right, &far, 1e-12, 0.0, None, 4), Split::Front);
        assert_eq!(
            d.split_cell(right, &far.flipped(), 1e-12, 0.0, None, 4),
            Split::Back
        );
        // Every vertex finds its cells.
        let mid = (0..d.vertex_count() as u32)
            .map(VertexId)
            .find(|&v| (d.position(v) - DVec2::new(1.0, 1.0)).length() < 1e-12)
            .unwrap();
        let cells: Vec<_> = d.vertex_cells(mid).collect();
        assert_eq!(cells.len(), 3, "{cells:?}");
    }

    #[test]
    fn a_line_along_an_edge_does_not_split() {
        let mut d = square();
        let l = Line2::through(DVec2::new(0.0, 0.0), DVec2::new(2.0, 0.0)).unwrap();
        assert_eq!(
            d.split_cell(CellId(1), &l, 1e-12, 0.0, None, 1),
            Split::Front
        );
        assert_eq!(
            d.split_cell(CellId(1), &l.flipped(), 1e-12, 0.0, None, 1),
            Split::Back
        );
        // Touching a corner only.
        let t = Line2::through(DVec2::new(2.0, 0.0), DVec2::new(3.0, 1.0)).unwrap();
        assert!(matches!(
            d.split_cell(CellId(1), &t, 1e-12, 0.0, None, 1),
            Split::Front | Split::Back
        ));
        d.sanity_check();
    }
}
