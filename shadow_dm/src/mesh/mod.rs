//! Receiver meshes: the half-edge subdivision of a receiver into cells, and its triangles.

pub mod dcel;
pub mod overlay;
pub mod refine;
pub mod triangles;
