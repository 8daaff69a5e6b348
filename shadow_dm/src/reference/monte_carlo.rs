//! An independent check of the exact reference: Monte Carlo shadow rays, stratified over the
//! light, traced through the obvhs face BVH with an `f64` segment/face test.

use glam::{DVec2, DVec3};
use rand::Rng;

use super::face_bvh::FaceBvh;
use crate::geom::point_tests::segment_crosses_polygon;
use crate::geom::polygon_sampling::{fan_cdf, point_of_square};
use crate::model::FaceId;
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
            let y = point_of_square(&light.vertices, &cdf, u);
            let d = y - x;
            let r2 = d.length_squared();
            let cos_x = n.dot(d);
            let cos_y = -light.plane.normal.dot(d);
            let mut value = 0.0;
            if cos_x > 0.0 && cos_y > 0.0 && r2 > 0.0 {
                let unoccluded = light.radiance * light.area * cos_x * cos_y / (r2 * r2);
                f_max = f_max.max(unoccluded);
                let blocked = bvh.any_on_segment(x, y, |f| {
                    Some(f) != skip && {
                        let face = scene.face(f);
                        segment_crosses_polygon(x, y, &face.vertices, &face.plane, eps_t)
                    }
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
