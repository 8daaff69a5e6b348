//! Planar polygons in 3-D (`f64`): normals, areas, planes, clipping.

use glam::{DVec2, DVec3};

use super::predicates::Sign;

/// Newell's normal of a polygon: its direction follows the right-hand rule on the vertex order,
/// its length is twice the polygon's area. Robust for nearly collinear first vertices.
pub(crate) fn newell_normal(vertices: &[DVec3]) -> DVec3 {
    let mut n = DVec3::ZERO;
    let c = centroid_of_vertices(vertices);
    for i in 0..vertices.len() {
        let a = vertices[i] - c;
        let b = vertices[(i + 1) % vertices.len()] - c;
        n += a.cross(b);
    }
    n
}

/// Mean of the vertices (not the area centroid).
pub(crate) fn centroid_of_vertices(vertices: &[DVec3]) -> DVec3 {
    if vertices.is_empty() {
        return DVec3::ZERO;
    }
    vertices.iter().copied().sum::<DVec3>() / vertices.len() as f64
}

/// Area centroid of a planar polygon (fan of triangles from the first vertex).
pub(crate) fn area_centroid(vertices: &[DVec3]) -> DVec3 {
    let mut total = 0.0;
    let mut acc = DVec3::ZERO;
    for i in 1..vertices.len().saturating_sub(1) {
        let a = vertices[0];
        let b = vertices[i];
        let c = vertices[i + 1];
        let w = (b - a).cross(c - a).length();
        total += w;
        acc += w * (a + b + c) / 3.0;
    }
    if total > 0.0 {
        acc / total
    } else {
        centroid_of_vertices(vertices)
    }
}

/// Diagonal of the axis-aligned bounding box: the length scale of a polygon.
pub(crate) fn diameter(vertices: &[DVec3]) -> f64 {
    let (lo, hi) = bounds(vertices);
    (hi - lo).length()
}

/// Axis-aligned bounds `(min, max)`.
pub(crate) fn bounds(vertices: &[DVec3]) -> (DVec3, DVec3) {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for v in vertices {
        lo = lo.min(*v);
        hi = hi.max(*v);
    }
    (lo, hi)
}

/// Largest absolute coordinate: the scale of `f32` rounding noise in these positions.
pub(crate) fn max_abs_coordinate(vertices: &[DVec3]) -> f64 {
    vertices
        .iter()
        .map(|v| v.abs().max_element())
        .fold(0.0, f64::max)
}

/// An oriented plane `normal . x = offset` with a unit normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// Unit normal.
    pub normal: DVec3,
    /// Offset along the normal.
    pub offset: f64,
}

impl Plane {
    /// The plane through `point` with (unit) `normal`.
    pub fn from_point_normal(point: DVec3, normal: DVec3) -> Plane {
        Plane {
            normal,
            offset: normal.dot(point),
        }
    }

    /// Signed distance of `p` (positive in front).
    #[inline]
    pub fn distance(&self, p: DVec3) -> f64 {
        self.normal.dot(p) - self.offset
    }
}

/// An orthonormal frame `(e1, e2, n)`, right-handed, on a plane with unit normal `n`.
pub fn orthonormal_frame(n: DVec3) -> (DVec3, DVec3) {
    let helper = if n.x.abs() < 0.6 {
        DVec3::X
    } else if n.y.abs() < 0.6 {
        DVec3::Y
    } else {
        DVec3::Z
    };
    let e1 = helper.cross(n).normalize();
    let e2 = n.cross(e1);
    (e1, e2)
}

/// Projects 3-D points of a plane with normal `n` to 2-D by dropping the dominant axis of `n`,
/// keeping orientation: a loop counter-clockwise about `n` stays counter-clockwise.
/// Exact (no arithmetic), so exact 2-D predicates on the result are exact on the input.
#[derive(Clone, Copy, Debug)]
pub(crate) struct AxisProjection {
    u: usize,
    v: usize,
}

impl AxisProjection {
    /// The projection for a plane with normal `n` (any length, non-zero).
    pub(crate) fn new(n: DVec3) -> AxisProjection {
        let a = n.abs();
        let axis = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let (mut u, mut v) = ((axis + 1) % 3, (axis + 2) % 3);
        if n[axis] < 0.0 {
            std::mem::swap(&mut u, &mut v);
        }
        AxisProjection { u, v }
    }

    /// The 2-D image of `p`.
    #[inline]
    pub(crate) fn project(&self, p: DVec3) -> DVec2 {
        DVec2::new(p[self.u], p[self.v])
    }
}

/// Clips a convex polygon to where the affine function `signed` is `>= 0` (Sutherland-Hodgman),
/// writing the result to `out` (cleared first). Works for any vector type: 3-D points, 2-D
/// points, homogeneous coordinates. Only strictly opposite signs create a new vertex, so the
/// interpolation parameter is always finite.
pub(crate) fn clip_convex_by<V>(vertices: &[V], signed: impl Fn(V) -> f64, out: &mut Vec<V>)
where
    V: Copy
        + std::ops::Add<Output = V>
        + std::ops::Sub<Output = V>
        + std::ops::Mul<f64, Output = V>,
{
    out.clear();
    let n = vertices.len();
    if n == 0 {
        return;
    }
    // Mostly nothing is cut: then the polygon is copied whole, as the walk below would.
    if vertices
        .iter()
        .all(|&v| Sign::of(signed(v)) != Sign::Negative)
    {
        out.extend_from_slice(vertices);
        return;
    }
    let cut = |a: V, da: f64, b: V, db: f64| a + (b - a) * (da / (da - db));
    let mut prev = vertices[n - 1];
    let mut prev_d = signed(prev);
    for &cur in vertices {
        let cur_d = signed(cur);
        let (sp, sc) = (Sign::of(prev_d), Sign::of(cur_d));
        if sc != Sign::Negative {
            if sp == Sign::Negative && sc == Sign::Positive {
                out.push(cut(prev, prev_d, cur, cur_d));
            }
            out.push(cur);
        } else if sp == Sign::Positive {
            out.push(cut(prev, prev_d, cur, cur_d));
        }
        prev = cur;
        prev_d = cur_d;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn newell_normal_of_unit_square_is_twice_its_area() {
        let sq = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        ];
        let n = newell_normal(&sq);
        assert!((n - DVec3::new(0.0, 0.0, 2.0)).length() < 1e-15);
        assert!((area_centroid(&sq) - DVec3::new(0.5, 0.5, 0.0)).length() < 1e-15);
    }

    #[test]
    fn axis_projection_keeps_orientation() {
        for n in [
            DVec3::X,
            -DVec3::X,
            DVec3::Y,
            -DVec3::Y,
            DVec3::Z,
            -DVec3::Z,
        ] {
            let (e1, e2) = orthonormal_frame(n);
            let tri = [DVec3::ZERO, e1, e2];
            assert!(newell_normal(&tri).dot(n) > 0.0);
            let p = AxisProjection::new(n);
            let a = p.project(tri[0]);
            let b = p.project(tri[1]);
            let c = p.project(tri[2]);
            assert!((b - a).perp_dot(c - a) > 0.0, "normal {n}");
        }
    }

    #[test]
    fn clipping_a_square_in_half() {
        let sq = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        ];
        let mut out = Vec::new();
        clip_convex_by(&sq, |p| p.x - 0.25, &mut out);
        assert_eq!(out.len(), 4);
        assert!((newell_normal(&out).z / 2.0 - 0.75).abs() < 1e-15);
        clip_convex_by(&sq, |p| -1.0 - p.x, &mut out);
        assert!(out.is_empty());
    }
}
