//! Ordering the faces front-to-back from the area light (the paper's Section 3.1).

pub(crate) mod bsp;
