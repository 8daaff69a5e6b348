//! Drags measured frame by frame: a drag replay run through the shadow system with every
//! method alongside, at fixed probe points on the static faces; per method its time, its error
//! and its flicker (the mean over frames and probes of `|(E_f - E_{f-1}) - (E*_f - E*_{f-1})| /
//! E_max`), and the dynamic chart of per-frame time against error.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use engine::render::{Gpu, ShadowFilter};
use engine::replay::{Replay, ReplayRun};
use plotters::style::RGBColor;
use serde::Serialize;
use shadow_dm::{ExactReference, SamplePoint, Scene, sample_receivers, score};

use super::median;
use super::methods::Method;
use crate::common;
use crate::report::{ChartSpec, Series, color_of, write_chart};

/// The methods measured alongside a drag and on the DESIGN section 6 cases, one setting each
/// (`seed`: Monte Carlo's noise).
pub fn methods(quick: bool, seed: u64) -> Vec<Method> {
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

/// A method's label in the tables: its series and setting.
pub fn label(m: &Method) -> String {
    format!("{} ({})", m.series(), m.setting())
}

/// One method during one drag.
#[derive(Serialize)]
pub struct DragRow {
    /// The replay (its file stem).
    pub replay: String,
    /// Frames measured (from the first that moved).
    pub frames: usize,
    /// Probe points.
    pub probes: usize,
    /// The method's label.
    pub method: String,
    /// Its median time per frame, ms.
    pub median_ms: f64,
    /// Its rms_rel at the probes, the mean over frames.
    pub mean_rms_rel: f64,
    /// The largest over frames.
    pub max_rms_rel: f64,
    /// Its flicker (see the module's documentation).
    pub flicker: f64,
}

/// Per frame, per method: time and values at the probes.
struct Track {
    label: String,
    color: RGBColor,
    ms: Vec<f64>,
    values: Vec<Vec<f64>>,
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
/// `drag_NAME.{png,svg}` and the frame-time timeline `timeline_NAME.{png,svg}` and returns the
/// PNGs' paths.
pub fn drag(
    path: &Path,
    a: &DragOptions,
    gpu: Option<&Gpu>,
    rows: &mut Vec<DragRow>,
) -> Result<(String, String)> {
    let replay = Replay::load(path)?;
    let l = common::load(&replay.scene_arg(path))
        .with_context(|| format!("{}: its scene", path.display()))?;
    let frames = a.frames.min(replay.frames) as usize;
    let probes = static_probes(&l.scene, a.probes);
    if probes.len() < 10 {
        bail!(
            "{}: the scene has too few static faces for probes",
            path.display()
        );
    }
    // Scored from the last frame before the first move: the first drag frame is compared
    // with the mesh shown before it, so a jump at the grab counts as flicker.
    let from = first_move(&replay, l.scene.clone(), frames)?
        .with_context(|| {
            format!(
                "{}: nothing moves in its first {frames} frames",
                path.display()
            )
        })?
        .saturating_sub(1);
    // The engine's drag (its frames off the frame, shown a frame or more late), and beside it
    // the drag frames in the frame, with refined and unrefined bases; each scored as shown.
    let mut in_frame = ReplayRun::new(&replay, l.scene.clone())?;
    in_frame.drag_frames_in_frame();
    let mut unrefined = ReplayRun::with_options(
        &replay,
        l.scene.clone(),
        shadow_dm::DmOptions {
            drag_refined: false,
            ..replay.dm_options()
        },
    )?;
    unrefined.drag_frames_in_frame();
    let mut run = ReplayRun::new(&replay, l.scene)?;
    let engine_track = |label: &str, color| Track {
        label: label.into(),
        color,
        ms: Vec::new(),
        values: Vec::new(),
    };
    let mut tracks: Vec<Track> = vec![
        engine_track(
            "DM, drag frames off the frame (the engine)",
            RGBColor(20, 20, 20),
        ),
        engine_track("DM, drag frames in the frame", RGBColor(120, 120, 120)),
        engine_track("DM, in the frame, unrefined bases", RGBColor(190, 150, 60)),
    ];
    let engines = tracks.len();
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
    let pb = common::progress(frames as u64, "drag");
    let mut records = Vec::with_capacity(frames);
    for f in 0..frames {
        let rec = run.step();
        let others = [in_frame.step(), unrefined.step()];
        records.push(rec.clone());
        if f < from {
            pb.inc(1);
            continue;
        }
        let w = run.world();
        let reference = ExactReference::new(&w.scene);
        exact.push(reference.irradiance_many(&probes));
        let shown = |w: &engine::prelude::ShadowWorld| -> Vec<f64> {
            probes
                .iter()
                .map(|p| w.shown_irradiance(p.face.expect("a receiver"), p.position))
                .collect()
        };
        let recs = std::iter::once(&rec).chain(&others);
        let worlds = [run.world(), in_frame.world(), unrefined.world()];
        for ((t, r), w) in tracks.iter_mut().zip(recs).zip(worlds) {
            t.ms.push(r.ms);
            t.values.push(shown(w));
        }
        // Monte Carlo draws new noise every frame, as a renderer without accumulation does.
        for (k, m) in methods(a.quick, f as u64).iter().enumerate() {
            let Some((ms, values)) = m.run(&w.scene, &reference, &probes, gpu)? else {
                continue;
            };
            tracks[k + engines].ms.push(ms);
            tracks[k + engines].values.push(values);
        }
        pb.inc(1);
    }
    pb.finish_and_clear();
    // Methods that could not run (shadow maps without an adapter) have no frames.
    tracks.retain(|t| !t.values.is_empty());
    let frames = frames - from;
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
    let title = format!("{name}: per-frame shadow time against error as shown, during a drag");
    let spec = ChartSpec {
        title: &title,
        x_desc: "time for the frame's shading (ms, 2 threads)",
        lines: false,
    };
    std::fs::create_dir_all(&a.charts)
        .with_context(|| format!("{}: cannot create", a.charts.display()))?;
    let (png, _) = write_chart(&a.charts, &format!("drag_{name}"), &spec, &series)?;
    // The frame-time timeline as the engine runs it (work off the frame, the budget).
    let title = format!(
        "{name}: frame times, work swapped in {} frames after it starts",
        replay.complete_after
    );
    let frames = crate::report::timeline_frames(&records);
    let (timeline, _) = crate::report::write_timeline(
        &a.charts,
        &format!("timeline_{name}"),
        &title,
        &frames,
        replay.budget_ms,
    )?;
    Ok((
        png.to_string_lossy().into_owned(),
        timeline.to_string_lossy().into_owned(),
    ))
}

/// The first of the replay's first `frames` frames that updates anything, if one does.
fn first_move(replay: &Replay, scene: Scene, frames: usize) -> Result<Option<usize>> {
    let mut run = ReplayRun::new(replay, scene)?;
    let places = |run: &ReplayRun| -> Vec<glam::DAffine3> {
        run.world()
            .scene
            .objects()
            .iter()
            .map(|o| o.transform)
            .collect()
    };
    let start = places(&run);
    // An object moved (its drag frame may wait for its bases, off the frame), or the mesh
    // changed otherwise.
    Ok((0..frames).find(|_| run.step().updates > 0 || places(&run) != start))
}
