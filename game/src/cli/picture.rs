//! `game picture`: a CPU ray-cast picture in which every visible point is lit by the exact
//! reference `E*` (so it shows the true soft shadows every method is judged against).

use std::path::PathBuf;

use anyhow::{Context, Result};
use glam::DVec3;
use shadow_dm::ExactReference;

use crate::args::parse_vec3;
use crate::common;
use crate::raycast::{auto_camera, render};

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

/// Runs `game picture`.
pub fn run(a: &PictureArgs) -> Result<()> {
    common::check_size(a.width, a.height)?;
    let l = common::load(&a.scene)?;
    common::prepare_output(&a.out)?;
    let reference = ExactReference::new(&l.scene);
    let mut cam = auto_camera(&l.scene, &reference);
    if let Some(e) = a.eye {
        cam.eye = e;
    }
    if let Some(t) = a.target {
        cam.target = t;
    }
    let (img, stats) = render(&l.scene, &reference, &cam, a.width, a.height);
    img.save_png(&a.out)
        .with_context(|| format!("{}: cannot write", a.out.display()))?;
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
