//! The scene model: validated faces, objects and the area light.

pub(crate) mod desc;
pub(crate) mod error;
pub(crate) mod validate;

use glam::DVec3;

use crate::geom::polygon::Plane;

/// Index of a face in [`crate::Scene::faces`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FaceId(pub u32);

/// Index of an object in [`crate::Scene::objects`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ObjectId(pub u32);

/// A validated convex planar face.
#[derive(Clone, Debug)]
pub struct Face {
    /// Vertices, counter-clockwise about `plane.normal`.
    pub vertices: Vec<DVec3>,
    /// The face's plane; the normal points out of its front.
    pub plane: Plane,
    /// Area.
    pub area: f64,
    /// Bounding-box diagonal.
    pub diameter: f64,
    /// The object it belongs to.
    pub object: ObjectId,
    /// Diffuse reflectance (linear RGB).
    pub albedo: [f64; 3],
    /// Vertices at rest (as given); `vertices` is the object's transform applied to them.
    pub rest: Vec<DVec3>,
    /// The convex solid of its object it bounds, if any: faces that share an edge form one
    /// part, and a part that is closed, with no vertex in front of any of its faces' planes,
    /// is a convex solid, numbered within the object from 0 (the shadow of such a solid from
    /// a point is one convex region).
    pub solid: Option<u32>,
    /// Per edge (`k`: from corner `k` to `k + 1`), the face of its object that shares it in
    /// the opposite direction, if exactly one does (an index into the object's faces).
    pub(crate) twins: Vec<Option<u32>>,
    /// Per corner, the faces of its object around it (themselves included), where every edge
    /// there has a twin; `None` on the surface's border.
    pub(crate) fans: Vec<Option<Vec<u32>>>,
}

impl Face {
    /// Whether `p`, projected along the face's normal, lies in the face (its edges
    /// included).
    pub fn contains(&self, p: DVec3) -> bool {
        crate::geom::point_tests::point_in_convex(p, &self.vertices, self.plane.normal)
    }

    /// Whether `p` lies within `eps` of the face's plane and, projected, in the face.
    pub fn is_near(&self, p: DVec3, eps: f64) -> bool {
        crate::geom::point_tests::point_near_polygon(p, &self.vertices, &self.plane, eps)
    }

    /// Where the ray `origin + t dir` meets the face, if it does (`t` of any sign).
    pub fn ray_hit(&self, origin: DVec3, dir: DVec3) -> Option<f64> {
        crate::geom::point_tests::ray_polygon_t(origin, dir, &self.vertices, &self.plane)
    }

    /// Its axis-aligned bounding box.
    pub fn bounds(&self) -> (DVec3, DVec3) {
        crate::geom::polygon::bounds(&self.vertices)
    }

    /// A point uniformly distributed over the face.
    pub fn random_point(&self, rng: &mut impl rand::Rng) -> DVec3 {
        crate::geom::polygon_sampling::point_in_polygon(&self.vertices, rng)
    }
}

/// A validated rigid object.
#[derive(Clone, Debug)]
pub struct Object {
    /// Name.
    pub name: String,
    /// Its faces, `first_face .. first_face + face_count` in [`crate::Scene::faces`].
    pub first_face: u32,
    /// Number of faces.
    pub face_count: u32,
    /// Static objects cannot be dragged.
    pub is_static: bool,
    /// Every edge is shared by exactly two faces with opposite directions: a closed,
    /// consistently oriented solid, whose back faces may be dropped as occluders.
    pub closed: bool,
    /// Its transform relative to its rest position (identity as built).
    pub transform: glam::DAffine3,
    /// Removed objects keep their id and faces, but take no part in shadows.
    pub removed: bool,
}

impl Object {
    /// The ids of its faces.
    pub fn face_ids(&self) -> impl Iterator<Item = FaceId> + use<> {
        (self.first_face..self.first_face + self.face_count).map(FaceId)
    }
}

/// The validated area light.
#[derive(Clone, Debug)]
pub struct AreaLight {
    /// Vertices, counter-clockwise about `plane.normal`, which points to the lit side.
    pub vertices: Vec<DVec3>,
    /// The light's plane, normal towards the side it lights.
    pub plane: Plane,
    /// Area.
    pub area: f64,
    /// Scalar radiance `L`.
    pub radiance: f64,
    /// Colour (maximum component 1).
    pub color: [f64; 3],
}

impl AreaLight {
    /// Whether `p`, projected along the light's normal, lies in the light polygon.
    pub fn contains(&self, p: DVec3) -> bool {
        crate::geom::point_tests::point_in_convex(p, &self.vertices, self.plane.normal)
    }
}
