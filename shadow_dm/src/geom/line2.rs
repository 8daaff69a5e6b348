//! Oriented lines (half-planes) in a receiver's 2-D frame.

use glam::DVec2;

use super::predicates::Sign;

/// The half-plane `n . p + c >= 0` (the "front" side), with `|n| = 1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Line2 {
    /// Unit normal, pointing to the front side.
    pub n: DVec2,
    /// Offset.
    pub c: f64,
}

impl Line2 {
    /// From unnormalised coefficients `a . p + c >= 0`; `None` if `a` is (almost) zero.
    pub(crate) fn from_coefficients(a: DVec2, c: f64) -> Option<Line2> {
        let len = a.length();
        (len > 0.0 && len.is_finite() && c.is_finite()).then(|| Line2 {
            n: a / len,
            c: c / len,
        })
    }

    /// The line through `p` and `q` with the front on the left of `p -> q`.
    pub(crate) fn through(p: DVec2, q: DVec2) -> Option<Line2> {
        let d = q - p;
        let a = DVec2::new(-d.y, d.x);
        Line2::from_coefficients(a, -a.dot(p))
    }

    /// Signed distance of `p`.
    #[inline]
    pub(crate) fn distance(&self, p: DVec2) -> f64 {
        self.n.dot(p) + self.c
    }

    /// The side of `p`, points within `eps` counting as on the line.
    #[inline]
    pub(crate) fn side(&self, p: DVec2, eps: f64) -> Sign {
        Sign::with_tolerance(self.distance(p), eps)
    }

    /// The same line facing the other way.
    #[cfg(any(test, feature = "strict-checks"))]
    pub(crate) fn flipped(&self) -> Line2 {
        Line2 {
            n: -self.n,
            c: -self.c,
        }
    }

    /// Where the segment `a -> b` crosses the line (`a` and `b` on strictly opposite sides).
    pub(crate) fn crossing(&self, a: DVec2, b: DVec2) -> DVec2 {
        let (da, db) = (self.distance(a), self.distance(b));
        let t = da / (da - db);
        let t = if t.is_finite() {
            t.clamp(0.0, 1.0)
        } else {
            0.5
        };
        a + (b - a) * t
    }
}
