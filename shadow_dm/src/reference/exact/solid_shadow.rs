//! A convex solid's shadow on the visible light: the hull of its faces' images, or the loop of
//! its silhouette walked through the faces' twins.

use glam::{DVec2, DVec3};

use crate::geom::poly2d::{self};
use crate::geom::predicates::Sign;
use crate::geom::tolerances::{DIRECT_PROJECTION_REL, LIGHT_DEDUP_REL};
use crate::model::FaceId;

use super::{ExactReference, LightFrame, ReferenceScratch, ReferenceStats};

impl<'s> ExactReference<'s> {
    /// Adds the shadows of the faces `faces` of one convex solid (seen from x) as one hole:
    /// the part of a convex solid between x's height and the light's plane is convex, and so
    /// is its shadow clipped to the visible base, which is the union of its faces' shadows
    /// (a ray that hits it enters through a face). The hull of the given faces' clipped
    /// shadows thus lies between their union and the solid's shadow, and is both when they are
    /// all the faces of the solid that hide part of the light (as a cell's list holds); one
    /// subtraction takes it out.
    pub(super) fn add_solid_shadow(
        &self,
        l: &LightFrame,
        x: DVec3,
        faces: &[FaceId],
        s: &mut ReferenceScratch,
        stats: &mut ReferenceStats,
    ) {
        let mut pts = std::mem::take(&mut s.hull_pts);
        pts.clear();
        // A face well above x's height is projected as it is (its image is bounded), the
        // others are clipped to the base first; the hull is clipped to the base at the end.
        let margin = DIRECT_PROJECTION_REL * l.plane.distance(x);
        for &f in faces {
            if !self.face_image(l, x, self.scene.face(f), s) {
                continue;
            }
            if s.hom_a.iter().all(|h| h.z > margin) {
                // Corners the faces share project the same, bit for bit: kept once (the hull
                // drops repeats anyway; fewer points make it cheaper).
                for h in &s.hom_a {
                    let q = DVec2::new(h.x / h.z, h.y / h.z);
                    if !pts.contains(&q) {
                        pts.push(q);
                    }
                }
            } else if self.clip_image_to_base(l, s) {
                pts.extend_from_slice(&s.shadow);
            }
        }
        poly2d::convex_hull(&mut pts, &mut s.hull_tmp);
        self.push_in_base(l, pts, s, stats);
    }

    /// Clips the convex, counter-clockwise shadow `pts` to the visible base and adds it to
    /// `s.holes` unless a sliver is left (`pts` goes back to `s.hull_pts`).
    pub(super) fn push_in_base(
        &self,
        l: &LightFrame,
        mut pts: Vec<DVec2>,
        s: &mut ReferenceScratch,
        stats: &mut ReferenceStats,
    ) {
        let m = s.base.len();
        for i in 0..m {
            if pts.len() < 3 {
                break;
            }
            let p = s.base[i];
            let e = s.base[(i + 1) % m] - p;
            let a = DVec2::new(-e.y, e.x);
            poly2d::clip_halfplane(&pts, a, -a.dot(p), &mut s.hull_tmp);
            std::mem::swap(&mut pts, &mut s.hull_tmp);
        }
        let tiny = LIGHT_DEDUP_REL * l.size;
        poly2d::dedup_close(&mut pts, tiny);
        let area = poly2d::signed_area(&pts);
        if pts.len() >= 3 && area > self.scene.tolerances().sliver_area_rel * l.area {
            stats.occluders += 1;
            s.holes.push(&pts);
        }
        s.hull_pts = pts;
    }

    /// The shadow of a convex solid whose every corner lies well above x's height and below
    /// the light's plane, from its outline: the loop of its silhouette edges (between a face
    /// x is behind and one x is in front of), walked from the listed face `faces[0]` on through
    /// the faces' twins, projected and clipped to the base; its image is the solid's shadow,
    /// which within the base is the listed faces' union (a ray to the light leaves the solid
    /// through a face that faces the light). No hull and one projection per corner. False
    /// (nothing added) where that cannot be decided so: a face's plane through x, an edge
    /// without a twin, a corner not well above, or an outline not strictly convex.
    pub(super) fn add_solid_outline(
        &self,
        l: &LightFrame,
        x: DVec3,
        faces: &[FaceId],
        s: &mut ReferenceScratch,
        stats: &mut ReferenceStats,
    ) -> bool {
        let mut corners = std::mem::take(&mut s.outline);
        let closed = self.outline_corners(x, faces, &mut corners)
            && self.outline_from_corners(l, x, &corners, s, stats);
        s.outline = corners;
        closed
    }

    /// The corners of the silhouette loop of the convex solid of `faces` seen from x, in
    /// order, into `corners` (see [`ExactReference::add_solid_outline`]); false where it
    /// cannot be walked (a face's plane through x, an edge without a twin, no end). What the
    /// walk does depends only on the sides of x the solid's faces' planes are on.
    pub(super) fn outline_corners(
        &self,
        x: DVec3,
        faces: &[FaceId],
        corners: &mut Vec<DVec3>,
    ) -> bool {
        corners.clear();
        let first = self.scene.face(faces[0]);
        let base = self.scene.object(first.object).first_face;
        let side = |j: u32| -> Sign {
            let f = self.scene.face(FaceId(base + j));
            Sign::with_tolerance(f.plane.distance(x), self.eps)
        };
        // A silhouette edge: edge `m` of a face x is behind whose twin x is in front of.
        let start = faces.iter().find_map(|&f| {
            if side(f.0 - base) != Sign::Negative {
                return None;
            }
            let face = self.scene.face(f);
            (0..face.twins.len())
                .find(|&m| face.twins[m].is_some_and(|t| side(t) == Sign::Positive))
                .map(|m| (f.0 - base, m))
        });
        let Some((mut j, mut m)) = start else {
            return false;
        };
        let begin = (j, m);
        for _ in 0..64 {
            let f = self.scene.face(FaceId(base + j));
            let n = f.vertices.len();
            corners.push(f.vertices[m]);
            // Round the edge's end b: the next edge from b in this face, and across twins
            // while x is behind the face beyond, until one leads to a face x is in front of.
            let b = f.vertices[(m + 1) % n];
            let Some(nx) = self.next_outline_edge(base, (j, (m + 1) % n), b, &side) else {
                return false;
            };
            (j, m) = nx;
            if (j, m) == begin {
                return true;
            }
        }
        false
    }

    /// The solid's shadow from its silhouette loop's `corners`: each projected (every one
    /// well above x's height and below the light's plane, else false), the loop checked
    /// convex and clipped to the base ([`ExactReference::outline_in_base`]).
    pub(super) fn outline_from_corners(
        &self,
        l: &LightFrame,
        x: DVec3,
        corners: &[DVec3],
        s: &mut ReferenceScratch,
        stats: &mut ReferenceStats,
    ) -> bool {
        let h = l.plane.distance(x);
        let margin = DIRECT_PROJECTION_REL * h;
        let (ux, vx) = ((x - l.origin).dot(l.e1), (x - l.origin).dot(l.e2));
        let mut pts = std::mem::take(&mut s.hull_pts);
        pts.clear();
        for &y in corners {
            let d = l.plane.distance(y);
            let w = h - d;
            if w <= margin || Sign::with_tolerance(d, self.eps) != Sign::Positive {
                s.hull_pts = pts;
                return false;
            }
            let r = y - x;
            pts.push(DVec2::new(
                (ux * w + h * r.dot(l.e1)) / w,
                (vx * w + h * r.dot(l.e2)) / w,
            ));
        }
        s.hull_pts = pts;
        self.outline_in_base(l, s, stats)
    }

    /// From edge `(g, k)` (face `base + g` of an object, its edge `k`, leaving corner `b`) on,
    /// round `b` across twins while x is behind the face beyond: the first edge whose twin x
    /// is in front of (`side` says), or `None` (no twin, a plane through x, or no end).
    pub(super) fn next_outline_edge(
        &self,
        base: u32,
        (mut g, mut k): (u32, usize),
        b: DVec3,
        side: &impl Fn(u32) -> Sign,
    ) -> Option<(u32, usize)> {
        for _ in 0..64 {
            let t = self
                .scene
                .face(FaceId(base + g))
                .twins
                .get(k)
                .copied()
                .flatten()?;
            match side(t) {
                Sign::Positive => return Some((g, k)),
                Sign::Zero => return None,
                Sign::Negative => {}
            }
            let beyond = self.scene.face(FaceId(base + t));
            k = beyond.vertices.iter().position(|v| *v == b)?;
            g = t;
        }
        None
    }

    /// [`ExactReference::add_solid_outline`]'s loop in `s.hull_pts`, made counter-clockwise
    /// and checked strictly convex, clipped to the base; false if it is not convex.
    pub(super) fn outline_in_base(
        &self,
        l: &LightFrame,
        s: &mut ReferenceScratch,
        stats: &mut ReferenceStats,
    ) -> bool {
        let mut pts = std::mem::take(&mut s.hull_pts);
        if pts.len() < 3 {
            s.hull_pts = pts;
            return false;
        }
        if poly2d::signed_area(&pts) < 0.0 {
            pts.reverse();
        }
        let n = pts.len();
        let convex = (0..n).all(|i| {
            crate::geom::predicates::orient2d(pts[i], pts[(i + 1) % n], pts[(i + 2) % n])
                == Sign::Positive
        });
        if !convex {
            s.hull_pts = pts;
            return false;
        }
        self.push_in_base(l, pts, s, stats);
        true
    }
}
