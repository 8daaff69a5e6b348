//! The static build (the paper's Section 3): candidate pairs from the tiling cube (for the
//! paper's DM-tree, in the front-to-back order of the ordering BSP; for the arrangement, every
//! pair whose penumbra volumes meet), every receiver built from its candidates
//! ([`ReceiverBuild`]), then refined.

use std::time::Instant;

use super::receiver::{Extremal, ReceiverBuild};
use super::stats::{DmStats, UpdateStats};
use super::{BuildProgress, DmOptions, LightMesh, run_jobs};
use crate::illum::ValueCache;
use crate::model::FaceId;
use crate::order::bsp::OrderingBsp;
use crate::reference::exact::ExactReference;
use crate::scene::LightView;
use crate::tiling::cube::TilingCube;

impl LightMesh {
    /// Builds the mesh of every receiving face, reporting to `progress` (and stopping when it
    /// is cancelled: the mesh is then incomplete and is to be dropped).
    pub(crate) fn build_observed(
        scene: &LightView<'_>,
        opts: DmOptions,
        progress: &BuildProgress,
    ) -> LightMesh {
        LightMesh::build_as(scene, opts, false, progress)
    }

    /// Builds the mesh with only the extremal boundaries (umbra and penumbra) of every
    /// shadow and no refinement: what a drag shows for the dragged object, for the whole
    /// scene. A method to compare with; updates keep it extremal.
    pub(crate) fn build_extremal_only(scene: &LightView<'_>, parallel: bool) -> LightMesh {
        let opts = DmOptions {
            parallel,
            refine: None,
            ..Default::default()
        };
        LightMesh::build_as(scene, opts, true, &BuildProgress::default())
    }

    /// Builds the mesh afresh with the same options, for a scene changed in ways an update
    /// does not follow (the light moved or resized: every shadow changes). Every face counts
    /// as changed.
    pub(crate) fn rebuild(&mut self, scene: &LightView<'_>) -> UpdateStats {
        let start = Instant::now();
        let (opts, reuse) = (self.opts, self.drag_reuse);
        *self = LightMesh::build_as(scene, opts, self.extremal_only, &BuildProgress::default());
        self.drag_reuse = reuse;
        UpdateStats {
            changed: (0..scene.faces().len() as u32).map(FaceId).collect(),
            receivers_rebuilt: self.receivers.len(),
            vertices_relit: self.stats.illum.vertices,
            probes: self.stats.refinement_probes,
            times: self.stats.times,
            time: start.elapsed(),
            ..Default::default()
        }
    }

    fn build_as(
        scene: &LightView<'_>,
        opts: DmOptions,
        extremal_only: bool,
        progress: &BuildProgress,
    ) -> LightMesh {
        let start = Instant::now();
        let reference = ExactReference::of_light(*scene).with_evaluation(opts.evaluation);
        let tol = scene.shadow_tolerances();
        let receivers: Vec<FaceId> = scene.receivers().collect();
        progress.add_total(receivers.len() * (1 + opts.refine.is_some() as usize));
        let arranged = opts.structure == super::Structure::Arrangement;
        let (mut cube, mut stats) = order_and_pair(scene, !arranged);
        let candidates = std::mem::take(&mut cube.candidates);
        let extremal = if extremal_only {
            Extremal::All
        } else {
            Extremal::None
        };
        let ctx = ReceiverBuild {
            progress: Some(progress),
            ..ReceiverBuild::new(scene, &reference, (&tol, &candidates), &opts, extremal)
        };
        let parts = run_jobs(opts.parallel, receivers.clone(), |contacts, rid: FaceId| {
            let p = ctx.build(rid, contacts, ValueCache::new());
            progress.step();
            p
        });
        stats.receivers = receivers.len();
        let mut by_face = vec![None; scene.faces().len()];
        let mut caches = vec![ValueCache::new(); scene.faces().len()];
        let mut results = Vec::with_capacity(parts.len());
        for (i, mut p) in parts.into_iter().enumerate() {
            by_face[receivers[i].0 as usize] = Some(i as u32);
            stats.add(&p);
            caches[receivers[i].0 as usize] = std::mem::take(&mut p.cache);
            results.push(p.result);
        }
        let mut dm = LightMesh {
            receivers: results,
            by_face,
            cube,
            candidates,
            opts,
            tol,
            refine_tolerance: None,
            provisional: Vec::new(),
            drag: None,
            caches,
            stats,
            extremal_only,
            drag_reuse: true,
        };
        if let Some(ropts) = opts.refine
            && !progress.is_cancelled()
        {
            for (_, st, time) in dm.refine_pass(&reference, &ropts, Some(progress)) {
                dm.stats.times.refine += time;
                dm.stats.refinement_vertices += st.vertices;
                dm.stats.refinement_probes += st.probes;
            }
        }
        dm.stats.triangles = dm.receivers.iter().map(|r| r.mesh.triangles.len()).sum();
        for c in &mut dm.caches {
            c.end();
        }
        dm.stats.times.total = start.elapsed();
        dm
    }
}

/// The tiling cube, paired in the ordering BSP's front-to-back order where `ordered` (the
/// paper's Section 3.1-3.2), else every face with every face its penumbra volume meets (see
/// ARCHITECTURE.md, "Pairs without an order"): the cube holds every face's candidate
/// occluders; the counts and the phases' times start the build's stats.
fn order_and_pair(scene: &LightView<'_>, ordered: bool) -> (TilingCube, DmStats) {
    let t = Instant::now();
    let g = ((2.0 * (scene.faces().len() as f64).sqrt()) as usize).clamp(8, 256);
    let mut cube = TilingCube::new(scene, g);
    if !ordered {
        cube.pair_all(scene);
        let mut stats = DmStats {
            tiling: cube.stats,
            ..Default::default()
        };
        stats.times.add_to_tc = t.elapsed();
        return (cube, stats);
    }
    let mut tc_time = t.elapsed();
    let t = Instant::now();
    let order = OrderingBsp::build_filtered(scene, |a, b| cube.overlap(a, b));
    let order_time = t.elapsed();
    let t = Instant::now();
    cube.pair(scene, &order);
    tc_time += t.elapsed();
    let mut stats = DmStats {
        tiling: cube.stats,
        order_fragments: order.fragments.len(),
        order_cycles: order.cycles,
        order_unordered: order.unordered,
        ..Default::default()
    };
    stats.times.order = order_time;
    stats.times.add_to_tc = tc_time;
    (cube, stats)
}
