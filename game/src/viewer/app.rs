//! The viewer's application: its state, the window and GPU, loading scenes, drawing frames,
//! screenshots, and winit's event loop.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use anyhow::{Context, Result};
use engine::prelude::{
    AreaLight, Completion, LightIndex, ShadowApp, ShadowBudget, ShadowFrame, ShadowWorld,
    VertexBuffers,
};
use engine::render::{Gpu, Renderer, SceneView, read_texture};
use engine::view::{Camera, Overlays, Picker};
use glam::{DVec3, Vec2};
use shadow_dm::{DmOptions, LightDesc};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseScrollDelta, WindowEvent};
use winit::event_loop::ActiveEventLoop;
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

use super::ViewArgs;
use super::input::Grab;
use super::panel::FrameInfo;
use crate::common;

/// A scene in the ECS, with what the viewer needs to know of it.
pub(super) struct ViewerScene {
    pub(super) app: ShadowApp,
    pub(super) label: String,
    /// The scene's lights as loaded (what the light sliders scale and move).
    pub(super) base_lights: Vec<LightDesc>,
}

impl ViewerScene {
    pub(super) fn load(arg: &str) -> Result<ViewerScene> {
        let l = common::load(arg)?;
        let base_lights = (0..l.scene.lights().len())
            .map(|i| l.scene.light_desc(i))
            .collect();
        let mut app = ShadowApp::new(l.scene, DmOptions::default());
        // Releases and light changes complete off the frame (the frame waits at most 2 ms for
        // them); drag frames too, the newest completed one shown, never waited for.
        let budget = ShadowBudget::new(2.0, Completion::WhenDone).expect("a valid budget");
        app.world.insert_resource(budget.with_drag_lag(1));
        app.frame();
        Ok(ViewerScene {
            app,
            label: l.label,
            base_lights,
        })
    }

    pub(super) fn scene(&self) -> &shadow_dm::Scene {
        &self.app.world.resource::<ShadowWorld>().scene
    }

    pub(super) fn counts(&self) -> shadow_dm::MeshCounts {
        self.app.world.resource::<ShadowWorld>().dm.counts()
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

pub(super) struct Gfx {
    pub(super) window: Arc<Window>,
    pub(super) surface: wgpu::Surface<'static>,
    pub(super) config: wgpu::SurfaceConfiguration,
    pub(super) gpu: Gpu,
    pub(super) renderer: Renderer,
    pub(super) egui_renderer: egui_wgpu::Renderer,
    pub(super) egui_state: egui_winit::State,
}

pub(super) struct Viewer {
    pub(super) args: ViewArgs,
    pub(super) scene: ViewerScene,
    pub(super) gfx: Option<Gfx>,
    pub(super) egui_ctx: egui::Context,
    pub(super) camera: Camera,
    pub(super) picker: Picker,
    pub(super) grab: Option<Grab>,
    pub(super) pending_release: bool,
    /// Work under way off the frame after the last frame (a release, a light change).
    pub(super) pending: Option<engine::shadow::pending::PendingInfo>,
    /// How many frames behind its object the last shadows shown were (a drag frame off the
    /// frame: the frames from its start to its swap).
    pub(super) lag: Option<u32>,
    pub(super) orbiting: bool,
    pub(super) panning: bool,
    pub(super) cursor: Option<Vec2>,
    pub(super) shift: bool,
    pub(super) overlays: Overlays,
    pub(super) light_scale: f64,
    pub(super) light_offset: [f64; 3],
    /// Which light the sliders move (`None`: every light, each about its own centre).
    pub(super) light_choice: Option<usize>,
    pub(super) error: Option<String>,
    pub(super) message: Option<String>,
    pub(super) files: Vec<PathBuf>,
    pub(super) load_request: Option<String>,
    pub(super) screenshot_request: bool,
    pub(super) shots: u32,
    pub(super) history: VecDeque<(f64, f64)>,
    pub(super) last: FrameInfo,
    /// The last frame in which the shadows changed.
    pub(super) last_update: FrameInfo,
    pub(super) counts: shadow_dm::MeshCounts,
    pub(super) fatal: Option<anyhow::Error>,
    pub(super) ready: bool,
    /// Frame times of a `--frames` run.
    pub(super) timed: Vec<f64>,
    pub(super) exit: bool,
}

impl Viewer {
    pub(super) fn new(args: ViewArgs, scene: ViewerScene) -> Viewer {
        let camera = crate::common::default_camera(scene.scene());
        let picker = Picker::new(scene.scene());
        let counts = scene.counts();
        let overlays = crate::args::overlays(&args.overlay);
        Viewer {
            args,
            scene,
            gfx: None,
            egui_ctx: egui::Context::default(),
            camera,
            picker,
            grab: None,
            pending_release: false,
            pending: None,
            lag: None,
            orbiting: false,
            panning: false,
            cursor: None,
            shift: false,
            overlays,
            light_scale: 1.0,
            light_offset: [0.0; 3],
            light_choice: None,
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

    pub(super) fn log(&self, line: &str) {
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

    /// Applies the light sliders to the chosen light (or every light).
    pub(super) fn apply_light(&mut self) {
        let off = DVec3::from_array(self.light_offset);
        let (scale, choice) = (self.light_scale, self.light_choice);
        let bases = &self.scene.base_lights;
        let world = &mut self.scene.app.world;
        let mut q = world.query::<(&mut AreaLight, &LightIndex)>();
        for (mut l, &LightIndex(i)) in q.iter_mut(world) {
            if choice.is_some_and(|k| k != i) {
                continue;
            }
            let b = &bases[i];
            let c = b.vertices.iter().copied().sum::<DVec3>() / b.vertices.len() as f64;
            let light = LightDesc {
                vertices: b
                    .vertices
                    .iter()
                    .map(|&v| c + scale * (v - c) + off)
                    .collect(),
                ..b.clone()
            };
            if l.0 != light {
                l.0 = light;
            }
        }
    }

    fn load(&mut self, arg: &str) {
        match ViewerScene::load(arg) {
            Ok(s) => {
                self.camera = crate::common::default_camera(s.scene());
                self.picker = Picker::new(s.scene());
                self.scene = s;
                self.grab = None;
                self.light_scale = 1.0;
                self.light_offset = [0.0; 3];
                self.light_choice = None;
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
        let mut phases = shadow_dm::PhaseTimes::default();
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
        // Work under way off the frame is polled every frame until it is swapped in.
        self.pending = frame.pending;
        if let Some(s) = frame.shown.last() {
            self.lag = Some(s.frames_ago);
        }
        let mut again = self.pending_release
            || frame.pending.is_some()
            || out
                .viewport_output
                .values()
                .any(|v| v.repaint_delay.is_zero());
        if let Some(n) = self.args.frames {
            self.timed.push(total_ms);
            if self.timed.len() > n {
                let mut v = self.timed[1..].to_vec();
                v.sort_by(f64::total_cmp);
                let q = |f: f64| engine::replay::percentile(&v, f);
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
                        self.camera = crate::common::default_camera(self.scene.scene());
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
