//! Shadow volumes of an occluder on a receiver (emitter-EV critical surfaces).

pub mod frame;
pub mod light_hull;
pub mod shadow;
pub mod solid;
