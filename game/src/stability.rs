//! `game stability`: every method where methods fail. For each case of DESIGN section 6
//! (`engine::scenes::cases`) each method's rms_rel, leaks and losses against `E*`; and during
//! slow drags (replays), at fixed probe points on the static faces, each method's per-frame
//! error and time (the dynamic chart) and its flicker: the mean over frames and probes of
//! `|(E_f - E_{f-1}) - (E*_f - E*_{f-1})| / E_max`, how far the method's frame-to-frame change
//! is from the exact change. The tables go to `docs/stability.md` and into the README between
//! its `<!-- stability -->` and `<!-- /stability -->` markers.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use engine::render::{Gpu, ShadowFilter, ShadowMap};
use engine::replay::{Replay, ReplayRun};
use engine::scenes::cases::{CASES, case};
use plotters::style::RGBColor;
use serde::Serialize;
use shadow_dm::{ExactReference, SamplePoint, Scene, sample_receivers, score};

use crate::chart::{ChartSpec, Series, color_of, register_font, write_chart};
use crate::common;
use crate::methods::Method;

/// Arguments of `game stability`.
#[derive(clap::Args, Clone, Debug)]
pub struct StabilityArgs {
    /// Points each method is scored at, per case.
    #[arg(long, default_value_t = 4000)]
    pub points: usize,
    /// The drags of the temporal part.
    #[command(flatten)]
    pub drag: DragArgs,
    /// Output folder: stability.md, stability.json, charts/drag_NAME.{png,svg}.
    #[arg(long, default_value = "docs")]
    pub out: PathBuf,
    /// A README whose block between `<!-- stability -->` and `<!-- /stability -->` gets the
    /// tables ("-" for none).
    #[arg(long, default_value = "README.md")]
    pub readme: PathBuf,
    /// Fewer methods and frames (for tests).
    #[arg(long)]
    pub quick: bool,
}

/// Which drags are measured frame by frame, and how (`game chart` and `game stability`).
#[derive(clap::Args, Clone, Debug)]
pub struct DragArgs {
    /// Drag replays measured frame by frame, "-" for none.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "assets/replays/slow_drag_2000.ron,assets/replays/drag_officeA_bookcase.ron"
    )]
    pub drags: Vec<PathBuf>,
    /// Frames of each drag measured (from its start).
    #[arg(long, default_value_t = 90)]
    pub drag_frames: u32,
    /// Probe points (on static faces) for the drags.
    #[arg(long, default_value_t = 400)]
    pub probes: usize,
}

impl DragArgs {
    /// The replays named ("-" names none).
    pub fn replays(&self) -> impl Iterator<Item = &PathBuf> {
        self.drags.iter().filter(|p| p.as_os_str() != "-")
    }

    /// The options for [`drag`], charts into `charts`.
    pub fn options(&self, quick: bool, charts: PathBuf) -> DragOptions {
        DragOptions {
            frames: self.drag_frames,
            probes: self.probes,
            quick,
            charts,
        }
    }
}

fn methods(quick: bool, seed: u64) -> Vec<Method> {
    let mut m = vec![
        Method::DmFull(Some(0.004)),
        Method::DmExtremal,
        Method::Grid(16),
    ];
    if !quick {
        m.push(Method::Grid(64));
    }
    m.push(Method::MonteCarlo {
        grid: 16,
        strata: 8,
        seed,
    });
    let size = if quick { 512 } else { 1024 };
    m.push(Method::ShadowMap {
        size,
        filter: ShadowFilter::Pcf { radius: 1 },
    });
    m.push(Method::ShadowMap {
        size,
        filter: ShadowFilter::Pcss,
    });
    m
}

fn label(m: &Method) -> String {
    format!("{} ({})", m.series(), m.setting())
}

#[derive(Serialize)]
struct CaseRow {
    case: String,
    what: String,
    method: String,
    rms_rel: f64,
    max_rel: f64,
    leaks: usize,
    losses: usize,
    points: usize,
}

/// One method during one drag.
#[derive(Serialize)]
pub struct DragRow {
    replay: String,
    frames: usize,
    probes: usize,
    method: String,
    median_ms: f64,
    mean_rms_rel: f64,
    max_rms_rel: f64,
    flicker: f64,
}

#[derive(Serialize)]
struct Report {
    cases: Vec<CaseRow>,
    drags: Vec<DragRow>,
}

/// Per frame, per method: time and values at the probes.
struct Track {
    label: String,
    color: RGBColor,
    ms: Vec<f64>,
    values: Vec<Vec<f64>>,
}

fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    if s.is_empty() { 0.0 } else { s[s.len() / 2] }
}

/// Points on the faces of static objects (they do not move during a drag).
fn static_probes(scene: &Scene, n: usize) -> Vec<SamplePoint> {
    sample_receivers(scene, 4 * n, 5)
        .into_iter()
        .filter(|p| {
            p.face
                .is_some_and(|f| scene.object(scene.face(f).object).is_static)
        })
        .take(n)
        .collect()
}

/// How a drag is measured.
pub struct DragOptions {
    /// Frames measured, from the start.
    pub frames: u32,
    /// Probe points on static faces.
    pub probes: usize,
    /// Fewer methods.
    pub quick: bool,
    /// Where the dynamic chart goes.
    pub charts: PathBuf,
}

/// Runs the drag replay at `path` with every method alongside, frame by frame: its rows
/// (time, error, flicker per method) are added to `rows`; writes the dynamic chart
/// `drag_NAME.{png,svg}` and returns the PNG's path.
pub fn drag(
    path: &Path,
    a: &DragOptions,
    gpu: Option<&Gpu>,
    rows: &mut Vec<DragRow>,
) -> Result<String> {
    let replay = Replay::load(path)?;
    let l = common::load(&replay.scene_arg(path))?;
    let frames = a.frames.min(replay.frames) as usize;
    let probes = static_probes(&l.scene, a.probes);
    if probes.len() < 10 {
        bail!(
            "{}: the scene has too few static faces for probes",
            path.display()
        );
    }
    let mut run = ReplayRun::new(&replay, l.scene)?;
    let mut tracks: Vec<Track> = vec![Track {
        label: "DM as the engine shows it (extremal while dragged)".into(),
        color: RGBColor(20, 20, 20),
        ms: Vec::new(),
        values: Vec::new(),
    }];
    // One track per method, in the order of `methods` (a second setting of a series gets a
    // lighter shade).
    for m in methods(a.quick, 0) {
        let mut color = color_of(m.series());
        if tracks.iter().any(|t| t.color == color) {
            let l = |c: u8| ((c as u16 + 255) / 2) as u8;
            color = RGBColor(l(color.0), l(color.1), l(color.2));
        }
        tracks.push(Track {
            label: label(&m),
            color,
            ms: Vec::new(),
            values: Vec::new(),
        });
    }
    let mut exact: Vec<Vec<f64>> = Vec::new();
    // Frames before the first move (the grab) are left out of the scores: the first frame
    // measured is the first that moved, so its jump from the refined mesh to the drag's
    // extremal detail is not counted as flicker.
    let mut start = None;
    let pb = common::progress(frames as u64, "drag");
    for f in 0..frames {
        let rec = run.step();
        if rec.updates == 0 && start.is_none() {
            pb.inc(1);
            continue;
        }
        start.get_or_insert(f);
        let w = run.world();
        let reference = ExactReference::new(&w.scene);
        exact.push(reference.irradiance_many(&probes));
        tracks[0].ms.push(rec.ms);
        tracks[0].values.push(
            probes
                .iter()
                .map(|p| w.dm.irradiance_at(p.face.expect("a receiver"), p.position))
                .collect(),
        );
        // Monte Carlo draws new noise every frame, as a renderer without accumulation does.
        for (k, m) in methods(a.quick, f as u64).iter().enumerate() {
            let Some((ms, values)) = m.run(&w.scene, &reference, &probes, gpu)? else {
                continue;
            };
            tracks[k + 1].ms.push(ms);
            tracks[k + 1].values.push(values);
        }
        pb.inc(1);
    }
    pb.finish_and_clear();
    // Methods that could not run (shadow maps without an adapter) have no frames.
    tracks.retain(|t| !t.values.is_empty());
    let Some(start) = start else {
        bail!(
            "{}: nothing moves in its first {frames} frames",
            path.display()
        );
    };
    let frames = frames - start;
    let e_max = exact.iter().flatten().copied().fold(0.0, f64::max);
    let name = path
        .file_stem()
        .map_or("drag".into(), |s| s.to_string_lossy().into_owned());
    for t in &tracks {
        let rms: Vec<f64> = t
            .values
            .iter()
            .zip(&exact)
            .map(|(v, e)| score(e, v).rms_rel)
            .collect();
        let mut flicker = 0.0;
        let mut n = 0usize;
        for (m, e) in t.values.windows(2).zip(exact.windows(2)) {
            for p in 0..probes.len() {
                flicker += ((m[1][p] - m[0][p]) - (e[1][p] - e[0][p])).abs();
                n += 1;
            }
        }
        rows.push(DragRow {
            replay: name.clone(),
            frames,
            probes: probes.len(),
            method: t.label.clone(),
            median_ms: median(&t.ms),
            mean_rms_rel: rms.iter().sum::<f64>() / rms.len().max(1) as f64,
            max_rms_rel: rms.iter().copied().fold(0.0, f64::max),
            flicker: if n > 0 && e_max > 0.0 {
                flicker / n as f64 / e_max
            } else {
                0.0
            },
        });
    }
    // The dynamic chart: every frame of every method, time against error.
    let series: Vec<Series> = tracks
        .iter()
        .map(|t| Series {
            label: t.label.clone(),
            color: t.color,
            points: t
                .ms
                .iter()
                .zip(t.values.iter().zip(&exact))
                .map(|(&ms, (v, e))| (ms, score(e, v).rms_rel))
                .collect(),
        })
        .collect();
    let title = format!("{name}: per-frame update time against error during a drag");
    let spec = ChartSpec {
        title: &title,
        x_desc: "time for the frame's shading (ms, 2 threads)",
        lines: false,
    };
    std::fs::create_dir_all(&a.charts)
        .with_context(|| format!("{}: cannot create", a.charts.display()))?;
    let (png, _) = write_chart(&a.charts, &format!("drag_{name}"), &spec, &series)?;
    Ok(png.to_string_lossy().into_owned())
}

fn pct(x: f64) -> String {
    if x >= 0.1 {
        format!("{:.1}%", 100.0 * x)
    } else {
        format!("{:.2}%", 100.0 * x)
    }
}

pub fn run(a: &StabilityArgs) -> Result<()> {
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("{}: cannot create", a.out.display()))?;
    let md_path = a.out.join("stability.md");
    common::check_writable(&md_path)?;
    // What could fail at the end is checked before the long part.
    if a.readme.as_os_str() != "-" {
        readme_block(&a.readme)?;
    }
    for p in a.drag.replays() {
        Replay::load(p)?;
    }
    register_font();
    let gpu = match Gpu::headless() {
        Ok(g) => Some(g),
        Err(e) => {
            eprintln!("no shadow maps: {e}");
            None
        }
    };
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
                rms_rel: s.rms_rel,
                max_rel: s.max_rel,
                leaks: s.leaks,
                losses: s.losses,
                points: s.points,
            });
        }
        writeln!(md)?;
        pb.inc(1);
    }
    pb.finish_and_clear();
    // Temporal stability during slow drags.
    let mut drags = Vec::new();
    let mut charts = Vec::new();
    let opts = a.drag.options(a.quick, a.out.join("charts"));
    for p in a.drag.replays() {
        charts.push(drag(p, &opts, gpu.as_ref(), &mut drags)?);
    }
    if let Some(first) = drags.first() {
        writeln!(
            md,
            "\nDuring drags, at {} probe points on the static faces, frame by frame \
             from the first frame that moves (flicker: the mean over frames and probes of \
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
    let json = a.out.join("stability.json");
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
    if a.readme.as_os_str() != "-" {
        update_readme(&a.readme, &md)?;
    }
    Ok(())
}

const BEGIN: &str = "<!-- stability -->";
const END: &str = "<!-- /stability -->";

/// The README's text and where its block's contents start and end.
fn readme_block(path: &Path) -> Result<(String, usize, usize)> {
    let text = std::fs::read_to_string(path).with_context(|| {
        format!(
            "{}: cannot read the README to update (--readme - for none)",
            path.display()
        )
    })?;
    let (Some(i), Some(j)) = (text.find(BEGIN), text.find(END)) else {
        bail!(
            "{}: no {BEGIN} ... {END} block to put the tables in (--readme - for none)",
            path.display()
        );
    };
    if j < i {
        bail!("{}: {END} comes before {BEGIN}", path.display());
    }
    Ok((text, i + BEGIN.len(), j))
}

/// Replaces the README's block between the markers with `md`.
fn update_readme(path: &Path, md: &str) -> Result<()> {
    let (text, i, j) = readme_block(path)?;
    let new = format!("{}\n{md}{}", &text[..i], &text[j..]);
    engine::scene_io::write_atomically(path, new.as_bytes())
        .with_context(|| format!("{}: cannot write", path.display()))?;
    println!("{}: tables updated", path.display());
    Ok(())
}
