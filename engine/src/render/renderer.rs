//! The renderer: the receivers from the shadow system's vertex buffers, the light, the
//! overlays, drawn into any texture view.

use glam::Vec3;
use shadow_dm::{DiscontinuityMesh, FaceId, ObjectId, Scene};
use wgpu::util::DeviceExt;

use crate::shadow::components::VertexBuffers;
use crate::view::{Camera, OverlayGeometry, Overlays};

use super::{
    Gpu, Image, RenderError, begin_cleared_pass, read_texture, target_texture, uniform_layout,
};

/// What the renderer draws: the scene, its mesh, the vertex buffers and the object being
/// dragged (for its overlay).
#[derive(Clone, Copy)]
pub struct SceneView<'a> {
    /// The scene as it is now.
    pub scene: &'a Scene,
    /// Its mesh.
    pub dm: &'a DiscontinuityMesh,
    /// The vertex buffers.
    pub buffers: &'a VertexBuffers,
    /// The object being dragged, if any.
    pub dragged: Option<ObjectId>,
}

/// What one [`Renderer::sync`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SyncStats {
    /// Faces whose buffers were uploaded.
    pub faces_uploaded: usize,
    /// Bytes uploaded.
    pub bytes: usize,
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct SurfaceVertex {
    pos: [f32; 3],
    albedo: [f32; 3],
    irradiance: f32,
    emit: f32,
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct ColorVertex {
    pos: [f32; 3],
    color: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Uniforms {
    view_proj: [[f32; 4]; 4],
    params: [f32; 4],
}

struct GpuMesh {
    vertices: wgpu::Buffer,
    indices: Option<wgpu::Buffer>,
    count: u32,
}

/// Background colour (linear).
const BACKGROUND: wgpu::Color = wgpu::Color {
    r: 0.012,
    g: 0.014,
    b: 0.02,
    a: 1.0,
};

/// Draws scenes; keeps one GPU buffer per face, rewritten only when the face changes.
pub struct Renderer {
    format: wgpu::TextureFormat,
    surface_pipeline: wgpu::RenderPipeline,
    line_pipeline: wgpu::RenderPipeline,
    tint_pipeline: wgpu::RenderPipeline,
    uniforms: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    faces: Vec<Option<GpuMesh>>,
    lines: Vec<Option<GpuMesh>>,
    tints: Vec<Option<GpuMesh>>,
    light: Option<GpuMesh>,
    light_outline: Option<GpuMesh>,
    /// Per face: a point and the normal of its plane (overlays of faces turned away from the
    /// camera are not drawn, as their faces are culled).
    planes: Vec<(Vec3, Vec3)>,
    depth: Option<(wgpu::Texture, wgpu::TextureView, u32, u32)>,
    overlays: Overlays,
    overlay_dragged: Option<ObjectId>,
    /// Irradiance shown as full white on a white surface (set from the scene at the first
    /// sync; `None` until then).
    pub reference_irradiance: Option<f64>,
    /// Ambient term, as a fraction of the reference irradiance.
    pub ambient: f32,
}

const DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

impl Renderer {
    /// A renderer drawing into textures of `format`.
    pub fn new(gpu: &Gpu, format: wgpu::TextureFormat) -> Renderer {
        let device = &gpu.device;
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("shadow shader"),
            source: wgpu::ShaderSource::Wgsl(include_str!("shader.wgsl").into()),
        });
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("uniforms"),
            size: std::mem::size_of::<Uniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let (bind_group, pipeline_layout) = uniform_layout(
            device,
            &uniforms,
            wgpu::ShaderStages::VERTEX_FRAGMENT,
            "shadow",
        );
        let surface_attrs =
            wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32, 3 => Float32];
        let color_attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4];
        let make = |label: &str,
                    vs: &str,
                    fs: &str,
                    stride: usize,
                    attrs: &[wgpu::VertexAttribute],
                    topology: wgpu::PrimitiveTopology,
                    cull: Option<wgpu::Face>,
                    blend: bool,
                    depth_write: bool| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &shader,
                    entry_point: Some(vs),
                    compilation_options: Default::default(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: stride as u64,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: attrs,
                    })],
                },
                primitive: wgpu::PrimitiveState {
                    topology,
                    front_face: wgpu::FrontFace::Ccw,
                    cull_mode: cull,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH,
                    depth_write_enabled: Some(depth_write),
                    depth_compare: Some(wgpu::CompareFunction::LessEqual),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &shader,
                    entry_point: Some(fs),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format,
                        blend: blend.then_some(wgpu::BlendState::ALPHA_BLENDING),
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let surface_pipeline = make(
            "surfaces",
            "vs_surface",
            "fs_surface",
            std::mem::size_of::<SurfaceVertex>(),
            &surface_attrs,
            wgpu::PrimitiveTopology::TriangleList,
            Some(wgpu::Face::Back),
            false,
            true,
        );
        let line_pipeline = make(
            "overlay lines",
            "vs_color",
            "fs_color",
            std::mem::size_of::<ColorVertex>(),
            &color_attrs,
            wgpu::PrimitiveTopology::LineList,
            None,
            true,
            false,
        );
        let tint_pipeline = make(
            "overlay cells",
            "vs_color",
            "fs_color",
            std::mem::size_of::<ColorVertex>(),
            &color_attrs,
            wgpu::PrimitiveTopology::TriangleList,
            Some(wgpu::Face::Back),
            true,
            false,
        );
        Renderer {
            format,
            surface_pipeline,
            line_pipeline,
            tint_pipeline,
            uniforms,
            bind_group,
            faces: Vec::new(),
            lines: Vec::new(),
            tints: Vec::new(),
            light: None,
            light_outline: None,
            planes: Vec::new(),
            depth: None,
            overlays: Overlays::default(),
            overlay_dragged: None,
            reference_irradiance: None,
            ambient: 0.03,
        }
    }

    /// The texture format it draws into.
    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// Uploads the buffers of the faces in `dirty` (and everything at the first call or when
    /// the scene grew), the light, and the overlays that `overlays` asks for.
    pub fn sync(
        &mut self,
        gpu: &Gpu,
        v: &SceneView<'_>,
        dirty: &[FaceId],
        overlays: &Overlays,
    ) -> SyncStats {
        let n = v.scene.faces().len();
        let mut todo: Vec<FaceId> = dirty.to_vec();
        if self.faces.len() != n {
            self.faces.clear();
            self.faces.resize_with(n, || None);
            todo = (0..n as u32).map(FaceId).collect();
        }
        if self.reference_irradiance.is_none() {
            self.reference_irradiance = Some(reference_irradiance(v.buffers));
        }
        let mut st = SyncStats::default();
        for &f in &todo {
            let i = f.0 as usize;
            self.faces[i] = v.buffers.face(f).and_then(|m| {
                let albedo = m.albedo.map(|a| a as f32);
                let verts: Vec<SurfaceVertex> = m
                    .positions
                    .iter()
                    .zip(&m.irradiance)
                    .map(|(p, &e)| SurfaceVertex {
                        pos: *p,
                        albedo,
                        irradiance: e,
                        emit: 0.0,
                    })
                    .collect();
                st.faces_uploaded += 1;
                st.bytes +=
                    verts.len() * std::mem::size_of::<SurfaceVertex>() + m.indices.len() * 4;
                upload(gpu, &verts, Some(&m.indices))
            });
        }
        // The lights (they may have moved): fans facing along their normals, and their
        // outlines, seen from behind too.
        let (mut verts, mut idx, mut outline) = (Vec::new(), Vec::new(), Vec::new());
        for light in v.scene.lights() {
            light_fan(light, &mut verts, &mut idx, &mut outline);
        }
        self.light = upload(gpu, &verts, Some(&idx));
        self.light_outline = upload(gpu, &outline, None);
        self.planes = v
            .scene
            .faces()
            .iter()
            .map(|f| (f.vertices[0].as_vec3(), f.plane.normal.as_vec3()))
            .collect();

        // Overlays: all of them again when the choice or the dragged object changed.
        let all = self.lines.len() != n
            || self.overlays != *overlays
            || (overlays.drag_shadow && self.overlay_dragged != v.dragged);
        if all {
            self.lines.clear();
            self.lines.resize_with(n, || None);
            self.tints.clear();
            self.tints.resize_with(n, || None);
            self.overlays = *overlays;
            self.overlay_dragged = v.dragged;
        }
        if overlays.any() {
            let (lo, hi) = v.scene.bounds();
            let lift = (2e-4 * (hi - lo).length()) as f32;
            let faces: Vec<FaceId> = if all {
                (0..n as u32).map(FaceId).collect()
            } else {
                todo.clone()
            };
            for f in faces {
                let i = f.0 as usize;
                let g = v
                    .dm
                    .receiver(f)
                    .map(|r| OverlayGeometry::of_receiver(v.scene, r, overlays, v.dragged, lift))
                    .unwrap_or_default();
                let conv = |xs: &[([f32; 3], [f32; 4])]| -> Vec<ColorVertex> {
                    xs.iter()
                        .map(|&(pos, color)| ColorVertex { pos, color })
                        .collect()
                };
                self.lines[i] = upload(gpu, &conv(&g.lines), None);
                self.tints[i] = upload(gpu, &conv(&g.triangles), None);
            }
        }
        st
    }

    /// Draws the scene as last synced, seen by `camera`, into `target` (of `size` pixels),
    /// clearing it first. Records into `encoder`; the caller submits.
    pub fn draw(
        &mut self,
        gpu: &Gpu,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        size: (u32, u32),
        camera: &Camera,
    ) {
        let (w, h) = (size.0.max(1), size.1.max(1));
        if !matches!(&self.depth, Some((_, _, dw, dh)) if *dw == w && *dh == h) {
            let tex = gpu.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("depth"),
                size: wgpu::Extent3d {
                    width: w,
                    height: h,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: DEPTH,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            });
            let view = tex.create_view(&Default::default());
            self.depth = Some((tex, view, w, h));
        }
        let e_ref = self.reference_irradiance.unwrap_or(1.0).max(1e-30);
        let u = Uniforms {
            view_proj: camera.view_proj(w as f32 / h as f32).to_cols_array_2d(),
            params: [
                (1.0 / e_ref) as f32,
                self.ambient,
                if self.format.is_srgb() { 0.0 } else { 1.0 },
                0.0,
            ],
        };
        gpu.queue
            .write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&u));
        let depth_view = &self.depth.as_ref().expect("made above").1;
        let mut pass = begin_cleared_pass(encoder, "scene", target, BACKGROUND, depth_view);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_pipeline(&self.surface_pipeline);
        for m in self.faces.iter().flatten().chain(self.light.as_ref()) {
            draw_mesh(&mut pass, m);
        }
        let eye = camera.eye();
        let planes = &self.planes;
        let facing = |i: usize| planes.get(i).is_none_or(|(p, n)| n.dot(eye - *p) > 0.0);
        if self.overlays.cells {
            pass.set_pipeline(&self.tint_pipeline);
            for (i, m) in self.tints.iter().enumerate() {
                if let Some(m) = m.as_ref().filter(|_| facing(i)) {
                    draw_mesh(&mut pass, m);
                }
            }
        }
        pass.set_pipeline(&self.line_pipeline);
        if self.overlays.edges || self.overlays.refinement || self.overlays.drag_shadow {
            for (i, m) in self.lines.iter().enumerate() {
                if let Some(m) = m.as_ref().filter(|_| facing(i)) {
                    draw_mesh(&mut pass, m);
                }
            }
        }
        if let Some(m) = &self.light_outline {
            draw_mesh(&mut pass, m);
        }
    }
}

fn draw_mesh(pass: &mut wgpu::RenderPass<'_>, m: &GpuMesh) {
    pass.set_vertex_buffer(0, m.vertices.slice(..));
    match &m.indices {
        Some(ib) => {
            pass.set_index_buffer(ib.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..m.count, 0, 0..1);
        }
        None => pass.draw(0..m.count, 0..1),
    }
}

fn upload<T: bytemuck::Pod>(gpu: &Gpu, verts: &[T], indices: Option<&[u32]>) -> Option<GpuMesh> {
    let count = indices.map_or(verts.len(), <[u32]>::len) as u32;
    if count == 0 {
        return None;
    }
    let vertices = gpu
        .device
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("vertices"),
            contents: bytemuck::cast_slice(verts),
            usage: wgpu::BufferUsages::VERTEX,
        });
    let indices = indices.map(|ix| {
        gpu.device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("indices"),
                contents: bytemuck::cast_slice(ix),
                usage: wgpu::BufferUsages::INDEX,
            })
    });
    Some(GpuMesh {
        vertices,
        indices,
        count,
    })
}

/// Appends `light` as a fan facing along its normal (`verts`, `idx`) and its outline.
fn light_fan(
    light: &shadow_dm::AreaLight,
    verts: &mut Vec<SurfaceVertex>,
    idx: &mut Vec<u32>,
    outline: &mut Vec<ColorVertex>,
) {
    let c = light.color.map(|x| x as f32);
    let normal = light.plane.normal.as_vec3();
    let mut pts: Vec<Vec3> = light.vertices.iter().map(|p| p.as_vec3()).collect();
    let area: Vec3 = (1..pts.len().saturating_sub(1))
        .map(|k| (pts[k] - pts[0]).cross(pts[k + 1] - pts[0]))
        .sum();
    if area.dot(normal) < 0.0 {
        pts.reverse();
    }
    let first = verts.len() as u32;
    verts.extend(pts.iter().map(|p| SurfaceVertex {
        pos: p.to_array(),
        albedo: c,
        irradiance: 0.0,
        emit: 1.0,
    }));
    idx.extend(
        (1..pts.len().saturating_sub(1) as u32).flat_map(|k| [first, first + k, first + k + 1]),
    );
    outline.extend(
        (0..pts.len())
            .flat_map(|k| [pts[k], pts[(k + 1) % pts.len()]])
            .map(|p| ColorVertex {
                pos: p.to_array(),
                color: [c[0], c[1], c[2], 1.0],
            }),
    );
}

/// The irradiance shown as white: the 98th percentile of the vertex values (so that a few
/// vertices right next to the light do not darken everything else).
pub fn reference_irradiance(b: &VertexBuffers) -> f64 {
    let mut v: Vec<f32> = b
        .receivers
        .iter()
        .flatten()
        .flat_map(|m| m.irradiance.iter().copied())
        .filter(|e| *e > 0.0)
        .collect();
    if v.is_empty() {
        return 1.0;
    }
    v.sort_by(f32::total_cmp);
    v[((v.len() - 1) as f64 * 0.98) as usize] as f64
}

/// Renders `v` seen by `camera` into a `width` x `height` picture (sRGB), offscreen.
pub fn render_image(
    gpu: &Gpu,
    renderer: &mut Renderer,
    camera: &Camera,
    width: u32,
    height: u32,
) -> Result<Image, RenderError> {
    let tex = target_texture(gpu, width, height, renderer.format());
    let view = tex.create_view(&Default::default());
    let mut enc = gpu
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("offscreen"),
        });
    renderer.draw(gpu, &mut enc, &view, (width, height), camera);
    let img = read_texture(gpu, enc, &tex, width, height)?;
    Ok(img)
}
