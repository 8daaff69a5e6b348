//! The mesh's guard: what it says of itself checked against the exact reference `E*`, so that
//! a model the mesher gets wrong is never shown wrong in silence.
//!
//! Two claims are checked, each light's mesh against that light's `E*` and, with several
//! lights, the overlaid mesh against their sum:
//! - a cell classified dark (in the umbra of one of its occluders, or behind the light's
//!   plane) sees none of the light: `E*` at a point inside it (each of its triangles'
//!   centroids) is 0;
//! - every corner value is the exact value there: `E*` at the corner equals it (but where
//!   another face touches the receiver at the corner: there the value depends on the way a
//!   point comes to it, and each cell carries its own limit).
//!
//! Both within [`GUARD_REL`] of the brightest `E*` the check met, and neither where another
//! face touches the receiver (within [`GUARD_NEAR_REL`] of the scene's size): at a contact the
//! values are one-sided limits and a sliver's class is decided by a rounding error. A tube whose umbra lost its
//! bounds left whole strips of a floor dark where half the light is seen: `E*` half the
//! brightest value in an umbra cell, a violation a million times over the bar.

use std::fmt;

use glam::DVec3;
use rayon::prelude::*;

use crate::cells::dcel::CellId;
use crate::dm::{DiscontinuityMesh, ReceiverResult};
use crate::geom::tolerances::{GUARD_FLAT, GUARD_NEAR_REL, GUARD_REL};
use crate::model::FaceId;
use crate::reference::exact::{ExactReference, ReferenceScratch, SamplePoint};
use crate::scene::Scene;

/// What a passing check looked at.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GuardReport {
    /// Dark cells (umbra, or behind the light) checked, each at every one of its triangles'
    /// centroids.
    pub dark_cells: usize,
    /// Points inside dark cells where `E*` was computed.
    pub dark_points: usize,
    /// Corner values checked (one per vertex and cell around it, per mesh).
    pub values: usize,
    /// Corner values left out: another face touches the receiver there (a contact, or a
    /// neighbour along its edge).
    pub values_left_out: usize,
    /// The brightest `E*` met (the scale of `GUARD_REL`).
    pub e_max: f64,
    /// The largest `|value - E*| / e_max` over the corners.
    pub worst_value_rel: f64,
    /// The largest `E* / e_max` inside a dark cell.
    pub worst_dark_rel: f64,
}

/// What the mesh claims that `E*` contradicts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GuardClaim {
    /// A cell classified dark (in an umbra, or behind the light's plane) sees part of the
    /// light.
    DarkLit,
    /// A corner value is not the exact value there.
    WrongValue,
}

/// A cell's class, as the guard names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CellClass {
    /// No occluder: lit.
    Lit,
    /// Occluders, none hiding all of the light.
    Penumbra,
    /// In the umbra of one of its occluders (or of a solid).
    Umbra,
    /// Behind the light's plane.
    BehindLight,
}

impl fmt::Display for CellClass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            CellClass::Lit => "lit",
            CellClass::Penumbra => "penumbra",
            CellClass::Umbra => "umbra",
            CellClass::BehindLight => "behind the light",
        })
    }
}

/// An occluder of a cell, as the guard names it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct NamedFace {
    /// The face.
    pub face: FaceId,
    /// Its object's name.
    pub object: String,
    /// Its number within its object.
    pub index: u32,
}

impl NamedFace {
    fn new(scene: &Scene, face: FaceId) -> NamedFace {
        let ob = scene.object(scene.face(face).object);
        NamedFace {
            face,
            object: ob.name.clone(),
            index: face.0 - ob.first_face,
        }
    }
}

impl fmt::Display for NamedFace {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/face {}", self.object, self.index)
    }
}

/// A violation: the receiver, the cell, its class and occluders, where, and the two values.
#[derive(Clone, Debug, PartialEq)]
pub struct GuardError {
    /// What was contradicted.
    pub claim: GuardClaim,
    /// The receiving face.
    pub receiver: NamedFace,
    /// The light whose mesh it is (`None`: the overlay of every light's).
    pub light: Option<usize>,
    /// The cell.
    pub cell: CellId,
    /// Its class.
    pub class: CellClass,
    /// Its occluders (umbra ones first), each with whether the cell is in its umbra.
    pub occluders: Vec<(NamedFace, bool)>,
    /// The point checked.
    pub at: DVec3,
    /// `E*` there.
    pub exact: f64,
    /// What the mesh holds there.
    pub mesh: f64,
    /// The scale: the brightest `E*` the check met.
    pub e_max: f64,
}

impl fmt::Display for GuardError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let what = match self.claim {
            GuardClaim::DarkLit => "a dark cell sees the light",
            GuardClaim::WrongValue => "a vertex value is not the exact value",
        };
        let light = match self.light {
            Some(l) => format!("light {l}'s mesh"),
            None => "the lights' overlay".to_string(),
        };
        write!(
            f,
            "guard: {what}: receiver {}, {light}, cell {} ({}), occluders [",
            self.receiver, self.cell.0, self.class
        )?;
        for (i, (o, umbra)) in self.occluders.iter().enumerate() {
            let sep = if i == 0 { "" } else { ", " };
            let umbra = if *umbra { " (umbra)" } else { "" };
            write!(f, "{sep}{o}{umbra}")?;
        }
        write!(
            f,
            "], at [{:.6}, {:.6}, {:.6}]: E* {:.6e}, mesh {:.6e} ({:.3e} of the brightest {:.6e})",
            self.at.x,
            self.at.y,
            self.at.z,
            self.exact,
            self.mesh,
            (self.mesh - self.exact).abs() / self.e_max.max(f64::MIN_POSITIVE),
            self.e_max
        )
    }
}

impl std::error::Error for GuardError {}

/// The class of a cell from its value.
fn class_of(r: &ReceiverResult, c: CellId) -> CellClass {
    let v = r.cell(c);
    if v.behind_light() {
        CellClass::BehindLight
    } else if v.occluders().iter().any(|o| o.umbra) {
        CellClass::Umbra
    } else if v.occluders().is_empty() {
        CellClass::Lit
    } else {
        CellClass::Penumbra
    }
}

/// One mesh to check: its receivers, the scene its faces are in, and which light's `E*` it
/// claims (`None`: every light's).
struct View<'a> {
    receivers: Vec<&'a ReceiverResult>,
    light: Option<usize>,
}

/// A point to evaluate and what the mesh claims there.
struct Probe {
    receiver: usize,
    cell: CellId,
    /// A point inside an umbra cell, or the corner.
    at: DVec3,
    claim: GuardClaim,
    mesh: f64,
}

/// Checks `dm` (built on `reference`'s scene) against `E*`: every umbra cell dark inside,
/// every corner value exact (see the module's doc). The first violation, in receiver order,
/// is the error (boxed: it carries the cell's occluders).
pub fn check_mesh(
    dm: &DiscontinuityMesh,
    reference: &ExactReference<'_>,
) -> Result<GuardReport, Box<GuardError>> {
    let lights = dm.light_count();
    let mut views: Vec<View<'_>> = (0..lights)
        .map(|l| View {
            receivers: dm.light_receivers(l).iter().collect(),
            light: Some(l),
        })
        .collect();
    if lights > 1 {
        views.push(View {
            receivers: dm.receivers().collect(),
            light: None,
        });
    }
    check_views(&views, reference)
}

/// [`check_mesh`] over the meshes `views`.
fn check_views(
    views: &[View<'_>],
    reference: &ExactReference<'_>,
) -> Result<GuardReport, Box<GuardError>> {
    let scene = reference.scene();
    let mut report = GuardReport::default();
    // Every point's E* first (the scale is the brightest of them), then the verdicts.
    let mut checked: Vec<(usize, Vec<Probe>, Vec<f64>)> = Vec::new();
    for (k, view) in views.iter().enumerate() {
        let probes: Vec<Probe> = view
            .receivers
            .par_iter()
            .enumerate()
            .flat_map_iter(|(i, r)| probes_of(i, r, view.light.is_some(), reference))
            .collect();
        report.values_left_out += view
            .receivers
            .iter()
            .map(|r| corners_of(r).len())
            .sum::<usize>()
            - probes
                .iter()
                .filter(|p| p.claim == GuardClaim::WrongValue)
                .count();
        let exact: Vec<f64> = probes
            .par_iter()
            .map_init(ReferenceScratch::default, |s, p| {
                let face = view.receivers[p.receiver].face();
                let point = SamplePoint {
                    face: Some(face),
                    position: p.at,
                    normal: scene.face(face).plane.normal,
                };
                match view.light {
                    Some(l) => reference.light_irradiance_scratch(l, &point, s),
                    None => reference.irradiance_with_scratch(&point, s).0,
                }
            })
            .collect();
        report.e_max = exact.iter().copied().fold(report.e_max, f64::max);
        checked.push((k, probes, exact));
    }
    let e_max = report.e_max;
    for (k, probes, exact) in checked {
        let view = &views[k];
        for (p, &e) in probes.iter().zip(&exact) {
            let off = match p.claim {
                GuardClaim::DarkLit => {
                    report.dark_points += 1;
                    report.worst_dark_rel = report.worst_dark_rel.max(e / e_max);
                    e
                }
                GuardClaim::WrongValue => {
                    report.values += 1;
                    let d = (p.mesh - e).abs();
                    report.worst_value_rel = report.worst_value_rel.max(d / e_max);
                    d
                }
            };
            if off > GUARD_REL * e_max || !off.is_finite() {
                return Err(Box::new(violation(scene, view, p, e, e_max)));
            }
        }
        if view.light.is_some() {
            report.dark_cells += view
                .receivers
                .iter()
                .map(|r| {
                    r.cell_ids()
                        .filter(|&c| {
                            matches!(class_of(r, c), CellClass::Umbra | CellClass::BehindLight)
                        })
                        .count()
                })
                .sum::<usize>();
        }
    }
    Ok(report)
}

/// The error for probe `p` of `view`, where `E*` is `exact`.
fn violation(scene: &Scene, view: &View<'_>, p: &Probe, exact: f64, e_max: f64) -> GuardError {
    let r = &view.receivers[p.receiver];
    let face = r.face();
    GuardError {
        claim: p.claim,
        receiver: NamedFace::new(scene, face),
        light: view.light,
        cell: p.cell,
        class: class_of(r, p.cell),
        occluders: r
            .cell(p.cell)
            .occluders()
            .iter()
            .map(|o| (NamedFace::new(scene, o.face), o.umbra))
            .collect(),
        at: p.at,
        exact,
        mesh: p.mesh,
        e_max,
    }
}

/// Receiver number `i`'s probes: the centroid of every triangle of a dark cell (umbra or
/// behind the light, where the cells are its light's own, `cells_own`), and each corner value
/// once per vertex and cell, at the vertex; none where another face touches the receiver (see
/// [`touched`]).
fn probes_of(
    i: usize,
    r: &ReceiverResult,
    cells_own: bool,
    reference: &ExactReference<'_>,
) -> Vec<Probe> {
    let frame = r.frame();
    let pos = r.positions();
    let tris = r.triangles();
    let mut probes = Vec::new();
    for (tri, &cell) in tris.iter().zip(r.triangle_cells()) {
        if cells_own && matches!(class_of(r, cell), CellClass::Umbra | CellClass::BehindLight) {
            let c = (pos[tri[0] as usize] + pos[tri[1] as usize] + pos[tri[2] as usize]) / 3.0;
            let at = frame.to_3d(c);
            // A sliver along a contact (a rod's side where it stands in the floor) is dark or
            // not by a rounding error.
            if !touched(reference, r.face(), at) {
                probes.push(Probe {
                    receiver: i,
                    cell,
                    at,
                    claim: GuardClaim::DarkLit,
                    mesh: 0.0,
                });
            }
        }
    }
    let mut last: Option<(u32, bool)> = None;
    for (v, cell, t, k) in corners_of(r) {
        let at = frame.to_3d(pos[v as usize]);
        let skip = match last {
            Some((u, skip)) if u == v => skip,
            _ => touched(reference, r.face(), at),
        };
        last = Some((v, skip));
        if !skip {
            probes.push(Probe {
                receiver: i,
                cell,
                at,
                claim: GuardClaim::WrongValue,
                mesh: r.corner_values()[t][k],
            });
        }
    }
    probes
}

/// Whether `x` is within `eps` of an edge of `face` (in its plane).
fn near_rim(face: &crate::model::Face, x: DVec3, eps: f64) -> bool {
    let v = &face.vertices;
    (0..v.len()).any(|i| {
        let (a, b) = (v[i], v[(i + 1) % v.len()]);
        let inward = face.plane.normal.cross(b - a).normalize_or_zero();
        inward.dot(x - a) <= eps
    })
}

/// Each corner value once: `(vertex, cell, triangle, corner)` for every vertex and cell around
/// it, in vertex order.
fn corners_of(r: &ReceiverResult) -> Vec<(u32, CellId, usize, usize)> {
    let mut corners = Vec::new();
    for (t, (tri, &cell)) in r.triangles().iter().zip(r.triangle_cells()).enumerate() {
        for (k, &v) in tri.iter().enumerate() {
            corners.push((v, cell, t, k));
        }
    }
    corners.sort_unstable();
    corners.dedup_by_key(|&mut (v, c, ..)| (v, c));
    corners
}

/// Whether a face other than `receiver` comes within [`GUARD_NEAR_REL`] of the scene's size
/// of `x`: an occluder standing on the receiver there hides a part of the light that depends
/// on the way a point comes to `x` (a box's corner on a floor: each cell around it has its own
/// limit, and even within one cell the limit is not one value), and a neighbour along the
/// receiver's edge stands a rounding error in front of its plane, so `E*` at `x` itself says
/// nothing about the mesh there.
fn touched(reference: &ExactReference<'_>, receiver: FaceId, x: DVec3) -> bool {
    let scene = reference.scene();
    let eps = GUARD_NEAR_REL * scene.size();
    let normal = scene.face(receiver).plane.normal;
    let mut near = false;
    reference
        .bvh()
        .for_each_in_box(x - DVec3::splat(eps), x + DVec3::splat(eps), |f| {
            let face = scene.face(f);
            // A face lying in the receiver's plane (a box's bottom on the floor) touches it
            // only along its rim: standing a rounding error in front, it hides light near the
            // horizon there, and under it there is none to hide.
            let flat = face.plane.normal.dot(normal).abs() >= 1.0 - GUARD_FLAT;
            near |= f != receiver && face.is_near(x, eps) && (!flat || near_rim(face, x, eps));
        });
    near
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cells::dm_tree::Occ;
    use crate::dm::DmOptions;
    use crate::model::desc::ObjectDesc;
    use glam::DVec3;

    /// A floor under a plate floating below a square light: umbra under its middle, penumbra
    /// around, lit beyond.
    fn plate_scene() -> Scene {
        let plate = ObjectDesc::cuboid(
            "plate",
            DVec3::new(-1.0, 1.0, -1.0),
            DVec3::new(1.0, 1.1, 1.0),
        );
        Scene::under_square_light(vec![plate], 0.3)
    }

    fn check(
        receivers: &[ReceiverResult],
        reference: &ExactReference<'_>,
    ) -> Result<GuardReport, Box<GuardError>> {
        check_views(
            &[View {
                receivers: receivers.iter().collect(),
                light: Some(0),
            }],
            reference,
        )
    }

    /// The floor's place among `receivers`.
    fn floor_of(receivers: &[ReceiverResult]) -> usize {
        receivers
            .iter()
            .position(|r| r.face() == FaceId(0))
            .unwrap()
    }

    #[test]
    fn a_right_mesh_passes_and_a_lit_cell_called_umbra_fails() {
        let scene = plate_scene();
        let dm = DiscontinuityMesh::build(&scene, DmOptions::default());
        let reference = ExactReference::new(&scene);
        let report = check_mesh(&dm, &reference).unwrap();
        assert!(report.dark_cells > 0 && report.values > 0, "{report:?}");
        assert!(report.worst_value_rel < 1e-9 && report.worst_dark_rel < 1e-9);
        // The floor's cell at its lit corner, called umbra behind the plate's bottom.
        let mut receivers = dm.receivers().cloned().collect::<Vec<_>>();
        let floor = floor_of(&receivers);
        let r = &mut receivers[floor];
        let corner = r.frame().to_2d(DVec3::new(2.9, 0.0, 2.9));
        let cell = r.locate(corner);
        assert!(r.cell(cell).occluders().is_empty(), "a lit corner");
        r.dm.cells[cell.0 as usize].occluders.push(Occ {
            face: FaceId(1),
            object: crate::model::ObjectId(1),
            umbra: true,
        });
        let e = check(&receivers, &reference).unwrap_err();
        assert_eq!(
            (e.claim, e.cell, e.class),
            (GuardClaim::DarkLit, cell, CellClass::Umbra)
        );
        assert_eq!(e.receiver.object, "floor");
        assert_eq!(e.occluders.len(), 1);
        assert!(e.occluders[0].1 && e.exact > 0.05 * e.e_max, "{e}");
        assert!(e.to_string().contains("floor/face 0"), "{e}");
    }

    #[test]
    fn a_corner_value_off_by_twice_the_bar_fails() {
        let scene = plate_scene();
        let dm = DiscontinuityMesh::build(&scene, DmOptions::default());
        let reference = ExactReference::new(&scene);
        let mut receivers = dm.receivers().cloned().collect::<Vec<_>>();
        let floor = floor_of(&receivers);
        let r = &mut receivers[floor];
        // A corner of a triangle in a penumbra cell.
        let t = (0..r.triangles().len())
            .find(|&t| class_of(r, r.triangle_cells()[t]) == CellClass::Penumbra)
            .unwrap();
        let e_max = check(&receivers, &reference).unwrap().e_max;
        let r = &mut receivers[floor];
        let v = r.mesh.triangles[t][0];
        for (tri, values) in r.mesh.triangles.iter().zip(r.mesh.corner_values.iter_mut()) {
            for k in 0..3 {
                if tri[k] == v {
                    values[k] += 2.0 * GUARD_REL * e_max;
                }
            }
        }
        let e = check(&receivers, &reference).unwrap_err();
        assert_eq!(e.claim, GuardClaim::WrongValue, "{e}");
        assert!((e.mesh - e.exact).abs() > GUARD_REL * e.e_max);
    }
}
