//! Speed against accuracy: every method at every setting on one scene, timed and scored by
//! the one accuracy function over the same points (`game chart`).

use anyhow::Result;
use engine::render::{Gpu, ShadowFilter, ShadowMap};
use serde::Serialize;
use shadow_dm::{ExactReference, Scene, sample_receivers, score};

use super::methods::Method;

/// One method at one setting on one scene.
#[derive(Clone, Debug, Serialize)]
pub struct Sample {
    /// Scene.
    pub scene: String,
    /// Method (the series).
    pub method: String,
    /// Its setting.
    pub setting: String,
    /// Time to compute the whole scene's shading, ms (all threads).
    pub ms: f64,
    /// Accuracy (DESIGN section 4).
    #[serde(flatten)]
    pub score: shadow_dm::AccuracyReport,
}

/// Every method at every setting on one scene.
pub fn measure(
    scene: &Scene,
    name: &str,
    points: usize,
    quick: bool,
    gpu: Option<&Gpu>,
) -> Result<Vec<Sample>> {
    let pts = sample_receivers(scene, points, 1);
    let reference = ExactReference::new(scene);
    let exact = reference.irradiance_many(&pts);
    let mut methods = Vec::new();
    let tolerances: &[f64] = if quick {
        &[0.01]
    } else {
        &[0.03, 0.01, 0.004, 0.0015]
    };
    methods.extend(tolerances.iter().map(|&t| Method::DmFull(Some(t))));
    methods.push(Method::DmFull(None));
    methods.push(Method::DmExtremal);
    let sizes: &[usize] = if quick { &[4, 16] } else { &[4, 8, 16, 32, 64] };
    methods.extend(sizes.iter().map(|&n| Method::Grid(n)));
    let strata: &[usize] = if quick { &[2] } else { &[2, 4, 8, 16] };
    methods.extend(strata.iter().map(|&strata| Method::MonteCarlo {
        grid: 16,
        strata,
        seed: 0,
    }));
    if let Some(gpu) = gpu {
        // Once untimed: the first draw on a device pays for shader compilation.
        let _ = ShadowMap::render(gpu, scene, 64);
    }
    let maps: &[u32] = if quick {
        &[512]
    } else {
        &[256, 512, 1024, 2048]
    };
    for &size in maps {
        for filter in [ShadowFilter::Pcf { radius: 1 }, ShadowFilter::Pcss] {
            methods.push(Method::ShadowMap { size, filter });
        }
    }
    let mut out = Vec::new();
    for m in methods {
        let Some((ms, values)) = m.run(scene, &reference, &pts, gpu)? else {
            continue;
        };
        let a = score(&exact, &values);
        out.push(Sample {
            scene: name.into(),
            method: m.series().into(),
            setting: m.setting(),
            ms,
            score: a,
        });
    }
    Ok(out)
}
