//! A BVH over the scene's faces (obvhs), queried with the pyramid from a point to the light
//! (the exact reference) or with a segment (Monte Carlo shadow rays).

use std::time::Duration;

use glam::{DVec3, Vec3A};
use obvhs::BvhBuildParams;
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
use obvhs::bvh2::builder::build_bvh2;
use obvhs::ray::Ray;

use crate::geom::polygon;
use crate::geom::tolerances::{BVH_BOX_PAD_REL, BVH_CULL_SLACK_REL, BVH_RAY_OVERRUN};
use crate::model::FaceId;
use crate::scene::Scene;

/// A BVH over face bounding boxes. Boxes are stored in `f32`, padded outwards so that every
/// `f64` point of a face lies inside its box.
pub struct FaceBvh {
    bvh: Bvh2,
    /// Per BVH primitive slot, the face id.
    prim_faces: Vec<u32>,
}

/// A convex region bounded by planes `normal . p >= offset` (each test is conservative).
pub(crate) struct ConvexRegion {
    planes: Vec<(DVec3, f64)>,
    lo: DVec3,
    hi: DVec3,
}

impl ConvexRegion {
    /// The pyramid with `apex` over the convex polygon `base` (any orientation), as half-spaces,
    /// with bounding box.
    pub(crate) fn pyramid(apex: DVec3, base: &[DVec3]) -> ConvexRegion {
        let inside = polygon::centroid_of_vertices(base);
        let mut planes = Vec::with_capacity(base.len() + 1);
        let n = base.len();
        for i in 0..n {
            let a = base[i];
            let b = base[(i + 1) % n];
            let m = (a - apex).cross(b - apex);
            let m = if m.dot(inside - apex) < 0.0 { -m } else { m };
            planes.push((m, m.dot(apex)));
        }
        let bn = polygon::newell_normal(base);
        let bn = if bn.dot(apex - inside) < 0.0 { -bn } else { bn };
        planes.push((bn, bn.dot(inside)));
        let (mut lo, mut hi) = polygon::bounds(base);
        lo = lo.min(apex);
        hi = hi.max(apex);
        ConvexRegion { planes, lo, hi }
    }

    /// False only if the box `[lo, hi]` certainly misses the region. `slack` widens the region.
    fn may_touch_box(&self, lo: DVec3, hi: DVec3, slack: f64) -> bool {
        if lo.x > self.hi.x + slack
            || lo.y > self.hi.y + slack
            || lo.z > self.hi.z + slack
            || hi.x < self.lo.x - slack
            || hi.y < self.lo.y - slack
            || hi.z < self.lo.z - slack
        {
            return false;
        }
        for &(m, off) in &self.planes {
            // The box corner furthest along m.
            let far = DVec3::new(
                if m.x >= 0.0 { hi.x } else { lo.x },
                if m.y >= 0.0 { hi.y } else { lo.y },
                if m.z >= 0.0 { hi.z } else { lo.z },
            );
            if m.dot(far) - off < -slack * m.length() {
                return false;
            }
        }
        true
    }
}

fn to_vec3a(v: DVec3) -> Vec3A {
    Vec3A::new(v.x as f32, v.y as f32, v.z as f32)
}

fn from_vec3a(v: Vec3A) -> DVec3 {
    DVec3::new(v.x as f64, v.y as f64, v.z as f64)
}

impl FaceBvh {
    /// A BVH holding nothing.
    pub fn empty() -> FaceBvh {
        FaceBvh {
            bvh: Bvh2::default(),
            prim_faces: Vec::new(),
        }
    }

    /// Builds the BVH over the faces of `scene`'s objects (a removed object's faces are left
    /// out: they cast no shadow).
    pub fn new(scene: &Scene) -> FaceBvh {
        let live: Vec<u32> = (0..scene.faces().len() as u32)
            .filter(|&i| !scene.object(scene.face(FaceId(i)).object).removed)
            .collect();
        let aabbs: Vec<Aabb> = live
            .iter()
            .map(|&i| {
                let f = scene.face(FaceId(i));
                let (lo, hi) = polygon::bounds(&f.vertices);
                let pad = BVH_BOX_PAD_REL * (hi - lo).length()
                    + BVH_BOX_PAD_REL * polygon::max_abs_coordinate(&[lo, hi]);
                let lo = to_vec3a(lo - DVec3::splat(pad));
                let hi = to_vec3a(hi + DVec3::splat(pad));
                Aabb::new(lo, hi)
            })
            .collect();
        if aabbs.is_empty() {
            return FaceBvh {
                bvh: Bvh2::default(),
                prim_faces: Vec::new(),
            };
        }
        let bvh = build_bvh2(
            &aabbs,
            BvhBuildParams::medium_build(),
            &mut Duration::default(),
        );
        let prim_faces = bvh
            .primitive_indices
            .iter()
            .map(|&k| live[k as usize])
            .collect();
        FaceBvh { bvh, prim_faces }
    }

    /// Calls `visit` for every face whose box may touch `region`.
    pub(crate) fn for_each_in_region(&self, region: &ConvexRegion, mut visit: impl FnMut(FaceId)) {
        let nodes = &self.bvh.nodes;
        if nodes.is_empty() {
            return;
        }
        let slack = BVH_CULL_SLACK_REL * (region.hi - region.lo).length();
        let mut stack: Vec<u32> = Vec::with_capacity(64);
        stack.push(0);
        while let Some(i) = stack.pop() {
            let node = &nodes[i as usize];
            let b = node.aabb();
            if !region.may_touch_box(from_vec3a(b.min), from_vec3a(b.max), slack) {
                continue;
            }
            if node.is_leaf() {
                for k in node.first_index..node.first_index + node.prim_count {
                    visit(FaceId(self.prim_faces[k as usize]));
                }
            } else {
                stack.push(node.first_index);
                stack.push(node.first_index + 1);
            }
        }
    }

    /// Calls `visit` for every face whose box may overlap the box `[lo, hi]`.
    pub fn for_each_in_box(&self, lo: DVec3, hi: DVec3, mut visit: impl FnMut(FaceId)) {
        if self.bvh.nodes.is_empty() {
            return;
        }
        let pad = BVH_BOX_PAD_REL * (hi - lo).length();
        let b = Aabb::new(
            to_vec3a(lo - DVec3::splat(pad)),
            to_vec3a(hi + DVec3::splat(pad)),
        );
        self.bvh.aabb_traverse(b, |bvh, node| {
            let n = &bvh.nodes[node as usize];
            for k in n.first_index..n.first_index + n.prim_count {
                visit(FaceId(self.prim_faces[k as usize]));
            }
            true
        });
    }

    /// True if `hit(face)` is true for some face whose box the segment `from -> to` may cross.
    pub fn any_on_segment(
        &self,
        from: DVec3,
        to: DVec3,
        mut hit: impl FnMut(FaceId) -> bool,
    ) -> bool {
        if self.bvh.nodes.is_empty() {
            return false;
        }
        let d = to - from;
        let ray = Ray::new(
            to_vec3a(from),
            to_vec3a(d),
            -BVH_RAY_OVERRUN,
            1.0 + BVH_RAY_OVERRUN,
        );
        let miss = self.bvh.ray_traverse_miss(ray, |_ray, prim| {
            if hit(FaceId(self.prim_faces[prim])) {
                0.5
            } else {
                f32::INFINITY
            }
        });
        !miss
    }

    /// The nearest face hit by the ray `origin + t dir`, `t > t_min`, with its `t` (`f64` test
    /// on the candidates from the `f32` BVH).
    pub fn closest_hit(
        &self,
        origin: DVec3,
        dir: DVec3,
        t_min: f64,
        mut hit: impl FnMut(FaceId, DVec3, DVec3) -> Option<f64>,
    ) -> Option<(FaceId, f64)> {
        if self.bvh.nodes.is_empty() {
            return None;
        }
        let ray = Ray::new(to_vec3a(origin), to_vec3a(dir), t_min as f32, f32::INFINITY);
        let mut best: Option<(FaceId, f64)> = None;
        self.bvh.ray_traverse_anyhit(ray, |_ray, prim| {
            let f = FaceId(self.prim_faces[prim]);
            if let Some(t) = hit(f, origin, dir)
                && t > t_min
                && best.is_none_or(|(_, bt)| t < bt)
            {
                best = Some((f, t));
            }
        });
        best
    }
}
