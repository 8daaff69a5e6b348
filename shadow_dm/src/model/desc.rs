//! Unvalidated scene descriptions: what a caller (a loader, a generator, a test) hands in.

use glam::DVec3;

/// One convex planar polygon of an object, counter-clockwise seen from its front.
#[derive(Clone, Debug, PartialEq)]
pub struct FaceDesc {
    /// Vertices in world space.
    pub vertices: Vec<DVec3>,
    /// Diffuse reflectance (linear RGB), for rendering.
    pub albedo: [f64; 3],
}

/// A rigid object: a named set of faces.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectDesc {
    /// Name (a glTF node name, or a generated one).
    pub name: String,
    /// Its faces.
    pub faces: Vec<FaceDesc>,
    /// Static objects cannot be dragged.
    pub is_static: bool,
}

/// The area light: a convex polygon emitting from its front (counter-clockwise) side.
#[derive(Clone, Debug, PartialEq)]
pub struct LightDesc {
    /// Vertices in world space, counter-clockwise seen from the side it lights.
    pub vertices: Vec<DVec3>,
    /// Scalar radiance `L`.
    pub radiance: f64,
    /// Colour, with a maximum component of 1.
    pub color: [f64; 3],
}

/// A whole scene before validation.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SceneDesc {
    /// The objects.
    pub objects: Vec<ObjectDesc>,
    /// The area lights (at least one); irradiance is the sum over them.
    pub lights: Vec<LightDesc>,
}

impl FaceDesc {
    /// A grey face.
    pub fn new(vertices: Vec<DVec3>) -> FaceDesc {
        FaceDesc {
            vertices,
            albedo: [0.8, 0.8, 0.8],
        }
    }
}

impl ObjectDesc {
    /// An axis-aligned box from `lo` to `hi` (6 outward faces), movable.
    pub fn cuboid(name: impl Into<String>, lo: DVec3, hi: DVec3) -> ObjectDesc {
        let c = |i: usize| {
            DVec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            )
        };
        // Corner index bits: x = 1, y = 2, z = 4. Loops counter-clockwise seen from outside.
        let quads: [[usize; 4]; 6] = [
            [0, 4, 6, 2], // -x
            [1, 3, 7, 5], // +x
            [0, 1, 5, 4], // -y
            [2, 6, 7, 3], // +y
            [0, 2, 3, 1], // -z
            [4, 5, 7, 6], // +z
        ];
        ObjectDesc {
            name: name.into(),
            faces: quads
                .iter()
                .map(|q| FaceDesc::new(q.iter().map(|&i| c(i)).collect()))
                .collect(),
            is_static: false,
        }
    }

    /// A single one-sided quad (an open card), counter-clockwise as given.
    pub fn quad(name: impl Into<String>, corners: [DVec3; 4]) -> ObjectDesc {
        ObjectDesc {
            name: name.into(),
            faces: vec![FaceDesc::new(corners.to_vec())],
            is_static: false,
        }
    }

    /// A square floor named `floor`, of half-side `half`, at y = 0, facing up.
    pub fn square_floor(half: f64) -> ObjectDesc {
        ObjectDesc::quad(
            "floor",
            [
                DVec3::new(-half, 0.0, half),
                DVec3::new(half, 0.0, half),
                DVec3::new(half, 0.0, -half),
                DVec3::new(-half, 0.0, -half),
            ],
        )
    }

    /// Marks the object static.
    pub fn fixed(mut self) -> ObjectDesc {
        self.is_static = true;
        self
    }
}

impl LightDesc {
    /// A rectangle centred at `center` spanned by half-extents `u` and `v`; it emits towards
    /// `u x v`.
    pub fn rectangle(center: DVec3, u: DVec3, v: DVec3, radiance: f64) -> LightDesc {
        LightDesc {
            vertices: vec![
                center - u - v,
                center + u - v,
                center + u + v,
                center - u + v,
            ],
            radiance,
            color: [1.0, 1.0, 1.0],
        }
    }
}
