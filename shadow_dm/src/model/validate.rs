//! Validation of input polygons: finite, planar, convex, non-degenerate.

use glam::DVec3;

use super::error::PolygonError;
use crate::geom::convexity::reflex_vertex;
use crate::geom::polygon::{self, Plane};
use crate::geom::tolerances::Tolerances;

/// A polygon that passed validation, with its derived quantities.
#[derive(Clone, Debug)]
pub(crate) struct CheckedPolygon {
    pub plane: Plane,
    pub area: f64,
    pub diameter: f64,
}

/// Checks that `vertices` form a finite, planar, convex, non-degenerate polygon and returns its
/// plane (normal by the right-hand rule on the vertex order), area and diameter.
pub(crate) fn check_polygon(
    vertices: &[DVec3],
    tol: &Tolerances,
) -> Result<CheckedPolygon, PolygonError> {
    if vertices.len() < 3 {
        return Err(PolygonError::TooFewVertices(vertices.len()));
    }
    for (i, v) in vertices.iter().enumerate() {
        if !v.is_finite() {
            return Err(PolygonError::NonFinite {
                vertex: i,
                value: v.to_array(),
            });
        }
    }
    let diameter = polygon::diameter(vertices);
    let newell = polygon::newell_normal(vertices);
    let area = 0.5 * newell.length();
    if !area.is_finite()
        || area.partial_cmp(&(tol.min_area_rel * diameter * diameter))
            != Some(std::cmp::Ordering::Greater)
    {
        return Err(PolygonError::ZeroArea { area, diameter });
    }
    let normal = newell / (2.0 * area);
    let plane = Plane::from_point_normal(polygon::centroid_of_vertices(vertices), normal);
    let tolerance =
        tol.planarity_rel * diameter + tol.f32_noise_rel * polygon::max_abs_coordinate(vertices);
    for (i, v) in vertices.iter().enumerate() {
        let distance = plane.distance(*v).abs();
        if distance > tolerance {
            return Err(PolygonError::NonPlanar {
                vertex: i,
                distance,
                tolerance,
            });
        }
    }
    check_convex(vertices, normal, tolerance)?;
    Ok(CheckedPolygon {
        plane,
        area,
        diameter,
    })
}

/// Convex, counter-clockwise about `normal`, winding once ([`reflex_vertex`]).
pub(crate) fn check_convex(
    vertices: &[DVec3],
    normal: DVec3,
    tolerance: f64,
) -> Result<(), PolygonError> {
    match reflex_vertex(vertices, normal, tolerance) {
        Some(vertex) => Err(PolygonError::NonConvex { vertex }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tol() -> Tolerances {
        Tolerances::default()
    }

    fn sq() -> Vec<DVec3> {
        vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        ]
    }

    #[test]
    fn a_square_passes_with_its_normal_and_area() {
        let c = check_polygon(&sq(), &tol()).unwrap();
        assert!((c.plane.normal - DVec3::Z).length() < 1e-15);
        assert!((c.area - 1.0).abs() < 1e-15);
    }

    #[test]
    fn collinear_vertices_are_allowed() {
        let mut p = sq();
        p.insert(1, DVec3::new(0.5, 0.0, 0.0));
        assert!(check_polygon(&p, &tol()).is_ok());
    }

    #[test]
    fn the_sharp_tip_of_a_thin_sliver_is_convex() {
        // Counter-clockwise, the tip (2, -1e-9) within the tolerance of the line through its
        // neighbours and turning back sharply, but truly to the left (a rim's sliver triangle,
        // as `game export` once produced); the same tip mirrored is a clockwise spike.
        let sliver = [DVec3::ZERO, DVec3::new(2.0, -1e-9, 0.0), DVec3::X];
        assert_eq!(check_convex(&sliver, DVec3::Z, 1e-6), Ok(()));
        let spike = [DVec3::ZERO, DVec3::new(2.0, 1e-9, 0.0), DVec3::X];
        assert!(check_convex(&spike, DVec3::Z, 1e-6).is_err());
    }

    #[test]
    fn bad_polygons_get_their_error() {
        let t = tol();
        assert_eq!(
            check_polygon(&sq()[..2], &t).unwrap_err(),
            PolygonError::TooFewVertices(2)
        );
        let mut nan = sq();
        nan[2].y = f64::NAN;
        assert!(matches!(
            check_polygon(&nan, &t),
            Err(PolygonError::NonFinite { vertex: 2, .. })
        ));
        let line = vec![DVec3::ZERO, DVec3::X, 2.0 * DVec3::X];
        assert!(matches!(
            check_polygon(&line, &t),
            Err(PolygonError::ZeroArea { .. })
        ));
        let mut bent = sq();
        bent[2].z = 0.006; // 6 mm over a 1 m square
        assert!(matches!(
            check_polygon(&bent, &t),
            Err(PolygonError::NonPlanar { vertex: _, .. })
        ));
        let dart = vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(2.0, 0.0, 0.0),
            DVec3::new(1.0, 0.5, 0.0),
            DVec3::new(1.0, 2.0, 0.0),
        ];
        assert!(matches!(
            check_polygon(&dart, &t),
            Err(PolygonError::NonConvex { .. })
        ));
        // A pentagram has only left turns but winds twice.
        let star: Vec<DVec3> = (0..5)
            .map(|i| {
                let a = (i as f64) * 4.0 * std::f64::consts::PI / 5.0;
                DVec3::new(a.cos(), a.sin(), 0.0)
            })
            .collect();
        assert!(matches!(
            check_polygon(&star, &t),
            Err(PolygonError::NonConvex { .. })
        ));
    }
}
