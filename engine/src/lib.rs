#![doc = include_str!("../README.md")]

pub mod scene_io;
pub mod scenes;
