//! Area-uniform points of a convex polygon: its fan triangles weighted by area.

use glam::{DVec2, DVec3};
use rand::Rng;

/// Maps a point of the unit square to the convex polygon `vertices`, area-uniformly (fan triangles chosen
/// by the first coordinate, so that strata of the square stay compact on the polygon).
pub(crate) fn point_of_square(vertices: &[DVec3], cdf: &[f64], u: DVec2) -> DVec3 {
    let total = *cdf.last().expect("a polygon has triangles");
    let target = u.x * total;
    let k = cdf.partition_point(|&c| c < target).min(cdf.len() - 1);
    let lo = if k == 0 { 0.0 } else { cdf[k - 1] };
    let span = (cdf[k] - lo).max(f64::MIN_POSITIVE);
    let s = ((target - lo) / span).clamp(0.0, 1.0);
    let t = u.y;
    // Uniform point of triangle (v0, v_{k+1}, v_{k+2}).
    let (a, b, c) = (vertices[0], vertices[k + 1], vertices[k + 2]);
    let su = s.sqrt();
    a * (1.0 - su) + b * (su * (1.0 - t)) + c * (su * t)
}

/// Cumulative fan-triangle areas of a convex polygon.
pub(crate) fn fan_cdf(vertices: &[DVec3]) -> Vec<f64> {
    let mut acc = 0.0;
    (1..vertices.len() - 1)
        .map(|i| {
            acc += 0.5
                * (vertices[i] - vertices[0])
                    .cross(vertices[i + 1] - vertices[0])
                    .length();
            acc
        })
        .collect()
}

/// A uniformly distributed point of a convex polygon (fan triangles weighted by area).
pub(crate) fn point_in_polygon(vertices: &[DVec3], rng: &mut impl Rng) -> DVec3 {
    let cdf = fan_cdf(vertices);
    let u = DVec2::new(rng.random::<f64>(), rng.random::<f64>());
    point_of_square(vertices, &cdf, u)
}
