//! Releases (the end of a drag, Section 4): the full shadows and refinement come back. A
//! rebuild merges a receiver's candidates in the canonical order, and everything before the
//! dragged object's first face does not depend on it; so each receiver the drag touched
//! starts from the prefix its base kept (the tree at that point) and merges the rest in order:
//! the rebuild's own steps, so the mesh is the rebuild's bit for bit.

use std::collections::HashMap;
use std::sync::Arc;

use super::drag::{DragState, first_face};
use super::receiver::{Partial, Prefix, ReceiverBuild};
use crate::illum::ValueCache;
use crate::model::{FaceId, ObjectId};

/// The prefixes a release starts from, per receiver (moved out of the drag's bases, which end
/// with it).
pub(super) fn prefixes(released: Option<DragState>) -> HashMap<FaceId, Prefix> {
    released
        .map(|d| {
            d.bases
                .into_iter()
                .filter_map(|(f, b)| {
                    // The base itself where no copy of the mesh shares it, else its prefix.
                    let prefix = Arc::try_unwrap(b).map_or_else(|b| b.prefix.clone(), |b| b.prefix);
                    prefix.map(|p| (f, p))
                })
                .collect()
        })
        .unwrap_or_default()
}

impl ReceiverBuild<'_> {
    /// Receiver `rid` after a release of `x`, from the prefix its drag kept.
    pub(super) fn release(
        &self,
        rid: FaceId,
        x: ObjectId,
        prefix: Prefix,
        contacts: &mut Vec<FaceId>,
        cache: ValueCache,
    ) -> Partial {
        let xmin = first_face(self.scene, x);
        let k = self.candidates(rid).partition_point(|&o| o < xmin);
        self.build_from(rid, (k, prefix), contacts, cache)
    }
}
