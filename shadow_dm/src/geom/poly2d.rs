//! Convex polygons in 2-D: area, half-plane clipping, and subtraction of one convex polygon
//! from a set of convex fragments (the visible part of a light).

use glam::DVec2;

use super::predicates::{Sign, orient2d};

/// Signed area (positive for counter-clockwise loops).
pub fn signed_area(poly: &[DVec2]) -> f64 {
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
pub fn clip_halfplane(poly: &[DVec2], a: DVec2, c: f64, out: &mut Vec<DVec2>) {
    super::polygon::clip_convex_by(poly, |p| a.dot(p) + c, out);
}

/// Splits a convex polygon by the directed line `p -> q` into its left part and its right part.
/// Vertices exactly on the line (exact predicate) go to both parts.
pub fn split_by_line(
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
pub fn dedup_close(poly: &mut Vec<DVec2>, tiny: f64) {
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
pub fn convex_hull(pts: &mut Vec<DVec2>, tmp: &mut Vec<DVec2>) {
    pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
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
pub fn bounds(poly: &[DVec2]) -> (DVec2, DVec2) {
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
pub struct Scratch {
    left: Vec<DVec2>,
    right: Vec<DVec2>,
    next: Vec<Vec<DVec2>>,
    spare: Vec<Vec<DVec2>>,
}

/// Removes the convex, counter-clockwise polygon `hole` from every fragment in `fragments`
/// (each convex, counter-clockwise); the remaining region is returned as convex fragments.
/// Fragments with area below `min_area` are dropped.
pub fn subtract_convex(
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
                piece.clear();
                piece.extend_from_slice(&scratch.right);
                scratch.next.push(piece);
            }
            inside.clear();
            inside.extend_from_slice(&scratch.left);
            if inside.is_empty() {
                break;
            }
        }
        scratch.spare.push(inside);
    }
    std::mem::swap(fragments, &mut scratch.next);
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
}
