//! Building the discontinuity mesh of a static scene (the paper's Section 3), with the phase
//! timings of its Table 1.

use std::time::{Duration, Instant};

use glam::DVec3;
use rayon::prelude::*;

use crate::dmtree::receiver::ReceiverDm;
use crate::dmtree::single::SingleTree;
use crate::illum::{IllumStats, illuminate};
use crate::mesh::refine::{RefineOptions, refine};
use crate::mesh::triangles::ReceiverMesh;
use crate::model::FaceId;
use crate::order::bsp::{LightSide, OrderingBsp, light_side};
use crate::reference::exact::ExactReference;
use crate::scene::Scene;
use crate::tiling::cube::{TilingCube, TilingStats};
use crate::volumes::frame::ReceiverFrame;
use crate::volumes::shadow::{ShadowTolerances, contact_segments, single_shadow};

/// Time spent in each phase (summed over threads).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PhaseTimes {
    /// The ordering BSP (the paper counts it under "misc").
    pub order: Duration,
    /// Shadow volumes (the EV planes and their traces).
    pub make_svs: Duration,
    /// Broad phase: finding candidate (occluder, receiver) pairs.
    pub add_to_tc: Duration,
    /// Single DM-trees.
    pub single_dm: Duration,
    /// Merging into receivers' trees.
    pub merge_dms: Duration,
    /// Triangulating the cells.
    pub mesh: Duration,
    /// Vertex illumination.
    pub illuminate: Duration,
    /// Refinement.
    pub refine: Duration,
    /// Wall-clock total.
    pub total: Duration,
}

/// Counts for a build.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DmStats {
    /// Receiving faces.
    pub receivers: usize,
    /// Fragments in the ordering BSP.
    pub order_fragments: usize,
    /// Offending fragments left unordered (in priority cycles).
    pub order_cycles: usize,
    /// Offending fragments in cells too crowded for a priority graph.
    pub order_unordered: usize,
    /// The tiling cube's counts.
    pub tiling: TilingStats,
    /// (occluder, receiver) pairs examined.
    pub pairs_examined: usize,
    /// Pairs whose penumbra meets the receiver.
    pub pairs_interacting: usize,
    /// Cells.
    pub cells: usize,
    /// Mesh vertices made by the discontinuity mesh.
    pub dm_vertices: usize,
    /// Mesh vertices added by refinement.
    pub refinement_vertices: usize,
    /// Exact evaluations made by refinement's probes.
    pub refinement_probes: usize,
    /// Triangles.
    pub triangles: usize,
    /// Vertex illumination counts.
    pub illum: IllumStats,
    /// Timings.
    pub times: PhaseTimes,
}

/// One receiver's result.
#[derive(Clone, Debug)]
pub struct ReceiverResult {
    /// Its DM-tree and cells.
    pub dm: ReceiverDm,
    /// Its triangles and corner values.
    pub mesh: ReceiverMesh,
}

/// Build options.
#[derive(Clone, Copy, Debug)]
pub struct DmOptions {
    /// Use all threads (over receivers).
    pub parallel: bool,
    /// Refinement (`None`: the discontinuity mesh only).
    pub refine: Option<RefineOptions>,
}

impl Default for DmOptions {
    fn default() -> Self {
        DmOptions {
            parallel: true,
            refine: Some(RefineOptions::default()),
        }
    }
}

/// The discontinuity mesh of a scene.
pub struct DiscontinuityMesh {
    receivers: Vec<ReceiverResult>,
    /// Per face, its index in `receivers`.
    by_face: Vec<Option<u32>>,
    /// Counts and timings.
    pub stats: DmStats,
}

struct Partial {
    result: ReceiverResult,
    times: PhaseTimes,
    examined: usize,
    interacting: usize,
    illum: IllumStats,
    refined: crate::mesh::refine::RefineStats,
}

/// Back faces of closed solids among `candidates`' objects that touch the receiver: not
/// occluders, but where they touch it their edges are value discontinuities.
fn contact_faces(scene: &Scene, receiver: FaceId, candidates: &[FaceId], out: &mut Vec<FaceId>) {
    out.clear();
    let r = scene.face(receiver);
    let eps = scene.tolerances().dm_eps_rel * scene.size();
    let mut objects: Vec<_> = candidates.iter().map(|&f| scene.face(f).object).collect();
    objects.sort();
    objects.dedup();
    for o in objects {
        let obj = scene.object(o);
        if !obj.closed {
            continue;
        }
        for f in obj.face_ids() {
            let face = scene.face(f);
            if f == receiver || candidates.binary_search(&f).is_ok() {
                continue;
            }
            let behind = light_side(scene, &face.plane, eps) == LightSide::Back;
            let touching = face
                .vertices
                .iter()
                .filter(|v| r.plane.distance(**v).abs() <= eps)
                .count()
                >= 2;
            if behind && touching {
                out.push(f);
            }
        }
    }
}

impl DiscontinuityMesh {
    /// Builds the mesh of every receiving face.
    pub fn build(scene: &Scene, opts: DmOptions) -> DiscontinuityMesh {
        let start = Instant::now();
        let reference = ExactReference::new(scene);
        let size = scene.size();
        let tol = ShadowTolerances {
            eps3: scene.tolerances().dm_eps_rel * size,
            eps2: scene.tolerances().dm_eps_rel * size,
            min_area: 1e-14 * size * size,
        };
        let receivers: Vec<FaceId> = scene.receivers().collect();
        // Ordering BSP, then the tiling cube in that order: the candidate pairs.
        let t = Instant::now();
        let g = ((2.0 * (scene.faces().len() as f64).sqrt()) as usize).clamp(8, 256);
        let mut cube = TilingCube::new(scene, g);
        let mut tc_time = t.elapsed();
        let t = Instant::now();
        let order = OrderingBsp::build_filtered(scene, |a, b| cube.overlap(a, b));
        let order_time = t.elapsed();
        let t = Instant::now();
        cube.pair(scene, &order);
        tc_time += t.elapsed();
        let build_one = |contacts: &mut Vec<FaceId>, rid: FaceId| -> Partial {
            let mut times = PhaseTimes::default();
            let face = scene.face(rid);
            let light = scene.light();
            let cand = &cube.candidates[rid.0 as usize];
            contact_faces(scene, rid, cand, contacts);
            let frame = ReceiverFrame::new(face);
            let mut dm = ReceiverDm::new(rid, frame.clone(), &light.plane, tol.eps2);
            let mut interacting = 0;
            for &o in cand.iter() {
                let t = Instant::now();
                let shadow = single_shadow(
                    &frame,
                    &light.vertices,
                    &light.plane,
                    o,
                    &scene.face(o).vertices,
                    &tol,
                );
                times.make_svs += t.elapsed();
                let Some(shadow) = shadow else { continue };
                interacting += 1;
                let t = Instant::now();
                let tree = SingleTree::new(&shadow, tol.eps2);
                times.single_dm += t.elapsed();
                let t = Instant::now();
                dm.merge(&shadow, &tree, scene.face(o).object);
                times.merge_dms += t.elapsed();
            }
            let t = Instant::now();
            for &o in contacts.iter() {
                let segs = contact_segments(&frame, &scene.face(o).vertices, &tol);
                dm.add_contacts(o, scene.face(o).object, &segs);
            }
            times.merge_dms += t.elapsed();
            let t = Instant::now();
            let mut mesh = ReceiverMesh::from_dcel(&dm.dcel);
            times.mesh += t.elapsed();
            let t = Instant::now();
            let illum = illuminate(&dm, &mut mesh, &reference);
            times.illuminate += t.elapsed();
            Partial {
                result: ReceiverResult { dm, mesh },
                times,
                examined: cand.len(),
                interacting,
                illum,
                refined: Default::default(),
            }
        };
        let parts: Vec<Partial> = if opts.parallel {
            receivers
                .par_iter()
                .map_init(Vec::new, |c, &r| build_one(c, r))
                .collect()
        } else {
            let mut c = Vec::new();
            receivers.iter().map(|&r| build_one(&mut c, r)).collect()
        };
        let mut parts = parts;
        if let Some(ropts) = opts.refine {
            // The tolerance is relative to the brightest vertex of the whole scene.
            let e_max = parts
                .iter()
                .flat_map(|p| p.result.mesh.corner_values.iter().flatten().copied())
                .fold(0.0, f64::max);
            let tolerance = ropts.tolerance_rel * e_max;
            let refine_one = |p: &mut Partial| {
                let t = Instant::now();
                let st = refine(
                    &p.result.dm,
                    &mut p.result.mesh,
                    &reference,
                    tolerance,
                    &ropts,
                );
                p.times.refine += t.elapsed();
                p.refined = st;
            };
            if opts.parallel {
                parts.par_iter_mut().for_each(refine_one);
            } else {
                parts.iter_mut().for_each(refine_one);
            }
        }
        let mut stats = DmStats {
            receivers: receivers.len(),
            tiling: cube.stats,
            order_fragments: order.fragments.len(),
            order_cycles: order.cycles,
            order_unordered: order.unordered,
            ..Default::default()
        };
        stats.times.order = order_time;
        stats.times.add_to_tc = tc_time;
        let mut by_face = vec![None; scene.faces().len()];
        let mut results = Vec::with_capacity(parts.len());
        for (i, p) in parts.into_iter().enumerate() {
            by_face[receivers[i].0 as usize] = Some(i as u32);
            let t = &mut stats.times;
            t.make_svs += p.times.make_svs;
            t.add_to_tc += p.times.add_to_tc;
            t.single_dm += p.times.single_dm;
            t.merge_dms += p.times.merge_dms;
            t.mesh += p.times.mesh;
            t.illuminate += p.times.illuminate;
            t.refine += p.times.refine;
            stats.refinement_vertices += p.refined.vertices;
            stats.refinement_probes += p.refined.probes;
            stats.pairs_examined += p.examined;
            stats.pairs_interacting += p.interacting;
            stats.cells += p.result.dm.dcel.cell_count() - 1;
            stats.dm_vertices += p.illum.vertices;
            stats.triangles += p.result.mesh.triangles.len();
            stats.illum.vertices += p.illum.vertices;
            stats.illum.lit += p.illum.lit;
            stats.illum.dark += p.illum.dark;
            stats.illum.comparisons += p.illum.comparisons;
            results.push(p.result);
        }
        stats.times.total = start.elapsed();
        DiscontinuityMesh {
            receivers: results,
            by_face,
            stats,
        }
    }

    /// The result for a receiving face.
    pub fn receiver(&self, face: FaceId) -> Option<&ReceiverResult> {
        self.by_face
            .get(face.0 as usize)
            .copied()
            .flatten()
            .map(|i| &self.receivers[i as usize])
    }

    /// All receivers' results.
    pub fn receivers(&self) -> &[ReceiverResult] {
        &self.receivers
    }

    /// The irradiance the mesh shows at `x` on `face` (linear interpolation over its
    /// triangles); 0 for a face that receives nothing.
    pub fn irradiance_at(&self, face: FaceId, x: DVec3) -> f64 {
        let Some(r) = self.receiver(face) else {
            return 0.0;
        };
        let p = r.dm.frame.to_2d(x);
        let cell = r.dm.locate(p);
        r.mesh.interpolate(cell, p)
    }
}
