//! The tiling cube broad phase (the paper's Section 3.2).

pub(crate) mod cube;
