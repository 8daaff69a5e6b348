//! `game add-light`: a copy of a scene with a rectangular area light added, for files that
//! have none (most third-party models) or need another.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use glam::DVec3;
use shadow_dm::{LightDesc, SceneDesc};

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

/// The bounding box of every object's faces.
fn bounds(desc: &SceneDesc) -> Option<(DVec3, DVec3)> {
    let mut it = desc
        .objects
        .iter()
        .flat_map(|o| o.faces.iter().flat_map(|f| f.vertices.iter().copied()));
    let first = it.next()?;
    Some(it.fold((first, first), |(lo, hi), v| (lo.min(v), hi.max(v))))
}

/// The light of `a` for a scene with bounding box `lo..hi`.
pub fn light_for(lo: DVec3, hi: DVec3, a: &AddLightArgs) -> LightDesc {
    let diag = (hi - lo).length();
    let (half, gap) = (0.5 * a.size * diag, a.distance * diag);
    let c = 0.5 * (lo + hi);
    let (x, y, z) = (DVec3::X * half, DVec3::Y * half, DVec3::Z * half);
    // `rectangle` emits towards u x v.
    let (center, u, v) = match a.side {
        Side::Top => (DVec3::new(c.x, hi.y + gap, c.z), x, z),
        Side::XPlus => (DVec3::new(hi.x + gap, c.y, c.z), z, y),
        Side::XMinus => (DVec3::new(lo.x - gap, c.y, c.z), y, z),
        Side::ZPlus => (DVec3::new(c.x, c.y, hi.z + gap), y, x),
        Side::ZMinus => (DVec3::new(c.x, c.y, lo.z - gap), x, y),
    };
    LightDesc::rectangle(center, u, v, a.radiance)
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
    let Some((lo, hi)) = bounds(&desc) else {
        bail!("{label}: the scene has no faces to light");
    };
    let light = light_for(lo, hi, a);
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
