//! DM-trees: the single tree of an occluder on a receiver, and the receiver's total tree.

pub mod arrangement;
mod hidden;
pub mod receiver;
pub mod single;
