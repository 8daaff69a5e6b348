//! What the evaluation kernel keeps of a cell between its points: the list as it groups it
//! into convex solids, each solid's highest corner, and each solid's silhouette loop with
//! the sides of the point its faces' planes were on when it was walked. A cell's points
//! (its vertices, its refinement probes, a drag frame's changed vertices) come close
//! together but interleaved with its neighbours', so a few cells are kept per thread.

use glam::DVec3;

use crate::geom::predicates::Sign;
use crate::model::FaceId;

use super::{ExactReference, LightFrame, Listed, ReferenceScratch, ReferenceStats};

/// Cells kept per thread (least recently used out first).
const KEPT_CELLS: usize = 8;

/// The cells a thread's kernel evaluations keep.
#[derive(Default)]
pub(super) struct KeptCells {
    /// The cells, at most [`KEPT_CELLS`].
    pub(super) cells: Vec<KeptCell>,
    clock: u64,
}

impl KeptCells {
    /// The cell kept for `(reference, face, list)` and true, or the slot to fill (the least
    /// recently used) and false.
    pub(super) fn find(
        &mut self,
        reference: u64,
        face: Option<FaceId>,
        list: &[FaceId],
    ) -> (usize, bool) {
        self.clock += 1;
        let found = self
            .cells
            .iter()
            .position(|c| c.valid && c.reference == reference && c.face == face && c.list == list);
        let (i, hit) = match found {
            Some(i) => (i, true),
            None if self.cells.len() < KEPT_CELLS => {
                self.cells.push(KeptCell::default());
                (self.cells.len() - 1, false)
            }
            None => {
                let lru = (0..self.cells.len())
                    .min_by_key(|&i| self.cells[i].used)
                    .unwrap_or(0);
                (lru, false)
            }
        };
        self.cells[i].used = self.clock;
        (i, hit)
    }
}

/// One cell: what its list was (the key) and what the kernel keeps of it.
#[derive(Default)]
pub(super) struct KeptCell {
    valid: bool,
    reference: u64,
    face: Option<FaceId>,
    list: Vec<FaceId>,
    used: u64,
    /// The list as [`ExactReference::listed`] took it, and its solids' faces.
    pub(super) listed: Vec<Listed>,
    pub(super) solid_faces: Vec<FaceId>,
    /// Per entry of `listed`, its solid's highest corner's distance from the light's plane
    /// (NaN for a face alone), for light `tops_light`.
    pub(super) tops: Vec<f64>,
    tops_light: Option<usize>,
    /// Per entry of `listed`, its solid's silhouette loop as last walked.
    pub(super) outlines: Vec<KeptOutline>,
}

/// What an evaluation reads of a kept cell beside its listing: each solid's highest corner
/// and silhouette loop, per entry of the listing.
pub(super) struct KeptParts<'a> {
    pub(super) tops: &'a [f64],
    pub(super) outlines: &'a mut [KeptOutline],
}

impl KeptCell {
    /// The listing, its solids' faces and the rest kept, borrowed apart.
    pub(super) fn parts(&mut self) -> (&[Listed], &[FaceId], KeptParts<'_>) {
        let kept = KeptParts {
            tops: &self.tops,
            outlines: &mut self.outlines,
        };
        (&self.listed, &self.solid_faces, kept)
    }

    /// Marks the cell as holding `listed` and `solid_faces` for the key given (just made):
    /// nothing else kept holds.
    pub(super) fn refilled(&mut self, reference: u64, face: Option<FaceId>, list: &[FaceId]) {
        (self.valid, self.reference, self.face) = (true, reference, face);
        self.list.clear();
        self.list.extend_from_slice(list);
        self.tops_light = None;
        for o in &mut self.outlines {
            o.valid = false;
        }
        let n = self.listed.len();
        if self.outlines.len() < n {
            self.outlines.resize_with(n, Default::default);
        }
    }
}

/// A convex solid's silhouette loop as an evaluation walked it, and what the walk read: the
/// side of the point each of the solid's faces' planes is on. Where a later point has every
/// one on the same side, the walk would go the same way: its corners are the same.
#[derive(Default)]
pub(super) struct KeptOutline {
    valid: bool,
    corners: Vec<DVec3>,
    faces: Vec<FaceId>,
    sides: Vec<Sign>,
}

impl<'s> ExactReference<'s> {
    /// Fills `cell.tops` for light `li` unless they are for it.
    pub(super) fn keep_tops(&self, li: usize, cell: &mut KeptCell) {
        if cell.tops_light == Some(li) {
            return;
        }
        let l = &self.lights[li];
        let faces = &cell.solid_faces;
        cell.tops.clear();
        cell.tops.extend(cell.listed.iter().map(|&item| {
            match item {
                Listed::Face(_) => f64::NAN,
                Listed::Solid(a, b) => faces[a as usize..b as usize]
                    .iter()
                    .flat_map(|&f| self.scene.face(f).vertices.iter())
                    .map(|y| l.plane.distance(*y))
                    .fold(f64::NEG_INFINITY, f64::max),
            }
        }));
        cell.tops_light = Some(li);
    }

    /// The kernel's [`ExactReference::add_solid_outline`]: the silhouette loop `k` holds
    /// where every face of the solid has x on the side it had when `k` was walked (the walk
    /// reads nothing else), else walked again into `k`; the shadow from its corners.
    pub(super) fn kept_outline(
        &self,
        l: &LightFrame,
        x: DVec3,
        k: &mut KeptOutline,
        faces: &[FaceId],
        s: &mut ReferenceScratch,
        stats: &mut ReferenceStats,
    ) -> bool {
        let side = |f: FaceId| Sign::with_tolerance(self.scene.face(f).plane.distance(x), self.eps);
        let same = k.valid
            && k.faces
                .iter()
                .zip(&k.sides)
                .all(|(&f, &was)| side(f) == was);
        if !same {
            s.walks += 1;
            k.valid = self.outline_corners(x, faces, &mut k.corners);
            if k.valid {
                let first = self.scene.face(faces[0]);
                let o = self.scene.object(first.object);
                k.faces.clear();
                k.faces.extend(
                    (o.first_face..o.first_face + o.face_count)
                        .map(FaceId)
                        .filter(|&f| self.scene.face(f).solid == first.solid),
                );
                k.sides.clear();
                k.sides.extend(k.faces.iter().map(|&f| side(f)));
            }
        }
        k.valid && self.outline_from_corners(l, x, &k.corners, s, stats)
    }
}
