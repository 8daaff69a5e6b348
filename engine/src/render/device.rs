//! Device setup: an adapter, its device and queue (a GPU, or a software adapter where there is
//! none), and the helpers every pipeline uses (a uniform bind group, a cleared pass).

/// Why no picture could be made.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No adapter at all, not even a software one.
    #[error(
        "no graphics adapter found (not even a software one; on Debian install mesa-vulkan-drivers): {0}"
    )]
    NoAdapter(String),
    /// The adapter refused a device.
    #[error("the graphics adapter refused a device: {0}")]
    Device(String),
    /// Reading the picture back failed.
    #[error("reading the picture back failed: {0}")]
    Readback(String),
    /// The adapter lacks what this drawing needs.
    #[error("{0}")]
    Unsupported(String),
}

/// An adapter, its device and queue.
pub struct Gpu {
    /// The instance.
    pub instance: wgpu::Instance,
    /// The adapter.
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
}

impl Gpu {
    /// A device for offscreen work: a GPU if there is one, else a software adapter (such as
    /// Mesa's llvmpipe). `WGPU_BACKEND` and `WGPU_ADAPTER_NAME` choose, as in wgpu.
    pub fn headless() -> Result<Gpu, RenderError> {
        let desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        if std::env::var_os("WGPU_BACKEND").is_some() {
            return Gpu::with_instance(wgpu::Instance::new(desc), None);
        }
        // Vulkan, Metal or DX12 first (GL's probing of displays is slow and noisy without
        // one), then whatever there is.
        let primary = wgpu::InstanceDescriptor {
            backends: wgpu::Backends::PRIMARY,
            ..wgpu::InstanceDescriptor::new_without_display_handle_from_env()
        };
        Gpu::with_instance(wgpu::Instance::new(primary), None)
            .or_else(|_| Gpu::with_instance(wgpu::Instance::new(desc), None))
    }

    /// A device on `instance`, able to present to `surface` if given.
    pub fn with_instance(
        instance: wgpu::Instance,
        surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<Gpu, RenderError> {
        let mut last = String::new();
        let mut found = None;
        for fallback in [false, true] {
            match pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                force_fallback_adapter: fallback,
                compatible_surface: surface,
                ..Default::default()
            })) {
                Ok(a) => {
                    found = Some(a);
                    break;
                }
                Err(e) => last = e.to_string(),
            }
        }
        let adapter = found.ok_or(RenderError::NoAdapter(last))?;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("shadow engine"),
            required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
            ..Default::default()
        }))
        .map_err(|e| RenderError::Device(e.to_string()))?;
        Ok(Gpu {
            instance,
            adapter,
            device,
            queue,
        })
    }

    /// The adapter in words: name, backend and type (e.g. "llvmpipe (Vulkan, Cpu)").
    pub fn describe(&self) -> String {
        let i = self.adapter.get_info();
        format!("{} ({:?}, {:?})", i.name, i.backend, i.device_type)
    }

    /// A software adapter (the CPU renders).
    pub fn is_software(&self) -> bool {
        self.adapter.get_info().device_type == wgpu::DeviceType::Cpu
    }

    /// Mesa's software Vulkan adapter (llvmpipe), on which the golden images were made.
    pub fn is_llvmpipe_vulkan(&self) -> bool {
        let i = self.adapter.get_info();
        i.backend == wgpu::Backend::Vulkan && i.name.contains("llvmpipe")
    }

    /// Whether the adapter can render into `format` (the GL backend cannot into `R32Float`,
    /// which the shadow maps use): `Err` says what is missing, in one line.
    pub fn check_renderable(&self, format: wgpu::TextureFormat) -> Result<(), RenderError> {
        let usages = self
            .adapter
            .get_texture_format_features(format)
            .allowed_usages;
        if usages.contains(wgpu::TextureUsages::RENDER_ATTACHMENT) {
            Ok(())
        } else {
            Err(RenderError::Unsupported(format!(
                "{} cannot render into {format:?} textures (Mesa's GL driver; \
                 apt-get install mesa-vulkan-drivers gives the Vulkan one, which can)",
                self.describe()
            )))
        }
    }
}

/// A bind group holding one uniform buffer at binding 0, and a pipeline layout of it.
pub(crate) fn uniform_layout(
    device: &wgpu::Device,
    buffer: &wgpu::Buffer,
    visibility: wgpu::ShaderStages,
    label: &str,
) -> (wgpu::BindGroup, wgpu::PipelineLayout) {
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        }],
    });
    let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout: &layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: buffer.as_entire_binding(),
        }],
    });
    let pipeline = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    (group, pipeline)
}

/// A render pass into `target` cleared to `clear`, with a depth buffer cleared to the far
/// plane and not kept.
pub(crate) fn begin_cleared_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    label: &str,
    target: &wgpu::TextureView,
    clear: wgpu::Color,
    depth: &wgpu::TextureView,
) -> wgpu::RenderPass<'e> {
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: target,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(clear),
                store: wgpu::StoreOp::Store,
            },
        })],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: depth,
            depth_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(1.0),
                store: wgpu::StoreOp::Discard,
            }),
            stencil_ops: None,
        }),
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}
