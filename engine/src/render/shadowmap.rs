//! The shadow maps game engines ship, as a method to compare with: a cube of depth maps
//! rendered with wgpu around the light's centre (its five faces on the lit side, 90 degrees
//! each, as engines shadow point and area lights, so walls beside the light are covered too),
//! each texel the distance of the nearest surface, read back, and looked up at given points
//! with percentage-closer filtering (a fixed kernel) or percentage-closer soft shadows (a
//! blocker search, a penumbra width from similar triangles, then filtering over that width;
//! Fernando 2005). Filter taps are placed in world space, in the receiver's tangent plane, and
//! each looked up on whichever face it falls, so kernels cross face seams. The irradiance a
//! lookup gives is the light's unoccluded irradiance times the filtered visibility, as an
//! engine shades an area light with a shadow map. Normal offset and a depth bias of about a
//! texel, as engines set them.

use std::time::Instant;

use glam::DVec3;
use shadow_dm::Scene;
use wgpu::util::DeviceExt;

use super::{Gpu, RenderError, begin_cleared_pass, read_texels, uniform_layout};

/// How a lookup filters the map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ShadowFilter {
    /// Percentage-closer filtering over a (2r+1) x (2r+1) box of texels.
    Pcf {
        /// The box's half width, texels.
        radius: u32,
    },
    /// Percentage-closer soft shadows: a blocker search over the region the light can be
    /// seen through, the mean blocker depth, a penumbra width `L (d_r - d_b) / d_b`, and
    /// filtering over that width.
    Pcss,
}

/// A cube of distance maps around the light's centre, on the CPU.
pub struct ShadowMap {
    size: u32,
    eye: DVec3,
    /// Per face: (right, up, forward) in world space.
    faces: Vec<[DVec3; 3]>,
    near: f64,
    /// Nearest distance of any geometry in front of the light.
    closest: f64,
    light_size: f64,
    /// Per face, `size` x `size` distances, row 0 at the top.
    depth: Vec<Vec<f32>>,
    /// Time to render the maps and read them back, ms.
    pub render_ms: f64,
}

const FAR_AWAY: f32 = 1e30;

/// The maps hold distances as 32-bit floats.
const DISTANCE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;

impl ShadowMap {
    /// Renders the cube of `scene` (its objects' faces, both sides) at `size` x `size` a face,
    /// around its first light.
    /// The adapter must render into `R32Float` ([`Gpu::check_renderable`]); else an
    /// [`RenderError::Unsupported`] says so, and nothing is drawn.
    pub fn render(gpu: &Gpu, scene: &Scene, size: u32) -> Result<ShadowMap, RenderError> {
        ShadowMap::render_light(gpu, scene, 0, size)
    }

    /// As [`ShadowMap::render`], around light `index` of the scene (a scene with several
    /// lights has a map per light).
    ///
    /// # Panics
    /// If the scene has no such light.
    pub fn render_light(
        gpu: &Gpu,
        scene: &Scene,
        index: usize,
        size: u32,
    ) -> Result<ShadowMap, RenderError> {
        gpu.check_renderable(DISTANCE_FORMAT)?;
        let light = &scene.lights()[index];
        let eye = light.vertices.iter().copied().sum::<DVec3>() / light.vertices.len() as f64;
        let w = light.plane.normal;
        let u = (light.vertices[1] - light.vertices[0]).normalize();
        let v = w.cross(u);
        // The five faces on the lit side: forward along w, +u, -u, +v, -v.
        let faces: Vec<[DVec3; 3]> =
            vec![[u, v, w], [-w, v, u], [w, v, -u], [u, -w, v], [u, w, -v]];
        let scale = scene.size();
        let near = 1e-4 * scale;
        let (mut far, mut closest) = (near * 2.0, f64::INFINITY);
        let mut polys: Vec<Vec<DVec3>> = Vec::new();
        for f in scene.faces() {
            if scene.object(f.object).removed {
                continue;
            }
            let p: Vec<DVec3> = f.vertices.iter().map(|&x| x - eye).collect();
            for q in &p {
                let r = q.length();
                far = far.max(r);
                if q.dot(w) > near {
                    closest = closest.min(r);
                }
            }
            polys.push(p);
        }
        let far = far * 1.01;
        let device = &gpu.device;
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("shadow map"),
            source: wgpu::ShaderSource::Wgsl(include_str!("shadowmap.wgsl").into()),
        });
        let params: [f32; 4] = [near as f32, far as f32, 0.0, 0.0];
        let uniforms = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("shadow map params"),
            contents: bytemuck::cast_slice(&params),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let (bind_group, pipeline_layout) =
            uniform_layout(device, &uniforms, wgpu::ShaderStages::VERTEX, "shadow map");
        let attrs = wgpu::vertex_attr_array![0 => Float32x3];
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("shadow map"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_depth"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: 12,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &attrs,
                })],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleList,
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: wgpu::TextureFormat::Depth32Float,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs_depth"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: DISTANCE_FORMAT,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        // Timed from here: an engine makes its pipeline once, the maps every frame.
        let start = Instant::now();
        let texture = |format, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some("shadow map"),
                size: wgpu::Extent3d {
                    width: size,
                    height: size,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let mut depth = Vec::with_capacity(faces.len());
        for axes in &faces {
            let [r, t, a] = *axes;
            let mut tris: Vec<[f32; 3]> = Vec::new();
            for p in &polys {
                let q: Vec<[f32; 3]> = p
                    .iter()
                    .map(|x| [x.dot(r) as f32, x.dot(t) as f32, x.dot(a) as f32])
                    .collect();
                for i in 1..q.len() - 1 {
                    tris.extend([q[0], q[i], q[i + 1]]);
                }
            }
            if tris.is_empty() {
                depth.push(vec![FAR_AWAY; (size * size) as usize]);
                continue;
            }
            let color = texture(
                DISTANCE_FORMAT,
                wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            );
            let zbuf = texture(
                wgpu::TextureFormat::Depth32Float,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
            );
            let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("shadow map triangles"),
                contents: bytemuck::cast_slice(&tris),
                usage: wgpu::BufferUsages::VERTEX,
            });
            let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("shadow map"),
            });
            {
                let cv = color.create_view(&Default::default());
                let dv = zbuf.create_view(&Default::default());
                let far_away = wgpu::Color {
                    r: FAR_AWAY as f64,
                    g: 0.0,
                    b: 0.0,
                    a: 0.0,
                };
                let mut pass = begin_cleared_pass(&mut enc, "shadow map", &cv, far_away, &dv);
                pass.set_pipeline(&pipeline);
                pass.set_bind_group(0, &bind_group, &[]);
                pass.set_vertex_buffer(0, vertices.slice(..));
                pass.draw(0..tris.len() as u32, 0..1);
            }
            let bytes = read_texels(gpu, enc, &color, size, size, 4)?;
            depth.push(bytemuck::pod_collect_to_vec::<u8, f32>(&bytes));
        }
        Ok(ShadowMap {
            size,
            eye,
            faces,
            near,
            closest: closest.max(near),
            light_size: light.area.sqrt(),
            depth,
            render_ms: start.elapsed().as_secs_f64() * 1e3,
        })
    }

    /// The map's side, texels.
    pub fn size(&self) -> u32 {
        self.size
    }

    /// The stored distance in the direction `d` from the light's centre (none behind the
    /// light, where no face looks).
    pub fn distance_towards(&self, d: DVec3) -> Option<f32> {
        let (k, z) = self
            .faces
            .iter()
            .map(|a| d.dot(a[2]))
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(&b.1))?;
        if z <= 0.0 {
            return None;
        }
        let [r, t, _] = self.faces[k];
        let n = self.size as f64;
        let i = ((d.dot(r) / z * 0.5 + 0.5) * n).floor().clamp(0.0, n - 1.0) as usize;
        let j = ((0.5 - d.dot(t) / z * 0.5) * n).floor().clamp(0.0, n - 1.0) as usize;
        Some(self.depth[k][j * self.size as usize + i])
    }

    /// The fraction of the light the maps say `x` (on a surface of normal `n`) sees.
    pub fn visibility(&self, x: DVec3, n: DVec3, filter: ShadowFilter) -> f64 {
        let d0 = x - self.eye;
        let r0 = d0.length();
        if r0 <= self.near {
            return 1.0;
        }
        // World size of a texel at the point's distance (a face spans 90 degrees).
        let texel = 2.0 * r0 / self.size as f64;
        // Normal offset towards the side the light is on, then a depth bias.
        let side = if n.dot(-d0) >= 0.0 { n } else { -n };
        let q = d0 + side * texel;
        let r = q.length();
        let bias = 1.5 * texel;
        // Taps in the receiver's tangent plane (all at the normal offset above it, so a
        // kernel does not dip under the surface it filters).
        let e1 = side.any_orthonormal_vector();
        let e2 = side.cross(e1);
        let tap = |a: f64, b: f64| q + (e1 * a + e2 * b) * texel;
        let lit = |a: f64, b: f64| -> f64 {
            let p = tap(a, b);
            match self.distance_towards(p) {
                Some(m) if (m as f64) < p.length() - bias => 0.0,
                _ => 1.0,
            }
        };
        // Average of `lit` over a (2m+1)^2 grid of taps spread over `radius` texels.
        let filtered = |radius: f64, m: i32| -> f64 {
            let step = radius / m as f64;
            let mut sum = 0.0;
            for j in -m..=m {
                for i in -m..=m {
                    sum += lit(i as f64 * step, j as f64 * step);
                }
            }
            sum / ((2 * m + 1) * (2 * m + 1)) as f64
        };
        match filter {
            ShadowFilter::Pcf { radius } => {
                if radius == 0 {
                    lit(0.0, 0.0)
                } else {
                    filtered(radius as f64, radius as i32)
                }
            }
            ShadowFilter::Pcss => {
                // Blockers lie in the cone from the point to the light; at the nearest
                // geometry's distance it is widest (similar triangles). At most 32 texels.
                let half = 0.5 * self.light_size;
                let search =
                    (half * (r - self.closest).max(0.0) / self.closest / texel).clamp(1.0, 32.0);
                let m = 4;
                let step = search / m as f64;
                let (mut sum, mut count) = (0.0, 0);
                for j in -m..=m {
                    for i in -m..=m {
                        let p = tap(i as f64 * step, j as f64 * step);
                        if let Some(b) = self.distance_towards(p)
                            && (b as f64) < p.length() - bias
                        {
                            sum += b as f64;
                            count += 1;
                        }
                    }
                }
                if count == 0 {
                    return 1.0;
                }
                let blocker = (sum / count as f64).max(self.near);
                let penumbra = self.light_size * (r - blocker) / blocker;
                let radius = (0.5 * penumbra / texel).clamp(1.0, 48.0);
                filtered(radius, 4)
            }
        }
    }
}
