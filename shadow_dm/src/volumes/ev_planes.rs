//! The candidate emitter-EV planes of an occluder and the light (through each light edge and
//! occluder corner, each light corner and occluder edge), each with the side the occluder lies
//! on where its orientation decides it, its critical lines, and whether the surface it makes
//! is smooth (no discontinuity) where the occluder's surface goes on unbroken.

use glam::DVec3;

use super::shadow_edges::Critical;
use super::slab::{Origin, Slab, edge_origin};
use crate::geom::polygon::Plane;
use crate::geom::predicates::Sign;
use crate::volumes::frame::ReceiverFrame;

/// An emitter-EV plane and the two homogeneous projections bounding its wedge on the receiver.
pub(super) struct EvPlane {
    pub(super) n: DVec3,
    pub(super) c: f64,
    /// The two points of the wedge's trace (homogeneous).
    pub(super) ends: (DVec3, DVec3),
    /// An occluder edge on the receiver's plane lies in it (a contact).
    pub(super) contact: bool,
    /// Through an occluder edge or corner where the surface goes on unbroken as the light's
    /// edge or corner that makes it sees it (see [`Surroundings`]).
    pub(super) smooth: bool,
    /// Its critical lines (none for a contact).
    pub(super) critical: Critical,
    /// The side the occluder lies on, where its orientation decides it: a plane through a
    /// light corner off the occluder's plane and one of its edges has the whole (convex)
    /// occluder on the side of its interior, whatever rounding did to its other corners.
    pub(super) occ_side: Option<f64>,
}

/// What lies around an occluder face on its object's surface: its plane, per edge the plane of
/// the face sharing it (if one does), per corner the planes of the faces around it (where the
/// surface is closed there). Seen from a light corner, an edge where both faces face the same
/// way is no silhouette, and from a light edge, a corner where every face around faces the same
/// way from both its ends: the surface's shadow goes on past them, so the emitter-EV surfaces
/// they make are no discontinuities (a point on such a surface sees the light corner behind
/// the edge exactly as the corner sees the faces; see `ev_planes`).
pub(crate) struct Surroundings {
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
pub(super) fn straight(fan: &[Plane]) -> bool {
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

/// The candidate emitter-EV planes: through each light edge and occluder vertex, and through
/// each light vertex and occluder edge (a contact when that edge lies on the receiver).
pub(super) fn ev_planes(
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
