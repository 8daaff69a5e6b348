//! A receiver's cells as the arrangement of its discontinuity segments (issue 14): every
//! shadow's penumbra, umbra, internal and contact segments, only where they are true
//! discontinuities (not inside any umbra, not behind the light), inserted as constraints of a
//! constrained Delaunay triangulation (spade's, which splits constraints where they cross).
//! The triangles are the cells, so cells and triangles grow with the segments and their
//! crossings, never with whole lines cut across other cells as the BSP merge does.
//!
//! An emitter event whose critical line another of the receiver's occluders stands across is
//! hidden (see [`hidden`](super::hidden)): its segment is left out there, as inside an umbra.
//!
//! Each set of triangles connected without crossing a constraint is one region of the
//! arrangement: one point of it (the centroid of its largest triangle) decides its occluder
//! list, by the same rules as the tree (penumbra regions taken a tolerance wide, so that lists
//! stay supersets; the umbra of an object hides its other faces; a solid's umbra lists its first
//! face as an umbra one). The tree's root is then a [`FlatIndex`] over the triangles, under
//! which later merges (a drag's shadows) split triangles as the BSP merge splits cells.

mod regions;
mod triangulate;

use glam::DVec2;

use crate::cells::dcel::Dcel;
use crate::cells::dm_tree::{Carrier, CellValue, ReceiverDm};
use crate::cells::grid::{BoxGrid, FlatIndex};
use crate::cells::hidden::Blockers;
use crate::cells::parts::{Part, Piece, take_out};
use crate::geom::line2::Line2;
use crate::geom::poly2d;
use crate::model::FaceId;
use crate::volumes::frame::{ReceiverFrame, Restricted};
use crate::volumes::shadow::{Critical, EdgeKind, ShadowEdge};
use regions::{cell_values, regions};
use triangulate::{keep_inside, triangulate};

/// Builds receiver `face`'s tree as the arrangement of `pieces` (in the canonical order) and
/// the contact segments of `contacts`. `None` where the triangulation fails (the caller then
/// merges the same shadows into a tree).
#[allow(clippy::too_many_arguments)]
pub(crate) fn arrange(
    face: FaceId,
    frame: ReceiverFrame,
    light_plane: &crate::geom::polygon::Plane,
    eps: f64,
    min_area_rel: f64,
    pieces: &[Piece],
    contacts: &[(FaceId, Vec<ShadowEdge>)],
) -> Option<ReceiverDm> {
    let light = match frame.restrict(light_plane.normal, light_plane.offset, 1.0) {
        Restricted::Line(l) => Some(l),
        Restricted::All => None,
        Restricted::Nothing => {
            return Some(ReceiverDm::new(face, frame, light_plane, eps, min_area_rel));
        }
    };
    let poly = frame.poly.clone();
    let (lo, hi) = poly2d::bounds(&poly);
    let size = (hi - lo).length();
    let min_area = min_area_rel * size * size;
    // A shadow with no more area on the receiver than the tree would cut off changes nothing
    // (the tree's merge prunes it; so a candidate the broad phase keeps or drops makes no
    // difference, and an incremental update meets a rebuild).
    let kept: Vec<&Piece> = pieces
        .iter()
        .filter(|p| poly2d::signed_area(&p.shadow.penumbra_poly).abs() > min_area)
        .collect();
    let mut raw = RawParts::of(&kept, contacts, light.and_then(|l| chord(&poly, &l)));
    let dark = dark_regions(&kept, light, &poly);
    let receiver = ccw(poly.clone());
    let blockers = Blockers::new(&kept, lo, hi);
    let (parts, partial) = kept_parts(
        &raw,
        &receiver,
        (&dark, &blockers),
        (&frame, light_plane),
        kept.len(),
        eps,
    );
    let mut carriers = std::mem::take(&mut raw.carriers);
    let tri = triangulate(&parts, receiver.len(), eps)?;
    let (positions, tris, constraint) = keep_inside(tri)?;
    let construction = carriers.len() as u32;
    carriers.push(Carrier {
        kind: EdgeKind::Construction,
        occluder: None,
        segment: None,
    });
    let part_boxes: Vec<(DVec2, DVec2)> =
        parts.iter().map(|p| (p.a.min(p.b), p.a.max(p.b))).collect();
    let finder = BoxGrid::new(&part_boxes, lo, hi);
    let dcel = Dcel::from_triangles(positions.clone(), &tris, |a, b| {
        if constraint.contains(&(a.min(b), a.max(b))) {
            nearest_carrier(
                &finder,
                &parts,
                &carriers,
                positions[a as usize],
                positions[b as usize],
            )
        } else {
            construction
        }
    })?;
    let region_of = regions(&tris, &constraint);
    let corners: Vec<[DVec2; 3]> = tris
        .iter()
        .map(|t| t.map(|v| positions[v as usize]))
        .collect();
    let flat = FlatIndex::new(corners);
    let mut cells = Vec::with_capacity(tris.len() + 1);
    cells.push(CellValue::default());
    cells.extend(cell_values(
        &flat,
        &region_of,
        (&kept, &partial),
        light,
        eps,
    ));
    Some(ReceiverDm::from_triangles(
        face,
        frame,
        dcel,
        cells,
        carriers,
        flat,
        eps,
        min_area,
        pieces.len(),
    ))
}

/// The segments an arrangement inserts before trimming, with the carrier of each (its kind,
/// occluder and true extent; the receiver's boundary is carrier 0) and, for an emitter event
/// that another face may hide (a penumbra or internal edge), its critical lines and piece.
struct RawParts {
    carriers: Vec<Carrier>,
    parts: Vec<Part>,
    events: Vec<Option<(Critical, u32)>>,
}

impl RawParts {
    /// The edges of `kept`'s shadows (but smooth ones), the contact segments, and the chord
    /// of the light's plane across the receiver, if any.
    fn of(
        kept: &[&Piece],
        contacts: &[(FaceId, Vec<ShadowEdge>)],
        light_chord: Option<(DVec2, DVec2)>,
    ) -> RawParts {
        let mut raw = RawParts {
            carriers: vec![Carrier {
                kind: EdgeKind::Boundary,
                occluder: None,
                segment: None,
            }],
            parts: Vec::new(),
            events: Vec::new(),
        };
        for (k, p) in kept.iter().enumerate() {
            let s = p.shadow;
            for e in s.penumbra.iter().chain(&s.umbra).chain(&s.internal) {
                if !e.smooth {
                    let event = match e.kind {
                        EdgeKind::Penumbra | EdgeKind::Internal
                            if !p.solid && e.critical != Critical::None =>
                        {
                            Some((e.critical, k as u32))
                        }
                        _ => None,
                    };
                    raw.push(e.kind, Some(s.occluder), e.segment, true, event);
                }
            }
        }
        for (f, segs) in contacts {
            for e in segs {
                raw.push(EdgeKind::D0, Some(*f), e.segment, true, None);
            }
        }
        if let Some(ab) = light_chord {
            raw.push(EdgeKind::LightPlane, None, ab, false, None);
        }
        raw
    }

    fn push(
        &mut self,
        kind: EdgeKind,
        occluder: Option<FaceId>,
        (a, b): (DVec2, DVec2),
        true_extent: bool,
        event: Option<(Critical, u32)>,
    ) {
        self.carriers.push(Carrier {
            kind,
            occluder,
            segment: true_extent.then_some((a, b)),
        });
        self.parts.push(Part {
            a,
            b,
            carrier: self.carriers.len() as u32 - 1,
        });
        self.events.push(event);
    }
}

/// Where the light is hidden whole, so that nothing is a discontinuity: the umbra of each of
/// `kept` (a solid's whole region), and the part of the receiver `poly` behind the light.
fn dark_regions(kept: &[&Piece], light: Option<Line2>, poly: &[DVec2]) -> Vec<Vec<DVec2>> {
    let mut dark: Vec<Vec<DVec2>> = kept
        .iter()
        .map(|p| {
            if p.solid {
                p.shadow.penumbra_poly.clone()
            } else {
                p.shadow.umbra_poly.clone()
            }
        })
        .filter(|u| u.len() >= 3)
        .map(ccw)
        .collect();
    if let Some(l) = light {
        let mut behind = Vec::new();
        poly2d::clip_halfplane(poly, -l.n, -l.c, &mut behind);
        if behind.len() >= 3 {
            dark.push(ccw(behind));
        }
    }
    dark
}

/// The parts to triangulate: the receiver's boundary (`receiver`, counter-clockwise), then
/// what each of `raw` keeps of itself inside the receiver, outside the `dark` regions and
/// where no other face hides its event (`blockers`); and per piece (of `pieces`), whether some
/// of its penumbra edge was hidden (it is then listed wherever it overlaps).
fn kept_parts(
    raw: &RawParts,
    receiver: &[DVec2],
    (dark, blockers): (&[Vec<DVec2>], &Blockers),
    (frame, light_plane): (&ReceiverFrame, &crate::geom::polygon::Plane),
    pieces: usize,
    eps: f64,
) -> (Vec<Part>, Vec<bool>) {
    let (lo, hi) = poly2d::bounds(receiver);
    let dark_boxes: Vec<_> = dark.iter().map(|d| poly2d::bounds(d)).collect();
    let dark_grid = BoxGrid::new(&dark_boxes, lo, hi);
    let mut parts: Vec<Part> = Vec::with_capacity(raw.parts.len() + receiver.len());
    for (i, &a) in receiver.iter().enumerate() {
        let b = receiver[(i + 1) % receiver.len()];
        parts.push(Part { a, b, carrier: 0 });
    }
    // A part along the receiver's boundary is the boundary already (a contact where a face of
    // the receiver's own box meets it: the tree's split along it cuts nothing either).
    let rim: Vec<Line2> = (0..receiver.len())
        .filter_map(|i| Line2::through(receiver[i], receiver[(i + 1) % receiver.len()]))
        .collect();
    let on_rim = |a: DVec2, b: DVec2| {
        rim.iter()
            .any(|l| l.distance(a).abs() <= eps && l.distance(b).abs() <= eps)
    };
    // What a part keeps of itself inside the receiver is measured against the receiver's hull:
    // a face read from a file is convex only to the rounding of its corners (a tube's side
    // has its corners along each long edge a rounding error off the edge's line, on either
    // side of it), and clipping by the line of every edge cut each part that ends on the
    // boundary a rounding error short of it, leaving a gap that joined the regions on either
    // side (the light's plane across such a side: the whole side dark, `open_geometry.rs`).
    let hull = {
        let (mut h, mut tmp) = (receiver.to_vec(), Vec::new());
        poly2d::convex_hull(&mut h, &mut tmp);
        h
    };
    let mut keep = Vec::new();
    let mut partial = vec![false; pieces];
    for (r, event) in raw.parts.iter().zip(&raw.events) {
        visible_parts(r, &hull, (dark, &dark_grid), eps, &mut keep);
        if let Some((c, k)) = *event
            && blockers.cut(frame, light_plane, r, (c, k), eps, &mut keep)
            && raw.carriers[r.carrier as usize].kind == EdgeKind::Penumbra
        {
            partial[k as usize] = true;
        }
        for &(t0, t1) in &keep {
            let (a, b) = (r.a + (r.b - r.a) * t0, r.a + (r.b - r.a) * t1);
            if (b - a).length() > eps && !on_rim(a, b) {
                parts.push(Part {
                    a,
                    b,
                    carrier: r.carrier,
                });
            }
        }
    }
    (parts, partial)
}

/// The carrier of the part of `parts` (by boxes in `grid`) nearest edge `a -> b`'s midpoint: the receiver's boundary
/// first (as in the tree, where a contact along the boundary splits nothing), then a
/// contact among parts as near (so that a vertex on it finds the face touching the
/// receiver).
fn nearest_carrier(
    grid: &BoxGrid,
    parts: &[Part],
    carriers: &[Carrier],
    a: DVec2,
    b: DVec2,
) -> u32 {
    let m = 0.5 * (a + b);
    let tie = crate::geom::tolerances::CARRIER_TIE_REL * (b - a).length();
    let mut best: Option<(f64, u8, u32)> = None;
    for &i in grid.at(m) {
        let p = &parts[i as usize];
        let d = poly2d::segment_distance(m, p.a, p.b);
        let d0 = match carriers[p.carrier as usize].kind {
            EdgeKind::Boundary => 2,
            EdgeKind::D0 => 1,
            _ => 0,
        };
        let better = match best {
            None => true,
            Some((bd, bd0, _)) => d < bd - tie || (d <= bd + tie && d0 > bd0),
        };
        if better {
            best = Some((d, d0, p.carrier));
        }
    }
    best.map_or(0, |(_, _, c)| c)
}

/// `poly` counter-clockwise.
pub(super) fn ccw(mut poly: Vec<DVec2>) -> Vec<DVec2> {
    if poly2d::signed_area(&poly) < 0.0 {
        poly.reverse();
    }
    poly
}

/// The part of line `l` inside convex `poly`.
pub(super) fn chord(poly: &[DVec2], l: &Line2) -> Option<(DVec2, DVec2)> {
    let n = poly.len();
    let mut hits = Vec::new();
    for i in 0..n {
        let (p, q) = (poly[i], poly[(i + 1) % n]);
        let (dp, dq) = (l.distance(p), l.distance(q));
        if (dp < 0.0) != (dq < 0.0) {
            hits.push(p + (q - p) * (dp / (dp - dq)));
        }
    }
    (hits.len() == 2).then(|| (hits[0], hits[1]))
}

/// The parameter intervals of `r` inside `receiver` (convex) and outside every dark region it
/// goes into by more than `eps` (into `out`).
pub(super) fn visible_parts(
    r: &Part,
    receiver: &[DVec2],
    (dark, grid): (&[Vec<DVec2>], &BoxGrid),
    eps: f64,
    out: &mut Vec<(f64, f64)>,
) {
    out.clear();
    let Some(inside) = interval_in(r.a, r.b, receiver, 0.0) else {
        return;
    };
    out.push(inside);
    let mut near = Vec::new();
    grid.query(r.a.min(r.b), r.a.max(r.b), &mut near);
    for d in near.iter().map(|&i| &dark[i as usize]) {
        // Cut where it enters the region, if it goes in deeper than `eps` anywhere: its new
        // end then lies on the region's edge (within rounding, so it is snapped onto the edge
        // whatever the scale), not a tolerance inside it.
        if interval_in(r.a, r.b, d, eps).is_none() {
            continue;
        }
        let Some((h0, h1)) = interval_in(r.a, r.b, d, 0.0) else {
            continue;
        };
        take_out(out, (h0, h1));
        if out.is_empty() {
            return;
        }
    }
}

/// The parameters of segment `a -> b` at least `margin` inside convex counter-clockwise
/// `poly`, if any.
pub(super) fn interval_in(a: DVec2, b: DVec2, poly: &[DVec2], margin: f64) -> Option<(f64, f64)> {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    let n = poly.len();
    for i in 0..n {
        let l = Line2::through(poly[i], poly[(i + 1) % n])?;
        let (da, db) = (l.distance(a) - margin, l.distance(b) - margin);
        if da < 0.0 && db < 0.0 {
            return None;
        }
        if da < 0.0 {
            t0 = t0.max(da / (da - db));
        } else if db < 0.0 {
            t1 = t1.min(da / (da - db));
        }
        if t0 >= t1 {
            return None;
        }
    }
    Some((t0, t1))
}
