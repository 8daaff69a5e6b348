//! `game stability`: every method where methods fail. For each case of DESIGN section 6
//! (`engine::scenes::cases`) each method's rms_rel, leaks and losses against `E*`; and during
//! slow drags (replays), at fixed probe points on the static faces, each method's per-frame
//! error and time (the dynamic chart) and its flicker: the mean over frames and probes of
//! `|(E_f - E_{f-1}) - (E*_f - E*_{f-1})| / E_max`, how far the method's frame-to-frame change
//! is from the exact change. The tables go to `docs/stability.md` and into
//! `docs/methods_fail.md` between its `<!-- stability -->` and `<!-- /stability -->` markers.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{Context, Result};
use engine::render::ShadowMap;
use engine::replay::Replay;
use engine::scenes::cases::{CASES, case};
use serde::Serialize;
use shadow_dm::{ExactReference, Scene, sample_receivers, score};

use crate::args::DragProbeArgs;
use crate::common;
use crate::measure::drags::{label, methods};
use crate::measure::{DragRow, Method, drag};
use crate::report::readme::readme_block;
use crate::report::{pct, register_font, update_readme};

/// Arguments of `game stability`.
#[derive(clap::Args, Clone, Debug)]
pub struct StabilityArgs {
    /// Points each method is scored at, per case.
    #[arg(long, default_value_t = 4000)]
    pub points: usize,
    /// The drags of the temporal part.
    #[command(flatten)]
    pub drag: DragProbeArgs,
    /// Output folder: stability.md, stability.json, charts/drag_NAME.{png,svg} (default out,
    /// or docs with --docs).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// A Markdown file whose block between `<!-- stability -->` and `<!-- /stability -->`
    /// gets the tables (default none, or docs/methods_fail.md with --docs).
    #[arg(long)]
    pub readme: Option<PathBuf>,
    /// Regenerate what the docs show: docs/stability.*, docs/charts/drag_*, and the tables
    /// of docs/methods_fail.md (tracked files).
    #[arg(long, conflicts_with_all = ["out", "readme"])]
    pub docs: bool,
    /// Fewer methods and frames (for tests).
    #[arg(long)]
    pub quick: bool,
}

#[derive(Serialize)]
struct CaseRow {
    case: String,
    what: String,
    method: String,
    #[serde(flatten)]
    score: shadow_dm::AccuracyReport,
}

#[derive(Serialize)]
struct Report {
    cases: Vec<CaseRow>,
    drags: Vec<DragRow>,
}

/// Runs `game stability`.
pub fn run(a: &StabilityArgs) -> Result<()> {
    common::check_points(a.points)?;
    let out = match (&a.out, a.docs) {
        (Some(o), _) => o.clone(),
        (None, true) => PathBuf::from("docs"),
        (None, false) => PathBuf::from("out"),
    };
    let readme = match (&a.readme, a.docs) {
        (Some(r), _) if r.as_os_str() != "-" => Some(r.clone()),
        (None, true) => Some(PathBuf::from("docs/methods_fail.md")),
        _ => None,
    };
    // What could fail at the end is checked before the long part (and before writing).
    if let Some(r) = &readme {
        readme_block(r)?;
    }
    std::fs::create_dir_all(&out).with_context(|| format!("{}: cannot create", out.display()))?;
    let md_path = out.join("stability.md");
    common::check_writable(&md_path)?;
    for p in a.drag.replays() {
        Replay::load(p)?;
    }
    register_font();
    let gpu = common::shadow_map_gpu();
    if let Some(g) = &gpu {
        let warm = Scene::try_new(&case("contact").expect("a case"))?;
        let _ = ShadowMap::render(g, &warm, 64);
    }
    let list = methods(a.quick, 0);
    let present: Vec<&Method> = list
        .iter()
        .filter(|m| gpu.is_some() || !matches!(m, Method::ShadowMap { .. }))
        .collect();
    // Where methods fail: the cases.
    let mut rows = Vec::new();
    let mut md = String::new();
    writeln!(
        md,
        "Each cell: rms_rel, then leaks / losses, over {} area-uniform points per case \
         (DESIGN section 4).\n",
        a.points
    )?;
    write!(md, "| case |")?;
    for m in &present {
        write!(md, " {} |", label(m))?;
    }
    writeln!(md)?;
    writeln!(md, "|---|{}", "---|".repeat(present.len()))?;
    let pb = common::progress(CASES.len() as u64, "cases");
    for (name, what) in CASES {
        let scene = Scene::try_new(&case(name).expect("listed"))?;
        let pts = sample_receivers(&scene, a.points, 1);
        let reference = ExactReference::new(&scene);
        let exact = reference.irradiance_many(&pts);
        write!(md, "| `{name}`: {what} |")?;
        for m in &present {
            let Some((_, values)) = m.run(&scene, &reference, &pts, gpu.as_ref())? else {
                continue;
            };
            let s = score(&exact, &values);
            write!(md, " {} · {}/{} |", pct(s.rms_rel), s.leaks, s.losses)?;
            rows.push(CaseRow {
                case: name.to_string(),
                what: what.to_string(),
                method: label(m),
                score: s,
            });
        }
        writeln!(md)?;
        pb.inc(1);
    }
    pb.finish_and_clear();
    // Temporal stability during slow drags.
    let mut drags = Vec::new();
    let mut charts = Vec::new();
    let opts = a.drag.options(a.quick, out.join("charts"));
    for p in a.drag.replays() {
        charts.push(drag(p, &opts, gpu.as_ref(), &mut drags)?.0);
    }
    if let Some(first) = drags.first() {
        writeln!(
            md,
            "\nDuring drags, at {} probe points on the static faces, frame by frame \
             from the last frame before the first move (a jump at the grab counts; flicker: the mean over frames and probes of \
             |(E_f - E_f-1) - (E*_f - E*_f-1)| / E_max; time: the frame's shading, median; \
             the engine's frame is the shadow system's, vertex buffers included):\n",
            first.probes
        )?;
        writeln!(
            md,
            "| replay (frames) | method | time (ms) | rms_rel mean | rms_rel max | flicker |"
        )?;
        writeln!(md, "|---|---|---|---|---|---|")?;
        for d in &drags {
            writeln!(
                md,
                "| `{}` ({}) | {} | {:.2} | {} | {} | {:.4}% |",
                d.replay,
                d.frames,
                d.method,
                d.median_ms,
                pct(d.mean_rms_rel),
                pct(d.max_rms_rel),
                100.0 * d.flicker
            )?;
        }
    }
    engine::scene_io::write_atomically(&md_path, md.as_bytes())
        .with_context(|| format!("{}: cannot write", md_path.display()))?;
    let json = out.join("stability.json");
    let report = Report { cases: rows, drags };
    let text = serde_json::to_string_pretty(&report)? + "\n";
    engine::scene_io::write_atomically(&json, text.as_bytes())
        .with_context(|| format!("{}: cannot write", json.display()))?;
    print!("{md}");
    println!(
        "\ntables: {}; numbers: {}",
        md_path.display(),
        json.display()
    );
    for c in &charts {
        println!("dynamic chart: {c}");
    }
    if let Some(r) = &readme {
        update_readme(r, &md)?;
    }
    Ok(())
}
