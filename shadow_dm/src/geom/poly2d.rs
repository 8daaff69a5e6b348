//! Convex polygons in 2-D: area, half-plane clipping, and subtraction of one convex polygon
//! from a set of convex fragments (the visible part of a light).

use glam::DVec2;

use super::predicates::{Sign, orient2d};

/// Signed area (positive for counter-clockwise loops).
pub(crate) fn signed_area(poly: &[DVec2]) -> f64 {
    let n = poly.len();
    if n < 3 {
        return 0.0;
    }
    let o = poly[0];
    let mut a = 0.0;
    for i in 1..n - 1 {
        a += (poly[i] - o).perp_dot(poly[i + 1] - o);
    }
    0.5 * a
}

/// Clips a convex polygon to the half-plane `a.x * p.x + a.y * p.y + c >= 0` (through `out`,
/// which is cleared first).
pub(crate) fn clip_halfplane(poly: &[DVec2], a: DVec2, c: f64, out: &mut Vec<DVec2>) {
    super::polygon::clip_convex_by(poly, |p| a.dot(p) + c, out);
}

/// Splits a convex polygon by the directed line `p -> q` into its left part and its right part.
/// Vertices exactly on the line (exact predicate) go to both parts.
pub(crate) fn split_by_line(
    poly: &[DVec2],
    p: DVec2,
    q: DVec2,
    left: &mut Vec<DVec2>,
    right: &mut Vec<DVec2>,
) {
    left.clear();
    right.clear();
    let n = poly.len();
    if n == 0 {
        return;
    }
    let dir = q - p;
    let side = |v: DVec2| orient2d(p, q, v);
    let dist = |v: DVec2| dir.perp_dot(v - p);
    let mut prev = poly[n - 1];
    let mut sp = side(prev);
    for &cur in poly {
        let sc = side(cur);
        if (sp == Sign::Positive && sc == Sign::Negative)
            || (sp == Sign::Negative && sc == Sign::Positive)
        {
            // The exact predicate separated the two ends; the rounded distances may not (both
            // within rounding of the line): then any point of the edge is as good.
            let dp = dist(prev);
            let dc = dist(cur);
            let t = dp / (dp - dc);
            let t = if t.is_finite() {
                t.clamp(0.0, 1.0)
            } else {
                0.5
            };
            let x = prev + (cur - prev) * t;
            left.push(x);
            right.push(x);
        }
        match sc {
            Sign::Positive => left.push(cur),
            Sign::Negative => right.push(cur),
            Sign::Zero => {
                left.push(cur);
                right.push(cur);
            }
        }
        prev = cur;
        sp = sc;
    }
    if left.len() < 3 {
        left.clear();
    }
    if right.len() < 3 {
        right.clear();
    }
}

/// Removes consecutive (cyclically) vertices closer than `tiny` to each other.
pub(crate) fn dedup_close(poly: &mut Vec<DVec2>, tiny: f64) {
    let mut i = 0;
    while poly.len() > 1 && i < poly.len() {
        let j = (i + 1) % poly.len();
        if (poly[j] - poly[i]).length() <= tiny {
            poly.remove(j);
        } else {
            i += 1;
        }
    }
}

/// Replaces the points `pts` by their convex hull, counter-clockwise, without collinear or
/// repeated vertices (Andrew's monotone chain with the exact orientation predicate; `tmp` is
/// scratch). Fewer than three points, or all on one line, leave fewer than three.
pub(crate) fn convex_hull(pts: &mut Vec<DVec2>, tmp: &mut Vec<DVec2>) {
    pts.sort_unstable_by(|a, b| a.x.total_cmp(&b.x).then_with(|| a.y.total_cmp(&b.y)));
    pts.dedup();
    let n = pts.len();
    if n < 3 {
        return;
    }
    tmp.clear();
    let turn = |t: &Vec<DVec2>, p: DVec2| orient2d(t[t.len() - 2], t[t.len() - 1], p);
    // Lower chain, left to right.
    for &p in pts.iter() {
        while tmp.len() >= 2 && turn(tmp, p) != Sign::Positive {
            tmp.pop();
        }
        tmp.push(p);
    }
    // Upper chain, right to left, on top of the lower one's last point.
    let floor = tmp.len() + 1;
    for &p in pts[..n - 1].iter().rev() {
        while tmp.len() >= floor && turn(tmp, p) != Sign::Positive {
            tmp.pop();
        }
        tmp.push(p);
    }
    // The last point is the first again.
    tmp.pop();
    std::mem::swap(pts, tmp);
}

/// Axis-aligned bounds of a 2-D point set.
pub(crate) fn bounds(poly: &[DVec2]) -> (DVec2, DVec2) {
    let mut lo = DVec2::splat(f64::INFINITY);
    let mut hi = DVec2::splat(f64::NEG_INFINITY);
    for v in poly {
        lo = lo.min(*v);
        hi = hi.max(*v);
    }
    (lo, hi)
}

/// Reusable buffers for [`subtract_convex`].
#[derive(Default)]
pub(crate) struct Scratch {
    left: Vec<DVec2>,
    right: Vec<DVec2>,
    next: Vec<Vec<DVec2>>,
    spare: Vec<Vec<DVec2>>,
}

/// Removes the convex, counter-clockwise polygon `hole` from every fragment in `fragments`
/// (each convex, counter-clockwise); the remaining region is returned as convex fragments.
/// Fragments with area below `min_area` are dropped.
pub(crate) fn subtract_convex(
    fragments: &mut Vec<Vec<DVec2>>,
    hole: &[DVec2],
    min_area: f64,
    scratch: &mut Scratch,
) {
    if hole.len() < 3 {
        return;
    }
    let (hlo, hhi) = bounds(hole);
    scratch.next.clear();
    for frag in fragments.drain(..) {
        let (flo, fhi) = bounds(&frag);
        if flo.x >= hhi.x || flo.y >= hhi.y || fhi.x <= hlo.x || fhi.y <= hlo.y {
            scratch.next.push(frag);
            continue;
        }
        // Walk the hole's edges: what lies right of an edge is outside the hole and is kept;
        // what lies left goes on to the next edge. What is left after all edges is inside.
        let mut inside = frag;
        let n = hole.len();
        for i in 0..n {
            let p = hole[i];
            let q = hole[(i + 1) % n];
            if p == q {
                continue; // a zero-length edge defines no line
            }
            split_by_line(&inside, p, q, &mut scratch.left, &mut scratch.right);
            if !scratch.right.is_empty() && signed_area(&scratch.right) > min_area {
                let mut piece = scratch.spare.pop().unwrap_or_default();
                std::mem::swap(&mut piece, &mut scratch.right);
                scratch.next.push(piece);
            }
            // What is left goes on (the buffers trade places: `split_by_line` clears them).
            std::mem::swap(&mut inside, &mut scratch.left);
            if inside.is_empty() {
                break;
            }
        }
        scratch.spare.push(inside);
    }
    std::mem::swap(fragments, &mut scratch.next);
}

/// Convex polygons stored flat (the shadows of one evaluation).
#[derive(Default)]
pub(crate) struct Polygons {
    pts: Vec<DVec2>,
    /// `start[i]..start[i + 1]` are polygon `i`'s corners (`start[0] = 0` once one is in).
    start: Vec<usize>,
}

impl Polygons {
    /// Removes every polygon.
    pub(crate) fn clear(&mut self) {
        self.pts.clear();
        self.start.clear();
    }

    /// Adds a polygon.
    pub(crate) fn push(&mut self, poly: &[DVec2]) {
        if self.start.is_empty() {
            self.start.push(0);
        }
        self.pts.extend_from_slice(poly);
        self.start.push(self.pts.len());
    }

    /// How many there are.
    pub(crate) fn len(&self) -> usize {
        self.start.len().saturating_sub(1)
    }

    /// Polygon `i`'s corners.
    pub(crate) fn get(&self, i: usize) -> &[DVec2] {
        &self.pts[self.start[i]..self.start[i + 1]]
    }
}

/// Whether no two of `polys` (each convex, counter-clockwise) share interior points: their
/// boxes are apart, or an edge of one has the other wholly on its outer side (on the line
/// counts as outside: polygons that only touch are apart). Plain `f64`: polygons that overlap
/// only by rounding may count either way.
pub(crate) fn pairwise_disjoint(polys: &Polygons) -> bool {
    pairwise_disjoint_but(polys, |_, _| false)
}

/// [`pairwise_disjoint`], leaving out the pairs `(i, j)` (`i < j`) that `skip` names.
pub(crate) fn pairwise_disjoint_but(polys: &Polygons, skip: impl Fn(usize, usize) -> bool) -> bool {
    let n = polys.len();
    let boxes: smallvec::SmallVec<[(DVec2, DVec2); 8]> =
        (0..n).map(|i| bounds(polys.get(i))).collect();
    (0..n).all(|i| {
        (i + 1..n).all(|j| {
            if skip(i, j) {
                return true;
            }
            let (a, b) = (polys.get(i), polys.get(j));
            boxes_apart(boxes[i], boxes[j]) || outside(a, b) || outside(b, a)
        })
    })
}

/// Whether two boxes `(lo, hi)` meet in no more than a side.
fn boxes_apart((li, hi): (DVec2, DVec2), (lj, hj): (DVec2, DVec2)) -> bool {
    hi.x <= lj.x || hj.x <= li.x || hi.y <= lj.y || hj.y <= li.y
}

/// Whether an edge of `a` has `b` wholly on its outer side (on the line counts as outside).
fn outside(a: &[DVec2], b: &[DVec2]) -> bool {
    (0..a.len()).any(|k| {
        let (p, q) = (a[k], a[(k + 1) % a.len()]);
        b.iter().all(|&v| (q - p).perp_dot(v - p) <= 0.0)
    })
}

/// Buffers for [`subtract_in_grid`].
#[derive(Default)]
pub(crate) struct GridScratch {
    cells: Vec<Vec<Vec<DVec2>>>,
    order: Vec<(f64, usize)>,
    tmp: Vec<DVec2>,
    tmp2: Vec<DVec2>,
}

/// `base` (convex, counter-clockwise) less every hole of `holes` (each convex,
/// counter-clockwise), as convex fragments into `out`: [`subtract_convex`] within each cell of
/// a `g x g` grid over the base's box, so that a hole cuts only the fragments of the cells its
/// box meets. Subtracting a long list from the whole base cuts every fragment along the whole
/// lines of each hole's edges, and a tessellated occluder's hundred shadows make thousands of
/// fragments; in a grid the lines end at the cells' sides. Fragments with area below
/// `min_area` are dropped.
pub(crate) fn subtract_in_grid(
    base: &[DVec2],
    holes: &Polygons,
    g: usize,
    min_area: f64,
    grid: &mut GridScratch,
    scratch: &mut Scratch,
    out: &mut Vec<Vec<DVec2>>,
) {
    let g = g.max(1);
    let (lo, hi) = bounds(base);
    let size = (hi - lo) / g as f64;
    grid.cells.resize_with(g * g, Vec::new);
    for (k, cell) in grid.cells.iter_mut().enumerate() {
        cell.clear();
        let (gx, gy) = (k % g, k / g);
        grid.tmp.clear();
        grid.tmp.extend_from_slice(base);
        // The cell's sides inside the box (the box's own sides cut nothing).
        let x0 = lo.x + size.x * gx as f64;
        let y0 = lo.y + size.y * gy as f64;
        let mut sides = smallvec::SmallVec::<[(DVec2, f64); 4]>::new();
        if gx > 0 {
            sides.push((DVec2::X, -x0));
        }
        if gx + 1 < g {
            sides.push((-DVec2::X, x0 + size.x));
        }
        if gy > 0 {
            sides.push((DVec2::Y, -y0));
        }
        if gy + 1 < g {
            sides.push((-DVec2::Y, y0 + size.y));
        }
        for (a, c) in sides {
            clip_halfplane(&grid.tmp, a, c, &mut grid.tmp2);
            std::mem::swap(&mut grid.tmp, &mut grid.tmp2);
        }
        if grid.tmp.len() >= 3 && signed_area(&grid.tmp) > min_area {
            cell.push(grid.tmp.clone());
        }
    }
    let index = |v: f64, lo: f64, size: f64| {
        if size > 0.0 {
            (((v - lo) / size).floor().max(0.0) as usize).min(g - 1)
        } else {
            0
        }
    };
    // Large holes first: they empty whole cells, and the small ones after find less to cut.
    grid.order.clear();
    grid.order
        .extend((0..holes.len()).map(|i| (signed_area(holes.get(i)), i)));
    grid.order
        .sort_unstable_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    for &(_, i) in &grid.order {
        let hole = holes.get(i);
        let (hlo, hhi) = bounds(hole);
        for gy in index(hlo.y, lo.y, size.y)..=index(hhi.y, lo.y, size.y) {
            for gx in index(hlo.x, lo.x, size.x)..=index(hhi.x, lo.x, size.x) {
                let cell = &mut grid.cells[gy * g + gx];
                if !cell.is_empty() {
                    subtract_convex(cell, hole, min_area, scratch);
                }
            }
        }
    }
    out.clear();
    for cell in &mut grid.cells {
        out.append(cell);
    }
}

/// The distance from `p` to the segment `a`-`b`.
pub(crate) fn segment_distance(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let d = b - a;
    let t = ((p - a).dot(d) / d.length_squared().max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
    p.distance(a + d * t)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(x0: f64, y0: f64, s: f64) -> Vec<DVec2> {
        vec![
            DVec2::new(x0, y0),
            DVec2::new(x0 + s, y0),
            DVec2::new(x0 + s, y0 + s),
            DVec2::new(x0, y0 + s),
        ]
    }

    fn total_area(f: &[Vec<DVec2>]) -> f64 {
        f.iter().map(|p| signed_area(p)).sum()
    }

    #[test]
    fn the_hull_of_a_square_with_inner_edge_and_repeated_points_is_its_corners() {
        let mut pts = vec![
            DVec2::new(0.5, 0.5),
            DVec2::new(1.0, 0.0),
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(0.5, 0.0), // on the lower edge: not a corner
            DVec2::new(0.0, 1.0),
            DVec2::new(1.0, 0.0),
        ];
        let mut tmp = Vec::new();
        convex_hull(&mut pts, &mut tmp);
        assert_eq!(pts, square(0.0, 0.0, 1.0));
        let mut line = vec![DVec2::ZERO, DVec2::new(1.0, 1.0), DVec2::new(2.0, 2.0)];
        convex_hull(&mut line, &mut tmp);
        assert!(line.len() < 3, "{line:?}");
    }

    #[test]
    fn subtracting_an_inner_square_leaves_the_ring() {
        let mut frags = vec![square(0.0, 0.0, 4.0)];
        let mut s = Scratch::default();
        subtract_convex(&mut frags, &square(1.0, 1.0, 2.0), 0.0, &mut s);
        assert!((total_area(&frags) - 12.0).abs() < 1e-12);
        assert!(frags.iter().all(|f| signed_area(f) > 0.0));
        // Removing the same square again changes nothing; removing everything leaves nothing.
        subtract_convex(&mut frags, &square(1.0, 1.0, 2.0), 0.0, &mut s);
        assert!((total_area(&frags) - 12.0).abs() < 1e-12);
        subtract_convex(&mut frags, &square(-1.0, -1.0, 6.0), 0.0, &mut s);
        assert!(frags.is_empty());
    }

    #[test]
    fn subtracting_a_disjoint_or_edge_touching_square_changes_nothing() {
        let mut frags = vec![square(0.0, 0.0, 1.0)];
        let mut s = Scratch::default();
        subtract_convex(&mut frags, &square(1.0, 0.0, 1.0), 0.0, &mut s);
        assert!((total_area(&frags) - 1.0).abs() < 1e-15);
        subtract_convex(&mut frags, &square(5.0, 5.0, 1.0), 0.0, &mut s);
        assert_eq!(frags.len(), 1);
    }

    /// Regression (15cubes, floor point (1.4766, 0, 2.0822)): a fragment vertex within rounding
    /// of a hole's edge line made the intersection 0/0 = NaN, and the whole fragment was lost.
    #[test]
    fn nearly_collinear_vertices_do_not_poison_the_split() {
        let v = DVec2::new;
        let frag = vec![
            v(1.25, -2.0),
            v(1.25, -1.8826350509831151),
            v(-0.6592683519041376, 0.04211749949936672),
            v(-0.6592683519041376, 0.04211749949936677),
            v(-1.25, -0.865326913582344),
            v(-1.25, -2.0),
        ];
        let hole = vec![
            v(1.2500000000000009, -1.8826350509831162),
            v(1.2499999999999998, 2.0000000000000004),
            v(0.6152815154216117, 2.0),
            v(-0.6592683519041376, 0.0421174994993668),
        ];
        let before = signed_area(&frag);
        let mut frags = vec![frag];
        subtract_convex(&mut frags, &hole, 1e-14, &mut Scratch::default());
        let after = total_area(&frags);
        assert!(frags.iter().flatten().all(|p| p.is_finite()));
        assert!((after - before).abs() < 1e-9, "{before} -> {after}");
    }

    #[test]
    fn clip_halfplane_keeps_the_positive_side() {
        let mut out = Vec::new();
        clip_halfplane(&square(0.0, 0.0, 2.0), DVec2::new(1.0, 0.0), -0.5, &mut out);
        assert!((signed_area(&out) - 3.0).abs() < 1e-15);
    }

    #[test]
    fn subtracting_in_a_grid_leaves_what_subtracting_from_the_whole_does() {
        // A fan of 60 thin triangles (a tessellated occluder's shadows) and a few boxes over
        // a base that is not a box: same area, same form of result, for grids of 1 to 7.
        let base = vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(4.0, 0.5),
            DVec2::new(3.5, 3.0),
            DVec2::new(0.5, 3.5),
        ];
        let mut holes = Polygons::default();
        for k in 0..60 {
            let a = std::f64::consts::TAU * k as f64 / 60.0;
            let b = std::f64::consts::TAU * (k + 1) as f64 / 60.0;
            let c = DVec2::new(2.0, 1.8);
            holes.push(&[
                c,
                c + 1.3 * DVec2::new(a.cos(), a.sin()),
                c + 1.3 * DVec2::new(b.cos(), b.sin()),
            ]);
        }
        holes.push(&square(-0.5, -0.5, 1.0));
        holes.push(&square(3.0, 2.5, 0.7));
        let mut whole = vec![base.clone()];
        let mut s = Scratch::default();
        for i in 0..holes.len() {
            subtract_convex(&mut whole, holes.get(i), 0.0, &mut s);
        }
        let expected = total_area(&whole);
        let mut grid = GridScratch::default();
        let mut out = Vec::new();
        for g in 1..=7 {
            subtract_in_grid(&base, &holes, g, 0.0, &mut grid, &mut s, &mut out);
            let a = total_area(&out);
            assert!((a - expected).abs() < 1e-12, "grid {g}: {a} vs {expected}");
            assert!(out.iter().all(|f| f.len() >= 3 && signed_area(f) > 0.0));
        }
    }
}
