//! Building blocks: rectangles, boxes, prisms, and a room.

use glam::{DQuat, DVec2, DVec3};
use shadow_dm::ObjectDesc;

use crate::scene_io::{GenMesh, GenNode, GenScene};

/// The rectangle centred at `c` with half-extents `u`, `v`; counter-clockwise about `u x v`.
pub fn rect(c: DVec3, u: DVec3, v: DVec3) -> Vec<DVec3> {
    vec![c - u - v, c + u - v, c + u + v, c - u + v]
}

/// The six outward faces of the box `[lo, hi]`.
pub fn cuboid_faces(lo: DVec3, hi: DVec3) -> Vec<Vec<DVec3>> {
    ObjectDesc::cuboid("", lo, hi)
        .faces
        .into_iter()
        .map(|f| f.vertices)
        .collect()
}

/// The outward faces of a prism: the convex counter-clockwise polygon `poly` (in x, y)
/// extruded from `z0` to `z1`.
pub fn prism_faces(poly: &[DVec2], z0: f64, z1: f64) -> Vec<Vec<DVec3>> {
    let at = |p: DVec2, z: f64| DVec3::new(p.x, p.y, z);
    let mut faces = vec![
        poly.iter().map(|&p| at(p, z1)).collect(),
        poly.iter().rev().map(|&p| at(p, z0)).collect(),
    ];
    for i in 0..poly.len() {
        let a = poly[i];
        let b = poly[(i + 1) % poly.len()];
        faces.push(vec![at(a, z0), at(b, z0), at(b, z1), at(a, z1)]);
    }
    faces
}

/// Rounds to a multiple of 1/256: exactly representable in `f32`, so that contacts written
/// to a file stay exact.
pub fn q(x: f64) -> f64 {
    (x * 256.0).round() / 256.0
}

/// Collects meshes and nodes: the built-in scenes' generator, and a test's.
pub struct Builder {
    /// What was collected.
    pub scene: GenScene,
}

impl Builder {
    /// An empty scene lit by `light`.
    pub fn new(light: shadow_dm::LightDesc) -> Builder {
        Builder {
            scene: GenScene {
                meshes: Vec::new(),
                nodes: Vec::new(),
                lights: vec![light],
            },
        }
    }

    /// Adds a mesh of `faces` (not placed yet); returns its index.
    pub fn mesh(&mut self, name: &str, faces: Vec<Vec<DVec3>>, albedo: [f64; 3]) -> usize {
        self.scene.meshes.push(GenMesh {
            name: name.into(),
            faces,
            albedo,
        });
        self.scene.meshes.len() - 1
    }

    /// Places `mesh` at `at`, turned by `yaw` about the vertical axis.
    pub fn place(&mut self, name: &str, mesh: usize, at: DVec3, yaw: f64, is_static: bool) {
        self.place_full(
            name,
            mesh,
            at,
            DQuat::from_rotation_y(yaw),
            DVec3::ONE,
            is_static,
        );
    }

    /// Places `mesh` as a node with this translation, rotation and scale.
    pub fn place_full(
        &mut self,
        name: &str,
        mesh: usize,
        at: DVec3,
        rotation: DQuat,
        scale: DVec3,
        is_static: bool,
    ) {
        self.scene.nodes.push(GenNode {
            name: name.into(),
            mesh,
            translation: at,
            rotation,
            scale,
            is_static,
        });
    }

    /// A one-mesh object placed at the origin.
    pub fn object(
        &mut self,
        name: &str,
        faces: Vec<Vec<DVec3>>,
        albedo: [f64; 3],
        is_static: bool,
    ) {
        let m = self.mesh(name, faces, albedo);
        self.place(name, m, DVec3::ZERO, 0.0, is_static);
    }

    /// Floor (`size` x `size`, y = 0) and the left and right walls (height `h`), static.
    pub fn room(&mut self, size: f64, h: f64) {
        let s = 0.5 * size;
        let grey = [0.75, 0.75, 0.75];
        self.object(
            "floor",
            vec![rect(
                DVec3::ZERO,
                DVec3::new(0.0, 0.0, s),
                DVec3::new(s, 0.0, 0.0),
            )],
            grey,
            true,
        );
        self.object(
            "wall_left",
            vec![rect(
                DVec3::new(-s, 0.5 * h, 0.0),
                DVec3::new(0.0, 0.5 * h, 0.0),
                DVec3::new(0.0, 0.0, s),
            )],
            [0.7, 0.72, 0.8],
            true,
        );
        self.object(
            "wall_right",
            vec![rect(
                DVec3::new(s, 0.5 * h, 0.0),
                DVec3::new(0.0, 0.0, s),
                DVec3::new(0.0, 0.5 * h, 0.0),
            )],
            [0.8, 0.75, 0.7],
            true,
        );
    }
}
