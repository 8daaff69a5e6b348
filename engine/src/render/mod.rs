//! The renderer (wgpu): the receivers drawn from the shadow system's vertex buffers
//! (irradiance times albedo plus a small ambient, tone-mapped), uploading only the faces that
//! changed; the light drawn emissive; overlays (DM edges by kind, cell classes, refinement
//! vertices, the dragged object's extremal shadow). It draws into any texture view, a
//! window's or an offscreen one; [`Gpu::headless`] and [`render_image`] make pictures without
//! a window, on the software adapter where there is no GPU.
//!
//! The only module of the engine that knows wgpu; it reads plain data ([`SceneView`]), not
//! the ECS.

mod device;
mod image;
mod readback;
mod renderer;
mod shadowmap;

pub use device::{Gpu, RenderError};
pub(crate) use device::{begin_cleared_pass, uniform_layout};
pub use image::{Image, ImageDiff};
pub(crate) use readback::read_texels;
pub use readback::{read_texture, target_texture};
pub use renderer::{Renderer, SceneView, SyncStats, reference_irradiance, render_image};
pub use shadowmap::{ShadowFilter, ShadowMap};
pub use wgpu::TextureFormat;
