//! The shadow volumes of one occluder on one receiver, cut by the receiver's plane: the
//! penumbra and umbra polygons and the internal emitter-EV segments, in the receiver's frame.
//!
//! The light is first clipped to the receiver's front half-space (the receiver only sees that
//! part), and the occluder to the region in front of both the receiver and the light (only
//! that part can stand between them). Every emitter-EV plane, through a light edge and an
//! occluder vertex or a light vertex and an occluder edge, is then classified:
//! - *separating* (light and occluder on opposite sides): a penumbra boundary, the inside being
//!   the occluder's side;
//! - *supporting* (both on the same side): an umbra boundary, the inside being their side;
//! - otherwise an internal critical surface, whose wedge meets the receiver's plane in the
//!   segment between the projections of its moving vertex (through homogeneous coordinates,
//!   clipped before dividing, so projections at or past infinity are exact).
//!
//! Which side of a plane through a light corner and an occluder edge the occluder lies on is
//! decided by the occluder's orientation (its interior is left of the edge about its normal),
//! not by testing its corners: a face read from a file has the corners along a long edge a
//! rounding error off its line, on both sides of such a plane.
//!
//! When the light is wholly on one side of the occluder's plane, the shadow lies on the other
//! side of it. EEE surfaces and non-emitter EV surfaces are ignored, as in the paper.

use glam::{DVec2, DVec3};

pub(crate) use super::ev_planes::Surroundings;
use super::ev_planes::{EvPlane, ev_planes};
pub use super::shadow_edges::EdgeKind;
pub(crate) use super::shadow_edges::{Critical, ShadowEdge, SingleShadow};
pub(super) use super::shadow_edges::{
    ShadowEdgeSeed, Tag, Tagged, clip_tagged, edges_of, sides, tagged_area,
};
pub(super) use super::slab::light_in_front;
use super::slab::{Slab, clip_to_slab};
use crate::geom::line2::Line2;
use crate::geom::polygon::{self, Plane};
use crate::geom::predicates::Sign;
use crate::geom::tolerances::ShadowTolerances;
use crate::model::FaceId;
use crate::volumes::frame::{ReceiverFrame, Restricted};

/// The shadow of occluder `occluder` (vertices `occ`) on the receiver of `frame`, from the light
/// polygon `light` (with plane `light_plane`). `None` if the penumbra misses the receiver.
///
/// The steps: the light and the occluder clipped to the slab where shadows fall
/// ([`clip_to_slab`]); the candidate EV planes of their edges and vertices ([`ev_planes`]);
/// each plane classified against both as a penumbra boundary (cutting the receiver's polygon
/// down to the penumbra), an umbra support or an internal surface ([`cut_penumbra`]); the
/// umbra, the penumbra cut by the supports ([`umbra_of`]); the internal segments and contact
/// edges within the penumbra ([`internal_edges`]).
pub(crate) fn single_shadow(
    frame: &ReceiverFrame,
    light: &[DVec3],
    light_plane: &Plane,
    occluder: FaceId,
    occ: &[DVec3],
    around: Option<&Surroundings>,
    tol: &ShadowTolerances,
) -> Option<SingleShadow> {
    let slab = clip_to_slab(frame, light, light_plane, occ, tol)?;
    let o_plane = {
        let n = polygon::newell_normal(occ);
        Plane::from_point_normal(polygon::centroid_of_vertices(occ), n.normalize())
    };
    let planes = ev_planes(frame, &slab, &o_plane, around, tol.eps3);
    let (light_pos, light_neg) = sides(light, o_plane.normal, o_plane.offset, tol.eps3);
    let offending = light_pos && light_neg;
    // The occluder can hide all of the light only if the light is strictly on one side of its
    // plane: a light vertex on the plane always stays visible past it.
    let light_touches_plane = light
        .iter()
        .any(|v| Sign::with_tolerance(o_plane.distance(*v), tol.eps3) == Sign::Zero);
    let side = OccluderPlane {
        plane: o_plane,
        light_pos,
        offending,
    };
    let cut = cut_penumbra(frame, light_plane, &side, &slab, &planes, tol)?;
    let penumbra_poly: Vec<DVec2> = cut.tagged.iter().map(|x| x.0).collect();
    let penumbra = edges_of(&cut.tagged, |_| true);
    let has_umbra = !offending && !cut.umbra_missing && !light_touches_plane;
    let (umbra_poly, umbra) = umbra_of(&cut.tagged, &cut.umbra_lines, has_umbra, tol);
    let internal = internal_edges(frame, &slab, &penumbra_poly, &cut.internal_planes, tol);
    Some(SingleShadow {
        occluder,
        penumbra_poly,
        penumbra,
        umbra_poly,
        umbra,
        internal,
    })
}

/// What classifying the EV planes gave: the penumbra polygon (its edges tagged with what made
/// them), the umbra's supporting lines, the internal planes, and whether a support misses the
/// receiver (then there is no umbra on it).
struct Cut<'p> {
    tagged: Tagged,
    umbra_lines: Vec<(Line2, EdgeKind)>,
    internal_planes: Vec<&'p EvPlane>,
    umbra_missing: bool,
}

/// The occluder's plane and where the light lies against it.
struct OccluderPlane {
    plane: Plane,
    /// Some of the light is on its positive side.
    light_pos: bool,
    /// The plane cuts the light (light on both sides).
    offending: bool,
}

/// The receiver's polygon cut down to the penumbra: to the part in front of the light, beyond
/// the occluder's plane (unless the plane cuts the light), and inside every separating plane;
/// the supporting planes kept for the umbra, the rest as internal. `None` when the penumbra
/// misses the receiver.
fn cut_penumbra<'p>(
    frame: &ReceiverFrame,
    light_plane: &Plane,
    side: &OccluderPlane,
    slab: &Slab,
    planes: &'p [EvPlane],
    tol: &ShadowTolerances,
) -> Option<Cut<'p>> {
    let mut tagged: Tagged = frame.poly.iter().map(|&p| (p, Tag::Boundary)).collect();
    // Only the part of the receiver in front of the light can be shadowed.
    match frame.restrict(light_plane.normal, light_plane.offset, 1.0) {
        Restricted::Line(line) => {
            tagged = clip_tagged(&tagged, &line, Tag::Boundary, tol.eps2);
            if tagged.is_empty() {
                return None;
            }
        }
        Restricted::All => {}
        Restricted::Nothing => return None,
    }
    let mut umbra_lines: Vec<(Line2, EdgeKind)> = Vec::new();
    let mut internal_planes: Vec<&EvPlane> = Vec::new();
    let mut umbra_missing = false;
    let (o_plane, offending) = (&side.plane, side.offending);
    // Not offending: the shadow is beyond the occluder's plane, away from the light.
    if !offending {
        let sign = if side.light_pos { -1.0 } else { 1.0 };
        match frame.restrict(o_plane.normal, o_plane.offset, sign) {
            Restricted::Line(line) => {
                let seed = ShadowEdgeSeed {
                    line,
                    kind: EdgeKind::D0,
                    smooth: false,
                    critical: Critical::None,
                };
                tagged = clip_tagged(&tagged, &line, Tag::Edge(seed), tol.eps2);
                umbra_lines.push((line, EdgeKind::D0));
            }
            Restricted::All => {}
            Restricted::Nothing => return None,
        }
    }
    for p in planes {
        let scale = p.n.length();
        let eps = tol.eps3 * scale;
        let (lpos, lneg) = sides(&slab.lr, p.n, p.c, eps);
        let light_side = match (lpos, lneg) {
            (true, false) => 1.0,
            (false, true) => -1.0,
            _ => 0.0,
        };
        let occ_side = p
            .occ_side
            .unwrap_or_else(|| match sides(&slab.o2, p.n, p.c, eps) {
                (true, false) => 1.0,
                (false, true) => -1.0,
                _ => 0.0,
            });
        if light_side != 0.0 && occ_side == -light_side {
            // Separating: penumbra boundary, inside on the occluder's side.
            let kind = if p.contact {
                EdgeKind::D0
            } else {
                EdgeKind::Penumbra
            };
            match frame.restrict(p.n, p.c, occ_side) {
                Restricted::Line(line) => {
                    let seed = ShadowEdgeSeed {
                        line,
                        kind,
                        smooth: p.smooth,
                        critical: p.critical,
                    };
                    tagged = clip_tagged(&tagged, &line, Tag::Edge(seed), tol.eps2);
                    if tagged.is_empty() {
                        return None;
                    }
                }
                Restricted::All => {}
                Restricted::Nothing => return None,
            }
        } else if light_side != 0.0 && occ_side == light_side && offending {
            // A supporting plane of an occluder whose plane cuts the light bounds no umbra (there
            // is none), but it is still a critical surface.
            internal_planes.push(p);
        } else if light_side != 0.0 && occ_side == light_side {
            let kind = if p.contact {
                EdgeKind::D0
            } else {
                EdgeKind::Umbra
            };
            match frame.restrict(p.n, p.c, occ_side) {
                Restricted::Line(line) => umbra_lines.push((line, kind)),
                Restricted::All => {}
                Restricted::Nothing => umbra_missing = true,
            }
        } else if light_side != 0.0 || occ_side != 0.0 {
            internal_planes.push(p);
        }
    }
    if tagged.len() < 3 || tagged_area(&tagged) <= tol.min_area {
        return None;
    }
    Some(Cut {
        tagged,
        umbra_lines,
        internal_planes,
        umbra_missing,
    })
}

/// The umbra: the penumbra polygon `tagged` cut by the supporting lines, if it has one (and it
/// is not empty); its polygon and edges.
fn umbra_of(
    tagged: &Tagged,
    umbra_lines: &[(Line2, EdgeKind)],
    mut has_umbra: bool,
    tol: &ShadowTolerances,
) -> (Vec<DVec2>, Vec<ShadowEdge>) {
    let mut umbra_tagged: Tagged = tagged.iter().map(|&(p, _)| (p, Tag::Boundary)).collect();
    for (line, kind) in umbra_lines {
        if !has_umbra {
            break;
        }
        let seed = ShadowEdgeSeed {
            line: *line,
            kind: *kind,
            smooth: false,
            critical: Critical::None,
        };
        umbra_tagged = clip_tagged(&umbra_tagged, line, Tag::Edge(seed), tol.eps2);
        has_umbra = !umbra_tagged.is_empty();
    }
    if has_umbra && tagged_area(&umbra_tagged) > tol.min_area {
        (
            umbra_tagged.iter().map(|x| x.0).collect(),
            edges_of(&umbra_tagged, |_| true),
        )
    } else {
        (Vec::new(), Vec::new())
    }
}

/// The internal segments, clipped to the penumbra polygon in homogeneous coordinates (so a
/// plane reaching the receiver's horizon is clipped before it is divided); and first the
/// occluder's edges lying on the receiver (contacts: value discontinuities).
fn internal_edges(
    frame: &ReceiverFrame,
    slab: &Slab,
    penumbra_poly: &[DVec2],
    internal_planes: &[&EvPlane],
    tol: &ShadowTolerances,
) -> Vec<ShadowEdge> {
    let Slab { o2, on_r, .. } = slab;
    let no = o2.len();
    let mut internal = Vec::new();
    for i in 0..no {
        let j = (i + 1) % no;
        if on_r[i] && on_r[j] {
            let (a, b) = (frame.to_2d(o2[i]), frame.to_2d(o2[j]));
            if let Some(e) = clip_to_polygon(a, b, penumbra_poly, EdgeKind::D0, tol) {
                internal.push(e);
            }
        }
    }
    let m = penumbra_poly.len();
    for p in internal_planes.iter().filter(|p| !p.smooth) {
        let mut seg = vec![p.ends.0, p.ends.1];
        let mut tmp = Vec::new();
        clip_segment_hom(&seg, DVec3::Z, &mut tmp);
        std::mem::swap(&mut seg, &mut tmp);
        for i in 0..m {
            if seg.len() < 2 {
                break;
            }
            let (a, b) = (penumbra_poly[i], penumbra_poly[(i + 1) % m]);
            let e = b - a;
            let nrm = DVec2::new(-e.y, e.x);
            clip_segment_hom(&seg, DVec3::new(nrm.x, nrm.y, -nrm.dot(a)), &mut tmp);
            std::mem::swap(&mut seg, &mut tmp);
        }
        if seg.len() < 2 || seg[0].z <= 0.0 || seg[1].z <= 0.0 {
            continue;
        }
        let a = DVec2::new(seg[0].x / seg[0].z, seg[0].y / seg[0].z);
        let b = DVec2::new(seg[1].x / seg[1].z, seg[1].y / seg[1].z);
        if !(a.is_finite() && b.is_finite()) || (b - a).length() <= tol.eps2 {
            continue;
        }
        if let Some(line) = Line2::through(a, b) {
            internal.push(ShadowEdge {
                line,
                kind: EdgeKind::Internal,
                segment: (a, b),
                smooth: false,
                critical: p.critical,
            });
        }
    }
    internal
}

/// The edges of face `occ` that lie on the receiver's plane, clipped to the receiver: where it
/// touches the receiver (D0 contacts).
pub(crate) fn contact_segments(
    frame: &ReceiverFrame,
    occ: &[DVec3],
    tol: &ShadowTolerances,
) -> Vec<ShadowEdge> {
    let n = occ.len();
    let on: Vec<bool> = occ
        .iter()
        .map(|v| frame.plane.distance(*v).abs() <= tol.eps3)
        .collect();
    let mut out = Vec::new();
    for i in 0..n {
        let j = (i + 1) % n;
        if !(on[i] && on[j]) || on.iter().all(|&x| x) {
            continue;
        }
        let (a, b) = (frame.to_2d(occ[i]), frame.to_2d(occ[j]));
        if let Some(e) = clip_to_polygon(a, b, &frame.poly, EdgeKind::D0, tol) {
            out.push(e);
        }
    }
    out
}

/// The segment `a -> b` clipped to the convex polygon `poly`, as an edge of `kind`.
fn clip_to_polygon(
    a: DVec2,
    b: DVec2,
    poly: &[DVec2],
    kind: EdgeKind,
    tol: &ShadowTolerances,
) -> Option<ShadowEdge> {
    let mut seg = vec![DVec3::new(a.x, a.y, 1.0), DVec3::new(b.x, b.y, 1.0)];
    let mut tmp = Vec::new();
    let m = poly.len();
    for k in 0..m {
        let (p0, p1) = (poly[k], poly[(k + 1) % m]);
        let e = p1 - p0;
        let nrm = DVec2::new(-e.y, e.x);
        clip_segment_hom(&seg, DVec3::new(nrm.x, nrm.y, -nrm.dot(p0)), &mut tmp);
        std::mem::swap(&mut seg, &mut tmp);
        if seg.len() < 2 {
            return None;
        }
    }
    let (a, b) = (seg[0].truncate() / seg[0].z, seg[1].truncate() / seg[1].z);
    if (b - a).length() <= tol.eps2 {
        return None;
    }
    Line2::through(a, b).map(|line| ShadowEdge {
        line,
        kind,
        segment: (a, b),
        smooth: false,
        critical: Critical::None,
    })
}

/// Clips the homogeneous segment `seg` (two points) to `plane . h >= 0`.
fn clip_segment_hom(seg: &[DVec3], plane: DVec3, out: &mut Vec<DVec3>) {
    out.clear();
    if seg.len() < 2 {
        return;
    }
    let (a, b) = (seg[0], seg[1]);
    let (da, db) = (plane.dot(a), plane.dot(b));
    match (Sign::of(da), Sign::of(db)) {
        (Sign::Negative, Sign::Negative) => {}
        (Sign::Negative, _) => {
            out.push(a + (b - a) * (da / (da - db)));
            out.push(b);
        }
        (_, Sign::Negative) => {
            out.push(a);
            out.push(a + (b - a) * (da / (da - db)));
        }
        _ => {
            out.push(a);
            out.push(b);
        }
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::geom::poly2d;
    use crate::model::desc::{LightDesc, ObjectDesc, SceneDesc};
    use crate::reference::exact::{ExactReference, SamplePoint};
    use crate::scene::Scene;
    use rand::SeedableRng;

    fn inside(poly: &[DVec2], p: DVec2, margin: f64) -> Option<bool> {
        if poly.len() < 3 {
            return Some(false);
        }
        let n = poly.len();
        let mut min_d = f64::INFINITY;
        for i in 0..n {
            let l = Line2::through(poly[i], poly[(i + 1) % n]).unwrap();
            min_d = min_d.min(l.distance(p));
        }
        if min_d.abs() < margin {
            None
        } else {
            Some(min_d > 0.0)
        }
    }

    /// For random points of every receiver: in the penumbra polygon exactly where the occluder
    /// hides part of the light, in the umbra polygon exactly where it hides all of it.
    fn check_scene(desc: &SceneDesc, seed: u64) -> usize {
        let scene = Scene::try_new(desc).unwrap();
        let r = ExactReference::new(&scene);
        let light = scene.light();
        let tol = scene.shadow_tolerances();
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        let mut checked = 0;
        for rid in scene.receivers() {
            let rf = scene.face(rid);
            let frame = ReceiverFrame::new(rf);
            for (oi, of) in scene.faces().iter().enumerate() {
                let oid = FaceId(oi as u32);
                // A face of a convex solid hides nothing from another (the mesh never pairs
                // them, and a list of one of them reads a point on the other as inside).
                if oid == rid
                    || (of.solid.is_some() && of.solid == rf.solid && of.object == rf.object)
                {
                    continue;
                }
                let sh = single_shadow(
                    &frame,
                    &light.vertices,
                    &light.plane,
                    oid,
                    &of.vertices,
                    None,
                    &tol,
                );
                for _ in 0..40 {
                    let p3 =
                        crate::geom::polygon_sampling::point_in_polygon(&rf.vertices, &mut rng);
                    let p2 = frame.to_2d(p3);
                    let sp = SamplePoint {
                        face: Some(rid),
                        position: p3,
                        normal: rf.plane.normal,
                    };
                    let full = r.irradiance_with_occluders(&sp, []);
                    let e = r.irradiance_with_occluders(&sp, [oid]);
                    if full <= 0.0 {
                        continue; // behind the light's plane: nothing to hide
                    }
                    let margin = 1e-6 * scene.size();
                    let (in_pen, in_umb) = match &sh {
                        None => (Some(false), Some(false)),
                        Some(s) => (
                            inside(&s.penumbra_poly, p2, margin),
                            inside(&s.umbra_poly, p2, margin),
                        ),
                    };
                    if let Some(in_pen) = in_pen {
                        let blocked = e < full * (1.0 - 1e-9);
                        assert_eq!(
                            in_pen, blocked,
                            "receiver {rid:?} occluder {oid:?} at {p3}: E {e} of {full}"
                        );
                        checked += 1;
                    }
                    if let Some(in_umb) = in_umb {
                        let dark = e <= full * 1e-12;
                        assert_eq!(
                            in_umb, dark,
                            "umbra: receiver {rid:?} occluder {oid:?} at {p3}: E {e} of {full}"
                        );
                    }
                }
                if let Some(s) = &sh {
                    assert!(poly2d::signed_area(&s.penumbra_poly) > 0.0);
                    for e in s.internal.iter() {
                        for p in [e.segment.0, e.segment.1] {
                            let n = s.penumbra_poly.len();
                            let d = (0..n)
                                .map(|i| {
                                    Line2::through(s.penumbra_poly[i], s.penumbra_poly[(i + 1) % n])
                                        .unwrap()
                                        .distance(p)
                                })
                                .fold(f64::INFINITY, f64::min);
                            assert!(
                                d >= -1e-9 * scene.size(),
                                "internal segment end {p} outside by {d}"
                            );
                        }
                    }
                }
            }
        }
        checked
    }

    /// A tube as a file holds it: a regular `sides`-gon of radius `r` swept from `a` to `b` in
    /// `segments` pieces, each side one face whose corners along its two long edges are
    /// rounded to `f32` (a rounding error off their line, on either side of it), and its two
    /// caps. Faces outward, corners shared exactly (one closed convex solid).
    pub(in crate::volumes) fn tube(
        a: DVec3,
        b: DVec3,
        r: f64,
        sides: usize,
        segments: usize,
    ) -> ObjectDesc {
        let axis = (b - a).normalize();
        let u = axis.any_orthonormal_vector();
        let w = axis.cross(u);
        let f32ed = |p: DVec3| p.as_vec3().as_dvec3();
        let ring = |i: usize, k: usize| {
            let t = std::f64::consts::TAU * (k % sides) as f64 / sides as f64;
            let o = a + (b - a) * (i as f64 / segments as f64);
            f32ed(o + r * (t.cos() * u + t.sin() * w))
        };
        let mut faces = Vec::new();
        for k in 0..sides {
            // Up one long edge and back down the one before it: outward about the axis.
            let mut v: Vec<DVec3> = (0..=segments).map(|i| ring(i, k + 1)).collect();
            v.extend((0..=segments).rev().map(|i| ring(i, k)));
            faces.push(v);
        }
        faces.push((0..sides).rev().map(|k| ring(0, k)).collect());
        faces.push((0..sides).map(|k| ring(segments, k)).collect());
        ObjectDesc {
            name: "tube".into(),
            faces: faces
                .into_iter()
                .map(|vertices| crate::model::desc::FaceDesc {
                    vertices,
                    albedo: [0.8; 3],
                })
                .collect(),
            is_static: false,
        }
    }

    /// A long tube at a slant under a light far wider than it: no face of it hides all of the
    /// light anywhere. Its side faces' corners along each long edge are a rounding error off
    /// its line; a plane through the light's corner and a piece of that edge had corners on
    /// both sides of it, was taken for neither a separating nor a supporting plane, and the
    /// umbra lost those bounds: a long strip of the floor under the tube went dark where half
    /// the light is seen (the other mesher's `eee-case`).
    #[test]
    fn a_thin_face_with_noisy_long_edges_has_no_umbra_under_a_wide_light() {
        let tube = tube(
            DVec3::new(-0.3, 0.9, -2.7),
            DVec3::new(0.4, 1.4, 3.2),
            0.36,
            16,
            32,
        );
        let desc = SceneDesc {
            objects: vec![floor(), tube],
            lights: vec![LightDesc::rectangle(
                DVec3::new(0.0, 7.2, 0.0),
                DVec3::new(1.5, 0.0, 0.0),
                DVec3::new(0.0, 0.0, 1.5),
                1.0,
            )],
        };
        let scene = Scene::try_new(&desc).unwrap();
        assert!(
            scene.faces()[1..].iter().all(|f| f.solid == Some(0)),
            "one closed solid"
        );
        let frame = ReceiverFrame::new(scene.face(FaceId(0)));
        let tol = scene.shadow_tolerances();
        let l = scene.light();
        let mut shadows = 0;
        for (i, f) in scene.faces().iter().enumerate().skip(1) {
            let s = single_shadow(
                &frame,
                &l.vertices,
                &l.plane,
                FaceId(i as u32),
                &f.vertices,
                None,
                &tol,
            );
            if let Some(s) = s {
                shadows += 1;
                assert!(
                    s.umbra_poly.is_empty(),
                    "face {i} has an umbra: {:?}",
                    s.umbra_poly
                );
            }
        }
        assert!(shadows >= 4, "{shadows} shadows");
        // And every penumbra and umbra of it, under this light and a small one, holds to the
        // point tests.
        assert!(check_scene(&desc, 3) > 1000);
        let mut small = desc.clone();
        small.lights = vec![light(0.1)];
        check_scene(&small, 4);
    }

    pub(in crate::volumes) fn floor() -> ObjectDesc {
        ObjectDesc::quad(
            "floor",
            [
                DVec3::new(-4.0, 0.0, 4.0),
                DVec3::new(4.0, 0.0, 4.0),
                DVec3::new(4.0, 0.0, -4.0),
                DVec3::new(-4.0, 0.0, -4.0),
            ],
        )
    }

    fn light(s: f64) -> LightDesc {
        LightDesc::rectangle(
            DVec3::new(0.2, 3.0, -0.1),
            DVec3::new(s, 0.0, 0.0),
            DVec3::new(0.0, 0.0, 0.6 * s),
            1.0,
        )
    }

    /// A face crossing the receiver's plane along a line and going down behind it, its top edge
    /// lifted by rounding (3e-7 over coordinates of 4): it hides nothing. A rim read from a file stood
    /// so in front of its well's wall, and the sliver's "umbra" darkened the wall whole.
    #[test]
    fn a_neighbour_in_front_by_a_rounding_error_casts_no_shadow() {
        let scene = Scene::try_new(&SceneDesc {
            objects: vec![floor()],
            lights: vec![light(1.0)],
        })
        .unwrap();
        let frame = ReceiverFrame::new(scene.face(FaceId(0)));
        let tol = scene.shadow_tolerances();
        let l = scene.light();
        let lift = 3e-7;
        let wall = [
            DVec3::new(-1.0, lift, -3.0),
            DVec3::new(-1.0, lift, 3.0),
            DVec3::new(-0.5, -1.0, 3.0),
            DVec3::new(-0.5, -1.0, -3.0),
        ];
        assert!(
            single_shadow(&frame, &l.vertices, &l.plane, FaceId(1), &wall, None, &tol).is_none()
        );
        // Lifted by a millimetre it is an occluder again (a thin strip's shadow beside it).
        let raised = wall.map(|v| if v.y > 0.0 { v + DVec3::Y * 1e-3 } else { v });
        assert!(
            single_shadow(
                &frame,
                &l.vertices,
                &l.plane,
                FaceId(1),
                &raised,
                None,
                &tol
            )
            .is_some()
        );
    }

    #[test]
    fn penumbra_and_umbra_match_point_tests() {
        // A box on the floor (D0 contacts), a floating plate (umbra), a tilted card, a box
        // crossing the light's plane, and a wall beside the light.
        let mut tilted = ObjectDesc::quad(
            "tilted",
            [
                DVec3::new(1.0, 1.0, 1.0),
                DVec3::new(2.0, 1.5, 1.0),
                DVec3::new(2.0, 1.8, 2.0),
                DVec3::new(1.0, 1.3, 2.0),
            ],
        );
        tilted.faces[0].vertices.reverse();
        let desc = SceneDesc {
            objects: vec![
                floor(),
                ObjectDesc::cuboid(
                    "box",
                    DVec3::new(-1.5, 0.0, -1.0),
                    DVec3::new(-0.7, 0.8, -0.2),
                ),
                ObjectDesc::cuboid(
                    "plate",
                    DVec3::new(-0.1, 1.5, -0.3),
                    DVec3::new(0.5, 1.52, 0.3),
                ),
                tilted,
                ObjectDesc::cuboid(
                    "post",
                    DVec3::new(2.0, 0.0, -2.0),
                    DVec3::new(2.2, 3.5, -1.8),
                ),
                ObjectDesc::quad(
                    "wall",
                    [
                        DVec3::new(-3.0, 0.0, -3.0),
                        DVec3::new(-3.0, 0.0, 3.0),
                        DVec3::new(-3.0, 3.0, 3.0),
                        DVec3::new(-3.0, 3.0, -3.0),
                    ],
                ),
            ],
            lights: vec![light(1.0)],
        };
        assert!(check_scene(&desc, 1) > 1000);
        // A small light: umbrae everywhere.
        let mut small = desc.clone();
        small.lights = vec![light(0.1)];
        check_scene(&small, 2);
    }
}
