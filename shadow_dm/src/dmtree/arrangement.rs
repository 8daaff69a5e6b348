//! A receiver's cells as the arrangement of its discontinuity segments (issue 14): every
//! shadow's penumbra, umbra, internal and contact segments, only where they are true
//! discontinuities (not inside any umbra, not behind the light), inserted as constraints of a
//! constrained Delaunay triangulation (spade's, which splits constraints where they cross).
//! The triangles are the cells, so cells and triangles grow with the segments and their
//! crossings, never with whole lines cut across other cells as the BSP merge does.
//!
//! An emitter event whose critical line another of the receiver's occluders stands across is
//! hidden (see [`hidden`](super::hidden)): its segment is left out there, as inside an umbra.
//!
//! Each set of triangles connected without crossing a constraint is one region of the
//! arrangement: one point of it (the centroid of its largest triangle) decides its occluder
//! list, by the same rules as the tree (penumbra regions taken a tolerance wide, so that lists
//! stay supersets; the umbra of an object hides its other faces; a solid's umbra lists its first
//! face as an umbra one). The tree's root is then a [`FlatIndex`] over the triangles, under
//! which later merges (a drag's shadows) split triangles as the BSP merge splits cells.

use glam::DVec2;
use spade::handles::FixedVertexHandle;
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};

use super::hidden::Blockers;
use super::receiver::{Carrier, CellValue, Occ, ReceiverDm};
use crate::geom::line2::Line2;
use crate::geom::poly2d;
use crate::geom::predicates::{Sign, orient2d};
use crate::mesh::dcel::Dcel;
use crate::model::{FaceId, ObjectId};
use crate::volumes::frame::{ReceiverFrame, Restricted};
use crate::volumes::shadow::{Critical, EdgeKind, ShadowEdge, SingleShadow};

/// One shadow to arrange: an occluder face's, or the umbra of a convex solid (`solid`: its
/// region is all umbra and lists `shadow.occluder` as an umbra occluder).
pub(crate) struct Piece<'a> {
    pub shadow: &'a SingleShadow,
    pub object: ObjectId,
    pub solid: bool,
    /// The occluder face (what may hide another shadow's events).
    pub face: &'a crate::model::Face,
}

/// A uniform grid over triangles: which ones a region may meet, which one holds a point.
#[derive(Debug)]
pub(crate) struct FlatIndex {
    tris: Vec<[DVec2; 3]>,
    lo: DVec2,
    inv: f64,
    nx: usize,
    ny: usize,
    offsets: Vec<u32>,
    items: Vec<u32>,
}

impl FlatIndex {
    pub(crate) fn new(tris: Vec<[DVec2; 3]>) -> FlatIndex {
        let (mut lo, mut hi) = (DVec2::INFINITY, DVec2::NEG_INFINITY);
        for p in tris.iter().flatten() {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        let ext = (hi - lo).max(DVec2::splat(f64::MIN_POSITIVE));
        let side = ((tris.len() as f64).sqrt() / 1.5).clamp(1.0, 512.0);
        let cell = ext.max_element() / side;
        let (nx, ny) = (
            ((ext.x / cell).ceil() as usize).max(1),
            ((ext.y / cell).ceil() as usize).max(1),
        );
        let mut idx = FlatIndex {
            tris,
            lo,
            inv: 1.0 / cell,
            nx,
            ny,
            offsets: vec![0; nx * ny + 1],
            items: Vec::new(),
        };
        let ranges: Vec<_> = idx.tris.iter().map(|t| idx.range(t)).collect();
        for ((x0, x1), (y0, y1)) in &ranges {
            for y in *y0..=*y1 {
                for x in *x0..=*x1 {
                    idx.offsets[y * nx + x + 1] += 1;
                }
            }
        }
        for i in 0..nx * ny {
            idx.offsets[i + 1] += idx.offsets[i];
        }
        let mut fill = idx.offsets.clone();
        idx.items = vec![0; idx.offsets[nx * ny] as usize];
        for (t, ((x0, x1), (y0, y1))) in ranges.iter().enumerate() {
            for y in *y0..=*y1 {
                for x in *x0..=*x1 {
                    let k = &mut fill[y * nx + x];
                    idx.items[*k as usize] = t as u32;
                    *k += 1;
                }
            }
        }
        idx
    }

    fn cell_of(&self, p: DVec2) -> (usize, usize) {
        let q = (p - self.lo) * self.inv;
        (
            (q.x.max(0.0) as usize).min(self.nx - 1),
            (q.y.max(0.0) as usize).min(self.ny - 1),
        )
    }

    fn range(&self, pts: &[DVec2]) -> ((usize, usize), (usize, usize)) {
        let (lo, hi) = poly2d::bounds(pts);
        let (a, b) = (self.cell_of(lo), self.cell_of(hi));
        ((a.0, b.0), (a.1, b.1))
    }

    /// Number of triangles.
    #[cfg(any(test, feature = "strict-checks"))]
    pub fn len(&self) -> usize {
        self.tris.len()
    }

    /// The triangles whose grid cells `region`'s box meets (sorted, once each).
    pub fn overlapping(&self, region: &[DVec2]) -> Vec<u32> {
        if region.is_empty() {
            return Vec::new();
        }
        let ((x0, x1), (y0, y1)) = self.range(region);
        let cells = (y0..=y1).flat_map(|y| (x0..=x1).map(move |x| y * self.nx + x));
        let entries =
            |c: usize| &self.items[self.offsets[c] as usize..self.offsets[c + 1] as usize];
        let words = self.tris.len().div_ceil(64);
        let count: usize = cells.clone().map(|c| entries(c).len()).sum();
        if count < words / 4 {
            // Few entries against a big index (a small region of a large floor): sorting them
            // costs less than a bit per triangle.
            let mut out: Vec<u32> = cells.flat_map(entries).copied().collect();
            out.sort_unstable();
            out.dedup();
            return out;
        }
        // A bit per triangle, read back in order: sorted and once each without sorting every
        // grid entry (a drag frame's shadows over a refined base meet thousands).
        let mut seen = vec![0u64; words];
        for c in cells {
            for &t in entries(c) {
                seen[t as usize / 64] |= 1u64 << (t % 64);
            }
        }
        let mut out = Vec::with_capacity(seen.iter().map(|w| w.count_ones() as usize).sum());
        for (w, &bits) in seen.iter().enumerate() {
            let mut b = bits;
            while b != 0 {
                out.push(w as u32 * 64 + b.trailing_zeros());
                b &= b - 1;
            }
        }
        out
    }

    /// `region` clipped to triangle `t` widened by `eps` (into `out`); returns its area.
    pub fn clip(&self, t: u32, region: &[DVec2], eps: f64, out: &mut Vec<DVec2>) -> f64 {
        let mut cur = region.to_vec();
        for l in self.edge_lines(t) {
            poly2d::clip_halfplane(&cur, l.n, l.c + eps, out);
            std::mem::swap(&mut cur, out);
            if cur.is_empty() {
                break;
            }
        }
        *out = cur;
        poly2d::signed_area(out)
    }

    /// The triangle holding `p` (the one it lies deepest in, among those of its grid cell).
    pub fn locate(&self, p: DVec2) -> u32 {
        let (x, y) = self.cell_of(p);
        let c = y * self.nx + x;
        let items = &self.items[self.offsets[c] as usize..self.offsets[c + 1] as usize];
        let depth = |t: u32| {
            self.edge_lines(t)
                .iter()
                .map(|l| l.distance(p))
                .fold(f64::INFINITY, f64::min)
        };
        let pick = |it: &mut dyn Iterator<Item = u32>| {
            it.map(|t| (t, depth(t)))
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(t, _)| t)
        };
        pick(&mut items.iter().copied())
            .or_else(|| pick(&mut (0..self.tris.len() as u32)))
            .unwrap_or(0)
    }

    /// Triangle `t`'s edge lines (its inside in front).
    pub fn edge_lines(&self, t: u32) -> smallvec::SmallVec<[Line2; 3]> {
        let [a, b, c] = self.tris[t as usize];
        [(a, b), (b, c), (c, a)]
            .iter()
            .filter_map(|&(p, q)| Line2::through(p, q))
            .collect()
    }
}

/// A segment to insert, and what made it.
pub(super) struct Part {
    pub(super) a: DVec2,
    pub(super) b: DVec2,
    carrier: u32,
}

/// Builds receiver `face`'s tree as the arrangement of `pieces` (in the canonical order) and
/// the contact segments of `contacts`. `None` where the triangulation fails (the caller then
/// merges the same shadows into a tree).
#[allow(clippy::too_many_arguments)]
pub(crate) fn arrange(
    face: FaceId,
    frame: ReceiverFrame,
    light_plane: &crate::geom::polygon::Plane,
    eps: f64,
    min_area_rel: f64,
    pieces: &[Piece],
    contacts: &[(FaceId, Vec<ShadowEdge>)],
) -> Option<ReceiverDm> {
    let light = match frame.restrict(light_plane.normal, light_plane.offset, 1.0) {
        Restricted::Line(l) => Some(l),
        Restricted::All => None,
        Restricted::Nothing => {
            return Some(ReceiverDm::new(face, frame, light_plane, eps, min_area_rel));
        }
    };
    let poly = frame.poly.clone();
    let (lo, hi) = poly2d::bounds(&poly);
    let size = (hi - lo).length();
    let min_area = min_area_rel * size * size;
    let mut carriers = vec![Carrier {
        kind: EdgeKind::Boundary,
        occluder: None,
        segment: None,
    }];
    let mut raw: Vec<Part> = Vec::new();
    // Per raw part, its critical lines and its piece (emitter events that another face may
    // hide: penumbra and internal edges).
    let mut events: Vec<Option<(Critical, u32)>> = Vec::new();
    let mut push = |kind, occluder, a: DVec2, b: DVec2, true_extent: bool, event| {
        carriers.push(Carrier {
            kind,
            occluder,
            segment: true_extent.then_some((a, b)),
        });
        raw.push(Part {
            a,
            b,
            carrier: carriers.len() as u32 - 1,
        });
        events.push(event);
    };
    // A shadow with no more area on the receiver than the tree would cut off changes nothing
    // (the tree's merge prunes it; so a candidate the broad phase keeps or drops makes no
    // difference, and an incremental update meets a rebuild).
    let kept: Vec<&Piece> = pieces
        .iter()
        .filter(|p| poly2d::signed_area(&p.shadow.penumbra_poly).abs() > min_area)
        .collect();
    for (k, p) in kept.iter().enumerate() {
        let s = p.shadow;
        for e in s.penumbra.iter().chain(&s.umbra).chain(&s.internal) {
            if !e.smooth {
                let event = match e.kind {
                    EdgeKind::Penumbra | EdgeKind::Internal
                        if !p.solid && e.critical != Critical::None =>
                    {
                        Some((e.critical, k as u32))
                    }
                    _ => None,
                };
                push(
                    e.kind,
                    Some(s.occluder),
                    e.segment.0,
                    e.segment.1,
                    true,
                    event,
                );
            }
        }
    }
    for (f, segs) in contacts {
        for e in segs {
            push(EdgeKind::D0, Some(*f), e.segment.0, e.segment.1, true, None);
        }
    }
    if let Some(l) = light
        && let Some((a, b)) = chord(&poly, &l)
    {
        push(EdgeKind::LightPlane, None, a, b, false, None);
    }
    // Where the light is hidden whole, nothing is a discontinuity.
    let mut dark: Vec<Vec<DVec2>> = kept
        .iter()
        .map(|p| {
            if p.solid {
                p.shadow.penumbra_poly.clone()
            } else {
                p.shadow.umbra_poly.clone()
            }
        })
        .filter(|u| u.len() >= 3)
        .map(ccw)
        .collect();
    if let Some(l) = light {
        let mut behind = Vec::new();
        poly2d::clip_halfplane(&poly, -l.n, -l.c, &mut behind);
        if behind.len() >= 3 {
            dark.push(ccw(behind));
        }
    }
    let dark_boxes: Vec<_> = dark.iter().map(|d| poly2d::bounds(d)).collect();
    let dark_grid = BoxGrid::new(&dark_boxes, lo, hi);
    let receiver = ccw(poly.clone());
    let mut parts: Vec<Part> = Vec::with_capacity(raw.len() + poly.len());
    for (i, &a) in receiver.iter().enumerate() {
        let b = receiver[(i + 1) % receiver.len()];
        parts.push(Part { a, b, carrier: 0 });
    }
    // A part along the receiver's boundary is the boundary already (a contact where a face of
    // the receiver's own box meets it: the tree's split along it cuts nothing either).
    let rim: Vec<Line2> = (0..receiver.len())
        .filter_map(|i| Line2::through(receiver[i], receiver[(i + 1) % receiver.len()]))
        .collect();
    let on_rim = |a: DVec2, b: DVec2| {
        rim.iter()
            .any(|l| l.distance(a).abs() <= eps && l.distance(b).abs() <= eps)
    };
    // What a part keeps of itself inside the receiver is measured against the receiver's hull:
    // a face read from a file is convex only to the rounding of its corners (a tube's side
    // has its corners along each long edge a rounding error off the edge's line, on either
    // side of it), and clipping by the line of every edge cut each part that ends on the
    // boundary a rounding error short of it, leaving a gap that joined the regions on either
    // side (the light's plane across such a side: the whole side dark, `open_geometry.rs`).
    let hull = {
        let (mut h, mut tmp) = (receiver.clone(), Vec::new());
        poly2d::convex_hull(&mut h, &mut tmp);
        h
    };
    let mut keep = Vec::new();
    let blockers = Blockers::new(&kept, lo, hi);
    // The pieces some of whose penumbra edge is hidden: listed wherever they overlap.
    let mut partial = vec![false; kept.len()];
    for (r, event) in raw.iter().zip(&events) {
        visible_parts(r, &hull, (&dark, &dark_grid), eps, &mut keep);
        if let Some((c, k)) = *event
            && blockers.cut(&frame, light_plane, r, (c, k), eps, &mut keep)
            && carriers[r.carrier as usize].kind == EdgeKind::Penumbra
        {
            partial[k as usize] = true;
        }
        for &(t0, t1) in &keep {
            let (a, b) = (r.a + (r.b - r.a) * t0, r.a + (r.b - r.a) * t1);
            if (b - a).length() > eps && !on_rim(a, b) {
                parts.push(Part {
                    a,
                    b,
                    carrier: r.carrier,
                });
            }
        }
    }
    let tri = triangulate(&parts, receiver.len(), eps)?;
    let (positions, tris, constraint) = keep_inside(tri)?;
    let construction = carriers.len() as u32;
    carriers.push(Carrier {
        kind: EdgeKind::Construction,
        occluder: None,
        segment: None,
    });
    let part_boxes: Vec<(DVec2, DVec2)> =
        parts.iter().map(|p| (p.a.min(p.b), p.a.max(p.b))).collect();
    let finder = BoxGrid::new(&part_boxes, lo, hi);
    let dcel = Dcel::from_triangles(positions.clone(), &tris, |a, b| {
        if constraint.contains(&(a.min(b), a.max(b))) {
            finder.carrier(
                &parts,
                &carriers,
                positions[a as usize],
                positions[b as usize],
            )
        } else {
            construction
        }
    })?;
    let region_of = regions(&tris, &constraint);
    let corners: Vec<[DVec2; 3]> = tris
        .iter()
        .map(|t| t.map(|v| positions[v as usize]))
        .collect();
    let flat = FlatIndex::new(corners);
    let mut cells = Vec::with_capacity(tris.len() + 1);
    cells.push(CellValue::default());
    cells.extend(cell_values(
        &flat,
        &region_of,
        (&kept, &partial),
        light,
        eps,
    ));
    Some(ReceiverDm::from_triangles(
        face,
        frame,
        dcel,
        cells,
        carriers,
        flat,
        eps,
        min_area,
        pieces.len(),
    ))
}

/// `poly` counter-clockwise.
fn ccw(mut poly: Vec<DVec2>) -> Vec<DVec2> {
    if poly2d::signed_area(&poly) < 0.0 {
        poly.reverse();
    }
    poly
}

/// The part of line `l` inside convex `poly`.
fn chord(poly: &[DVec2], l: &Line2) -> Option<(DVec2, DVec2)> {
    let n = poly.len();
    let mut hits = Vec::new();
    for i in 0..n {
        let (p, q) = (poly[i], poly[(i + 1) % n]);
        let (dp, dq) = (l.distance(p), l.distance(q));
        if (dp < 0.0) != (dq < 0.0) {
            hits.push(p + (q - p) * (dp / (dp - dq)));
        }
    }
    (hits.len() == 2).then(|| (hits[0], hits[1]))
}

/// The parameter intervals of `r` inside `receiver` (convex) and outside every dark region it
/// goes into by more than `eps` (into `out`).
fn visible_parts(
    r: &Part,
    receiver: &[DVec2],
    (dark, grid): (&[Vec<DVec2>], &BoxGrid),
    eps: f64,
    out: &mut Vec<(f64, f64)>,
) {
    out.clear();
    let Some(inside) = interval_in(r.a, r.b, receiver, 0.0) else {
        return;
    };
    out.push(inside);
    let mut near = Vec::new();
    grid.query(r.a.min(r.b), r.a.max(r.b), &mut near);
    for d in near.iter().map(|&i| &dark[i as usize]) {
        // Cut where it enters the region, if it goes in deeper than `eps` anywhere: its new
        // end then lies on the region's edge (within rounding, so it is snapped onto the edge
        // whatever the scale), not a tolerance inside it.
        if interval_in(r.a, r.b, d, eps).is_none() {
            continue;
        }
        let Some((h0, h1)) = interval_in(r.a, r.b, d, 0.0) else {
            continue;
        };
        take_out(out, (h0, h1));
        if out.is_empty() {
            return;
        }
    }
}

/// Takes the interval `h0..h1` out of the disjoint intervals `keep`; whether it met any.
pub(super) fn take_out(keep: &mut Vec<(f64, f64)>, (h0, h1): (f64, f64)) -> bool {
    let mut met = false;
    let mut next = Vec::with_capacity(keep.len() + 1);
    for &(t0, t1) in keep.iter() {
        if h1 <= t0 || h0 >= t1 {
            next.push((t0, t1));
            continue;
        }
        met = true;
        if h0 > t0 {
            next.push((t0, h0));
        }
        if h1 < t1 {
            next.push((h1, t1));
        }
    }
    *keep = next;
    met
}

/// The parameters of segment `a -> b` at least `margin` inside convex counter-clockwise
/// `poly`, if any.
fn interval_in(a: DVec2, b: DVec2, poly: &[DVec2], margin: f64) -> Option<(f64, f64)> {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    let n = poly.len();
    for i in 0..n {
        let l = Line2::through(poly[i], poly[(i + 1) % n])?;
        let (da, db) = (l.distance(a) - margin, l.distance(b) - margin);
        if da < 0.0 && db < 0.0 {
            return None;
        }
        if da < 0.0 {
            t0 = t0.max(da / (da - db));
        } else if db < 0.0 {
            t1 = t1.min(da / (da - db));
        }
        if t0 >= t1 {
            return None;
        }
    }
    Some((t0, t1))
}

type Cdt = ConstrainedDelaunayTriangulation<Point2<f64>>;

/// The constrained triangulation of `parts` (the receiver's edges first), built as a snap
/// rounding: endpoints within `eps` of one another are one vertex, every proper crossing of two
/// parts (decided by exact orientation tests) is a vertex too, and each part passes through
/// every vertex within `eps` of it (a segment that ends on another, such as an internal edge on
/// a penumbra edge or a shadow edge on the receiver's boundary, ends a rounding error short of
/// it or past it, and short would leave a gap joining the regions on either side). The pieces
/// between consecutive vertices then cross nothing and go in as plain constraints; one that
/// still meets another (a snap moved a vertex across a nearly parallel neighbour) splits it at
/// the crossing; `None` if that fails too (the caller merges the shadows into a tree instead).
fn triangulate(parts: &[Part], boundary: usize, eps: f64) -> Option<Cdt> {
    let mut welder = Welder::new(eps);
    let all: Vec<(u32, u32)> = parts
        .iter()
        .map(|p| Some((welder.id(p.a)?, welder.id(p.b)?)))
        .collect::<Option<Vec<_>>>()?;
    let rim: Vec<(u32, u32)> = all[..boundary].to_vec();
    let mut ends: Vec<(u32, u32)> = all
        .into_iter()
        .filter(|(a, b)| a != b)
        .map(|(a, b)| (a.min(b), a.max(b)))
        .collect();
    ends.sort_unstable();
    ends.dedup();
    for p in crossings(&welder.points, &ends) {
        welder.id(p)?;
    }
    let mut pts = welder.points;
    onto_boundary(&mut pts, &rim, eps);
    let grid = PointGrid::new(&pts);
    let mut pieces: Vec<(u32, u32)> = Vec::with_capacity(2 * ends.len());
    let mut on: Vec<(f64, u32)> = Vec::new();
    for &(a, b) in &ends {
        grid.near_segment(&pts, a, b, eps, &mut on);
        let mut prev = a;
        for v in on.iter().map(|&(_, v)| v).chain(std::iter::once(b)) {
            if v != prev {
                pieces.push((prev.min(v), prev.max(v)));
            }
            prev = v;
        }
    }
    pieces.sort_unstable();
    pieces.dedup();
    let mut cdt = Cdt::new();
    let handles: Vec<FixedVertexHandle> = pts
        .iter()
        .map(|p| cdt.insert(Point2::new(p.x, p.y)).ok())
        .collect::<Option<_>>()?;
    for &(a, b) in &pieces {
        let (ha, hb) = (handles[a as usize], handles[b as usize]);
        // A piece that still crosses one already in (a snap moved a vertex across a nearly
        // parallel neighbour) splits it where they cross instead.
        if ha != hb
            && !cdt.exists_constraint(ha, hb)
            && cdt.try_add_constraint(ha, hb).is_empty()
            && cdt.add_constraint_and_split(ha, hb, |p| p).is_empty()
        {
            return None;
        }
    }
    Some(cdt)
}

/// Moves each point within `eps` of a boundary edge `rim` (not one of its ends) onto it: the
/// boundary then passes through it without bending inward or outward by up to `eps` (which
/// took a sliver of area from the receiver, or added one).
fn onto_boundary(pts: &mut [DVec2], rim: &[(u32, u32)], eps: f64) {
    for v in 0..pts.len() as u32 {
        for &(a, b) in rim {
            if v == a || v == b {
                continue;
            }
            let (pa, pb, p) = (pts[a as usize], pts[b as usize], pts[v as usize]);
            let d = pb - pa;
            let t = (p - pa).dot(d) / d.length_squared().max(f64::MIN_POSITIVE);
            let q = pa + d * t;
            if t > 0.0 && t < 1.0 && q.distance(p) <= eps {
                pts[v as usize] = q;
                break;
            }
        }
    }
}

/// The points where two of the segments `ends` (between `pts`) cross properly.
fn crossings(pts: &[DVec2], ends: &[(u32, u32)]) -> Vec<DVec2> {
    let (lo, hi) = poly2d::bounds(pts);
    let boxes: Vec<(DVec2, DVec2)> = ends
        .iter()
        .map(|&(a, b)| {
            let (pa, pb) = (pts[a as usize], pts[b as usize]);
            (pa.min(pb), pa.max(pb))
        })
        .collect();
    let cells = BoxGrid::new(&boxes, lo, hi).cells;
    let mut pairs: Vec<(u32, u32)> = cells
        .iter()
        .flat_map(|c| {
            c.iter()
                .enumerate()
                .flat_map(move |(k, &i)| c[k + 1..].iter().map(move |&j| (i.min(j), i.max(j))))
        })
        .collect();
    pairs.sort_unstable();
    pairs.dedup();
    let mut out = Vec::new();
    for (i, j) in pairs {
        let ((a, b), (c, d)) = (ends[i as usize], ends[j as usize]);
        if a == c || a == d || b == c || b == d {
            continue;
        }
        let [pa, pb, pc, pd] = [a, b, c, d].map(|v| pts[v as usize]);
        let (o1, o2) = (orient2d(pa, pb, pc), orient2d(pa, pb, pd));
        let (o3, o4) = (orient2d(pc, pd, pa), orient2d(pc, pd, pb));
        let opposite = |x: Sign, y: Sign| {
            matches!(
                (x, y),
                (Sign::Positive, Sign::Negative) | (Sign::Negative, Sign::Positive)
            )
        };
        if opposite(o1, o2) && opposite(o3, o4) {
            let (da, db) = ((pd - pc).perp_dot(pa - pc), (pd - pc).perp_dot(pb - pc));
            // Nearly parallel, the rounded sides can be equal: no point then (the triangulation
            // splits the two where they cross).
            let t = da / (da - db);
            if t.is_finite() {
                out.push(pa + (pb - pa) * t.clamp(0.0, 1.0));
            }
        }
    }
    out
}

/// Points within a distance of one already seen are that one.
struct Welder {
    eps: f64,
    inv: f64,
    grid: rustc_hash::FxHashMap<(i64, i64), smallvec::SmallVec<[u32; 2]>>,
    points: Vec<DVec2>,
}

impl Welder {
    fn new(eps: f64) -> Welder {
        Welder {
            eps,
            inv: 1.0 / (4.0 * eps),
            grid: Default::default(),
            points: Vec::new(),
        }
    }

    fn id(&mut self, p: DVec2) -> Option<u32> {
        if !p.is_finite() {
            return None;
        }
        let (cx, cy) = (
            (p.x * self.inv).floor() as i64,
            (p.y * self.inv).floor() as i64,
        );
        for dy in -1..=1 {
            for dx in -1..=1 {
                if let Some(v) = self.grid.get(&(cx + dx, cy + dy))
                    && let Some(&i) = v
                        .iter()
                        .find(|&&i| self.points[i as usize].distance(p) <= self.eps)
                {
                    return Some(i);
                }
            }
        }
        let i = self.points.len() as u32;
        self.points.push(p);
        self.grid.entry((cx, cy)).or_default().push(i);
        Some(i)
    }
}

/// The points by cells of a uniform grid.
struct PointGrid {
    lo: DVec2,
    inv: f64,
    n: usize,
    offsets: Vec<u32>,
    items: Vec<u32>,
}

impl PointGrid {
    fn new(pts: &[DVec2]) -> PointGrid {
        let (lo, hi) = poly2d::bounds(pts);
        let n = ((pts.len() as f64).sqrt() as usize).clamp(1, 256);
        let ext = (hi - lo).max_element().max(f64::MIN_POSITIVE);
        let mut g = PointGrid {
            lo,
            inv: n as f64 / ext,
            n,
            offsets: vec![0; n * n + 1],
            items: vec![0; pts.len()],
        };
        let cells: Vec<usize> = pts.iter().map(|&p| g.index(g.cell(p))).collect();
        for &c in &cells {
            g.offsets[c + 1] += 1;
        }
        for i in 0..n * n {
            g.offsets[i + 1] += g.offsets[i];
        }
        let mut fill = g.offsets.clone();
        for (i, &c) in cells.iter().enumerate() {
            g.items[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
        g
    }

    fn cell(&self, p: DVec2) -> (usize, usize) {
        let q = (p - self.lo) * self.inv;
        (
            (q.x.max(0.0) as usize).min(self.n - 1),
            (q.y.max(0.0) as usize).min(self.n - 1),
        )
    }

    fn index(&self, (x, y): (usize, usize)) -> usize {
        y * self.n + x
    }

    /// The points in the box `lo ..= hi` (into `out`).
    fn in_box(&self, pts: &[DVec2], lo: DVec2, hi: DVec2, out: &mut Vec<u32>) {
        out.clear();
        let (c0, c1) = (self.cell(lo), self.cell(hi));
        for y in c0.1..=c1.1 {
            for x in c0.0..=c1.0 {
                let c = self.index((x, y));
                out.extend(
                    self.items[self.offsets[c] as usize..self.offsets[c + 1] as usize]
                        .iter()
                        .copied()
                        .filter(|&v| {
                            let p = pts[v as usize];
                            p.x >= lo.x && p.y >= lo.y && p.x <= hi.x && p.y <= hi.y
                        }),
                );
            }
        }
    }

    /// The points other than `a` and `b` within `eps` of segment `a -> b`, strictly between
    /// them, by their parameter along it (into `out`).
    fn near_segment(&self, pts: &[DVec2], a: u32, b: u32, eps: f64, out: &mut Vec<(f64, u32)>) {
        out.clear();
        let (pa, pb) = (pts[a as usize], pts[b as usize]);
        let d = pb - pa;
        let len2 = d.length_squared();
        let (c0, c1) = (
            self.cell(pa.min(pb) - DVec2::splat(eps)),
            self.cell(pa.max(pb) + DVec2::splat(eps)),
        );
        for y in c0.1..=c1.1 {
            for x in c0.0..=c1.0 {
                let c = self.index((x, y));
                for &v in &self.items[self.offsets[c] as usize..self.offsets[c + 1] as usize] {
                    if v == a || v == b {
                        continue;
                    }
                    let p = pts[v as usize];
                    let t = (p - pa).dot(d) / len2;
                    if t <= 0.0 || t >= 1.0 {
                        continue;
                    }
                    if (pa + d * t).distance(p) <= eps {
                        out.push((t, v));
                    }
                }
            }
        }
        out.sort_by(|x, y| x.0.total_cmp(&y.0));
    }
}

/// Vertex positions, triangles (counter-clockwise) and constraint edges (`(min, max)`) of the
/// triangles of `cdt` inside the receiver's boundary, with the vertices renumbered to those
/// used. Every constraint lies on or inside the boundary chain (parts are clipped to the
/// receiver and pass through the boundary's vertices near them), so what lies outside it are
/// pockets of the convex hull (a boundary vertex a rounding error inside its edge's line),
/// reached from the hull without crossing a constraint.
#[allow(clippy::type_complexity)]
fn keep_inside(cdt: Cdt) -> Option<(Vec<DVec2>, Vec<[u32; 3]>, rustc_hash::FxHashSet<(u32, u32)>)> {
    let mut outside = vec![false; cdt.num_all_faces()];
    let mut stack = Vec::new();
    for e in cdt.convex_hull() {
        for f in [e.face(), e.rev().face()] {
            if let Some(inner) = f.as_inner()
                && !e.is_constraint_edge()
                && !outside[inner.fix().index()]
            {
                outside[inner.fix().index()] = true;
                stack.push(inner.fix());
            }
        }
    }
    while let Some(f) = stack.pop() {
        for e in cdt.face(f).adjacent_edges() {
            if e.is_constraint_edge() {
                continue;
            }
            if let Some(g) = e.rev().face().as_inner()
                && !outside[g.fix().index()]
            {
                outside[g.fix().index()] = true;
                stack.push(g.fix());
            }
        }
    }
    let pos: Vec<DVec2> = cdt
        .vertices()
        .map(|v| DVec2::new(v.position().x, v.position().y))
        .collect();
    let mut renum = vec![u32::MAX; pos.len()];
    let mut positions = Vec::with_capacity(pos.len());
    let mut tris = Vec::with_capacity(cdt.num_inner_faces());
    let mut constraint = rustc_hash::FxHashSet::default();
    for f in cdt.inner_faces() {
        if outside[f.fix().index()] {
            continue;
        }
        let t = f.vertices().map(|v| v.fix().index());
        let mut out = [0u32; 3];
        for (k, &v) in t.iter().enumerate() {
            if renum[v] == u32::MAX {
                renum[v] = positions.len() as u32;
                positions.push(pos[v]);
            }
            out[k] = renum[v];
        }
        tris.push(out);
    }
    for e in cdt.undirected_edges() {
        if e.is_constraint_edge() {
            let [a, b] = e.vertices().map(|v| renum[v.fix().index()]);
            if a != u32::MAX && b != u32::MAX {
                constraint.insert((a.min(b), a.max(b)));
            }
        }
    }
    (!tris.is_empty()).then_some((positions, tris, constraint))
}

/// The region of each triangle: triangles that share an edge that is not a constraint are in
/// one region (union-find; regions numbered in order of their first triangle).
fn regions(tris: &[[u32; 3]], constraint: &rustc_hash::FxHashSet<(u32, u32)>) -> Vec<u32> {
    let mut parent: Vec<u32> = (0..tris.len() as u32).collect();
    fn find(parent: &mut [u32], mut x: u32) -> u32 {
        while parent[x as usize] != x {
            parent[x as usize] = parent[parent[x as usize] as usize];
            x = parent[x as usize];
        }
        x
    }
    let mut by_edge: rustc_hash::FxHashMap<(u32, u32), u32> = Default::default();
    for (t, tri) in tris.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            let key = (a.min(b), a.max(b));
            if constraint.contains(&key) {
                continue;
            }
            match by_edge.get(&key) {
                Some(&u) => {
                    let (ru, rt) = (find(&mut parent, u), find(&mut parent, t as u32));
                    if ru != rt {
                        parent[ru.max(rt) as usize] = ru.min(rt);
                    }
                }
                None => {
                    by_edge.insert(key, t as u32);
                }
            }
        }
    }
    let mut number = vec![u32::MAX; tris.len()];
    let mut next = 0;
    (0..tris.len() as u32)
        .map(|t| {
            let r = find(&mut parent, t) as usize;
            if number[r] == u32::MAX {
                number[r] = next;
                next += 1;
            }
            number[r]
        })
        .collect()
}

/// Each triangle's value: its region's, decided at the centroid of the region's largest
/// triangle; a face some of whose penumbra edges were left out as smooth or hidden (so that its
/// penumbra need not follow the regions; `partial`) is listed in every region its penumbra
/// overlaps, so that lists stay supersets. (Listing such a face only in the triangles it overlaps was tried: the
/// teapot's lists stayed as long, 291 faces a vertex, and adding to them per triangle took its
/// arranging from 92 to 228 s.)
fn cell_values(
    flat: &FlatIndex,
    region_of: &[u32],
    (pieces, partial): (&[&Piece], &[bool]),
    light: Option<Line2>,
    eps: f64,
) -> Vec<CellValue> {
    let count = region_of.iter().max().map_or(0, |&m| m as usize + 1);
    let mut best = vec![(f64::NEG_INFINITY, DVec2::ZERO); count];
    for (t, &r) in flat.tris.iter().zip(region_of) {
        let [a, b, c] = *t;
        let area = (b - a).perp_dot(c - a);
        if area > best[r as usize].0 {
            best[r as usize] = (area, (a + b + c) / 3.0);
        }
    }
    let shapes: Vec<_> = pieces
        .iter()
        .map(|p| {
            let pen = ccw(p.shadow.penumbra_poly.clone());
            let umbra = ccw(p.shadow.umbra_poly.clone());
            let bounds = poly2d::bounds(&pen);
            (pen, umbra, bounds)
        })
        .collect();
    // Per region, the partial pieces whose penumbra overlaps it (in piece order).
    let mut overlaps: Vec<Vec<u32>> = vec![Vec::new(); count];
    let mut clipped = Vec::new();
    for (k, (piece, (pen, _, _))) in pieces.iter().zip(&shapes).enumerate() {
        if piece.solid || !(partial[k] || piece.shadow.penumbra.iter().any(|e| e.smooth)) {
            continue;
        }
        for t in flat.overlapping(pen) {
            let r = region_of[t as usize] as usize;
            if overlaps[r].last() == Some(&(k as u32)) {
                continue;
            }
            let [a, b, c] = flat.tris[t as usize];
            let area = 0.5 * (b - a).perp_dot(c - a);
            if flat.clip(t, pen, 0.0, &mut clipped) > 1e-6 * area {
                overlaps[r].push(k as u32);
            }
        }
    }
    // The pieces that may hold each region's point: those whose box holds it (found per piece
    // through a grid of the points, so the work follows the pieces' sizes), and the partial
    // pieces overlapping it; in piece order.
    let reps: Vec<DVec2> = best.iter().map(|&(_, p)| p).collect();
    let grid = PointGrid::new(&reps);
    let mut near: Vec<Vec<u32>> = overlaps.clone();
    let mut found = Vec::new();
    for (k, (_, _, (lo, hi))) in shapes.iter().enumerate() {
        let e = DVec2::splat(eps);
        grid.in_box(&reps, *lo - e, *hi + e, &mut found);
        for &r in &found {
            near[r as usize].push(k as u32);
        }
    }
    let values: Vec<CellValue> = reps
        .iter()
        .zip(near.iter_mut())
        .zip(&overlaps)
        .map(|((&p, cand), over)| {
            let mut v = CellValue::default();
            if light.is_some_and(|l| l.distance(p) < 0.0) {
                v.behind_light = true;
                return v;
            }
            cand.sort_unstable();
            cand.dedup();
            for &k in cand.iter() {
                let (piece, (pen, umbra, _)) = (pieces[k as usize], &shapes[k as usize]);
                let listed = over.binary_search(&k).is_ok();
                if v.occluders
                    .iter()
                    .any(|o| o.umbra && o.object == piece.object)
                {
                    continue;
                }
                let occ = |umbra| Occ {
                    face: piece.shadow.occluder,
                    object: piece.object,
                    umbra,
                };
                if piece.solid {
                    if inside(pen, p, 0.0) {
                        v.add(occ(true));
                    }
                } else if listed || inside(pen, p, eps) {
                    let s = piece.shadow;
                    let in_umbra =
                        !umbra.is_empty() && (s.umbra.is_empty() || inside(umbra, p, 0.0));
                    v.add(occ(in_umbra));
                }
            }
            v
        })
        .collect();
    region_of
        .iter()
        .map(|&r| values[r as usize].clone())
        .collect()
}

/// Whether `p` lies in convex counter-clockwise `poly` widened by `margin`.
fn inside(poly: &[DVec2], p: DVec2, margin: f64) -> bool {
    let n = poly.len();
    n >= 3
        && (0..n).all(|i| {
            Line2::through(poly[i], poly[(i + 1) % n]).is_none_or(|l| l.distance(p) >= -margin)
        })
}

/// The parts by grid cell of their boxes, to find the part an edge of the triangulation lies
/// on.
pub(super) struct BoxGrid {
    lo: DVec2,
    inv: f64,
    n: usize,
    cells: Vec<Vec<u32>>,
}

impl BoxGrid {
    /// A grid over `lo ..= hi` holding each of `boxes` in the cells it covers.
    pub(super) fn new(boxes: &[(DVec2, DVec2)], lo: DVec2, hi: DVec2) -> BoxGrid {
        let side = ((boxes.len() as f64).sqrt()).clamp(1.0, 256.0);
        let ext = (hi - lo).max_element().max(f64::MIN_POSITIVE);
        let n = side as usize;
        let mut g = BoxGrid {
            lo,
            inv: n as f64 / ext,
            n,
            cells: vec![Vec::new(); n * n],
        };
        for (i, (blo, bhi)) in boxes.iter().enumerate() {
            let (a, b) = (g.cell(*blo), g.cell(*bhi));
            for y in a.1..=b.1 {
                for x in a.0..=b.0 {
                    g.cells[y * n + x].push(i as u32);
                }
            }
        }
        g
    }

    /// The boxes sharing a cell with the box `lo ..= hi` (sorted, once each; into `out`).
    pub(super) fn query(&self, lo: DVec2, hi: DVec2, out: &mut Vec<u32>) {
        out.clear();
        let (a, b) = (self.cell(lo), self.cell(hi));
        for y in a.1..=b.1 {
            for x in a.0..=b.0 {
                out.extend_from_slice(&self.cells[y * self.n + x]);
            }
        }
        out.sort_unstable();
        out.dedup();
    }

    fn cell(&self, p: DVec2) -> (usize, usize) {
        let q = (p - self.lo) * self.inv;
        (
            (q.x.max(0.0) as usize).min(self.n - 1),
            (q.y.max(0.0) as usize).min(self.n - 1),
        )
    }

    /// The carrier of the part nearest edge `a -> b`'s midpoint: the receiver's boundary
    /// first (as in the tree, where a contact along the boundary splits nothing), then a
    /// contact among parts as near (so that a vertex on it finds the face touching the
    /// receiver).
    fn carrier(&self, parts: &[Part], carriers: &[Carrier], a: DVec2, b: DVec2) -> u32 {
        let m = 0.5 * (a + b);
        let (x, y) = self.cell(m);
        let tie = 1e-9 * (b - a).length();
        let mut best: Option<(f64, u8, u32)> = None;
        for &i in &self.cells[y * self.n + x] {
            let p = &parts[i as usize];
            let d = poly2d::segment_distance(m, p.a, p.b);
            let d0 = match carriers[p.carrier as usize].kind {
                EdgeKind::Boundary => 2,
                EdgeKind::D0 => 1,
                _ => 0,
            };
            let better = match best {
                None => true,
                Some((bd, bd0, _)) => d < bd - tie || (d <= bd + tie && d0 > bd0),
            };
            if better {
                best = Some((d, d0, p.carrier));
            }
        }
        best.map_or(0, |(_, _, c)| c)
    }
}
