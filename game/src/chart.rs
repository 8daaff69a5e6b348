//! `game chart`: speed against accuracy, one series per method, per scene (log-log, PNG and
//! SVG), every method scored by the one accuracy function (DESIGN section 4) over the same
//! points and timed in the same run on the same machine. Methods: the discontinuity mesh in
//! full (a refinement-tolerance sweep, and unrefined), the extremal-only mesh, a uniform grid
//! per face with exact per-vertex irradiance (a resolution sweep), and Monte Carlo shadow rays
//! per vertex of a fixed grid (a ray-count sweep), and shadow maps from the light's centre
//! (wgpu) with PCF and PCSS (a resolution sweep).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use engine::render::{Gpu, ShadowFilter, ShadowMap};
use plotters::prelude::*;
use serde::Serialize;
use shadow_dm::{ExactReference, Scene, sample_receivers, score};

use crate::common;
use crate::methods::Method;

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
    /// The drags of the dynamic charts (per-frame time against error).
    #[command(flatten)]
    pub drag: crate::stability::DragArgs,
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

/// Every method at every setting on one scene.
pub fn measure(
    scene: &Scene,
    name: &str,
    points: usize,
    quick: bool,
    gpu: Option<&Gpu>,
) -> Result<Vec<Sample>> {
    let pts = sample_receivers(scene, points, 1);
    let reference = ExactReference::new(scene);
    let exact = reference.irradiance_many(&pts);
    let mut methods = Vec::new();
    let tolerances: &[f64] = if quick {
        &[0.01]
    } else {
        &[0.03, 0.01, 0.004, 0.0015]
    };
    methods.extend(tolerances.iter().map(|&t| Method::DmFull(Some(t))));
    methods.push(Method::DmFull(None));
    methods.push(Method::DmExtremal);
    let sizes: &[usize] = if quick { &[4, 16] } else { &[4, 8, 16, 32, 64] };
    methods.extend(sizes.iter().map(|&n| Method::Grid(n)));
    let strata: &[usize] = if quick { &[2] } else { &[2, 4, 8, 16] };
    methods.extend(strata.iter().map(|&strata| Method::MonteCarlo {
        grid: 16,
        strata,
        seed: 0,
    }));
    if let Some(gpu) = gpu {
        // Once untimed: the first draw on a device pays for shader compilation.
        let _ = ShadowMap::render(gpu, scene, 64);
    }
    let maps: &[u32] = if quick {
        &[512]
    } else {
        &[256, 512, 1024, 2048]
    };
    for &size in maps {
        for filter in [ShadowFilter::Pcf { radius: 1 }, ShadowFilter::Pcss] {
            methods.push(Method::ShadowMap { size, filter });
        }
    }
    let mut out = Vec::new();
    for m in methods {
        let Some((ms, values)) = m.run(scene, &reference, &pts, gpu)? else {
            continue;
        };
        let a = score(&exact, &values);
        out.push(Sample {
            scene: name.into(),
            method: m.series().into(),
            setting: m.setting(),
            ms,
            rms_rel: a.rms_rel,
            max_rel: a.max_rel,
            leaks: a.leaks,
            losses: a.losses,
        });
    }
    if gpu.is_none() {
        eprintln!("  shadow maps skipped: no graphics adapter");
    }
    Ok(out)
}

/// egui's default proportional font, for the charts' text (no font file to ship).
pub fn register_font() {
    let defs = egui::FontDefinitions::default();
    let family = &defs.families[&egui::FontFamily::Proportional];
    if let Some(data) = family.first().and_then(|n| defs.font_data.get(n)) {
        let bytes: &'static [u8] = Box::leak((*data.font).as_ref().to_vec().into_boxed_slice());
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
    }
}

/// The series and their colours, on every chart.
pub const SERIES: [(&str, RGBColor); 6] = [
    ("DM full", RGBColor(200, 40, 40)),
    ("DM extremal-only", RGBColor(230, 140, 0)),
    ("grid, exact E*", RGBColor(30, 90, 200)),
    ("Monte Carlo per vertex", RGBColor(40, 150, 60)),
    ("shadow map PCF", RGBColor(120, 120, 120)),
    ("shadow map PCSS", RGBColor(140, 60, 170)),
];

/// One series of a log-log chart.
pub struct Series {
    /// Its legend.
    pub label: String,
    /// Its colour.
    pub color: RGBColor,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
}

/// A log-log chart: the axes' texts, and whether points are joined (in x order).
pub struct ChartSpec<'a> {
    /// Caption.
    pub title: &'a str,
    /// X axis.
    pub x_desc: &'a str,
    /// Joined by lines, else a scatter.
    pub lines: bool,
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    spec: &ChartSpec<'_>,
    series: &[Series],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow::anyhow!("{e}");
    root.fill(&WHITE).map_err(err)?;
    let all = || {
        series
            .iter()
            .flat_map(|s| s.points.iter())
            .map(|&(x, y)| (x.max(1e-3), y.max(1e-6)))
    };
    let (x0, x1) = all().fold((f64::MAX, 0.0f64), |(a, b), (v, _)| (a.min(v), b.max(v)));
    let (y0, y1) = all().fold((f64::MAX, 0.0f64), |(a, b), (_, v)| (a.min(v), b.max(v)));
    let mut chart = ChartBuilder::on(&root)
        .caption(spec.title, ("sans-serif", 24))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(
            (x0 / 1.6..x1 * 1.6).log_scale(),
            (y0 / 1.6..y1 * 1.6).log_scale(),
        )
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(spec.x_desc)
        .y_desc("rms_rel (of E_max)")
        .y_labels(6)
        .x_labels(6)
        .y_label_formatter(&|v| format!("{:.2}%", 100.0 * v))
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(err)?;
    for s in series {
        let color = s.color;
        let mut pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .map(|&(x, y)| (x.max(1e-3), y.max(1e-6)))
            .collect();
        if pts.is_empty() {
            continue;
        }
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let radius = if spec.lines { 4 } else { 3 };
        let dots = chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, radius, color.filled())))
            .map_err(err)?;
        let legend = move |(x, y): (i32, i32)| {
            PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(3))
        };
        if spec.lines {
            chart
                .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))
                .map_err(err)?
                .label(s.label.as_str())
                .legend(legend);
        } else {
            dots.label(s.label.as_str()).legend(legend);
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .draw()
        .map_err(err)?;
    root.present().map_err(err)?;
    Ok(())
}

/// Writes a chart as `STEM.png` and `STEM.svg` in `dir`.
pub fn write_chart(
    dir: &Path,
    stem: &str,
    spec: &ChartSpec<'_>,
    series: &[Series],
) -> Result<(PathBuf, PathBuf)> {
    let svg = dir.join(format!("{stem}.svg"));
    let png = dir.join(format!("{stem}.png"));
    let (w, h) = (900u32, 600u32);
    let mut text = String::new();
    draw(
        SVGBackend::with_string(&mut text, (w, h)).into_drawing_area(),
        spec,
        series,
    )?;
    engine::scene_io::write_atomically(&svg, text.as_bytes())
        .with_context(|| format!("{}: cannot write", svg.display()))?;
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    draw(
        BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area(),
        spec,
        series,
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

/// The colour of a method's series.
pub fn color_of(series: &str) -> RGBColor {
    SERIES
        .iter()
        .find(|(n, _)| *n == series)
        .map_or(BLACK, |(_, c)| *c)
}

pub fn run(a: &ChartArgs) -> Result<()> {
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("{}: cannot create", a.out.display()))?;
    common::check_writable(&a.out.join("speed_accuracy.json"))?;
    register_font();
    for p in a.drag.replays() {
        engine::replay::Replay::load(p)?;
    }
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
        let s = measure(&l.scene, name, a.points, a.quick, gpu.as_ref())?;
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
        let stem = Path::new(name)
            .file_stem()
            .map_or(name.to_string(), |x| x.to_string_lossy().into_owned());
        let series: Vec<Series> = SERIES
            .iter()
            .map(|&(method, color)| Series {
                label: method.to_string(),
                color,
                points: s
                    .iter()
                    .filter(|x| x.method == method)
                    .map(|x| (x.ms, x.rms_rel))
                    .collect(),
            })
            .collect();
        let title = format!("{name}: speed against accuracy");
        let spec = ChartSpec {
            title: &title,
            x_desc: "time for the whole scene (ms, 2 threads)",
            lines: true,
        };
        let (png, svg) = write_chart(&a.out, &format!("speed_accuracy_{stem}"), &spec, &series)?;
        println!("  chart: {} and {}", png.display(), svg.display());
        all.extend(s);
    }
    // The dynamic charts: every method, frame by frame, during drags.
    let opts = a.drag.options(a.quick, a.out.clone());
    for p in a.drag.replays() {
        eprintln!("{}: every method, frame by frame...", p.display());
        let png = crate::stability::drag(p, &opts, gpu.as_ref(), &mut Vec::new())?;
        println!("dynamic chart: {png}");
    }
    let json = a.out.join("speed_accuracy.json");
    let text = serde_json::to_string_pretty(&all).expect("serializes") + "\n";
    engine::scene_io::write_atomically(&json, text.as_bytes())
        .with_context(|| format!("{}: cannot write", json.display()))?;
    println!("numbers: {}", json.display());
    Ok(())
}
