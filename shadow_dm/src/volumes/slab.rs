//! The light and the occluder where shadows can fall: the light clipped to the receiver's
//! front, the occluder to the slab between the receiver's plane and the light's, each of its
//! corners with where on the face it comes from.

use glam::DVec3;

use crate::geom::polygon::{self, Plane, clip_convex_by};
use crate::geom::predicates::Sign;
use crate::geom::tolerances::ShadowTolerances;
use crate::volumes::frame::ReceiverFrame;

/// Where a vertex of the occluder clipped to the slab comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Origin {
    /// Corner `k` of the face.
    Corner(usize),
    /// A point on edge `k`.
    OnEdge(usize),
    /// A point on a cut (along the receiver's or the light's plane).
    Cut,
}

/// The face edge that the edge from a vertex of origin `a` to one of origin `b` lies on (`n`
/// corners), if any.
pub(super) fn edge_origin(a: Origin, b: Origin, n: usize) -> Option<usize> {
    match (a, b) {
        (Origin::Corner(i), Origin::Corner(j)) if j == (i + 1) % n => Some(i),
        (Origin::Corner(i), Origin::OnEdge(e)) if e == i => Some(i),
        (Origin::OnEdge(e), Origin::Corner(j)) if j == (e + 1) % n => Some(e),
        (Origin::OnEdge(e), Origin::OnEdge(f)) if e == f => Some(e),
        _ => None,
    }
}

/// [`polygon::clip_convex_by`] (the same points), with where each comes from.
pub(super) fn clip_tracked(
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

/// The light and the occluder where shadows can fall: the light clipped to the receiver's
/// front, the occluder to the slab between the receiver's plane and the light's.
pub(super) struct Slab {
    /// The light in front of the receiver.
    pub(super) lr: Vec<DVec3>,
    /// The occluder in the slab.
    pub(super) o2: Vec<DVec3>,
    /// Per vertex of `o2`, whether it lies on the receiver's plane.
    pub(super) on_r: Vec<bool>,
    /// Per vertex of `o2`, where on the face it comes from.
    pub(super) origin: Vec<Origin>,
}

/// [`Slab`], or `None` when the occluder cannot shadow the receiver (nothing of the light in
/// front of it, nothing of the occluder in the slab, or the occluder lying in the receiver's
/// or the light's plane).
pub(super) fn clip_to_slab(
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
