//! What a build or an update did: the phase times of the paper's Table 1 and the counts.

use std::time::Duration;

use crate::illum::IllumStats;
use crate::model::FaceId;
use crate::tiling::cube::TilingStats;

/// Time spent in each phase (summed over threads).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PhaseTimes {
    /// The ordering BSP (the paper counts it under "misc").
    pub order: Duration,
    /// Shadow volumes (the EV planes and their traces).
    pub make_svs: Duration,
    /// Broad phase: finding candidate (occluder, receiver) pairs.
    pub add_to_tc: Duration,
    /// Single DM-trees.
    pub single_dm: Duration,
    /// Merging into receivers' trees.
    pub merge_dms: Duration,
    /// Triangulating the cells.
    pub mesh: Duration,
    /// Vertex illumination.
    pub illuminate: Duration,
    /// Refinement.
    pub refine: Duration,
    /// Several lights: overlaying the lights' meshes of each receiver (wall-clock).
    pub overlay: Duration,
    /// Wall-clock total.
    pub total: Duration,
    /// Pairs whose shadow volumes were built (candidates the light-receiver hull test kept).
    pub volumes_built: usize,
}

impl PhaseTimes {
    /// Adds `o`'s per-receiver phases (not the ordering, nor the total).
    pub(crate) fn accumulate(&mut self, o: &PhaseTimes) {
        self.make_svs += o.make_svs;
        self.add_to_tc += o.add_to_tc;
        self.single_dm += o.single_dm;
        self.merge_dms += o.merge_dms;
        self.mesh += o.mesh;
        self.illuminate += o.illuminate;
        self.refine += o.refine;
        self.volumes_built += o.volumes_built;
    }
}

/// Counts for a build.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DmStats {
    /// Receiving faces.
    pub receivers: usize,
    /// Fragments in the ordering BSP.
    pub order_fragments: usize,
    /// Offending fragments left unordered (in priority cycles).
    pub order_cycles: usize,
    /// Offending fragments in cells too crowded for a priority graph.
    pub order_unordered: usize,
    /// The tiling cube's counts.
    pub tiling: TilingStats,
    /// (occluder, receiver) pairs examined by the narrow phase: the tiling cube's candidates
    /// (`tiling.pairs`) that the hull of the light and the receiver kept, whose shadow volumes
    /// were built.
    pub pairs_examined: usize,
    /// Pairs whose penumbra meets the receiver.
    pub pairs_interacting: usize,
    /// Cells.
    pub cells: usize,
    /// Mesh vertices made by the discontinuity mesh.
    pub dm_vertices: usize,
    /// Mesh vertices added by refinement.
    pub refinement_vertices: usize,
    /// Exact evaluations made by refinement's probes.
    pub refinement_probes: usize,
    /// Triangles.
    pub triangles: usize,
    /// Vertex illumination counts.
    pub illum: IllumStats,
    /// Timings.
    pub times: PhaseTimes,
}

/// What one incremental update did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct UpdateStats {
    /// The receiving faces whose mesh changed (rebuilt, added or dropped).
    pub changed: Vec<FaceId>,
    /// Receivers whose DM-tree was rebuilt.
    pub receivers_rebuilt: usize,
    /// Vertices illuminated (values computed, not found in a value cache).
    pub vertices_relit: usize,
    /// Exact values computed to probe the refinement (not found in a value cache).
    pub probes: usize,
    /// Time per phase, summed over threads: shadow volumes, single trees, merges, meshes,
    /// illumination, refinement (`order` stays zero: an update does not order).
    pub times: PhaseTimes,
    /// Wall-clock time spent building a drag's base trees (each touched receiver's tree
    /// without the dragged object, once per drag and receiver).
    pub bases: Duration,
    /// Wall-clock time.
    pub time: Duration,
}

/// Counts of a mesh as it is ([`crate::DiscontinuityMesh::counts`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MeshCounts {
    /// Faces with a mesh.
    pub receivers: usize,
    /// Cells, summed over the lights' meshes.
    pub cells: usize,
    /// Vertices of the discontinuity meshes (the cells' corners), summed over the lights'.
    pub dm_vertices: usize,
    /// Vertices of the meshes shown beyond their cells' corners: refinement's, and where
    /// several lights reach a face, the crossings of their cells.
    pub refinement_vertices: usize,
    /// Triangles shown.
    pub triangles: usize,
    /// (occluder, receiver) pairs in the meshes, summed over the lights'.
    pub pairs_interacting: usize,
    /// A drag in progress: the receivers whose base (the receiver without the dragged
    /// object) it keeps, summed over the lights.
    pub drag_bases: usize,
    /// Exact values the receivers' caches keep, summed over the lights (a drag's frames keep
    /// their refinement's for the release).
    pub cached_values: usize,
}

impl MeshCounts {
    /// Adds another light's mesh's counts.
    pub(crate) fn add_light(&mut self, o: &MeshCounts) {
        self.cells += o.cells;
        self.dm_vertices += o.dm_vertices;
        self.refinement_vertices += o.refinement_vertices;
        self.triangles += o.triangles;
        self.pairs_interacting += o.pairs_interacting;
        self.drag_bases += o.drag_bases;
        self.cached_values += o.cached_values;
    }
}

impl UpdateStats {
    /// Adds one light's update.
    pub(crate) fn add_light(&mut self, o: UpdateStats) {
        self.changed.extend(o.changed);
        self.receivers_rebuilt += o.receivers_rebuilt;
        self.vertices_relit += o.vertices_relit;
        self.probes += o.probes;
        self.times.accumulate(&o.times);
        self.times.order += o.times.order;
        self.times.total += o.times.total;
        self.bases += o.bases;
    }
}

impl DmStats {
    /// Adds another light's mesh's counts and times.
    pub(crate) fn add_light(&mut self, o: &DmStats) {
        self.receivers += o.receivers;
        self.order_fragments += o.order_fragments;
        self.order_cycles += o.order_cycles;
        self.order_unordered += o.order_unordered;
        self.tiling.resolution = self.tiling.resolution.max(o.tiling.resolution);
        self.tiling.sides_visited += o.tiling.sides_visited;
        self.tiling.cells_covered += o.tiling.cells_covered;
        self.tiling.pairs += o.tiling.pairs;
        self.pairs_examined += o.pairs_examined;
        self.pairs_interacting += o.pairs_interacting;
        self.cells += o.cells;
        self.dm_vertices += o.dm_vertices;
        self.refinement_vertices += o.refinement_vertices;
        self.refinement_probes += o.refinement_probes;
        self.triangles += o.triangles;
        self.illum.vertices += o.illum.vertices;
        self.illum.lit += o.illum.lit;
        self.illum.dark += o.illum.dark;
        self.illum.comparisons += o.illum.comparisons;
        self.illum.computed += o.illum.computed;
        self.times.accumulate(&o.times);
        self.times.order += o.times.order;
        self.times.overlay += o.times.overlay;
        self.times.total += o.times.total;
    }
}
