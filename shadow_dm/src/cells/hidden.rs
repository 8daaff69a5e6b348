//! Hidden events (issue 14): a shadow edge made by an emitter event is a discontinuity only
//! where its critical line is clear.
//!
//! From a point `x` of the edge, the critical line runs through the event's fixed point `c`
//! (the light's corner of an EV plane, the occluder's corner of a VE one) to the light. Where
//! another face stands across that line (its interior meets it between the receiver and the
//! light), that face hides a neighbourhood of the light's critical point from `x`: the event
//! changes nothing `x` sees, and the irradiance is smooth across the edge. Under a light over
//! a building, the penumbra edges that the upper floors' trim casts across the ground far
//! around it are such: the core stands behind the trim on every one of their lines.
//!
//! The critical lines of one edge lie in the plane through the edge and `c`, a pencil through
//! `c`; the points of the edge whose line a face crosses are the central projection from `c` of
//! the chord the face cuts from that plane (its part between the receiver and the light): an
//! interval. An edge-edge event (a light edge and an occluder edge in one plane, as under a
//! rectangular light square to a room's boxes) is seen along every line from the point through
//! the part of one edge that the other covers; it is hidden where one face crosses the lines
//! through all four ends, hence every line between them (the face's chord is straight).
//!
//! A face must reach more than the tolerance to either side of the lines' plane, and the chord
//! and the interval are shrunk a little (by a fraction of their lengths, so that where an edge
//! is cut does not depend on the scene's size), so a line that grazes a face, or a face through
//! the event's own generators (the occluder's neighbours across the edge or corner), hides
//! nothing. The faces tried are the receiver's other occluders whose penumbra box meets the
//! edge, largest first ([`Blockers`]).

use glam::{DVec2, DVec3};
use smallvec::SmallVec;

use super::grid::BoxGrid;
use super::parts::{Part, Piece, take_out};
use crate::geom::poly2d;
use crate::geom::polygon::Plane;
use crate::geom::tolerances::HIDDEN_SHRINK_REL;
use crate::volumes::frame::ReceiverFrame;
use crate::volumes::shadow::Critical;

/// The parameters (`0..1` along `a -> b`) of the points of the receiver's segment `a -> b`
/// whose critical line through `c` convex `face` crosses; empty where it crosses none. Only
/// decisions use the tolerance `eps` (the face must have corners more than `eps` on both sides
/// of the lines' plane, the edge must be longer than `2 eps`); the intervals' ends do not (see
/// [`HIDDEN_SHRINK_REL`]).
pub(crate) fn blocked(
    frame: &ReceiverFrame,
    light: &Plane,
    (a, b): (DVec2, DVec2),
    c: DVec3,
    face: &[DVec3],
    eps: f64,
) -> SmallVec<[(f64, f64); 2]> {
    let mut out = SmallVec::new();
    let (a3, b3) = (frame.to_3d(a), frame.to_3d(b));
    let ab = b3 - a3;
    let len = ab.length();
    let dc = frame.plane.distance(c);
    let normal = ab.cross(c - a3);
    if len <= 2.0 * eps || dc <= eps || normal.length_squared() <= 0.0 {
        return out;
    }
    let Some((y0, y1)) = chord(face, normal.normalize(), a3, eps) else {
        return out;
    };
    // Between the receiver and the light (both linear along the chord).
    let (rd, ld) = (|y| frame.plane.distance(y), |y| light.distance(y));
    let mut s = (0.0, 1.0);
    if keep_nonneg(&mut s, rd(y0), rd(y1)).is_none()
        || keep_nonneg(&mut s, ld(y0), ld(y1)).is_none()
    {
        return out;
    }
    // An EV plane's lines end at the light's corner; a VE plane's go on past the occluder's
    // corner to the light's edge, and project back through it from beyond.
    let ev = light.distance(c).abs() <= eps;
    let at = |s: f64| {
        let y = y0 + (y1 - y0) * s;
        let x = c + (y - c) * (dc / (dc - rd(y)));
        (x - a3).dot(ab) / (len * len)
    };
    for side in [-1.0, 1.0] {
        if ev && side > 0.0 {
            continue;
        }
        // Below `c`'s height (side -1) or above it (+1), clear of it.
        let mut t = s;
        let f = |y: DVec3| side * (rd(y) - dc);
        if keep_nonneg(&mut t, f(y0), f(y1)).is_none() {
            continue;
        }
        let shrink = HIDDEN_SHRINK_REL * (t.1 - t.0);
        let (u0, u1) = (at(t.0 + shrink), at(t.1 - shrink));
        let margin = HIDDEN_SHRINK_REL;
        let (lo, hi) = (u0.min(u1) + margin, u0.max(u1) - margin);
        let (lo, hi) = (lo.max(0.0), hi.min(1.0));
        if lo < hi {
            out.push((lo, hi));
        }
    }
    out
}

/// The parts common to two sets of disjoint intervals.
pub(crate) fn intersect(a: &[(f64, f64)], b: &[(f64, f64)]) -> SmallVec<[(f64, f64); 2]> {
    let mut out = SmallVec::new();
    for &(a0, a1) in a {
        for &(b0, b1) in b {
            let (lo, hi) = (a0.max(b0), a1.min(b1));
            if lo < hi {
                out.push((lo, hi));
            }
        }
    }
    out
}

/// The chord that the plane through `p` with unit normal `n` cuts from convex `face`, shrunk
/// by [`HIDDEN_SHRINK_REL`] of its length at both ends; `None` unless the face has corners more
/// than `eps` on both sides.
fn chord(face: &[DVec3], n: DVec3, p: DVec3, eps: f64) -> Option<(DVec3, DVec3)> {
    let (mut pos, mut neg) = (false, false);
    let mut ends: SmallVec<[DVec3; 2]> = SmallVec::new();
    let m = face.len();
    for i in 0..m {
        let (q, r) = (face[i], face[(i + 1) % m]);
        let (dq, dr) = (n.dot(q - p), n.dot(r - p));
        pos |= dq > eps;
        neg |= dq < -eps;
        if (dq > 0.0) != (dr > 0.0) {
            ends.push(q + (r - q) * (dq / (dq - dr)));
        }
    }
    if !(pos && neg) || ends.len() != 2 {
        return None;
    }
    let d = (ends[1] - ends[0]) * HIDDEN_SHRINK_REL;
    Some((ends[0] + d, ends[1] - d))
}

/// Narrows `s` (parameters of a segment) to where the linear function with values `f0`, `f1`
/// at its ends is positive; `None` if nothing is left.
fn keep_nonneg(s: &mut (f64, f64), f0: f64, f1: f64) -> Option<()> {
    if f0 <= 0.0 && f1 <= 0.0 {
        return None;
    }
    if f0 < 0.0 {
        s.0 = s.0.max(f0 / (f0 - f1));
    } else if f1 < 0.0 {
        s.1 = s.1.min(f0 / (f0 - f1));
    }
    (s.0 < s.1).then_some(())
}

/// The faces that may hide another shadow's events on a receiver: its pieces' occluders
/// (not the solid umbrae: their faces are pieces too), by the box of their penumbra on it
/// (a face can stand across a critical line from a point only where it shadows that point),
/// the largest first (a wall hides most, and a part hidden whole needs no more faces).
pub(super) struct Blockers<'p> {
    faces: Vec<(u32, &'p [DVec3])>,
    grid: BoxGrid,
}

impl<'p> Blockers<'p> {
    pub(super) fn new(pieces: &[&'p Piece], lo: DVec2, hi: DVec2) -> Blockers<'p> {
        let mut order: Vec<(f64, u32)> = pieces
            .iter()
            .enumerate()
            .filter(|(_, p)| !p.solid)
            .map(|(k, p)| (p.face.diameter, k as u32))
            .collect();
        order.sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)));
        let boxes: Vec<_> = order
            .iter()
            .map(|&(_, k)| poly2d::bounds(&pieces[k as usize].shadow.penumbra_poly))
            .collect();
        Blockers {
            faces: order
                .iter()
                .map(|&(_, k)| (k, pieces[k as usize].face.vertices.as_slice()))
                .collect(),
            grid: BoxGrid::new(&boxes, lo, hi),
        }
    }

    /// Takes out of `keep` (parameters along `r`) where another piece's face hides the
    /// event `(critical, own)` (its critical lines, its piece); whether it took any. An
    /// edge-edge event is hidden where one face stands across the lines through all four of
    /// its ends (so across every line between its extremes).
    pub(super) fn cut(
        &self,
        frame: &ReceiverFrame,
        light: &Plane,
        r: &Part,
        (critical, own): (Critical, u32),
        eps: f64,
        keep: &mut Vec<(f64, f64)>,
    ) -> bool {
        if keep.is_empty() || critical == Critical::None {
            return false;
        }
        let mut near = Vec::new();
        self.grid.query(r.a.min(r.b), r.a.max(r.b), &mut near);
        let mut cut = false;
        for &i in &near {
            let (k, face) = self.faces[i as usize];
            if k == own {
                continue;
            }
            let hidden = match critical {
                Critical::None => SmallVec::new(),
                Critical::Through(c) => blocked(frame, light, (r.a, r.b), c, face, eps),
                Critical::Edges(ends) => {
                    let mut all = blocked(frame, light, (r.a, r.b), ends[0], face, eps);
                    for &c in &ends[1..] {
                        if all.is_empty() {
                            break;
                        }
                        let next = blocked(frame, light, (r.a, r.b), c, face, eps);
                        all = intersect(&all, &next);
                    }
                    all
                }
            };
            for h in hidden {
                cut |= take_out(keep, h);
            }
            if keep.is_empty() {
                break;
            }
        }
        cut
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A floor (z = 0) under a light plane at z = 4 facing down.
    fn floor_frame() -> (ReceiverFrame, Plane) {
        let floor = [
            DVec3::new(-10.0, -10.0, 0.0),
            DVec3::new(10.0, -10.0, 0.0),
            DVec3::new(10.0, 10.0, 0.0),
            DVec3::new(-10.0, 10.0, 0.0),
        ];
        let frame = ReceiverFrame::with_axes(
            DVec3::ZERO,
            Plane::from_point_normal(DVec3::ZERO, DVec3::Z),
            (DVec3::X, DVec3::Y),
            &floor,
        );
        let light = Plane::from_point_normal(DVec3::new(0.0, 0.0, 4.0), DVec3::NEG_Z);
        (frame, light)
    }

    fn wall(x: f64, h: f64) -> Vec<DVec3> {
        vec![
            DVec3::new(x, -5.0, 0.0),
            DVec3::new(x, 5.0, 0.0),
            DVec3::new(x, 5.0, h),
            DVec3::new(x, -5.0, h),
        ]
    }

    #[test]
    fn a_wall_across_the_lines_to_a_light_corner_hides_the_part_of_the_edge_behind_it() {
        let (frame, light) = floor_frame();
        let c = DVec3::new(0.0, 0.0, 4.0);
        // The edge runs along x from -4 to 4 at y = 0; a wall at x = 1, 2 high. The line from
        // (x, 0, 0) to c meets x = 1 at height 4 (x - 1) / x: across the wall for 1 < x < 2.
        let a = frame.to_2d(DVec3::new(-4.0, 0.0, 0.0));
        let b = frame.to_2d(DVec3::new(4.0, 0.0, 0.0));
        let got = blocked(&frame, &light, (a, b), c, &wall(1.0, 2.0), 1e-9);
        assert_eq!(got.len(), 1, "{got:?}");
        let (t0, t1) = got[0];
        let x = |t: f64| -4.0 + 8.0 * t;
        assert!(
            (x(t0) - 1.0).abs() < 1e-4 && (x(t1) - 2.0).abs() < 1e-4,
            "{} {}",
            x(t0),
            x(t1)
        );
    }

    #[test]
    fn a_face_beside_the_plane_or_through_the_generator_hides_nothing() {
        let (frame, light) = floor_frame();
        let c = DVec3::new(0.0, 0.0, 4.0);
        let a = frame.to_2d(DVec3::new(-4.0, 0.0, 0.0));
        let b = frame.to_2d(DVec3::new(4.0, 0.0, 0.0));
        // A wall parallel to the plane of the lines, off it.
        let side = vec![
            DVec3::new(-5.0, 1.0, 0.0),
            DVec3::new(5.0, 1.0, 0.0),
            DVec3::new(5.0, 1.0, 3.0),
            DVec3::new(-5.0, 1.0, 3.0),
        ];
        assert!(blocked(&frame, &light, (a, b), c, &side, 1e-9).is_empty());
        // A face that only touches the plane along an edge (a neighbour across the event's
        // occluder edge).
        let touching = vec![
            DVec3::new(-5.0, 0.0, 2.0),
            DVec3::new(5.0, 0.0, 2.0),
            DVec3::new(5.0, 3.0, 2.0),
            DVec3::new(-5.0, 3.0, 2.0),
        ];
        assert!(blocked(&frame, &light, (a, b), c, &touching, 1e-9).is_empty());
        // A face beyond the light's plane.
        let above = vec![
            DVec3::new(1.0, -5.0, 4.5),
            DVec3::new(1.0, 5.0, 4.5),
            DVec3::new(1.0, 5.0, 6.0),
            DVec3::new(1.0, -5.0, 6.0),
        ];
        assert!(blocked(&frame, &light, (a, b), c, &above, 1e-9).is_empty());
    }

    #[test]
    fn past_an_occluder_corner_the_lines_project_back_through_it() {
        let (frame, light) = floor_frame();
        // A VE event: the corner c at height 2 over the origin; its lines go on past it to the
        // light's plane. The line from (x, 0, 0) through c is at -x (h / 2 - 1) at height h.
        let c = DVec3::new(0.0, 0.0, 2.0);
        let plate = vec![
            DVec3::new(0.5, -5.0, 3.0),
            DVec3::new(1.0, -5.0, 3.0),
            DVec3::new(1.0, 5.0, 3.5),
            DVec3::new(0.5, 5.0, 3.5),
        ];
        let a = frame.to_2d(DVec3::new(-4.0, 0.0, 0.0));
        let b = frame.to_2d(DVec3::new(4.0, 0.0, 0.0));
        let got = blocked(&frame, &light, (a, b), c, &plate, 1e-9);
        assert_eq!(got.len(), 1, "{got:?}");
        let x = |t: f64| -4.0 + 8.0 * t;
        // At y = 0 the plate is at height 3.25: x' = -x * 1.25 / 2 in 0.5..1.
        let (x0, x1) = (x(got[0].0), x(got[0].1));
        assert!(
            (x0 + 1.6).abs() < 1e-4 && (x1 + 0.8).abs() < 1e-4,
            "{x0} {x1}"
        );
    }
}
