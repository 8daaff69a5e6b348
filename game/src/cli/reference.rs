//! `game reference`: throughput of the exact reference.

use std::time::Instant;

use anyhow::{Result, ensure};
use rayon::prelude::*;
use shadow_dm::ReferenceScratch;
use shadow_dm::{ExactReference, sample_receivers};

use crate::common;

/// Arguments of `game reference`.
#[derive(clap::Args, Clone, Debug)]
pub struct ReferenceArgs {
    /// A glTF/GLB file, or the name of a built-in scene.
    #[arg(long)]
    pub scene: String,
    /// Number of area-uniform points over the receiving faces.
    #[arg(long, default_value_t = 100_000)]
    pub points: usize,
    /// Seed of the points.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

/// Runs `game reference`.
pub fn run(a: &ReferenceArgs) -> Result<()> {
    ensure!(a.points > 0, "--points must be positive");
    let l = common::load(&a.scene)?;
    let t0 = Instant::now();
    let reference = ExactReference::new(&l.scene);
    let bvh_s = t0.elapsed().as_secs_f64();
    let points = sample_receivers(&l.scene, a.points, a.seed);
    let t1 = Instant::now();
    let results: Vec<(f64, u64, u64)> = points
        .par_iter()
        .map_init(ReferenceScratch::default, |s, p| {
            let (e, st) = reference.irradiance_with_scratch(p, s);
            (e, st.candidates, st.occluders)
        })
        .collect();
    let secs = t1.elapsed().as_secs_f64();
    let n = results.len() as f64;
    let mean_e = results.iter().map(|r| r.0).sum::<f64>() / n;
    let cand = results.iter().map(|r| r.1 as f64).sum::<f64>() / n;
    let occ = results.iter().map(|r| r.2 as f64).sum::<f64>() / n;
    println!(
        "{}: {} faces; BVH {:.3} s; {} points in {:.3} s on {} threads = {:.0} points/s; \
         per point: {:.1} candidate faces, {:.2} occluders; mean E* {:.6}",
        l.label,
        l.scene.faces().len(),
        bvh_s,
        results.len(),
        secs,
        rayon::current_num_threads(),
        n / secs,
        cand,
        occ,
        mean_e
    );
    Ok(())
}
