//! A replay's frame-time timeline (plotters, PNG and SVG): each frame's time, the budget line,
//! the frames with work pending off the frame, and the frames that swapped it in.

use std::path::{Path, PathBuf};

use anyhow::Result;
use plotters::prelude::*;

/// One frame of a timeline.
pub struct TimelineFrame {
    /// The shadow system's time, ms.
    pub ms: f64,
    /// Work was pending off the frame after it.
    pub pending: bool,
    /// Work was swapped in at it.
    pub completed: bool,
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    frames: &[TimelineFrame],
    budget_ms: f64,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow::anyhow!("{e}");
    root.fill(&WHITE).map_err(err)?;
    // Frames that did nothing take 0.01 ms or less: the axis starts there.
    let floor = 0.01;
    let top = frames
        .iter()
        .map(|f| f.ms)
        .fold(budget_ms, f64::max)
        .max(floor * 10.0)
        * 1.5;
    let n = frames.len().max(1) as f64;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..n, (floor..top).log_scale())
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("frame")
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_desc("shadow system, ms (log)")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    let pending = RGBColor(170, 200, 240);
    chart
        .draw_series(
            frames
                .iter()
                .enumerate()
                .filter(|(_, f)| f.pending)
                .map(|(i, _)| {
                    Rectangle::new([(i as f64, floor), (i as f64 + 1.0, top)], pending.filled())
                }),
        )
        .map_err(err)?
        .label("work pending off the frame")
        .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], pending.filled()));
    let red = RGBColor(200, 40, 40);
    chart
        .draw_series(LineSeries::new(
            [(0.0, budget_ms), (n, budget_ms)],
            red.stroke_width(2),
        ))
        .map_err(err)?
        .label(format!("budget {budget_ms} ms"))
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 14, y)], red.stroke_width(2)));
    chart
        .draw_series(LineSeries::new(
            frames
                .iter()
                .enumerate()
                .map(|(i, f)| (i as f64 + 0.5, f.ms.max(floor))),
            BLACK.stroke_width(1),
        ))
        .map_err(err)?
        .label("frame time")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 14, y)], BLACK));
    let green = RGBColor(40, 150, 60);
    chart
        .draw_series(
            frames
                .iter()
                .enumerate()
                .filter(|(_, f)| f.completed)
                .map(|(i, f)| Circle::new((i as f64 + 0.5, f.ms.max(floor)), 5, green.filled())),
        )
        .map_err(err)?
        .label("swapped in")
        .legend(move |(x, y)| Circle::new((x + 7, y), 5, green.filled()));
    chart
        .configure_series_labels()
        // Lower left: below the drag frames, before any completion.
        .position(SeriesLabelPosition::LowerLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    root.present().map_err(err)?;
    Ok(())
}

/// The timeline's frames of a replay's records.
pub fn timeline_frames(records: &[engine::replay::FrameRecord]) -> Vec<TimelineFrame> {
    records
        .iter()
        .map(|r| TimelineFrame {
            ms: r.ms,
            pending: r.pending.is_some(),
            completed: !r.completed.is_empty(),
        })
        .collect()
}

/// Writes the timeline as `STEM.png` and `STEM.svg` in `dir`.
pub fn write_timeline(
    dir: &Path,
    stem: &str,
    title: &str,
    frames: &[TimelineFrame],
    budget_ms: f64,
) -> Result<(PathBuf, PathBuf)> {
    super::chart::write_with(
        dir,
        stem,
        |root| draw(root, title, frames, budget_ms),
        |root| draw(root, title, frames, budget_ms),
    )
}
