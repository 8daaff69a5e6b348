//! `game gen-scenes`: regenerates assets/scenes/*.gltf.

use std::path::Path;

use anyhow::{Context, Result, bail};
use engine::scene_io::write_scene_gltf;
use engine::scenes::{SCENE_NAMES, generate};

/// Runs `game gen-scenes`.
pub fn run(out: &Path, only: &[String]) -> Result<()> {
    for name in only {
        if !SCENE_NAMES.contains(&name.as_str()) {
            bail!("unknown scene '{name}' (known: {})", SCENE_NAMES.join(", "));
        }
    }
    std::fs::create_dir_all(out).with_context(|| format!("{}: cannot create", out.display()))?;
    for name in SCENE_NAMES {
        if !only.is_empty() && !only.iter().any(|o| o == name) {
            continue;
        }
        let scene = generate(name).expect("catalogue name");
        let path = out.join(format!("{name}.gltf"));
        write_scene_gltf(&scene, &path)
            .with_context(|| format!("{}: cannot write", path.display()))?;
        let n = scene.lights.len();
        println!(
            "{}: {} objects, {} faces + {}",
            path.display(),
            scene.nodes.len(),
            scene.face_count(),
            if n == 1 {
                "light".to_string()
            } else {
                format!("{n} lights")
            }
        );
    }
    Ok(())
}
