//! The visible light: the light clipped to the receiver's horizon (its base), each face's
//! image on the light's plane by exact projective clipping, the holes they cut, and Lambert's
//! formula over what is left.

use glam::{DVec2, DVec3};

use crate::geom::poly2d::{self};
use crate::geom::polygon::{self};
use crate::geom::predicates::Sign;
use crate::geom::tolerances::{DUAL_PLANE_MARGIN, LIGHT_DEDUP_REL};
use crate::model::Face;
use crate::reference::edge_batch::EdgeBatch;
use crate::reference::lambert::polygon_form_factor;

use super::{ExactReference, LightFrame, ReferenceScratch, ReferenceStats, SUBTRACT_MAX_SHADOWS};

impl<'s> ExactReference<'s> {
    /// Computes the light clipped to the horizon of `(x, n)` into `s.base`; false if nothing of
    /// the light is visible (x on or behind the light's plane, or the light below the horizon).
    pub(super) fn visible_base(
        &self,
        l: &LightFrame,
        x: DVec3,
        n: DVec3,
        s: &mut ReferenceScratch,
    ) -> bool {
        let h = l.plane.distance(x);
        if Sign::with_tolerance(h, self.eps) != Sign::Positive {
            return false;
        }
        // Horizon: n . (p - x) >= 0 for p = origin + u e1 + v e2.
        let a = DVec2::new(n.dot(l.e1), n.dot(l.e2));
        let c = n.dot(l.origin - x);
        poly2d::clip_halfplane(&l.poly, a, c, &mut s.base_tmp);
        std::mem::swap(&mut s.base, &mut s.base_tmp);
        s.base.len() >= 3
            && poly2d::signed_area(&s.base) > self.scene.tolerances().sliver_area_rel * l.area
    }

    /// The irradiance from the visible base less the shadows in `s.holes`.
    pub(super) fn visible(
        &self,
        l: &LightFrame,
        x: DVec3,
        n_dir: DVec3,
        s: &mut ReferenceScratch,
    ) -> f64 {
        let min_area = self.scene.tolerances().sliver_area_rel * l.area;
        let n = s.holes.len();
        let disjoint = n <= SUBTRACT_MAX_SHADOWS && poly2d::pairwise_disjoint(&s.holes);
        if disjoint {
            return self.base_less_disjoint_holes(l, x, n_dir, s, min_area);
        }
        s.counts.overlapping += u64::from(s.counting);
        if n > SUBTRACT_MAX_SHADOWS {
            // About six shadows to a cell (measured on a teapot's lists of a hundred: 2.4x
            // faster than one cell; finer grids cut more than they save).
            let g = ((n as f64).sqrt() / 2.5).ceil() as usize;
            let mut frags = std::mem::take(&mut s.fragments);
            poly2d::subtract_in_grid(
                &s.base,
                &s.holes,
                g,
                min_area,
                &mut s.grid,
                &mut s.poly,
                &mut frags,
            );
            let e = self.integrate(l, x, n_dir, &frags, &mut s.batch);
            s.fragments = frags;
            return e;
        }
        s.fragments.clear();
        let mut first = std::mem::take(&mut s.base3_fragment);
        first.clear();
        first.extend_from_slice(&s.base);
        s.fragments.push(first);
        for i in 0..s.holes.len() {
            if s.fragments.is_empty() {
                break;
            }
            poly2d::subtract_convex(&mut s.fragments, s.holes.get(i), min_area, &mut s.poly);
        }
        let e = self.integrate(l, x, n_dir, &s.fragments, &mut s.batch);
        if let Some(f) = s.fragments.pop() {
            s.base3_fragment = f;
        }
        e
    }

    /// [`ExactReference::visible`] where no two shadows overlap (each lies in the base): the
    /// visible light's form factor is the base's less each shadow's, as Lambert's integral is
    /// additive, with no fragments cut. What is left is 0 if it is a sliver (as subtraction
    /// drops slivers).
    pub(super) fn base_less_disjoint_holes(
        &self,
        l: &LightFrame,
        x: DVec3,
        n: DVec3,
        s: &mut ReferenceScratch,
        min_area: f64,
    ) -> f64 {
        let holes = (0..s.holes.len()).map(|i| s.holes.get(i));
        let covered: f64 = holes.clone().map(poly2d::signed_area).sum();
        if poly2d::signed_area(&s.base) - covered <= min_area {
            return 0.0;
        }
        if self.evaluation == super::Evaluation::Kernel {
            let holes = (0..s.holes.len()).map(|i| (s.holes.get(i), -1.0));
            let polys = std::iter::once((&s.base[..], 1.0)).chain(holes);
            return batch_irradiance(l, x, n, &mut s.batch, polys);
        }
        let holes = (0..s.holes.len()).map(|i| s.holes.get(i));
        let ff = |poly: &[DVec2]| polygon_form_factor(x, n, poly.iter().map(|q| l.lift(*q)));
        let shadowed: f64 = holes.map(ff).sum();
        (std::f64::consts::PI * l.radiance * (ff(&s.base) - shadowed)).max(0.0)
    }

    /// Adds the shadow of `face` (seen from x) to `s.holes`.
    pub(super) fn add_face_shadow(
        &self,
        l: &LightFrame,
        x: DVec3,
        face: &Face,
        s: &mut ReferenceScratch,
        stats: &mut ReferenceStats,
    ) {
        if !self.face_shadow(l, x, face, s) {
            return;
        }
        stats.occluders += 1;
        s.holes.push(&s.shadow);
    }

    /// The shadow of `face` seen from x on the light's plane, clipped to the visible base,
    /// into `s.shadow` (counter-clockwise); false if it hides nothing.
    pub(super) fn face_shadow(
        &self,
        l: &LightFrame,
        x: DVec3,
        face: &Face,
        s: &mut ReferenceScratch,
    ) -> bool {
        if self.evaluation == super::Evaluation::Kernel {
            if let Some(hides) = self.face_shadow_dual(l, x, face, s) {
                return hides;
            }
            s.counts.projective += u64::from(s.counting);
        }
        self.face_image(l, x, face, s) && self.clip_image_to_base(l, s)
    }

    /// The kernel's [`ExactReference::face_shadow`], by duality: the face's image on the
    /// light's plane is where the planes through x and each of its edges meet that plane, so
    /// its shadow is the visible base clipped by those half-planes (the base's few vertices
    /// cut, in 2-D, with one division per cut): no projection of corners, no homogeneous
    /// clip, no division of images. `None` (the general path decides) where the face is not
    /// wholly on x's side of the light's plane, or x is so near the face's plane that its
    /// edge planes are ill-conditioned.
    fn face_shadow_dual(
        &self,
        l: &LightFrame,
        x: DVec3,
        face: &Face,
        s: &mut ReferenceScratch,
    ) -> Option<bool> {
        let d = face.plane.distance(x);
        if Sign::with_tolerance(d, self.eps) == Sign::Zero {
            return Some(false); // its image is a line: it hides nothing
        }
        if d.abs() < DUAL_PLANE_MARGIN * self.eps
            || face
                .vertices
                .iter()
                .any(|y| Sign::with_tolerance(l.plane.distance(*y), self.eps) != Sign::Positive)
        {
            return None;
        }
        // Inward normals of the face's cone from x: the vertices are counter-clockwise about
        // the face's normal, so seen from its front they turn clockwise.
        let flip = if d > 0.0 { -1.0 } else { 1.0 };
        let o = l.origin - x;
        s.shadow.clear();
        s.shadow.extend_from_slice(&s.base);
        let mut prev = face.vertices[face.vertices.len() - 1] - x;
        for y in &face.vertices {
            let r = *y - x;
            let m = prev.cross(r) * flip;
            prev = r;
            let a = DVec2::new(m.dot(l.e1), m.dot(l.e2));
            poly2d::clip_halfplane(&s.shadow, a, m.dot(o), &mut s.dual_tmp);
            std::mem::swap(&mut s.shadow, &mut s.dual_tmp);
            if s.shadow.len() < 3 {
                return Some(false);
            }
        }
        let tiny = LIGHT_DEDUP_REL * l.size;
        poly2d::dedup_close(&mut s.shadow, tiny);
        if s.shadow.len() < 3 {
            return Some(false);
        }
        let area = poly2d::signed_area(&s.shadow);
        Some(area.is_finite() && area > self.scene.tolerances().sliver_area_rel * l.area)
    }

    /// The homogeneous image of the part of `face` between the light's plane and x's height,
    /// into `s.hom_a` (unclipped); false if it hides nothing.
    pub(super) fn face_image(
        &self,
        l: &LightFrame,
        x: DVec3,
        face: &Face,
        s: &mut ReferenceScratch,
    ) -> bool {
        // A face whose plane contains x projects to a line: it hides nothing.
        if Sign::with_tolerance(face.plane.distance(x), self.eps) == Sign::Zero {
            return false;
        }
        let lp = l.plane;
        let h = lp.distance(x);
        let (ux, vx) = ((x - l.origin).dot(l.e1), (x - l.origin).dot(l.e2));
        let image = |y: DVec3, d: f64| {
            let w = h - d;
            let r = y - x;
            DVec3::new(ux * w + h * r.dot(l.e1), vx * w + h * r.dot(l.e2), w)
        };
        // Mostly the face lies wholly below the light's plane: then nothing is clipped (the
        // same image as below, bit for bit).
        s.hom_a.clear();
        for y in &face.vertices {
            let d = lp.distance(*y);
            if Sign::with_tolerance(d, self.eps) != Sign::Positive {
                break;
            }
            s.hom_a.push(image(*y, d));
        }
        if s.hom_a.len() == face.vertices.len() && s.hom_a.len() >= 3 {
            return true;
        }
        // Only the part of the face strictly between the light's plane and x's height blocks.
        polygon::clip_convex_by(&face.vertices, |y| lp.distance(y), &mut s.clip_a);
        if s.clip_a.len() < 3 {
            return false;
        }
        if s.clip_a
            .iter()
            .all(|y| Sign::with_tolerance(lp.distance(*y), self.eps) == Sign::Zero)
        {
            return false; // lies in the light's plane
        }
        // Homogeneous image on the light's plane: p = x + (h / (h - d_y)) (y - x).
        s.hom_a.clear();
        for y in &s.clip_a {
            s.hom_a.push(image(*y, lp.distance(*y)));
        }
        true
    }

    /// Clips the homogeneous image in `s.hom_a` against w >= 0 and the visible base, into
    /// `s.shadow` (counter-clockwise); false if nothing but a sliver is left.
    pub(super) fn clip_image_to_base(&self, l: &LightFrame, s: &mut ReferenceScratch) -> bool {
        // Clip against w >= 0 and every edge of the visible base (counter-clockwise).
        clip_hom(&s.hom_a, DVec3::Z, &mut s.hom_b);
        std::mem::swap(&mut s.hom_a, &mut s.hom_b);
        let m = s.base.len();
        for i in 0..m {
            if s.hom_a.len() < 3 {
                return false;
            }
            let p = s.base[i];
            let q = s.base[(i + 1) % m];
            // Left of p -> q: (q - p) x (r - p) >= 0, i.e. a . r + c >= 0.
            let e = q - p;
            let a = DVec2::new(-e.y, e.x);
            let c = -a.dot(p);
            clip_hom(&s.hom_a, DVec3::new(a.x, a.y, c), &mut s.hom_b);
            std::mem::swap(&mut s.hom_a, &mut s.hom_b);
        }
        if s.hom_a.len() < 3 {
            return false;
        }
        s.shadow.clear();
        for hv in &s.hom_a {
            if Sign::of(hv.z) != Sign::Positive || !hv.z.is_finite() {
                return false; // only the apex itself maps to w = 0 here: a degenerate projection
            }
            s.shadow.push(DVec2::new(hv.x / hv.z, hv.y / hv.z));
        }
        // A vertex within rounding of a clipping line can come out twice: drop repeats, which
        // would make a zero-length hole edge.
        let tiny = LIGHT_DEDUP_REL * l.size;
        poly2d::dedup_close(&mut s.shadow, tiny);
        if s.shadow.len() < 3 {
            return false;
        }
        let area = poly2d::signed_area(&s.shadow);
        if !area.is_finite() {
            return false;
        }
        if area < 0.0 {
            s.shadow.reverse();
        }
        area.abs() > self.scene.tolerances().sliver_area_rel * l.area
    }

    pub(super) fn integrate(
        &self,
        l: &LightFrame,
        x: DVec3,
        n: DVec3,
        fragments: &[Vec<DVec2>],
        batch: &mut EdgeBatch,
    ) -> f64 {
        if self.evaluation == super::Evaluation::Kernel {
            let polys = fragments.iter().map(|f| (&f[..], 1.0));
            return batch_irradiance(l, x, n, batch, polys);
        }
        let mut ff = 0.0;
        for frag in fragments {
            ff += polygon_form_factor(x, n, frag.iter().map(|q| l.lift(*q)));
        }
        (std::f64::consts::PI * l.radiance * ff).max(0.0)
    }
}

/// The kernel's irradiance from polygons in the light's plane, each weighted (+1 a part of the
/// visible light, -1 a shadow taken out of it), their edges summed in one batch.
fn batch_irradiance<'a>(
    l: &LightFrame,
    x: DVec3,
    n: DVec3,
    batch: &mut EdgeBatch,
    polys: impl Iterator<Item = (&'a [DVec2], f64)>,
) -> f64 {
    batch.clear(l.seen_from(x));
    for (poly, w) in polys {
        batch.push_polygon(poly, w);
    }
    (std::f64::consts::PI * l.radiance * batch.form_factor(n)).max(0.0)
}

/// Clips a homogeneous polygon against `plane . h >= 0`.
pub(super) fn clip_hom(poly: &[DVec3], plane: DVec3, out: &mut Vec<DVec3>) {
    polygon::clip_convex_by(poly, |h| plane.dot(h), out);
}
