//! Area-uniform random points over the receiving faces, with a fixed seed.

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use crate::geom::polygon_sampling::point_in_polygon;
use crate::model::FaceId;
use crate::reference::exact::SamplePoint;
use crate::scene::Scene;

/// `n` points uniformly distributed by area over all receiving faces of `scene`, from `seed`.
/// The same scene, `n` and seed always give the same points.
pub fn sample_receivers(scene: &Scene, n: usize, seed: u64) -> Vec<SamplePoint> {
    let receivers: Vec<FaceId> = scene.receivers().collect();
    if receivers.is_empty() || n == 0 {
        return Vec::new();
    }
    let mut cdf = Vec::with_capacity(receivers.len());
    let mut acc = 0.0;
    for &f in &receivers {
        acc += scene.face(f).area;
        cdf.push(acc);
    }
    let mut rng = Pcg64::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let t = rng.random::<f64>() * acc;
            let k = cdf.partition_point(|&c| c < t).min(receivers.len() - 1);
            let face = scene.face(receivers[k]);
            SamplePoint {
                face: Some(receivers[k]),
                position: point_in_polygon(&face.vertices, &mut rng),
                normal: face.plane.normal,
            }
        })
        .collect()
}
