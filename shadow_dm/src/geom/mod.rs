//! Geometry kernel: predicates, tolerances and convex polygon operations.

pub mod line2;
pub mod merge;
pub mod poly2d;
pub mod polygon;
pub mod predicates;
pub mod tolerances;
