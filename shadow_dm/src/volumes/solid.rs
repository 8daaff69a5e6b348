//! The umbra of a convex solid on a receiver: where the solid as a whole hides all of the
//! light though none of its faces alone does (a thin slab under a wide light: its top face and
//! its side faces each leave part of the light visible, together none).
//!
//! The paper merges each face's shadow volumes; their umbrae are umbrae of single faces, so
//! the region dark only behind the whole solid is left inside penumbra cells, where the mesh
//! interpolates across it (a leak). The solid's umbra, from the same emitter-EV planes taken
//! over its vertices and edges, is merged after its faces and marks those cells dark.
//!
//! For a convex light `L` and a convex solid `O`, a point is in the umbra iff every segment from
//! it to `L` meets `O`, iff it lies in the shadow of `O` from every corner of `L` (if the
//! segments to two light points meet `O`, so does every segment to a point between them: it
//! crosses the chord of `O` joining the two hits). The shadow from a corner `l` is the cone from
//! `l` over `O` beyond `O`'s faces that `l` sees: inside every plane through `l` and an edge of
//! `O`'s outline from `l` (an edge between a face `l` sees and one it does not), and behind
//! every face plane `l` is in front of. Each of these is decided by the sign of `l` against a
//! face plane, never by testing the solid's other corners against a plane: a tube read from a
//! file has the corners along each long edge a rounding error off its line, on both sides of
//! any plane through a piece of it, and a test of corners called every such plane neither
//! supporting nor separating, so the umbra lost its bounds (whole strips of a floor dark under
//! a thin tube: see `tests/tests/open_geometry.rs`).

use glam::DVec3;

use super::frame::{ReceiverFrame, Restricted};
use super::shadow::{
    Critical, EdgeKind, ShadowEdgeSeed, SingleShadow, Tag, Tagged, clip_tagged, edges_of,
    light_in_front, tagged_area,
};
use crate::geom::polygon::Plane;
use crate::geom::predicates::Sign;
use crate::geom::tolerances::ShadowTolerances;
use crate::model::{Face, FaceId};

/// The umbra of the convex solid made of `members` (indices into `object`, the faces of its
/// object, whose twins index the same slice) on the receiver of `frame`, as a shadow of face
/// `rep` whose penumbra and umbra are that region (no internal edges); `None` if there is
/// none, or if no face plane has all of the light outside it (a light that may reach into the
/// solid). Its edges are umbra boundaries (or contacts where a face plane bounds it).
pub(crate) fn solid_umbra(
    frame: &ReceiverFrame,
    light: &[DVec3],
    light_plane: &Plane,
    rep: FaceId,
    object: &[Face],
    members: &[usize],
    tol: &ShadowTolerances,
) -> Option<SingleShadow> {
    let eps = tol.eps3;
    // The light wholly outside one face plane: clear of the solid (else none of this holds).
    if !members
        .iter()
        .any(|&f| light.iter().all(|&l| object[f].plane.distance(l) > eps))
    {
        return None;
    }
    let rp = frame.plane;
    // Nothing of the solid strictly between the receiver's plane and the light's: it hides
    // nothing from the receiver.
    if !members.iter().any(|&f| {
        object[f]
            .vertices
            .iter()
            .any(|&v| rp.distance(v) > eps && light_plane.distance(v) > eps)
    }) {
        return None;
    }
    // Every edge of the solid between two of its faces (its outline is made of them).
    let mut row = vec![None; object.len()];
    for (k, &f) in members.iter().enumerate() {
        row[f] = Some(k);
    }
    if !members.iter().all(|&f| {
        object[f]
            .twins
            .iter()
            .all(|t| t.is_some_and(|t| row.get(t as usize).is_some_and(Option::is_some)))
    }) {
        return None;
    }
    let lr = light_in_front(frame, light, tol)?;
    let mut tagged: Tagged = frame.poly.iter().map(|&p| (p, Tag::Boundary)).collect();
    match frame.restrict(light_plane.normal, light_plane.offset, 1.0) {
        Restricted::Line(line) => {
            tagged = clip_tagged(&tagged, &line, Tag::Boundary, tol.eps2);
        }
        Restricted::All => {}
        Restricted::Nothing => return None,
    }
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
    // Per face, the sign of each light corner against its plane.
    let signs: Vec<Vec<Sign>> = members
        .iter()
        .map(|&f| {
            let plane = object[f].plane;
            lr.iter()
                .map(|&l| Sign::with_tolerance(plane.distance(l), eps))
                .collect()
        })
        .collect();
    // Behind every face plane that some light corner does not see from behind.
    for (k, &f) in members.iter().enumerate() {
        if signs[k].iter().any(|&s| s != Sign::Negative) {
            let plane = object[f].plane;
            cut(
                &mut tagged,
                frame.restrict(plane.normal, plane.offset, -1.0),
                EdgeKind::D0,
            )?;
        }
    }
    // Inside the cone from each light corner over the solid.
    for (j, &l) in lr.iter().enumerate() {
        for (n, c, side) in outline_planes(object, members, &row, &signs, j, l) {
            cut(&mut tagged, frame.restrict(n, c, side), EdgeKind::Umbra)?;
        }
    }
    if tagged.len() < 3 || tagged_area(&tagged) <= tol.min_area {
        return None;
    }
    let poly: Vec<_> = tagged.iter().map(|x| x.0).collect();
    let edges = edges_of(&tagged, |_| true);
    Some(SingleShadow {
        occluder: rep,
        penumbra_poly: poly.clone(),
        penumbra: edges,
        umbra_poly: poly,
        umbra: Vec::new(),
        internal: Vec::new(),
    })
}

/// The planes `(n, c, side)` (`n . y = c`, the solid on `side` of it) through light corner `l`
/// (column `j` of `signs`) and each edge of the solid's outline from `l`: an edge whose two
/// faces `l` sees from different sides, or one of them edge-on. The side is that of the face
/// `l` is clearly off: the face's interior is left of its edge about its normal, so it lies
/// opposite to `l`'s side of its plane. `row` maps a face of the object to its row of `signs`.
fn outline_planes(
    object: &[Face],
    members: &[usize],
    row: &[Option<usize>],
    signs: &[Vec<Sign>],
    j: usize,
    l: DVec3,
) -> Vec<(DVec3, f64, f64)> {
    let mut planes = Vec::new();
    for (k, &f) in members.iter().enumerate() {
        let face = &object[f];
        let sf = signs[k][j];
        let n = face.vertices.len();
        for (e, twin) in face.twins.iter().enumerate() {
            let Some(g) = twin.and_then(|t| row[t as usize]) else {
                continue;
            };
            let sg = signs[g][j];
            // Each edge once: from the face `l` sees, or from the edge-on one against a back
            // face.
            let from_here = matches!(
                (sf, sg),
                (Sign::Positive, Sign::Negative | Sign::Zero) | (Sign::Zero, Sign::Negative)
            );
            if !from_here {
                continue;
            }
            let (va, vb) = (face.vertices[e], face.vertices[(e + 1) % n]);
            let normal = (va - l).cross(vb - l);
            if normal.length_squared() == 0.0 {
                continue;
            }
            // Off `face`'s plane the solid is on the side opposite to `l`'s, the negative one
            // here; edge-on, the back face decides, and its edge runs the other way with `l`
            // behind it: the negative side again.
            planes.push((normal, normal.dot(l), -1.0));
        }
    }
    planes
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::polygon_sampling::point_in_polygon;
    use crate::model::desc::{LightDesc, SceneDesc};
    use crate::reference::exact::{ExactReference, SamplePoint};
    use crate::scene::Scene;
    use crate::volumes::shadow::tests::{floor, tube};
    use rand::SeedableRng;

    /// For random floor points under a long tube at a slant (its corners along each long edge
    /// rounded to `f32`, so a rounding error off their lines): in the solid's umbra exactly
    /// where the tube hides all of the light, under lights from much narrower than the tube to
    /// wider than it.
    #[test]
    fn a_noisy_tube_s_umbra_is_where_it_hides_all_of_the_light() {
        let mut inside_seen = 0;
        for (half, seed) in [(0.05, 1), (0.2, 2), (1.5, 3)] {
            let desc = SceneDesc {
                objects: vec![
                    floor(),
                    tube(
                        DVec3::new(-0.3, 0.9, -2.7),
                        DVec3::new(0.4, 1.4, 3.2),
                        0.36,
                        16,
                        32,
                    ),
                ],
                lights: vec![LightDesc::rectangle(
                    DVec3::new(0.0, 3.2, 0.0),
                    DVec3::new(half, 0.0, 0.0),
                    DVec3::new(0.0, 0.0, half),
                    1.0,
                )],
            };
            let scene = Scene::try_new(&desc).unwrap();
            let frame = ReceiverFrame::new(scene.face(FaceId(0)));
            let tol = scene.shadow_tolerances();
            let l = scene.light();
            // The tube's faces (its twins number them from 0).
            let faces = &scene.faces()[1..];
            let members: Vec<usize> = (0..faces.len()).collect();
            let umbra = solid_umbra(
                &frame,
                &l.vertices,
                &l.plane,
                FaceId(1),
                faces,
                &members,
                &tol,
            );
            let poly = umbra.map(|s| s.umbra_poly).unwrap_or_default();
            let reference = ExactReference::new(&scene);
            let solid: Vec<FaceId> = members.iter().map(|&f| FaceId(f as u32 + 1)).collect();
            let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
            let margin = 1e-6 * scene.size();
            for _ in 0..4000 {
                let p3 = point_in_polygon(&scene.face(FaceId(0)).vertices, &mut rng);
                let p = frame.to_2d(p3);
                let n = poly.len();
                let d = (0..n)
                    .map(|i| crate::geom::line2::Line2::through(poly[i], poly[(i + 1) % n]))
                    .map(|l| l.map_or(f64::NEG_INFINITY, |l| l.distance(p)))
                    .fold(f64::INFINITY, f64::min);
                if n >= 3 && d.abs() < margin {
                    continue;
                }
                let inside = n >= 3 && d > 0.0;
                let sp = SamplePoint {
                    face: Some(FaceId(0)),
                    position: p3,
                    normal: DVec3::Y,
                };
                let full = reference.irradiance_with_occluders(&sp, []);
                let e = reference.irradiance_with_occluders(&sp, solid.iter().copied());
                assert_eq!(
                    inside,
                    e <= 1e-12 * full,
                    "light {half}: at {p3}: E {e} of {full}"
                );
                inside_seen += inside as usize;
            }
        }
        assert!(inside_seen > 100, "{inside_seen} points in an umbra");
    }
}
