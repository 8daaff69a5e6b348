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
            let gamma = len.atan2(a.dot(b));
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

#[cfg(test)]
mod tests {
    use super::*;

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
