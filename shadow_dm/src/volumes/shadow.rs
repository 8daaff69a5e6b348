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

use super::frame::{ReceiverFrame, Restricted};
use crate::geom::line2::Line2;
use crate::geom::polygon::{self, Plane, clip_convex_by};
use crate::geom::predicates::Sign;
use crate::model::FaceId;

/// What an edge of the discontinuity mesh is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum EdgeKind {
    /// The receiver's own boundary.
    Boundary,
    /// Penumbra boundary (lit / penumbra).
    Penumbra,
    /// Umbra boundary (penumbra / umbra).
    Umbra,
    /// Internal emitter-EV discontinuity.
    Internal,
    /// Where the occluder touches the receiver (value discontinuity).
    D0,
    /// A BSP extension of a discontinuity beyond its true extent.
    Construction,
    /// The line where the light's plane crosses the receiver.
    LightPlane,
    /// Added by refinement.
    Refinement,
}

/// One boundary line of a shadow region, with the segment it really bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadowEdge {
    /// The line; the region is on its front side.
    pub line: Line2,
    /// Penumbra, Umbra, D0 or Internal.
    pub kind: EdgeKind,
    /// The part of the line that is a true discontinuity.
    pub segment: (DVec2, DVec2),
    /// Made by an occluder edge or corner where the occluder's surface goes on unbroken as
    /// the light sees it (the faces there all face it the same way): the shadows of the faces
    /// beyond continue this one, so the irradiance is smooth across it. It still bounds this
    /// face's own region.
    pub smooth: bool,
    /// Its critical lines, where it is an emitter event (see [`Critical`]).
    pub critical: Critical,
}

/// The critical lines of a shadow edge made by an emitter event: from each point of the edge,
/// the lines along which the event is seen, running to the light. Where another face stands
/// across all of them, the event is hidden and no discontinuity (see the arrangement's hidden
/// events).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Critical {
    /// A contact, the receiver's boundary, or a line no event makes.
    #[default]
    None,
    /// One line per point, through a fixed point: the light's corner of an EV plane (a light
    /// corner and an occluder edge), the occluder's corner of a VE one (an occluder corner and
    /// a light edge).
    Through(DVec3),
    /// An edge-edge plane (a light edge and an occluder edge in one plane: a box square to a
    /// rectangular light): from each point, the lines through the part of the one edge the
    /// other covers, whose extremes run through two of these four ends (the light edge's and
    /// the occluder edge's).
    Edges([DVec3; 4]),
}

/// The shadow of one occluder face on one receiver.
#[derive(Clone, Debug)]
pub struct SingleShadow {
    /// The occluder.
    pub occluder: FaceId,
    /// Penumbra polygon (within the receiver).
    pub penumbra_poly: Vec<DVec2>,
    /// Its edges that are not the receiver's boundary.
    pub penumbra: Vec<ShadowEdge>,
    /// Umbra polygon (empty if there is no umbra).
    pub umbra_poly: Vec<DVec2>,
    /// Its edges that are not penumbra edges.
    pub umbra: Vec<ShadowEdge>,
    /// Internal EV segments inside the penumbra.
    pub internal: Vec<ShadowEdge>,
}

use crate::geom::tolerances::ShadowTolerances;

/// A polygon whose every edge carries a tag (what line made it).
pub(super) type Tagged = Vec<(DVec2, Tag)>;

#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Tag {
    Boundary,
    Edge(ShadowEdgeSeed),
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct ShadowEdgeSeed {
    pub(super) line: Line2,
    pub(super) kind: EdgeKind,
    pub(super) smooth: bool,
    pub(super) critical: Critical,
}

/// Sutherland-Hodgman on a tagged polygon: kept edges keep their tags, the new edge along the
/// clipping line gets `tag`.
pub(super) fn clip_tagged(poly: &Tagged, line: &Line2, tag: Tag, eps: f64) -> Tagged {
    let n = poly.len();
    let mut out: Tagged = Vec::with_capacity(n + 1);
    if n == 0 {
        return out;
    }
    for i in 0..n {
        let (p, ptag) = poly[i];
        let (q, _) = poly[(i + 1) % n];
        let sp = line.side(p, eps);
        let sq = line.side(q, eps);
        if sp != Sign::Negative {
            out.push((p, ptag));
            if sq == Sign::Negative {
                if sp == Sign::Positive {
                    out.push((line.crossing(p, q), tag));
                } else {
                    // p is on the line: from p the boundary now runs along the line.
                    out.last_mut().expect("just pushed").1 = tag;
                }
            }
        } else if sq == Sign::Positive {
            out.push((line.crossing(p, q), ptag));
        }
    }
    if out.len() < 3 { Vec::new() } else { out }
}

pub(super) fn tagged_area(p: &Tagged) -> f64 {
    let v: Vec<DVec2> = p.iter().map(|x| x.0).collect();
    crate::geom::poly2d::signed_area(&v)
}

pub(super) fn edges_of(p: &Tagged, keep: impl Fn(EdgeKind) -> bool) -> Vec<ShadowEdge> {
    let n = p.len();
    (0..n)
        .filter_map(|i| match p[i].1 {
            Tag::Edge(seed) if keep(seed.kind) => Some(ShadowEdge {
                line: seed.line,
                kind: seed.kind,
                smooth: seed.smooth,
                segment: (p[i].0, p[(i + 1) % n].0),
                critical: seed.critical,
            }),
            _ => None,
        })
        .collect()
}

/// Signs of points against a plane, ignoring those on it.
pub(super) fn sides(points: &[DVec3], n: DVec3, c: f64, eps: f64) -> (bool, bool) {
    let mut pos = false;
    let mut neg = false;
    for p in points {
        match Sign::with_tolerance(n.dot(*p) - c, eps) {
            Sign::Positive => pos = true,
            Sign::Negative => neg = true,
            Sign::Zero => {}
        }
    }
    (pos, neg)
}

/// An emitter-EV plane and the two homogeneous projections bounding its wedge on the receiver.
struct EvPlane {
    n: DVec3,
    c: f64,
    /// The two points of the wedge's trace (homogeneous).
    ends: (DVec3, DVec3),
    /// An occluder edge on the receiver's plane lies in it (a contact).
    contact: bool,
    /// Through an occluder edge or corner where the surface goes on unbroken as the light's
    /// edge or corner that makes it sees it (see [`Surroundings`]).
    smooth: bool,
    /// Its critical lines (none for a contact).
    critical: Critical,
    /// The side the occluder lies on, where its orientation decides it: a plane through a
    /// light corner off the occluder's plane and one of its edges has the whole (convex)
    /// occluder on the side of its interior, whatever rounding did to its other corners.
    occ_side: Option<f64>,
}

/// What lies around an occluder face on its object's surface: its plane, per edge the plane of
/// the face sharing it (if one does), per corner the planes of the faces around it (where the
/// surface is closed there). Seen from a light corner, an edge where both faces face the same
/// way is no silhouette, and from a light edge, a corner where every face around faces the same
/// way from both its ends: the surface's shadow goes on past them, so the emitter-EV surfaces
/// they make are no discontinuities (a point on such a surface sees the light corner behind
/// the edge exactly as the corner sees the faces; see `ev_planes`).
pub struct Surroundings {
    /// The face's plane.
    pub own: Plane,
    /// Per edge `k` (corner `k` to `k + 1`), its twin's plane.
    pub edges: Vec<Option<Plane>>,
    /// Per corner, the planes of the faces around it.
    pub corners: Vec<Option<Vec<Plane>>>,
}

/// Whether the faces of a closed fan lie in at most two planes: then the corner lies on the
/// straight crease where they meet (or on a flat part), and any outline through it runs
/// straight through it, so no light edge meeting it changes what the light's outline is (a
/// vertex in the middle of a box's edge, where its faces are split).
fn straight(fan: &[Plane]) -> bool {
    let mut normals: smallvec::SmallVec<[DVec3; 2]> = Default::default();
    for p in fan {
        if !normals
            .iter()
            .any(|n| n.dot(p.normal) >= 1.0 - crate::geom::tolerances::STRAIGHT_FAN_REL)
        {
            if normals.len() == 2 {
                return false;
            }
            normals.push(p.normal);
        }
    }
    true
}

/// Where a vertex of the occluder clipped to the slab comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Origin {
    /// Corner `k` of the face.
    Corner(usize),
    /// A point on edge `k`.
    OnEdge(usize),
    /// A point on a cut (along the receiver's or the light's plane).
    Cut,
}

/// The face edge that the edge from a vertex of origin `a` to one of origin `b` lies on (`n`
/// corners), if any.
fn edge_origin(a: Origin, b: Origin, n: usize) -> Option<usize> {
    match (a, b) {
        (Origin::Corner(i), Origin::Corner(j)) if j == (i + 1) % n => Some(i),
        (Origin::Corner(i), Origin::OnEdge(e)) if e == i => Some(i),
        (Origin::OnEdge(e), Origin::Corner(j)) if j == (e + 1) % n => Some(e),
        (Origin::OnEdge(e), Origin::OnEdge(f)) if e == f => Some(e),
        _ => None,
    }
}

/// [`polygon::clip_convex_by`] (the same points), with where each comes from.
fn clip_tracked(
    poly: &[(DVec3, Origin)],
    n: usize,
    signed: impl Fn(DVec3) -> f64,
    out: &mut Vec<(DVec3, Origin)>,
) {
    out.clear();
    let Some(&last) = poly.last() else {
        return;
    };
    let cut = |a: DVec3, da: f64, b: DVec3, db: f64| a + (b - a) * (da / (da - db));
    let (mut prev, mut prev_d) = (last, signed(last.0));
    for &cur in poly {
        let cur_d = signed(cur.0);
        let (sp, sc) = (Sign::of(prev_d), Sign::of(cur_d));
        let on = || edge_origin(prev.1, cur.1, n).map_or(Origin::Cut, Origin::OnEdge);
        if sc != Sign::Negative {
            if sp == Sign::Negative && sc == Sign::Positive {
                out.push((cut(prev.0, prev_d, cur.0, cur_d), on()));
            }
            out.push(cur);
        } else if sp == Sign::Positive {
            out.push((cut(prev.0, prev_d, cur.0, cur_d), on()));
        }
        prev = cur;
        prev_d = cur_d;
    }
}

/// The shadow of occluder `occluder` (vertices `occ`) on the receiver of `frame`, from the light
/// polygon `light` (with plane `light_plane`). `None` if the penumbra misses the receiver.
///
/// The steps: the light and the occluder clipped to the slab where shadows fall
/// ([`clip_to_slab`]); the candidate EV planes of their edges and vertices ([`ev_planes`]);
/// each plane classified against both as a penumbra boundary (cutting the receiver's polygon
/// down to the penumbra), an umbra support or an internal surface ([`cut_penumbra`]); the
/// umbra, the penumbra cut by the supports ([`umbra_of`]); the internal segments and contact
/// edges within the penumbra ([`internal_edges`]).
pub fn single_shadow(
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

/// The light and the occluder where shadows can fall: the light clipped to the receiver's
/// front, the occluder to the slab between the receiver's plane and the light's.
struct Slab {
    /// The light in front of the receiver.
    lr: Vec<DVec3>,
    /// The occluder in the slab.
    o2: Vec<DVec3>,
    /// Per vertex of `o2`, whether it lies on the receiver's plane.
    on_r: Vec<bool>,
    /// Per vertex of `o2`, where on the face it comes from.
    origin: Vec<Origin>,
}

/// [`Slab`], or `None` when the occluder cannot shadow the receiver (nothing of the light in
/// front of it, nothing of the occluder in the slab, or the occluder lying in the receiver's
/// or the light's plane).
fn clip_to_slab(
    frame: &ReceiverFrame,
    light: &[DVec3],
    light_plane: &Plane,
    occ: &[DVec3],
    tol: &ShadowTolerances,
) -> Option<Slab> {
    let rp = frame.plane;
    let lr = light_in_front(frame, light, tol)?;
    let n = occ.len();
    let o0: Vec<(DVec3, Origin)> = occ
        .iter()
        .enumerate()
        .map(|(k, &v)| (v, Origin::Corner(k)))
        .collect();
    let mut o1 = Vec::new();
    clip_tracked(&o0, n, |y| rp.distance(y), &mut o1);
    let mut tracked = Vec::new();
    clip_tracked(&o1, n, |y| light_plane.distance(y), &mut tracked);
    if tracked.len() < 3 {
        return None;
    }
    let (o2, origin): (Vec<DVec3>, Vec<Origin>) = tracked.into_iter().unzip();
    // Entirely on the receiver's plane (to the rounding of its coordinates: a neighbour at an
    // edge), or on the light's plane: blocks nothing.
    let flat = tol
        .eps3
        .max(tol.f32_noise_rel * polygon::max_abs_coordinate(occ));
    if o2.iter().all(|v| rp.distance(*v).abs() <= flat)
        || o2
            .iter()
            .all(|v| light_plane.distance(*v).abs() <= tol.eps3)
    {
        return None;
    }
    let on_r: Vec<bool> = o2
        .iter()
        .map(|v| rp.distance(*v).abs() <= tol.eps3)
        .collect();
    Some(Slab {
        lr,
        o2,
        on_r,
        origin,
    })
}

/// The light clipped to the receiver's front (the part the receiver can see), or `None` when
/// nothing of it is left.
pub(super) fn light_in_front(
    frame: &ReceiverFrame,
    light: &[DVec3],
    tol: &ShadowTolerances,
) -> Option<Vec<DVec3>> {
    let mut lr = Vec::new();
    clip_convex_by(light, |y| frame.plane.distance(y), &mut lr);
    (lr.len() >= 3 && polygon::newell_normal(&lr).length() * 0.5 > tol.min_area).then_some(lr)
}

/// The candidate emitter-EV planes: through each light edge and occluder vertex, and through
/// each light vertex and occluder edge (a contact when that edge lies on the receiver).
fn ev_planes(
    frame: &ReceiverFrame,
    slab: &Slab,
    o_plane: &Plane,
    around: Option<&Surroundings>,
    eps: f64,
) -> Vec<EvPlane> {
    let Slab {
        lr,
        o2,
        on_r,
        origin,
    } = slab;
    let nl = lr.len();
    let no = o2.len();
    // The side of `p` that every plane of `planes` puts all of `points` on, if they agree.
    let one_side = |planes: &mut dyn Iterator<Item = &Plane>, points: &[DVec3]| {
        let mut side = Sign::Zero;
        for pl in planes {
            for &q in points {
                let s = Sign::with_tolerance(pl.distance(q), eps);
                if s == Sign::Zero || (side != Sign::Zero && s != side) {
                    return false;
                }
                side = s;
            }
        }
        true
    };
    let corner_smooth = |k: usize, light: &[DVec3]| match (around, origin[k]) {
        (Some(a), Origin::Corner(c)) => a.corners[c]
            .as_ref()
            .is_some_and(|fan| straight(fan) || one_side(&mut fan.iter(), light)),
        _ => false,
    };
    let edge_smooth = |i: usize, l: DVec3| {
        let Some(a) = around else {
            return false;
        };
        edge_origin(origin[i], origin[(i + 1) % no], a.edges.len()).is_some_and(|e| {
            a.edges[e]
                .as_ref()
                .is_some_and(|twin| one_side(&mut [&a.own, twin].into_iter(), &[l]))
        })
    };
    // A plane through a light edge and an occluder edge at once (parallel edges: a box under
    // a rectangle, both square to the room) is an edge-edge event: the neighbouring corner on
    // the plane too.
    let on_plane = |n: DVec3, c: f64, p: DVec3| (n.dot(p) - c).abs() <= eps * n.length();
    let mut planes: Vec<EvPlane> = Vec::with_capacity(2 * nl * no);
    for j in 0..nl {
        let (la, lb) = (lr[j], lr[(j + 1) % nl]);
        for (k, &v) in o2.iter().enumerate() {
            let n = (lb - la).cross(v - la);
            if n.length_squared() > 0.0 {
                let c = n.dot(la);
                let (before, after) = (o2[(k + no - 1) % no], o2[(k + 1) % no]);
                let critical = if on_plane(n, c, after) {
                    Critical::Edges([la, lb, v, after])
                } else if on_plane(n, c, before) {
                    Critical::Edges([la, lb, before, v])
                } else {
                    Critical::Through(v)
                };
                planes.push(EvPlane {
                    n,
                    c,
                    ends: (frame.project_hom(la, v), frame.project_hom(lb, v)),
                    contact: false,
                    smooth: corner_smooth(k, &[la, lb]),
                    critical,
                    occ_side: None,
                });
            }
        }
    }
    for (j, &l) in lr.iter().enumerate() {
        // The occluder's interior is on the left of each of its edges about its normal, so it
        // lies on the side of `(va - l) x (vb - l)` opposite to the light corner's side of its
        // plane (f32 input leaves the corners of a long edge a rounding error off its line, on
        // either side of a plane through a piece of it: testing them would call every such
        // plane neither separating nor supporting, and the umbra would lose its bound).
        let beyond = match Sign::with_tolerance(o_plane.distance(l), eps) {
            Sign::Positive => Some(-1.0),
            Sign::Negative => Some(1.0),
            Sign::Zero => None,
        };
        for i in 0..no {
            let (va, vb) = (o2[i], o2[(i + 1) % no]);
            let n = (va - l).cross(vb - l);
            // An edge of no length (a clip's two cuts a rounding error apart) makes a plane of
            // any orientation: the corners decide it (they find it neither, so it bounds
            // nothing).
            let occ_side = beyond.filter(|_| (vb - va).length() > eps);
            if n.length_squared() > 0.0 {
                let contact = on_r[i] && on_r[(i + 1) % no];
                let c = n.dot(l);
                let (before, after) = (lr[(j + nl - 1) % nl], lr[(j + 1) % nl]);
                let critical = if contact {
                    Critical::None
                } else if on_plane(n, c, after) {
                    Critical::Edges([l, after, va, vb])
                } else if on_plane(n, c, before) {
                    Critical::Edges([before, l, va, vb])
                } else {
                    Critical::Through(l)
                };
                planes.push(EvPlane {
                    n,
                    c,
                    ends: (frame.project_hom(l, va), frame.project_hom(l, vb)),
                    contact,
                    smooth: !contact && edge_smooth(i, l),
                    critical,
                    occ_side,
                });
            }
        }
    }
    planes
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
pub fn contact_segments(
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
