//! The shadow maps game engines ship, as a method to compare with: one depth map rendered
//! with wgpu from the light's centre (a perspective frustum along the light's normal wide
//! enough for the scene), read back, and looked up at given points with percentage-closer
//! filtering (a fixed kernel) or percentage-closer soft shadows (a blocker search, a penumbra
//! width from similar triangles, then filtering over that width; Fernando 2005). The
//! irradiance a lookup gives is the light's unoccluded irradiance times the filtered
//! visibility, as an engine shades an area light with a shadow map. Normal offset and a
//! depth bias of about a texel, as engines set them.

use std::time::Instant;

use glam::DVec3;
use shadow_dm::Scene;
use wgpu::util::DeviceExt;

use super::{Gpu, RenderError, read_texels, uniform_layout};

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

/// A depth map from the light's centre, on the CPU.
pub struct ShadowMap {
    size: u32,
    eye: DVec3,
    axes: [DVec3; 3],
    /// 1 / tan(half the field of view).
    k: f64,
    near: f64,
    /// Nearest depth of any geometry in front of the light.
    closest: f64,
    light_size: f64,
    depth: Vec<f32>,
    /// Time to render the map and read it back, ms.
    pub render_ms: f64,
}

const MAX_TAN: f64 = 5.67; // tan 80 degrees
const FAR_AWAY: f32 = 1e30;

impl ShadowMap {
    /// Renders the map of `scene` (its objects' faces, both sides) at `size` x `size`.
    pub fn render(gpu: &Gpu, scene: &Scene, size: u32) -> Result<ShadowMap, RenderError> {
        let light = scene.light();
        let eye = light.vertices.iter().copied().sum::<DVec3>() / light.vertices.len() as f64;
        let w = light.plane.normal;
        let u = (light.vertices[1] - light.vertices[0]).normalize();
        let v = w.cross(u);
        let axes = [u, v, w];
        let scale = scene.size();
        let near = 1e-4 * scale;
        // Triangles in the light's frame; the frustum fits the geometry in front.
        let mut tris: Vec<[f32; 3]> = Vec::new();
        let (mut tan, mut far, mut closest) = (0.1f64, near * 2.0, f64::INFINITY);
        for f in scene.faces() {
            if scene.object(f.object).removed {
                continue;
            }
            let p: Vec<DVec3> = f
                .vertices
                .iter()
                .map(|&x| {
                    let d = x - eye;
                    DVec3::new(d.dot(u), d.dot(v), d.dot(w))
                })
                .collect();
            for q in &p {
                if q.z > near {
                    tan = tan.max(q.x.abs() / q.z).max(q.y.abs() / q.z);
                    far = far.max(q.z);
                    closest = closest.min(q.z);
                }
            }
            for i in 1..p.len() - 1 {
                for q in [p[0], p[i], p[i + 1]] {
                    tris.push([q.x as f32, q.y as f32, q.z as f32]);
                }
            }
        }
        let k = 1.0 / tan.min(MAX_TAN);
        let far = far * 1.01;
        let device = &gpu.device;
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("shadow map"),
            source: wgpu::ShaderSource::Wgsl(include_str!("shadowmap.wgsl").into()),
        });
        let params: [f32; 4] = [k as f32, near as f32, far as f32, 0.0];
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
                    format: wgpu::TextureFormat::R32Float,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        // Timed from here: an engine makes its pipeline once, the map every frame.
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
        let color = texture(
            wgpu::TextureFormat::R32Float,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        );
        let depth = texture(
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
            let dv = depth.create_view(&Default::default());
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("shadow map"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &cv,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: FAR_AWAY as f64,
                            g: 0.0,
                            b: 0.0,
                            a: 0.0,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &dv,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &bind_group, &[]);
            pass.set_vertex_buffer(0, vertices.slice(..));
            pass.draw(0..tris.len() as u32, 0..1);
        }
        let bytes = read_texels(gpu, enc, &color, size, size, 4)?;
        let depth: Vec<f32> = bytemuck::cast_slice(&bytes).to_vec();
        Ok(ShadowMap {
            size,
            eye,
            axes,
            k,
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

    /// The depth stored at texel (i, j) (row 0 at the top), or none outside the map.
    pub fn depth_at(&self, i: i64, j: i64) -> Option<f32> {
        let n = self.size as i64;
        (0..n)
            .contains(&i)
            .then_some(())
            .filter(|_| (0..n).contains(&j))
            .map(|_| self.depth[(j * n + i) as usize])
    }

    /// The fraction of the light the map says `x` (on a surface of normal `n`) sees.
    pub fn visibility(&self, x: DVec3, n: DVec3, filter: ShadowFilter) -> f64 {
        let [u, v, w] = self.axes;
        let d0 = x - self.eye;
        let z0 = d0.dot(w);
        if z0 <= self.near {
            return 1.0;
        }
        let size = self.size as f64;
        // World size of a texel at the point's depth.
        let texel = 2.0 * z0 / (self.k * size);
        // Normal offset towards the side the light is on, then a depth bias.
        let side = if n.dot(self.eye - x) >= 0.0 { n } else { -n };
        let d = d0 + side * texel;
        let z = d.dot(w);
        if z <= self.near {
            return 1.0;
        }
        let bias = 1.5 * texel;
        let s = (d.dot(u) * self.k / z * 0.5 + 0.5) * size;
        let t = (0.5 - d.dot(v) * self.k / z * 0.5) * size;
        let lit = |di: f64, dj: f64| -> f64 {
            match self.depth_at((s + di).floor() as i64, (t + dj).floor() as i64) {
                Some(m) if (m as f64) < z - bias => 0.0,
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
                // geometry's depth it is widest. Searched over at most 32 texels.
                let half = 0.5 * self.light_size;
                let search =
                    (half * (z - self.closest).max(0.0) / (z * self.closest) * self.k * 0.5 * size)
                        .clamp(1.0, 32.0);
                let m = 4;
                let step = search / m as f64;
                let (mut sum, mut count) = (0.0, 0);
                for j in -m..=m {
                    for i in -m..=m {
                        let di = i as f64 * step;
                        let dj = j as f64 * step;
                        if let Some(b) =
                            self.depth_at((s + di).floor() as i64, (t + dj).floor() as i64)
                            && (b as f64) < z - bias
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
                let penumbra = self.light_size * (z - blocker) / blocker;
                let radius = (0.5 * penumbra / texel).clamp(1.0, 48.0);
                filtered(radius, 4)
            }
        }
    }
}
