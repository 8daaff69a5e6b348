//! What a viewer needs besides a GPU: an orbit camera, picking and dragging (obvhs ray casts),
//! and the overlays' geometry (DM edges by kind, cell classes, refinement vertices, the dragged
//! object's extremal shadow). No wgpu here: `crate::render` (the `render` feature) draws these.

pub mod camera;
pub mod overlay;
pub mod pick;

pub use camera::{Camera, CameraError};
pub use overlay::{CellClass, OverlayGeometry, Overlays, kind_color};
pub use pick::{DragPlane, Pick, Picker};
