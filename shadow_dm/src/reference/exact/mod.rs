//! The exact irradiance reference `E*(x, n)` (DESIGN section 4).
//!
//! The light polygon, in its own plane, is clipped to the receiver's horizon; every face between
//! `x` and the light is projected from `x` onto the light's plane by exact projective clipping
//! (its vertices mapped to homogeneous 2-D coordinates, clipped there against `w >= 0`, the
//! light's edges and the horizon, divided only afterwards) and subtracted; Lambert's formula is
//! summed over the convex fragments that remain. `f64` throughout; no discontinuity-mesh data
//! is used.

mod counts;
mod from_list;
mod kept;
mod solid_shadow;
mod visible;

use glam::{DVec2, DVec3};
use rayon::prelude::*;

use super::face_bvh::{ConvexRegion, FaceBvh};
use crate::geom::poly2d::{GridScratch, Polygons, Scratch};
use crate::geom::polygon::{self, Plane};
use crate::model::FaceId;
use crate::model::ObjectId;
use crate::scene::{LightView, Scene};

pub use counts::EvaluationCounts;

/// The light in its own 2-D frame.
#[derive(Clone, Debug)]
struct LightFrame {
    origin: DVec3,
    e1: DVec3,
    e2: DVec3,
    plane: Plane,
    /// Counter-clockwise in `(e1, e2)`.
    poly: Vec<DVec2>,
    area: f64,
    radiance: f64,
    /// Diameter.
    size: f64,
}

impl LightFrame {
    fn new(light: &crate::model::AreaLight) -> LightFrame {
        let (e1, e2) = polygon::orthonormal_frame(light.plane.normal);
        let origin = polygon::centroid_of_vertices(&light.vertices);
        let poly = light
            .vertices
            .iter()
            .map(|v| DVec2::new((*v - origin).dot(e1), (*v - origin).dot(e2)))
            .collect();
        LightFrame {
            origin,
            e1,
            e2,
            plane: light.plane,
            poly,
            area: light.area,
            radiance: light.radiance,
            size: polygon::diameter(&light.vertices),
        }
    }

    /// The light's plane as directions from `x` (for [`super::edge_batch::EdgeBatch`]).
    fn seen_from(&self, x: DVec3) -> super::edge_batch::PlaneFrom {
        super::edge_batch::PlaneFrom {
            o: self.origin - x,
            e1: self.e1,
            e2: self.e2,
        }
    }

    fn lift(&self, p: DVec2) -> DVec3 {
        self.origin + p.x * self.e1 + p.y * self.e2
    }
}

/// Counts from one evaluation, for reports.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ReferenceStats {
    /// Faces returned by the BVH query.
    pub candidates: u64,
    /// Faces whose projection covered part of the light.
    pub occluders: u64,
}

/// Reusable per-thread buffers.
#[derive(Default)]
pub struct ReferenceScratch {
    candidates: Vec<FaceId>,
    clip_a: Vec<DVec3>,
    hom_a: Vec<DVec3>,
    hom_b: Vec<DVec3>,
    shadow: Vec<DVec2>,
    fragments: Vec<Vec<DVec2>>,
    base: Vec<DVec2>,
    base_tmp: Vec<DVec2>,
    /// The kernel's shadow being clipped ([`ExactReference::face_shadow`]).
    dual_tmp: Vec<DVec2>,
    /// The kernel's form factors' edges.
    batch: super::edge_batch::EdgeBatch,
    base3: Vec<DVec3>,
    base3_fragment: Vec<DVec2>,
    poly: Scratch,
    list: Vec<FaceId>,
    hull_pts: Vec<DVec2>,
    /// A convex solid's silhouette loop ([`ExactReference::add_solid_outline`]).
    outline: Vec<DVec3>,
    hull_tmp: Vec<DVec2>,
    /// Convex solids (object, solid) of the list already subtracted whole.
    solids: Vec<SolidId>,
    /// The shadows of one evaluation, clipped to the visible base.
    holes: Polygons,
    /// Per hole of [`ExactReference::by_exit_faces`], the entry of the list whose solid it is
    /// part of (`NO_SOLID`: a face alone or a solid's whole shadow).
    hole_solid: Vec<u32>,
    /// [`ExactReference::join_solids`]'s holes, swapped with `holes`.
    joined: Polygons,
    /// The list as [`ExactReference::listed`] takes it, and its solids' faces.
    listed: Vec<Listed>,
    solid_faces: Vec<FaceId>,
    /// The kernel's cells, kept between their points.
    kept: kept::KeptCells,
    grid: GridScratch,
    /// This thread's evaluations from lists, added to the process's totals on drop.
    counts: EvaluationCounts,
    /// An evaluation from a list is under way (its pieces count into `counts`).
    counting: bool,
    /// Silhouette loops the kernel walked again.
    walks: u64,
}

impl Drop for ReferenceScratch {
    fn drop(&mut self) {
        self.counts.flush();
    }
}

/// Up to this many shadows, the visible light is the base minus each shadow in turn, as
/// convex fragments; beyond, the base is first cut into a grid of cells
/// (`poly2d::subtract_in_grid`), as fragments multiply with every shadow's edge lines (a
/// teapot's points list about a hundred).
const SUBTRACT_MAX_SHADOWS: usize = 16;

/// A convex solid: its object and its number there.
type SolidId = (crate::model::ObjectId, u32);

/// One entry of a cell's list as an evaluation takes it ([`ExactReference::listed`]).
#[derive(Clone, Copy)]
enum Listed {
    /// A face alone.
    Face(FaceId),
    /// The listed faces of one convex solid, taken together: a range of
    /// [`ReferenceScratch::solid_faces`].
    Solid(u32, u32),
}

/// A number no other reference made by this process has (what the kernel's reuse of a
/// listing is keyed on: a reference's scene cannot change while it lives).
fn next_reference_id() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

/// [`ReferenceScratch::hole_solid`] of a face's shadow taken alone.
const NO_SOLID: u32 = u32::MAX;

/// How exact values are computed from a cell's occluder list ([`crate::DmOptions::evaluation`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Evaluation {
    /// The general path, as the exact reference computes `E*` (kept to compare and time).
    General,
    /// The evaluation kernel (the default; issue 32, being built): faces' shadows by
    /// duality, the form factors in one vectorized batch, and what a cell's points share
    /// kept between them (see ARCHITECTURE.md, "The exact reference"); the same values as the
    /// general path to rounding.
    #[default]
    Kernel,
}

/// The exact reference over one scene.
pub struct ExactReference<'s> {
    scene: &'s Scene,
    bvh: FaceBvh,
    /// Every light, or the one light of a view; `E*` is the sum over them.
    lights: Vec<LightFrame>,
    /// The light, where the reference is one light's ([`ExactReference::of_light`]).
    view: Option<LightView<'s>>,
    /// How form factors are summed (the reference's own `E*` is always the general path's).
    evaluation: Evaluation,
    /// This reference's number ([`next_reference_id`]).
    id: u64,
    eps: f64,
}

/// A point to evaluate: position and receiver normal (and the face it lies on, if any, which is
/// then skipped as an occluder).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SamplePoint {
    /// The face the point lies on.
    pub face: Option<FaceId>,
    /// Position.
    pub position: DVec3,
    /// Unit receiver normal.
    pub normal: DVec3,
}

impl<'s> ExactReference<'s> {
    /// Prepares the reference (builds the face BVH).
    pub fn new(scene: &'s Scene) -> ExactReference<'s> {
        ExactReference {
            scene,
            bvh: FaceBvh::new(scene),
            lights: scene.lights().iter().map(LightFrame::new).collect(),
            view: None,
            evaluation: Evaluation::General,
            id: next_reference_id(),
            eps: scene.tolerances().on_plane_rel * scene.size(),
        }
    }

    /// The reference without its BVH: for clipping the light by given occluders only
    /// ([`ExactReference::irradiance_with_occluders`]); the methods that search the scene see
    /// no faces.
    pub fn without_bvh(scene: &'s Scene) -> ExactReference<'s> {
        ExactReference {
            scene,
            bvh: FaceBvh::empty(),
            lights: scene.lights().iter().map(LightFrame::new).collect(),
            view: None,
            evaluation: Evaluation::General,
            id: next_reference_id(),
            eps: scene.tolerances().on_plane_rel * scene.size(),
        }
    }

    /// One light's reference without its BVH (as [`ExactReference::without_bvh`]): what that
    /// light's mesh evaluates its vertex values and probes with.
    pub(crate) fn of_light(view: LightView<'s>) -> ExactReference<'s> {
        let scene = view.scene();
        ExactReference {
            scene,
            bvh: FaceBvh::empty(),
            lights: vec![LightFrame::new(view.light())],
            view: Some(view),
            evaluation: Evaluation::General,
            id: next_reference_id(),
            eps: scene.tolerances().on_plane_rel * scene.size(),
        }
    }

    /// This reference with its evaluations from lists made as `evaluation` says.
    pub fn with_evaluation(self, evaluation: Evaluation) -> ExactReference<'s> {
        ExactReference { evaluation, ..self }
    }

    /// The scene.
    pub fn scene(&self) -> &'s Scene {
        self.scene
    }

    /// The light's view of a reference [`ExactReference::of_light`] made.
    ///
    /// # Panics
    /// If the reference is every light's.
    pub(crate) fn view(&self) -> LightView<'s> {
        self.view.expect("one light's reference")
    }

    /// Whether the reference's lights are all clear of object `o` (outside its box).
    pub(super) fn light_clear(&self, o: ObjectId) -> bool {
        match self.view {
            Some(v) => v.light_clear(o),
            None => (0..self.scene.lights().len()).all(|k| self.scene.light_view(k).light_clear(o)),
        }
    }

    /// The face BVH (shared with the Monte Carlo check).
    pub fn bvh(&self) -> &FaceBvh {
        &self.bvh
    }

    /// `E*` at `x` with receiver normal `n`, every face of the scene occluding.
    pub fn irradiance(&self, x: DVec3, n: DVec3) -> f64 {
        let mut s = ReferenceScratch::default();
        self.irradiance_with_scratch(
            &SamplePoint {
                face: None,
                position: x,
                normal: n,
            },
            &mut s,
        )
        .0
    }

    /// `E*` at a point of a face (the face itself does not occlude).
    pub fn irradiance_on(&self, face: FaceId, x: DVec3) -> f64 {
        let mut s = ReferenceScratch::default();
        let n = self.scene.face(face).plane.normal;
        self.irradiance_with_scratch(
            &SamplePoint {
                face: Some(face),
                position: x,
                normal: n,
            },
            &mut s,
        )
        .0
    }

    /// `E*` without any occluder: the lights clipped to the horizon only.
    pub fn unoccluded(&self, x: DVec3, n: DVec3) -> f64 {
        let mut s = ReferenceScratch::default();
        let mut e = 0.0;
        for l in &self.lights {
            e += self.unoccluded_light(l, x, n, &mut s);
        }
        e
    }

    /// `E*` of light `index` alone without any occluder (a method that shades each light by
    /// its own visibility needs it).
    ///
    /// # Panics
    /// If the scene has no such light.
    pub fn unoccluded_by(&self, index: usize, x: DVec3, n: DVec3) -> f64 {
        let mut s = ReferenceScratch::default();
        self.unoccluded_light(&self.lights[index], x, n, &mut s)
    }

    /// One light clipped to the horizon only.
    fn unoccluded_light(
        &self,
        l: &LightFrame,
        x: DVec3,
        n: DVec3,
        s: &mut ReferenceScratch,
    ) -> f64 {
        if !self.visible_base(l, x, n, s) {
            return 0.0;
        }
        s.fragments.clear();
        s.fragments.push(s.base.clone());
        self.integrate(l, x, n, &s.fragments, &mut s.batch)
    }

    /// `E*` at many points in parallel.
    pub fn irradiance_many(&self, points: &[SamplePoint]) -> Vec<f64> {
        points
            .par_iter()
            .map_init(ReferenceScratch::default, |s, p| {
                self.irradiance_with_scratch(p, s).0
            })
            .collect()
    }

    /// `E*` at `p` with the light clipped only by the given faces (used to check the
    /// discontinuity mesh's occluder lists).
    pub fn irradiance_with_occluders(
        &self,
        p: &SamplePoint,
        occluders: impl IntoIterator<Item = FaceId>,
    ) -> f64 {
        self.irradiance_with_occluders_scratch(p, occluders, &mut ReferenceScratch::default())
    }

    /// As [`ExactReference::irradiance_with_occluders`], reusing `s`.
    pub fn irradiance_with_occluders_scratch(
        &self,
        p: &SamplePoint,
        occluders: impl IntoIterator<Item = FaceId>,
        s: &mut ReferenceScratch,
    ) -> f64 {
        let mut list = std::mem::take(&mut s.list);
        list.clear();
        list.extend(occluders);
        let e = (0..self.lights.len())
            .map(|li| self.with_occluders(li, p, &list, s))
            .sum();
        s.list = list;
        e
    }

    /// `E*` at `p`, reusing `s`; also returns counts.
    pub fn irradiance_with_scratch(
        &self,
        p: &SamplePoint,
        s: &mut ReferenceScratch,
    ) -> (f64, ReferenceStats) {
        let mut stats = ReferenceStats::default();
        let e = self
            .lights
            .iter()
            .map(|l| self.one_light(l, p, s, &mut stats))
            .sum();
        (e, stats)
    }

    /// `E*` of light `index` alone at `p` (every face occluding), reusing `s`.
    ///
    /// # Panics
    /// If the scene has no such light.
    pub(crate) fn light_irradiance_scratch(
        &self,
        index: usize,
        p: &SamplePoint,
        s: &mut ReferenceScratch,
    ) -> f64 {
        self.one_light(&self.lights[index], p, s, &mut ReferenceStats::default())
    }

    /// One light's part of [`ExactReference::irradiance_with_scratch`].
    fn one_light(
        &self,
        l: &LightFrame,
        p: &SamplePoint,
        s: &mut ReferenceScratch,
        stats: &mut ReferenceStats,
    ) -> f64 {
        let (x, n) = (p.position, p.normal);
        if !self.visible_base(l, x, n, s) {
            return 0.0;
        }
        // Faces that may lie in the pyramid from x to the visible part of the light.
        s.base3.clear();
        s.base3.extend(s.base.iter().map(|q| l.lift(*q)));
        let region = ConvexRegion::pyramid(x, &s.base3);
        s.candidates.clear();
        self.bvh
            .for_each_in_region(&region, |f| s.candidates.push(f));
        stats.candidates += s.candidates.len() as u64;
        s.holes.clear();
        let candidates = std::mem::take(&mut s.candidates);
        for &f in &candidates {
            if Some(f) == p.face {
                continue;
            }
            self.add_face_shadow(l, x, self.scene.face(f), s, stats);
        }
        s.candidates = candidates;
        self.visible(l, x, n, s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::poly2d;
    use crate::model::desc::{LightDesc, ObjectDesc, SceneDesc};
    use crate::reference::lambert::polygon_form_factor;
    use crate::reference::monte_carlo::irradiance_mc;
    use rand::{Rng, SeedableRng};

    /// Irradiance under the centre of a square light of side `s` at height `h`, radiance `l`:
    /// four corner rectangles of the classic closed form.
    fn centre_closed_form(s: f64, h: f64, l: f64) -> f64 {
        let x = 0.5 * s / h;
        let sx = (1.0 + x * x).sqrt();
        let corner = (2.0 * x / sx * (x / sx).atan()) / (2.0 * std::f64::consts::PI);
        std::f64::consts::PI * l * 4.0 * corner
    }

    fn square_light(s: f64, h: f64, l: f64) -> LightDesc {
        LightDesc::rectangle(
            DVec3::new(0.0, h, 0.0),
            DVec3::new(0.5 * s, 0.0, 0.0),
            DVec3::new(0.0, 0.0, 0.5 * s),
            l,
        )
    }

    fn scene(objects: Vec<ObjectDesc>, light: LightDesc) -> Scene {
        Scene::try_new(&SceneDesc {
            objects,
            lights: vec![light],
        })
        .unwrap()
    }

    /// Regression (15cubes, cube 12): at a point on the floor inside the cube's footprint, where
    /// a light edge's line passes within rounding of a vertex of face 57's projection, clipping
    /// produced that vertex twice; the zero-length hole edge made the subtraction keep
    /// everything, and E* read 0.156 instead of 0.
    #[test]
    fn a_repeated_shadow_vertex_does_not_unblock_the_light() {
        let v = DVec3::new;
        let quads = [
            [
                v(2.894121367716354, 0.0, -0.874166229735754),
                v(2.9188025202642462, 0.0, -0.15584011771635387),
                v(2.9188025202642462, 0.71875, -0.15584011771635387),
                v(2.894121367716354, 0.71875, -0.874166229735754),
            ],
            [
                v(3.6124474797357538, 0.0, -0.8988473822836461),
                v(3.6124474797357538, 0.71875, -0.8988473822836461),
                v(3.637128632283646, 0.71875, -0.18052127026424603),
                v(3.637128632283646, 0.0, -0.18052127026424603),
            ],
            [
                v(2.894121367716354, 0.0, -0.874166229735754),
                v(3.6124474797357538, 0.0, -0.8988473822836461),
                v(3.637128632283646, 0.0, -0.18052127026424603),
                v(2.9188025202642462, 0.0, -0.15584011771635387),
            ],
            [
                v(2.894121367716354, 0.71875, -0.874166229735754),
                v(2.9188025202642462, 0.71875, -0.15584011771635387),
                v(3.637128632283646, 0.71875, -0.18052127026424603),
                v(3.6124474797357538, 0.71875, -0.8988473822836461),
            ],
            [
                v(2.894121367716354, 0.0, -0.874166229735754),
                v(2.894121367716354, 0.71875, -0.874166229735754),
                v(3.6124474797357538, 0.71875, -0.8988473822836461),
                v(3.6124474797357538, 0.0, -0.8988473822836461),
            ],
            [
                v(2.9188025202642462, 0.0, -0.15584011771635387),
                v(3.637128632283646, 0.0, -0.18052127026424603),
                v(3.637128632283646, 0.71875, -0.18052127026424603),
                v(2.9188025202642462, 0.71875, -0.15584011771635387),
            ],
        ];
        let cube = ObjectDesc {
            name: "cube12".into(),
            faces: quads
                .iter()
                .map(|q| crate::model::desc::FaceDesc::new(q.to_vec()))
                .collect(),
            is_static: false,
        };
        let floor = ObjectDesc::quad(
            "floor",
            [
                v(-5.0, 0.0, -5.0),
                v(-5.0, 0.0, 5.0),
                v(5.0, 0.0, 5.0),
                v(5.0, 0.0, -5.0),
            ],
        );
        let light = LightDesc {
            vertices: vec![
                v(-2.0, 3.0, -1.25),
                v(2.0, 3.0, -1.25),
                v(2.0, 3.0, 1.25),
                v(-2.0, 3.0, 1.25),
            ],
            radiance: 1.0,
            color: [1.0; 3],
        };
        let s = scene(vec![cube, floor], light);
        let r = ExactReference::new(&s);
        let p = v(3.412390450899458, 0.0, -0.5987760452160269);
        assert_eq!(r.irradiance(p, DVec3::Y), 0.0);
        // Face 0 alone (the cube's -x side) hides a good part of the light from there.
        let sp = SamplePoint {
            face: None,
            position: p,
            normal: DVec3::Y,
        };
        let alone = r.irradiance_with_occluders(&sp, [crate::model::FaceId(0)]);
        assert!(alone < 0.5 * r.unoccluded(p, DVec3::Y), "{alone}");
    }

    #[test]
    fn square_light_over_a_point_matches_the_closed_form() {
        let s = scene(vec![], square_light(1.0, 2.0, 3.0));
        let r = ExactReference::new(&s);
        let e = r.irradiance(DVec3::ZERO, DVec3::Y);
        let exact = centre_closed_form(1.0, 2.0, 3.0);
        assert!((e - exact).abs() < 1e-13 * exact, "{e} vs {exact}");
        assert_eq!(r.unoccluded(DVec3::ZERO, DVec3::Y), e);
    }

    /// A 10 x 10 plate at height 1, over everything under the test lights.
    fn covering_plate() -> ObjectDesc {
        ObjectDesc::quad(
            "plate",
            [
                DVec3::new(-5.0, 1.0, 5.0),
                DVec3::new(5.0, 1.0, 5.0),
                DVec3::new(5.0, 1.0, -5.0),
                DVec3::new(-5.0, 1.0, -5.0),
            ],
        )
    }

    #[test]
    fn a_covering_plate_blocks_everything_and_a_half_plate_half() {
        let plate = covering_plate();
        let s = scene(vec![plate], square_light(1.0, 2.0, 1.0));
        let r = ExactReference::new(&s);
        assert_eq!(r.irradiance(DVec3::ZERO, DVec3::Y), 0.0);
        // A card covering x > 0 exactly under the light: by symmetry, half of the light.
        let half = ObjectDesc::quad(
            "half",
            [
                DVec3::new(0.0, 1.0, 5.0),
                DVec3::new(5.0, 1.0, 5.0),
                DVec3::new(5.0, 1.0, -5.0),
                DVec3::new(0.0, 1.0, -5.0),
            ],
        );
        let s = scene(vec![half], square_light(1.0, 2.0, 1.0));
        let r = ExactReference::new(&s);
        let e = r.irradiance(DVec3::ZERO, DVec3::Y);
        let full = centre_closed_form(1.0, 2.0, 1.0);
        assert!(
            (e - 0.5 * full).abs() < 1e-13 * full,
            "{e} vs {}",
            0.5 * full
        );
        // Cards block from both sides: flip the card's winding, same result.
        let mut flipped = ObjectDesc::quad(
            "half",
            [
                DVec3::new(0.0, 1.0, 5.0),
                DVec3::new(5.0, 1.0, 5.0),
                DVec3::new(5.0, 1.0, -5.0),
                DVec3::new(0.0, 1.0, -5.0),
            ],
        );
        flipped.faces[0].vertices.reverse();
        let s2 = scene(vec![flipped], square_light(1.0, 2.0, 1.0));
        let e2 = ExactReference::new(&s2).irradiance(DVec3::ZERO, DVec3::Y);
        assert!((e - e2).abs() < 1e-15 * full);
    }

    #[test]
    fn a_removed_object_casts_no_shadow() {
        let plate = covering_plate();
        let mut s = scene(vec![plate], square_light(1.0, 2.0, 1.0));
        assert_eq!(
            ExactReference::new(&s).irradiance(DVec3::ZERO, DVec3::Y),
            0.0
        );
        s.remove_object(crate::model::ObjectId(0)).unwrap();
        let e = ExactReference::new(&s).irradiance(DVec3::ZERO, DVec3::Y);
        let full = centre_closed_form(1.0, 2.0, 1.0);
        assert!((e - full).abs() < 1e-13 * full, "{e} vs {full}");
    }

    #[test]
    fn points_on_or_behind_the_light_get_zero_and_faces_in_its_plane_do_not_block() {
        // A ceiling in the light's plane, covering it.
        let ceiling = ObjectDesc::quad(
            "ceiling",
            [
                DVec3::new(-5.0, 2.0, -5.0),
                DVec3::new(5.0, 2.0, -5.0),
                DVec3::new(5.0, 2.0, 5.0),
                DVec3::new(-5.0, 2.0, 5.0),
            ],
        );
        let s = scene(vec![ceiling], square_light(1.0, 2.0, 1.0));
        let r = ExactReference::new(&s);
        let e = r.irradiance(DVec3::ZERO, DVec3::Y);
        let full = centre_closed_form(1.0, 2.0, 1.0);
        assert!((e - full).abs() < 1e-13 * full);
        assert_eq!(r.irradiance(DVec3::new(0.0, 2.0, 0.0), -DVec3::Y), 0.0);
        assert_eq!(r.irradiance(DVec3::new(0.3, 2.5, 0.1), DVec3::Y), 0.0);
        // The light below the receiver's horizon.
        assert_eq!(r.irradiance(DVec3::ZERO, -DVec3::Y), 0.0);
    }

    #[test]
    fn a_wall_beside_the_light_sees_only_the_part_above_its_horizon() {
        // Receiver normal +x at x = 0 under the light's centre: only the half of the light with
        // x > 0 is above the horizon. No closed form at hand, so compare with Monte Carlo.
        let s = scene(vec![], square_light(1.0, 2.0, 1.0));
        let r = ExactReference::new(&s);
        let x = DVec3::new(0.0, 1.5, 0.0);
        let e = r.irradiance(x, DVec3::X);
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        let mc = irradiance_mc(&s, r.bvh(), x, DVec3::X, None, 64, &mut rng);
        assert!(e > 0.0);
        assert!((e - mc.mean).abs() < 3.0 * mc.std_error, "{e} vs {mc:?}");
    }

    /// Disjoint shadows are taken out by differences of form factors, others by cutting the
    /// base into fragments: over random shadows on a square light, the two agree, and
    /// `pairwise_disjoint` says apart exactly the pairs that share no area.
    #[test]
    fn disjoint_shadows_give_what_cutting_fragments_gives() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
        let base = vec![
            DVec2::new(-1.0, -1.0),
            DVec2::new(1.0, -1.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(-1.0, 1.0),
        ];
        let lift = |q: &DVec2| DVec3::new(q.x, 1.5, q.y);
        let (x, n) = (DVec3::new(0.3, 0.0, -0.2), DVec3::Y);
        // (Counter-clockwise in (x, z) is clockwise seen from below: the signs are all
        // negative, which the comparison does not mind.)
        let ff = |p: &[DVec2]| polygon_form_factor(x, n, p.iter().map(lift));
        let (mut tried, mut disjoint) = (0, 0);
        for _ in 0..400 {
            let mut holes = Polygons::default();
            for _ in 0..rng.random_range(1..4) {
                let c = DVec2::new(rng.random_range(-1.2..1.2), rng.random_range(-1.2..1.2));
                let mut pts: Vec<DVec2> = (0..5)
                    .map(|_| {
                        c + DVec2::new(rng.random_range(-0.6..0.6), rng.random_range(-0.6..0.6))
                    })
                    .collect();
                poly2d::convex_hull(&mut pts, &mut Vec::new());
                let mut out = Vec::new();
                for i in 0..4 {
                    let (p, e) = (base[i], base[(i + 1) % 4] - base[i]);
                    let a = DVec2::new(-e.y, e.x);
                    poly2d::clip_halfplane(&pts, a, -a.dot(p), &mut out);
                    std::mem::swap(&mut pts, &mut out);
                }
                if pts.len() >= 3 {
                    holes.push(&pts);
                }
            }
            // Brute force: the area two shadows share.
            let shared = |a: &[DVec2], b: &[DVec2]| {
                let (mut pts, mut out) = (a.to_vec(), Vec::new());
                for i in 0..b.len() {
                    let (p, e) = (b[i], b[(i + 1) % b.len()] - b[i]);
                    let nrm = DVec2::new(-e.y, e.x);
                    poly2d::clip_halfplane(&pts, nrm, -nrm.dot(p), &mut out);
                    std::mem::swap(&mut pts, &mut out);
                }
                if pts.len() < 3 {
                    0.0
                } else {
                    poly2d::signed_area(&pts)
                }
            };
            let k = holes.len();
            let overlap = (0..k)
                .flat_map(|i| (i + 1..k).map(move |j| (i, j)))
                .map(|(i, j)| shared(holes.get(i), holes.get(j)))
                .fold(0.0, f64::max);
            let apart = poly2d::pairwise_disjoint(&holes);
            assert_eq!(apart, overlap <= 1e-12, "overlap {overlap}");
            tried += 1;
            if !apart {
                continue;
            }
            disjoint += 1;
            let by_difference = ff(&base) - (0..k).map(|i| ff(holes.get(i))).sum::<f64>();
            let mut frags = vec![base.clone()];
            let mut scratch = Scratch::default();
            for i in 0..k {
                poly2d::subtract_convex(&mut frags, holes.get(i), 0.0, &mut scratch);
            }
            let by_cutting: f64 = frags.iter().map(|f| ff(f)).sum();
            assert!(
                (by_difference - by_cutting).abs() <= 1e-12 * ff(&base).abs(),
                "{by_difference} vs {by_cutting}"
            );
        }
        assert!(
            disjoint > 100 && tried - disjoint > 50,
            "{disjoint} of {tried}"
        );
    }

    #[test]
    fn results_do_not_depend_on_scale() {
        let make = |k: f64| {
            let mut b = ObjectDesc::cuboid(
                "box",
                DVec3::new(-0.3, 0.0, -0.2) * k,
                DVec3::new(0.4, 0.7, 0.5) * k,
            );
            b.faces.remove(2);
            let mut l = square_light(1.2 * k, 2.0 * k, 5.0);
            l.vertices.iter_mut().for_each(|v| v.x += 0.2 * k);
            scene(vec![b], l)
        };
        let (m, mm) = (make(1.0), make(1000.0));
        let (r, rr) = (ExactReference::new(&m), ExactReference::new(&mm));
        for p in [
            DVec3::new(0.45, 0.0, 0.1),
            DVec3::new(0.41, 0.0, 0.55),
            DVec3::new(-0.9, 0.0, -0.6),
            DVec3::new(0.0, 0.0, 0.0),
        ] {
            let a = r.irradiance(p, DVec3::Y);
            let b = rr.irradiance(p * 1000.0, DVec3::Y);
            assert!((a - b).abs() <= 1e-9 * a.max(1e-300), "{p}: {a} vs {b}");
        }
    }

    /// A 6 x 6 floor at y = 0, facing up.
    fn floor_6x6() -> ObjectDesc {
        ObjectDesc::square_floor(3.0)
    }

    #[test]
    fn matches_monte_carlo_around_a_box_on_a_floor() {
        let floor = floor_6x6();
        let cube = ObjectDesc::cuboid(
            "cube",
            DVec3::new(-0.5, 0.0, -0.5),
            DVec3::new(0.5, 1.0, 0.5),
        );
        let s = scene(vec![floor, cube], square_light(2.0, 2.5, 1.0));
        let r = ExactReference::new(&s);
        let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
        let mut in_penumbra = 0;
        for p in [
            DVec3::new(0.6, 0.0, 0.0),
            DVec3::new(0.501, 0.0, 0.2),
            DVec3::new(1.2, 0.0, 0.9),
            DVec3::new(-2.0, 0.0, 0.3),
            DVec3::new(0.7, 0.0, 0.7),
        ] {
            let e = r.irradiance_on(crate::model::FaceId(0), p);
            let full = r.unoccluded(p, DVec3::Y);
            if e > 0.0 && e < full * 0.999 {
                in_penumbra += 1;
            }
            let mc = irradiance_mc(
                &s,
                r.bvh(),
                p,
                DVec3::Y,
                Some(crate::model::FaceId(0)),
                48,
                &mut rng,
            );
            assert!(
                (e - mc.mean).abs() <= 3.0 * mc.std_error + 1e-12,
                "{p}: {e} vs {mc:?}"
            );
        }
        assert!(in_penumbra >= 3);
    }

    /// A box from `lo` to `hi` turned by `rx` about x, then `ry` about y, then moved to `at`.
    fn tilted_box(lo: DVec3, hi: DVec3, at: DVec3, ry: f64, rx: f64) -> ObjectDesc {
        let mut b = ObjectDesc::cuboid("tilted", lo, hi);
        let m = glam::DAffine3::from_translation(at)
            * glam::DAffine3::from_rotation_y(ry)
            * glam::DAffine3::from_rotation_x(rx);
        for f in &mut b.faces {
            for v in &mut f.vertices {
                *v = m.transform_point3(*v);
            }
        }
        b
    }

    /// A convex solid above a point: its outline walked through the faces' twins is the hull
    /// of its listed faces' images (the same corners, to rounding), and the walk succeeds
    /// wherever the outline is strictly convex.
    #[test]
    fn a_solids_outline_is_the_hull_of_its_faces_images() {
        let tilted = tilted_box(
            DVec3::new(-0.4, -0.25, -0.3),
            DVec3::new(0.4, 0.25, 0.3),
            DVec3::new(0.3, 1.2, -0.2),
            0.7,
            0.5,
        );
        let s = scene(vec![floor_6x6(), tilted], square_light(1.5, 2.5, 1.0));
        let r = ExactReference::new(&s);
        let l = &r.lights[0];
        let faces: Vec<FaceId> = (1..s.faces().len() as u32).map(FaceId).collect();
        let mut rng = rand_pcg::Pcg64::seed_from_u64(9);
        let (mut walked, mut compared) = (0, 0);
        for _ in 0..300 {
            let x = DVec3::new(
                rng.random_range(-3.0..3.0),
                0.0,
                rng.random_range(-3.0..3.0),
            );
            let mut a = ReferenceScratch::default();
            if !r.visible_base(l, x, DVec3::Y, &mut a) || !r.well_above(l, x, &faces) {
                continue;
            }
            let mut b = ReferenceScratch::default();
            r.visible_base(l, x, DVec3::Y, &mut b);
            let mut stats = ReferenceStats::default();
            if !r.add_solid_outline(l, x, &faces, &mut a, &mut stats) {
                continue;
            }
            walked += 1;
            r.add_solid_shadow(l, x, &faces, &mut b, &mut stats);
            assert_eq!(a.holes.len(), b.holes.len(), "at {x}");
            if a.holes.len() == 1 {
                let (p, q) = (a.holes.get(0), b.holes.get(0));
                assert_eq!(p.len(), q.len(), "at {x}: {p:?} vs {q:?}");
                for v in p {
                    let near = q
                        .iter()
                        .map(|w| w.distance(*v))
                        .fold(f64::INFINITY, f64::min);
                    assert!(near <= 1e-9 * l.size, "at {x}: {v} not in {q:?}");
                }
                compared += 1;
            }
        }
        assert!(
            walked >= 250 && compared >= 20,
            "{walked} walked, {compared} compared"
        );
    }

    /// The hull of a convex solid's face shadows (taken when a list holds two faces of one
    /// solid or more) against the faces one by one (the BVH query's path), on a floor, a wall
    /// and a block's top, around a block standing on the floor (contacts), one floating and
    /// tilted, and a two-block object (two solids): equal to rounding at every point.
    #[test]
    fn a_solid_taken_whole_blocks_what_its_faces_do() {
        let floor = floor_6x6();
        let wall = ObjectDesc::quad(
            "wall",
            [
                DVec3::new(-3.0, 0.0, -3.0),
                DVec3::new(3.0, 0.0, -3.0),
                DVec3::new(3.0, 3.0, -3.0),
                DVec3::new(-3.0, 3.0, -3.0),
            ],
        );
        let standing = ObjectDesc::cuboid(
            "standing",
            DVec3::new(-0.5, 0.0, -0.5),
            DVec3::new(0.5, 1.0, 0.5),
        );
        let tilted = tilted_box(
            DVec3::new(-0.3, -0.2, -0.3),
            DVec3::new(0.3, 0.2, 0.3),
            DVec3::new(1.2, 1.4, -1.0),
            0.5,
            0.4,
        );
        let mut pair = ObjectDesc::cuboid(
            "pair",
            DVec3::new(-1.6, 0.3, 0.8),
            DVec3::new(-1.0, 0.5, 1.4),
        );
        pair.faces.extend(
            ObjectDesc::cuboid("b", DVec3::new(-0.9, 0.9, 0.8), DVec3::new(-0.5, 1.1, 1.2)).faces,
        );
        let s = scene(
            vec![floor, wall, standing, tilted, pair],
            square_light(1.5, 2.5, 1.0),
        );
        // The boxes are convex solids (the pair two of them); floor and wall are none.
        assert!(s.faces()[0].solid.is_none() && s.faces()[1].solid.is_none());
        let solids = |o: usize| {
            let obj = &s.objects()[o];
            let mut k: Vec<_> = obj.face_ids().filter_map(|f| s.face(f).solid).collect();
            k.dedup();
            k
        };
        assert_eq!(
            (solids(2), solids(3), solids(4)),
            (vec![0], vec![0], vec![0, 1])
        );
        let r = ExactReference::new(&s);
        let all: Vec<FaceId> = (2..s.faces().len() as u32).map(FaceId).collect();
        let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
        let mut partial = 0;
        let check = |face: u32, x: DVec3| {
            let n = s.face(FaceId(face)).plane.normal;
            let p = SamplePoint {
                face: Some(FaceId(face)),
                position: x,
                normal: n,
            };
            let whole = r.irradiance_with_occluders(&p, all.iter().copied());
            let (by_face, _) = r.irradiance_with_scratch(&p, &mut ReferenceScratch::default());
            let full = r.unoccluded(x, n);
            assert!(
                (whole - by_face).abs() <= 1e-9 * full,
                "{x}: {whole} vs {by_face} (full {full})"
            );
            (by_face > 1e-6 * full && by_face < 0.999 * full) as usize
        };
        for _ in 0..400 {
            let (u, v) = (rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0));
            partial += check(0, DVec3::new(u, 0.0, v));
            partial += check(1, DVec3::new(u, 0.5 * (v + 3.0), -3.0));
        }
        // Along the standing block's foot (contact) and on its top (its own solid).
        for i in 0..=40 {
            let t = -0.5 + i as f64 / 40.0;
            partial += check(0, DVec3::new(t, 0.0, 0.5 + 1e-9));
            partial += check(0, DVec3::new(0.5 + 1e-7, 0.0, t));
        }
        let top = s.objects()[2]
            .face_ids()
            .find(|&f| s.face(f).plane.normal.y > 0.5)
            .unwrap();
        for _ in 0..50 {
            let (u, v) = (rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5));
            partial += check(top.0, DVec3::new(u, 1.0, v));
        }
        assert!(partial > 150, "{partial} points in penumbrae");
    }
}
