//! The methods the charts and the stability table compare, each computing the irradiance of
//! a whole scene its own way and then answering at given points: the discontinuity mesh (full,
//! refined to a tolerance or not; extremal-only), a uniform grid per face with exact values (a
//! lightmap), Monte Carlo shadow rays per grid vertex, and shadow maps from the light's centre
//! with PCF or PCSS (wgpu; they need an adapter).

use std::time::Instant;

use anyhow::Result;
use engine::render::{Gpu, ShadowFilter, ShadowMap};
use glam::DVec2;
use rand::SeedableRng;
use rayon::prelude::*;
use shadow_dm::FaceBvh;
use shadow_dm::ReceiverFrame;
use shadow_dm::RefineOptions;
use shadow_dm::{
    DiscontinuityMesh, DmOptions, ExactReference, FaceId, SamplePoint, Scene, irradiance_mc,
};

/// A method at one setting.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// The discontinuity mesh, refined to this tolerance (of the brightest vertex) or not.
    DmFull(Option<f64>),
    /// Only the extremal boundaries of every shadow, unrefined.
    DmExtremal,
    /// An (n+1)^2 grid per receiving face with `E*` at its vertices, read bilinearly.
    Grid(usize),
    /// The grid at `grid` with `strata^2` stratified shadow rays per vertex; `seed` varies the
    /// noise (a frame number, say).
    MonteCarlo {
        /// Grid resolution.
        grid: usize,
        /// Strata per side of the light.
        strata: usize,
        /// Noise seed.
        seed: u64,
    },
    /// A `size`^2 shadow map from the light's centre, filtered so.
    ShadowMap {
        /// Texels per side.
        size: u32,
        /// Filter.
        filter: ShadowFilter,
    },
}

impl Method {
    /// The series it belongs to on a chart.
    pub fn series(&self) -> &'static str {
        match self {
            Method::DmFull(_) => "DM full",
            Method::DmExtremal => "DM extremal-only",
            Method::Grid(_) => "grid, exact E*",
            Method::MonteCarlo { .. } => "Monte Carlo per vertex",
            Method::ShadowMap {
                filter: ShadowFilter::Pcss,
                ..
            } => "shadow map PCSS",
            Method::ShadowMap { .. } => "shadow map PCF",
        }
    }

    /// Its setting, in words.
    pub fn setting(&self) -> String {
        match self {
            Method::DmFull(Some(t)) => format!("tolerance {:.2}%", 100.0 * t),
            Method::DmFull(None) | Method::DmExtremal => "unrefined".into(),
            Method::Grid(n) => format!("{n}x{n}"),
            Method::MonteCarlo { grid, strata, .. } => {
                format!("{grid}x{grid}, {} rays", strata * strata)
            }
            Method::ShadowMap {
                size,
                filter: ShadowFilter::Pcf { radius },
            } => format!("{size}^2, {0}x{0}", 2 * radius + 1),
            Method::ShadowMap { size, .. } => format!("{size}^2"),
        }
    }

    /// Computes the scene's irradiance this way and reads it at `points`: the time (ms, all
    /// threads, the lookups included) and the values. None for a shadow map without an adapter.
    pub fn run(
        &self,
        scene: &Scene,
        reference: &ExactReference<'_>,
        points: &[SamplePoint],
        gpu: Option<&Gpu>,
    ) -> Result<Option<(f64, Vec<f64>)>> {
        let t = Instant::now();
        let dm_values = |dm: &DiscontinuityMesh| -> Vec<f64> {
            points
                .par_iter()
                .map(|p| dm.irradiance_at(p.face.expect("a receiver"), p.position))
                .collect()
        };
        let grid_values = |g: &[Option<FaceGrid>]| -> Vec<f64> {
            points
                .iter()
                .map(|p| {
                    g[p.face.expect("a receiver").0 as usize]
                        .as_ref()
                        .expect("a grid on every receiver")
                        .at(p.position)
                })
                .collect()
        };
        let values = match *self {
            Method::DmFull(tolerance) => {
                let opts = DmOptions {
                    parallel: true,
                    refine: tolerance.map(|tolerance_rel| RefineOptions {
                        tolerance_rel,
                        ..Default::default()
                    }),
                    ..Default::default()
                };
                dm_values(&DiscontinuityMesh::build(scene, opts))
            }
            Method::DmExtremal => dm_values(&DiscontinuityMesh::build_extremal_only(scene, true)),
            Method::Grid(n) => grid_values(&grids(scene, n, |p, _| {
                reference.irradiance_on(p.face.expect("a receiver"), p.position)
            })),
            Method::MonteCarlo { grid, strata, seed } => {
                let bvh = FaceBvh::new(scene);
                grid_values(&grids(scene, grid, |p, k| {
                    let s = seed << 40 | (p.face.expect("a receiver").0 as u64) << 20 | k as u64;
                    let mut rng = rand_pcg::Pcg64::seed_from_u64(s);
                    irradiance_mc(scene, &bvh, p.position, p.normal, p.face, strata, &mut rng).mean
                }))
            }
            Method::ShadowMap { size, filter } => {
                let Some(gpu) = gpu else { return Ok(None) };
                // A map per light; each light's unoccluded irradiance times its visibility.
                let maps = (0..scene.lights().len())
                    .map(|k| ShadowMap::render_light(gpu, scene, k, size))
                    .collect::<Result<Vec<_>, _>>()?;
                // Timed: the maps' render and read-back, then the lookups.
                let t = Instant::now();
                let v: Vec<f64> = points
                    .par_iter()
                    .map(|p| {
                        let (x, n) = (p.position, p.normal);
                        maps.iter()
                            .enumerate()
                            .map(|(k, m)| {
                                reference.unoccluded_by(k, x, n) * m.visibility(x, n, filter)
                            })
                            .sum()
                    })
                    .collect();
                let render_ms: f64 = maps.iter().map(|m| m.render_ms).sum();
                return Ok(Some((render_ms + t.elapsed().as_secs_f64() * 1e3, v)));
            }
        };
        Ok(Some((t.elapsed().as_secs_f64() * 1e3, values)))
    }
}

/// A scalar field on one face's plane, sampled on an (n+1) x (n+1) grid over the face's
/// bounding box in its frame, read back bilinearly: a lightmap.
struct FaceGrid {
    frame: ReceiverFrame,
    lo: DVec2,
    step: DVec2,
    n: usize,
    values: Vec<f64>,
}

impl FaceGrid {
    fn points(
        scene: &Scene,
        f: FaceId,
        n: usize,
    ) -> (ReceiverFrame, DVec2, DVec2, Vec<SamplePoint>) {
        let face = scene.face(f);
        let frame = ReceiverFrame::new(face);
        let (lo, hi) = frame.bounds();
        let step = (hi - lo) / n as f64;
        let mut pts = Vec::with_capacity((n + 1) * (n + 1));
        for j in 0..=n {
            for i in 0..=n {
                let p = lo + step * DVec2::new(i as f64, j as f64);
                pts.push(SamplePoint {
                    face: Some(f),
                    position: frame.to_3d(p),
                    normal: face.plane.normal,
                });
            }
        }
        (frame, lo, step, pts)
    }

    fn at(&self, x: glam::DVec3) -> f64 {
        let p = self.frame.to_2d(x) - self.lo;
        let n = self.n;
        let g = |v: f64, s: f64| {
            if s > 0.0 {
                (v / s).clamp(0.0, n as f64)
            } else {
                0.0
            }
        };
        let (u, v) = (g(p.x, self.step.x), g(p.y, self.step.y));
        let (i, j) = ((u as usize).min(n - 1), (v as usize).min(n - 1));
        let (s, t) = (u - i as f64, v - j as f64);
        let w = n + 1;
        let at = |a: usize, b: usize| self.values[b * w + a];
        (1.0 - t) * ((1.0 - s) * at(i, j) + s * at(i + 1, j))
            + t * ((1.0 - s) * at(i, j + 1) + s * at(i + 1, j + 1))
    }
}

/// Grids on every receiving face with values from `value` (called in parallel).
fn grids(
    scene: &Scene,
    n: usize,
    value: impl Fn(&SamplePoint, usize) -> f64 + Sync,
) -> Vec<Option<FaceGrid>> {
    let receivers: Vec<FaceId> = scene.receivers().collect();
    let made: Vec<(FaceId, FaceGrid)> = receivers
        .par_iter()
        .map(|&f| {
            let (frame, lo, step, pts) = FaceGrid::points(scene, f, n);
            let values = pts.iter().enumerate().map(|(k, p)| value(p, k)).collect();
            (
                f,
                FaceGrid {
                    frame,
                    lo,
                    step,
                    n,
                    values,
                },
            )
        })
        .collect();
    let mut out: Vec<Option<FaceGrid>> = (0..scene.faces().len()).map(|_| None).collect();
    for (f, g) in made {
        out[f.0 as usize] = Some(g);
    }
    out
}
