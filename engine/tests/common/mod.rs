//! What the GPU tests share.

use engine::render::{Gpu, RenderError};

/// A device (the software adapter where there is no GPU), or none, saying the test is
/// skipped, only where there is no adapter at all.
pub fn gpu() -> Option<Gpu> {
    match Gpu::headless() {
        Ok(g) => Some(g),
        Err(RenderError::NoAdapter(why)) => {
            eprintln!("SKIPPED: no graphics adapter at all, not even a software one ({why})");
            None
        }
        Err(e) => panic!("{e}"),
    }
}
