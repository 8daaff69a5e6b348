//! `game view`: the interactive viewer (winit + wgpu + egui). Orbit, pan and zoom; click an
//! object to pick it (an obvhs ray cast), drag it along the floor (vertically with Shift),
//! release to refine. The panel: scene picker, light size and position, overlays, the last
//! frame's phases, a frame-time graph, counts, and a screenshot button.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use engine::prelude::{
    AreaLight, DragEnd, DragStart, Draggable, ShadowApp, ShadowFrame, ShadowObject, ShadowWorld,
    Transform, VertexBuffers,
};
use engine::render::{Gpu, Renderer, SceneView, read_texture};
use engine::view::{Camera, DragPlane, Overlays, Picker};
use glam::{DVec3, Vec2, Vec3};
use shadow_dm::{DmOptions, LightDesc, ObjectId};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

use crate::common;

/// Arguments of `game view`.
#[derive(clap::Args, Clone, Debug)]
pub struct ViewArgs {
    /// A glTF/GLB file, or the name of a built-in scene.
    #[arg(default_value = "15cubes")]
    pub scene: String,
    /// Window width (pixels).
    #[arg(long, default_value_t = 1280)]
    pub width: u32,
    /// Window height (pixels).
    #[arg(long, default_value_t = 800)]
    pub height: u32,
    /// Where screenshots go.
    #[arg(long, default_value = "out")]
    pub screenshot_dir: PathBuf,
    /// Print what happens (ready, grab, release, screenshot) on stdout, one line each: for
    /// scripts and tests driving the window.
    #[arg(long)]
    pub log: bool,
    /// Draw this many frames while orbiting a little each frame, print their median and 95th
    /// percentile frame times, and close: the viewer's own frame-time test.
    #[arg(long)]
    pub frames: Option<usize>,
    /// Start with the overlays (comma-separated: edges, cells, refinement, drag).
    #[arg(long, value_delimiter = ',')]
    pub overlay: Vec<crate::render::OverlayName>,
}

/// Opens the viewer; returns when its window closes. Fails (without a window) when there is
/// no display or no adapter.
pub fn run(a: &ViewArgs) -> Result<()> {
    let scene = Loaded::load(&a.scene)?;
    let event_loop = EventLoop::new().context("cannot open a window (no display?)")?;
    event_loop.set_control_flow(ControlFlow::Wait);
    let mut v = Viewer::new(a.clone(), scene);
    event_loop
        .run_app(&mut v)
        .context("the viewer's event loop failed")?;
    match v.fatal.take() {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// A display to open a window on.
pub fn display_available() -> bool {
    std::env::var_os("DISPLAY").is_some_and(|d| !d.is_empty())
        || std::env::var_os("WAYLAND_DISPLAY").is_some_and(|d| !d.is_empty())
}

/// A scene in the ECS, with what the viewer needs to know of it.
struct Loaded {
    app: ShadowApp,
    label: String,
    base_light: LightDesc,
}

impl Loaded {
    fn load(arg: &str) -> Result<Loaded> {
        let l = common::load(arg)?;
        let base_light = l.scene.light_desc();
        let mut app = ShadowApp::new(l.scene, DmOptions::default());
        app.frame();
        Ok(Loaded {
            app,
            label: l.label,
            base_light,
        })
    }

    fn scene(&self) -> &shadow_dm::Scene {
        &self.app.world.resource::<ShadowWorld>().scene
    }

    fn counts(&self) -> shadow_dm::DmStats {
        self.app.world.resource::<ShadowWorld>().dm.stats_now()
    }
}

/// The scenes the picker offers: every glTF/GLB in assets/scenes (found from the working
/// folder or beside the binary's sources).
fn scene_files() -> Vec<PathBuf> {
    let mut dirs = vec![PathBuf::from("assets/scenes")];
    dirs.push(Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenes"));
    for d in dirs {
        if let Ok(rd) = std::fs::read_dir(&d) {
            let mut v: Vec<PathBuf> = rd
                .flatten()
                .map(|e| e.path())
                .filter(|p| {
                    p.extension().is_some_and(|x| {
                        x.eq_ignore_ascii_case("gltf") || x.eq_ignore_ascii_case("glb")
                    })
                })
                .collect();
            v.sort();
            if !v.is_empty() {
                return v;
            }
        }
    }
    Vec::new()
}

struct Gfx {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    gpu: Gpu,
    renderer: Renderer,
    egui_renderer: egui_wgpu::Renderer,
    egui_state: egui_winit::State,
}

/// An object being dragged.
struct Grab {
    entity: engine::bevy_ecs::entity::Entity,
    object: ObjectId,
    name: String,
    plane: DragPlane,
    start: DVec3,
}

/// What the last frame did, for the panel.
#[derive(Default, Clone)]
struct FrameInfo {
    shadow_ms: f64,
    upload_ms: f64,
    render_ms: f64,
    total_ms: f64,
    relit: usize,
    rebuilt: usize,
    faces_uploaded: usize,
    phases: shadow_dm::dm::PhaseTimes,
}

struct Viewer {
    args: ViewArgs,
    scene: Loaded,
    gfx: Option<Gfx>,
    egui_ctx: egui::Context,
    camera: Camera,
    picker: Picker,
    grab: Option<Grab>,
    pending_release: bool,
    orbiting: bool,
    panning: bool,
    cursor: Option<Vec2>,
    shift: bool,
    overlays: Overlays,
    light_scale: f64,
    light_offset: [f64; 3],
    error: Option<String>,
    message: Option<String>,
    files: Vec<PathBuf>,
    load_request: Option<String>,
    screenshot_request: bool,
    shots: u32,
    history: VecDeque<(f64, f64)>,
    last: FrameInfo,
    /// The last frame in which the shadows changed.
    last_update: FrameInfo,
    counts: shadow_dm::DmStats,
    fatal: Option<anyhow::Error>,
    ready: bool,
    /// Frame times of a `--frames` run.
    timed: Vec<f64>,
    exit: bool,
}

impl Viewer {
    fn new(args: ViewArgs, scene: Loaded) -> Viewer {
        let camera = crate::render::default_camera(scene.scene());
        let picker = Picker::new(scene.scene());
        let counts = scene.counts();
        let overlays = crate::render::overlays(&args.overlay);
        Viewer {
            args,
            scene,
            gfx: None,
            egui_ctx: egui::Context::default(),
            camera,
            picker,
            grab: None,
            pending_release: false,
            orbiting: false,
            panning: false,
            cursor: None,
            shift: false,
            overlays,
            light_scale: 1.0,
            light_offset: [0.0; 3],
            error: None,
            message: None,
            files: scene_files(),
            load_request: None,
            screenshot_request: false,
            shots: 0,
            history: VecDeque::new(),
            last: FrameInfo::default(),
            last_update: FrameInfo::default(),
            counts,
            fatal: None,
            ready: false,
            timed: Vec::new(),
            exit: false,
        }
    }

    fn log(&self, line: &str) {
        if self.args.log {
            use std::io::Write as _;
            let mut out = std::io::stdout().lock();
            let _ = writeln!(out, "{line}");
            let _ = out.flush();
        }
    }

    fn init_gfx(&mut self, el: &ActiveEventLoop) -> Result<()> {
        let attrs = Window::default_attributes()
            .with_title(format!("shadow_dm: {}", self.scene.label))
            .with_inner_size(winit::dpi::PhysicalSize::new(
                self.args.width,
                self.args.height,
            ));
        let window = Arc::new(el.create_window(attrs).context("cannot create a window")?);
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_with_display_handle_from_env(
                Box::new(el.owned_display_handle()),
            ));
        let surface = instance
            .create_surface(window.clone())
            .context("cannot draw into the window")?;
        let gpu = Gpu::with_instance(instance, Some(&surface))?;
        let size = window.inner_size();
        let caps = surface.get_capabilities(&gpu.adapter);
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| f.is_srgb())
            .or_else(|| caps.formats.first().copied())
            .context("the window offers no texture format")?;
        let mut config = surface
            .get_default_config(&gpu.adapter, size.width.max(1), size.height.max(1))
            .context("the window cannot be configured")?;
        config.format = format;
        config.usage = wgpu::TextureUsages::RENDER_ATTACHMENT;
        surface.configure(&gpu.device, &config);
        let renderer = Renderer::new(&gpu, format);
        let egui_renderer =
            egui_wgpu::Renderer::new(&gpu.device, format, egui_wgpu::RendererOptions::default());
        let egui_state = egui_winit::State::new(
            self.egui_ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(gpu.device.limits().max_texture_dimension_2d as usize),
        );
        eprintln!("viewer: {} on {}", self.scene.label, gpu.describe());
        self.gfx = Some(Gfx {
            window,
            surface,
            config,
            gpu,
            renderer,
            egui_renderer,
            egui_state,
        });
        Ok(())
    }

    fn size(&self) -> Vec2 {
        self.gfx.as_ref().map_or(Vec2::ONE, |g| {
            Vec2::new(g.config.width as f32, g.config.height as f32)
        })
    }

    fn forward(&self) -> Vec3 {
        (self.camera.target - self.camera.eye()).normalize()
    }

    /// Mouse button pressed over the 3-D view.
    fn press(&mut self, button: MouseButton) {
        let Some(px) = self.cursor else { return };
        match button {
            MouseButton::Left => {
                let (o, d) = self.camera.ray(px, self.size());
                let hit = self.picker.pick(o, d);
                let world = &mut self.scene.app.world;
                let found = hit.and_then(|h| {
                    let mut q = world.query::<(
                        engine::bevy_ecs::entity::Entity,
                        &ShadowObject,
                        Option<&Draggable>,
                    )>();
                    q.iter(world)
                        .find(|(_, o, _)| o.0 == h.object)
                        .map(|(e, _, dr)| (h, e, dr.is_some()))
                });
                match found {
                    Some((h, e, true)) => {
                        let start = world
                            .get::<Transform>(e)
                            .map_or(DVec3::ZERO, |t| t.translation);
                        let name = self.scene.scene().object(h.object).name.clone();
                        self.scene.app.send(DragStart(e));
                        self.log(&format!("grab {name}"));
                        self.grab = Some(Grab {
                            entity: e,
                            object: h.object,
                            name,
                            plane: DragPlane {
                                grab: h.point,
                                vertical: self.shift,
                            },
                            start,
                        });
                    }
                    Some((h, _, false)) => {
                        self.message = Some(format!(
                            "'{}' is static",
                            self.scene.scene().object(h.object).name
                        ));
                        self.orbiting = true;
                    }
                    None => self.orbiting = true,
                }
            }
            MouseButton::Right | MouseButton::Middle => self.panning = true,
            _ => {}
        }
    }

    fn release(&mut self, button: MouseButton) {
        match button {
            MouseButton::Left => {
                self.orbiting = false;
                if let Some(g) = self.grab.take() {
                    self.scene.app.send(DragEnd(g.entity));
                    self.pending_release = true;
                    self.log(&format!("release {}", g.name));
                }
            }
            MouseButton::Right | MouseButton::Middle => self.panning = false,
            _ => {}
        }
    }

    fn moved(&mut self, to: Vec2) {
        let from = self.cursor.replace(to);
        let d = from.map_or(Vec2::ZERO, |f| to - f);
        if let Some(g) = &self.grab {
            let (o, dir) = self.camera.ray(to, self.size());
            if let Some(off) = g.plane.offset(o, dir, self.forward()) {
                let t = g.start + off.as_dvec3();
                if let Some(mut tr) = self.scene.app.world.get_mut::<Transform>(g.entity)
                    && tr.translation != t
                {
                    tr.translation = t;
                }
            }
        } else if self.orbiting {
            self.camera.orbit(d);
        } else if self.panning {
            let h = self.size().y;
            self.camera.pan(d, h);
        }
    }

    /// Applies the light sliders.
    fn apply_light(&mut self) {
        let b = &self.scene.base_light;
        let n = b.vertices.len() as f64;
        let c = b.vertices.iter().copied().sum::<DVec3>() / n;
        let off = DVec3::from_array(self.light_offset);
        let light = LightDesc {
            vertices: b
                .vertices
                .iter()
                .map(|&v| c + self.light_scale * (v - c) + off)
                .collect(),
            ..b.clone()
        };
        let world = &mut self.scene.app.world;
        let mut q = world.query::<&mut AreaLight>();
        for mut l in q.iter_mut(world) {
            if l.0 != light {
                l.0 = light.clone();
            }
        }
    }

    fn load(&mut self, arg: &str) {
        match Loaded::load(arg) {
            Ok(s) => {
                self.camera = crate::render::default_camera(s.scene());
                self.picker = Picker::new(s.scene());
                self.scene = s;
                self.grab = None;
                self.light_scale = 1.0;
                self.light_offset = [0.0; 3];
                self.error = None;
                self.message = Some(format!("loaded {}", self.scene.label));
                if let Some(g) = &mut self.gfx {
                    g.renderer.reference_irradiance = None;
                    g.window
                        .set_title(&format!("shadow_dm: {}", self.scene.label));
                }
                // Every face is uploaded afresh.
                self.scene.app.world.resource_mut::<VertexBuffers>().dirty =
                    (0..self.scene.scene().faces().len() as u32)
                        .map(shadow_dm::FaceId)
                        .collect();
                self.counts = self.scene.counts();
            }
            Err(e) => self.error = Some(format!("{arg}: {e:#}")),
        }
    }

    fn ui(&mut self, ui: &mut egui::Ui) {
        egui::Panel::left("panel")
            .resizable(false)
            .default_size(300.0)
            .show(ui, |ui| {
                ui.heading("shadow_dm viewer");
                ui.label(&self.scene.label);
                if let Some(e) = &self.error {
                    ui.colored_label(egui::Color32::from_rgb(255, 90, 90), e);
                }
                if let Some(m) = &self.message {
                    ui.label(m);
                }
                ui.separator();
                let current = self.scene.label.clone();
                egui::ComboBox::from_id_salt("scene")
                    .selected_text("open a scene…")
                    .show_ui(ui, |ui| {
                        for f in &self.files {
                            let name = f.file_name().map_or(String::new(), |n| n.to_string_lossy().into_owned());
                            if ui.selectable_label(current.ends_with(&name), &name).clicked() {
                                self.load_request = Some(f.to_string_lossy().into_owned());
                            }
                        }
                    });
                ui.separator();
                ui.label("light");
                let mut changed = false;
                changed |= ui
                    .add(egui::Slider::new(&mut self.light_scale, 0.1..=2.0).text("size"))
                    .changed();
                for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                    changed |= ui
                        .add(egui::Slider::new(&mut self.light_offset[k], -3.0..=3.0).text(*axis))
                        .changed();
                }
                if changed {
                    self.apply_light();
                }
                ui.separator();
                ui.label("overlays");
                ui.checkbox(&mut self.overlays.edges, "DM edges by kind");
                ui.checkbox(&mut self.overlays.cells, "cells: lit / penumbra / umbra");
                ui.checkbox(&mut self.overlays.refinement, "refinement vertices");
                ui.checkbox(&mut self.overlays.drag_shadow, "dragged object's extremal shadow");
                ui.separator();
                let l = &self.last;
                ui.label(format!(
                    "last frame {:.1} ms: shadow {:.1}, upload {:.1}, draw {:.1}",
                    l.total_ms, l.shadow_ms, l.upload_ms, l.render_ms
                ));
                let u = &self.last_update;
                let p = &u.phases;
                let ms = |d: Duration| d.as_secs_f64() * 1e3;
                ui.label(format!(
                    "last shadow update {:.2} ms: {} vertices re-lit, {} receivers rebuilt, {} faces uploaded",
                    u.shadow_ms, u.relit, u.rebuilt, u.faces_uploaded
                ));
                ui.label(format!(
                    "its phases (ms): volumes {:.2}, trees {:.2}, merge {:.2}, mesh {:.2}, illuminate {:.2}, refine {:.2}",
                    ms(p.make_svs),
                    ms(p.single_dm),
                    ms(p.merge_dms),
                    ms(p.mesh),
                    ms(p.illuminate),
                    ms(p.refine)
                ));
                let pts: Vec<[f64; 2]> = self
                    .history
                    .iter()
                    .enumerate()
                    .map(|(i, (t, _))| [i as f64, *t])
                    .collect();
                let shadow: Vec<[f64; 2]> = self
                    .history
                    .iter()
                    .enumerate()
                    .map(|(i, (_, s))| [i as f64, *s])
                    .collect();
                egui_plot::Plot::new("frame times")
                    .height(110.0)
                    .include_y(0.0)
                    .allow_drag(false)
                    .allow_zoom(false)
                    .allow_scroll(false)
                    .legend(egui_plot::Legend::default())
                    .show(ui, |p| {
                        p.line(egui_plot::Line::new("frame ms", pts));
                        p.line(egui_plot::Line::new("shadow ms", shadow));
                    });
                let c = &self.counts;
                let scene = self.scene.scene();
                ui.label(format!(
                    "{} faces, {} receivers, {} cells",
                    scene.faces().len(),
                    c.receivers,
                    c.cells
                ));
                ui.label(format!(
                    "{} DM + {} refinement vertices, {} triangles",
                    c.dm_vertices, c.refinement_vertices, c.triangles
                ));
                ui.separator();
                if ui.button("screenshot (F12)").clicked() {
                    self.screenshot_request = true;
                }
                ui.small("left drag: orbit, or drag an object along the floor (Shift: up and down); right drag: pan; wheel: zoom; R: reset view");
            });
    }

    fn redraw(&mut self) {
        let t0 = Instant::now();
        if let Some(arg) = self.load_request.take() {
            self.load(&arg);
        }
        self.scene.app.frame();
        let shadow_ms = t0.elapsed().as_secs_f64() * 1e3;
        let frame = self.scene.app.world.resource::<ShadowFrame>().clone();
        if !frame.rejected.is_empty() {
            self.error = Some(frame.rejected.join("; "));
        }
        if !frame.updates.is_empty() {
            self.counts = self.scene.counts();
        }
        if self.pending_release && self.grab.is_none() {
            // The release frame ran: the objects stand where they were dropped.
            self.picker = Picker::new(self.scene.scene());
            self.pending_release = false;
        }
        let mut phases = shadow_dm::dm::PhaseTimes::default();
        for u in &frame.updates {
            phases.make_svs += u.times.make_svs;
            phases.single_dm += u.times.single_dm;
            phases.merge_dms += u.times.merge_dms;
            phases.mesh += u.times.mesh;
            phases.illuminate += u.times.illuminate;
            phases.refine += u.times.refine;
        }
        let Some(mut gfx) = self.gfx.take() else {
            return;
        };
        let t1 = Instant::now();
        let dirty = self
            .scene
            .app
            .world
            .resource_mut::<VertexBuffers>()
            .take_dirty();
        let dragged = self.grab.as_ref().map(|g| g.object);
        let st = {
            let sw = self.scene.app.world.resource::<ShadowWorld>();
            let view = SceneView {
                scene: &sw.scene,
                dm: &sw.dm,
                buffers: self.scene.app.world.resource::<VertexBuffers>(),
                dragged,
            };
            gfx.renderer.sync(&gfx.gpu, &view, &dirty, &self.overlays)
        };
        let upload_ms = t1.elapsed().as_secs_f64() * 1e3;

        let t2 = Instant::now();
        let raw = gfx.egui_state.take_egui_input(&gfx.window);
        let ctx = self.egui_ctx.clone();
        let mut out = ctx.run_ui(raw, |ui| self.ui(ui));
        gfx.egui_state
            .handle_platform_output(&gfx.window, out.platform_output);
        let jobs = self.egui_ctx.tessellate(out.shapes, out.pixels_per_point);
        for (id, deltas) in out.textures_delta.set.drain() {
            for delta in &deltas {
                gfx.egui_renderer
                    .update_texture(&gfx.gpu.device, &gfx.gpu.queue, id, delta);
            }
        }
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [gfx.config.width, gfx.config.height],
            pixels_per_point: out.pixels_per_point,
        };
        let surface_tex = match gfx.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => Some(t),
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                gfx.surface.configure(&gfx.gpu.device, &gfx.config);
                None
            }
            _ => None,
        };
        if let Some(tex) = surface_tex {
            let view = tex.texture.create_view(&Default::default());
            self.draw_into(&mut gfx, &view, &jobs, &screen);
            gfx.gpu.queue.present(tex);
        }
        if std::mem::take(&mut self.screenshot_request) {
            self.screenshot(&mut gfx, &jobs, &screen);
        }
        for id in out.textures_delta.free.drain() {
            gfx.egui_renderer.free_texture(&id);
        }
        let render_ms = t2.elapsed().as_secs_f64() * 1e3;
        let total_ms = t0.elapsed().as_secs_f64() * 1e3;
        self.last = FrameInfo {
            shadow_ms,
            upload_ms,
            render_ms,
            total_ms,
            relit: frame.vertices_relit(),
            rebuilt: frame.updates.iter().map(|u| u.receivers_rebuilt).sum(),
            faces_uploaded: st.faces_uploaded,
            phases,
        };
        if !frame.updates.is_empty() {
            self.last_update = self.last.clone();
        }
        self.history.push_back((total_ms, shadow_ms));
        while self.history.len() > 240 {
            self.history.pop_front();
        }
        if !self.ready {
            self.ready = true;
            let c = self.camera;
            self.log(&format!(
                "ready {}x{} camera {},{},{},{},{},{}",
                gfx.config.width,
                gfx.config.height,
                c.yaw.to_degrees(),
                c.pitch.to_degrees(),
                c.distance,
                c.target.x,
                c.target.y,
                c.target.z
            ));
        }
        let mut again = self.pending_release
            || out
                .viewport_output
                .values()
                .any(|v| v.repaint_delay.is_zero());
        if let Some(n) = self.args.frames {
            self.timed.push(total_ms);
            if self.timed.len() > n {
                let mut v = self.timed[1..].to_vec();
                v.sort_by(f64::total_cmp);
                let q = |f: f64| v[((v.len() - 1) as f64 * f) as usize];
                println!(
                    "{} frames of {}x{} on {}: median {:.2} ms, p95 {:.2} ms, max {:.2} ms",
                    v.len(),
                    gfx.config.width,
                    gfx.config.height,
                    gfx.gpu.describe(),
                    q(0.5),
                    q(0.95),
                    v[v.len() - 1]
                );
                self.exit = true;
            } else {
                self.camera.orbit(Vec2::new(1.0, 0.0));
                again = true;
            }
        }
        if again {
            gfx.window.request_redraw();
        }
        self.gfx = Some(gfx);
    }

    fn draw_into(
        &mut self,
        gfx: &mut Gfx,
        view: &wgpu::TextureView,
        jobs: &[egui::ClippedPrimitive],
        screen: &egui_wgpu::ScreenDescriptor,
    ) {
        let mut enc = gfx
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            });
        let size = (gfx.config.width, gfx.config.height);
        gfx.renderer
            .draw(&gfx.gpu, &mut enc, view, size, &self.camera);
        let cmds = gfx.egui_renderer.update_buffers(
            &gfx.gpu.device,
            &gfx.gpu.queue,
            &mut enc,
            jobs,
            screen,
        );
        {
            let pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("egui"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            let mut pass = pass.forget_lifetime();
            gfx.egui_renderer.render(&mut pass, jobs, screen);
        }
        gfx.gpu.queue.submit(cmds.into_iter().chain([enc.finish()]));
    }

    /// The whole window (scene and panel) drawn again into a texture and saved as a PNG.
    fn screenshot(
        &mut self,
        gfx: &mut Gfx,
        jobs: &[egui::ClippedPrimitive],
        screen: &egui_wgpu::ScreenDescriptor,
    ) {
        let (w, h) = (gfx.config.width, gfx.config.height);
        let tex = engine::render::target_texture(&gfx.gpu, w, h, gfx.config.format);
        let view = tex.create_view(&Default::default());
        self.draw_into(gfx, &view, jobs, screen);
        let enc = gfx
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("readback"),
            });
        let res = read_texture(&gfx.gpu, enc, &tex, w, h)
            .map_err(anyhow::Error::from)
            .and_then(|img| {
                std::fs::create_dir_all(&self.args.screenshot_dir).with_context(|| {
                    format!("{}: cannot create", self.args.screenshot_dir.display())
                })?;
                let stem = Path::new(&self.scene.label)
                    .file_stem()
                    .map_or("scene".to_string(), |s| {
                        s.to_string_lossy().replace(' ', "_")
                    });
                let p = self
                    .args
                    .screenshot_dir
                    .join(format!("{stem}-{:03}.png", self.shots));
                img.save_png(&p)
                    .with_context(|| format!("{}: cannot write", p.display()))?;
                Ok(p)
            });
        match res {
            Ok(p) => {
                self.shots += 1;
                self.message = Some(format!("saved {}", p.display()));
                self.log(&format!("screenshot {}", p.display()));
            }
            Err(e) => self.error = Some(format!("screenshot: {e:#}")),
        }
    }
}

impl ApplicationHandler for Viewer {
    fn resumed(&mut self, el: &ActiveEventLoop) {
        if self.gfx.is_some() {
            return;
        }
        if let Err(e) = self.init_gfx(el) {
            self.fatal = Some(e);
            el.exit();
            return;
        }
        if let Some(g) = &self.gfx {
            g.window.request_redraw();
        }
    }

    fn window_event(&mut self, el: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(gfx) = self.gfx.as_mut() else { return };
        let resp = gfx.egui_state.on_window_event(&gfx.window, &event);
        let over_ui =
            self.egui_ctx.is_pointer_over_egui() || self.egui_ctx.egui_wants_pointer_input();
        let window = gfx.window.clone();
        let mut redraw = resp.repaint;
        match event {
            WindowEvent::CloseRequested => el.exit(),
            WindowEvent::Resized(s) => {
                gfx.config.width = s.width.max(1);
                gfx.config.height = s.height.max(1);
                gfx.surface.configure(&gfx.gpu.device, &gfx.config);
                redraw = true;
            }
            WindowEvent::RedrawRequested => {
                self.redraw();
                if self.exit {
                    el.exit();
                }
                return;
            }
            WindowEvent::ModifiersChanged(m) => self.shift = m.state().shift_key(),
            WindowEvent::CursorMoved { position, .. } => {
                let p = Vec2::new(position.x as f32, position.y as f32);
                let busy = self.grab.is_some() || self.orbiting || self.panning;
                self.moved(p);
                redraw |= busy;
            }
            WindowEvent::MouseInput { state, button, .. } => {
                match state {
                    ElementState::Pressed if !resp.consumed && !over_ui => self.press(button),
                    ElementState::Released => self.release(button),
                    _ => {}
                }
                redraw = true;
            }
            WindowEvent::MouseWheel { delta, .. } if !resp.consumed && !over_ui => {
                let steps = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                self.camera.zoom(steps);
                redraw = true;
            }
            WindowEvent::KeyboardInput { event, .. }
                if event.state == ElementState::Pressed && !resp.consumed =>
            {
                match event.logical_key {
                    Key::Named(NamedKey::F12) => self.screenshot_request = true,
                    Key::Named(NamedKey::Escape) => el.exit(),
                    Key::Character(ref c) if c.as_str() == "r" => {
                        self.camera = crate::render::default_camera(self.scene.scene());
                    }
                    _ => {}
                }
                redraw = true;
            }
            _ => {}
        }
        if redraw {
            window.request_redraw();
        }
    }
}
