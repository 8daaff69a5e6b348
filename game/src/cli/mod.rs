//! The subcommands: one module each, holding its arguments and `run`. With no subcommand the
//! main job runs: the viewer where there is a display, else the headless demo.

pub mod add_light;
pub mod chart;
pub mod demo;
pub mod dm;
pub mod dm_picture;
pub mod drag;
pub mod export;
pub mod gen_scenes;
pub mod info;
pub mod picture;
pub mod reference;
pub mod render;
pub mod replay;
pub mod stability;

use std::path::PathBuf;

use crate::viewer::{self, ViewArgs};
use clap::{Parser, Subcommand};

/// Exact soft shadows from polygonal area lights.
#[derive(Parser)]
#[command(name = "game", version, about)]
pub struct Cli {
    /// The subcommand (none: the main job).
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The subcommands.
#[derive(Subcommand)]
pub enum Command {
    /// The main job, headless: a ray-traced picture with exact soft shadows of a built-in
    /// scene, and a JSON report (faces, timings, Monte Carlo agreement).
    Demo(demo::DemoArgs),
    /// Regenerate the scenes under assets/scenes/ (or another folder).
    GenScenes {
        /// Output folder.
        #[arg(long, default_value = "assets/scenes")]
        out: PathBuf,
        /// Only these scenes (default: all).
        #[arg(long)]
        only: Vec<String>,
    },
    /// Load a scene and print what was loaded (objects, faces, faces saved by merging).
    Info {
        /// A glTF/GLB file, or the name of a built-in scene.
        #[arg(long)]
        scene: String,
    },
    /// Export every receiving face as a triangle mesh with exact per-vertex irradiance
    /// (`_IRRADIANCE`) to a .glb.
    Export(export::ExportArgs),
    /// Write a copy of a scene with a rectangular area light added (over it or beside it),
    /// for files that have no light.
    AddLight(add_light::AddLightArgs),
    /// Render a picture with the exact reference (CPU ray casting).
    Picture(picture::PictureArgs),
    /// Build the discontinuity mesh of a scene: timings, counts and accuracy.
    Dm(dm::DmArgs),
    /// Draw one receiver's discontinuity mesh (SVG and PNG).
    DmPicture(dm_picture::DmPictureArgs),
    /// Drag an object through the incremental path: frame, release and rebuild times.
    Drag(drag::DragArgs),
    /// Speed against accuracy of every method on each scene: a log-log chart (PNG, SVG) and
    /// the numbers (JSON).
    Chart(chart::ChartArgs),
    /// Every method on each case of DESIGN section 6 and during slow drags (flicker): the
    /// tables (Markdown, also into the README) and the dynamic chart.
    Stability(stability::StabilityArgs),
    /// Run a replay script headless: frame times, final mesh hash, a JSON report, accuracy
    /// and pictures when asked.
    Replay(replay::ReplayArgs),
    /// The interactive viewer: orbit, pick and drag objects, overlays, timings.
    View(viewer::ViewArgs),
    /// Render a picture offscreen as the viewer draws it (wgpu; software adapter without a
    /// GPU).
    Render(render::RenderArgs),
    /// Measure the exact reference's throughput (points per second) on a scene.
    Reference(reference::ReferenceArgs),
}

/// Parses the command line and runs it; exits 1 with the error's chain on one line.
pub fn main() {
    let cli = Cli::parse();
    let command = match cli.command {
        Some(c) => c,
        None if viewer::display_available() => {
            // The main job where there is a display: the viewer on a built-in scene; the
            // headless run when no window or adapter can be had after all.
            let a = <ViewArgs as clap::FromArgMatches>::from_arg_matches(
                &<ViewArgs as clap::Args>::augment_args(clap::Command::new("view"))
                    .get_matches_from(["view"]),
            )
            .expect("defaults parse");
            match viewer::run(&a) {
                Ok(()) => return,
                Err(e) => {
                    eprintln!("no viewer ({e:#}); running headless instead");
                    Command::Demo(demo::DemoArgs::default())
                }
            }
        }
        None => Command::Demo(demo::DemoArgs::default()),
    };
    let result = match command {
        Command::Demo(a) => demo::run(&a),
        Command::GenScenes { out, only } => gen_scenes::run(&out, &only),
        Command::Info { scene } => info::run(&scene),
        Command::Export(a) => export::run(&a),
        Command::AddLight(a) => add_light::run(&a),
        Command::Picture(a) => picture::run(&a),
        Command::Reference(a) => reference::run(&a),
        Command::Dm(a) => dm::run(&a),
        Command::DmPicture(a) => dm_picture::run(&a),
        Command::Drag(a) => drag::run(&a),
        Command::Render(a) => render::run(&a),
        Command::View(a) => viewer::run(&a),
        Command::Replay(a) => replay::run(&a),
        Command::Chart(a) => chart::run(&a),
        Command::Stability(a) => stability::run(&a),
    };
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}
