//! A receiver's 2-D frame: its plane, an orthonormal basis in it, and its polygon in 2-D.

use glam::{DVec2, DVec3};

use crate::geom::line2::Line2;
use crate::geom::polygon::{self, Plane};
use crate::model::Face;

/// A 3-D half-space restricted to the receiver's plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Restricted {
    /// The half-plane in front of this line.
    Line(Line2),
    /// The plane is parallel to the receiver, which lies wholly inside.
    All,
    /// The plane is parallel to the receiver, which lies wholly outside.
    Nothing,
}

/// The frame of a receiver face; the face is counter-clockwise in `(e1, e2)`.
#[derive(Clone, Debug)]
pub struct ReceiverFrame {
    /// Origin (the face's vertex centroid).
    pub origin: DVec3,
    /// First axis.
    pub e1: DVec3,
    /// Second axis; `e1 x e2` is the face normal.
    pub e2: DVec3,
    /// The face's plane.
    pub plane: Plane,
    /// The face in 2-D.
    pub poly: Vec<DVec2>,
}

impl ReceiverFrame {
    /// The frame of `face`.
    pub fn new(face: &Face) -> ReceiverFrame {
        ReceiverFrame::with_axes(
            polygon::centroid_of_vertices(&face.vertices),
            face.plane,
            polygon::orthonormal_frame(face.plane.normal),
            &face.vertices,
        )
    }

    /// A frame on `plane` with the given origin and axes (`e1 x e2` = the plane's normal),
    /// holding the polygon `vertices` (counter-clockwise about the normal).
    pub fn with_axes(
        origin: DVec3,
        plane: Plane,
        (e1, e2): (DVec3, DVec3),
        vertices: &[DVec3],
    ) -> ReceiverFrame {
        let mut f = ReceiverFrame {
            origin,
            e1,
            e2,
            plane,
            poly: Vec::new(),
        };
        f.poly = vertices.iter().map(|&v| f.to_2d(v)).collect();
        f
    }

    /// The 2-D bounding box of the face.
    pub fn bounds(&self) -> (DVec2, DVec2) {
        crate::geom::poly2d::bounds(&self.poly)
    }

    /// 2-D coordinates of a 3-D point (projected onto the plane).
    pub fn to_2d(&self, p: DVec3) -> DVec2 {
        let d = p - self.origin;
        DVec2::new(d.dot(self.e1), d.dot(self.e2))
    }

    /// The 3-D point of the plane at 2-D coordinates `p`.
    pub fn to_3d(&self, p: DVec2) -> DVec3 {
        self.origin + self.e1 * p.x + self.e2 * p.y
    }

    /// The restriction to the receiver's plane of the 3-D half-space `sign * (n . y - c) >= 0`.
    pub(crate) fn restrict(&self, n: DVec3, c: f64, sign: f64) -> Restricted {
        let a = DVec2::new(n.dot(self.e1), n.dot(self.e2)) * sign;
        let off = (n.dot(self.origin) - c) * sign;
        let scale = n.length();
        if a.length() <= crate::geom::tolerances::PARALLEL_REL * scale {
            return if off >= 0.0 {
                Restricted::All
            } else {
                Restricted::Nothing
            };
        }
        match Line2::from_coefficients(a, off) {
            Some(l) => Restricted::Line(l),
            None => Restricted::All,
        }
    }

    /// Homogeneous 2-D coordinates `(U, V, W)` of the central projection of `v` from `l` onto
    /// the receiver's plane: `W = d(l) - d(v)` (positive when `v` lies strictly between `l` and
    /// the plane); divide by `W` for the point.
    pub(crate) fn project_hom(&self, l: DVec3, v: DVec3) -> DVec3 {
        let dl = self.plane.distance(l);
        let dv = self.plane.distance(v);
        let x = (v - self.origin) * dl - (l - self.origin) * dv;
        DVec3::new(x.dot(self.e1), x.dot(self.e2), dl - dv)
    }
}
