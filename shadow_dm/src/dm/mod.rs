//! The discontinuity mesh of a scene, built once (the paper's Section 3) and kept up to date
//! as objects move (Section 4).
//!
//! - [`build`](self::build): the static build: order, tiling cube, every receiver, refinement;
//! - `receiver`: one receiver from its candidates: shadows, single trees, merges, contacts,
//!   triangles, vertex values ([`ReceiverBuild`](receiver::ReceiverBuild));
//! - `discontinuity_mesh`: [`DiscontinuityMesh`], a [`LightMesh`] per light and what each
//!   face shows; `combine`: several lights' meshes of one face overlaid, valued, refined;
//! - `update`: [`LightMesh::update_object`], the steps of Section 4;
//! - `drag`: drag frames from each touched receiver's tree without the dragged object;
//! - `release`: the end of a drag, from the part of each tree that does not depend on it;
//! - `refinement`: the refinement pass;
//! - `stats`: phase times and counts.

mod build;
mod combine;
mod discontinuity_mesh;
mod drag;
mod progress;
mod receiver;
mod receiver_result;
mod refinement;
mod release;
mod stats;
mod update;

use rayon::prelude::*;

pub use discontinuity_mesh::DiscontinuityMesh;
pub use progress::BuildProgress;
pub use receiver_result::{DmEdge, ReceiverResult};
pub use stats::{DmStats, MeshCounts, PhaseTimes, UpdateStats};

use crate::geom::tolerances::ShadowTolerances;
use crate::illum::ValueCache;
use crate::illum::refine::RefineOptions;
use crate::model::{FaceId, ObjectId};
use crate::reference::exact::Evaluation;
use crate::tiling::cube::TilingCube;

/// Build options.
#[derive(Clone, Copy, Debug)]
pub struct DmOptions {
    /// Use all threads: over receivers, and within a receiver over its shadow volumes,
    /// vertex values and refinement probes where they are many (the same mesh as one thread).
    pub parallel: bool,
    /// Refinement (`None`: the discontinuity mesh only).
    pub refine: Option<RefineOptions>,
    /// How a receiver's shadows become its cells.
    pub structure: Structure,
    /// A drag's bases are refined (where the mesh is refined and receivers are arrangements),
    /// so that every shadow but the dragged object's keeps its refinement while it moves (on by
    /// default; off, drag frames and a drag's first frame cost 1-3x less and every receiver the
    /// drag touches goes unrefined meanwhile).
    pub drag_refined: bool,
    /// How vertex values and refinement probes are computed: the evaluation kernel (the
    /// default) or the general path, as the exact reference computes `E*`
    /// (`game dm --evaluation general`), to compare and time.
    pub evaluation: Evaluation,
}

impl DmOptions {
    /// The defaults without refinement: the discontinuity mesh alone.
    pub fn unrefined() -> DmOptions {
        DmOptions {
            refine: None,
            ..Default::default()
        }
    }

    /// These options on one thread (the same mesh, for timings and tests).
    pub fn on_one_thread(self) -> DmOptions {
        DmOptions {
            parallel: false,
            ..self
        }
    }
}

impl Default for DmOptions {
    fn default() -> Self {
        DmOptions {
            parallel: true,
            refine: Some(RefineOptions::default()),
            structure: Structure::default(),
            drag_refined: true,
            evaluation: Evaluation::default(),
        }
    }
}

/// How a receiver's shadows become its cells.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Structure {
    /// The arrangement of the true discontinuity segments, triangulated (cells grow with the
    /// segments and their crossings): see `cells/arrangement/`.
    #[default]
    Arrangement,
    /// The paper's DM-tree: each shadow merged into a BSP of the receiver, cells split by the
    /// whole lines of its edges.
    Tree,
}

/// How much of a moved object's shadows to build.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Detail {
    /// Only the extremal boundaries (penumbra and umbra) of its shadows, and no refinement of
    /// the receivers it touches: for frames of a drag.
    Extremal,
    /// Everything, refined: the static mesh.
    Full,
}

/// The discontinuity mesh of a scene under its one light, kept up to date as objects move
/// ([`DiscontinuityMesh`] holds one per light).
#[derive(Clone)]
pub(crate) struct LightMesh {
    receivers: Vec<ReceiverResult>,
    /// Per face, its index in `receivers`.
    by_face: Vec<Option<u32>>,
    cube: TilingCube,
    /// Per face, its candidate occluders.
    candidates: Vec<Vec<FaceId>>,
    opts: DmOptions,
    tol: ShadowTolerances,
    /// The refinement tolerance (absolute), fixed by the first build.
    refine_tolerance: Option<f64>,
    /// Receivers last built in extremal detail (without refinement): rebuilt in full on the
    /// next full update.
    provisional: Vec<FaceId>,
    /// Every shadow extremal ([`LightMesh::build_extremal_only`]).
    extremal_only: bool,
    /// The drag in progress, if any.
    drag: Option<drag::DragState>,
    /// Per face, the exact values its mesh used (vertex values, refinement probes), reused by
    /// its next rebuild where nothing they depend on moved.
    caches: Vec<ValueCache>,
    /// Drag frames reuse the base trees' triangles and vertex values where the dragged
    /// object's shadows change nothing ([`LightMesh::set_drag_reuse`]).
    drag_reuse: bool,
    /// Counts and timings of the last build.
    pub(crate) stats: DmStats,
}

/// A 64-bit FNV-1a hash of receivers: per receiver, its face, triangles, vertex positions
/// and corner values, bit for bit.
fn hash_receivers<'a>(receivers: impl Iterator<Item = &'a ReceiverResult>) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |x: u64| {
        for b in x.to_le_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    for r in receivers {
        eat(r.dm.face.0 as u64);
        eat(r.mesh.triangles.len() as u64);
        for (t, c) in r.mesh.triangles.iter().zip(&r.mesh.corner_values) {
            for k in 0..3 {
                let p = r.mesh.positions[t[k] as usize];
                eat(p.x.to_bits());
                eat(p.y.to_bits());
                eat(c[k].to_bits());
            }
        }
    }
    h
}

/// Runs `f` over `jobs`, on every thread when `parallel` (each thread with one scratch `S`),
/// else in order on this one; the results come in the jobs' order either way.
fn run_jobs<J, S, R, F>(parallel: bool, jobs: Vec<J>, f: F) -> Vec<R>
where
    J: Send,
    R: Send,
    S: Default,
    F: Fn(&mut S, J) -> R + Sync + Send,
{
    if parallel {
        jobs.into_par_iter().map_init(S::default, &f).collect()
    } else {
        let mut s = S::default();
        jobs.into_iter().map(|j| f(&mut s, j)).collect()
    }
}

impl LightMesh {
    /// Room for faces added since the build (an inserted object).
    pub(super) fn grow_to(&mut self, faces: usize) {
        if self.by_face.len() < faces {
            self.by_face.resize(faces, None);
            self.candidates.resize(faces, Vec::new());
            self.caches.resize(faces, ValueCache::new());
            self.cube.grow(faces);
        }
    }

    /// The receivers whose mesh holds a shadow of object `x`.
    pub(super) fn shadowed_by(
        &self,
        scene: &crate::scene::LightView<'_>,
        x: ObjectId,
    ) -> Vec<FaceId> {
        self.receivers
            .iter()
            .filter(|r| r.occluders.iter().any(|&o| scene.face(o).object == x))
            .map(|r| r.dm.face)
            .collect()
    }

    /// Whether drag frames keep the triangles and vertex values of the cells the dragged
    /// object's shadows do not change (on by default). Off, every frame triangulates and
    /// illuminates each receiver it touches whole; the meshes are the same bit for bit (the
    /// tests hold them so).
    #[cfg(test)]
    pub(crate) fn set_drag_reuse(&mut self, on: bool) {
        self.drag_reuse = on;
    }

    /// Counts of the mesh as it is now (after updates): receivers, cells, vertices (of the
    /// discontinuity mesh and added by the refinement), triangles, what a drag keeps.
    pub(crate) fn counts(&self) -> MeshCounts {
        let mut c = MeshCounts {
            receivers: self.receivers.len(),
            ..Default::default()
        };
        for r in &self.receivers {
            c.cells += r.dm.dcel.cell_count() - 1;
            c.dm_vertices += r.dm.dcel.vertex_count();
            c.refinement_vertices += r.mesh.positions.len() - r.dm.dcel.vertex_count();
            c.triangles += r.mesh.triangles.len();
            c.pairs_interacting += r.occluders.len();
        }
        if let Some(d) = &self.drag {
            c.drag_bases = d.bases.len();
            c.cached_values = self.caches.iter().map(|c| c.len()).sum();
        }
        c
    }

    /// Receivers last built in extremal detail, which the next full update rebuilds.
    pub(crate) fn provisional_receivers(&self) -> usize {
        self.provisional.len()
    }

    /// A copy for a full update (a release) to run on: everything but what only drag frames
    /// read (the drag's bases, all but the prefixes a release starts from), which a full
    /// update ends; its result is the same update's on `self`, bit for bit.
    pub(crate) fn clone_for_full_update(&self) -> LightMesh {
        LightMesh {
            receivers: self.receivers.clone(),
            by_face: self.by_face.clone(),
            cube: self.cube.clone(),
            candidates: self.candidates.clone(),
            opts: self.opts,
            tol: self.tol,
            refine_tolerance: self.refine_tolerance,
            provisional: self.provisional.clone(),
            extremal_only: self.extremal_only,
            drag: self.drag.as_ref().map(drag::DragState::prefixes_only),
            caches: self.caches.clone(),
            drag_reuse: self.drag_reuse,
            stats: self.stats,
        }
    }

    /// How many faces `by_face` has room for.
    pub(crate) fn face_slots(&self) -> usize {
        self.by_face.len()
    }

    /// The result for a receiving face.
    pub(crate) fn receiver(&self, face: FaceId) -> Option<&ReceiverResult> {
        self.by_face
            .get(face.0 as usize)
            .copied()
            .flatten()
            .map(|i| &self.receivers[i as usize])
    }

    /// The refinement tolerance in force (absolute), if the mesh is refined.
    pub(crate) fn refine_tolerance(&self) -> Option<f64> {
        self.refine_tolerance
    }

    /// Every receiver's result.
    pub(crate) fn receivers(&self) -> &[ReceiverResult] {
        &self.receivers
    }
}
