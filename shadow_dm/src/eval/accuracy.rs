//! The one accuracy measure (DESIGN section 4), used to score every method.

use crate::reference::exact::{ExactReference, SamplePoint};

/// Scores of a method against the exact reference over a set of points. Displayed as
/// `rms_rel 0.1532%, max_rel 4.262%, leaks 0, losses 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct AccuracyReport {
    /// Number of points.
    pub points: usize,
    /// Largest `E*` over the points.
    pub e_max: f64,
    /// `sqrt(mean (E - E*)^2) / E_max`.
    pub rms_rel: f64,
    /// `max |E - E*| / E_max`.
    pub max_rel: f64,
    /// Points with `E* = 0` but `E > 0.01 E_max` (`LEAK_REL`; zero: see [`ZERO_REL`]).
    pub leaks: usize,
    /// Points with `E* > 0.01 E_max` but `E = 0` (`LEAK_REL`; zero: see [`ZERO_REL`]).
    pub losses: usize,
}

use crate::geom::tolerances::LEAK_REL;
pub use crate::geom::tolerances::ZERO_REL;

impl std::fmt::Display for AccuracyReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "rms_rel {:.4}%, max_rel {:.3}%, leaks {}, losses {}",
            100.0 * self.rms_rel,
            100.0 * self.max_rel,
            self.leaks,
            self.losses
        )
    }
}

/// Scores `method` values against `exact` values at the same points.
///
/// # Panics
/// If the two slices differ in length.
pub fn score(exact: &[f64], method: &[f64]) -> AccuracyReport {
    assert_eq!(exact.len(), method.len(), "one method value per point");
    let n = exact.len();
    let e_max = exact.iter().copied().fold(0.0, f64::max);
    let mut sq = 0.0;
    let mut max_abs: f64 = 0.0;
    let mut leaks = 0;
    let mut losses = 0;
    for (&e, &m) in exact.iter().zip(method) {
        let d = m - e;
        sq += d * d;
        max_abs = max_abs.max(if d.is_finite() {
            d.abs()
        } else {
            f64::INFINITY
        });
        if e <= ZERO_REL * e_max && m > LEAK_REL * e_max {
            leaks += 1;
        }
        if e > LEAK_REL * e_max && m <= ZERO_REL * e_max {
            losses += 1;
        }
    }
    let (rms_rel, max_rel) = if e_max > 0.0 && n > 0 {
        ((sq / n as f64).sqrt() / e_max, max_abs / e_max)
    } else {
        (0.0, 0.0)
    };
    AccuracyReport {
        points: n,
        e_max,
        rms_rel,
        max_rel,
        leaks,
        losses,
    }
}

/// Evaluates `method` at `points` and scores it against `E*` there.
pub fn evaluate(
    reference: &ExactReference<'_>,
    points: &[SamplePoint],
    method: impl Fn(&SamplePoint) -> f64 + Sync,
) -> AccuracyReport {
    use rayon::prelude::*;
    let exact = reference.irradiance_many(points);
    let values: Vec<f64> = points.par_iter().map(&method).collect();
    score(&exact, &values)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::desc::{LightDesc, ObjectDesc, SceneDesc};
    use crate::scene::Scene;
    use glam::DVec3;

    #[test]
    fn score_counts_errors_leaks_and_losses() {
        let exact = [0.0, 1.0, 2.0, 4.0];
        let r = score(&exact, &exact);
        assert_eq!((r.rms_rel, r.max_rel, r.leaks, r.losses), (0.0, 0.0, 0, 0));
        assert_eq!(r.e_max, 4.0);
        let method = [0.2, 0.0, 2.0, 4.0];
        let r = score(&exact, &method);
        assert_eq!((r.leaks, r.losses), (1, 1));
        assert!((r.max_rel - 0.25).abs() < 1e-15);
        let rms = ((0.04 + 1.0) / 4.0f64).sqrt() / 4.0;
        assert!((r.rms_rel - rms).abs() < 1e-15);
    }

    fn square_light_scene(objects: Vec<ObjectDesc>) -> Scene {
        Scene::try_new(&SceneDesc {
            objects,
            lights: vec![LightDesc::rectangle(
                DVec3::new(0.0, 1.0, 0.0),
                DVec3::new(0.5, 0.0, 0.0),
                DVec3::new(0.0, 0.0, 0.5),
                2.0,
            )],
        })
        .unwrap()
    }

    #[test]
    fn the_exact_reference_scores_zero_against_itself_and_closed_forms_hold() {
        // A unit square light at height 1 over the centre of a floor: the closed form
        // E = pi L 4 F_corner with F_corner for a 0.5 x 0.5 rectangle at height 1.
        let floor = ObjectDesc::quad(
            "floor",
            [
                DVec3::new(-2.0, 0.0, 2.0),
                DVec3::new(2.0, 0.0, 2.0),
                DVec3::new(2.0, 0.0, -2.0),
                DVec3::new(-2.0, 0.0, -2.0),
            ],
        );
        let s = square_light_scene(vec![floor]);
        let r = ExactReference::new(&s);
        let x = 0.5f64;
        let sx = (1.0 + x * x).sqrt();
        let corner = 2.0 * x / sx * (x / sx).atan() / (2.0 * std::f64::consts::PI);
        let closed = std::f64::consts::PI * 2.0 * 4.0 * corner;
        let centre = SamplePoint {
            face: Some(crate::model::FaceId(0)),
            position: DVec3::ZERO,
            normal: DVec3::Y,
        };
        let report = evaluate(&r, &[centre], |_| closed);
        assert!(report.rms_rel < 1e-13, "{report:?}");
        let points = crate::eval::sampling::sample_receivers(&s, 200, 5);
        let report = evaluate(&r, &points, |p| {
            r.irradiance_on(p.face.unwrap(), p.position)
        });
        assert_eq!(report.rms_rel, 0.0);
        assert_eq!((report.leaks, report.losses), (0, 0));
        // A method that is 10% high everywhere.
        let report = evaluate(&r, &points, |p| {
            1.1 * r.irradiance_on(p.face.unwrap(), p.position)
        });
        assert!((report.max_rel - 0.1).abs() < 1e-12, "{report:?}");
    }

    #[test]
    fn a_fully_blocked_point_is_zero_and_lighting_it_is_a_leak() {
        let plate = ObjectDesc::quad(
            "plate",
            [
                DVec3::new(-3.0, 0.5, 3.0),
                DVec3::new(3.0, 0.5, 3.0),
                DVec3::new(3.0, 0.5, -3.0),
                DVec3::new(-3.0, 0.5, -3.0),
            ],
        );
        let s = square_light_scene(vec![plate]);
        let r = ExactReference::new(&s);
        let under = SamplePoint {
            face: None,
            position: DVec3::ZERO,
            normal: DVec3::Y,
        };
        let lit = SamplePoint {
            face: None,
            position: DVec3::new(0.0, 0.6, 0.0),
            normal: DVec3::Y,
        };
        assert_eq!(r.irradiance(under.position, under.normal), 0.0);
        let unoccluded = r.unoccluded(under.position, under.normal);
        let report = evaluate(&r, &[under, lit], |p| r.unoccluded(p.position, p.normal));
        assert_eq!(report.leaks, 1);
        assert!(report.max_rel > 0.1 && unoccluded > 0.0);
    }

    #[test]
    fn sampling_is_deterministic_area_uniform_and_on_receivers() {
        let floor = ObjectDesc::quad(
            "floor",
            [
                DVec3::new(-1.0, 0.0, 1.0),
                DVec3::new(3.0, 0.0, 1.0),
                DVec3::new(3.0, 0.0, -1.0),
                DVec3::new(-1.0, 0.0, -1.0),
            ],
        );
        let mut under = ObjectDesc::quad(
            "back",
            [
                DVec3::new(-1.0, -1.0, 1.0),
                DVec3::new(3.0, -1.0, 1.0),
                DVec3::new(3.0, -1.0, -1.0),
                DVec3::new(-1.0, -1.0, -1.0),
            ],
        );
        under.faces[0].vertices.reverse(); // faces down: receives nothing
        let s = square_light_scene(vec![floor, under]);
        let a = crate::eval::sampling::sample_receivers(&s, 4000, 9);
        let b = crate::eval::sampling::sample_receivers(&s, 4000, 9);
        assert_eq!(a, b);
        assert!(
            a.iter()
                .all(|p| p.face == Some(crate::model::FaceId(0)) && p.position.y == 0.0)
        );
        // Area-uniform: about a quarter of the points have x > 2 (the floor spans x in [-1, 3]).
        let right = a.iter().filter(|p| p.position.x > 2.0).count() as f64 / a.len() as f64;
        assert!((right - 0.25).abs() < 0.03, "{right}");
    }
}
