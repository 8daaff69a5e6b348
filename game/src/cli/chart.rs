//! `game chart`: speed against accuracy, one series per method, per scene (log-log, PNG and
//! SVG), every method scored by the one accuracy function (DESIGN section 4) over the same
//! points and timed in the same run on the same machine. Methods: the discontinuity mesh in
//! full (a refinement-tolerance sweep, and unrefined), the extremal-only mesh, a uniform grid
//! per face with exact per-vertex irradiance (a resolution sweep), and Monte Carlo shadow rays
//! per vertex of a fixed grid (a ray-count sweep), and shadow maps from the light's centre
//! (wgpu) with PCF and PCSS (a resolution sweep).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use crate::common;
use crate::measure::measure;
use crate::report::chart::SERIES;
use crate::report::{ChartSpec, Series, register_font, write_chart};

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
    /// Output folder: speed_accuracy_SCENE.{png,svg}, speed_accuracy.json and the dynamic
    /// charts drag_NAME.{png,svg} (default out/charts, or docs/charts with --docs).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Regenerate the charts the README shows (docs/charts; tracked files).
    #[arg(long, conflicts_with = "out")]
    pub docs: bool,
    /// Fewer settings per method (for tests).
    #[arg(long)]
    pub quick: bool,
    /// The drags of the dynamic charts (per-frame time against error).
    #[command(flatten)]
    pub drag: crate::args::DragProbeArgs,
}

impl ChartArgs {
    /// Where the charts go.
    pub fn out_dir(&self) -> PathBuf {
        match (&self.out, self.docs) {
            (Some(o), _) => o.clone(),
            (None, true) => PathBuf::from("docs/charts"),
            (None, false) => PathBuf::from("out/charts"),
        }
    }
}

/// Runs `game chart`.
pub fn run(a: &ChartArgs) -> Result<()> {
    common::check_points(a.points)?;
    let out = a.out_dir();
    std::fs::create_dir_all(&out).with_context(|| format!("{}: cannot create", out.display()))?;
    common::check_writable(&out.join("speed_accuracy.json"))?;
    register_font();
    for p in a.drag.replays() {
        engine::replay::Replay::load(p)?;
    }
    let gpu = common::shadow_map_gpu();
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
                100.0 * x.score.rms_rel,
                100.0 * x.score.max_rel,
                x.score.leaks,
                x.score.losses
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
                    .map(|x| (x.ms, x.score.rms_rel))
                    .collect(),
            })
            .collect();
        let title = format!("{name}: speed against accuracy");
        let spec = ChartSpec {
            title: &title,
            x_desc: "time for the whole scene (ms, 2 threads)",
            lines: true,
        };
        let (png, svg) = write_chart(&out, &format!("speed_accuracy_{stem}"), &spec, &series)?;
        println!("  chart: {} and {}", png.display(), svg.display());
        all.extend(s);
    }
    // The dynamic charts: every method, frame by frame, during drags.
    let opts = a.drag.options(a.quick, out.clone());
    for p in a.drag.replays() {
        eprintln!("{}: every method, frame by frame...", p.display());
        let (png, timeline) = crate::measure::drag(p, &opts, gpu.as_ref(), &mut Vec::new())?;
        println!("dynamic chart: {png}");
        println!("frame-time timeline: {timeline}");
    }
    let json = out.join("speed_accuracy.json");
    let text = serde_json::to_string_pretty(&all).expect("serializes") + "\n";
    engine::scene_io::write_atomically(&json, text.as_bytes())
        .with_context(|| format!("{}: cannot write", json.display()))?;
    println!("numbers: {}", json.display());
    Ok(())
}
