#![doc = include_str!("../README.md")]
#![warn(unreachable_pub, unnameable_types)]

mod cells;
mod dm;
mod eval;
mod geom;
mod illum;
mod mesh;
mod model;
mod order;
mod reference;
mod scene;
mod tiling;
mod volumes;

// The scene: validated objects of convex faces, the light, transforms.
pub use geom::polygon::Plane;
pub use geom::tolerances::Tolerances;
pub use model::desc::{FaceDesc, LightDesc, ObjectDesc, SceneDesc};
pub use model::error::{PolygonError, SceneError, TransformError};
pub use model::{AreaLight, Face, FaceId, Object, ObjectId};
pub use scene::{Scene, check_transform};

// The discontinuity mesh: build, update, read.
pub use cells::dcel::{CellId, VertexId};
pub use cells::dm_tree::{Carrier, CellValue, Occ};
pub use dm::{
    BuildProgress, Detail, DiscontinuityMesh, DmEdge, DmOptions, DmStats, MeshCounts, PhaseTimes,
    ReceiverResult, Structure, UpdateStats,
};
pub use illum::IllumStats;
pub use illum::refine::RefineOptions;
pub use tiling::cube::TilingStats;
pub use volumes::frame::ReceiverFrame;
pub use volumes::shadow::EdgeKind;

// The exact reference, the Monte Carlo check, and scoring.
pub use eval::accuracy::{AccuracyReport, ZERO_REL, evaluate, score};
pub use eval::guard::{CellClass, GuardClaim, GuardError, GuardReport, NamedFace, check_mesh};
pub use eval::sampling::sample_receivers;
pub use reference::exact::{
    Evaluation, EvaluationCounts, ExactReference, ReferenceScratch, ReferenceStats, SamplePoint,
};
pub use reference::face_bvh::FaceBvh;
pub use reference::monte_carlo::{McEstimate, irradiance_mc};

// Geometry a caller of the above needs.
pub use geom::merge::{MergedFaces, merge_coplanar_triangles};
pub use geom::polygon::orthonormal_frame;

/// Checks the broad phase of `scene` under each of its lights: the ordering BSP's and the
/// tiling cube's (`grid` cells a side) sanity checks, and that every (occluder, receiver) pair whose penumbra meets the
/// receiver, found by testing all pairs, is among the cube's candidates and passes the
/// light-receiver hull test, both when the cube pairs in the BSP's order (the tree's build)
/// and when it pairs every face whose penumbra volume it meets (the arrangement's, whose
/// candidates hold the ordered ones). Returns (pairs that interact, candidate pairs in
/// order, candidate pairs without), summed over the lights.
///
/// # Panics
/// On the first broken invariant or missed pair.
#[cfg(any(test, feature = "strict-checks"))]
pub fn check_broad_phase(scene: &Scene, grid: usize) -> (usize, usize, usize) {
    let mut counts = (0, 0, 0);
    for k in 0..scene.lights().len() {
        let view = &scene.light_view(k);
        let order = order::bsp::OrderingBsp::build(view);
        order.sanity_check(view);
        let cube = tiling::cube::TilingCube::build(view, &order, grid);
        let interacting = cube.sanity_check(view);
        let mut all = tiling::cube::TilingCube::new(view, grid);
        all.pair_all(view);
        assert_eq!(all.sanity_check(view), interacting);
        for (ordered, every) in cube.candidates.iter().zip(&all.candidates) {
            assert!(
                ordered.iter().all(|f| every.binary_search(f).is_ok()),
                "a candidate in order is missing without: {ordered:?} / {every:?}"
            );
        }
        counts.0 += interacting;
        counts.1 += cube.stats.pairs;
        counts.2 += all.stats.pairs;
    }
    counts
}
