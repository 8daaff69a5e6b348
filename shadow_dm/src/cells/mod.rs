//! A receiver's cells: the half-edge subdivision (`dcel`), built as the arrangement of the
//! discontinuity segments (`arrangement`, the default) or as the paper's DM-tree (`dm_tree`,
//! merging the single tree of each occluder, `single`; also what drag frames merge into).

pub(crate) mod arrangement;
pub(crate) mod dcel;
pub(crate) mod dm_tree;
mod grid;
mod hidden;
pub(crate) mod parts;
pub(crate) mod single;
