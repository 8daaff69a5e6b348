//! The measuring code the subcommands and the benchmarks share: the methods compared, speed
//! against accuracy, drags measured frame by frame, and timing statistics.

pub mod drags;
pub mod methods;
pub mod speed;

use std::time::Duration;

pub use drags::{DragOptions, DragRow, drag};
pub use methods::Method;
pub use speed::{Sample, measure};

/// The median of `v` (nearest rank: the lower one of an even count); 0 for none.
pub fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    engine::replay::percentile(&s, 0.5)
}

/// The median of `n` runs of `f`, in milliseconds.
pub fn time_median(mut f: impl FnMut() -> Duration, n: usize) -> f64 {
    let v: Vec<f64> = (0..n).map(|_| f().as_secs_f64() * 1e3).collect();
    median(&v)
}
