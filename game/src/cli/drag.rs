//! `game drag`: drags an object in small steps through the incremental path and times each
//! frame (extremal detail), the release (full detail) and a rebuild from scratch.

use std::time::Instant;

use anyhow::{Context, Result};
use glam::{DAffine3, DVec3};
use shadow_dm::{Detail, DiscontinuityMesh, DmOptions, ExactReference, evaluate, sample_receivers};

use crate::common;
use crate::measure::median;

/// Arguments of `game drag`.
#[derive(clap::Args, Clone, Debug)]
pub struct DragArgs {
    /// A glTF/GLB file, or the name of a built-in scene.
    #[arg(long, default_value = "15cubes")]
    pub scene: String,
    /// The object to drag.
    #[arg(long, default_value = "cube3")]
    pub object: String,
    /// Translation per frame "x,y,z".
    #[arg(long, value_parser = crate::args::parse_vec3, default_value = "0.01,0,0.005")]
    pub step: DVec3,
    /// Frames.
    #[arg(long, default_value_t = 30)]
    pub frames: usize,
    /// One thread.
    #[arg(long)]
    pub single_thread: bool,
    /// Unrefined drag bases: cheaper drag frames, every receiver the drag touches unrefined
    /// while it moves (by default only the dragged object's shadows are).
    #[arg(long)]
    pub unrefined_bases: bool,
    /// How vertex values and refinement probes are computed: `kernel` (the evaluation
    /// kernel, the default) or `general` (the exact reference's path), to compare and time.
    #[arg(long, value_enum, default_value_t = common::EvaluationArg::Kernel)]
    pub evaluation: common::EvaluationArg,
}

/// Runs `game drag`.
pub fn run(a: &DragArgs) -> Result<()> {
    let l = common::load(&a.scene)?;
    let mut scene = l.scene;
    let id = common::object_named(&scene, &a.object).with_context(|| l.label.clone())?;
    let opts = DmOptions {
        parallel: !a.single_thread,
        drag_refined: !a.unrefined_bases,
        evaluation: a.evaluation.into(),
        ..Default::default()
    };
    let t = Instant::now();
    let mut dm = DiscontinuityMesh::build(&scene, opts);
    let build_ms = t.elapsed().as_secs_f64() * 1e3;
    let mut frames = Vec::new();
    let mut rebuilt = Vec::new();
    let mut phases: Vec<(shadow_dm::PhaseTimes, std::time::Duration)> = Vec::new();
    let mut relit = Vec::new();
    let mut probes = Vec::new();
    for k in 1..=a.frames.max(1) {
        let tr = DAffine3::from_translation(a.step * k as f64);
        scene
            .try_set_transform(id, tr)
            .with_context(|| format!("frame {k}"))?;
        let st = dm.update_object(&scene, id, Detail::Extremal);
        frames.push(st.time.as_secs_f64() * 1e3);
        rebuilt.push(st.receivers_rebuilt as f64);
        phases.push((st.times, st.bases));
        relit.push(st.vertices_relit as f64);
        probes.push(st.probes as f64);
    }
    let t = Instant::now();
    let rel = dm.update_object(&scene, id, Detail::Full);
    let release_ms = t.elapsed().as_secs_f64() * 1e3;
    let t = Instant::now();
    let fresh = DiscontinuityMesh::build(&scene, opts);
    let rebuild_ms = t.elapsed().as_secs_f64() * 1e3;
    let reference = ExactReference::new(&scene);
    let points = sample_receivers(&scene, 20_000, 1);
    let acc = evaluate(&reference, &points, |p| {
        dm.irradiance_at(p.face.expect("receiver"), p.position)
    });
    let acc_fresh = evaluate(&reference, &points, |p| {
        fresh.irradiance_at(p.face.expect("receiver"), p.position)
    });
    let f_med = median(&frames);
    println!(
        "{}: drag '{}' {} frames by {:.3} on {} threads; first build {:.1} ms",
        l.label,
        a.object,
        frames.len(),
        a.step,
        if a.single_thread {
            1
        } else {
            rayon::current_num_threads()
        },
        build_ms
    );
    println!(
        "  drag frame (extremal): median {:.2} ms, max {:.2} ms, {:.0} receivers rebuilt, {:.0} vertex values and {:.0} refinement probes computed per frame (median); first frame {:.2} ms",
        f_med,
        frames.iter().copied().fold(0.0, f64::max),
        median(&rebuilt),
        median(&relit),
        median(&probes),
        frames[0]
    );
    // Phases of the median frame (after the first, which builds the drag's base trees).
    let later = &phases[phases.len().min(1)..];
    if !later.is_empty() {
        let mut by_time: Vec<_> = later.iter().collect();
        by_time.sort_by_key(|t| t.0.total);
        println!("  median frame: {}", phase_line(by_time[by_time.len() / 2]));
    }
    println!("  first frame: {}", phase_line(&phases[0]));
    println!("  release: {}", phase_line(&(rel.times, rel.bases)));
    println!(
        "  release (full): {:.2} ms, {} receivers rebuilt, {} vertex values and {} refinement probes computed; rebuild from scratch {:.2} ms (frame = {:.1}% of a rebuild, release {:.1}%)",
        release_ms,
        rel.receivers_rebuilt,
        rel.vertices_relit,
        rel.probes,
        rebuild_ms,
        100.0 * f_med / rebuild_ms,
        100.0 * release_ms / rebuild_ms
    );
    println!(
        "  after the release: rms_rel {:.3}%, max_rel {:.2}%, {} leaks, {} losses (rebuild: {:.3}%, {:.2}%, {} leaks, {} losses)",
        100.0 * acc.rms_rel,
        100.0 * acc.max_rel,
        acc.leaks,
        acc.losses,
        100.0 * acc_fresh.rms_rel,
        100.0 * acc_fresh.max_rel,
        acc_fresh.leaks,
        acc_fresh.losses
    );
    Ok(())
}

fn phase_line((t, bases): &(shadow_dm::PhaseTimes, std::time::Duration)) -> String {
    let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
    format!(
        "{:.2} ms: base trees {:.2}, shadow volumes {:.2}, single trees {:.2}, merges {:.2}, meshes {:.2}, illumination {:.2}, refinement {:.2} (phases summed over threads)",
        ms(t.total),
        ms(*bases),
        ms(t.make_svs),
        ms(t.single_dm),
        ms(t.merge_dms),
        ms(t.mesh),
        ms(t.illuminate),
        ms(t.refine)
    )
}
