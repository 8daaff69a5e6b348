//! The exact irradiance reference and its independent Monte Carlo check.

pub mod exact;
pub mod face_bvh;
pub mod lambert;
pub mod monte_carlo;
