//! `game replay FILE`: runs a replay script headless through the shadow system; prints the
//! frame-time percentiles and the final mesh hash, writes a JSON report, scores the mesh
//! against the exact reference every K frames and renders PNG frames when asked.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use engine::render::{Gpu, Renderer, SceneView, render_image};
use engine::replay::{FrameRecord, Percentiles, Replay, ReplayRun};
use engine::view::Overlays;
use serde::Serialize;
use shadow_dm::{ExactReference, evaluate, sample_receivers};

use crate::common;

/// Arguments of `game replay`.
#[derive(clap::Args, Clone, Debug)]
pub struct ReplayArgs {
    /// The replay script (RON; see assets/replays/ and the README).
    pub file: PathBuf,
    /// Write a JSON report here.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Render a PNG every N frames (and the last) into --out.
    #[arg(long)]
    pub frames_every: Option<u32>,
    /// Folder for rendered frames.
    #[arg(long, default_value = "out/replay")]
    pub out: PathBuf,
    /// Score the mesh against the exact reference every K frames (and at the last).
    #[arg(long)]
    pub accuracy_every: Option<u32>,
    /// Points per accuracy score.
    #[arg(long, default_value_t = 4000)]
    pub points: usize,
    /// Draw the frame-time timeline (each frame's time, the budget, the frames with work
    /// pending off the frame, the frames that swapped it in) as this PNG, with an SVG beside.
    #[arg(long)]
    pub timeline: Option<PathBuf>,
    /// Picture size for --frames-every, "WxH".
    #[arg(long, default_value = "640x400")]
    pub size: String,
    /// Frames a second (each frame's slot is 1/H s; the time a frame waits for its slot is
    /// not the shadow system's): overrides the script's `frame_time` / `hz`.
    #[arg(long, allow_negative_numbers = true)]
    pub hz: Option<f64>,
}

#[derive(Serialize)]
struct Accuracy {
    frame: u32,
    /// A drag was in progress (extremal detail on the receivers it touches).
    dragging: bool,
    /// The mesh against `E*` with every object where the mesh has it (a dragged object's
    /// shadows may lag a frame or more behind it).
    #[serde(flatten)]
    score: shadow_dm::AccuracyReport,
    /// What the frame shows against `E*` with every object where it is in that frame.
    as_shown: shadow_dm::AccuracyReport,
}

#[derive(Serialize)]
struct Report<'a> {
    replay: String,
    scene: String,
    frames: u32,
    frame_time: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    hz: Option<f64>,
    budget_ms: f64,
    complete_after: u32,
    drag_lag: u32,
    /// Over every move: the frames from it to the first frame that shows the object's shadows
    /// there.
    lag_frames: Percentiles,
    /// The same over the moves shown by drag frames (not those made while a grab's bases
    /// were being built, nor those its release showed).
    lag_frames_dragging: Percentiles,
    refine: bool,
    threads: usize,
    /// Over every frame.
    frame_ms: Percentiles,
    /// Over the frames in which something was updated.
    update_frame_ms: Percentiles,
    vertices_relit: Percentiles,
    final_mesh_hash: String,
    accuracy: Vec<Accuracy>,
    pictures: Vec<String>,
    per_frame: &'a [FrameRecord],
}

fn parse_size(s: &str) -> Result<(u32, u32)> {
    let (w, h) = s
        .split_once('x')
        .with_context(|| format!("--size '{s}': expected WxH"))?;
    let (w, h): (u32, u32) = (
        w.trim().parse().with_context(|| format!("--size '{s}'"))?,
        h.trim().parse().with_context(|| format!("--size '{s}'"))?,
    );
    if w == 0 || h == 0 || w > 8192 || h > 8192 {
        bail!("--size '{s}': each side must be 1..=8192");
    }
    Ok((w, h))
}

/// Runs `game replay`.
pub fn run(a: &ReplayArgs) -> Result<()> {
    let mut replay = Replay::load(&a.file)?;
    if let Some(h) = a.hz {
        replay.set_hz(h).context("--hz")?;
    }
    let size = parse_size(&a.size)?;
    common::check_points(a.points)?;
    if a.frames_every == Some(0) || a.accuracy_every == Some(0) {
        bail!("--frames-every and --accuracy-every take a positive number of frames");
    }
    if let Some(r) = &a.report {
        if let Some(d) = r.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(d)
                .with_context(|| format!("{}: cannot create", d.display()))?;
        }
        common::check_writable(r)?;
    }
    if let Some(t) = &a.timeline {
        if t.extension().is_none_or(|e| e != "png") {
            bail!(
                "--timeline {}: give a .png path (an .svg is written beside it)",
                t.display()
            );
        }
        if let Some(d) = t.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(d)
                .with_context(|| format!("{}: cannot create", d.display()))?;
        }
        common::check_writable(t)?;
    }
    let mut gpu = None;
    if a.frames_every.is_some() {
        std::fs::create_dir_all(&a.out)
            .with_context(|| format!("{}: cannot create", a.out.display()))?;
        let g = Gpu::headless()?;
        let r = Renderer::new(&g, crate::common::wgpu_format());
        gpu = Some((g, r));
    }
    let l = common::load(&replay.scene_arg(&a.file))
        .with_context(|| format!("{}: its scene", a.file.display()))?;
    let label = l.label.clone();
    let camera = crate::common::default_camera(&l.scene);
    let mut run = ReplayRun::new(&replay, l.scene).with_context(|| a.file.display().to_string())?;
    let pb = common::progress(replay.frames as u64, "replay");
    let mut records = Vec::with_capacity(replay.frames as usize);
    let mut accuracy = Vec::new();
    let mut pictures = Vec::new();
    while !run.done() {
        let rec = run.step();
        let f = rec.frame;
        let last = f + 1 == replay.frames;
        for r in &rec.rejected {
            pb.suspend(|| eprintln!("frame {f}: refused: {r}"));
        }
        records.push(rec);
        if let Some(k) = a.accuracy_every
            && (f % k == 0 || last)
        {
            let dragging = run.dragging();
            let (score, as_shown) = scores(run.world(), a.points);
            accuracy.push(Accuracy {
                frame: f,
                dragging,
                score,
                as_shown,
            });
        }
        if let (Some(n), Some((g, r))) = (a.frames_every, gpu.as_mut())
            && (f % n == 0 || last)
        {
            let dirty = run
                .app
                .world
                .resource_mut::<engine::prelude::VertexBuffers>()
                .take_dirty();
            let w = run.world();
            let view = SceneView {
                scene: &w.scene,
                dm: &w.dm,
                buffers: run.app.world.resource::<engine::prelude::VertexBuffers>(),
                dragged: None,
            };
            r.sync(g, &view, &dirty, &Overlays::default());
            let img = render_image(g, r, &camera, size.0, size.1)?;
            let p = a.out.join(format!("frame_{f:05}.png"));
            img.save_png(&p)
                .with_context(|| format!("{}: cannot write", p.display()))?;
            pictures.push(p.to_string_lossy().into_owned());
        }
        pb.inc(1);
    }
    pb.finish_and_clear();
    let hash = format!("{:016x}", run.world().dm.content_hash());
    let all: Vec<f64> = records.iter().map(|r| r.ms).collect();
    let upd: Vec<f64> = records
        .iter()
        .filter(|r| r.updates > 0)
        .map(|r| r.ms)
        .collect();
    let relit: Vec<f64> = records
        .iter()
        .filter(|r| r.updates > 0)
        .map(|r| r.vertices_relit as f64)
        .collect();
    let (fa, fu) = (Percentiles::of(&all), Percentiles::of(&upd));
    println!(
        "{}: {} frames of {label}; frame_ms p50 {:.2} p95 {:.2} p99 {:.2} max {:.2} (frames with updates: {}, p50 {:.2} p99 {:.2})",
        a.file.display(),
        records.len(),
        fa.p50,
        fa.p95,
        fa.p99,
        fa.max,
        upd.len(),
        fu.p50,
        fu.p99
    );
    let lags = |during: Option<&str>| -> Vec<f64> {
        records
            .iter()
            .flat_map(|r| r.lags.iter())
            .filter(|l| during.is_none_or(|d| l.during == d))
            .map(|l| l.frames as f64)
            .collect()
    };
    let (all_lags, drag_lags) = (lags(None), lags(Some("drag")));
    let (lag, lag_drag) = (Percentiles::of(&all_lags), Percentiles::of(&drag_lags));
    println!(
        "lag_frames over {} moves: p50 {} p99 {} max {}; over the {} shown by drag frames: p50 {} p99 {} max {} (the rest waited for a grab's bases or a release; drag frames {}, {:.1} Hz)",
        all_lags.len(),
        lag.p50,
        lag.p99,
        lag.max,
        drag_lags.len(),
        lag_drag.p50,
        lag_drag.p99,
        lag_drag.max,
        if replay.complete_after == 0 {
            "in the frame".to_string()
        } else {
            format!("swapped in {} frame(s) after they start", replay.drag_lag)
        },
        1.0 / replay.frame_time
    );
    let over = records.iter().filter(|r| r.over_budget).count();
    let completed: Vec<_> = records.iter().flat_map(|r| r.completed.iter()).collect();
    println!(
        "budget {} ms: {over} frames over; {} deferred off the frame{}",
        replay.budget_ms,
        completed.len(),
        deferred_summary(&completed)
    );
    if let Some(acc) = accuracy.last() {
        println!(
            "accuracy at frame {} over {} points: {}",
            acc.frame, acc.score.points, acc.score
        );
    }
    if !pictures.is_empty() {
        println!("{} pictures in {}", pictures.len(), a.out.display());
    }
    println!("final mesh hash {hash}");
    if let Some(png) = &a.timeline {
        let (png, svg) = timeline(png, &a.file, &label, &replay, &records)?;
        println!("timeline: {} ({})", png.display(), svg.display());
    }
    if let Some(path) = &a.report {
        let report = Report {
            replay: a.file.to_string_lossy().into_owned(),
            scene: label,
            frames: replay.frames,
            frame_time: replay.frame_time,
            hz: replay.hz,
            budget_ms: replay.budget_ms,
            complete_after: replay.complete_after,
            drag_lag: replay.drag_lag,
            lag_frames: lag,
            lag_frames_dragging: lag_drag,
            refine: replay.refine,
            threads: rayon::current_num_threads(),
            frame_ms: fa,
            update_frame_ms: fu,
            vertices_relit: Percentiles::of(&relit),
            final_mesh_hash: hash,
            accuracy,
            pictures,
            per_frame: &records,
        };
        let text = serde_json::to_string_pretty(&report).expect("a report serializes") + "\n";
        engine::scene_io::write_atomically(path, text.as_bytes())
            .with_context(|| format!("{}: cannot write", path.display()))?;
        println!("report: {}", path.display());
    }
    Ok(())
}

/// The mesh scored against `E*` at the places it was computed for, and what the frame shows
/// against `E*` as the scene is (the same where no object's shadows lag behind it).
fn scores(
    w: &engine::prelude::ShadowWorld,
    points: usize,
) -> (shadow_dm::AccuracyReport, shadow_dm::AccuracyReport) {
    fn score(
        scene: &shadow_dm::Scene,
        points: usize,
        value: impl Fn(&shadow_dm::SamplePoint) -> f64 + Sync,
    ) -> shadow_dm::AccuracyReport {
        let reference = ExactReference::new(scene);
        evaluate(&reference, &sample_receivers(scene, points, 1), value)
    }
    let at = w.scene_of_mesh();
    let computed = score(&at, points, |p| {
        w.dm.irradiance_at(p.face.expect("a receiver"), p.position)
    });
    if w.shadows_at.is_none() {
        return (computed, computed);
    }
    let shown = score(&w.scene, points, |p| {
        w.shown_irradiance(p.face.expect("a receiver"), p.position)
    });
    (computed, shown)
}

/// The deferred work by kind (its object's number left out): how many, the frames they took,
/// the worker's time (median, max) and the frames' waits for it.
fn deferred_summary(completed: &[&engine::replay::CompletedRecord]) -> String {
    let kind = |w: &str| w.split(" of object").next().unwrap_or(w).to_string();
    let mut kinds: Vec<String> = completed.iter().map(|c| kind(&c.what)).collect();
    kinds.sort();
    kinds.dedup();
    kinds
        .iter()
        .map(|k| {
            let of: Vec<_> = completed.iter().filter(|c| kind(&c.what) == *k).collect();
            let mut frames: Vec<u32> = of.iter().map(|c| c.frames).collect();
            frames.sort();
            frames.dedup();
            let work = Percentiles::of(&of.iter().map(|c| c.work_ms).collect::<Vec<_>>());
            let waits: Vec<f64> = of.iter().map(|c| c.waited_ms).filter(|&w| w > 0.05).collect();
            format!(
                "; {} x {k}: {frames:?} frames to complete, work p50 {:.1} max {:.1} ms, {} waited for ({:.1} ms in all)",
                of.len(),
                work.p50,
                work.max,
                waits.len(),
                waits.iter().fold(0.0, |a, b| a + b)
            )
        })
        .collect()
}

/// Draws the frame-time timeline of `records` as `png` (and an SVG beside it).
fn timeline(
    png: &std::path::Path,
    file: &std::path::Path,
    label: &str,
    replay: &Replay,
    records: &[FrameRecord],
) -> Result<(PathBuf, PathBuf)> {
    crate::report::register_font();
    let dir = png
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(std::path::Path::new("."));
    let stem = png
        .file_stem()
        .with_context(|| format!("--timeline {}: not a file name", png.display()))?
        .to_string_lossy();
    let frames = crate::report::timeline_frames(records);
    let name = file
        .file_stem()
        .map_or(String::new(), |s| s.to_string_lossy().into_owned());
    let title = format!(
        "{name} ({label}): frame times, work swapped in {} frames after it starts",
        replay.complete_after
    );
    crate::report::write_timeline(dir, &stem, &title, &frames, replay.budget_ms)
}
