//! The overlay of one receiver's triangle meshes under several lights: every triangle of the
//! first (base) mesh cut by the triangles of the others into convex pieces, each piece's
//! corners valued with the sum of every mesh's linear interpolant there. Each mesh is linear
//! on each of its triangles, so the sum is linear on each piece: the overlay shows exactly
//! the sum of the meshes, every light's discontinuities included, with no edge extended
//! past a triangle of the mesh it came from (cells O(triangles + crossings)).
//!
//! Sign decisions are exact (`orient2d`); a crossing is computed from the two whole segments
//! that make it, in a fixed order, so that the pieces on either side of an edge get the same
//! point, bit for bit, and the mesh stays conforming.

use glam::DVec2;

use super::triangles::{ReceiverMesh, triangulate_convex};
use crate::cells::dcel::{CellId, VertexId};
use crate::geom::predicates::{Sign, orient2d};
use crate::geom::tolerances::{
    OVERLAY_CROSSING_SLACK_REL, OVERLAY_ON_LINE_REL, OVERLAY_SPLIT_CLEAR,
};

/// A segment, its ends in a fixed order (so that one segment has one representation).
type Seg = (DVec2, DVec2);

fn seg(a: DVec2, b: DVec2) -> Seg {
    if (a.x, a.y) <= (b.x, b.y) {
        (a, b)
    } else {
        (b, a)
    }
}

/// The crossing of two segments' lines, the same bits whichever piece asks: an end of one
/// that lies on the other is returned as it is; else the formula runs on the pair in a
/// fixed order.
fn crossing(s: Seg, t: Seg) -> DVec2 {
    for p in [s.0, s.1] {
        if orient2d(t.0, t.1, p) == Sign::Zero {
            return p;
        }
    }
    for p in [t.0, t.1] {
        if orient2d(s.0, s.1, p) == Sign::Zero {
            return p;
        }
    }
    let key = |u: Seg| [u.0.x, u.0.y, u.1.x, u.1.y].map(f64::to_bits);
    let (s, t) = if key(s) <= key(t) { (s, t) } else { (t, s) };
    let (d, e) = (s.1 - s.0, t.1 - t.0);
    let den = d.perp_dot(e);
    let u = (t.0 - s.0).perp_dot(e) / den;
    s.0 + d * u
}

/// A convex piece: its corners, and for each corner the segment that carries the edge from it
/// to the next corner.
#[derive(Clone, Default)]
struct Piece {
    corners: Vec<DVec2>,
    supports: Vec<Seg>,
}

impl Piece {
    fn area(&self) -> f64 {
        crate::geom::poly2d::signed_area(&self.corners)
    }

    /// The part on the left of (or on, within `eps`) `line`: the whole piece, nothing, or a
    /// part, then put into `out`. A corner within `eps` of the line is on it: corners are
    /// computed crossings, a rounding off the lines they lie on, and one must not cross a
    /// line it lies on (two meshes' nearly collinear edges).
    fn clip(&self, line: Seg, (a, b): (DVec2, DVec2), eps: f64, out: &mut Piece) -> Cut {
        let n = self.corners.len();
        let d = b - a;
        let tol = eps * d.length();
        let side: smallvec::SmallVec<[Sign; 24]> = self
            .corners
            .iter()
            .map(|&p| {
                let x = d.perp_dot(p - a);
                if x.abs() <= tol {
                    Sign::Zero
                } else if x > 0.0 {
                    Sign::Positive
                } else {
                    Sign::Negative
                }
            })
            .collect();
        if !side.contains(&Sign::Negative) {
            return Cut::Whole;
        }
        if !side.contains(&Sign::Positive) {
            return Cut::Nothing;
        }
        out.corners.clear();
        out.supports.clear();
        for i in 0..n {
            let j = (i + 1) % n;
            let (p, sp, sq) = (self.corners[i], side[i], side[j]);
            if sp != Sign::Negative {
                out.corners.push(p);
                // The edge from p runs on its support, unless p is on the line and the edge
                // leaves: then the piece's edge from p runs along the line.
                out.supports
                    .push(if sp == Sign::Zero && sq == Sign::Negative {
                        line
                    } else {
                        self.supports[i]
                    });
            }
            let crosses = (sp == Sign::Positive && sq == Sign::Negative)
                || (sp == Sign::Negative && sq == Sign::Positive);
            if crosses {
                let q = self.corners[j];
                let x = crossing(self.supports[i], line);
                // The canonical crossing, unless rounding put it off the edge (nearly
                // parallel lines): then the point of the edge where its distance to the line
                // goes through zero.
                let (lo, hi) = (p.min(q), p.max(q));
                let slack = eps + OVERLAY_CROSSING_SLACK_REL * (hi - lo).max_element();
                let off = x.x < lo.x - slack
                    || x.y < lo.y - slack
                    || x.x > hi.x + slack
                    || x.y > hi.y + slack;
                let x = if off {
                    let (dp, dq) = ((b - a).perp_dot(p - a), (b - a).perp_dot(q - a));
                    p + (q - p) * (dp / (dp - dq))
                } else {
                    x
                };
                out.corners.push(x);
                // Leaving: the new edge runs along the line; entering: along the old edge.
                out.supports.push(if sp == Sign::Positive {
                    line
                } else {
                    self.supports[i]
                });
            }
        }
        Cut::Part
    }
}

/// What a cut by a line leaves of a piece.
enum Cut {
    Whole,
    Nothing,
    Part,
}

impl Piece {
    /// Puts the corners of `region` that lie on an edge of this piece (strictly between its
    /// ends, within `eps`) into that edge: a region's corner where its straight side is cut by
    /// a neighbour's is a corner of the pieces on the other side, and must be one here too, so
    /// that the mesh has no T-junction there.
    fn insert_corners_of(&mut self, region: &[DVec2], eps: f64) {
        for &v in region {
            if self.corners.contains(&v) {
                continue;
            }
            let n = self.corners.len();
            for i in 0..n {
                let (p, q) = (self.corners[i], self.corners[(i + 1) % n]);
                let d = q - p;
                let len2 = d.length_squared();
                if len2 == 0.0 || d.perp_dot(v - p).abs() > eps * len2.sqrt() {
                    continue;
                }
                let t = (v - p).dot(d) / len2;
                if t > OVERLAY_SPLIT_CLEAR && t < 1.0 - OVERLAY_SPLIT_CLEAR {
                    let sup = self.supports[i];
                    self.corners.insert(i + 1, v);
                    self.supports.insert(i + 1, sup);
                    break;
                }
            }
        }
    }

    fn bounds(&self) -> (DVec2, DVec2) {
        bounds(&self.corners)
    }
}

fn bounds(ps: &[DVec2]) -> (DVec2, DVec2) {
    ps.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(l, h), p| (l.min(*p), h.max(*p)),
    )
}

/// Convex regions that tile a receiver's face: each a polygon (counter-clockwise; collinear
/// corners allowed), the cell it lies in, and a stamp of everything its values depend on.
#[derive(Clone, Debug, Default)]
pub(crate) struct Regions {
    /// The polygons.
    pub polygons: Vec<Vec<DVec2>>,
    /// The cell of each.
    pub cells: Vec<CellId>,
    /// Per region, a hash of its polygon and of whatever else its values depend on (the
    /// caller's): equal stamps, equal pieces and values ([`Memo`]).
    pub stamps: Vec<u64>,
}

impl Regions {
    /// The inner cells of a subdivision.
    pub(crate) fn of_dcel(d: &crate::cells::dcel::Dcel) -> Regions {
        let ids = (1..d.cell_count() as u32).map(CellId);
        let polygons: Vec<Vec<DVec2>> = ids.clone().map(|c| d.cell_polygon(c)).collect();
        let stamps = polygons
            .iter()
            .map(|p| {
                let mut h = Stamp::default();
                for q in p {
                    h.eat(q.x.to_bits());
                    h.eat(q.y.to_bits());
                }
                h.0
            })
            .collect();
        Regions {
            polygons,
            cells: ids.collect(),
            stamps,
        }
    }
}

/// A word-at-a-time hash (FxHash's mix) for region stamps: they live for one overlay and the
/// next, never on disk.
#[derive(Clone, Copy)]
pub(crate) struct Stamp(pub u64);

impl Default for Stamp {
    fn default() -> Self {
        Stamp(0xcbf2_9ce4_8422_2325)
    }
}

impl Stamp {
    /// Mixes in `x`.
    pub(crate) fn eat(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(5) ^ x).wrapping_mul(0x517c_c1b7_2722_0a95);
    }
}

/// One piece as an overlay made it: its corners before welding, the region of every other
/// layer it lies in, and the value of each corner after welding (by position).
#[derive(Clone, Debug)]
struct MemoPiece {
    corners: Vec<DVec2>,
    within: Vec<u32>,
    values: Vec<(DVec2, f64)>,
}

/// What an overlay made, per base region (by its stamp): its pieces, and the regions of the
/// other layers they lie in, with their stamps. The next overlay of the receiver takes a
/// region's pieces from here where its stamp and every one of those regions' are unchanged
/// (they tiled it, so no other region can meet it): a drag frame changes a few, and this gives
/// what computing them would, bit for bit.
#[derive(Clone, Debug, Default)]
pub(crate) struct Memo {
    regions: rustc_hash::FxHashMap<u64, MemoRegion>,
}

#[derive(Clone, Debug, Default)]
struct MemoRegion {
    /// (layer, region, its stamp) of every other layer's region its pieces lie in.
    deps: Vec<(u32, u32, u64)>,
    pieces: Vec<MemoPiece>,
}

impl MemoRegion {
    fn still_holds(&self, others: &[&Regions]) -> bool {
        self.deps
            .iter()
            .all(|&(k, u, st)| others[k as usize].stamps.get(u as usize) == Some(&st))
    }

    fn new(pieces: Vec<MemoPiece>, others: &[&Regions]) -> MemoRegion {
        let mut deps: Vec<(u32, u32, u64)> = pieces
            .iter()
            .flat_map(|p| p.within.iter().enumerate())
            .map(|(k, &u)| (k as u32, u, others[k].stamps[u as usize]))
            .collect();
        deps.sort_unstable();
        deps.dedup();
        MemoRegion { deps, pieces }
    }
}

/// A uniform grid over regions' bounds: which regions may meet a box.
struct RegionGrid {
    lo: DVec2,
    cell: DVec2,
    n: usize,
    bins: Vec<Vec<u32>>,
    /// Each region's bounds.
    boxes: Vec<(DVec2, DVec2)>,
}

impl RegionGrid {
    fn new(r: &Regions) -> RegionGrid {
        let (lo, hi) = r.polygons.iter().map(|p| bounds(p)).fold(
            (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
            |(l, h), b| (l.min(b.0), h.max(b.1)),
        );
        let n = ((r.polygons.len() as f64).sqrt().ceil() as usize).clamp(1, 512);
        let cell = ((hi - lo) / n as f64).max(DVec2::splat(f64::MIN_POSITIVE));
        let mut g = RegionGrid {
            lo,
            cell,
            n,
            bins: vec![Vec::new(); n * n],
            boxes: r.polygons.iter().map(|p| bounds(p)).collect(),
        };
        for i in 0..r.polygons.len() {
            let (a, b) = g.boxes[i];
            let (x0, x1, y0, y1) = g.range(a, b);
            for y in y0..=y1 {
                for x in x0..=x1 {
                    g.bins[y * g.n + x].push(i as u32);
                }
            }
        }
        g
    }

    fn range(&self, a: DVec2, b: DVec2) -> (usize, usize, usize, usize) {
        let idx =
            |v: f64, lo: f64, c: f64| (((v - lo) / c).floor().max(0.0) as usize).min(self.n - 1);
        (
            idx(a.x, self.lo.x, self.cell.x),
            idx(b.x, self.lo.x, self.cell.x),
            idx(a.y, self.lo.y, self.cell.y),
            idx(b.y, self.lo.y, self.cell.y),
        )
    }

    /// The regions whose box meets box `a..b` (grown by `eps`), each once.
    fn query(&self, a: DVec2, b: DVec2, eps: f64, out: &mut Vec<u32>) {
        out.clear();
        let (x0, x1, y0, y1) = self.range(a, b);
        for y in y0..=y1 {
            for x in x0..=x1 {
                out.extend(self.bins[y * self.n + x].iter().copied().filter(|&i| {
                    let (lo, hi) = self.boxes[i as usize];
                    lo.x <= b.x + eps && lo.y <= b.y + eps && hi.x >= a.x - eps && hi.y >= a.y - eps
                }));
            }
        }
        out.sort_unstable();
        out.dedup();
    }
}

/// The value of a piece's corner: `value(k, i, p)` is layer `k`'s (0 the base, then the
/// others) at `p` in its region `i`; a function of those alone.
pub(crate) type CornerValue<'a> = dyn Fn(usize, u32, DVec2) -> f64 + 'a;

/// The overlay of the regions `base` and `others` of one receiver (in one frame), triangulated:
/// `positions` (the base's vertices) come first, unchanged, so that their ids stay valid;
/// `cells` is the number of the base's cells, the outside included; each piece lies in its
/// base region's cell. A corner's value is the sum over the layers of `value`. A base region
/// whose key `memo` holds takes its pieces from there; the memo of this overlay comes back.
pub(crate) fn overlay(
    positions: &[DVec2],
    cells: usize,
    (base, others): (&Regions, &[&Regions]),
    value: &CornerValue,
    memo: Option<&Memo>,
) -> (ReceiverMesh, Memo) {
    let grids: Vec<RegionGrid> = others.iter().map(|r| RegionGrid::new(r)).collect();
    let (lo, hi) = bounds(positions);
    let eps = OVERLAY_ON_LINE_REL * (hi - lo).length();
    let mut out = ReceiverMesh {
        positions: positions.to_vec(),
        cell_triangles: vec![Default::default(); cells],
        ..Default::default()
    };
    let mut ids = Weld::new(eps);
    for (i, p) in positions.iter().enumerate() {
        ids.insert(*p, i as u32);
    }
    let mut cand = Vec::new();
    let mut tmp = Piece::default();
    let mut values = Values::default();
    let mut next_memo = Memo::default();
    for (i, poly) in base.polygons.iter().enumerate() {
        let key = base.stamps[i];
        let at = (i as u32, base.cells[i]);
        let kept = memo.and_then(|m| m.regions.get(&key));
        if let Some(kept) = kept.filter(|k| k.still_holds(others)) {
            let mut made = Vec::with_capacity(kept.pieces.len());
            for mp in &kept.pieces {
                let piece = (&mp.corners[..], &mp.within[..]);
                let e = Emit {
                    values: &mut values,
                    value,
                    kept: Some(&mp.values),
                };
                made.extend(emit(&mut out, &mut ids, e, at, piece));
            }
            next_memo.regions.insert(key, MemoRegion::new(made, others));
            continue;
        }
        let n = poly.len();
        let whole = Piece {
            corners: poly.clone(),
            supports: (0..n).map(|k| seg(poly[k], poly[(k + 1) % n])).collect(),
        };
        // Each piece with the region of every other layer it lies in.
        let mut pieces: Vec<(Piece, Vec<u32>)> = vec![(whole, Vec::new())];
        for (layer, grid) in others.iter().zip(&grids) {
            let mut next = Vec::new();
            for (piece, within) in &pieces {
                let (lo, hi) = piece.bounds();
                grid.query(lo, hi, eps, &mut cand);
                for &u in &cand {
                    let q = &layer.polygons[u as usize];
                    // `None`: still the whole piece.
                    let mut cur: Option<Piece> = None;
                    let mut empty = false;
                    for k in 0..q.len() {
                        let (a, b) = (q[k], q[(k + 1) % q.len()]);
                        if a == b {
                            continue;
                        }
                        let from = cur.as_ref().unwrap_or(piece);
                        match from.clip(seg(a, b), (a, b), eps, &mut tmp) {
                            Cut::Whole => {}
                            Cut::Nothing => empty = true,
                            Cut::Part => match cur.as_mut() {
                                Some(c) => std::mem::swap(c, &mut tmp),
                                None => cur = Some(std::mem::take(&mut tmp)),
                            },
                        }
                        if empty || cur.as_ref().is_some_and(|c| c.corners.len() < 3) {
                            empty = true;
                            break;
                        }
                    }
                    if empty {
                        continue;
                    }
                    let mut cur = cur.unwrap_or_else(|| piece.clone());
                    if cur.corners.len() >= 3 && cur.area() > 0.0 {
                        cur.insert_corners_of(q, eps);
                        let mut w = within.clone();
                        w.push(u);
                        next.push((cur, w));
                    }
                }
            }
            pieces = next;
        }
        let mut made = Vec::with_capacity(pieces.len());
        for (piece, within) in pieces {
            let e = Emit {
                values: &mut values,
                value,
                kept: None,
            };
            made.extend(emit(&mut out, &mut ids, e, at, (&piece.corners, &within)));
        }
        next_memo.regions.insert(key, MemoRegion::new(made, others));
    }
    (out, next_memo)
}

/// The overlay's vertices by position: a new corner within `eps` of one there already is that
/// one (crossings computed from different pairs of lines through one point differ by
/// rounding).
struct Weld {
    eps: f64,
    cells: rustc_hash::FxHashMap<(i64, i64), smallvec::SmallVec<[u32; 2]>>,
    /// The first vertex at each exact position (most corners are one already there).
    exact: rustc_hash::FxHashMap<[u64; 2], u32>,
}

impl Weld {
    fn new(eps: f64) -> Weld {
        Weld {
            eps: eps.max(f64::MIN_POSITIVE),
            cells: Default::default(),
            exact: Default::default(),
        }
    }

    fn key(&self, p: DVec2) -> (i64, i64) {
        let s = 4.0 * self.eps;
        ((p.x / s).floor() as i64, (p.y / s).floor() as i64)
    }

    fn insert(&mut self, p: DVec2, id: u32) {
        let k = self.key(p);
        self.cells.entry(k).or_default().push(id);
        self.exact
            .entry([p.x.to_bits(), p.y.to_bits()])
            .or_insert(id);
    }

    /// The vertex at `p` exactly, else the nearest within `eps`.
    fn find(&self, p: DVec2, positions: &[DVec2]) -> Option<u32> {
        if let Some(&id) = self.exact.get(&[p.x.to_bits(), p.y.to_bits()]) {
            return Some(id);
        }
        let (kx, ky) = self.key(p);
        let mut best: Option<(f64, u32)> = None;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for &id in self.cells.get(&(kx + dx, ky + dy)).into_iter().flatten() {
                    let d = (positions[id as usize] - p).length();
                    if d <= self.eps && best.is_none_or(|(bd, _)| d < bd) {
                        best = Some((d, id));
                    }
                }
            }
        }
        best.map(|b| b.1)
    }
}

/// Corner values computed, per (vertex, layer, region): a vertex shared by pieces of one
/// region of a layer has one value there (a contact's one-sided limit is the same from
/// anywhere in the region).
type Values = rustc_hash::FxHashMap<(u32, u32, u32), f64>;

/// How a piece's corners get their values: computed through `value` (and remembered in
/// `values`, per vertex, layer and region), or `kept` from a memo where a corner welds to the
/// position it had then.
struct Emit<'a, 'b> {
    values: &'a mut Values,
    value: &'a CornerValue<'b>,
    kept: Option<&'a [(DVec2, f64)]>,
}

/// Adds one piece (its corners, and the region of every other layer it lies in) to `out`;
/// returns it as the memo keeps it, unless it has no area left.
fn emit(
    out: &mut ReceiverMesh,
    ids: &mut Weld,
    e: Emit,
    (t, cell): (u32, CellId),
    (corners, within): (&[DVec2], &[u32]),
) -> Option<MemoPiece> {
    let mut vs: Vec<VertexId> = corners
        .iter()
        .map(|p| {
            let n = out.positions.len() as u32;
            let id = ids.find(*p, &out.positions).unwrap_or_else(|| {
                ids.insert(*p, n);
                out.positions.push(*p);
                n
            });
            VertexId(id)
        })
        .collect();
    // A crossing may land on a corner already there (or within `eps` of one, where three
    // lines of different layers meet): one corner, not two.
    vs.dedup();
    while vs.len() > 1 && vs.first() == vs.last() {
        vs.pop();
    }
    if vs.len() < 3 {
        return None;
    }
    let Emit {
        values,
        value,
        kept,
    } = e;
    let mut sum = |v: VertexId, p: DVec2| {
        let same = |q: &&(DVec2, f64)| {
            q.0.x.to_bits() == p.x.to_bits() && q.0.y.to_bits() == p.y.to_bits()
        };
        if let Some(&(_, e)) = kept.and_then(|k| k.iter().find(same)) {
            return e;
        }
        let layers = std::iter::once(t).chain(within.iter().copied());
        layers
            .enumerate()
            .map(|(k, u)| {
                *values
                    .entry((v.0, k as u32, u))
                    .or_insert_with(|| value(k, u, p))
            })
            .sum::<f64>()
    };
    let corner: Vec<(DVec2, f64)> = vs
        .iter()
        .map(|&v| {
            let p = out.positions[v.0 as usize];
            (p, sum(v, p))
        })
        .collect();
    let pos = |v: VertexId| out.positions[v.0 as usize];
    // Welding can fold a piece a hair thin (cells of another layer that thin: the
    // arrangement's snapped corners): the part of its fan that turns clockwise has no area.
    let fan = triangulate_convex(&vs, pos);
    for tri in fan.into_iter().filter(|t| {
        let [a, b, c] = t.map(pos);
        (b - a).perp_dot(c - a) > 0.0
    }) {
        let vals = tri.map(|v| {
            let j = vs.iter().position(|&w| w == v).expect("a corner");
            corner[j].1.max(0.0)
        });
        out.cell_triangles[cell.0 as usize].push(out.triangles.len() as u32);
        out.triangles.push(tri.map(|v| v.0));
        out.tri_cell.push(cell);
        out.corner_values.push(vals);
    }
    Some(MemoPiece {
        corners: corners.to_vec(),
        within: within.to_vec(),
        values: corner,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The unit square cut into triangles about `c` (a fan of its four sides), one cell,
    /// values `f` at the corners.
    fn fan(c: DVec2, f: impl Fn(DVec2) -> f64) -> ReceiverMesh {
        let positions = vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(0.0, 1.0),
            c,
        ];
        let triangles: Vec<[u32; 3]> = (0..4).map(|k| [k, (k + 1) % 4, 4]).collect();
        let corner_values = triangles
            .iter()
            .map(|t| t.map(|v| f(positions[v as usize])))
            .collect();
        ReceiverMesh {
            cell_triangles: vec![Default::default(), (0..4).collect()],
            tri_cell: vec![CellId(1); 4],
            positions,
            triangles,
            corner_values,
        }
    }

    /// Each triangle of `m` a region of cell 1.
    fn regions(m: &ReceiverMesh) -> Regions {
        Regions {
            polygons: m
                .triangles
                .iter()
                .map(|t| t.map(|v| m.positions[v as usize]).to_vec())
                .collect(),
            cells: vec![CellId(1); m.triangles.len()],
            stamps: (0..m.triangles.len() as u64).collect(),
        }
    }

    /// The value of `m`'s triangle `t` (linear in its corner values) at `p`.
    fn value_in(m: &ReceiverMesh, t: u32, p: DVec2) -> f64 {
        let [a, b, c] = m.triangles[t as usize].map(|i| m.positions[i as usize]);
        let area = (b - a).perp_dot(c - a);
        let wa = (b - p).perp_dot(c - p) / area;
        let wb = (c - p).perp_dot(a - p) / area;
        let [va, vb, vc] = m.corner_values[t as usize];
        wa * va + wb * vb + (1.0 - wa - wb) * vc
    }

    fn area(m: &ReceiverMesh) -> f64 {
        m.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|v| m.positions[v as usize]);
                0.5 * (b - a).perp_dot(c - a)
            })
            .sum()
    }

    #[test]
    fn an_overlay_covers_the_face_and_shows_the_sum() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        for _ in 0..50 {
            let mut pt = || DVec2::new(rng.random_range(0.05..0.95), rng.random_range(0.05..0.95));
            let (c0, c1, c2) = (pt(), pt(), pt());
            let a = fan(c0, |p| 1.0 + p.x);
            let b = fan(c1, |p| if p == c1 { 3.0 } else { 0.5 * p.y });
            let c = fan(c2, |p| if p == c2 { 2.0 } else { 0.0 });
            let ms = [&a, &b, &c];
            let (ra, rb, rc) = (regions(&a), regions(&b), regions(&c));
            let value = |k: usize, t: u32, p: DVec2| value_in(ms[k], t, p);
            let (o, memo) = overlay(&a.positions, 2, (&ra, &[&rb, &rc]), &value, None);
            // Again from its own memo: the same mesh, bit for bit.
            let (again, _) = overlay(&a.positions, 2, (&ra, &[&rb, &rc]), &value, Some(&memo));
            assert_eq!(again.positions, o.positions);
            assert_eq!(again.triangles, o.triangles);
            assert_eq!(again.corner_values, o.corner_values);
            assert!((area(&o) - 1.0).abs() < 1e-12, "area {}", area(&o));
            assert_eq!(&o.positions[..5], &a.positions[..]);
            for t in &o.triangles {
                let [p, q, r] = t.map(|v| o.positions[v as usize]);
                assert!((q - p).perp_dot(r - p) > 0.0, "counter-clockwise");
            }
            let mut pt = || DVec2::new(rng.random_range(0.0..1.0), rng.random_range(0.0..1.0));
            for _ in 0..20 {
                let p = pt();
                let want = a.interpolate(CellId(1), p)
                    + b.interpolate(CellId(1), p)
                    + c.interpolate(CellId(1), p);
                let got = o.interpolate(CellId(1), p);
                assert!((got - want).abs() < 1e-9, "{got} vs {want} at {p}");
            }
            // Conforming: every edge inside the square has a twin.
            let mut edges = std::collections::HashMap::new();
            for t in &o.triangles {
                for k in 0..3 {
                    *edges.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
                }
            }
            for &(u, v) in edges.keys() {
                let (p, q) = (o.positions[u as usize], o.positions[v as usize]);
                let on_side = |s: fn(DVec2) -> f64| s(p) == s(q) && (s(p) == 0.0 || s(p) == 1.0);
                if !on_side(|p| p.x) && !on_side(|p| p.y) {
                    assert!(edges.contains_key(&(v, u)), "edge {p} {q} has no twin");
                }
            }
        }
    }
}
