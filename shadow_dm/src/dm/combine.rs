//! Several lights' meshes of one receiver as one: the first light's cells cut by every
//! other light's ([`overlay`](crate::mesh::overlay)), each corner valued with the sum of the
//! lights' values there, and refined against that sum.

use glam::DVec2;
use rayon::prelude::*;

use super::LightMesh;
use super::receiver_result::ReceiverResult;
use crate::cells::dcel::CellId;
use crate::illum::refine::{Probe, RefineOptions, refine_with};
use crate::mesh::overlay::{Memo, Regions, Stamp, overlay};
use crate::model::FaceId;
use crate::reference::exact::ExactReference;
use crate::scene::Scene;

/// An overlaid receiver and the memo of its overlay (none where one light reaches it).
pub(super) type Combined = (ReceiverResult, Option<Memo>);

/// Face `f`'s receiver under every light that reaches it (one at least): the first one's as
/// it is where it is the only one, else the first one's cells with every one's cells
/// overlaid, each corner's value the sum of every light's value there (each from its own
/// cell); with the overlay's memo (`memo`: the last one's, whose unchanged regions it reuses).
pub(super) fn combine_face(
    lights: &[LightMesh],
    refs: &[ExactReference],
    f: FaceId,
    memo: Option<&Memo>,
) -> Combined {
    let lit: Vec<(usize, &ReceiverResult)> = lights
        .iter()
        .enumerate()
        .filter_map(|(i, m)| m.receiver(f).map(|r| (i, r)))
        .collect();
    let (&(_, base), others) = lit.split_first().expect("a light reaches the face");
    if others.is_empty() {
        return (base.clone(), None);
    }
    let scene = refs[0].scene();
    let regions: Vec<Regions> = lit.iter().map(|(_, r)| stamped_regions(r, scene)).collect();
    let values: Vec<LightValues> = lit
        .iter()
        .map(|&(i, r)| LightValues::new(r, &refs[i]))
        .collect();
    // A contact's limit is taken towards the region's centre: a value depends on the point
    // and its region alone.
    let centres: Vec<Vec<DVec2>> = regions
        .iter()
        .map(|r| {
            r.polygons
                .iter()
                .map(|p| p.iter().copied().sum::<DVec2>() / p.len() as f64)
                .collect()
        })
        .collect();
    let value = |k: usize, region: u32, p: DVec2| {
        let i = region as usize;
        values[k].value(regions[k].cells[i], p, centres[k][i])
    };
    let layers: Vec<&Regions> = regions[1..].iter().collect();
    let d = &base.dm.dcel;
    let (mesh, memo) = overlay(
        d.positions(),
        d.cell_count(),
        (&regions[0], &layers),
        &value,
        memo,
    );
    let mut occluders: Vec<FaceId> = lit
        .iter()
        .flat_map(|(_, r)| r.occluders.iter().copied())
        .collect();
    occluders.sort();
    occluders.dedup();
    let r = ReceiverResult {
        dm: base.dm.clone(),
        mesh,
        occluders,
        refined_to: f64::INFINITY,
    };
    (r, Some(memo))
}

/// A light's cells on a receiver as overlay regions, each stamped with what its values depend
/// on: its polygon, whether it is dark, its occluders and where they are, and its triangles
/// and their corner values.
fn stamped_regions(r: &ReceiverResult, scene: &Scene) -> Regions {
    let mut regions = Regions::of_dcel(&r.dm.dcel);
    for (i, &c) in regions.cells.iter().enumerate() {
        let mut h = Stamp(regions.stamps[i]);
        let cell = &r.dm.cells[c.0 as usize];
        h.eat(cell.is_dark() as u64);
        for o in &cell.occluders {
            h.eat(o.face.0 as u64);
            // Three corners fix where a rigid face is.
            for v in scene.face(o.face).vertices.iter().take(3) {
                h.eat(v.x.to_bits());
                h.eat(v.y.to_bits());
                h.eat(v.z.to_bits());
            }
        }
        for &t in &r.mesh.cell_triangles[c.0 as usize] {
            let (tri, vals) = (
                r.mesh.triangles[t as usize],
                r.mesh.corner_values[t as usize],
            );
            for k in 0..3 {
                let p = r.mesh.positions[tri[k] as usize];
                h.eat(p.x.to_bits());
                h.eat(p.y.to_bits());
                h.eat(vals[k].to_bits());
            }
        }
        regions.stamps[i] = h.0;
    }
    regions
}

/// One light's values on a receiver, for the overlay and its refinement: at a vertex of the
/// light's own mesh, the value its mesh shows there for the cell asked (so that what the
/// overlay shows depends only on the lights' meshes, bit for bit, whatever path built them);
/// elsewhere the exact value from the cell's occluder list, taken a hair inside the piece
/// where a face of the list touches the receiver at the point (a contact's one-sided limit).
struct LightValues<'a> {
    r: &'a ReceiverResult,
    reference: &'a ExactReference<'a>,
    /// The light's mesh vertices by position.
    ids: rustc_hash::FxHashMap<[u64; 2], u32>,
    scratch: std::cell::RefCell<crate::reference::exact::ReferenceScratch>,
    list: std::cell::RefCell<Vec<FaceId>>,
    /// Per cell of the light's mesh, the narrowest penumbra its faces cast.
    penumbra_width: Vec<f64>,
}

impl<'a> LightValues<'a> {
    fn new(r: &'a ReceiverResult, reference: &'a ExactReference<'a>) -> LightValues<'a> {
        let ids = r
            .mesh
            .positions
            .iter()
            .enumerate()
            .map(|(i, p)| ([p.x.to_bits(), p.y.to_bits()], i as u32))
            .collect();
        LightValues {
            r,
            reference,
            ids,
            scratch: Default::default(),
            list: Default::default(),
            penumbra_width: crate::illum::refine::penumbra_widths(&r.dm, &reference.view(), None),
        }
    }

    /// The value at `p` seen from `cell`, `inside` a point of the piece asked for.
    fn value(&self, cell: CellId, p: DVec2, inside: DVec2) -> f64 {
        let (dm, mesh) = (&self.r.dm, &self.r.mesh);
        let c = &dm.cells[cell.0 as usize];
        if c.is_dark() {
            return 0.0;
        }
        if let Some(&v) = self.ids.get(&[p.x.to_bits(), p.y.to_bits()]) {
            for &t in &mesh.cell_triangles[cell.0 as usize] {
                if let Some(k) = mesh.triangles[t as usize].iter().position(|&w| w == v) {
                    return mesh.corner_values[t as usize][k];
                }
            }
        }
        let scene = self.reference.scene();
        let x = dm.frame.to_3d(p);
        let eps = dm.eps() * crate::geom::tolerances::CONTACT_EPS;
        let touching = c
            .occluders
            .iter()
            .any(|o| scene.face(o.face).is_near(x, eps));
        let at = if touching {
            p + (inside - p) * crate::geom::tolerances::INSIDE_STEP
        } else {
            p
        };
        let mut list = self.list.borrow_mut();
        list.clear();
        list.extend(c.occluders.iter().map(|o| o.face));
        let sp = crate::reference::exact::SamplePoint {
            face: Some(dm.face),
            position: dm.frame.to_3d(at),
            normal: dm.frame.plane.normal,
        };
        let scratch = &mut self.scratch.borrow_mut();
        self.reference
            .irradiance_with_occluders_scratch(&sp, list.iter().copied(), scratch)
    }
}

/// The sum over the lights that reach a face of each one's value, each from its own cell at
/// the point probed: what the refinement of an overlaid receiver follows.
struct SumProbe<'a> {
    lights: Vec<LightValues<'a>>,
}

impl Probe for SumProbe<'_> {
    fn value(&self, _cell: CellId, p: DVec2, inside: DVec2) -> (f64, bool) {
        let e = self
            .lights
            .iter()
            .map(|l| l.value(l.r.dm.locate(inside), p, inside))
            .sum();
        (e, true)
    }

    fn is_dark(&self, _cell: CellId, inside: DVec2) -> bool {
        self.lights.iter().all(|l| {
            let dm = &l.r.dm;
            dm.cells[dm.locate(inside).0 as usize].is_dark()
        })
    }

    fn min_len(&self, _cell: CellId, inside: DVec2, receiver_min: f64) -> f64 {
        let w = self
            .lights
            .iter()
            .map(|l| l.penumbra_width[l.r.dm.locate(inside).0 as usize])
            .fold(f64::INFINITY, f64::min);
        crate::illum::refine::min_len_for(w, receiver_min)
    }
}

/// Refines each of `overlaid` (receivers under several lights) refined more coarsely than the
/// tolerance asks, relative to the brightest discontinuity-mesh vertex of them all as they
/// are now. Returns the tolerance and the values computed.
pub(super) fn refine_overlaid(
    overlaid: &mut [&mut ReceiverResult],
    lights: &[LightMesh],
    scene: &Scene,
    ropts: &RefineOptions,
    parallel: bool,
) -> (f64, usize) {
    let (tol, coarse) = super::refinement::tolerances(overlaid.iter().map(|r| &**r), ropts);
    let refs = &references(scene, lights);
    let one = |r: &mut &mut ReceiverResult| -> usize {
        if r.refined_to <= coarse {
            return 0;
        }
        let f = r.face();
        let lights_here = lights
            .iter()
            .zip(refs)
            .filter_map(|(m, reference)| Some(LightValues::new(m.receiver(f)?, reference)))
            .collect();
        let probe = SumProbe {
            lights: lights_here,
        };
        let span = lights
            .iter()
            .zip(refs)
            .filter_map(|(m, reference)| {
                let own = m.receiver(f)?;
                crate::illum::refine::occluder_span(&own.dm, reference.scene())
            })
            .reduce(f64::max);
        let st = refine_with(&r.dm.frame.poly, span, &mut r.mesh, &probe, tol, ropts);
        r.refined_to = tol;
        st.probes
    };
    let probes = if parallel {
        overlaid.par_iter_mut().map(one).sum()
    } else {
        overlaid.iter_mut().map(one).sum()
    };
    (tol, probes)
}

/// Each light's reference (for clipping it by given occluders), on its view, evaluating as
/// that light's mesh does.
pub(super) fn references<'a>(scene: &'a Scene, lights: &[LightMesh]) -> Vec<ExactReference<'a>> {
    (0..scene.lights().len())
        .map(|k| {
            let e = lights
                .get(k)
                .map_or_else(Default::default, |m| m.opts.evaluation);
            ExactReference::of_light(scene.light_view(k)).with_evaluation(e)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use glam::DVec3;

    use super::*;
    use crate::dm::{DiscontinuityMesh, DmOptions};
    use crate::model::desc::{LightDesc, ObjectDesc, SceneDesc};

    /// A floor, a tilted box over it, and `n` lights around above it, each tilted.
    pub(crate) fn lit_by(n: usize) -> Scene {
        let floor = ObjectDesc::square_floor(3.0);
        let cube = ObjectDesc::cuboid(
            "cube",
            DVec3::new(-0.5, 0.3, -0.4),
            DVec3::new(0.4, 0.9, 0.6),
        );
        let lights = (0..n)
            .map(|i| {
                let a = i as f64 * 2.1;
                let c = DVec3::new(1.3 * a.cos(), 2.0 + 0.2 * i as f64, 1.3 * a.sin());
                let u = DVec3::new(0.4, 0.05 * i as f64, 0.1);
                let v = DVec3::new(-0.1, 0.03, 0.3 + 0.05 * i as f64);
                LightDesc::rectangle(c, u, v, 1.0 + i as f64)
            })
            .collect();
        Scene::try_new(&SceneDesc {
            objects: vec![floor, cube],
            lights,
        })
        .unwrap()
    }

    fn area(r: &ReceiverResult) -> f64 {
        r.triangles()
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|v| r.positions()[v as usize]);
                0.5 * (b - a).perp_dot(c - a)
            })
            .sum()
    }

    #[test]
    fn every_receiver_of_several_lights_covers_its_face() {
        let s = lit_by(3);
        let dm = DiscontinuityMesh::build(&s, DmOptions::default());
        for r in dm.receivers() {
            let want = s.face(r.face()).area;
            let got = area(r);
            let neg = r
                .triangles()
                .iter()
                .filter(|t| {
                    let [a, b, c] = t.map(|v| r.positions()[v as usize]);
                    (b - a).perp_dot(c - a) <= 0.0
                })
                .count();
            assert!(
                (got - want).abs() < 1e-9 * want,
                "face {:?}: {got} vs {want}",
                r.face()
            );
            assert_eq!(
                neg,
                0,
                "face {:?}: {neg} triangles not counter-clockwise",
                r.face()
            );
        }
    }
}
