//! The incremental update (the paper's Section 4): after an object moved, it leaves the tiling
//! cube and comes back at its new place, the receivers it touches (those it shadowed, those it
//! may shadow now, its own faces) are rebuilt from their candidates, drag frames from their
//! bases and releases from their prefixes, and the full updates refined.

use std::time::Instant;

use glam::DVec3;

use super::receiver::{Extremal, Job, Prefix, ReceiverBuild};
use super::stats::UpdateStats;
use super::{Detail, LightMesh, release, run_jobs};
use crate::illum::ValueCache;
use crate::model::{FaceId, ObjectId};
use crate::reference::exact::ExactReference;
use crate::scene::LightView;

impl LightMesh {
    /// Brings the mesh up to date after object `x` moved (its faces in `scene` are at their new
    /// place): the object leaves the tiling cube and comes back at its new place, and every
    /// receiver it shadowed before or shadows now, and its own faces, get their DM-trees
    /// rebuilt from their candidate occluders. With [`Detail::Extremal`] the object's shadows
    /// carry only their extremal boundaries and the receivers it touches are not refined;
    /// [`Detail::Full`] gives exactly what a build from scratch of the same scene would.
    pub(crate) fn update_object(
        &mut self,
        scene: &LightView<'_>,
        x: ObjectId,
        detail: Detail,
    ) -> UpdateStats {
        let start = Instant::now();
        let full = detail == Detail::Full;
        self.grow_to(scene.faces().len());
        // 1. Re-tile the object (one that leaves the cube's box makes it a rebuild).
        if !scene.object(x).removed && !self.cube_holds(scene, x) {
            return self.rebuild(scene);
        }
        let touched = self.retile(scene, x);
        // 2. The receivers it touches.
        let affected = self.affected_receivers(scene, x, &touched, full);
        // 3. Bases for the receivers a drag meets for the first time; a release's prefixes.
        let reference = ExactReference::of_light(*scene).with_evaluation(self.opts.evaluation);
        let released = self.start_or_end_drag(x, full);
        let bases = self.build_missing_bases(scene, &reference, &affected);
        // 4. The receiver jobs, 5. applied.
        let jobs = self.take_jobs(scene, x, &affected, release::prefixes(released));
        let parts = self.run_receiver_jobs(scene, &reference, x, detail, jobs);
        let mut stats = self.apply(parts);
        stats.bases = bases;
        // 6. Refinement (full detail), relative to the brightest vertex of the scene as it is
        // now: the rebuilt receivers, and any other refined more coarsely than that asks.
        if let (true, Some(ropts), Some(_)) = (full, self.opts.refine, self.refine_tolerance) {
            let t = Instant::now();
            for (f, st, _) in self.refine_pass(&reference, &ropts, None) {
                stats.probes += st.probes;
                stats.changed.push(f);
            }
            stats.changed.sort();
            stats.changed.dedup();
            stats.times.refine = t.elapsed();
        }
        self.end_passes(&affected, full);
        stats.time = start.elapsed();
        stats.times.total = stats.time;
        stats
    }

    /// Whether object `x` lies within the tiling cube (which spans where the scene was when
    /// built).
    fn cube_holds(&self, scene: &LightView<'_>, x: ObjectId) -> bool {
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for f in scene.object(x).face_ids() {
            let (a, b) = crate::geom::polygon::bounds(&scene.face(f).vertices);
            lo = lo.min(a);
            hi = hi.max(b);
        }
        self.cube.contains(lo, hi)
    }

    /// Takes `x`'s faces out of the tiling cube and scans them in again at their new place;
    /// the candidates between them and every face they share cells with, before or now, are
    /// updated both ways (the ordering BSP is not needed for these pairs: testing both
    /// directions loses nothing, and the shadow volumes reject the wrong one). Returns the
    /// faces whose cells the object left or entered.
    fn retile(&mut self, scene: &LightView<'_>, x: ObjectId) -> Vec<FaceId> {
        let eps = self.tol.eps3;
        let xfaces: Vec<FaceId> = scene.object(x).face_ids().collect();
        let mut touched: Vec<FaceId> = Vec::new();
        for &f in &xfaces {
            touched.extend(self.cube.faces_sharing_cells(f));
            self.cube.rescan(scene, f);
            touched.extend(self.cube.faces_sharing_cells(f));
        }
        touched.sort();
        touched.dedup();
        let is_x = |f: FaceId| scene.face(f).object == x;
        let takes = |f: FaceId| crate::order::bsp::takes_part(scene, scene.face(f), eps);
        for &g in &touched {
            if is_x(g) {
                continue;
            }
            let c = &mut self.candidates[g.0 as usize];
            c.retain(|&f| !is_x(f));
            for &f in &xfaces {
                if takes(f) && self.cube.overlap(f, g) {
                    c.push(f);
                }
            }
            c.sort();
        }
        for &f in &xfaces {
            let mut c: Vec<FaceId> = self
                .cube
                .faces_sharing_cells(f)
                .into_iter()
                .filter(|&g| g != f && takes(g))
                .collect();
            c.sort();
            c.dedup();
            self.candidates[f.0 as usize] = c;
        }
        touched
    }

    /// The receivers to rebuild: those `x` shadowed, those it may shadow now, its own faces,
    /// and on a full update everything a drag left in extremal detail (which an extremal one
    /// records).
    fn affected_receivers(
        &mut self,
        scene: &LightView<'_>,
        x: ObjectId,
        touched: &[FaceId],
        full: bool,
    ) -> Vec<FaceId> {
        let is_x = |f: FaceId| scene.face(f).object == x;
        let mut affected = self.shadowed_by(scene, x);
        let candidates = &self.candidates;
        affected.extend(
            touched
                .iter()
                .copied()
                .filter(|&g| candidates[g.0 as usize].iter().any(|&o| is_x(o))),
        );
        affected.extend(scene.object(x).face_ids());
        if full {
            affected.append(&mut self.provisional);
        }
        affected.sort();
        affected.dedup();
        if !full {
            self.provisional.extend(affected.iter().copied());
            self.provisional.sort();
            self.provisional.dedup();
        }
        affected
    }

    /// One job per affected receiver, with its value cache (a pass begun in which `x` moved;
    /// `x`'s own faces moved, so their values, in their own frames, are all stale) and the
    /// prefix a release starts it from.
    fn take_jobs(
        &mut self,
        scene: &LightView<'_>,
        x: ObjectId,
        affected: &[FaceId],
        mut prefixes: std::collections::HashMap<FaceId, Prefix>,
    ) -> Vec<(FaceId, ValueCache, Option<Prefix>)> {
        for f in scene.object(x).face_ids() {
            self.caches[f.0 as usize] = ValueCache::new();
        }
        affected
            .iter()
            .map(|&r| {
                let mut c = std::mem::take(&mut self.caches[r.0 as usize]);
                c.begin(Some(x));
                (r, c, prefixes.remove(&r))
            })
            .collect()
    }

    /// Runs the jobs: a receiver that no longer receives is dropped, a drag frame builds from
    /// the receiver's base, a release from its prefix, anything else from scratch.
    fn run_receiver_jobs(
        &self,
        scene: &LightView<'_>,
        reference: &ExactReference,
        x: ObjectId,
        detail: Detail,
        jobs: Vec<(FaceId, ValueCache, Option<Prefix>)>,
    ) -> Vec<(FaceId, Job)> {
        let extremal = if self.extremal_only {
            Extremal::All
        } else if detail == Detail::Extremal {
            Extremal::Object(x)
        } else {
            Extremal::None
        };
        // A drag frame refines where the object's shadows lie (see `drag_frame`).
        let refine_base = self
            .drag_refinement()
            .filter(|_| detail == Detail::Extremal);
        let ctx = ReceiverBuild::new(
            scene,
            reference,
            (&self.tol, &self.candidates),
            &self.opts,
            extremal,
        )
        .with_drag(self.drag_reuse, refine_base);
        let drag = self.drag.as_ref();
        // Whether the receiver's mesh as it stands holds a shadow of the object.
        let shows_x = |rid: FaceId| {
            self.receiver(rid)
                .is_some_and(|r| r.occluders.iter().any(|&o| scene.face(o).object == x))
        };
        run_jobs(
            self.opts.parallel,
            jobs,
            |contacts, (rid, cache, prefix)| {
                let job = if !scene.receives(rid) {
                    Job::Dropped
                } else if let Some(d) = drag.filter(|d| d.bases.contains_key(&rid)) {
                    ctx.drag_frame(d, rid, shows_x(rid), contacts, cache)
                } else if let Some(p) = prefix {
                    Job::Built(Box::new(ctx.release(rid, x, p, contacts, cache)))
                } else {
                    Job::Built(Box::new(ctx.build(rid, contacts, cache)))
                };
                (rid, job)
            },
        )
    }

    /// Puts the jobs' results in place: rebuilt receivers replace theirs, new ones are added,
    /// those that no longer receive are dropped; caches go back.
    fn apply(&mut self, parts: Vec<(FaceId, Job)>) -> UpdateStats {
        let mut stats = UpdateStats::default();
        for (rid, job) in parts {
            let slot = self.by_face[rid.0 as usize];
            let p = match job {
                Job::Kept(cache) => {
                    self.caches[rid.0 as usize] = cache;
                    continue;
                }
                Job::Dropped => None,
                Job::Built(mut p) => {
                    self.caches[rid.0 as usize] = std::mem::take(&mut p.cache);
                    stats.times.accumulate(&p.times);
                    stats.probes += p.probes;
                    Some(*p)
                }
            };
            match (slot, p) {
                (Some(i), Some(p)) => {
                    stats.vertices_relit += p.illum.computed;
                    self.receivers[i as usize] = p.result;
                }
                (None, Some(p)) => {
                    stats.vertices_relit += p.illum.computed;
                    self.by_face[rid.0 as usize] = Some(self.receivers.len() as u32);
                    self.receivers.push(p.result);
                }
                (Some(i), None) => {
                    // No longer receives: drop it (swap-remove and fix the moved entry).
                    let i = i as usize;
                    self.receivers.swap_remove(i);
                    self.by_face[rid.0 as usize] = None;
                    if i < self.receivers.len() {
                        let moved = self.receivers[i].dm.face;
                        self.by_face[moved.0 as usize] = Some(i as u32);
                    }
                }
                (None, None) => {}
            }
            stats.changed.push(rid);
            stats.receivers_rebuilt += 1;
        }
        stats
    }

    /// The passes end: a full one keeps what the meshes use now; a drag frame also what the
    /// release will want back.
    fn end_passes(&mut self, affected: &[FaceId], full: bool) {
        for &r in affected {
            let c = &mut self.caches[r.0 as usize];
            if full {
                c.end();
            } else {
                c.end_partial();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::dm::{Detail, DiscontinuityMesh, DmOptions};
    use crate::model::desc::ObjectDesc;
    use crate::model::{FaceId, ObjectId};
    use crate::scene::Scene;
    use glam::{DAffine3, DVec3};

    /// A floor with a plate over its left half, a box standing on its right, and a second
    /// floor far away that nothing shadows.
    fn scene() -> Scene {
        let far = ObjectDesc::quad(
            "far floor",
            [
                DVec3::new(20.0, 0.0, 2.0),
                DVec3::new(24.0, 0.0, 2.0),
                DVec3::new(24.0, 0.0, -2.0),
                DVec3::new(20.0, 0.0, -2.0),
            ],
        );
        let plate = ObjectDesc::cuboid(
            "plate",
            DVec3::new(-2.0, 1.0, -1.0),
            DVec3::new(-0.5, 1.1, 1.0),
        );
        let cube = ObjectDesc::cuboid("box", DVec3::new(1.0, 0.0, -0.5), DVec3::new(2.0, 0.8, 0.5));
        Scene::under_square_light(vec![plate, cube, far], 0.5)
    }

    fn moved(scene: &mut Scene, x: ObjectId, by: DVec3) {
        let t = DAffine3::from_translation(by) * scene.object(x).transform;
        scene.try_set_transform(x, t).unwrap();
    }

    /// The largest difference between two meshes' values over a grid of the floor.
    fn differ(a: &DiscontinuityMesh, b: &DiscontinuityMesh) -> f64 {
        let mut worst: f64 = 0.0;
        for i in 0..=40 {
            for j in 0..=40 {
                let x = DVec3::new(-2.95 + 0.1475 * i as f64, 0.0, -2.95 + 0.1475 * j as f64);
                let d = a.irradiance_at(FaceId(0), x) - b.irradiance_at(FaceId(0), x);
                worst = worst.max(d.abs());
            }
        }
        worst
    }

    /// Section 4's contract: a full update gives the mesh a build of the moved scene gives
    /// (the same cells, the same values to rounding), and so does a drag (extremal frames,
    /// its receivers left unrefined meanwhile) released.
    #[test]
    fn a_full_update_and_a_released_drag_give_the_build() {
        let mut scene = scene();
        let plate = scene.object_by_name("plate").unwrap();
        let mut dm = DiscontinuityMesh::build(&scene, DmOptions::unrefined());
        moved(&mut scene, plate, DVec3::new(0.3, 0.0, 0.2));
        dm.update_object(&scene, plate, Detail::Full);
        let fresh = DiscontinuityMesh::build(&scene, DmOptions::unrefined());
        assert!(differ(&dm, &fresh) <= 1e-12);
        assert_eq!(dm.counts().cells, fresh.counts().cells);
        let mut refined = DiscontinuityMesh::build(&scene, DmOptions::default());
        for _ in 0..5 {
            moved(&mut scene, plate, DVec3::new(0.1, 0.0, -0.05));
            refined.update_object(&scene, plate, Detail::Extremal);
        }
        assert!(refined.provisional_receivers() > 0);
        refined.update_object(&scene, plate, Detail::Full);
        assert_eq!(refined.provisional_receivers(), 0);
        let fresh = DiscontinuityMesh::build(&scene, DmOptions::default());
        // Refined meshes depend on the order they were refined in: the same to the
        // refinement's tolerance.
        let tol = fresh.refine_tolerance().unwrap();
        assert!(
            differ(&refined, &fresh) <= 2.0 * tol,
            "{} vs {tol}",
            differ(&refined, &fresh)
        );
    }

    /// A drag frame rebuilds only the receivers the object shadowed or shadows now: the far
    /// floor's mesh is the same object before and after.
    #[test]
    fn a_drag_frame_leaves_the_receivers_it_misses_alone() {
        let mut scene = scene();
        let plate = scene.object_by_name("plate").unwrap();
        let far = scene
            .object(scene.object_by_name("far floor").unwrap())
            .first_face;
        let mut dm = DiscontinuityMesh::build(&scene, DmOptions::default());
        let before = dm.receiver(FaceId(far)).unwrap().clone();
        moved(&mut scene, plate, DVec3::new(0.2, 0.0, 0.0));
        let stats = dm.update_object(&scene, plate, Detail::Extremal);
        let after = dm.receiver(FaceId(far)).unwrap();
        assert_eq!(before.triangles(), after.triangles());
        assert_eq!(before.corner_values(), after.corner_values());
        assert!(
            stats.receivers_rebuilt >= 1,
            "the floor under the plate is rebuilt"
        );
    }

    /// A build's counts add up over its receivers.
    #[test]
    fn a_build_counts_what_it_built() {
        let scene = scene();
        let dm = DiscontinuityMesh::build(&scene, DmOptions::default());
        let s = dm.counts();
        assert_eq!(s.receivers, dm.receivers().count());
        assert_eq!(s.receivers, scene.receivers().count());
        let cells: usize = dm.receivers().map(|r| r.cell_count()).sum();
        let triangles: usize = dm.receivers().map(|r| r.triangles().len()).sum();
        assert_eq!((s.cells, s.triangles), (cells, triangles));
    }
}
