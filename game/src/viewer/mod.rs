//! `game view`: the interactive viewer (winit + wgpu + egui). Orbit, pan and zoom; click an
//! object to pick it (an obvhs ray cast), drag it along the floor (vertically with Shift),
//! release to refine. The panel: scene picker, light size and position, overlays, the last
//! frame's phases, a frame-time graph, counts, and a screenshot button.

mod app;
mod input;
mod panel;

use std::path::PathBuf;

use anyhow::{Context, Result};
use winit::event_loop::{ControlFlow, EventLoop};

use app::{Viewer, ViewerScene};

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
    pub overlay: Vec<crate::args::OverlayName>,
}

/// Opens the viewer; returns when its window closes. Fails (without a window) when there is
/// no display or no adapter.
pub fn run(a: &ViewArgs) -> Result<()> {
    let scene = ViewerScene::load(&a.scene)?;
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
