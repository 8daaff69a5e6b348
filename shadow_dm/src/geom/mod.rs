//! Geometry kernel: predicates, tolerances, convex polygon operations, point and ray tests
//! against polygons, and area-uniform points of them.

pub(crate) mod convexity;
pub(crate) mod line2;
pub(crate) mod merge;
pub(crate) mod point_tests;
pub(crate) mod poly2d;
pub(crate) mod polygon;
pub(crate) mod polygon_sampling;
pub(crate) mod predicates;
pub(crate) mod tolerances;
