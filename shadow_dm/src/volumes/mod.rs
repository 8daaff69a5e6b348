//! Shadow volumes of an occluder on a receiver (emitter-EV critical surfaces).

mod ev_planes;
pub(crate) mod frame;
pub(crate) mod light_hull;
pub(crate) mod shadow;
mod shadow_edges;
mod slab;
pub(crate) mod solid;
