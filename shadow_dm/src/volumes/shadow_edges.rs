//! What a shadow is on a receiver: its penumbra and umbra polygons, each edge with what made
//! it (its kind, the line it lies on, its critical lines), and the tagged polygons the edges
//! are cut from.

use glam::{DVec2, DVec3};

use crate::geom::line2::Line2;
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
pub(crate) struct ShadowEdge {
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
pub(crate) enum Critical {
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
pub(crate) struct SingleShadow {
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
