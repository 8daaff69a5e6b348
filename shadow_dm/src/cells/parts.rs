//! What the arrangement takes in: each shadow to arrange (a [`Piece`]) and the segments it
//! inserts ([`Part`]), with the interval arithmetic that trims them.

use glam::DVec2;

use crate::model::ObjectId;
use crate::volumes::shadow::SingleShadow;

/// One shadow to arrange: an occluder face's, or the umbra of a convex solid (`solid`: its
/// region is all umbra and lists `shadow.occluder` as an umbra occluder).
pub(crate) struct Piece<'a> {
    pub shadow: &'a SingleShadow,
    pub object: ObjectId,
    pub solid: bool,
    /// The occluder face (what may hide another shadow's events).
    pub face: &'a crate::model::Face,
}

/// A segment to insert, and what made it.
pub(crate) struct Part {
    pub(crate) a: DVec2,
    pub(crate) b: DVec2,
    pub(crate) carrier: u32,
}

/// Takes the interval `h0..h1` out of the disjoint intervals `keep`; whether it met any.
pub(crate) fn take_out(keep: &mut Vec<(f64, f64)>, (h0, h1): (f64, f64)) -> bool {
    let mut met = false;
    let mut next = Vec::with_capacity(keep.len() + 1);
    for &(t0, t1) in keep.iter() {
        if h1 <= t0 || h0 >= t1 {
            next.push((t0, t1));
            continue;
        }
        met = true;
        if h0 > t0 {
            next.push((t0, h0));
        }
        if h1 < t1 {
            next.push((h1, t1));
        }
    }
    *keep = next;
    met
}
