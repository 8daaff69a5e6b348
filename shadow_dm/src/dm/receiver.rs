//! One receiver's discontinuity mesh from its candidate occluders (Section 3.3): each
//! occluder's shadow volumes traced on the receiver, its single DM-tree, the merge into the
//! receiver's total tree, the contact edges, then the cells triangulated and their vertices
//! illuminated (Section 3.4). The static build, the incremental update, the drag and the
//! release all build receivers through [`ReceiverBuild`].

use std::time::Instant;

use super::drag::DragBase;
use super::stats::PhaseTimes;
use crate::dmtree::receiver::ReceiverDm;
use crate::dmtree::single::SingleTree;
use crate::illum::{IllumStats, ValueCache};
use crate::mesh::triangles::ReceiverMesh;
use crate::model::{FaceId, ObjectId};
use crate::order::bsp::{LightSide, light_side};
use crate::reference::exact::ExactReference;
use crate::scene::Scene;
use crate::volumes::frame::ReceiverFrame;
use crate::volumes::shadow::{
    EdgeKind, ShadowTolerances, SingleShadow, contact_segments, single_shadow,
};

/// One receiver's result.
#[derive(Clone, Debug)]
pub struct ReceiverResult {
    /// Its DM-tree and cells.
    pub dm: ReceiverDm,
    /// Its triangles and corner values.
    pub mesh: ReceiverMesh,
    /// The faces whose shadows were merged into it (those whose penumbra meets it).
    pub occluders: Vec<FaceId>,
    /// The refinement tolerance its mesh was refined to (infinite: not refined).
    pub refined_to: f64,
}

impl ReceiverResult {
    /// The brightest corner value at a vertex of the discontinuity mesh (refinement's vertices
    /// left out, so that it does not depend on how far the mesh was refined).
    pub fn dm_vertex_max(&self) -> f64 {
        let n = self.dm.dcel.vertex_count() as u32;
        self.mesh
            .triangles
            .iter()
            .zip(&self.mesh.corner_values)
            .flat_map(|(t, c)| (0..3).filter(move |&k| t[k] < n).map(move |k| c[k]))
            .fold(0.0, f64::max)
    }
}

/// A receiver built, with what building it cost and the values it computed.
pub(crate) struct Partial {
    pub result: ReceiverResult,
    pub cache: ValueCache,
    pub times: PhaseTimes,
    /// Candidate occluders examined.
    pub examined: usize,
    /// Of which shadowing it.
    pub interacting: usize,
    pub illum: IllumStats,
}

/// The tree a receiver's first candidates made, and the faces merged into it: where a
/// release (or a drag frame) starts.
#[derive(Clone)]
pub(crate) struct Prefix {
    pub dm: ReceiverDm,
    pub merged: Vec<FaceId>,
}

/// Whose shadows carry only their extremal boundaries (no internal edges).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Extremal {
    /// Nobody's.
    None,
    /// One object's (a drag).
    Object(ObjectId),
    /// Everybody's (the extremal-only mesh, a method to compare with).
    All,
}

impl Extremal {
    fn covers(self, o: ObjectId) -> bool {
        match self {
            Extremal::None => false,
            Extremal::Object(x) => x == o,
            Extremal::All => true,
        }
    }
}

/// What every receiver built in one pass shares: the scene, the exact values' source, the
/// tolerances, every face's candidate occluders (sorted: the canonical order), whose shadows
/// are extremal, and whether drag frames reuse their bases' cells.
pub(crate) struct ReceiverBuild<'a> {
    pub scene: &'a Scene,
    pub reference: &'a ExactReference<'a>,
    pub tol: &'a ShadowTolerances,
    pub candidates: &'a [Vec<FaceId>],
    pub extremal: Extremal,
    pub drag_reuse: bool,
}

impl ReceiverBuild<'_> {
    /// The receiver's tree with no shadows yet.
    pub fn empty_tree(&self, rid: FaceId) -> ReceiverDm {
        ReceiverDm::new(
            rid,
            ReceiverFrame::new(self.scene.face(rid)),
            &self.scene.light().plane,
            self.tol.eps2,
        )
    }

    /// The candidate occluders of face `f`, in the canonical order.
    pub fn candidates(&self, f: FaceId) -> &[FaceId] {
        &self.candidates[f.0 as usize]
    }

    /// Builds receiver `rid` from its candidate occluders, in their order (`contacts`: a
    /// buffer).
    pub fn build(&self, rid: FaceId, contacts: &mut Vec<FaceId>, cache: ValueCache) -> Partial {
        let start = Prefix {
            dm: self.empty_tree(rid),
            merged: Vec::new(),
        };
        self.build_from(rid, (0, start), contacts, cache)
    }

    /// As [`ReceiverBuild::build`], from `start.1`, the tree its first `start.0` candidates
    /// made: the rest are merged in order, then the contacts, so the result is the same.
    pub fn build_from(
        &self,
        rid: FaceId,
        (done, start): (usize, Prefix),
        contacts: &mut Vec<FaceId>,
        cache: ValueCache,
    ) -> Partial {
        let cand = self.candidates(rid);
        let mut times = PhaseTimes::default();
        let Prefix { mut dm, mut merged } = start;
        contact_faces(self.scene, rid, cand, contacts);
        self.merge_occluders(&mut dm, &cand[done..], &mut merged, &mut times);
        self.add_contact_faces(&mut dm, contacts.iter().copied(), &mut times);
        self.finish(dm, None, merged, times, cand.len(), cache)
    }

    /// Merges the shadows of those of `occluders` whose penumbra meets the receiver into
    /// `dm`, in order, appending them to `merged`.
    pub fn merge_occluders(
        &self,
        dm: &mut ReceiverDm,
        occluders: &[FaceId],
        merged: &mut Vec<FaceId>,
        times: &mut PhaseTimes,
    ) {
        for &o in occluders {
            if let Some(shadow) = self.shadow_of(&dm.frame, o, times) {
                self.merge_shadow(dm, o, &shadow, merged, times);
            }
        }
    }

    /// The shadow of occluder `o` on the receiver of `frame`, if its penumbra meets it; only
    /// its extremal edges (and contacts) if its object's shadows are extremal.
    pub fn shadow_of(
        &self,
        frame: &ReceiverFrame,
        o: FaceId,
        times: &mut PhaseTimes,
    ) -> Option<SingleShadow> {
        let (scene, light) = (self.scene, self.scene.light());
        let t = Instant::now();
        let face = scene.face(o);
        let shadow = single_shadow(frame, &light.vertices, &light.plane, o, &face.vertices, self.tol);
        times.make_svs += t.elapsed();
        let mut shadow = shadow?;
        if self.extremal.covers(face.object) {
            shadow.internal.retain(|e| e.kind == EdgeKind::D0);
        }
        Some(shadow)
    }

    /// Merges the shadow of `o` into `dm` (its single tree first) and appends `o` to
    /// `merged`.
    pub fn merge_shadow(
        &self,
        dm: &mut ReceiverDm,
        o: FaceId,
        shadow: &SingleShadow,
        merged: &mut Vec<FaceId>,
        times: &mut PhaseTimes,
    ) {
        merged.push(o);
        let t = Instant::now();
        let tree = SingleTree::new(shadow, self.tol.eps2);
        times.single_dm += t.elapsed();
        let t = Instant::now();
        dm.merge(shadow, &tree, self.scene.face(o).object);
        times.merge_dms += t.elapsed();
    }

    /// Adds the contact edges of `faces` (back faces of closed solids touching the receiver).
    pub fn add_contact_faces(
        &self,
        dm: &mut ReceiverDm,
        faces: impl Iterator<Item = FaceId>,
        times: &mut PhaseTimes,
    ) {
        let t = Instant::now();
        for o in faces {
            let face = self.scene.face(o);
            let segs = contact_segments(&dm.frame, &face.vertices, self.tol);
            dm.add_contacts(o, face.object, &segs);
        }
        times.merge_dms += t.elapsed();
    }

    /// Triangulates and illuminates a receiver's finished tree. With `base` (a drag frame:
    /// `dm` is `base`'s tree with the dragged object's shadows merged, its change log on since
    /// the clone), the cells the merge did not change keep the base's triangles and values and
    /// only the vertices of changed cells are illuminated: the same mesh, bit for bit (a test
    /// holds them equal), in time that follows the object's shadows rather than the receiver.
    pub fn finish(
        &self,
        mut dm: ReceiverDm,
        base: Option<&DragBase>,
        occluders: Vec<FaceId>,
        mut times: PhaseTimes,
        examined: usize,
        mut cache: ValueCache,
    ) -> Partial {
        let t = Instant::now();
        let log = dm.dcel.take_log();
        let (mut mesh, dirty) = match base {
            Some(b) => {
                let mut dirty = vec![false; dm.dcel.cell_count()];
                for c in log {
                    dirty[c.0 as usize] = true;
                }
                let mesh = ReceiverMesh::from_dcel_reusing(&dm.dcel, &b.mesh, &dirty);
                (mesh, Some(dirty))
            }
            None => (ReceiverMesh::from_dcel(&dm.dcel), None),
        };
        times.mesh += t.elapsed();
        let t = Instant::now();
        let (reference, c) = (self.reference, Some(&mut cache));
        let illum = match &dirty {
            Some(d) => crate::illum::illuminate_dirty(&dm, &mut mesh, reference, c, d),
            None => crate::illum::illuminate_cached(&dm, &mut mesh, reference, c),
        };
        times.illuminate += t.elapsed();
        Partial {
            interacting: occluders.len(),
            result: ReceiverResult {
                dm,
                mesh,
                occluders,
                refined_to: f64::INFINITY,
            },
            cache,
            times,
            examined,
            illum,
        }
    }
}

/// Back faces of closed solids among `candidates`' objects that touch the receiver: not
/// occluders, but where they touch it their edges are value discontinuities.
pub(crate) fn contact_faces(
    scene: &Scene,
    receiver: FaceId,
    candidates: &[FaceId],
    out: &mut Vec<FaceId>,
) {
    out.clear();
    let r = scene.face(receiver);
    let eps = scene.tolerances().dm_eps_rel * scene.size();
    let mut objects: Vec<_> = candidates.iter().map(|&f| scene.face(f).object).collect();
    objects.sort();
    objects.dedup();
    for o in objects {
        let obj = scene.object(o);
        if !obj.culls_back_faces() {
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
