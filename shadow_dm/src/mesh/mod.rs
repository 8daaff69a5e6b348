//! Receiver meshes: a receiver's cells as triangles with a value at each corner, and the
//! overlay of several lights' meshes of one receiver.

pub(crate) mod overlay;
pub(crate) mod triangles;
