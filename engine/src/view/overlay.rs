//! The overlays' geometry, in world space: discontinuity-mesh edges coloured by kind, cells
//! coloured by class, refinement vertices as small crosses, and the dragged object's
//! extremal shadow (its umbra and penumbra boundaries) on top.

use glam::DVec2;
use shadow_dm::EdgeKind;
use shadow_dm::ReceiverResult;
use shadow_dm::{ObjectId, Scene};

/// Which overlays to draw.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Overlays {
    /// Discontinuity-mesh edges, coloured by kind.
    pub edges: bool,
    /// Cells tinted by class: lit, penumbra, umbra.
    pub cells: bool,
    /// The vertices the refinement added.
    pub refinement: bool,
    /// The dragged object's shadow boundaries (umbra and penumbra), drawn on top.
    pub drag_shadow: bool,
}

impl Overlays {
    /// Any overlay on.
    pub fn any(&self) -> bool {
        self.edges || self.cells || self.refinement || self.drag_shadow
    }
}

/// The class of a cell: lit by the whole light, in some penumbra, or in an umbra.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CellClass {
    /// Sees the whole light.
    Lit,
    /// Sees part of it.
    Penumbra,
    /// Sees none of it.
    Umbra,
}

impl CellClass {
    /// Its tint (linear RGBA, alpha for blending).
    pub fn color(self) -> [f32; 4] {
        match self {
            CellClass::Lit => [0.2, 0.8, 0.2, 0.25],
            CellClass::Penumbra => [1.0, 0.55, 0.0, 0.35],
            CellClass::Umbra => [0.1, 0.2, 1.0, 0.4],
        }
    }
}

/// The colour of an edge kind (sRGB bytes), as the viewer, `game render` and
/// `game dm-picture` draw it.
pub fn kind_color(k: EdgeKind) -> [u8; 3] {
    match k {
        EdgeKind::Boundary => [0, 0, 0],
        EdgeKind::Penumbra => [230, 120, 0],
        EdgeKind::Umbra => [30, 70, 220],
        EdgeKind::Internal => [20, 150, 60],
        EdgeKind::D0 => [220, 0, 0],
        EdgeKind::Construction => [150, 150, 150],
        EdgeKind::LightPlane => [160, 0, 160],
        EdgeKind::Refinement => [205, 205, 215],
    }
}

/// The dragged object's extremal shadow is drawn in this colour (sRGB bytes).
pub const DRAG_SHADOW_COLOR: [u8; 3] = [255, 0, 200];

fn linear(c: [u8; 3], a: f32) -> [f32; 4] {
    let f = |x: u8| {
        let s = x as f32 / 255.0;
        if s <= 0.04045 {
            s / 12.92
        } else {
            ((s + 0.055) / 1.055).powf(2.4)
        }
    };
    [f(c[0]), f(c[1]), f(c[2]), a]
}

/// Coloured lines and triangles (world space, linear RGBA) for one receiver.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct OverlayGeometry {
    /// Line segments: pairs of (position, colour).
    pub lines: Vec<([f32; 3], [f32; 4])>,
    /// Triangles: triples of (position, colour).
    pub triangles: Vec<([f32; 3], [f32; 4])>,
}

impl OverlayGeometry {
    /// The overlays of receiver `r`: `lift` raises them above the surface (world units),
    /// `dragged` names the object whose shadow `drag_shadow` draws.
    pub fn of_receiver(
        scene: &Scene,
        r: &ReceiverResult,
        which: &Overlays,
        dragged: Option<ObjectId>,
        lift: f32,
    ) -> OverlayGeometry {
        let mut g = OverlayGeometry::default();
        let face = scene.face(r.face());
        let up = face.plane.normal.as_vec3() * lift;
        let to3 = |p: DVec2| (r.frame().to_3d(p).as_vec3() + up).to_array();
        if which.cells {
            for (t, tri) in r.triangles().iter().enumerate() {
                let cell = r.cell(r.triangle_cells()[t]);
                let class = if cell.is_dark() {
                    CellClass::Umbra
                } else if cell.is_lit() {
                    CellClass::Lit
                } else {
                    CellClass::Penumbra
                };
                for &v in tri {
                    g.triangles
                        .push((to3(r.positions()[v as usize]), class.color()));
                }
            }
        }
        if which.edges || which.drag_shadow {
            let x_faces = dragged.map(|o| {
                let obj = scene.object(o);
                obj.first_face..obj.first_face + obj.face_count
            });
            let mut top = Vec::new();
            for e in r.edges() {
                let (pa, pb, kind) = (e.from, e.to, e.kind);
                let of_x = matches!(kind, EdgeKind::Umbra | EdgeKind::Penumbra)
                    && e.occluder
                        .zip(x_faces.clone())
                        .is_some_and(|(f, xs)| xs.contains(&f.0));
                if which.drag_shadow && of_x {
                    top.push((pa, pb));
                } else if which.edges && kind != EdgeKind::Construction {
                    let col = linear(kind_color(kind), 1.0);
                    g.lines.push((to3(pa), col));
                    g.lines.push((to3(pb), col));
                }
            }
            let col = linear(DRAG_SHADOW_COLOR, 1.0);
            for (pa, pb) in top {
                g.lines.push((to3(pa), col));
                g.lines.push((to3(pb), col));
            }
        }
        if which.refinement {
            let n = r.dm_vertex_count();
            let col = linear([255, 255, 255], 1.0);
            // A cross a hundredth of the receiver's size.
            let (lo, hi) = r.frame().bounds();
            let s = 0.006 * (hi - lo).max_element();
            for p in r.positions().iter().skip(n) {
                for d in [DVec2::new(s, 0.0), DVec2::new(0.0, s)] {
                    g.lines.push((to3(*p - d), col));
                    g.lines.push((to3(*p + d), col));
                }
            }
        }
        g
    }
}
