//! Log-log charts (plotters), as PNG and SVG: the speed-against-accuracy charts and the
//! dynamic charts of per-frame time against error.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use plotters::prelude::*;

/// egui's default proportional font, for the charts' text (no font file to ship).
pub fn register_font() {
    let defs = egui::FontDefinitions::default();
    let family = &defs.families[&egui::FontFamily::Proportional];
    if let Some(data) = family.first().and_then(|n| defs.font_data.get(n)) {
        let bytes: &'static [u8] = Box::leak((*data.font).as_ref().to_vec().into_boxed_slice());
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
    }
}

/// Height of a row of the legend, in pixels.
const LEGEND_ROW: i32 = 22;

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
    let shown: Vec<&Series> = series.iter().filter(|s| !s.points.is_empty()).collect();
    let strip_h = LEGEND_ROW * shown.len().div_ceil(2) as i32 + 8;
    let (_, h) = root.dim_in_pixel();
    let (plot, strip) = root.split_vertically(h as i32 - strip_h);
    let mut chart = ChartBuilder::on(&plot)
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
        chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, radius, color.filled())))
            .map_err(err)?;
        if spec.lines {
            chart
                .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))
                .map_err(err)?;
        }
    }
    // The legend in a strip of its own under the chart, two entries a row: inside the
    // plot it hid points in every corner of some charts.
    for (i, s) in shown.iter().enumerate() {
        let (x, y) = (70 + 420 * (i % 2) as i32, 12 + LEGEND_ROW * (i / 2) as i32);
        strip
            .draw(&PathElement::new(
                vec![(x, y), (x + 18, y)],
                s.color.stroke_width(3),
            ))
            .map_err(err)?;
        strip
            .draw(&Text::new(
                s.label.as_str(),
                (x + 26, y - 8),
                ("sans-serif", 15),
            ))
            .map_err(err)?;
    }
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
    write_with(
        dir,
        stem,
        |root| draw(root, spec, series),
        |root| draw(root, spec, series),
    )
}

/// A drawing area of 900 x 600 of each backend.
type Area<DB> = DrawingArea<DB, plotters::coord::Shift>;

/// Writes `STEM.svg` and `STEM.png` in `dir`, each drawn by its function (the same picture on
/// two backends).
pub fn write_with(
    dir: &Path,
    stem: &str,
    svg_draw: impl FnOnce(Area<SVGBackend>) -> Result<()>,
    png_draw: impl FnOnce(Area<BitMapBackend>) -> Result<()>,
) -> Result<(PathBuf, PathBuf)> {
    let svg = dir.join(format!("{stem}.svg"));
    let png = dir.join(format!("{stem}.png"));
    let (w, h) = (900u32, 600u32);
    let mut text = String::new();
    svg_draw(SVGBackend::with_string(&mut text, (w, h)).into_drawing_area())?;
    engine::scene_io::write_atomically(&svg, text.as_bytes())
        .with_context(|| format!("{}: cannot write", svg.display()))?;
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    png_draw(BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area())?;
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
