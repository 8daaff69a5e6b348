//! `game add-light`: a copy of a scene with a rectangular area light added, for files that
//! have none (most third-party models) or need another.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use engine::scenes::{BoxSide, desc_bounds, light_by_box};
use glam::DVec3;
use shadow_dm::SceneDesc;

/// Where the new light goes, relative to the scene's bounding box (glTF is y-up).
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// Over the box's top, facing down (a ceiling light, a sky light over a roof).
    Top,
    /// Beside the box's +x side, at half its height, facing -x (a light beside a facade).
    XPlus,
    /// Beside the -x side, facing +x.
    XMinus,
    /// Beside the +z side, facing -z.
    ZPlus,
    /// Beside the -z side, facing +z.
    ZMinus,
}

/// Arguments of `game add-light`.
#[derive(clap::Args, Clone, Debug)]
pub struct AddLightArgs {
    /// A glTF/GLB file, or the name of a built-in scene.
    #[arg(long)]
    pub scene: String,
    /// The new file (.glb); never the input.
    #[arg(long)]
    pub out: PathBuf,
    /// Where the light goes.
    #[arg(long, value_enum, default_value = "top")]
    pub side: Side,
    /// The light's side length, as a fraction of the scene's bounding-box diagonal.
    #[arg(long, default_value_t = 0.25)]
    pub size: f64,
    /// Its distance from the bounding box, as a fraction of the diagonal.
    #[arg(long, default_value_t = 0.25)]
    pub distance: f64,
    /// Its radiance `L`.
    #[arg(long, default_value_t = 1.0)]
    pub radiance: f64,
}

impl From<Side> for BoxSide {
    fn from(s: Side) -> BoxSide {
        match s {
            Side::Top => BoxSide::Top,
            Side::XPlus => BoxSide::XPlus,
            Side::XMinus => BoxSide::XMinus,
            Side::ZPlus => BoxSide::ZPlus,
            Side::ZMinus => BoxSide::ZMinus,
        }
    }
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

/// Runs `game add-light`.
pub fn run(a: &AddLightArgs) -> Result<()> {
    for (what, v) in [("--size", a.size), ("--radiance", a.radiance)] {
        if !(v.is_finite() && v > 0.0) {
            bail!("{what} must be a positive number, got {v}");
        }
    }
    if !(a.distance.is_finite() && a.distance >= 0.0) {
        bail!("--distance must be a number >= 0, got {}", a.distance);
    }
    if same_file(Path::new(&a.scene), &a.out) {
        bail!(
            "--out {} is the input: write the copy elsewhere",
            a.out.display()
        );
    }
    crate::common::check_writable(&a.out)?;
    let (mut desc, label) = load_desc(&a.scene)?;
    let Some((lo, hi)) = desc_bounds(&desc) else {
        bail!("{label}: the scene has no faces to light");
    };
    let light = light_by_box((lo, hi), a.side.into(), a.size, a.distance, a.radiance);
    desc.lights.push(light.clone());
    // What loads back must be a valid scene.
    shadow_dm::Scene::try_new(&desc).with_context(|| format!("{label} with the new light"))?;
    engine::scene_io::write_scene_glb(&desc, &a.out)
        .with_context(|| format!("{}: cannot write", a.out.display()))?;
    let c = light.vertices.iter().sum::<DVec3>() / light.vertices.len() as f64;
    println!(
        "{}: {} objects, {} lights (light {} added: {:.3} x {:.3} at ({:.3}, {:.3}, {:.3}), radiance {})",
        a.out.display(),
        desc.objects.len(),
        desc.lights.len(),
        desc.lights.len() - 1,
        a.size * (hi - lo).length(),
        a.size * (hi - lo).length(),
        c.x,
        c.y,
        c.z,
        a.radiance
    );
    Ok(())
}

/// The scene's description (a file's, lights or none, or a built-in's) and its label.
fn load_desc(arg: &str) -> Result<(SceneDesc, String)> {
    let path = Path::new(arg);
    if !path.exists()
        && let Some(loaded) = engine::scenes::load_builtin(arg)
    {
        return Ok((loaded?.desc, format!("built-in {arg}")));
    }
    let loaded = engine::scene_io::load_gltf(path)?;
    Ok((loaded.desc, arg.to_string()))
}
