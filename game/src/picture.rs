//! `game picture`: a CPU ray-cast picture in which every visible point is lit by the exact
//! reference `E*` (so it shows the true soft shadows every method is judged against).

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use glam::DVec3;
use rayon::prelude::*;
use shadow_dm::reference::monte_carlo::{point_in_convex, ray_face_t};
use shadow_dm::{ExactReference, Scene};

use crate::common;

/// Arguments of `game picture`.
#[derive(clap::Args, Clone, Debug)]
pub struct PictureArgs {
    /// A glTF/GLB file, or the name of a built-in scene.
    #[arg(long, default_value = "15cubes")]
    pub scene: String,
    /// Output PNG.
    #[arg(long, default_value = "out/picture.png")]
    pub out: PathBuf,
    /// Width in pixels.
    #[arg(long, default_value_t = 640)]
    pub width: u32,
    /// Height in pixels.
    #[arg(long, default_value_t = 400)]
    pub height: u32,
    /// Camera position "x,y,z" (default: chosen to look into the scene).
    #[arg(long, value_parser = parse_vec3)]
    pub eye: Option<DVec3>,
    /// Point looked at "x,y,z" (default: the scene's centre).
    #[arg(long, value_parser = parse_vec3)]
    pub target: Option<DVec3>,
}

/// Parses "x,y,z".
pub fn parse_vec3(s: &str) -> Result<DVec3, String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|c| c.trim().parse::<f64>().map_err(|e| format!("'{c}': {e}")))
        .collect::<Result<_, _>>()?;
    match v[..] {
        [x, y, z] if x.is_finite() && y.is_finite() && z.is_finite() => Ok(DVec3::new(x, y, z)),
        _ => Err(format!("expected three finite numbers x,y,z, got '{s}'")),
    }
}

/// A pinhole camera.
#[derive(Clone, Copy, Debug)]
pub struct Camera {
    pub eye: DVec3,
    pub target: DVec3,
    pub up: DVec3,
    pub fov_y: f64,
}

/// What rendering measured.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct PictureStats {
    pub width: u32,
    pub height: u32,
    pub exact_points: usize,
    pub seconds: f64,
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
        .closest_hit(eye, dir, 1e-9, |f, o, d| ray_face_t(o, d, scene.face(f)));
    let light = scene.light();
    let denom = light.plane.normal.dot(dir);
    let light_t = if denom < 0.0 {
        let t = -light.plane.distance(eye) / denom;
        let p = eye + dir * t;
        (t > 0.0 && point_in_convex(p, &light.vertices, light.plane.normal)).then_some(t)
    } else {
        None
    };
    (face_hit, light_t)
}

/// A camera that looks into the scene from outside, above, through an open side: of eight
/// directions around the scene, the one whose view rays meet the fewest back faces.
pub fn auto_camera(scene: &Scene, reference: &ExactReference) -> Camera {
    let up = -scene.light().plane.normal;
    let (lo, hi) = scene.bounds();
    let center = 0.5 * (lo + hi);
    let r = 0.5 * (hi - lo).length();
    let (e1, e2) = shadow_dm::geom::polygon::orthonormal_frame(up);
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
    Camera {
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

/// Renders `width x height` RGB8 pixels lit by the exact reference.
pub fn render(
    scene: &Scene,
    reference: &ExactReference,
    cam: &Camera,
    width: u32,
    height: u32,
) -> (Vec<u8>, PictureStats) {
    render_with(scene, reference, cam, width, height, |f, p| {
        reference.irradiance_on(f, p)
    })
}

/// Renders `width x height` RGB8 pixels, the irradiance of a visible point `p` of face `f`
/// given by `irradiance(f, p)` (the exact reference, or a mesh's interpolation).
pub fn render_with(
    scene: &Scene,
    reference: &ExactReference,
    cam: &Camera,
    width: u32,
    height: u32,
    irradiance: impl Fn(shadow_dm::FaceId, DVec3) -> f64 + Sync,
) -> (Vec<u8>, PictureStats) {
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
                            let e = if face.receives && face.plane.normal.dot(dir) < 0.0 {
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
    let exposure = es
        .get(es.len() * 95 / 100)
        .copied()
        .unwrap_or(1.0)
        .max(1e-300);
    let mut rgb = Vec::with_capacity((width * height * 3) as usize);
    for h in rows.iter().flatten() {
        let c = match h {
            Hit::Miss => [0.02, 0.02, 0.03],
            Hit::Light => [1.0, 1.0, 1.0],
            Hit::Face { albedo, e } => {
                let k = 0.8 * e / exposure;
                [0, 1, 2].map(|i| albedo[i] * (k + 0.03))
            }
        };
        rgb.extend(c.map(srgb));
    }
    let seconds = start.elapsed().as_secs_f64();
    let stats = PictureStats {
        width,
        height,
        exact_points: es.len(),
        seconds,
        points_per_second: es.len() as f64 / seconds,
    };
    (rgb, stats)
}

/// Writes RGB8 pixels as a PNG (through a temporary file and a rename).
pub fn write_png(path: &std::path::Path, width: u32, height: u32, rgb: &[u8]) -> Result<()> {
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, width, height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().context("PNG header")?;
        w.write_image_data(rgb).context("PNG data")?;
    }
    engine::scene_io::write_atomically(path, &bytes)
        .with_context(|| format!("{}: cannot write", path.display()))
}

pub fn run(a: &PictureArgs) -> Result<()> {
    if let Some(dir) = a.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("{}: cannot create", dir.display()))?;
    }
    common::check_writable(&a.out)?;
    anyhow::ensure!(
        a.width > 0 && a.height > 0,
        "--width and --height must be positive"
    );
    let l = common::load(&a.scene)?;
    let reference = ExactReference::new(&l.scene);
    let mut cam = auto_camera(&l.scene, &reference);
    if let Some(e) = a.eye {
        cam.eye = e;
    }
    if let Some(t) = a.target {
        cam.target = t;
    }
    let (rgb, stats) = render(&l.scene, &reference, &cam, a.width, a.height);
    write_png(&a.out, a.width, a.height, &rgb)?;
    println!(
        "{}: {}x{} from {}, {} exact points in {:.2} s ({:.0} points/s)",
        a.out.display(),
        a.width,
        a.height,
        l.label,
        stats.exact_points,
        stats.seconds,
        stats.points_per_second
    );
    Ok(())
}
