//! Point and ray tests against a convex planar polygon (its corners counter-clockwise about
//! its plane's normal): exact orientation tests on the projection along the normal's dominant
//! axis.

use glam::DVec3;

use super::polygon::{AxisProjection, Plane};
use super::predicates::{Sign, orient2d};

/// Is `p` inside the convex polygon `vertices` (counter-clockwise about `normal`), boundary
/// included? `p` is projected along the normal's dominant axis.
pub(crate) fn point_in_convex(p: DVec3, vertices: &[DVec3], normal: DVec3) -> bool {
    let proj = AxisProjection::new(normal);
    let q = proj.project(p);
    let n = vertices.len();
    let mut saw_positive = false;
    for i in 0..n {
        let a = proj.project(vertices[i]);
        let b = proj.project(vertices[(i + 1) % n]);
        match orient2d(a, b, q) {
            Sign::Negative => return false,
            Sign::Positive => saw_positive = true,
            Sign::Zero => {}
        }
    }
    saw_positive
}

/// Is `p` within `eps` of the convex polygon `vertices` in `plane` (of its plane, and of the
/// polygon)?
pub(crate) fn point_near_polygon(p: DVec3, vertices: &[DVec3], plane: &Plane, eps: f64) -> bool {
    if plane.distance(p).abs() > eps {
        return false;
    }
    let n = vertices.len();
    (0..n).all(|i| {
        let a = vertices[i];
        let b = vertices[(i + 1) % n];
        // Inward distance of p from edge a-b, in the polygon's plane.
        let inward = plane.normal.cross(b - a).normalize_or_zero();
        inward.dot(p - a) >= -eps
    })
}

/// The ray parameter `t` where `origin + t dir` crosses the convex polygon `vertices` in
/// `plane`, if it does (`t` of any sign).
pub(crate) fn ray_polygon_t(
    origin: DVec3,
    dir: DVec3,
    vertices: &[DVec3],
    plane: &Plane,
) -> Option<f64> {
    let denom = plane.normal.dot(dir);
    if denom == 0.0 {
        return None;
    }
    let t = -plane.distance(origin) / denom;
    let p = origin + dir * t;
    point_in_convex(p, vertices, plane.normal).then_some(t)
}

/// Does the open segment `x -> y` cross the convex polygon `vertices` in `plane`, away from
/// its ends by more than `eps_t` of its length?
pub(crate) fn segment_crosses_polygon(
    x: DVec3,
    y: DVec3,
    vertices: &[DVec3],
    plane: &Plane,
    eps_t: f64,
) -> bool {
    let dx = plane.distance(x);
    let dy = plane.distance(y);
    // Both ends strictly on one side, or the segment in the plane: no crossing.
    if (dx > 0.0 && dy > 0.0) || (dx < 0.0 && dy < 0.0) || dx == dy {
        return false;
    }
    let t = dx / (dx - dy);
    if !(t > eps_t && t < 1.0 - eps_t) {
        return false;
    }
    point_in_convex(x + (y - x) * t, vertices, plane.normal)
}
