//! The refinement pass: every receiver whose mesh is refined more coarsely than the tolerance
//! asks (relative to the brightest vertex of the scene as it is now) is refined, through its
//! value cache.

use std::time::{Duration, Instant};

use super::{LightMesh, run_jobs};
use crate::illum::ValueCache;
use crate::illum::refine::{RefineOptions, RefineStats, refine_cached};
use crate::model::FaceId;
use crate::reference::exact::ExactReference;

impl LightMesh {
    /// Sets the refinement tolerance from the brightest vertex of the discontinuity mesh as it
    /// is now, and refines every receiver refined more coarsely than that (all of them after a
    /// build; after an update, those it rebuilt). Returns, per receiver refined, what it did
    /// and the time it took.
    pub(super) fn refine_pass(
        &mut self,
        reference: &ExactReference,
        ropts: &RefineOptions,
        progress: Option<&super::BuildProgress>,
    ) -> Vec<(FaceId, RefineStats, Duration)> {
        let (tol, coarse) = tolerances(&self.receivers, ropts);
        self.refine_tolerance = Some(tol);
        let mut caches: Vec<ValueCache> = self
            .receivers
            .iter()
            .map(|r| std::mem::take(&mut self.caches[r.dm.face.0 as usize]))
            .collect();
        let jobs: Vec<_> = self.receivers.iter_mut().zip(caches.iter_mut()).collect();
        let parallel = self.opts.parallel;
        let refined = run_jobs(parallel, jobs, |_: &mut (), (r, c)| {
            if let Some(p) = progress {
                p.step();
                if p.is_cancelled() {
                    return None;
                }
            }
            if r.refined_to <= coarse {
                return None;
            }
            let t = Instant::now();
            let st = refine_cached(
                &r.dm,
                &mut r.mesh,
                reference,
                tol,
                ropts,
                Some(c),
                parallel,
                None,
            );
            r.refined_to = tol;
            Some((r.dm.face, st, t.elapsed()))
        });
        for (r, c) in self.receivers.iter().zip(caches) {
            self.caches[r.dm.face.0 as usize] = c;
        }
        refined.into_iter().flatten().collect()
    }
}

/// The refinement tolerance for `receivers` as they are now (`ropts.tolerance_rel` of their
/// brightest discontinuity-mesh vertex), and the coarsest a receiver may be refined to and
/// count as refined to it.
pub(super) fn tolerances<'a>(
    receivers: impl IntoIterator<Item = &'a super::ReceiverResult>,
    ropts: &RefineOptions,
) -> (f64, f64) {
    let e_max = receivers
        .into_iter()
        .map(|r| r.dm_vertex_max())
        .fold(0.0, f64::max);
    let tol = ropts.tolerance_rel * e_max;
    (
        tol,
        tol * (1.0 + crate::geom::tolerances::REFINED_SLACK_REL),
    )
}
