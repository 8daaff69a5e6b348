//! CPU ray-cast pictures: every visible point of a receiving face lit by a given irradiance
//! (the exact reference, or what a mesh shows), tone-mapped to sRGB. No GPU: `game picture`
//! and the headless main job use it.

use std::time::Instant;

use engine::render::Image;
use glam::DVec3;
use rayon::prelude::*;
use shadow_dm::{ExactReference, Scene};

use crate::common;

/// A pinhole camera for the ray caster, in the scene's `f64` coordinates, with any up
/// direction (the viewer's orbit camera, y up, is [`engine::view::Camera`]).
#[derive(Clone, Copy, Debug)]
pub struct Pinhole {
    /// Where it is.
    pub eye: DVec3,
    /// The point looked at.
    pub target: DVec3,
    /// Up in the picture.
    pub up: DVec3,
    /// Vertical field of view (radians).
    pub fov_y: f64,
}

/// What rendering measured.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct PictureStats {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Visible lit points whose irradiance was evaluated.
    pub exact_points: usize,
    /// Seconds it took.
    pub seconds: f64,
    /// `exact_points` per second.
    pub points_per_second: f64,
}

enum Hit {
    Miss,
    Light,
    Face { albedo: [f64; 3], e: f64 },
}

fn nearest_hit(
    scene: &Scene,
    reference: &ExactReference,
    eye: DVec3,
    dir: DVec3,
) -> (Option<(shadow_dm::FaceId, f64)>, Option<f64>) {
    let face_hit = reference
        .bvh()
        .closest_hit(eye, dir, 1e-9, |f, o, d| scene.face(f).ray_hit(o, d));
    let light_t = scene
        .lights()
        .iter()
        .filter_map(|light| {
            let denom = light.plane.normal.dot(dir);
            let t = -light.plane.distance(eye) / denom;
            (denom < 0.0 && t > 0.0 && light.contains(eye + dir * t)).then_some(t)
        })
        .min_by(f64::total_cmp);
    (face_hit, light_t)
}

/// A camera that looks into the scene from outside, above, through an open side: of eight
/// directions around the scene, the one whose view rays meet the fewest back faces.
pub fn auto_camera(scene: &Scene, reference: &ExactReference) -> Pinhole {
    let up = -scene.light().plane.normal;
    let (lo, hi) = scene.bounds();
    let center = 0.5 * (lo + hi);
    let r = 0.5 * (hi - lo).length();
    let (e1, e2) = shadow_dm::orthonormal_frame(up);
    let mut best = (usize::MAX, DVec3::ZERO);
    for k in 0..8 {
        let a = k as f64 * std::f64::consts::FRAC_PI_4;
        let h = (e1 * a.cos() + e2 * a.sin()).normalize();
        let eye = center + h * (1.05 * r) + up * (0.55 * r);
        let mut bad = 0;
        for i in 0..5 {
            for j in 0..5 {
                let t = center + (e1 * (i as f64 - 2.0) + e2 * (j as f64 - 2.0)) * (0.15 * r);
                let dir = (t - eye).normalize();
                if let (Some((f, _)), _) = nearest_hit(scene, reference, eye, dir)
                    && scene.face(f).plane.normal.dot(dir) > 0.0
                {
                    bad += 1;
                }
            }
        }
        if bad < best.0 {
            best = (bad, eye);
        }
    }
    Pinhole {
        eye: best.1,
        target: center - up * (0.1 * r),
        up,
        fov_y: 55f64.to_radians(),
    }
}

fn srgb(linear: f64) -> u8 {
    let c = linear.clamp(0.0, 1.0);
    let s = if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0 + 0.5) as u8
}

/// Renders a `width x height` picture lit by the exact reference.
pub fn render(
    scene: &Scene,
    reference: &ExactReference,
    cam: &Pinhole,
    width: u32,
    height: u32,
) -> (Image, PictureStats) {
    render_with(scene, reference, cam, width, height, |f, p| {
        reference.irradiance_on(f, p)
    })
}

/// Renders a `width x height` picture, the irradiance of a visible point `p` of face `f`
/// given by `irradiance(f, p)` (the exact reference, or a mesh's interpolation).
pub fn render_with(
    scene: &Scene,
    reference: &ExactReference,
    cam: &Pinhole,
    width: u32,
    height: u32,
    irradiance: impl Fn(shadow_dm::FaceId, DVec3) -> f64 + Sync,
) -> (Image, PictureStats) {
    let start = Instant::now();
    let fwd = (cam.target - cam.eye).normalize();
    let right = fwd.cross(cam.up).normalize();
    let up = right.cross(fwd);
    let th = (0.5 * cam.fov_y).tan();
    let aspect = width as f64 / height as f64;
    let pb = common::progress(height as u64, "rendering");
    let rows: Vec<Vec<Hit>> = (0..height)
        .into_par_iter()
        .map(|y| {
            let row = (0..width)
                .map(|x| {
                    let u = ((x as f64 + 0.5) / width as f64 * 2.0 - 1.0) * th * aspect;
                    let v = (1.0 - (y as f64 + 0.5) / height as f64 * 2.0) * th;
                    let dir = (fwd + right * u + up * v).normalize();
                    match nearest_hit(scene, reference, cam.eye, dir) {
                        (Some((f, t)), lt) if lt.is_none_or(|lt| t < lt) => {
                            let face = scene.face(f);
                            let p = cam.eye + dir * t;
                            let e = if scene.receives(f) && face.plane.normal.dot(dir) < 0.0 {
                                irradiance(f, p)
                            } else {
                                0.0
                            };
                            Hit::Face {
                                albedo: face.albedo,
                                e,
                            }
                        }
                        (_, Some(_)) => Hit::Light,
                        _ => Hit::Miss,
                    }
                })
                .collect();
            pb.inc(1);
            row
        })
        .collect();
    pb.finish_and_clear();
    let mut es: Vec<f64> = rows
        .iter()
        .flatten()
        .filter_map(|h| match h {
            Hit::Face { e, .. } if *e > 0.0 => Some(*e),
            _ => None,
        })
        .collect();
    es.sort_by(f64::total_cmp);
    let exposure = if es.is_empty() {
        1.0
    } else {
        engine::replay::percentile(&es, 0.95)
    }
    .max(1e-300);
    let mut rgba = Vec::with_capacity((width * height * 4) as usize);
    for h in rows.iter().flatten() {
        let c = match h {
            Hit::Miss => [0.02, 0.02, 0.03],
            Hit::Light => [1.0, 1.0, 1.0],
            Hit::Face { albedo, e } => {
                let k = 0.8 * e / exposure;
                [0, 1, 2].map(|i| albedo[i] * (k + 0.03))
            }
        };
        rgba.extend(c.map(srgb));
        rgba.push(255);
    }
    let seconds = start.elapsed().as_secs_f64();
    let stats = PictureStats {
        width,
        height,
        exact_points: es.len(),
        seconds,
        points_per_second: es.len() as f64 / seconds,
    };
    let image = Image {
        width,
        height,
        rgba,
    };
    (image, stats)
}
