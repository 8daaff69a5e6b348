//! Scoring methods against the exact reference.

pub(crate) mod accuracy;
pub(crate) mod guard;
pub(crate) mod sampling;
