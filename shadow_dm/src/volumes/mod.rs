//! Shadow volumes of an occluder on a receiver (emitter-EV critical surfaces).

mod ev_planes;
pub mod frame;
pub mod light_hull;
pub mod shadow;
mod shadow_edges;
mod slab;
pub mod solid;
