//! Scoring methods against the exact reference.

pub mod accuracy;
pub mod guard;
pub mod sampling;
