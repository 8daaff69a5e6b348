//! `game chart`: speed against accuracy, one series per method, per scene (log-log, PNG and
//! SVG), every method scored by the one accuracy function (DESIGN section 4) over the same
//! points and timed in the same run on the same machine. Methods: the discontinuity mesh in
//! full (a refinement-tolerance sweep, and unrefined), the extremal-only mesh, a uniform grid
//! per face with exact per-vertex irradiance (a resolution sweep), and Monte Carlo shadow rays
//! per vertex of a fixed grid (a ray-count sweep), and shadow maps from the light's centre
//! (wgpu) with PCF and PCSS (a resolution sweep).

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use glam::DVec2;
use plotters::prelude::*;
use rand::SeedableRng;
use rayon::prelude::*;
use serde::Serialize;
use shadow_dm::mesh::refine::RefineOptions;
use shadow_dm::reference::face_bvh::FaceBvh;
use shadow_dm::volumes::frame::ReceiverFrame;
use shadow_dm::{
    DiscontinuityMesh, DmOptions, ExactReference, FaceId, SamplePoint, Scene, irradiance_mc,
    sample_receivers, score,
};

use engine::render::{Gpu, ShadowFilter, ShadowMap};

use crate::common;

/// Arguments of `game chart`.
#[derive(clap::Args, Clone, Debug)]
pub struct ChartArgs {
    /// Scenes (built-in names or files).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "15cubes,officeA,officeB,officecubes"
    )]
    pub scenes: Vec<String>,
    /// Points each method is scored at.
    #[arg(long, default_value_t = 4000)]
    pub points: usize,
    /// Output folder: speed_accuracy_SCENE.{png,svg} and speed_accuracy.json.
    #[arg(long, default_value = "docs/charts")]
    pub out: PathBuf,
    /// Fewer settings per method (for tests).
    #[arg(long)]
    pub quick: bool,
}

/// One method at one setting on one scene.
#[derive(Clone, Debug, Serialize)]
pub struct Sample {
    /// Scene.
    pub scene: String,
    /// Method (the series).
    pub method: String,
    /// Its setting.
    pub setting: String,
    /// Time to compute the whole scene's shading, ms (all threads).
    pub ms: f64,
    /// Accuracy (DESIGN section 4).
    pub rms_rel: f64,
    /// Largest relative error.
    pub max_rel: f64,
    /// Leaks.
    pub leaks: usize,
    /// Losses.
    pub losses: usize,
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
        let (lo, hi) = shadow_dm::geom::poly2d::bounds(&frame.poly);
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

/// Grids on every receiving face with values from `value` (called in parallel); the time.
fn grids(
    scene: &Scene,
    n: usize,
    value: impl Fn(&SamplePoint, usize) -> f64 + Sync,
) -> (Vec<Option<FaceGrid>>, f64) {
    let t = Instant::now();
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
    let ms = t.elapsed().as_secs_f64() * 1e3;
    let mut out: Vec<Option<FaceGrid>> = (0..scene.faces().len()).map(|_| None).collect();
    for (f, g) in made {
        out[f.0 as usize] = Some(g);
    }
    (out, ms)
}

fn sample(
    scene: &str,
    method: &str,
    setting: String,
    ms: f64,
    exact: &[f64],
    got: &[f64],
) -> Sample {
    let a = score(exact, got);
    Sample {
        scene: scene.into(),
        method: method.into(),
        setting,
        ms,
        rms_rel: a.rms_rel,
        max_rel: a.max_rel,
        leaks: a.leaks,
        losses: a.losses,
    }
}

/// Every method at every setting on one scene.
pub fn measure(
    scene: &Scene,
    name: &str,
    points: usize,
    quick: bool,
    gpu: Option<&Gpu>,
) -> Vec<Sample> {
    let pts = sample_receivers(scene, points, 1);
    let reference = ExactReference::new(scene);
    let exact = reference.irradiance_many(&pts);
    let mut out = Vec::new();
    let dm_values = |dm: &DiscontinuityMesh| -> Vec<f64> {
        pts.par_iter()
            .map(|p| dm.irradiance_at(p.face.expect("a receiver"), p.position))
            .collect()
    };
    // The discontinuity mesh, refined to a tolerance sweep, and unrefined.
    let tolerances: &[f64] = if quick {
        &[0.01]
    } else {
        &[0.03, 0.01, 0.004, 0.0015]
    };
    for &tol in tolerances {
        let opts = DmOptions {
            parallel: true,
            refine: Some(RefineOptions {
                tolerance_rel: tol,
                ..Default::default()
            }),
        };
        let t = Instant::now();
        let dm = DiscontinuityMesh::build(scene, opts);
        let ms = t.elapsed().as_secs_f64() * 1e3;
        out.push(sample(
            name,
            "DM full",
            format!("tolerance {:.2}%", 100.0 * tol),
            ms,
            &exact,
            &dm_values(&dm),
        ));
    }
    let t = Instant::now();
    let dm = DiscontinuityMesh::build(
        scene,
        DmOptions {
            parallel: true,
            refine: None,
        },
    );
    let ms = t.elapsed().as_secs_f64() * 1e3;
    out.push(sample(
        name,
        "DM full",
        "unrefined".into(),
        ms,
        &exact,
        &dm_values(&dm),
    ));
    let t = Instant::now();
    let dm = DiscontinuityMesh::build_extremal_only(scene, true);
    let ms = t.elapsed().as_secs_f64() * 1e3;
    out.push(sample(
        name,
        "DM extremal-only",
        "unrefined".into(),
        ms,
        &exact,
        &dm_values(&dm),
    ));
    let grid_values = |g: &[Option<FaceGrid>]| -> Vec<f64> {
        pts.iter()
            .map(|p| {
                g[p.face.expect("a receiver").0 as usize]
                    .as_ref()
                    .expect("a grid on every receiver")
                    .at(p.position)
            })
            .collect()
    };
    // Uniform grids with exact values.
    let sizes: &[usize] = if quick { &[4, 16] } else { &[4, 8, 16, 32, 64] };
    for &n in sizes {
        let (g, ms) = grids(scene, n, |p, _| {
            reference.irradiance_on(p.face.expect("a receiver"), p.position)
        });
        out.push(sample(
            name,
            "grid, exact E*",
            format!("{n}x{n}"),
            ms,
            &exact,
            &grid_values(&g),
        ));
    }
    // Monte Carlo shadow rays per vertex of a 16 x 16 grid.
    let bvh = FaceBvh::new(scene);
    let strata: &[usize] = if quick { &[2] } else { &[2, 4, 8, 16] };
    for &s in strata {
        let (g, ms) = grids(scene, 16, |p, k| {
            let seed = (p.face.expect("a receiver").0 as u64) << 20 | k as u64;
            let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
            irradiance_mc(scene, &bvh, p.position, p.normal, p.face, s, &mut rng).mean
        });
        out.push(sample(
            name,
            "Monte Carlo per vertex (16x16)",
            format!("{} rays", s * s),
            ms,
            &exact,
            &grid_values(&g),
        ));
    }
    // Shadow maps from the light's centre (wgpu), PCF and PCSS, a resolution sweep.
    match gpu {
        Some(gpu) => {
            // Once untimed: the first draw on a device pays for shader compilation.
            let _ = ShadowMap::render(gpu, scene, 64);
            let sizes: &[u32] = if quick {
                &[512]
            } else {
                &[256, 512, 1024, 2048]
            };
            for &size in sizes {
                let map = match ShadowMap::render(gpu, scene, size) {
                    Ok(m) => m,
                    Err(e) => {
                        eprintln!("  shadow maps skipped: {e}");
                        break;
                    }
                };
                for (method, filter) in [
                    ("shadow map PCF 3x3", ShadowFilter::Pcf { radius: 1 }),
                    ("shadow map PCSS", ShadowFilter::Pcss),
                ] {
                    let t = Instant::now();
                    let got: Vec<f64> = pts
                        .par_iter()
                        .map(|p| {
                            reference.unoccluded(p.position, p.normal)
                                * map.visibility(p.position, p.normal, filter)
                        })
                        .collect();
                    let ms = map.render_ms + t.elapsed().as_secs_f64() * 1e3;
                    out.push(sample(name, method, format!("{size}^2"), ms, &exact, &got));
                }
            }
        }
        None => eprintln!("  shadow maps skipped: no graphics adapter"),
    }
    out
}

/// egui's default proportional font, for the charts' text (no font file to ship).
fn register_font() {
    let defs = egui::FontDefinitions::default();
    let family = &defs.families[&egui::FontFamily::Proportional];
    if let Some(data) = family.first().and_then(|n| defs.font_data.get(n)) {
        let bytes: &'static [u8] = Box::leak((*data.font).as_ref().to_vec().into_boxed_slice());
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
    }
}

const SERIES: [(&str, RGBColor); 6] = [
    ("DM full", RGBColor(200, 40, 40)),
    ("DM extremal-only", RGBColor(230, 140, 0)),
    ("grid, exact E*", RGBColor(30, 90, 200)),
    ("Monte Carlo per vertex (16x16)", RGBColor(40, 150, 60)),
    ("shadow map PCF 3x3", RGBColor(120, 120, 120)),
    ("shadow map PCSS", RGBColor(140, 60, 170)),
];

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    scene: &str,
    s: &[Sample],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| anyhow::anyhow!("{e}"))?;
    let xs = s.iter().map(|x| x.ms.max(1e-3));
    let ys = s.iter().map(|x| x.rms_rel.max(1e-6));
    let (x0, x1) = xs.fold((f64::MAX, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
    let (y0, y1) = ys.fold((f64::MAX, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("{scene}: speed against accuracy"),
            ("sans-serif", 24),
        )
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(
            (x0 / 1.6..x1 * 1.6).log_scale(),
            (y0 / 1.6..y1 * 1.6).log_scale(),
        )
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    chart
        .configure_mesh()
        .x_desc("time for the whole scene (ms, 2 threads)")
        .y_desc("rms_rel (of E_max)")
        .y_labels(6)
        .x_labels(6)
        .y_label_formatter(&|v| format!("{:.2}%", 100.0 * v))
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    for (method, color) in SERIES {
        let mut pts: Vec<(f64, f64)> = s
            .iter()
            .filter(|x| x.method == method)
            .map(|x| (x.ms.max(1e-3), x.rms_rel.max(1e-6)))
            .collect();
        if pts.is_empty() {
            continue;
        }
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart
            .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))
            .map_err(|e| anyhow::anyhow!("{e}"))?
            .label(method)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(3))
            });
        chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 4, color.filled())))
            .map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .draw()
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    root.present().map_err(|e| anyhow::anyhow!("{e}"))?;
    Ok(())
}

/// Writes the chart of one scene as PNG and SVG.
pub fn write_chart(dir: &Path, scene: &str, s: &[Sample]) -> Result<(PathBuf, PathBuf)> {
    let stem = Path::new(scene)
        .file_stem()
        .map_or(scene.to_string(), |x| x.to_string_lossy().into_owned());
    let svg = dir.join(format!("speed_accuracy_{stem}.svg"));
    let png = dir.join(format!("speed_accuracy_{stem}.png"));
    let (w, h) = (900u32, 600u32);
    draw(SVGBackend::new(&svg, (w, h)).into_drawing_area(), scene, s)?;
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    draw(
        BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area(),
        scene,
        s,
    )?;
    let img = engine::render::Image {
        width: w,
        height: h,
        rgba: rgb
            .chunks_exact(3)
            .flat_map(|p| [p[0], p[1], p[2], 255])
            .collect(),
    };
    img.save_png(&png)
        .with_context(|| format!("{}: cannot write", png.display()))?;
    Ok((png, svg))
}

pub fn run(a: &ChartArgs) -> Result<()> {
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("{}: cannot create", a.out.display()))?;
    common::check_writable(&a.out.join("speed_accuracy.json"))?;
    register_font();
    let gpu = match Gpu::headless() {
        Ok(g) => {
            eprintln!("shadow maps on {}", g.describe());
            Some(g)
        }
        Err(e) => {
            eprintln!("no shadow maps: {e}");
            None
        }
    };
    let mut all = Vec::new();
    for name in &a.scenes {
        let l = common::load(name)?;
        eprintln!(
            "{}: measuring every method over {} points...",
            l.label, a.points
        );
        let s = measure(&l.scene, name, a.points, a.quick, gpu.as_ref());
        println!("{name}:");
        for x in &s {
            println!(
                "  {:<32} {:<16} {:>9.2} ms  rms_rel {:>7.3}%  max_rel {:>7.2}%  leaks {:>4}  losses {:>4}",
                x.method,
                x.setting,
                x.ms,
                100.0 * x.rms_rel,
                100.0 * x.max_rel,
                x.leaks,
                x.losses
            );
        }
        let (png, svg) = write_chart(&a.out, name, &s)?;
        println!("  chart: {} and {}", png.display(), svg.display());
        all.extend(s);
    }
    let json = a.out.join("speed_accuracy.json");
    std::fs::write(
        &json,
        serde_json::to_string_pretty(&all).expect("serializes"),
    )
    .with_context(|| format!("{}: cannot write", json.display()))?;
    println!("numbers: {}", json.display());
    Ok(())
}
