//! Drags (the paper's Section 4, moving objects with extremal shadows). Instead of deleting
//! the dragged object's nodes from each tree, a drag keeps, for each receiver it touches, a
//! base: the receiver's tree with every *other* occluder merged, its mesh and the values of its
//! vertices (built once, on the first frame that touches the receiver). Each frame clones the
//! base and merges only the object's extremal shadows, which thus always sit at the leaves, as
//! the paper observes they do after the first frame; the cells the merge leaves alone keep the
//! base's triangles and values.

use std::collections::HashMap;
use std::sync::Arc;
use std::time::{Duration, Instant};

use super::receiver::{DragBase, Extremal, Job, Partial, Prefix, ReceiverBuild, contact_faces};
use super::stats::PhaseTimes;
use super::{LightMesh, run_jobs};
use crate::geom::tolerances::DRAG_REFINE_MIN_EDGE;
use crate::illum::ValueCache;
use crate::illum::refine::RefineOptions;
use crate::model::{FaceId, ObjectId};
use crate::reference::exact::ExactReference;
use crate::scene::LightView;

/// A drag in progress: the dragged object and, for each receiver it touched, its base (shared:
/// a base does not change once built, so a copy of the mesh for a drag frame elsewhere costs
/// no copy of the bases).
#[derive(Clone)]
pub(crate) struct DragState {
    pub object: ObjectId,
    pub bases: HashMap<FaceId, Arc<DragBase>>,
}

impl DragState {
    /// The drag as a full update reads it: the object and the bases that hold a prefix (a
    /// release starts from those; the rest only drag frames read).
    pub(super) fn prefixes_only(&self) -> DragState {
        DragState {
            object: self.object,
            bases: self
                .bases
                .iter()
                .filter(|(_, b)| b.prefix.is_some())
                .map(|(&f, b)| (f, Arc::clone(b)))
                .collect(),
        }
    }
}

impl LightMesh {
    /// The drag bookkeeping of an update of `x`: a full update (a release) or the move of
    /// another object ends the drag in progress, an extremal one starts a drag of `x` if none
    /// is under way. Returns the drag a release of `x` ends (its bases hold the prefixes the
    /// release starts from).
    pub(super) fn start_or_end_drag(&mut self, x: ObjectId, full: bool) -> Option<DragState> {
        let ends = full || self.drag.as_ref().is_some_and(|d| d.object != x);
        let mut released = None;
        if ends && let Some(d) = self.drag.take() {
            if d.object != x {
                // Another object is dragged (or moved) while this one was never released:
                // values its drag frames left behind go (the receivers it touched keep
                // extremal detail until the next full update).
                for &r in &self.provisional {
                    self.caches[r.0 as usize].forget(d.object);
                }
            } else if self.drag_reuse {
                released = Some(d);
            }
        }
        if !full && self.drag.is_none() {
            self.drag = Some(DragState {
                object: x,
                bases: Default::default(),
            });
        }
        released
    }

    /// Gets a drag of `x` ready before it moves: the drag starts (ending another's, as its
    /// first frame would) and the bases of the receivers it shadows or may shadow are built,
    /// so that its first frame finds them. Its frames then give what they give without this,
    /// bit for bit (a base does not depend on where `x` is). Returns the time it took.
    pub(crate) fn prepare_drag(&mut self, scene: &LightView<'_>, x: ObjectId) -> Duration {
        if scene.object(x).removed || self.drag.as_ref().is_some_and(|d| d.object == x) {
            return Duration::ZERO;
        }
        self.grow_to(scene.faces().len());
        let is_x = |f: FaceId| scene.face(f).object == x;
        let mut affected = self.shadowed_by(scene, x);
        affected.extend(
            (0..self.candidates.len() as u32)
                .map(FaceId)
                .filter(|g| self.candidates[g.0 as usize].iter().any(|&o| is_x(o))),
        );
        affected.sort();
        affected.dedup();
        let _ = self.start_or_end_drag(x, false);
        let reference = ExactReference::of_light(*scene).with_evaluation(self.opts.evaluation);
        self.build_missing_bases(scene, &reference, &affected)
    }

    /// The tolerance (absolute) and options a drag refines its bases, and its frames the
    /// dragged object's shadows, to: none where the mesh is not refined, its bases are kept
    /// unrefined (`DmOptions::drag_refined`) or every shadow is extremal.
    pub(super) fn drag_refinement(&self) -> Option<(f64, RefineOptions)> {
        match (self.refine_tolerance, self.opts.refine) {
            (Some(tol), Some(ropts)) if self.opts.drag_refined && !self.extremal_only => {
                Some((tol, ropts))
            }
            _ => None,
        }
    }

    /// Builds the bases of the receivers among `affected` that the drag meets for the first
    /// time (in parallel when the mesh is built so); returns the time it took.
    pub(super) fn build_missing_bases(
        &mut self,
        scene: &LightView<'_>,
        reference: &ExactReference,
        affected: &[FaceId],
    ) -> Duration {
        let refine_base = self.drag_refinement();
        let Some(drag) = self.drag.as_mut() else {
            return Duration::ZERO;
        };
        let x = drag.object;
        let is_x = |f: FaceId| scene.face(f).object == x;
        let missing: Vec<FaceId> = affected
            .iter()
            .copied()
            .filter(|&r| !is_x(r) && scene.receives(r) && !drag.bases.contains_key(&r))
            .collect();
        let extremal = if self.extremal_only {
            Extremal::All
        } else {
            Extremal::None
        };
        let ctx = ReceiverBuild::new(
            scene,
            reference,
            (&self.tol, &self.candidates),
            &self.opts,
            extremal,
        )
        .with_drag(self.drag_reuse, refine_base);
        let t = Instant::now();
        let jobs: Vec<(FaceId, ValueCache)> = missing
            .iter()
            .map(|&r| (r, std::mem::take(&mut self.caches[r.0 as usize])))
            .collect();
        let built = run_jobs(self.opts.parallel, jobs, |contacts, (rid, cache)| {
            let (base, cache) = ctx.drag_base(rid, x, contacts, cache);
            (rid, base, cache)
        });
        for (r, base, cache) in built {
            self.caches[r.0 as usize] = cache;
            drag.bases.insert(r, Arc::new(base));
        }
        t.elapsed()
    }
}

impl ReceiverBuild<'_> {
    /// The base of receiver `rid` for a drag of `x`: its tree from every candidate but `x`'s
    /// faces (and the prefix on the way, before `x`'s first face), the contacts of the others,
    /// its mesh and vertex values.
    fn drag_base(
        &self,
        rid: FaceId,
        x: ObjectId,
        contacts: &mut Vec<FaceId>,
        mut cache: ValueCache,
    ) -> (DragBase, ValueCache) {
        let scene = self.scene;
        let is_x = |f: FaceId| scene.face(f).object == x;
        let all = self.candidates(rid);
        let cand: Vec<FaceId> = all.iter().copied().filter(|&o| !is_x(o)).collect();
        contact_faces(scene, rid, all, contacts);
        let mut merged = Vec::new();
        let mut times = PhaseTimes::default();
        let others: Vec<FaceId> = contacts.iter().copied().filter(|&o| !is_x(o)).collect();
        let (dm, prefix) = if self.arranged {
            // A release rebuilds the receiver: arranging is cheap, and a rebuild's own steps.
            let dm = self.arranged_tree(rid, &cand, &others, &mut merged, &mut times);
            (dm, None)
        } else {
            let mut dm = self.empty_tree(rid);
            let xmin = first_face(scene, x);
            let split = cand.partition_point(|&o| o < xmin);
            self.merge_occluders(&mut dm, &cand[..split], &mut merged, &mut times);
            let prefix = Prefix {
                dm: dm.clone(),
                merged: merged.clone(),
            };
            self.merge_occluders(&mut dm, &cand[split..], &mut merged, &mut times);
            self.add_contact_faces(&mut dm, others.into_iter(), &mut times);
            (dm, Some(prefix))
        };
        cache.begin(Some(x));
        let mut p = self.finish(dm, None, merged, times, cache);
        if let Some((tol, ropts)) = self.refine_base {
            p = self.refined_base(p, tol, &ropts);
        }
        let base = DragBase {
            dm: p.result.dm,
            merged: p.result.occluders,
            mesh: p.result.mesh,
            prefix,
        };
        (base, p.cache)
    }

    /// A drag base `p` refined to `tol`, its refined triangles made its cells (each with the
    /// occluders and values of the cell it lies in): a drag frame merges the dragged object's
    /// shadows into those, so the cells they leave alone keep the refinement. `p` as it is if
    /// its cells are not an arrangement's triangles (a receiver that fell back to the tree).
    fn refined_base(&self, mut p: Partial, tol: f64, ropts: &RefineOptions) -> Partial {
        if !p.result.dm.is_flat() {
            return p;
        }
        let t = Instant::now();
        // Refined apart: a base whose refined triangles cannot be its cells keeps its own
        // mesh, which matches its cells.
        let mut mesh = p.result.mesh.clone();
        crate::illum::refine::refine_cached(
            &p.result.dm,
            &mut mesh,
            self.reference,
            tol,
            ropts,
            Some(&mut p.cache),
            self.parallel,
            None,
        );
        p.times.refine += t.elapsed();
        match p
            .result
            .dm
            .with_cells_of(&mesh.positions, &mesh.triangles, &mesh.tri_cell)
        {
            Some(dm) => self.finish(dm, None, p.result.occluders, p.times, p.cache),
            None => p,
        }
    }

    /// A frame of `drag` on receiver `rid` (which has a base): the base with the dragged
    /// object's shadows merged (at the leaves), or the receiver as it is when the object
    /// neither shadows nor touches it, now or in the mesh it shows (`shows_x`). With drag
    /// reuse on, the cells the shadows leave alone keep the base's triangles and values.
    pub(super) fn drag_frame(
        &self,
        drag: &DragState,
        rid: FaceId,
        shows_x: bool,
        contacts: &mut Vec<FaceId>,
        cache: ValueCache,
    ) -> Job {
        let (scene, x, base) = (self.scene, drag.object, &*drag.bases[&rid]);
        let all = self.candidates(rid);
        let is_x = |f: FaceId| scene.face(f).object == x;
        let mut times = PhaseTimes::default();
        let hull = self.light_hull(rid);
        let shadows: Vec<_> = all
            .iter()
            .copied()
            .filter(|&o| is_x(o))
            .filter_map(|o| {
                self.shadow_of(rid, &base.dm.frame, &hull, o, &mut times)
                    .map(|s| (o, s))
            })
            .collect();
        contact_faces(scene, rid, all, contacts);
        let touching = contacts.iter().any(|&o| is_x(o));
        if shadows.is_empty() && !touching && !shows_x {
            return Job::Kept(cache);
        }
        let mut dm = base.dm.clone_with_room(256 + base.dm.dcel.cell_count() / 2);
        dm.dcel.start_log();
        let mut occluders = base.merged.clone();
        for (o, shadow) in &shadows {
            self.merge_shadow(&mut dm, *o, shadow, &mut occluders, &mut times);
        }
        let merged_x: Vec<FaceId> = shadows.iter().map(|(o, _)| *o).collect();
        self.merge_solid_umbrae(&mut dm, &merged_x, &mut times);
        let own = contacts.iter().copied().filter(|&o| is_x(o));
        self.add_contact_faces(&mut dm, own, &mut times);
        occluders.sort();
        let base = self.drag_reuse.then_some(base);
        let mut p = self.finish(dm, base, occluders, times, cache);
        if let Some((tol, ropts)) = self.refine_base.filter(|_| !shadows.is_empty()) {
            // Where the dragged object's shadows lie, refined as a build refines but to edges
            // DRAG_REFINE_MIN_EDGE times as long (its other cells keep the base's refinement).
            let t = Instant::now();
            let opts = RefineOptions {
                min_edge_rel: ropts.min_edge_rel * DRAG_REFINE_MIN_EDGE,
                ..ropts
            };
            let st = crate::illum::refine::refine_cached(
                &p.result.dm,
                &mut p.result.mesh,
                self.reference,
                tol,
                &opts,
                Some(&mut p.cache),
                self.parallel,
                Some(x),
            );
            p.probes += st.probes;
            p.times.refine += t.elapsed();
        }
        Job::Built(Box::new(p))
    }
}

/// The first face of object `x` (the faces of an object are consecutive): in the canonical
/// order, the candidates before it do not depend on `x`.
pub(super) fn first_face(scene: &LightView<'_>, x: ObjectId) -> FaceId {
    scene.object(x).face_ids().min().unwrap_or(FaceId(u32::MAX))
}

#[cfg(test)]
mod tests {
    use crate::dm::{Detail, DiscontinuityMesh, DmOptions};
    use crate::model::desc::ObjectDesc;
    use crate::scene::Scene;
    use glam::{DAffine3, DVec3};

    /// A floor with boxes standing on it and a plate and a table over it, under a square
    /// light: shadows that overlap, contacts, and a second layer of occluders.
    fn scene() -> Scene {
        let v = DVec3::new;
        let mut objects = vec![
            ObjectDesc::cuboid("plate", v(-2.2, 1.1, -0.4), v(-1.2, 1.18, 0.6)),
            ObjectDesc::cuboid("top", v(0.4, 0.9, -1.8), v(1.8, 0.95, -0.6)),
        ];
        for (i, (x, z)) in [(-1.0, -1.5), (0.5, 0.5), (1.6, 1.2), (-0.6, 1.6)]
            .iter()
            .enumerate()
        {
            let h = 0.3 + 0.15 * i as f64;
            objects.push(ObjectDesc::cuboid(
                format!("box{i}"),
                v(*x, 0.0, *z),
                v(x + 0.5, h, z + 0.4),
            ));
        }
        for (i, (x, z)) in [(0.45, -1.75), (1.7, -1.75), (0.45, -0.7), (1.7, -0.7)]
            .iter()
            .enumerate()
        {
            objects.push(ObjectDesc::cuboid(
                format!("leg{i}"),
                v(*x, 0.0, *z),
                v(x + 0.05, 0.9, z + 0.05),
            ));
        }
        Scene::under_square_light(objects, 0.6)
    }

    /// A drag frame keeps the triangles and vertex values of the cells the dragged object's
    /// shadows leave alone: the mesh must be the one a frame that triangulates and illuminates
    /// every touched receiver whole makes, bit for bit, frame after frame, across a release, a
    /// second drag and a drag of another object.
    #[test]
    fn drag_frames_that_keep_the_untouched_cells_equal_frames_that_redo_everything() {
        let scene0 = scene();
        let dm0 = DiscontinuityMesh::build(&scene0, DmOptions::default());
        let mut runs = Vec::new();
        for reuse in [true, false] {
            let (mut scene, mut dm) = (scene0.clone(), dm0.clone());
            dm.set_drag_reuse(reuse);
            let mut hashes = Vec::new();
            for (i, object) in ["box1", "box1", "plate"].into_iter().enumerate() {
                let id = scene.object_by_name(object).unwrap();
                for k in 1..=4 {
                    let d = DVec3::new(0.03, 0.0, -0.02) * (k + 4 * i) as f64;
                    scene
                        .try_set_transform(id, DAffine3::from_translation(d))
                        .unwrap();
                    dm.update_object(&scene, id, Detail::Extremal);
                    hashes.push(dm.content_hash());
                }
                // The first drag is released; the second is left for the third to end.
                if i == 0 {
                    dm.update_object(&scene, id, Detail::Full);
                    hashes.push(dm.content_hash());
                }
            }
            for r in dm.receivers() {
                r.sanity_check();
            }
            runs.push(hashes);
        }
        assert_eq!(runs[0], runs[1], "frames differ");
        let distinct: std::collections::HashSet<_> = runs[0].iter().collect();
        assert!(distinct.len() > 8, "the drags changed the mesh");
    }
}
