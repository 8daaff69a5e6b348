//! Offscreen targets and reading textures back into memory.

use super::{Gpu, Image, RenderError, TextureFormat};

/// A texture to draw into and read back (`RENDER_ATTACHMENT | COPY_SRC`).
pub fn target_texture(gpu: &Gpu, width: u32, height: u32, format: TextureFormat) -> wgpu::Texture {
    gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("offscreen"),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    })
}

/// Copies an RGBA8 texture back into memory (submitting `enc` first).
pub fn read_texture(
    gpu: &Gpu,
    enc: wgpu::CommandEncoder,
    tex: &wgpu::Texture,
    width: u32,
    height: u32,
) -> Result<Image, RenderError> {
    let bgra = matches!(
        tex.format(),
        wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
    );
    let mut rgba = read_texels(gpu, enc, tex, width, height, 4)?;
    if bgra {
        for p in rgba.chunks_exact_mut(4) {
            p.swap(0, 2);
        }
    }
    Ok(Image {
        width,
        height,
        rgba,
    })
}

/// Copies a texture of `texel` bytes per texel back into memory, rows packed (submitting
/// `enc` first).
pub(crate) fn read_texels(
    gpu: &Gpu,
    mut enc: wgpu::CommandEncoder,
    tex: &wgpu::Texture,
    width: u32,
    height: u32,
    texel: u32,
) -> Result<Vec<u8>, RenderError> {
    let row = (width * texel).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
        * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let buf = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: (row * height) as u64,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    enc.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture: tex,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &buf,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: Some(height),
            },
        },
        wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
    );
    gpu.queue.submit([enc.finish()]);
    let (tx, rx) = std::sync::mpsc::channel();
    buf.slice(..).map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    gpu.device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    rx.recv()
        .map_err(|e| RenderError::Readback(e.to_string()))?
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    let data = buf
        .slice(..)
        .get_mapped_range()
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    let w = (width * texel) as usize;
    let mut out = Vec::with_capacity(w * height as usize);
    for y in 0..height as usize {
        out.extend_from_slice(&data[y * row as usize..y * row as usize + w]);
    }
    drop(data);
    buf.unmap();
    Ok(out)
}
