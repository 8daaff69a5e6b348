//! How far a build is, shared with whoever watches it, and a way to stop it.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Shared with a build in progress ([`DiscontinuityMesh::build_observed`]): the receivers
/// meshed and refined so far out of the total, and a flag that stops it. A watcher (another
/// thread) reads it to draw a progress bar and cancels the build when it outgrows the
/// machine; the build checks the flag between receivers and between the occluders merged into
/// one, and then returns nothing.
///
/// [`DiscontinuityMesh::build_observed`]: super::DiscontinuityMesh::build_observed
#[derive(Debug, Default)]
pub struct BuildProgress {
    done: AtomicUsize,
    total: AtomicUsize,
    cancelled: AtomicBool,
    finished: AtomicBool,
}

impl BuildProgress {
    /// Steps done (a receiver meshed, a receiver refined) and steps known so far.
    pub fn steps(&self) -> (usize, usize) {
        (
            self.done.load(Ordering::Relaxed),
            self.total.load(Ordering::Relaxed),
        )
    }

    /// Asks the build to stop as soon as it can.
    pub fn cancel(&self) {
        self.cancelled.store(true, Ordering::Relaxed);
    }

    /// Whether [`BuildProgress::cancel`] was called.
    pub fn is_cancelled(&self) -> bool {
        self.cancelled.load(Ordering::Relaxed)
    }

    /// Whether the build has returned (a watcher's cue to stop).
    pub fn is_finished(&self) -> bool {
        self.finished.load(Ordering::Acquire)
    }

    pub(crate) fn add_total(&self, n: usize) {
        self.total.fetch_add(n, Ordering::Relaxed);
    }

    pub(crate) fn step(&self) {
        self.done.fetch_add(1, Ordering::Relaxed);
    }

    pub(crate) fn finish(&self) {
        self.finished.store(true, Ordering::Release);
    }
}
