//! What the measurements are written as: charts, README tables.

pub mod chart;
pub mod readme;
pub mod timeline;

pub use chart::{ChartSpec, Series, color_of, register_font, write_chart};
pub use readme::update_readme;
pub use timeline::{TimelineFrame, timeline_frames, write_timeline};

/// A fraction as a percentage, with more digits below 10 %.
pub fn pct(x: f64) -> String {
    if x >= 0.1 {
        format!("{:.1}%", 100.0 * x)
    } else {
        format!("{:.2}%", 100.0 * x)
    }
}
