//! `E*` from a cell's occluder list, as the mesh evaluates it: the list's faces grouped into
//! convex solids, each solid as its exit faces or its outline where it allows, the rest by
//! their faces' shadows.

use glam::DVec3;

use crate::geom::poly2d::{self};
use crate::geom::predicates::Sign;
use crate::geom::tolerances::{DIRECT_PROJECTION_REL, LIGHT_DEDUP_REL};
use crate::model::FaceId;

use super::counts::Kind;
use super::kept::KeptParts;
use super::{
    ExactReference, LightFrame, Listed, NO_SOLID, ReferenceScratch, ReferenceStats,
    SUBTRACT_MAX_SHADOWS, SamplePoint, SolidId,
};

impl<'s> ExactReference<'s> {
    /// Light `li`'s part of [`ExactReference::irradiance_with_occluders_scratch`].
    pub(super) fn with_occluders(
        &self,
        li: usize,
        p: &SamplePoint,
        list: &[FaceId],
        s: &mut ReferenceScratch,
    ) -> f64 {
        let l = &self.lights[li];
        if !self.visible_base(l, p.position, p.normal, s) {
            return 0.0;
        }
        let t = s.counts.start();
        s.counting = true;
        let (e, kind) = self.counted_with_occluders(li, p, list, s);
        s.counting = false;
        s.counts.finish(kind, t);
        e
    }

    /// [`ExactReference::with_occluders`] past the light's visible base, and what kind of
    /// evaluation it was.
    fn counted_with_occluders(
        &self,
        li: usize,
        p: &SamplePoint,
        list: &[FaceId],
        s: &mut ReferenceScratch,
    ) -> (f64, Kind) {
        let l = &self.lights[li];
        if self.evaluation == super::Evaluation::Kernel {
            // The kernel takes the list as its cell's earlier points took it (the same
            // reference, point's face and list: the same grouping), with what it kept.
            let walks = s.walks;
            let (i, hit) = s.kept.find(self.id, p.face, list);
            let mut cell = std::mem::take(&mut s.kept.cells[i]);
            if !hit {
                self.listed(
                    list,
                    p,
                    &mut s.solids,
                    &mut cell.listed,
                    &mut cell.solid_faces,
                );
                cell.refilled(self.id, p.face, list);
            }
            self.keep_tops(li, &mut cell);
            let (listed, solid_faces, kept) = cell.parts();
            let e = self.value_of_listed(l, p, listed, solid_faces, Some(kept), s);
            s.kept.cells[i] = cell;
            let kind = match (hit, s.walks == walks) {
                (false, _) => Kind::Fresh,
                (true, false) => Kind::Rewalked,
                (true, true) => Kind::Kept,
            };
            return (e, kind);
        }
        let (mut listed, mut solid_faces) = (
            std::mem::take(&mut s.listed),
            std::mem::take(&mut s.solid_faces),
        );
        self.listed(list, p, &mut s.solids, &mut listed, &mut solid_faces);
        let e = self.value_of_listed(l, p, &listed, &solid_faces, None, s);
        (s.listed, s.solid_faces) = (listed, solid_faces);
        (e, Kind::General)
    }

    /// The value from the list as [`ExactReference::listed`] took it: by the exit faces, else
    /// each solid subtracted once, as the hull of its faces' shadows (their union: see
    /// `add_solid_shadow`).
    fn value_of_listed(
        &self,
        l: &LightFrame,
        p: &SamplePoint,
        listed: &[Listed],
        solid_faces: &[FaceId],
        kept: Option<KeptParts>,
        s: &mut ReferenceScratch,
    ) -> f64 {
        self.by_exit_faces(l, p, listed, solid_faces, kept, s)
            .unwrap_or_else(|| {
                s.holes.clear();
                let mut stats = ReferenceStats::default();
                for &item in listed {
                    match item {
                        Listed::Face(f) => {
                            self.add_face_shadow(l, p.position, self.scene.face(f), s, &mut stats)
                        }
                        Listed::Solid(a, b) => {
                            let faces = &solid_faces[a as usize..b as usize];
                            self.add_solid_shadow(l, p.position, faces, s, &mut stats);
                        }
                    }
                }
                self.visible(l, p.position, p.normal, s)
            })
    }

    /// `list` as the evaluation at `p` takes it, in order: each face alone, but a convex solid
    /// listed with two faces or more (see [`ExactReference::solid_group`]) once, where its
    /// first face stands; the point's own face left out.
    pub(super) fn listed(
        &self,
        list: &[FaceId],
        p: &SamplePoint,
        solids: &mut Vec<SolidId>,
        out: &mut Vec<Listed>,
        solid_faces: &mut Vec<FaceId>,
    ) {
        let own = self.own_solid(p);
        solids.clear();
        out.clear();
        solid_faces.clear();
        for (i, &f) in list.iter().enumerate() {
            if Some(f) == p.face {
                continue;
            }
            let face = self.scene.face(f);
            if face
                .solid
                .is_some_and(|k| solids.contains(&(face.object, k)))
            {
                continue; // taken with its solid's first face
            }
            let start = solid_faces.len() as u32;
            out.push(match self.solid_group(list, i, p.face, own, solid_faces) {
                None => Listed::Face(f),
                Some(k) => {
                    solids.push(k);
                    Listed::Solid(start, solid_faces.len() as u32)
                }
            });
        }
    }

    /// The convex solid (object, solid) the point lies on, if any: never taken whole.
    pub(super) fn own_solid(&self, p: &SamplePoint) -> Option<SolidId> {
        let face = self.scene.face(p.face?);
        face.solid.map(|k| (face.object, k))
    }

    /// Where `list[i]` is the first listed face of a convex solid taken whole (a light-clear
    /// object's, not `own`, listed with another face): the solid, its listed faces from
    /// `list[i]` on (the point's own face `at` left out) appended to `faces`; else nothing
    /// appended.
    pub(super) fn solid_group(
        &self,
        list: &[FaceId],
        i: usize,
        at: Option<FaceId>,
        own: Option<SolidId>,
        faces: &mut Vec<FaceId>,
    ) -> Option<SolidId> {
        let face = self.scene.face(list[i]);
        let k = face.solid.map(|k| (face.object, k))?;
        if own == Some(k) || !self.light_clear(face.object) {
            return None;
        }
        let start = faces.len();
        faces.push(list[i]);
        faces.extend(list[i + 1..].iter().copied().filter(|&g| {
            let h = self.scene.face(g);
            Some(g) != at && h.object == k.0 && h.solid == Some(k.1)
        }));
        if faces.len() - start < 2 {
            faces.truncate(start);
            return None;
        }
        Some(k)
    }

    /// [`ExactReference::with_occluders`] where no two shadows overlap, without hulls: a convex
    /// solid listed with two faces or more is taken as its exit faces' shadows (faces with x
    /// behind their planes, which a ray from x leaves the solid by; the faces a ray to the light
    /// leaves by face the light, so a list holding every face that hides light holds them), and
    /// those tile the solid's shadow without overlapping, so the visible light's form factor is
    /// the base's less each shadow's. Where shadows of different occluders overlap, or there
    /// are many, each solid's are joined into its shadow and the light is cut as
    /// [`ExactReference::visible`] cuts it. `None` (nothing decided) where a solid shows x no
    /// exit face.
    pub(super) fn by_exit_faces(
        &self,
        l: &LightFrame,
        p: &SamplePoint,
        listed: &[Listed],
        solid_faces: &[FaceId],
        mut kept: Option<KeptParts>,
        s: &mut ReferenceScratch,
    ) -> Option<f64> {
        let x = p.position;
        s.holes.clear();
        s.hole_solid.clear();
        let mut stats = ReferenceStats::default();
        for (id, &item) in listed.iter().enumerate() {
            let faces = match item {
                Listed::Face(f) => {
                    self.add_face_shadow(l, x, self.scene.face(f), s, &mut stats);
                    s.hole_solid.resize(s.holes.len(), NO_SOLID);
                    continue;
                }
                Listed::Solid(a, b) => &solid_faces[a as usize..b as usize],
            };
            // Every corner well above x, from the solid's highest corner where the kernel
            // has it (h - d > margin for every corner exactly when it holds for the highest:
            // the difference is monotone in d).
            let above = match &kept {
                Some(k) => {
                    let h = l.plane.distance(x);
                    h - k.tops[id] > DIRECT_PROJECTION_REL * h
                }
                None => self.well_above(l, x, faces),
            };
            if above {
                // Its shadow is bounded: its outline (or the hull of its faces' images),
                // clipped once.
                let outlined = match &mut kept {
                    Some(k) => self.kept_outline(l, x, &mut k.outlines[id], faces, s, &mut stats),
                    None => self.add_solid_outline(l, x, faces, s, &mut stats),
                };
                if !outlined {
                    self.add_solid_shadow(l, x, faces, s, &mut stats);
                }
                s.hole_solid.resize(s.holes.len(), NO_SOLID);
                continue;
            }
            let mut exits = 0;
            for &g in faces {
                let h = self.scene.face(g);
                if Sign::with_tolerance(h.plane.distance(x), self.eps) != Sign::Negative {
                    continue; // x in front of it (or in its plane): no ray leaves by it
                }
                exits += 1;
                self.add_face_shadow(l, x, h, s, &mut stats);
                s.hole_solid.resize(s.holes.len(), id as u32);
            }
            if exits == 0 {
                return None;
            }
        }
        let n = s.holes.len();
        let solid = &s.hole_solid;
        let same = |i: usize, j: usize| solid[i] != NO_SOLID && solid[i] == solid[j];
        if n <= SUBTRACT_MAX_SHADOWS && poly2d::pairwise_disjoint_but(&s.holes, same) {
            let min_area = self.scene.tolerances().sliver_area_rel * l.area;
            return Some(self.base_less_disjoint_holes(l, x, p.normal, s, min_area));
        }
        self.join_solids(l, s);
        Some(self.visible(l, x, p.normal, s))
    }

    /// Whether every corner of `faces` lies well above x's height (towards the light), where
    /// [`ExactReference::add_solid_shadow`] projects them as they are: a bounded shadow, one
    /// hull and one clip, cheaper than clipping each exit face to the base.
    pub(super) fn well_above(&self, l: &LightFrame, x: DVec3, faces: &[FaceId]) -> bool {
        let h = l.plane.distance(x);
        let margin = DIRECT_PROJECTION_REL * h;
        faces.iter().all(|&f| {
            let face = self.scene.face(f);
            face.vertices
                .iter()
                .all(|y| h - l.plane.distance(*y) > margin)
        })
    }

    /// Replaces the exit faces' shadows of each solid in `s.holes` by their hull, the solid's
    /// shadow (they tile it, and lie in the base already).
    pub(super) fn join_solids(&self, l: &LightFrame, s: &mut ReferenceScratch) {
        let mut joined = std::mem::take(&mut s.joined);
        joined.clear();
        let mut pts = std::mem::take(&mut s.hull_pts);
        let (tiny, min_area) = (
            LIGHT_DEDUP_REL * l.size,
            self.scene.tolerances().sliver_area_rel * l.area,
        );
        for i in 0..s.holes.len() {
            let k = s.hole_solid[i];
            if k == NO_SOLID {
                joined.push(s.holes.get(i));
                continue;
            }
            if s.hole_solid[..i].contains(&k) {
                continue; // joined with the solid's first
            }
            pts.clear();
            for j in (i..s.holes.len()).filter(|&j| s.hole_solid[j] == k) {
                pts.extend_from_slice(s.holes.get(j));
            }
            poly2d::convex_hull(&mut pts, &mut s.hull_tmp);
            poly2d::dedup_close(&mut pts, tiny);
            if pts.len() >= 3 && poly2d::signed_area(&pts) > min_area {
                joined.push(&pts);
            }
        }
        std::mem::swap(&mut s.holes, &mut joined);
        s.joined = joined;
        s.hull_pts = pts;
    }
}
