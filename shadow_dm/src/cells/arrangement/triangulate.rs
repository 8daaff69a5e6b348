//! The constrained triangulation of an arrangement's segments, as a snap rounding (see
//! [`triangulate`]), and the triangles of it inside the receiver.

use glam::DVec2;
use spade::handles::FixedVertexHandle;
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};

use crate::cells::grid::{BoxGrid, PointGrid};
use crate::cells::parts::Part;
use crate::geom::poly2d;
use crate::geom::predicates::{Sign, orient2d};

pub(super) type Cdt = ConstrainedDelaunayTriangulation<Point2<f64>>;

/// The constrained triangulation of `parts` (the receiver's edges first), built as a snap
/// rounding: endpoints within `eps` of one another are one vertex, every proper crossing of two
/// parts (decided by exact orientation tests) is a vertex too, and each part passes through
/// every vertex within `eps` of it (a segment that ends on another, such as an internal edge on
/// a penumbra edge or a shadow edge on the receiver's boundary, ends a rounding error short of
/// it or past it, and short would leave a gap joining the regions on either side). The pieces
/// between consecutive vertices then cross nothing and go in as plain constraints; one that
/// still meets another (a snap moved a vertex across a nearly parallel neighbour) splits it at
/// the crossing; `None` if that fails too (the caller merges the shadows into a tree instead).
pub(super) fn triangulate(parts: &[Part], boundary: usize, eps: f64) -> Option<Cdt> {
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
pub(super) fn onto_boundary(pts: &mut [DVec2], rim: &[(u32, u32)], eps: f64) {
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
pub(super) fn crossings(pts: &[DVec2], ends: &[(u32, u32)]) -> Vec<DVec2> {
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

/// Vertex positions, triangles (counter-clockwise) and constraint edges (`(min, max)`) of the
/// triangles of `cdt` inside the receiver's boundary, with the vertices renumbered to those
/// used. Every constraint lies on or inside the boundary chain (parts are clipped to the
/// receiver and pass through the boundary's vertices near them), so what lies outside it are
/// pockets of the convex hull (a boundary vertex a rounding error inside its edge's line),
/// reached from the hull without crossing a constraint.
#[allow(clippy::type_complexity)]
pub(super) fn keep_inside(
    cdt: Cdt,
) -> Option<(Vec<DVec2>, Vec<[u32; 3]>, rustc_hash::FxHashSet<(u32, u32)>)> {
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
