//! One receiver's discontinuity mesh from its candidate occluders (Section 3.3): each
//! occluder's shadow volumes traced on the receiver, its single DM-tree, the merge into the
//! receiver's total tree, the contact edges, then the cells triangulated and their vertices
//! illuminated (Section 3.4). The static build, the incremental update, the drag and the
//! release all build receivers through [`ReceiverBuild`].

use super::receiver_result::ReceiverResult;
use super::stats::PhaseTimes;
use crate::cells::arrangement::arrange;
use crate::cells::dm_tree::ReceiverDm;
use crate::cells::parts::Piece;
use crate::cells::single::SingleTree;
use crate::geom::poly2d;
use crate::geom::tolerances::ShadowTolerances;
use crate::illum::{IllumStats, ValueCache};
use crate::mesh::triangles::ReceiverMesh;
use crate::model::{FaceId, ObjectId};
use crate::order::bsp::{LightSide, light_side};
use crate::reference::exact::ExactReference;
use crate::scene::LightView;
use crate::volumes::frame::ReceiverFrame;
use crate::volumes::light_hull::LightHull;
use crate::volumes::shadow::{
    EdgeKind, SingleShadow, Surroundings, contact_segments, single_shadow,
};
use crate::volumes::solid::solid_umbra;
use std::time::Instant;

/// A receiver built, with what building it cost and the values it computed.
pub(crate) struct Partial {
    pub result: ReceiverResult,
    pub cache: ValueCache,
    pub times: PhaseTimes,
    /// Of which shadowing it.
    pub interacting: usize,
    pub illum: IllumStats,
    /// Refinement probes computed for it (a drag frame's refinement of the dragged object's
    /// shadows; a full update's refinement pass counts its own).
    pub probes: usize,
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

/// Fewest candidate occluders of one receiver worth sharing out to several threads.
const PARALLEL_OCCLUDERS: usize = 64;

/// The shadows a receiver's dark test computed (`None`: the face shadows nothing), by face,
/// for the build to take instead of computing them again.
type Known = Vec<(FaceId, Option<SingleShadow>)>;

/// How many of the largest faces shadowing a receiver are tried for an umbra over all of it
/// before its other shadows are built ([`ReceiverBuild::dark_under_face`]).
const DARK_FACES_TRIED: usize = 3;

/// What every receiver built in one pass shares: the scene, the exact values' source, the
/// tolerances, every face's candidate occluders (sorted: the canonical order), whose shadows
/// are extremal, and whether drag frames reuse their bases' cells.
pub(crate) struct ReceiverBuild<'a> {
    pub scene: &'a LightView<'a>,
    pub reference: &'a ExactReference<'a>,
    pub tol: &'a ShadowTolerances,
    pub candidates: &'a [Vec<FaceId>],
    pub extremal: Extremal,
    pub drag_reuse: bool,
    /// A static build's progress (its cancel flag stops merging).
    pub progress: Option<&'a super::BuildProgress>,
    /// Receivers are built as the arrangement of their shadows' segments (else as the
    /// paper's DM-tree).
    pub arranged: bool,
    /// A receiver's vertex values are computed on every thread (receivers are built on
    /// every thread too; one big receiver is most of a scaled scene's work).
    pub parallel: bool,
    /// A drag's bases are refined to this tolerance (absolute) and these options, so that
    /// the shadows other than the dragged object's keep their refinement while it moves; a
    /// drag frame refines the cells its shadows cut with them (edges
    /// [`DRAG_REFINE_MIN_EDGE`](crate::geom::tolerances::DRAG_REFINE_MIN_EDGE) times as long).
    pub refine_base: Option<(f64, crate::illum::refine::RefineOptions)>,
}

impl<'a> ReceiverBuild<'a> {
    /// Builds receivers of `scene` from `candidates` as `opts` say: every shadow in full
    /// (`extremal`), drag frames reusing what they can, no progress watched, bases unrefined;
    /// callers change what differs.
    pub(super) fn new(
        scene: &'a LightView<'a>,
        reference: &'a ExactReference<'a>,
        (tol, candidates): (&'a ShadowTolerances, &'a [Vec<FaceId>]),
        opts: &super::DmOptions,
        extremal: Extremal,
    ) -> ReceiverBuild<'a> {
        ReceiverBuild {
            scene,
            reference,
            tol,
            candidates,
            extremal,
            drag_reuse: true,
            progress: None,
            arranged: opts.structure == super::Structure::Arrangement,
            parallel: opts.parallel,
            refine_base: None,
        }
    }
}

impl ReceiverBuild<'_> {
    /// These builds with drag frames reusing what they can (`drag_reuse`) and a drag's bases
    /// refined to `refine_base`.
    pub(super) fn with_drag(
        self,
        drag_reuse: bool,
        refine_base: Option<(f64, crate::illum::refine::RefineOptions)>,
    ) -> Self {
        ReceiverBuild {
            drag_reuse,
            refine_base,
            ..self
        }
    }

    /// The receiver's tree with no shadows yet.
    pub(super) fn empty_tree(&self, rid: FaceId) -> ReceiverDm {
        ReceiverDm::new(
            rid,
            ReceiverFrame::new(self.scene.face(rid)),
            &self.scene.light().plane,
            self.tol.eps2,
            self.scene.tolerances().cell_min_area_rel,
        )
    }

    /// The candidate occluders of face `f`, in the canonical order.
    pub(super) fn candidates(&self, f: FaceId) -> &[FaceId] {
        &self.candidates[f.0 as usize]
    }

    /// Builds receiver `rid` from its candidate occluders, in their order (`contacts`: a
    /// buffer).
    pub(super) fn build(
        &self,
        rid: FaceId,
        contacts: &mut Vec<FaceId>,
        cache: ValueCache,
    ) -> Partial {
        let start = Prefix {
            dm: self.empty_tree(rid),
            merged: Vec::new(),
        };
        self.build_from(rid, (0, start), contacts, cache)
    }

    /// As [`ReceiverBuild::build`], from `start.1`, the tree its first `start.0` candidates
    /// made: the rest are merged in order, then the contacts, so the result is the same.
    pub(super) fn build_from(
        &self,
        rid: FaceId,
        (done, start): (usize, Prefix),
        contacts: &mut Vec<FaceId>,
        cache: ValueCache,
    ) -> Partial {
        let cand = self.candidates(rid);
        let mut times = PhaseTimes::default();
        contact_faces(self.scene, rid, cand, contacts);
        if self.arranged {
            let mut merged = Vec::new();
            let dm = self.arranged_tree(rid, cand, contacts, &mut merged, &mut times);
            return self.finish(dm, None, merged, times, cache);
        }
        let Prefix { mut dm, mut merged } = start;
        self.merge_occluders(&mut dm, &cand[done..], &mut merged, &mut times);
        self.add_contact_faces(&mut dm, contacts.iter().copied(), &mut times);
        self.finish(dm, None, merged, times, cache)
    }

    /// Receiver `rid`'s tree as the arrangement of the shadows of `occluders` (in order; those
    /// whose penumbra meets it are appended to `merged`), its objects' solid umbrae and the
    /// contact edges of `contacts`; where the triangulation fails, the same shadows merged
    /// into the paper's tree.
    pub(super) fn arranged_tree(
        &self,
        rid: FaceId,
        occluders: &[FaceId],
        contacts: &[FaceId],
        merged: &mut Vec<FaceId>,
        times: &mut PhaseTimes,
    ) -> ReceiverDm {
        let scene = self.scene;
        let frame = ReceiverFrame::new(scene.face(rid));
        let tried = match self.dark_under_face(rid, &frame, occluders, merged, times) {
            Ok(dm) => return dm,
            Err(tried) => tried,
        };
        let (shadows, found) = self.shadows_of(rid, &frame, occluders, &tried, times);
        merged.extend(found);
        let t = Instant::now();
        let touching: Vec<(FaceId, Vec<crate::volumes::shadow::ShadowEdge>)> = contacts
            .iter()
            .map(|&o| {
                let face = scene.face(o);
                (o, contact_segments(&frame, &face.vertices, self.tol))
            })
            .filter(|(_, s)| !s.is_empty())
            .collect();
        let pieces: Vec<Piece> = shadows
            .iter()
            .map(|(shadow, object, solid)| Piece {
                shadow,
                object: *object,
                solid: *solid,
                face: scene.face(shadow.occluder),
            })
            .collect();
        let (light, min_area_rel) = (&scene.light().plane, scene.tolerances().cell_min_area_rel);
        let arranged = arrange(
            rid,
            frame,
            light,
            self.tol.eps2,
            min_area_rel,
            &pieces,
            &touching,
        );
        times.merge_dms += t.elapsed();
        arranged.unwrap_or_else(|| {
            let mut dm = self.empty_tree(rid);
            for (shadow, object, solid) in &shadows {
                let t = Instant::now();
                let tree = if *solid {
                    SingleTree::umbra_only(shadow)
                } else {
                    SingleTree::new(shadow, self.tol.eps2)
                };
                times.single_dm += t.elapsed();
                let t = Instant::now();
                dm.merge(shadow, &tree, *object);
                times.merge_dms += t.elapsed();
            }
            self.add_contact_faces(&mut dm, contacts.iter().copied(), times);
            dm
        })
    }

    /// Where the umbra of one of the few largest faces among `occluders` that shadow the
    /// receiver covers all of it, its mesh: that umbra alone, one dark region (every other
    /// shadow would lie in it and be cut away, at the cost of building it: under a light beside
    /// a building, 5,373 of `building_side`'s 5,975 receivers lie in the umbra of its core's
    /// face towards the light and hold 598,000 of its 605,165 interacting pairs). The faces
    /// are taken largest first among those whose shadow meets the receiver, so a candidate
    /// that shadows nothing (a looser broad phase after an update) changes nothing.
    fn dark_under_face(
        &self,
        rid: FaceId,
        frame: &ReceiverFrame,
        occluders: &[FaceId],
        merged: &mut Vec<FaceId>,
        times: &mut PhaseTimes,
    ) -> Result<ReceiverDm, Known> {
        let scene = self.scene;
        let (lo, hi) = poly2d::bounds(&frame.poly);
        let size = (hi - lo).length();
        let min_area_rel = scene.tolerances().cell_min_area_rel;
        let area = poly2d::signed_area(&frame.poly).abs();
        let mut order = occluders.to_vec();
        order.sort_by(|&a, &b| {
            let (da, db) = (scene.face(a).diameter, scene.face(b).diameter);
            db.total_cmp(&da).then(a.cmp(&b))
        });
        let hull = self.light_hull(rid);
        let mut known: Known = Vec::new();
        let mut tried = 0;
        for o in order {
            let Some(shadow) = self.shadow_of(rid, frame, &hull, o, times) else {
                known.push((o, None));
                continue;
            };
            let umbra = poly2d::signed_area(&shadow.umbra_poly).abs();
            if shadow.umbra_poly.len() >= 3 && area - umbra <= min_area_rel * size * size {
                let face = scene.face(o);
                let piece = Piece {
                    shadow: &shadow,
                    object: face.object,
                    solid: false,
                    face,
                };
                let t = Instant::now();
                let light = &scene.light().plane;
                let dm = arrange(
                    rid,
                    frame.clone(),
                    light,
                    self.tol.eps2,
                    min_area_rel,
                    &[piece],
                    &[],
                );
                times.merge_dms += t.elapsed();
                if let Some(dm) = dm {
                    merged.push(o);
                    return Ok(dm);
                }
            }
            known.push((o, Some(shadow)));
            tried += 1;
            if tried == DARK_FACES_TRIED {
                break;
            }
        }
        known.sort_unstable_by_key(|(f, _)| *f);
        Err(known)
    }

    /// The shadows on receiver `rid` (of `frame`) of those of `occluders` whose penumbra
    /// meets it (in order, with their objects; after each object's last face, its solid
    /// umbrae, marked `true`), and those occluders. Objects are shared out to every thread
    /// where the receiver has many candidates (the same shadows, in the same order).
    #[allow(clippy::type_complexity)]
    fn shadows_of(
        &self,
        rid: FaceId,
        frame: &ReceiverFrame,
        occluders: &[FaceId],
        known: &Known,
        times: &mut PhaseTimes,
    ) -> (Vec<(SingleShadow, ObjectId, bool)>, Vec<FaceId>) {
        let scene = self.scene;
        let hull = self.light_hull(rid);
        // Runs of one object's faces (the candidates are in face order).
        let runs: Vec<&[FaceId]> = occluders
            .chunk_by(|&a, &b| scene.face(a).object == scene.face(b).object)
            .collect();
        let one = |faces: &[FaceId]| {
            let mut times = PhaseTimes::default();
            let mut shadows = Vec::new();
            let mut found = Vec::new();
            if self.progress.is_some_and(|p| p.is_cancelled()) {
                return (shadows, found, times);
            }
            let object = scene.face(faces[0]).object;
            for &o in faces {
                let shadow = match known.binary_search_by_key(&o, |(f, _)| *f) {
                    Ok(i) => known[i].1.clone(),
                    Err(_) => self.shadow_of(rid, frame, &hull, o, &mut times),
                };
                if let Some(shadow) = shadow {
                    found.push(o);
                    shadows.push((shadow, object, false));
                }
            }
            if !found.is_empty() {
                for s in self.solid_umbrae(rid, frame, &found, &mut times) {
                    shadows.push((s, object, true));
                }
            }
            (shadows, found, times)
        };
        let parts: Vec<_> = if self.parallel && occluders.len() >= PARALLEL_OCCLUDERS {
            use rayon::prelude::*;
            runs.par_iter().map(|r| one(r)).collect()
        } else {
            runs.iter().map(|r| one(r)).collect()
        };
        let (mut shadows, mut found) = (Vec::new(), Vec::new());
        for (s, f, t) in parts {
            shadows.extend(s);
            found.extend(f);
            times.accumulate(&t);
        }
        (shadows, found)
    }

    /// Merges the shadows of those of `occluders` whose penumbra meets the receiver into
    /// `dm`, in order, appending them to `merged`.
    pub(super) fn merge_occluders(
        &self,
        dm: &mut ReceiverDm,
        occluders: &[FaceId],
        merged: &mut Vec<FaceId>,
        times: &mut PhaseTimes,
    ) {
        // The faces of one object are consecutive in the canonical order: after its last one,
        // the umbrae of its convex solids.
        let mut run: Vec<FaceId> = Vec::new();
        let hull = self.light_hull(dm.face);
        for (i, &o) in occluders.iter().enumerate() {
            if self.progress.is_some_and(|p| p.is_cancelled()) {
                return;
            }
            if let Some(shadow) = self.shadow_of(dm.face, &dm.frame, &hull, o, times) {
                self.merge_shadow(dm, o, &shadow, merged, times);
                run.push(o);
            }
            let object = self.scene.face(o).object;
            let last = occluders
                .get(i + 1)
                .is_none_or(|&n| self.scene.face(n).object != object);
            if last && !run.is_empty() {
                self.merge_solid_umbrae(dm, &run, times);
                run.clear();
            }
        }
    }

    /// Merges, for each convex solid with two faces or more among `faces` (merged faces of one
    /// object) and a face plane with all of the light outside it, its umbra (see
    /// [`solid_umbra`]).
    pub(super) fn merge_solid_umbrae(
        &self,
        dm: &mut ReceiverDm,
        faces: &[FaceId],
        times: &mut PhaseTimes,
    ) {
        let Some(&first) = faces.first() else {
            return;
        };
        let object = self.scene.face(first).object;
        for shadow in self.solid_umbrae(dm.face, &dm.frame, faces, times) {
            let t = Instant::now();
            let tree = SingleTree::umbra_only(&shadow);
            times.single_dm += t.elapsed();
            let t = Instant::now();
            dm.merge(&shadow, &tree, object);
            times.merge_dms += t.elapsed();
        }
    }

    /// The umbrae, on receiver `rid` (of `frame`), of each convex solid with two faces or more
    /// among `faces` (merged faces of one object) and a face plane with all of the light
    /// outside it (see [`solid_umbra`]).
    fn solid_umbrae(
        &self,
        rid: FaceId,
        frame: &ReceiverFrame,
        faces: &[FaceId],
        times: &mut PhaseTimes,
    ) -> Vec<SingleShadow> {
        let scene = self.scene;
        let receiver = scene.face(rid);
        let Some(&first) = faces.first() else {
            return Vec::new();
        };
        let object = scene.face(first).object;
        let ob = scene.object(object);
        let mut solids: Vec<u32> = faces.iter().filter_map(|&f| scene.face(f).solid).collect();
        solids.sort_unstable();
        solids.dedup();
        let mut out = Vec::new();
        for k in solids {
            let listed: Vec<FaceId> = faces
                .iter()
                .copied()
                .filter(|&f| scene.face(f).solid == Some(k))
                .collect();
            if listed.len() < 2 || (receiver.object == object && receiver.solid == Some(k)) {
                continue;
            }
            let t = Instant::now();
            let first = ob.first_face as usize;
            let faces_of = &scene.faces()[first..first + ob.face_count as usize];
            let members: Vec<usize> = (0..faces_of.len())
                .filter(|&i| faces_of[i].solid == Some(k))
                .collect();
            let light = scene.light();
            let umbra = solid_umbra(
                frame,
                &light.vertices,
                &light.plane,
                listed[0],
                faces_of,
                &members,
                self.tol,
            );
            times.make_svs += t.elapsed();
            out.extend(umbra);
        }
        out
    }

    /// The hull of the light and receiver `rid` (what [`ReceiverBuild::shadow_of`] tests a
    /// candidate against first).
    pub(super) fn light_hull(&self, rid: FaceId) -> LightHull {
        let light = &self.scene.light().vertices;
        LightHull::new(light, &self.scene.face(rid).vertices, self.tol.eps3)
    }

    /// The shadow of occluder `o` on receiver `rid` (of `frame`, in `hull`), if its penumbra
    /// meets it; only its extremal edges (and contacts) if its object's shadows are extremal.
    pub(super) fn shadow_of(
        &self,
        rid: FaceId,
        frame: &ReceiverFrame,
        hull: &LightHull,
        o: FaceId,
        times: &mut PhaseTimes,
    ) -> Option<SingleShadow> {
        let (scene, light) = (self.scene, self.scene.light());
        let face = scene.face(o);
        let receiver = scene.face(rid);
        if face.solid.is_some() && face.object == receiver.object && face.solid == receiver.solid {
            // A face of a convex solid hides nothing of the light from another of its faces
            // (rounding may stand it a hair in front of the receiver along their edge).
            return None;
        }
        let t = Instant::now();
        // Outside the hull of the light and the receiver, a face hides nothing.
        if !hull.may_meet(&face.vertices) {
            times.make_svs += t.elapsed();
            return None;
        }
        times.volumes_built += 1;
        // Smooth edges are left out only by the arrangement (the tree is the paper's).
        let around = self.arranged.then(|| surroundings(scene, o, rid));
        let shadow = single_shadow(
            frame,
            &light.vertices,
            &light.plane,
            o,
            &face.vertices,
            around.as_ref(),
            self.tol,
        );
        times.make_svs += t.elapsed();
        let mut shadow = shadow?;
        if self.extremal.covers(face.object) {
            shadow.internal.retain(|e| e.kind == EdgeKind::D0);
        }
        Some(shadow)
    }

    /// Merges the shadow of `o` into `dm` (its single tree first) and appends `o` to
    /// `merged`.
    pub(super) fn merge_shadow(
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
    pub(super) fn add_contact_faces(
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
    pub(super) fn finish(
        &self,
        mut dm: ReceiverDm,
        base: Option<&DragBase>,
        occluders: Vec<FaceId>,
        mut times: PhaseTimes,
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
            Some(d) => {
                crate::illum::illuminate_dirty(&dm, &mut mesh, reference, (c, self.parallel), d)
            }
            None => crate::illum::illuminate_cached(&dm, &mut mesh, reference, c, self.parallel),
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
            illum,
            probes: 0,
        }
    }
}

/// The planes around face `f` on its object's surface (see [`Surroundings`]), as receiver
/// `rid` sees them: the receiver casts no shadow on itself, so an edge `f` shares with it, or a
/// corner it is around, is not one where `f`'s shadow goes on (on a curved part, the face
/// beside the receiver shadows it along their edge: leaving that edge out lost 0.06 of 0.65 at
/// a point of the Khronos engine).
fn surroundings(scene: &LightView<'_>, f: FaceId, rid: FaceId) -> Surroundings {
    let face = scene.face(f);
    let first = scene.object(face.object).first_face;
    let plane = |k: u32| scene.face(FaceId(first + k)).plane;
    let receiver = rid
        .0
        .checked_sub(first)
        .filter(|_| scene.face(rid).object == face.object);
    Surroundings {
        own: face.plane,
        edges: face
            .twins
            .iter()
            .map(|t| t.filter(|&k| Some(k) != receiver).map(plane))
            .collect(),
        corners: face
            .fans
            .iter()
            .map(|fan| {
                fan.as_ref()
                    .filter(|f| receiver.is_none_or(|r| !f.contains(&r)))
                    .map(|f| f.iter().map(|&k| plane(k)).collect())
            })
            .collect(),
    }
}

/// Back faces of closed solids among `candidates`' objects that touch the receiver: not
/// occluders, but where they touch it their edges are value discontinuities.
pub(crate) fn contact_faces(
    scene: &LightView<'_>,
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
        if !scene.culls_back_faces(o) {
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

/// What an update did with one receiver.
pub(super) enum Job {
    /// Rebuilt.
    Built(Box<Partial>),
    /// No longer receives.
    Dropped,
    /// Left as it was (a drag frame in which the object's shadows miss it); its cache back.
    Kept(ValueCache),
}

/// A receiver's tree without the dragged object, the faces merged into it, and its mesh with
/// the values of its vertices: a drag frame triangulates and illuminates again only the cells
/// the object's shadows change.
#[derive(Clone)]
pub(crate) struct DragBase {
    pub dm: ReceiverDm,
    pub merged: Vec<FaceId>,
    pub mesh: ReceiverMesh,
    /// The tree (and faces merged) after the candidates that come before the dragged object's
    /// first face in the canonical order: the release starts from it and merges the rest in
    /// order, which is what a rebuild does from that point on.
    pub prefix: Option<Prefix>,
}

impl super::stats::DmStats {
    /// Adds a receiver's counts and phase times (before refinement: not its triangles).
    pub(crate) fn add(&mut self, p: &Partial) {
        self.times.accumulate(&p.times);
        self.pairs_examined += p.times.volumes_built;
        self.pairs_interacting += p.interacting;
        self.cells += p.result.dm.dcel.cell_count() - 1;
        self.dm_vertices += p.illum.vertices;
        self.illum.vertices += p.illum.vertices;
        self.illum.lit += p.illum.lit;
        self.illum.dark += p.illum.dark;
        self.illum.comparisons += p.illum.comparisons;
    }
}
