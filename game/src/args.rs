//! Argument parsers the subcommands share: vectors, moves, overlays.

use std::path::PathBuf;

use engine::view::Overlays;
use glam::DVec3;

/// Parses "x,y,z".
pub fn parse_vec3(s: &str) -> Result<DVec3, String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|c| c.trim().parse::<f64>().map_err(|e| format!("'{c}': {e}")))
        .collect::<Result<_, _>>()?;
    match v[..] {
        [x, y, z] if x.is_finite() && y.is_finite() && z.is_finite() => Ok(DVec3::new(x, y, z)),
        _ => Err(format!("expected three finite numbers x,y,z, got '{s}'")),
    }
}

/// Parses "NAME=X,Y,Z".
pub fn parse_move(s: &str) -> Result<(String, DVec3), String> {
    let (name, v) = s
        .rsplit_once('=')
        .ok_or_else(|| format!("expected NAME=X,Y,Z, got '{s}'"))?;
    Ok((name.to_string(), parse_vec3(v)?))
}

/// An overlay, by name.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum OverlayName {
    /// DM edges by kind.
    Edges,
    /// Cells by class (lit, penumbra, umbra).
    Cells,
    /// Refinement vertices.
    Refinement,
    /// The dragged object's extremal shadow.
    Drag,
}

/// The overlays named.
pub fn overlays(names: &[OverlayName]) -> Overlays {
    Overlays {
        edges: names.contains(&OverlayName::Edges),
        cells: names.contains(&OverlayName::Cells),
        refinement: names.contains(&OverlayName::Refinement),
        drag_shadow: names.contains(&OverlayName::Drag),
    }
}

/// Which drags are measured frame by frame, and how (`game chart` and `game stability`).
#[derive(clap::Args, Clone, Debug)]
pub struct DragProbeArgs {
    /// Drag replays measured frame by frame, "-" for none.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "assets/replays/slow_drag_2000.ron,assets/replays/drag_officeA_bookcase.ron"
    )]
    pub drags: Vec<PathBuf>,
    /// Frames of each drag measured (from its start).
    #[arg(long, default_value_t = 90)]
    pub drag_frames: u32,
    /// Probe points (on static faces) for the drags.
    #[arg(long, default_value_t = 400)]
    pub probes: usize,
}

impl DragProbeArgs {
    /// The replays named ("-" names none).
    pub fn replays(&self) -> impl Iterator<Item = &PathBuf> {
        self.drags.iter().filter(|p| p.as_os_str() != "-")
    }

    /// The options for [`crate::measure::drag`], charts into `charts`.
    pub fn options(&self, quick: bool, charts: PathBuf) -> crate::measure::DragOptions {
        crate::measure::DragOptions {
            frames: self.drag_frames,
            probes: self.probes,
            quick,
            charts,
        }
    }
}
