//! Every tolerance of the crate, in one documented struct.
//!
//! All tolerances are *relative* (to a face's diameter, to the magnitude of its coordinates, or to
//! the scene's size), so that a scene in millimetres and the same scene in metres are treated
//! the same way.

/// Tolerances used for validation, merging and the exact reference.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances {
    /// A vertex may lie off its face's plane by at most `planarity_rel * diameter` (plus the
    /// `f32` noise term below) before the face is rejected as non-planar.
    pub planarity_rel: f64,
    /// Two triangles are merged into one face only if every vertex lies within
    /// `coplanar_merge_rel * diameter` (plus the `f32` noise term) of the seed triangle's plane.
    /// Kept at half of `planarity_rel` so that every merged face passes validation.
    pub coplanar_merge_rel: f64,
    /// Positions that came from `f32` data carry rounding noise proportional to the magnitude of
    /// the coordinates: `f32_noise_rel * max |coordinate|` is added to the two tolerances above.
    pub f32_noise_rel: f64,
    /// A polygon whose area is below `min_area_rel * diameter^2` is degenerate.
    pub min_area_rel: f64,
    /// A point within `on_plane_rel * scene_size` of a plane counts as lying on it (the light's
    /// plane, a face's plane) in the exact reference.
    pub on_plane_rel: f64,
    /// Fragments of the visible light smaller than `sliver_area_rel * light_area` are dropped
    /// by the exact reference (their contribution is below rounding error).
    pub sliver_area_rel: f64,
    /// The discontinuity mesh treats points within `dm_eps_rel * scene_size` of a line or plane
    /// as lying on it (no cell or edge thinner than that is made).
    pub dm_eps_rel: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            planarity_rel: 2e-5,
            coplanar_merge_rel: 1e-5,
            f32_noise_rel: 8.0 * f32::EPSILON as f64,
            min_area_rel: 1e-10,
            on_plane_rel: 1e-11,
            sliver_area_rel: 1e-15,
            dm_eps_rel: 1e-10,
        }
    }
}
