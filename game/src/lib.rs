#![doc = include_str!("../README.md")]

pub mod args;
pub mod cli;
pub mod common;
pub mod measure;
pub mod raycast;
pub mod report;
pub mod viewer;
