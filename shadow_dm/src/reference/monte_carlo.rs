//! An independent check of the exact reference: Monte Carlo shadow rays, stratified over the
//! light, traced through the obvhs face BVH with an `f64` segment/face test.

use glam::{DVec2, DVec3};
use rand::Rng;

use super::face_bvh::FaceBvh;
use crate::geom::polygon::AxisProjection;
use crate::geom::predicates::{Sign, orient2d};
use crate::model::{Face, FaceId};
use crate::scene::Scene;

/// A Monte Carlo estimate with its standard error.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct McEstimate {
    /// Estimated irradiance.
    pub mean: f64,
    /// Standard error of the mean: the i.i.d. formula (which over-estimates the error of a
    /// stratified estimator), combined with the estimator's resolution, the unoccluded value of
    /// one stratum (`max f / N`), below which a partly blocked stratum can go unseen (all rays
    /// blocked, or all free, with a sample variance of zero).
    pub std_error: f64,
    /// Number of shadow rays.
    pub samples: usize,
}

/// Maps a point of the unit square to the light polygon, area-uniformly (fan triangles chosen
/// by the first coordinate, so that strata of the square stay compact on the light).
pub fn light_point(vertices: &[DVec3], cdf: &[f64], u: DVec2) -> DVec3 {
    let total = *cdf.last().expect("light has triangles");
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
pub fn fan_cdf(vertices: &[DVec3]) -> Vec<f64> {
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

/// The ray parameter `t` where `origin + t dir` crosses face `f`, if it does.
pub fn ray_face_t(origin: DVec3, dir: DVec3, f: &Face) -> Option<f64> {
    let denom = f.plane.normal.dot(dir);
    if denom == 0.0 {
        return None;
    }
    let t = -f.plane.distance(origin) / denom;
    let p = origin + dir * t;
    point_in_face(p, f).then_some(t)
}

/// Is `p` (on the face's plane) inside face `f`, boundary included? Exact orientation tests
/// on the projection along the normal's dominant axis.
pub fn point_in_face(p: DVec3, f: &Face) -> bool {
    point_in_convex(p, &f.vertices, f.plane.normal)
}

/// Is `p` within `eps` of face `f` (of its plane, and of its polygon)?
pub fn point_near_face(p: DVec3, f: &Face, eps: f64) -> bool {
    if f.plane.distance(p).abs() > eps {
        return false;
    }
    let n = f.vertices.len();
    (0..n).all(|i| {
        let a = f.vertices[i];
        let b = f.vertices[(i + 1) % n];
        let e = b - a;
        // Inward distance of p from edge a-b, in the face's plane.
        let inward = f.plane.normal.cross(e).normalize_or_zero();
        inward.dot(p - a) >= -eps
    })
}

/// Is `p` inside the convex polygon `vertices` (counter-clockwise about `normal`), boundary
/// included? `p` is projected along the normal's dominant axis.
pub fn point_in_convex(p: DVec3, vertices: &[DVec3], normal: DVec3) -> bool {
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

/// Does the open segment `x -> y` cross face `f`? (`f64`, exact orientation tests on the
/// projected hit point.)
pub fn segment_hits_face(x: DVec3, y: DVec3, f: &Face, eps_t: f64) -> bool {
    let dx = f.plane.distance(x);
    let dy = f.plane.distance(y);
    // Both ends strictly on one side, or the segment in the plane: no crossing.
    if (dx > 0.0 && dy > 0.0) || (dx < 0.0 && dy < 0.0) || dx == dy {
        return false;
    }
    let t = dx / (dx - dy);
    if !(t > eps_t && t < 1.0 - eps_t) {
        return false;
    }
    point_in_face(x + (y - x) * t, f)
}

/// Monte Carlo irradiance at `x` (normal `n`, lying on face `skip` if given) with
/// `strata * strata` stratified shadow rays to each light, summed over the lights.
pub fn irradiance_mc(
    scene: &Scene,
    bvh: &FaceBvh,
    x: DVec3,
    n: DVec3,
    skip: Option<FaceId>,
    strata: usize,
    rng: &mut impl Rng,
) -> McEstimate {
    let mut total = McEstimate {
        mean: 0.0,
        std_error: 0.0,
        samples: 0,
    };
    for light in scene.lights() {
        let e = light_mc(scene, light, bvh, (x, n, skip), strata, rng);
        total.mean += e.mean;
        total.std_error = total.std_error.hypot(e.std_error);
        total.samples += e.samples;
    }
    total
}

/// One light's part of [`irradiance_mc`].
fn light_mc(
    scene: &Scene,
    light: &crate::model::AreaLight,
    bvh: &FaceBvh,
    (x, n, skip): (DVec3, DVec3, Option<FaceId>),
    strata: usize,
    rng: &mut impl Rng,
) -> McEstimate {
    let cdf = fan_cdf(&light.vertices);
    let eps_t = crate::geom::tolerances::MC_SEGMENT_T_EPS;
    let total = strata * strata;
    let mut sum = 0.0;
    let mut sum_sq = 0.0;
    let mut f_max: f64 = 0.0;
    for i in 0..strata {
        for j in 0..strata {
            let u = DVec2::new(
                (i as f64 + rng.random::<f64>()) / strata as f64,
                (j as f64 + rng.random::<f64>()) / strata as f64,
            );
            let y = light_point(&light.vertices, &cdf, u);
            let d = y - x;
            let r2 = d.length_squared();
            let cos_x = n.dot(d);
            let cos_y = -light.plane.normal.dot(d);
            let mut value = 0.0;
            if cos_x > 0.0 && cos_y > 0.0 && r2 > 0.0 {
                let unoccluded = light.radiance * light.area * cos_x * cos_y / (r2 * r2);
                f_max = f_max.max(unoccluded);
                let blocked = bvh.any_on_segment(x, y, |f| {
                    Some(f) != skip && segment_hits_face(x, y, scene.face(f), eps_t)
                });
                if !blocked {
                    value = unoccluded;
                }
            }
            sum += value;
            sum_sq += value * value;
        }
    }
    let mean = sum / total as f64;
    let var = (sum_sq / total as f64 - mean * mean).max(0.0) * total as f64
        / (total as f64 - 1.0).max(1.0);
    let resolution = f_max / total as f64;
    McEstimate {
        mean,
        std_error: (var / total as f64 + resolution * resolution).sqrt(),
        samples: total,
    }
}
