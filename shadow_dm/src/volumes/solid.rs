//! The umbra of a convex solid on a receiver: where the solid as a whole hides all of the
//! light though none of its faces alone does (a thin slab under a wide light: its top face and
//! its side faces each leave part of the light visible, together none).
//!
//! The paper merges each face's shadow volumes; their umbrae are umbrae of single faces, so
//! the region dark only behind the whole solid is left inside penumbra cells, where the mesh
//! interpolates across it (a leak). The solid's umbra, from the same emitter-EV planes taken
//! over its vertices and edges, is merged after its faces and marks those cells dark.
//!
//! For a convex light `L` and a convex solid `O`, a point is in the umbra iff it lies on the
//! inner side of every face plane of `O` that has part of `L` outside it (else a segment to
//! that part misses `O`), inside every separating plane (the penumbra) and on `L`'s side of
//! every supporting plane (through a light edge and a vertex of `O`, or a light vertex and two
//! vertices of `O`, with `L` and `O` on one side).

use glam::DVec3;

use super::frame::{ReceiverFrame, Restricted};
use super::shadow::{
    Critical, EdgeKind, ShadowEdgeSeed, ShadowTolerances, SingleShadow, Tag, Tagged, clip_tagged,
    edges_of, light_in_front, sides, tagged_area,
};
use crate::geom::line2::Line2;
use crate::geom::polygon::{Plane, clip_convex_by};
use crate::model::{Face, FaceId};

/// The umbra of the convex solid with faces `faces` on the receiver of `frame`, as a shadow of
/// face `rep` whose penumbra and umbra are that region (no internal edges); `None` if there is
/// none, or if no face plane has all of the light outside it (a light that may reach into the
/// solid). Its edges are umbra boundaries (or contacts where a face plane bounds it).
pub fn solid_umbra(
    frame: &ReceiverFrame,
    light: &[DVec3],
    light_plane: &Plane,
    rep: FaceId,
    faces: &[&Face],
    tol: &ShadowTolerances,
) -> Option<SingleShadow> {
    // The light wholly outside one face plane: clear of the solid (else none of this holds).
    if !faces
        .iter()
        .any(|f| light.iter().all(|&l| f.plane.distance(l) > tol.eps3))
    {
        return None;
    }
    let rp = frame.plane;
    let lr = light_in_front(frame, light, tol)?;
    // The solid's part in the slab: its faces clipped to it, as points.
    let mut points: Vec<DVec3> = Vec::new();
    let (mut o1, mut o2) = (Vec::new(), Vec::new());
    for f in faces {
        clip_convex_by(&f.vertices, |y| rp.distance(y), &mut o1);
        clip_convex_by(&o1, |y| light_plane.distance(y), &mut o2);
        // A corner is shared by three faces or more: once is enough (the planes through it
        // again would be the same planes, and they grow with the square of the points).
        for &y in &o2 {
            if !points.contains(&y) {
                points.push(y);
            }
        }
    }
    if points.len() < 4 {
        return None;
    }
    let mut tagged: Tagged = frame.poly.iter().map(|&p| (p, Tag::Boundary)).collect();
    // Keeps the side `r` of the region; `None` when nothing is left.
    let cut = |tagged: &mut Tagged, r: Restricted, kind: EdgeKind| -> Option<()> {
        match r {
            Restricted::Line(line) => {
                let seed = ShadowEdgeSeed {
                    line,
                    kind,
                    smooth: false,
                    critical: Critical::None,
                };
                *tagged = clip_tagged(tagged, &line, Tag::Edge(seed), tol.eps2);
                (!tagged.is_empty()).then_some(())
            }
            Restricted::All => Some(()),
            Restricted::Nothing => None,
        }
    };
    match frame.restrict(light_plane.normal, light_plane.offset, 1.0) {
        Restricted::Line(line) => {
            tagged = clip_tagged(&tagged, &line, Tag::Boundary, tol.eps2);
        }
        Restricted::All => {}
        Restricted::Nothing => return None,
    }
    // Behind every face plane that has part of the light outside it.
    for plane in faces.iter().map(|f| f.plane) {
        if lr.iter().any(|&l| plane.distance(l) > tol.eps3) {
            let r = frame.restrict(plane.normal, plane.offset, -1.0);
            cut(&mut tagged, r, EdgeKind::D0)?;
        }
    }
    let mut umbra_lines: Vec<(Line2, EdgeKind)> = Vec::new();
    let mut umbra_missing = false;
    for (n, c) in ev_planes(&lr, &points) {
        let eps = tol.eps3 * n.length();
        let light_side = side_of(sides(&lr, n, c, eps));
        let occ_side = side_of(sides(&points, n, c, eps));
        if light_side == 0.0 || occ_side == 0.0 {
            continue;
        }
        if occ_side == -light_side {
            cut(
                &mut tagged,
                frame.restrict(n, c, occ_side),
                EdgeKind::Penumbra,
            )?;
        } else {
            match frame.restrict(n, c, occ_side) {
                Restricted::Line(line) => umbra_lines.push((line, EdgeKind::Umbra)),
                Restricted::All => {}
                Restricted::Nothing => umbra_missing = true,
            }
        }
    }
    if umbra_missing {
        return None;
    }
    // The umbra: the penumbra cut by the supports, every side tagged (its region is the
    // intersection of its edges' half-planes within the receiver).
    for (line, kind) in umbra_lines {
        cut(&mut tagged, Restricted::Line(line), kind)?;
    }
    if tagged.len() < 3 || tagged_area(&tagged) <= tol.min_area {
        return None;
    }
    let poly: Vec<_> = tagged.iter().map(|x| x.0).collect();
    let mut edges = edges_of(&tagged, |_| true);
    for e in &mut edges {
        if e.kind != EdgeKind::D0 {
            e.kind = EdgeKind::Umbra;
        }
    }
    Some(SingleShadow {
        occluder: rep,
        penumbra_poly: poly.clone(),
        penumbra: edges,
        umbra_poly: poly,
        umbra: Vec::new(),
        internal: Vec::new(),
    })
}

fn side_of((pos, neg): (bool, bool)) -> f64 {
    match (pos, neg) {
        (true, false) => 1.0,
        (false, true) => -1.0,
        _ => 0.0,
    }
}

/// The emitter-EV planes `(n, c)` (`n . y = c`) through each light edge and solid point, and
/// through each light vertex and pair of solid points (the pairs include every edge of the
/// solid; a supporting or separating plane through two points of a convex solid holds one of
/// its edges or faces, so the others change nothing).
fn ev_planes(light: &[DVec3], points: &[DVec3]) -> Vec<(DVec3, f64)> {
    let nl = light.len();
    let mut planes = Vec::new();
    for j in 0..nl {
        let (la, lb) = (light[j], light[(j + 1) % nl]);
        for &v in points {
            let n = (lb - la).cross(v - la);
            if n.length_squared() > 0.0 {
                planes.push((n, n.dot(la)));
            }
        }
    }
    for &l in light {
        for (i, &a) in points.iter().enumerate() {
            for &b in &points[i + 1..] {
                let n = (a - l).cross(b - l);
                if n.length_squared() > 0.0 {
                    planes.push((n, n.dot(l)));
                }
            }
        }
    }
    planes
}
