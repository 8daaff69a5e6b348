//! Picking (a ray cast against the scene's faces, with an obvhs BVH) and dragging an object
//! along a plane.

use std::time::Duration;

use glam::{Vec3, Vec3A};
use obvhs::BvhBuildParams;
use obvhs::bvh2::Bvh2;
use obvhs::bvh2::builder::build_bvh2;
use obvhs::ray::{Ray, RayHit};
use obvhs::triangle::Triangle;
use shadow_dm::{FaceId, ObjectId, Scene};

/// What a ray hit first.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pick {
    /// The object.
    pub object: ObjectId,
    /// Its face.
    pub face: FaceId,
    /// Where (world space).
    pub point: Vec3,
    /// Distance along the ray.
    pub t: f32,
}

/// A BVH over the triangles of the scene's faces (removed objects left out), as they are
/// when it is built: build a new one after objects moved.
pub struct Picker {
    bvh: Bvh2,
    tris: Vec<Triangle>,
    faces: Vec<FaceId>,
    objects: Vec<ObjectId>,
}

impl Picker {
    /// Builds the BVH over `scene` as it is now.
    pub fn new(scene: &Scene) -> Picker {
        let mut tris = Vec::new();
        let mut faces = Vec::new();
        let mut objects = Vec::new();
        for (i, f) in scene.faces().iter().enumerate() {
            if scene.object(f.object).removed {
                continue;
            }
            let v: Vec<Vec3A> = f.vertices.iter().map(|p| p.as_vec3().into()).collect();
            for k in 1..v.len().saturating_sub(1) {
                tris.push(Triangle {
                    v0: v[0],
                    v1: v[k],
                    v2: v[k + 1],
                });
                faces.push(FaceId(i as u32));
                objects.push(f.object);
            }
        }
        let bvh = if tris.is_empty() {
            Bvh2::default()
        } else {
            let aabbs: Vec<_> = tris.iter().map(Triangle::aabb).collect();
            build_bvh2(
                &aabbs,
                BvhBuildParams::fast_build(),
                &mut Duration::default(),
            )
        };
        Picker {
            bvh,
            tris,
            faces,
            objects,
        }
    }

    /// The first face the ray from `origin` along `dir` hits.
    pub fn pick(&self, origin: Vec3, dir: Vec3) -> Option<Pick> {
        if self.tris.is_empty() {
            return None;
        }
        let ray = Ray::new_inf(origin.into(), dir.normalize().into());
        let mut hit = RayHit::none();
        let idx = &self.bvh.primitive_indices;
        if !self.bvh.ray_traverse(ray, &mut hit, |r, p| {
            self.tris[idx[p] as usize].intersect(r)
        }) {
            return None;
        }
        let k = idx[hit.primitive_id as usize] as usize;
        Some(Pick {
            object: self.objects[k],
            face: self.faces[k],
            point: origin + hit.t * dir.normalize(),
            t: hit.t,
        })
    }
}

/// Dragging an object with the mouse: the grabbed point follows the mouse ray on a plane, a
/// horizontal one through the grabbed point (along the floor) or, `vertical`, one through it
/// facing the camera with only the height changing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DragPlane {
    /// The grabbed point, where the drag started.
    pub grab: Vec3,
    /// Move up and down instead of along the floor.
    pub vertical: bool,
}

impl DragPlane {
    /// How far the grabbed point has moved when the mouse ray is `(origin, dir)` and the
    /// camera looks along `forward`; `None` when the ray runs (nearly) parallel to the plane
    /// or meets it behind the camera.
    pub fn offset(&self, origin: Vec3, dir: Vec3, forward: Vec3) -> Option<Vec3> {
        let n = if self.vertical {
            let h = Vec3::new(forward.x, 0.0, forward.z);
            if h.length() < 1e-6 {
                return None;
            }
            h.normalize()
        } else {
            Vec3::Y
        };
        let den = n.dot(dir);
        if den.abs() < 1e-6 {
            return None;
        }
        let t = n.dot(self.grab - origin) / den;
        if t <= 0.0 {
            return None;
        }
        let d = origin + t * dir - self.grab;
        Some(if self.vertical {
            Vec3::new(0.0, d.y, 0.0)
        } else {
            Vec3::new(d.x, 0.0, d.z)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_horizontal_drag_follows_the_ray_on_the_floor_plane() {
        let d = DragPlane {
            grab: Vec3::new(1.0, 0.5, 2.0),
            vertical: false,
        };
        let o = Vec3::new(0.0, 5.0, 0.0);
        let target = Vec3::new(3.0, 0.5, -1.0);
        let off = d.offset(o, (target - o).normalize(), Vec3::NEG_Z).unwrap();
        assert!((off - Vec3::new(2.0, 0.0, -3.0)).length() < 1e-5);
        // Looking up, away from the plane: no offset.
        assert!(d.offset(o, Vec3::Y, Vec3::NEG_Z).is_none());
        let v = DragPlane {
            vertical: true,
            ..d
        };
        let up = Vec3::new(1.0, 1.5, 2.0);
        let o2 = Vec3::new(1.0, 0.5, 8.0);
        let off = v.offset(o2, (up - o2).normalize(), Vec3::NEG_Z).unwrap();
        assert!((off - Vec3::new(0.0, 1.0, 0.0)).length() < 1e-5);
    }
}
