//! `game render`: an offscreen picture of a scene as the viewer draws it (wgpu; the software
//! adapter where there is no GPU), after moves or drags through the shadow system.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use engine::prelude::{ShadowApp, ShadowObject, ShadowWorld, VertexBuffers};
use engine::render::{Gpu, Renderer, SceneView, render_image};
use engine::view::Camera;
use glam::DVec3;
use shadow_dm::DmOptions;

use crate::args::{OverlayName, overlays, parse_move};
use crate::common::{self, default_camera, move_object, wgpu_format};

/// Arguments of `game render`.
#[derive(clap::Args, Clone, Debug)]
pub struct RenderArgs {
    /// A glTF/GLB file, or the name of a built-in scene.
    #[arg(long, default_value = "15cubes")]
    pub scene: String,
    /// The PNG to write.
    #[arg(long, default_value = "out/render.png")]
    pub out: PathBuf,
    /// "YAW,PITCH,DISTANCE" or "YAW,PITCH,DISTANCE,TX,TY,TZ" (degrees, metres; default: a
    /// view of the whole scene).
    #[arg(long, allow_hyphen_values = true)]
    pub camera: Option<String>,
    /// Picture width.
    #[arg(long, default_value_t = 960)]
    pub width: u32,
    /// Picture height.
    #[arg(long, default_value_t = 600)]
    pub height: u32,
    /// Overlays, comma-separated: edges, cells, refinement, drag.
    #[arg(long, value_delimiter = ',')]
    pub overlay: Vec<OverlayName>,
    /// Move object NAME by (X, Y, Z) first ("NAME=X,Y,Z"; repeatable).
    #[arg(long = "move", value_parser = parse_move)]
    pub moves: Vec<(String, DVec3)>,
    /// Drag object NAME by (X, Y, Z) in 20 steps and leave it dragged (extremal shadows):
    /// the picture shows the drag in progress.
    #[arg(long, value_parser = parse_move)]
    pub drag: Option<(String, DVec3)>,
    /// No refinement.
    #[arg(long)]
    pub no_refine: bool,
}

/// Runs `game render`.
pub fn run(a: &RenderArgs) -> Result<()> {
    common::check_size(a.width, a.height)?;
    let l = common::load(&a.scene)?;
    let default = default_camera(&l.scene);
    let camera = match &a.camera {
        Some(s) => Camera::parse(s, &default)?,
        None => default,
    };
    let moves = common::canonical_moves(&l.scene, &a.moves)?;
    let drag = common::canonical_moves(&l.scene, a.drag.as_slice())?;
    common::prepare_output(&a.out)?;
    let mut opts = DmOptions::default();
    if a.no_refine {
        opts.refine = None;
    }
    let t0 = Instant::now();
    let mut app = ShadowApp::new(l.scene, opts);
    app.frame();
    for (name, by) in &moves {
        move_object(&mut app, name, *by, 1, false)?;
    }
    let mut dragged = None;
    if let Some((name, by)) = drag.first() {
        move_object(&mut app, name, *by, 20, true)?;
        let e = app.entity(name).expect("checked");
        dragged = Some(app.world.get::<ShadowObject>(e).expect("an object").0);
    }
    let mesh_s = t0.elapsed().as_secs_f64();
    let gpu = Gpu::headless()?;
    let mut renderer = Renderer::new(&gpu, wgpu_format());
    let t1 = Instant::now();
    let dirty = app.world.resource_mut::<VertexBuffers>().take_dirty();
    let sw = app.world.resource::<ShadowWorld>();
    let vb = app.world.resource::<VertexBuffers>();
    let view = SceneView {
        scene: &sw.scene,
        dm: &sw.dm,
        buffers: vb,
        dragged,
    };
    let st = renderer.sync(&gpu, &view, &dirty, &overlays(&a.overlay));
    let img = render_image(&gpu, &mut renderer, &camera, a.width, a.height)?;
    let render_s = t1.elapsed().as_secs_f64();
    img.save_png(&a.out)
        .with_context(|| format!("{}: cannot write", a.out.display()))?;
    let eye = camera.eye();
    println!(
        "{}: {} faces uploaded ({:.1} MB); mesh {:.2} s, upload and render {:.2} s on {}",
        l.label,
        st.faces_uploaded,
        st.bytes as f64 / 1e6,
        mesh_s,
        render_s,
        gpu.describe()
    );
    println!(
        "camera: {:.1},{:.1},{:.3},{:.3},{:.3},{:.3} (eye at {:.2},{:.2},{:.2})",
        camera.yaw.to_degrees(),
        camera.pitch.to_degrees(),
        camera.distance,
        camera.target.x,
        camera.target.y,
        camera.target.z,
        eye.x,
        eye.y,
        eye.z
    );
    println!("picture: {}", a.out.display());
    Ok(())
}
