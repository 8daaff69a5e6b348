//! Whether a planar polygon is convex, to a tolerance.

use glam::DVec3;

use super::polygon::AxisProjection;
use super::predicates::{Sign, orient2d};

/// The first vertex that keeps `vertices` from being a convex polygon, counter-clockwise about
/// `normal` and winding once (`None`: it is one). A vertex is reflex only if it lies more than
/// `tolerance` to the right of the line through its neighbours.
pub(crate) fn reflex_vertex(vertices: &[DVec3], normal: DVec3, tolerance: f64) -> Option<usize> {
    let proj = AxisProjection::new(normal);
    // Scale from projected to true distances: the projection shrinks by |n[axis]|.
    let shrink = normal.abs().max_element();
    let n = vertices.len();
    let mut turning = 0.0;
    for i in 0..n {
        let a = proj.project(vertices[(i + n - 1) % n]);
        let b = proj.project(vertices[i]);
        let c = proj.project(vertices[(i + 1) % n]);
        let ab = b - a;
        let bc = c - b;
        let ac = c - a;
        let cross = ab.perp_dot(bc);
        // Distance of b from the line a-c (in the projection), compared with the tolerance.
        let off = if ac.length() > 0.0 {
            cross / ac.length()
        } else {
            0.0
        };
        match Sign::with_tolerance(off, tolerance * shrink) {
            Sign::Negative => return Some(i),
            // Within the tolerance of the line through its neighbours and turning back: a
            // spike, unless it truly turns left (the sharp tip of a thin sliver is convex).
            Sign::Zero if ab.dot(bc) < 0.0 && orient2d(a, b, c) != Sign::Positive => {
                return Some(i);
            }
            _ => {}
        }
        if ab.length_squared() > 0.0 && bc.length_squared() > 0.0 {
            turning += cross.atan2(ab.dot(bc));
        }
    }
    ((turning - std::f64::consts::TAU).abs() > super::tolerances::CONVEX_TURNING).then_some(0)
}
