//! The one place where sign decisions are made.
//!
//! Every geometric decision in `shadow_dm` ("which side of this line or plane is that point on?")
//! goes through this module and comes back as a three-valued [`Sign`]. Orientation tests of input
//! points are exact (Shewchuk's adaptive predicates, from the `robust` crate). Tests on derived
//! quantities (a plane fitted to a face, a clipped vertex) take an explicit tolerance that comes
//! from [`crate::Tolerances`]; nothing else in the crate compares a raw determinant with zero.

use glam::DVec2;

/// The sign of a determinant or of a signed distance.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Sign {
    /// Strictly negative (below / right of / behind).
    Negative,
    /// Zero (on the line or plane).
    Zero,
    /// Strictly positive (above / left of / in front).
    Positive,
}

impl Sign {
    /// The sign of a plain number, compared with exact zero.
    #[inline]
    pub(crate) fn of(value: f64) -> Sign {
        if value > 0.0 {
            Sign::Positive
        } else if value < 0.0 {
            Sign::Negative
        } else {
            Sign::Zero
        }
    }

    /// The sign of `value`, treating `|value| <= tolerance` as zero.
    #[inline]
    pub(crate) fn with_tolerance(value: f64, tolerance: f64) -> Sign {
        if value > tolerance {
            Sign::Positive
        } else if value < -tolerance {
            Sign::Negative
        } else {
            Sign::Zero
        }
    }
}

/// Exact orientation of `c` relative to the directed line `a -> b`:
/// `Positive` when `a, b, c` turn counter-clockwise (c is left of the line).
#[inline]
pub(crate) fn orient2d(a: DVec2, b: DVec2, c: DVec2) -> Sign {
    Sign::of(robust::orient2d(
        robust::Coord { x: a.x, y: a.y },
        robust::Coord { x: b.x, y: b.y },
        robust::Coord { x: c.x, y: c.y },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orient2d_is_exact_on_nearly_collinear_points() {
        let a = DVec2::new(0.5, 0.5);
        let b = DVec2::new(12.0, 12.0);
        let c = DVec2::new(24.0, 24.0);
        assert_eq!(orient2d(a, b, c), Sign::Zero);
        let c_up = DVec2::new(24.0, 24.0 + f64::EPSILON * 24.0);
        assert_eq!(orient2d(a, b, c_up), Sign::Positive);
        assert_eq!(orient2d(b, a, c_up), Sign::Negative);
    }

    #[test]
    fn tolerance_sign() {
        assert_eq!(Sign::with_tolerance(1e-9, 1e-8), Sign::Zero);
        assert_eq!(Sign::with_tolerance(-1e-7, 1e-8), Sign::Negative);
        assert_eq!(Sign::of(0.0), Sign::Zero);
        assert_eq!(Sign::of(-0.0), Sign::Zero);
    }
}
