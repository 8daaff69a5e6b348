//! `game render`: an offscreen picture of a scene as the viewer draws it (wgpu; the software
//! adapter where there is no GPU), after moves or drags through the shadow system.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use engine::prelude::{
    DragStart, ShadowApp, ShadowFrame, ShadowObject, ShadowWorld, Static, Transform, VertexBuffers,
};
use engine::render::{Gpu, Renderer, SceneView, render_image};
use engine::view::{Camera, Overlays};
use glam::DVec3;
use shadow_dm::DmOptions;

use crate::common;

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
    #[arg(long = "move", value_parser = crate::export::parse_move)]
    pub moves: Vec<(String, DVec3)>,
    /// Drag object NAME by (X, Y, Z) in 20 steps and leave it dragged (extremal shadows):
    /// the picture shows the drag in progress.
    #[arg(long, value_parser = crate::export::parse_move)]
    pub drag: Option<(String, DVec3)>,
    /// No refinement.
    #[arg(long)]
    pub no_refine: bool,
}

/// An overlay, by name.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum OverlayName {
    /// DM edges by kind.
    Edges,
    /// Cells by class (lit, penumbra, umbra).
    Cells,
    /// Refinement vertices.
    Refinement,
    /// The dragged object's extremal shadow.
    Drag,
}

/// The overlays named.
pub fn overlays(names: &[OverlayName]) -> Overlays {
    Overlays {
        edges: names.contains(&OverlayName::Edges),
        cells: names.contains(&OverlayName::Cells),
        refinement: names.contains(&OverlayName::Refinement),
        drag_shadow: names.contains(&OverlayName::Drag),
    }
}

/// The default view of a scene.
pub fn default_camera(scene: &shadow_dm::Scene) -> Camera {
    let (lo, hi) = scene.bounds();
    Camera::fit(lo.as_vec3(), hi.as_vec3())
}

/// Moves `name` by `by` through the ECS, in `steps` frames (dragged while it moves if `drag`).
pub fn move_object(
    app: &mut ShadowApp,
    name: &str,
    by: DVec3,
    steps: usize,
    drag: bool,
) -> Result<()> {
    let Some(e) = app.entity(name) else {
        bail!("no object named '{name}'");
    };
    if app.world.get::<Static>(e).is_some() {
        bail!("'{name}' is static and cannot move");
    }
    if drag {
        app.send(DragStart(e));
    }
    let start = *app
        .world
        .get::<Transform>(e)
        .expect("objects have a transform");
    for k in 1..=steps {
        let mut t = app
            .world
            .get_mut::<Transform>(e)
            .expect("objects have a transform");
        t.translation = start.translation + by * (k as f64 / steps as f64);
        app.frame();
        let rejected = &app.world.resource::<ShadowFrame>().rejected;
        if !rejected.is_empty() {
            bail!("{}", rejected.join("; "));
        }
    }
    Ok(())
}

pub fn run(a: &RenderArgs) -> Result<()> {
    if let Some(dir) = a.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("{}: cannot create", dir.display()))?;
    }
    common::check_writable(&a.out)?;
    if a.width == 0 || a.height == 0 || a.width > 8192 || a.height > 8192 {
        bail!(
            "picture size {}x{}: each side must be 1..=8192",
            a.width,
            a.height
        );
    }
    let l = common::load(&a.scene)?;
    let default = default_camera(&l.scene);
    let camera = match &a.camera {
        Some(s) => Camera::parse(s, &default)?,
        None => default,
    };
    let mut opts = DmOptions::default();
    if a.no_refine {
        opts.refine = None;
    }
    let t0 = Instant::now();
    let mut app = ShadowApp::new(l.scene, opts);
    app.frame();
    for (name, by) in &a.moves {
        move_object(&mut app, name, *by, 1, false)?;
    }
    let mut dragged = None;
    if let Some((name, by)) = &a.drag {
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

/// The format offscreen pictures are drawn in.
pub fn wgpu_format() -> engine::render::TextureFormat {
    engine::render::TextureFormat::Rgba8UnormSrgb
}
