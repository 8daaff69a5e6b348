//! How a run's evaluations from occluder lists went, for reports: how many took the
//! structure their cell kept, how many had to walk a solid's outline again or make the cell's
//! listing, which pieces fell back to the general path's, and about how long each kind took.
//!
//! Each thread counts into its scratch; a scratch adds its counts to the process's totals
//! when it is dropped (at the end of the pass that used it), so counting costs an increment.

use std::sync::Mutex;
use std::time::{Duration, Instant};

/// One evaluation in this many is timed (the time of a kind is estimated from its samples).
const TIME_EVERY: u64 = 32;

/// Counts of one light's evaluations from a cell's occluder list (vertex values and probes).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EvaluationCounts {
    /// Evaluations that saw part of the light.
    pub evaluations: u64,
    /// By the kernel, with the cell's kept structure whole: its listing, and every solid's
    /// outline certified by the sides of its faces' planes.
    pub kept: u64,
    /// By the kernel with the cell's listing kept, but a solid's outline walked again (its
    /// certificate failed, or it was not kept yet).
    pub rewalked: u64,
    /// By the kernel at a cell's first point (or one no longer kept): its listing made.
    pub fresh: u64,
    /// By the general path (`Evaluation::General`).
    pub general: u64,
    /// Of all these, evaluations whose shadows overlapped, so that the light was cut into
    /// fragments (the general path's subtraction).
    pub overlapping: u64,
    /// Faces' shadows the kernel left to the projective clip (the face reaches the light's
    /// plane, or the point is near the face's plane).
    pub projective: u64,
    /// Estimated time in the `kept` evaluations, in nanoseconds (from one evaluation in
    /// [`TIME_EVERY`] timed; so for the next three).
    pub kept_ns: u64,
    /// Estimated time in the `rewalked` evaluations, in nanoseconds.
    pub rewalked_ns: u64,
    /// Estimated time in the `fresh` evaluations, in nanoseconds.
    pub fresh_ns: u64,
    /// Estimated time in the `general` evaluations, in nanoseconds.
    pub general_ns: u64,
}

/// The kinds of [`EvaluationCounts`].
#[derive(Clone, Copy)]
pub(super) enum Kind {
    Kept,
    Rewalked,
    Fresh,
    General,
}

static TOTALS: Mutex<EvaluationCounts> = Mutex::new(EvaluationCounts {
    evaluations: 0,
    kept: 0,
    rewalked: 0,
    fresh: 0,
    general: 0,
    overlapping: 0,
    projective: 0,
    kept_ns: 0,
    rewalked_ns: 0,
    fresh_ns: 0,
    general_ns: 0,
});

impl EvaluationCounts {
    /// The counts of every scratch dropped since the last call, and zero from now on.
    pub fn take() -> EvaluationCounts {
        let mut t = TOTALS.lock().unwrap_or_else(|e| e.into_inner());
        std::mem::take(&mut *t)
    }

    /// Adds these counts to the process's totals.
    pub(super) fn flush(&mut self) {
        if self.evaluations == 0 && self.projective == 0 {
            return;
        }
        let mut t = TOTALS.lock().unwrap_or_else(|e| e.into_inner());
        t.add(self);
        *self = EvaluationCounts::default();
    }

    fn add(&mut self, o: &EvaluationCounts) {
        self.evaluations += o.evaluations;
        self.kept += o.kept;
        self.rewalked += o.rewalked;
        self.fresh += o.fresh;
        self.general += o.general;
        self.overlapping += o.overlapping;
        self.projective += o.projective;
        self.kept_ns += o.kept_ns;
        self.rewalked_ns += o.rewalked_ns;
        self.fresh_ns += o.fresh_ns;
        self.general_ns += o.general_ns;
    }

    /// Starts counting one evaluation: a clock reading for one in [`TIME_EVERY`].
    pub(super) fn start(&mut self) -> Option<Instant> {
        self.evaluations += 1;
        self.evaluations
            .is_multiple_of(TIME_EVERY)
            .then(Instant::now)
    }

    /// Ends one evaluation of kind `kind`, started at `t`.
    pub(super) fn finish(&mut self, kind: Kind, t: Option<Instant>) {
        let ns = t.map_or(0, |t| {
            let d = t.elapsed().min(Duration::from_secs(1));
            d.as_nanos() as u64 * TIME_EVERY
        });
        let (n, total) = match kind {
            Kind::Kept => (&mut self.kept, &mut self.kept_ns),
            Kind::Rewalked => (&mut self.rewalked, &mut self.rewalked_ns),
            Kind::Fresh => (&mut self.fresh, &mut self.fresh_ns),
            Kind::General => (&mut self.general, &mut self.general_ns),
        };
        *n += 1;
        *total += ns;
    }
}

impl std::fmt::Display for EvaluationCounts {
    /// One line per kind: count, share, estimated time and time per evaluation.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let all = self.evaluations.max(1) as f64;
        let rows = [
            ("kept structure", self.kept, self.kept_ns),
            ("outline rewalked", self.rewalked, self.rewalked_ns),
            ("cell's first", self.fresh, self.fresh_ns),
            ("general path", self.general, self.general_ns),
        ];
        writeln!(f, "evaluations from lists: {}", self.evaluations)?;
        for (name, n, ns) in rows.into_iter().filter(|r| r.1 > 0) {
            writeln!(
                f,
                "  {name:<17} {n:>9} ({:>5.1} %)  ~{:>8.2} ms  ~{:>5.2} us each",
                100.0 * n as f64 / all,
                ns as f64 * 1e-6,
                ns as f64 * 1e-3 / n as f64
            )?;
        }
        write!(
            f,
            "  overlapping shadows cut {} ({:.1} %), faces' shadows by the projective clip {}",
            self.overlapping,
            100.0 * self.overlapping as f64 / all,
            self.projective
        )
    }
}
