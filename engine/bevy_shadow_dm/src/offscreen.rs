//! Frames without a window: a camera's target image, read back to the CPU and written as a
//! PNG (for headless runs and tests; on the software adapter where there is no GPU).

use std::path::Path;
use std::sync::{Arc, Mutex};

use bevy::prelude::*;
use bevy::render::gpu_readback::{Readback, ReadbackComplete};
use bevy::render::render_resource::{TextureFormat, TextureUsages};

/// A frame read back: RGBA, 8 bits a channel, sRGB-encoded, rows top to bottom.
#[derive(Clone, Debug)]
pub struct Frame {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height * 4` bytes.
    pub rgba: Vec<u8>,
}

impl Frame {
    /// The linear value of channel `c` (0 red .. 2 blue) of pixel (`x`, `y`).
    pub fn linear(&self, x: u32, y: u32, c: usize) -> f64 {
        let s = self.rgba[((y * self.width + x) * 4) as usize + c] as f64 / 255.0;
        if s <= 0.04045 {
            s / 12.92
        } else {
            ((s + 0.055) / 1.055).powf(2.4)
        }
    }

    /// Writes the frame as a PNG.
    pub fn write_png(&self, path: &Path) -> Result<(), String> {
        let f = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let mut enc = png::Encoder::new(std::io::BufWriter::new(f), self.width, self.height);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc
            .write_header()
            .map_err(|e| format!("{}: {e}", path.display()))?;
        w.write_image_data(&self.rgba)
            .map_err(|e| format!("{}: {e}", path.display()))
    }
}

/// An image a camera can render to (`RenderTarget::Image`) and [`read_back`] can read.
pub fn target(app: &mut App, width: u32, height: u32) -> Handle<Image> {
    let mut image = Image::new_target_texture(width, height, TextureFormat::Rgba8UnormSrgb, None);
    image.texture_descriptor.usage |= TextureUsages::COPY_SRC;
    app.world_mut().resource_mut::<Assets<Image>>().add(image)
}

/// Runs frames until no render pipeline is still compiling (shaders compile in the background,
/// and a camera draws nothing until its pipelines are ready), at most `max_frames`; `false` if
/// some were still compiling. The render app must run in this thread (without Bevy's
/// `PipelinedRenderingPlugin`).
pub fn settle(app: &mut App, max_frames: u32) -> bool {
    for _ in 0..max_frames {
        app.update();
        let Some(render) = app.get_sub_app(bevy::render::RenderApp) else {
            return true;
        };
        let cache = render
            .world()
            .resource::<bevy::render::render_resource::PipelineCache>();
        if cache.waiting_pipelines().next().is_none() {
            return true;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    false
}

/// Runs frames until `image` is read back (after [`settle`], at most 100): the frame
/// rendered to it.
pub fn read_back(app: &mut App, image: &Handle<Image>) -> Result<Frame, String> {
    if !settle(app, 2000) {
        return Err("render pipelines still compiling after 2000 frames".into());
    }
    let size = app
        .world()
        .resource::<Assets<Image>>()
        .get(image)
        .ok_or("no such image")?
        .size();
    let got: Arc<Mutex<Option<Vec<u8>>>> = Arc::default();
    let sink = got.clone();
    // A standing readback (a one-shot one spawned between frames would be removed before the
    // next frame extracts it), despawned once a frame has come back.
    let reader = app
        .world_mut()
        .spawn(Readback::texture(image.clone()))
        .observe(move |ev: On<ReadbackComplete>| {
            sink.lock()
                .expect("not poisoned")
                .get_or_insert(ev.data.clone());
        })
        .id();
    for _ in 0..100 {
        app.update();
        if let Some(d) = got.lock().expect("not poisoned").take() {
            app.world_mut().despawn(reader);
            return Ok(Frame {
                width: size.x,
                height: size.y,
                rgba: unpad(d, size.x, size.y),
            });
        }
    }
    Err("the frame was never read back".into())
}

/// Drops the rows' padding (the rows of a texture copy are 256-byte aligned).
fn unpad(d: Vec<u8>, w: u32, h: u32) -> Vec<u8> {
    let row = (w * 4) as usize;
    if d.len() == row * h as usize {
        return d;
    }
    let padded = row.div_ceil(256) * 256;
    d.chunks(padded).flat_map(|r| r[..row].to_vec()).collect()
}
