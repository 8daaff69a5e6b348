//! Geometry kernel: predicates, tolerances, convex polygon operations, point and ray tests
//! against polygons, and area-uniform points of them.

pub mod convexity;
pub mod line2;
pub mod merge;
pub mod point_tests;
pub mod poly2d;
pub mod polygon;
pub mod polygon_sampling;
pub mod predicates;
pub mod tolerances;
