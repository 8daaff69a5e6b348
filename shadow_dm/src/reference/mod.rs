//! The exact irradiance reference and its independent Monte Carlo check.

pub(crate) mod edge_batch;
pub(crate) mod exact;
pub(crate) mod face_bvh;
pub(crate) mod lambert;
pub(crate) mod monte_carlo;
