//! The convex hull of the light and a receiver: the narrow phase's first, cheap test.
//!
//! For two convex sets the union of the segments joining them is the convex hull of their
//! union, so the segments from the receiver's points to the light's fill `conv(L + R)`
//! exactly: a face wholly outside it hides nothing of the light from any point of the
//! receiver. The tiling cube pairs faces whose penumbra volumes share a cell of its sides
//! (about ten times as many pairs as interact on `cubes_1k` and on a teapot); this test,
//! a few dot products per pair against the hull's supporting planes, rejects most of the rest
//! before any shadow volume is built. It is conservative: a face is kept unless all its
//! corners lie beyond one plane by more than the tolerance.

use glam::DVec3;
use smallvec::SmallVec;

use crate::geom::polygon::Plane;

/// The supporting planes of `conv(light + receiver)`, normals pointing out.
#[derive(Clone, Debug, Default)]
pub(crate) struct LightHull {
    planes: SmallVec<[Plane; 16]>,
    eps: f64,
}

impl LightHull {
    /// The hull of the light's and the receiver's corners; points within `eps` of a plane lie
    /// on it. A degenerate pair (everything on one plane) gives no planes: nothing is rejected.
    pub(crate) fn new(light: &[DVec3], receiver: &[DVec3], eps: f64) -> LightHull {
        let mut hull = LightHull {
            planes: SmallVec::new(),
            eps,
        };
        let all = || light.iter().chain(receiver).copied();
        // A facet of the hull of two convex polygons is the plane of one of them, or holds an
        // edge of one and a corner of the other.
        let mut try_plane = |a: DVec3, b: DVec3, c: DVec3| {
            let n = (b - a).cross(c - a);
            let len = n.length();
            if len <= 0.0 || !len.is_finite() {
                return;
            }
            let plane = Plane::from_point_normal(a, n / len);
            let (mut below, mut above) = (false, false);
            for p in all() {
                let d = plane.distance(p);
                below |= d < -eps;
                above |= d > eps;
            }
            let out = match (below, above) {
                (true, false) => plane,
                (false, true) => Plane {
                    normal: -plane.normal,
                    offset: -plane.offset,
                },
                _ => return,
            };
            if !hull.planes.iter().any(|q| {
                q.normal.dot(out.normal) > 1.0 - crate::geom::tolerances::SAME_PLANE_NORMAL
                    && (q.offset - out.offset).abs() <= eps
            }) {
                hull.planes.push(out);
            }
        };
        for (edges, corners) in [(light, receiver), (receiver, light)] {
            let m = edges.len();
            if m >= 3 {
                try_plane(edges[0], edges[1], edges[2]);
            }
            for i in 0..m {
                for &c in corners {
                    try_plane(edges[i], edges[(i + 1) % m], c);
                }
            }
        }
        hull
    }

    /// False when `face` lies wholly beyond one of the hull's planes: it then hides nothing of
    /// the light from any point of the receiver.
    pub(crate) fn may_meet(&self, face: &[DVec3]) -> bool {
        !self
            .planes
            .iter()
            .any(|p| face.iter().all(|v| p.distance(*v) > self.eps))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(y: f64, s: f64, down: bool) -> Vec<DVec3> {
        let mut v = vec![
            DVec3::new(-s, y, -s),
            DVec3::new(s, y, -s),
            DVec3::new(s, y, s),
            DVec3::new(-s, y, s),
        ];
        if down {
            v.reverse();
        }
        v
    }

    #[test]
    fn faces_between_the_light_and_the_receiver_meet_it_and_faces_beside_do_not() {
        // A light 0.5 wide at height 2 over a floor 2 wide: the hull is a frustum.
        let hull = LightHull::new(&square(2.0, 0.25, true), &square(0.0, 1.0, false), 1e-9);
        assert!(hull.planes.len() >= 6, "{}", hull.planes.len());
        let tri = |c: DVec3| {
            vec![
                c,
                c + DVec3::new(0.1, 0.0, 0.0),
                c + DVec3::new(0.0, 0.0, 0.1),
            ]
        };
        assert!(hull.may_meet(&tri(DVec3::new(0.0, 1.0, 0.0))));
        // Just inside the slanted side at mid-height (half-width 0.625 there), just outside.
        assert!(hull.may_meet(&tri(DVec3::new(0.6, 1.0, -0.05))));
        assert!(!hull.may_meet(&tri(DVec3::new(0.66, 1.0, -0.05))));
        // Above the light, below the floor, far beside.
        assert!(!hull.may_meet(&tri(DVec3::new(0.0, 2.5, 0.0))));
        assert!(!hull.may_meet(&tri(DVec3::new(0.0, -0.5, 0.0))));
        assert!(!hull.may_meet(&tri(DVec3::new(5.0, 0.5, 0.0))));
        // A face touching the receiver (a box standing on it) is kept.
        assert!(hull.may_meet(&tri(DVec3::new(0.95, 0.0, 0.95))));
        // A big face crossing the hull with every corner outside some plane, but not one
        // plane, is kept.
        let big = vec![
            DVec3::new(-3.0, 1.0, -3.0),
            DVec3::new(3.0, 1.0, -3.0),
            DVec3::new(0.0, 1.0, 3.0),
        ];
        assert!(hull.may_meet(&big));
    }

    #[test]
    fn a_receiver_in_the_lights_plane_rejects_nothing() {
        let hull = LightHull::new(&square(2.0, 0.25, true), &square(2.0, 1.0, false), 1e-9);
        assert!(hull.may_meet(&square(7.0, 0.1, false)));
    }
}
