#![doc = include_str!("../README.md")]

pub use bevy_ecs;
pub mod lit_mesh;
pub mod names;
pub mod prelude;
#[cfg(feature = "render")]
pub mod render;
pub mod replay;
pub mod scene_io;
pub mod scenes;
pub mod shadow;
pub mod view;
