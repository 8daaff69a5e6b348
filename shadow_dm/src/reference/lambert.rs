//! Lambert's formula: the irradiance at a point from a uniformly emitting polygon.

use glam::DVec3;

/// `(1 / 2pi) * sum_i gamma_i (u_i . (-n))`, the form-factor integral
/// `(1/pi) * integral cos(theta_x) cos(theta_s) / r^2 dA` of a planar polygon seen from `x` with
/// receiver normal `n`, for a polygon that is counter-clockwise about its own normal, with `x`
/// in front of it and the polygon wholly above `x`'s horizon. Multiply by `pi * L` for the
/// irradiance.
pub(crate) fn polygon_form_factor(
    x: DVec3,
    n: DVec3,
    vertices: impl IntoIterator<Item = DVec3>,
) -> f64 {
    form_factor_by(x, n, vertices, f64::atan2)
}

/// [`polygon_form_factor`] with each edge's angle from [`angle`] instead of the C library's
/// `atan2`: the same sum within a few units in the last place, with a third of the angles'
/// instructions (they were 60 % of the form factors').
pub(crate) fn polygon_form_factor_kernel(
    x: DVec3,
    n: DVec3,
    vertices: impl IntoIterator<Item = DVec3>,
) -> f64 {
    form_factor_by(x, n, vertices, angle)
}

/// The form factor with each edge's angle `atan2(|a x b|, a . b)` from `atan2`.
#[inline(always)]
fn form_factor_by(
    x: DVec3,
    n: DVec3,
    vertices: impl IntoIterator<Item = DVec3>,
    atan2: impl Fn(f64, f64) -> f64,
) -> f64 {
    let mut iter = vertices.into_iter();
    let Some(first) = iter.next() else {
        return 0.0;
    };
    let r0 = first - x;
    let mut prev = r0;
    let mut sum = 0.0;
    let mut edge = |a: DVec3, b: DVec3| {
        let c = a.cross(b);
        let len = c.length();
        if len > 0.0 {
            let gamma = atan2(len, a.dot(b));
            sum -= gamma * n.dot(c) / len;
        }
    };
    for v in iter {
        let r = v - x;
        edge(prev, r);
        prev = r;
    }
    edge(prev, r0);
    sum / (2.0 * std::f64::consts::PI)
}

/// `atan2(y, x)` for `y >= 0`: the angle in `[0, pi]` between `(x, y)` and the x axis.
///
/// Cephes' `atan` (S. L. Moshier): the ratio `t = min / max` of `y` and `|x|`, in `[0, 1]`,
/// is reduced to `[-0.21, 0.66]` by `atan t = pi/4 + atan((t - 1)/(t + 1))` above 0.66, where
/// `t + t^3 P(t^2) / Q(t^2)` (degrees 4 and 5) has a relative error below 2e-16 (Cephes'
/// bound, peak 1.8e-16 in IEEE double); `pi/2 - r` and `pi - r` add one rounding each. The
/// unit test holds it within 4e-16 of the brightest of `|atan2|` and the true value over a
/// sweep and its edge cases. No branch on the data but the three ranges; no table.
#[inline(always)]
pub(crate) fn angle(y: f64, x: f64) -> f64 {
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
    const MOREBITS: f64 = 6.123_233_995_736_766e-17; // pi/2 - FRAC_PI_2
    let ax = x.abs();
    let swap = y > ax;
    let (num, den) = if swap { (ax, y) } else { (y, ax) };
    if den == 0.0 {
        return 0.0; // (0, 0): no edge
    }
    let t = num / den;
    let (base, u, extra) = if t > 0.66 {
        (FRAC_PI_4, (t - 1.0) / (t + 1.0), 0.5 * MOREBITS)
    } else {
        (0.0, t, 0.0)
    };
    let z = u * u;
    let p = (((-8.750_608_600_031_904e-1 * z - 1.615_753_718_733_365e1) * z
        - 7.500_855_792_314_705e1)
        * z
        - 1.228_866_684_490_136_2e2)
        * z
        - 6.485_021_904_942_025e1;
    let q = ((((z + 2.485_846_490_142_306_4e1) * z + 1.650_270_098_316_988_4e2) * z
        + 4.328_810_604_912_903e2)
        * z
        + 4.853_903_996_359_137e2)
        * z
        + 1.945_506_571_482_614e2;
    let mut r = base + (u + u * z * p / q + extra);
    if swap {
        r = (FRAC_PI_2 - r) + MOREBITS;
    }
    if x < 0.0 {
        r = (PI - r) + 2.0 * MOREBITS;
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The kernel's angle against the C library's over a sweep of directions (every octant,
    /// the range boundaries, tiny and huge magnitudes, the axes).
    #[test]
    fn the_kernel_angle_is_atan2_to_rounding() {
        let mut worst: f64 = 0.0;
        let mut check = |y: f64, x: f64| {
            let (a, b) = (angle(y, x), y.atan2(x));
            let err = (a - b).abs() / b.abs().max(f64::MIN_POSITIVE);
            assert!(err <= 4e-16, "angle({y}, {x}) = {a}, atan2 {b}");
            worst = worst.max(err);
        };
        for i in 0..200_000 {
            let phi = std::f64::consts::PI * i as f64 / 199_999.0;
            for r in [1e-200, 1e-8, 1.0, 3.7e5, 1e200] {
                check((r * phi.sin()).abs(), r * phi.cos());
            }
        }
        for t in [
            0.66,
            0.660_000_000_000_001,
            0.659_999_999_999_999,
            1.0,
            1e-300,
            0.414,
        ] {
            for (y, x) in [(t, 1.0), (1.0, t), (t, -1.0), (1.0, -t)] {
                check(y, x);
            }
        }
        for (y, x) in [(0.0, 1.0), (0.0, -1.0), (1.0, 0.0), (1.0, -0.0), (0.0, 0.0)] {
            assert_eq!(
                angle(y, x),
                if (y, x) == (0.0, 0.0) {
                    0.0
                } else {
                    y.atan2(x)
                },
                "({y}, {x})"
            );
        }
        assert!(worst > 0.0, "the sweep compared something");
    }

    /// The kernel's form factor equals the general one to rounding on random polygons seen
    /// from random points and normals: within 1e-15 of the whole hemisphere's (1), as each
    /// edge's term is within a few units in the last place and the terms cancel.
    #[test]
    fn the_kernel_form_factor_is_the_general_one_to_rounding() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
        for _ in 0..2_000 {
            let h = rng.random_range(0.01..5.0);
            let k = rng.random_range(3..8);
            let c = DVec3::new(rng.random_range(-3.0..3.0), h, rng.random_range(-3.0..3.0));
            // A convex polygon in the plane y = h, clockwise seen from above (facing down).
            let mut ang: Vec<f64> = (0..k)
                .map(|_| rng.random_range(0.0..std::f64::consts::TAU))
                .collect();
            ang.sort_by(f64::total_cmp);
            let r = rng.random_range(0.01..2.0);
            let poly: Vec<DVec3> = ang
                .iter()
                .rev()
                .map(|a| c + DVec3::new(r * a.cos(), 0.0, r * a.sin()))
                .collect();
            let n = DVec3::new(
                rng.random_range(-0.3..0.3),
                1.0,
                rng.random_range(-0.3..0.3),
            )
            .normalize();
            let (a, b) = (
                polygon_form_factor_kernel(DVec3::ZERO, n, poly.iter().copied()),
                polygon_form_factor(DVec3::ZERO, n, poly.iter().copied()),
            );
            assert!((a - b).abs() <= 1e-15, "{a} vs {b}");
        }
    }

    /// Form factor from a point to a parallel rectangle `a x b` at height `h` above one corner
    /// (the classic closed form).
    fn corner_form_factor(a: f64, b: f64, h: f64) -> f64 {
        let x = a / h;
        let y = b / h;
        let sx = (1.0 + x * x).sqrt();
        let sy = (1.0 + y * y).sqrt();
        (x / sx * (y / sx).atan() + y / sy * (x / sy).atan()) / (2.0 * std::f64::consts::PI)
    }

    #[test]
    fn matches_the_closed_form_for_a_parallel_rectangle() {
        let (a, b, h) = (1.3, 0.7, 0.9);
        // Rectangle in the plane z = h, facing down (counter-clockwise about -z).
        let rect = [
            DVec3::new(0.0, 0.0, h),
            DVec3::new(0.0, b, h),
            DVec3::new(a, b, h),
            DVec3::new(a, 0.0, h),
        ];
        let f = polygon_form_factor(DVec3::ZERO, DVec3::Z, rect);
        let exact = corner_form_factor(a, b, h);
        assert!((f - exact).abs() < 1e-14 * exact, "{f} vs {exact}");
    }

    #[test]
    fn a_huge_light_gives_the_whole_hemisphere() {
        let s = 1e7;
        let rect = [
            DVec3::new(-s, -s, 1.0),
            DVec3::new(-s, s, 1.0),
            DVec3::new(s, s, 1.0),
            DVec3::new(s, -s, 1.0),
        ];
        let f = polygon_form_factor(DVec3::ZERO, DVec3::Z, rect);
        assert!((f - 1.0).abs() < 1e-6, "{f}");
    }
}
