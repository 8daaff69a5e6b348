//! Every tolerance of the crate: the scale-relative ones in one documented struct
//! ([`Tolerances`], per scene), the absolute ones of a shadow computation derived from it
//! ([`ShadowTolerances`]), and the dimensionless numeric guards as named constants below.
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
    /// Shadow polygons (penumbra, umbra) with less area than `shadow_min_area_rel *
    /// scene_size^2` are empty.
    pub shadow_min_area_rel: f64,
    /// The same, when penumbrae are scan-converted onto the tiling cube: lower, so that the
    /// broad phase drops only penumbrae that are empty.
    pub scan_min_area_rel: f64,
    /// A cut of a receiver's cell that would leave a part with less area than
    /// `cell_min_area_rel * receiver_diameter^2` is not made (no slivers).
    pub cell_min_area_rel: f64,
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
            shadow_min_area_rel: 1e-14,
            scan_min_area_rel: 1e-16,
            cell_min_area_rel: 1e-9,
        }
    }
}

impl Tolerances {
    /// The tolerances of the shadow computations (volumes, single and total DM-trees) of
    /// `scene`, in absolute units: `dm_eps_rel` and `shadow_min_area_rel` of its size.
    pub(crate) fn shadows(&self, scene_size: f64) -> ShadowTolerances {
        let eps = self.dm_eps_rel * scene_size;
        ShadowTolerances {
            eps3: eps,
            eps2: eps,
            min_area: self.shadow_min_area_rel * scene_size * scene_size,
            f32_noise_rel: self.f32_noise_rel,
        }
    }

    /// As [`Tolerances::shadows`], for scan-converting penumbrae onto the tiling cube: only
    /// empty penumbrae are dropped (`scan_min_area_rel`), so the broad phase stays
    /// conservative.
    pub(crate) fn scanning(&self, scene_size: f64) -> ShadowTolerances {
        ShadowTolerances {
            min_area: self.scan_min_area_rel * scene_size * scene_size,
            f32_noise_rel: 0.0,
            ..self.shadows(scene_size)
        }
    }
}

/// The tolerances of one shadow computation, in absolute units (from [`Tolerances::shadows`]
/// or [`Tolerances::scanning`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct ShadowTolerances {
    /// 3-D: a point within this of a plane is on it.
    pub eps3: f64,
    /// 2-D: a point within this of a line is on it.
    pub eps2: f64,
    /// Polygons with less area are empty.
    pub min_area: f64,
    /// An occluder whose part in front of a receiver lies within `f32_noise_rel * max
    /// |coordinate|` of the receiver's plane lies on it: a neighbour meeting the receiver at an
    /// edge, a rounding error in front of it, hides nothing ([`Tolerances::f32_noise_rel`]).
    pub f32_noise_rel: f64,
}

// Numeric guards: dimensionless factors that do not depend on the scene's scale and are not
// meant to be tuned (each is far from where results would change). Each says where it is
// used.

/// A plane is parallel to a receiver when its normal's part in the receiver's plane is below
/// this fraction of the normal's length (`volumes::frame`).
pub(crate) const PARALLEL_REL: f64 = 1e-12;

/// Ear clipping prefers ears that leave at least this fraction of the polygon's area, so that
/// no sliver triangle is cut off first (`mesh::triangles`).
pub(crate) const EAR_SLIVER_REL: f64 = 1e-9;

/// A face is convex when its vertices turn once around (2 pi) to within this angle in radians
/// (`geom::convexity`).
pub(crate) const CONVEX_TURNING: f64 = 1e-6;

/// A transform is degenerate when its determinant is at most this fraction of the product of
/// its axes' lengths (flattening; `scene::check_transform`).
pub(crate) const TRANSFORM_DET_REL: f64 = 1e-9;

/// One-sided limits (a value on a contact edge, seen from one cell) are evaluated this
/// fraction of the way from the point towards the inside of the cell (`illum`,
/// `illum::refine`).
pub(crate) const INSIDE_STEP: f64 = 1e-7;

/// A face touches a receiver at a point when it comes within this many of the receiver
/// tree's tolerance (`illum`, `illum::refine`, the contact regions of `cells::dm_tree`).
pub(crate) const CONTACT_EPS: f64 = 4.0;

/// Only faces within this many contact tolerances of a receiver's plane can touch it at a
/// vertex (`illum`).
pub(crate) const NEAR_PLANE_CONTACTS: f64 = 8.0;

/// A receiver is refined again only when its refinement is coarser than the tolerance asks by
/// more than this fraction (rounding of the brightest vertex does not redo it; `dm`).
pub(crate) const REFINED_SLACK_REL: f64 = 1e-9;

/// Tiling cube: the absolute part of its padding, relative to the scene's size.
pub(crate) const CUBE_PAD_REL: f64 = 1e-9;

/// Exact reference (convex solids taken whole): a face whose every vertex has a homogeneous
/// weight above this fraction of the point's height over the light (well away from that
/// height) is divided directly, without clipping to the base first.
pub(crate) const DIRECT_PROJECTION_REL: f64 = 1e-3;

/// Evaluation kernel: a face is clipped by its edge planes through the point only where the
/// point lies farther from the face's plane than this many times the reference's on-plane
/// tolerance (nearer, the planes through the point and an edge turn with rounding; the
/// projective clip of the general path takes it).
pub(crate) const DUAL_PLANE_MARGIN: f64 = 1e3;

/// Exact reference: polygon vertices closer than this fraction of the light's size are one.
pub(crate) const LIGHT_DEDUP_REL: f64 = 1e-12;

/// Face BVH: each face's box is padded by this fraction of its diagonal and of its
/// coordinates' magnitude (and a query box by this fraction of its diagonal).
pub(crate) const BVH_BOX_PAD_REL: f64 = 1e-6;

/// Face BVH: the pyramid culling test's slack, relative to the query region's diagonal.
pub(crate) const BVH_CULL_SLACK_REL: f64 = 1e-9;

/// Face BVH: a segment query's ray runs this far (in segment lengths) before and past the
/// segment, so faces at its ends are tested exactly by the caller.
pub(crate) const BVH_RAY_OVERRUN: f32 = 1e-4;

/// Arrangement: a partial piece (some of its penumbra edge hidden) is listed in a region whose
/// triangle its penumbra overlaps by more than this fraction of the triangle's area
/// (`cells::arrangement::regions`).
pub(crate) const PARTIAL_OVERLAP_REL: f64 = 1e-6;

/// Arrangement: two parts this much nearer an edge's midpoint than one another, relative to
/// the edge's length, are as near (the boundary, then a contact, wins the tie;
/// `cells::arrangement`).
pub(crate) const CARRIER_TIE_REL: f64 = 1e-9;

/// Overlay: a crossing lies on its edge when it is within the overlay's tolerance plus this
/// fraction of the edge's extent (`mesh::overlay`).
pub(crate) const OVERLAY_CROSSING_SLACK_REL: f64 = 1e-9;

/// Overlay: a point splits an edge only this fraction of the edge's length clear of its ends
/// (`mesh::overlay`).
pub(crate) const OVERLAY_SPLIT_CLEAR: f64 = 1e-12;

/// Light-receiver hull: two planes are one when their unit normals' dot product is within
/// this of 1 (and their offsets within the tolerance; `volumes::light_hull`).
pub(crate) const SAME_PLANE_NORMAL: f64 = 1e-12;

/// A part of an object is a convex solid when no corner lies in front of a face plane by
/// more than this many on-plane tolerances of its size (plus the `f32` noise of its
/// coordinates; `scene`).
pub(crate) const CONVEX_SOLID_SLACK: f64 = 1e3;

/// Monte Carlo: a shadow ray's hits closer than this parameter to either end do not count.
pub(crate) const MC_SEGMENT_T_EPS: f64 = 1e-9;

/// Sanity checks: areas (cells of a face, fragments of a face) must agree to this fraction.
#[cfg(any(test, feature = "strict-checks"))]
pub(crate) const CHECK_AREA_REL: f64 = 1e-9;

/// Sanity checks: a point may lie on the wrong side of a line above its cell by this many
/// tree tolerances (or of `PARALLEL_REL` of its coordinates, whichever is larger).
#[cfg(any(test, feature = "strict-checks"))]
pub(crate) const CHECK_SIDE_EPS: f64 = 1e3;

/// Scoring: values at or below this fraction of `E_max` count as zero for `leaks` and
/// `losses` (the exact reference drops fragments of the light below rounding error, so a
/// point in umbra may read a few ulps above zero; `eval::accuracy`).
pub const ZERO_REL: f64 = 1e-12;

/// Scoring: a leak is a point that the reference sees dark and a method above this fraction
/// of `E_max`; a loss, the other way round (DESIGN section 4; `eval::accuracy`).
pub(crate) const LEAK_REL: f64 = 0.01;

/// A face this close to parallel to the receiver (`1 - |cos|`) lies in its plane for the
/// guard (a box's bottom on the floor, tilted by rounding at most): it touches the receiver
/// only along its rim.
pub(crate) const GUARD_FLAT: f64 = 1e-10;

/// Overlaying several lights' meshes of one receiver: a corner within this fraction of the
/// receiver's size of a cutting line lies on it (corners are computed crossings, a rounding
/// off the lines they lie on; nearly collinear edges of two meshes must not cross), and a
/// piece with no more area than this fraction of its triangle's is rounding's.
pub(crate) const OVERLAY_ON_LINE_REL: f64 = 1e-11;

/// Two faces around a corner lie in one plane when their unit normals' dot product is within
/// this of 1 (`volumes::shadow`, a corner on a straight crease).
pub(crate) const STRAIGHT_FAN_REL: f64 = 1e-9;

/// Hidden events: a face hides an event's critical lines only along the part of its chord
/// this fraction of the chord's length clear of the face's rim, of the receiver's and light's
/// planes and of the event's fixed point's height, and the edge loses only that part shrunk by
/// this fraction of the edge's length at each end. Relative, so that where an edge is cut does
/// not depend on the scene's size (an update keeps its build's tolerances; a rebuild takes
/// the scene's as it is now).
pub(crate) const HIDDEN_SHRINK_REL: f64 = 1e-6;

// Tuned settings: chosen by measurement, each with the sweep that chose it. Changing one
// moves meshes (and the replays' hashes) on purpose.

/// Tiling cube: the box of the scene is padded by this fraction of its largest side (room
/// for objects that move; one that leaves the box makes its update a rebuild), plus
/// [`CUBE_PAD_REL`] of the scene's size. Small, because a penumbra volume runs on to the side
/// of the box beyond its face, and its trace there widens with that distance: at 5 % the
/// traces of `cubes_100k`'s boxes ran 41 m below its floor and spread to 55 m, giving 43.6 M
/// candidate pairs for 86,829 that interact (2.3 M at 0.5 %).
pub(crate) const CUBE_MARGIN: f64 = 0.005;

/// Refinement's shortest edge is `min_edge_rel` of the receiver's size, or of this many times
/// the diameter of the largest face listed on it if that is less: penumbrae are the size of
/// what casts them (on `cubes_1k`'s 33 m floor under 1.4 m boxes an edge stopped at 0.33 m
/// inside penumbrae 0.7 m wide: rms_rel 0.42 %, max_rel 15 %). Swept (`game dm --single-thread`,
/// 2026-12-22, triangles / rms_rel / max_rel): 4: cubes_1k 78,483 / 0.142 % / 3.71 %, 15cubes
/// 7,469 / 0.144 %; 8: cubes_1k 55,358 / 0.171 % / 6.05 %, 15cubes 6,011 / 0.153 %; 16:
/// cubes_1k 34,356 / 0.263 % / 10.8 %; officeA and interior the same at all three.
pub(crate) const REFINE_OCCLUDER_SPAN: f64 = 8.0;

/// Refinement: a cell's edges are split down to this share of the narrowest penumbra its
/// listed faces cast (`illum::refine::penumbra_widths`) where that is below the receiver's
/// shortest edge (a rug a centimetre thick on a 10 m floor: 6 cm triangles across its 4 mm
/// penumbra missed by up to 20 % of the brightest point). Swept on the paper's scenes (2026-12-22):
/// 0.5, 1 and 2 give the same rms_rel and max_rel to four digits on 15cubes, officeA, interior
/// and cubes_1k, triangles within 0.3 %; the rug is what needs it...
pub(crate) const REFINE_PENUMBRA_SHARE: f64 = 1.0;

/// ... but never below this fraction of the receiver's shortest edge (on a furnished room's
/// floor 0.01 gave 60,153 triangles, 0.1 48,665, both rms_rel 0.147 %, max_rel 2.99 %).
pub(crate) const REFINE_FLOOR_REL: f64 = 0.1;

/// A drag frame refines the cells that list the dragged object (its other cells keep the
/// base's refinement) to the build's tolerance, down to edges this many times the build's
/// shortest. Measured (`game stability`, slow_drag_2000 / drag_officeA_bookcase: rms_rel at the
/// probes during the drag, against the released mesh's 0.20 % / 0.46 %; callgrind, the drag
/// updates of `game drag --single-thread`, 15cubes cube3 100 frames / officeA cursor 30):
/// no drag refinement 0.43 % / 0.46 %, 1,189 M / 3,774 M instructions; 1x 0.20 % / 0.45 %
/// (instructions measured at 3 times the tolerance, 0.21 %: 2,899 M / 8,235 M); 2x 0.23 % /
/// 0.45 %, 2,113 M / 6,183 M; 3x 0.39 % / 0.45 %, 1,765 M / 5,369 M; 4x 0.43 % / 0.45 %,
/// 1,614 M / 4,929 M. Most of the cost is the first pass's probes of every triangle the
/// shadows cut (the tolerance and the passes hardly change it).
pub(crate) const DRAG_REFINE_MIN_EDGE: f64 = 2.0;

/// The guard (`eval/guard.rs`): a corner value or a dark cell's `E*` further than this from
/// what the mesh claims, relative to the brightest `E*`, is a violation. Right meshes stay
/// below 1e-8 on our scenes and below 1e-4 on files in `f32` (the other mesher's models, a
/// well's rim a rounding error in front of its wall the worst at 8e-5; 2026-12-22); the
/// bugs it caught were off by a third to a half of the brightest.
pub(crate) const GUARD_REL: f64 = 1e-3;

/// The guard leaves out a corner that another face comes this close to (relative to the
/// scene's size): a contact, or a neighbour a rounding error in front of the receiver.
pub(crate) const GUARD_NEAR_REL: f64 = 1e-5;

/// Refinement's default tolerance, relative to the brightest vertex ([`RefineOptions`]'s
/// default): chosen on the speed-against-accuracy chart (`game chart`; README, "Speed against
/// accuracy"), the mesh's tolerance swept over 3 %, 1 % and 0.4 %: at 0.4 % every paper scene
/// scores rms_rel 0.15-0.18 % with no leaks or losses, below any other method's 1 %.
///
/// [`RefineOptions`]: crate::illum::refine::RefineOptions
pub(crate) const REFINE_TOLERANCE_REL: f64 = 0.004;

/// Refinement's default shortest edge, relative to the receiver's size ([`RefineOptions`]'s
/// default; see [`REFINE_OCCLUDER_SPAN`] for what bounds it on a large receiver).
///
/// [`RefineOptions`]: crate::illum::refine::RefineOptions
pub(crate) const REFINE_MIN_EDGE_REL: f64 = 1e-2;
