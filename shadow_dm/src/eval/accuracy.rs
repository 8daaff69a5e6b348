//! The one accuracy measure (DESIGN section 4), used to score every method.

use crate::reference::exact::{ExactReference, SamplePoint};

/// Scores of a method against the exact reference over a set of points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AccuracyReport {
    /// Number of points.
    pub points: usize,
    /// Largest `E*` over the points.
    pub e_max: f64,
    /// `sqrt(mean (E - E*)^2) / E_max`.
    pub rms_rel: f64,
    /// `max |E - E*| / E_max`.
    pub max_rel: f64,
    /// Points with `E* = 0` but `E > 0.01 E_max`.
    pub leaks: usize,
    /// Points with `E* > 0.01 E_max` but `E = 0`.
    pub losses: usize,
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
        if e == 0.0 && m > 0.01 * e_max {
            leaks += 1;
        }
        if e > 0.01 * e_max && m == 0.0 {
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
