//! The total DM-tree of one receiver: a 2-D BSP whose leaves are the cells of a half-edge
//! subdivision, each cell `OUT` (unoccluded) or `IN` with its occluder list (umbra occluders
//! first). Single trees are merged in with the Naylor-style merge of the paper's Section
//! 3.3.2: the penumbra polygon is partitioned down the total tree, and where it reaches a cell
//! the single tree is applied to that cell (`CellOpTree`): `OUT + tree = tree`, `IN + tree =
//! tree'` with the lists united, and no subdivision inside an umbra of the same object.

use glam::DVec2;

use super::grid::FlatIndex;
use super::single::{SingleCell, SingleNode, SingleTree};
use crate::cells::dcel::{CellId, Dcel, Split};
use crate::geom::line2::Line2;
use crate::geom::poly2d;
use crate::geom::tolerances::CONTACT_EPS;
use crate::model::{FaceId, ObjectId};
use crate::volumes::frame::{ReceiverFrame, Restricted};
use crate::volumes::shadow::{EdgeKind, SingleShadow};

/// One entry of a cell's occluder list.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Occ {
    /// The occluding face.
    pub face: FaceId,
    /// Its object.
    pub object: ObjectId,
    /// True if the cell is in this occluder's umbra.
    pub umbra: bool,
}

/// What a cell is.
#[derive(Debug, Default, PartialEq, Eq)]
pub struct CellValue {
    /// Occluders whose penumbra contains the cell, umbra ones first. Empty: `OUT` (lit).
    /// Inline up to four (most cells list few), so that copying a tree allocates less.
    pub(crate) occluders: smallvec::SmallVec<[Occ; 4]>,
    /// The cell lies behind the light's plane: it receives nothing.
    pub(crate) behind_light: bool,
}

impl Clone for CellValue {
    /// A copy of the list in one move (a drag frame copies every cell of its base; the
    /// derived clone pushed each entry in turn).
    fn clone(&self) -> Self {
        CellValue {
            occluders: smallvec::SmallVec::from_slice(&self.occluders),
            behind_light: self.behind_light,
        }
    }
}

impl CellValue {
    /// Occluders whose penumbra contains the cell, umbra ones first; empty if it is lit.
    pub fn occluders(&self) -> &[Occ] {
        &self.occluders
    }

    /// Whether the cell lies behind the light's plane (it receives nothing).
    pub fn behind_light(&self) -> bool {
        self.behind_light
    }

    /// In some occluder's umbra (or behind the light).
    pub fn is_dark(&self) -> bool {
        self.behind_light || self.occluders.first().is_some_and(|o| o.umbra)
    }

    /// No occluder: lit by the whole light.
    pub fn is_lit(&self) -> bool {
        !self.behind_light && self.occluders.is_empty()
    }

    pub(crate) fn add(&mut self, o: Occ) {
        if let Some(i) = self.occluders.iter().position(|x| x.face == o.face) {
            // Listed already: a solid's umbra makes its listed face an umbra one.
            if o.umbra && !self.occluders[i].umbra {
                self.occluders.remove(i);
                self.occluders.insert(0, o);
            }
            return;
        }
        if o.umbra {
            self.occluders.insert(0, o);
        } else {
            self.occluders.push(o);
        }
    }
}

/// What made an edge: kind, occluder, line and the segment that is a true discontinuity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Carrier {
    /// Kind of the discontinuity.
    pub kind: EdgeKind,
    /// The occluder that cast it.
    pub occluder: Option<FaceId>,
    /// The true extent (beyond it, the edge is a construction edge).
    pub segment: Option<(DVec2, DVec2)>,
}

#[derive(Clone, Copy, Debug)]
enum Node {
    Split {
        line: Line2,
        front: u32,
        back: u32,
    },
    Leaf {
        cell: CellId,
    },
    /// The root of a receiver built as an arrangement: triangle `t` is node `t + 1` (its
    /// subtree holds what later merges made of it), found through the tree's `flat` index.
    Flat,
}

/// Counts gathered while merging.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct MergeStats {
    /// Single trees merged.
    pub merged: usize,
    /// Cells split.
    pub splits: usize,
}

/// The DM-tree of one receiver.
#[derive(Clone, Debug)]
pub(crate) struct ReceiverDm {
    /// The receiver face.
    pub face: FaceId,
    /// Its 2-D frame.
    pub frame: ReceiverFrame,
    /// The cells.
    pub dcel: Dcel,
    /// Per cell (indexed by `CellId`; cell 0 is `OUT*`).
    pub cells: Vec<CellValue>,
    /// Per carrier id.
    pub carriers: Vec<Carrier>,
    nodes: Vec<Node>,
    /// The triangles under a `Flat` root.
    flat: Option<std::sync::Arc<FlatIndex>>,
    eps: f64,
    min_area: f64,
    /// Counts.
    pub stats: MergeStats,
}

impl ReceiverDm {
    /// The tree of a receiver with no shadows yet: one `OUT` cell, split along the light's
    /// plane when the receiver crosses it (the part behind receives nothing). Points within
    /// `eps` of a line lie on it; no cut leaves a part smaller than `min_area_rel` of the
    /// receiver's squared diameter.
    pub(crate) fn new(
        face: FaceId,
        frame: ReceiverFrame,
        light_plane: &crate::geom::polygon::Plane,
        eps: f64,
        min_area_rel: f64,
    ) -> ReceiverDm {
        let dcel = Dcel::from_polygon(&frame.poly, |_| 0);
        let size = crate::geom::polygon::diameter(
            &frame
                .poly
                .iter()
                .map(|p| glam::DVec3::new(p.x, p.y, 0.0))
                .collect::<Vec<_>>(),
        );
        let mut dm = ReceiverDm {
            face,
            frame,
            dcel,
            cells: vec![CellValue::default(), CellValue::default()],
            carriers: vec![Carrier {
                kind: EdgeKind::Boundary,
                occluder: None,
                segment: None,
            }],
            nodes: vec![Node::Leaf { cell: CellId(1) }],
            flat: None,
            eps,
            min_area: min_area_rel * size * size,
            stats: MergeStats::default(),
        };
        match dm
            .frame
            .restrict(light_plane.normal, light_plane.offset, 1.0)
        {
            Restricted::Line(line) => {
                let carrier = dm.push_carrier(Carrier {
                    kind: EdgeKind::LightPlane,
                    occluder: None,
                    segment: None,
                });
                match dm
                    .dcel
                    .split_cell(CellId(1), &line, eps, 0.0, None, carrier)
                {
                    Split::Both { back } => {
                        dm.cells.push(CellValue {
                            occluders: Default::default(),
                            behind_light: true,
                        });
                        debug_assert_eq!(dm.cells.len() - 1, back.0 as usize);
                        dm.nodes[0] = Node::Split {
                            line,
                            front: 1,
                            back: 2,
                        };
                        dm.nodes.push(Node::Leaf { cell: CellId(1) });
                        dm.nodes.push(Node::Leaf { cell: back });
                    }
                    Split::Back => dm.cells[1].behind_light = true,
                    Split::Front => {}
                }
            }
            Restricted::All => {}
            Restricted::Nothing => dm.cells[1].behind_light = true,
        }
        dm
    }

    /// The tree of a receiver whose cells are the triangles of `dcel` (cell `t + 1`, triangle
    /// `t` of `flat`), with their values (`cells[0]`: the outside) and edge carriers.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn from_triangles(
        face: FaceId,
        frame: ReceiverFrame,
        dcel: Dcel,
        cells: Vec<CellValue>,
        carriers: Vec<Carrier>,
        flat: FlatIndex,
        eps: f64,
        min_area: f64,
        merged: usize,
    ) -> ReceiverDm {
        debug_assert_eq!(cells.len(), dcel.cell_count());
        let mut nodes = Vec::with_capacity(2 * cells.len());
        nodes.push(Node::Flat);
        nodes.extend((1..cells.len() as u32).map(|c| Node::Leaf { cell: CellId(c) }));
        ReceiverDm {
            face,
            frame,
            dcel,
            cells,
            carriers,
            nodes,
            flat: Some(std::sync::Arc::new(flat)),
            eps,
            min_area,
            stats: MergeStats { merged, splits: 0 },
        }
    }

    /// A copy with room for `cells` more cells before its arrays grow (see
    /// [`Dcel::clone_with_room`]).
    pub(crate) fn clone_with_room(&self, cells: usize) -> ReceiverDm {
        use crate::cells::dcel::roomy;
        ReceiverDm {
            face: self.face,
            frame: self.frame.clone(),
            dcel: self.dcel.clone_with_room(cells),
            cells: roomy(&self.cells, cells),
            carriers: roomy(&self.carriers, cells),
            nodes: roomy(&self.nodes, 2 * cells),
            flat: self.flat.clone(),
            eps: self.eps,
            min_area: self.min_area,
            stats: self.stats,
        }
    }

    /// Whether its cells are an arrangement's triangles under a flat root.
    pub(crate) fn is_flat(&self) -> bool {
        self.flat.is_some()
    }

    /// This receiver with `triangles` (corners in `pos`, each in cell `tri_cell` of this
    /// receiver: a refinement of its own triangles, which must be its cells: an arrangement's)
    /// as its cells: each keeps the occluders and flags of the cell it lies in, an edge along a
    /// side of that cell that side's carrier, an edge inside it a construction one. `None` if
    /// its cells are not triangles under a flat root, or the triangles do not form a disk.
    pub(crate) fn with_cells_of(
        &self,
        pos: &[DVec2],
        triangles: &[[u32; 3]],
        tri_cell: &[CellId],
    ) -> Option<ReceiverDm> {
        self.flat.as_ref()?;
        let mut carriers = self.carriers.clone();
        let construction = match carriers
            .iter()
            .position(|c| c.kind == EdgeKind::Construction)
        {
            Some(k) => k as u32,
            None => {
                carriers.push(Carrier {
                    kind: EdgeKind::Construction,
                    occluder: None,
                    segment: None,
                });
                carriers.len() as u32 - 1
            }
        };
        // Per edge of the refined triangles, a cell it lies in.
        let mut cell_of: rustc_hash::FxHashMap<(u32, u32), CellId> = Default::default();
        for (t, tri) in triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                cell_of.insert((a.min(b), a.max(b)), tri_cell[t]);
            }
        }
        let eps = self.eps;
        let dcel = Dcel::from_triangles(pos.to_vec(), triangles, |a, b| {
            let c = cell_of[&(a.min(b), a.max(b))];
            let (p, q) = (pos[a as usize], pos[b as usize]);
            // The side of the cell both ends lie on, if any.
            self.dcel
                .cell_halves(c)
                .find(|&h| {
                    let half = self.dcel.half(h);
                    let s0 = self.dcel.position(half.origin);
                    let s1 = self.dcel.position(self.dcel.half(half.next).origin);
                    poly2d::segment_distance(p, s0, s1) <= eps
                        && poly2d::segment_distance(q, s0, s1) <= eps
                })
                .map_or(construction, |h| self.dcel.half(h).carrier)
        })?;
        let mut cells = Vec::with_capacity(triangles.len() + 1);
        cells.push(self.cells[0].clone());
        cells.extend(tri_cell.iter().map(|c| self.cells[c.0 as usize].clone()));
        let corners = triangles
            .iter()
            .map(|t| t.map(|v| pos[v as usize]))
            .collect();
        Some(ReceiverDm::from_triangles(
            self.face,
            self.frame.clone(),
            dcel,
            cells,
            carriers,
            FlatIndex::new(corners),
            self.eps,
            self.min_area,
            self.stats.merged,
        ))
    }

    fn push_carrier(&mut self, c: Carrier) -> u32 {
        self.carriers.push(c);
        self.carriers.len() as u32 - 1
    }

    /// The tolerance of line tests in this receiver's frame.
    pub(crate) fn eps(&self) -> f64 {
        self.eps
    }

    /// Merges the single tree `tree` of `shadow` (an occluder of object `object`).
    pub(crate) fn merge(&mut self, shadow: &SingleShadow, tree: &SingleTree, object: ObjectId) {
        // One carrier per single-tree split node.
        let carriers: Vec<u32> = tree
            .nodes
            .iter()
            .map(|n| match n {
                SingleNode::Split { edge, .. } => self.push_carrier(Carrier {
                    kind: edge.kind,
                    occluder: Some(shadow.occluder),
                    segment: Some(edge.segment),
                }),
                SingleNode::Leaf(_) => u32::MAX,
            })
            .collect();
        let occ = (shadow.occluder, object);
        self.merge_node(0, shadow.penumbra_poly.clone(), tree, &carriers, occ);
        self.stats.merged += 1;
        #[cfg(feature = "strict-checks")]
        self.dcel.sanity_check();
    }

    /// Adds the contact segments of a face that touches the receiver without occluding it
    /// (cells are split along them; no value changes).
    pub(crate) fn add_contacts(
        &mut self,
        face: FaceId,
        object: ObjectId,
        segments: &[crate::volumes::shadow::ShadowEdge],
    ) {
        if segments.is_empty() {
            return;
        }
        let tree = SingleTree::contacts(segments, self.eps);
        let carriers: Vec<u32> = tree
            .nodes
            .iter()
            .map(|n| match n {
                SingleNode::Split { edge, .. } => self.push_carrier(Carrier {
                    kind: EdgeKind::D0,
                    occluder: Some(face),
                    segment: Some(edge.segment),
                }),
                SingleNode::Leaf(_) => u32::MAX,
            })
            .collect();
        for e in segments {
            // A thin region around the segment: only the cells it crosses are visited.
            let (a, b) = e.segment;
            let d = (b - a).normalize_or_zero() * (CONTACT_EPS * self.eps);
            let n = DVec2::new(-d.y, d.x);
            let region = vec![a - d - n, b + d - n, b + d + n, a - d + n];
            self.merge_node(0, region, &tree, &carriers, (face, object));
        }
    }

    fn merge_node(
        &mut self,
        node: u32,
        region: Vec<DVec2>,
        tree: &SingleTree,
        carriers: &[u32],
        occ: (FaceId, ObjectId),
    ) {
        match self.nodes[node as usize] {
            Node::Leaf { cell } => self.cell_op(node, cell, 0, tree, carriers, occ),
            Node::Flat => {
                let flat = self.flat.clone().expect("a flat root has its index");
                let mut clipped = Vec::new();
                for t in flat.overlapping(&region) {
                    if flat.clip(t, &region, self.eps, &mut clipped) > self.min_area {
                        let r = std::mem::take(&mut clipped);
                        self.merge_node(t + 1, r, tree, carriers, occ);
                    }
                }
            }
            Node::Split { line, front, back } => {
                let mut f = Vec::new();
                poly2d::clip_halfplane(&region, line.n, line.c - self.eps, &mut f);
                let mut b = Vec::new();
                poly2d::clip_halfplane(&region, -line.n, -line.c - self.eps, &mut b);
                if poly2d::signed_area(&f) > self.min_area {
                    self.merge_node(front, f, tree, carriers, occ);
                }
                if poly2d::signed_area(&b) > self.min_area {
                    self.merge_node(back, b, tree, carriers, occ);
                }
            }
        }
    }

    /// `CellOpTree`: applies the single tree from its node `s` to the cell of total leaf `leaf`.
    fn cell_op(
        &mut self,
        leaf: u32,
        cell: CellId,
        s: u32,
        tree: &SingleTree,
        carriers: &[u32],
        occ: (FaceId, ObjectId),
    ) {
        let value = &self.cells[cell.0 as usize];
        if value.behind_light {
            return;
        }
        // In the umbra of the same object: nothing to add (they move together).
        if value.occluders.iter().any(|o| o.umbra && o.object == occ.1) {
            return;
        }
        match tree.nodes[s as usize] {
            SingleNode::Leaf(SingleCell::Outside) => {}
            SingleNode::Leaf(c) => {
                self.cells[cell.0 as usize].add(Occ {
                    face: occ.0,
                    object: occ.1,
                    umbra: c == SingleCell::Umbra,
                });
                self.dcel.note_changed(cell);
            }
            SingleNode::Split {
                edge,
                front,
                back,
                prefer_front,
            } => {
                match self.dcel.split_cell(
                    cell,
                    &edge.line,
                    self.eps,
                    self.min_area,
                    prefer_front,
                    carriers[s as usize],
                ) {
                    Split::Front => self.cell_op(leaf, cell, front, tree, carriers, occ),
                    Split::Back => self.cell_op(leaf, cell, back, tree, carriers, occ),
                    Split::Both { back: cell_b } => {
                        self.stats.splits += 1;
                        let v = self.cells[cell.0 as usize].clone();
                        self.cells.push(v);
                        debug_assert_eq!(self.cells.len() - 1, cell_b.0 as usize);
                        let nf = self.nodes.len() as u32;
                        self.nodes.push(Node::Leaf { cell });
                        self.nodes.push(Node::Leaf { cell: cell_b });
                        self.nodes[leaf as usize] = Node::Split {
                            line: edge.line,
                            front: nf,
                            back: nf + 1,
                        };
                        self.cell_op(nf, cell, front, tree, carriers, occ);
                        self.cell_op(nf + 1, cell_b, back, tree, carriers, occ);
                    }
                }
            }
        }
    }

    /// The cell containing `p` (by descending the tree).
    pub(crate) fn locate(&self, p: DVec2) -> CellId {
        let mut k = 0u32;
        loop {
            match self.nodes[k as usize] {
                Node::Leaf { cell } => return cell,
                Node::Flat => {
                    k = self
                        .flat
                        .as_ref()
                        .expect("a flat root has its index")
                        .locate(p)
                        + 1;
                }
                Node::Split { line, front, back } => {
                    k = if line.distance(p) >= 0.0 { front } else { back };
                }
            }
        }
    }

    /// The kind of an edge piece: its carrier's kind if the piece lies within the carrier's
    /// true segment, else `Construction`.
    pub(crate) fn edge_kind(&self, carrier: u32, a: DVec2, b: DVec2) -> EdgeKind {
        let c = &self.carriers[carrier as usize];
        match c.segment {
            None => c.kind,
            Some((s0, s1)) => {
                let d = s1 - s0;
                let len2 = d.length_squared();
                let m = 0.5 * (a + b);
                let t = if len2 > 0.0 {
                    (m - s0).dot(d) / len2
                } else {
                    -1.0
                };
                if (0.0..=1.0).contains(&t) {
                    c.kind
                } else {
                    EdgeKind::Construction
                }
            }
        }
    }

    /// Checks the tree and its cells: the half-edge invariants, every leaf reachable and
    /// holding a distinct cell, every cell reached by one leaf, each cell on the correct side
    /// of every line above it, cells' areas summing to the face's area, and lists ordered
    /// umbra-first without duplicates.
    ///
    /// # Panics
    /// On the first broken invariant.
    #[cfg(any(test, feature = "strict-checks"))]
    pub(crate) fn sanity_check(&self) {
        self.dcel.sanity_check();
        assert_eq!(self.cells.len(), self.dcel.cell_count());
        let mut reached = vec![false; self.cells.len()];
        let mut stack: Vec<(u32, Vec<Line2>)> = vec![(0, Vec::new())];
        while let Some((k, lines)) = stack.pop() {
            match self.nodes[k as usize] {
                Node::Leaf { cell } => {
                    assert!(!reached[cell.0 as usize], "cell {} in two leaves", cell.0);
                    reached[cell.0 as usize] = true;
                    let poly = self.dcel.cell_polygon(cell);
                    let size = 1.0 + poly.iter().map(|p| p.length()).fold(0.0, f64::max);
                    for l in &lines {
                        for p in &poly {
                            assert!(
                                l.distance(*p)
                                    >= -crate::geom::tolerances::CHECK_SIDE_EPS
                                        * self
                                            .eps
                                            .max(crate::geom::tolerances::PARALLEL_REL * size),
                                "cell {} on the wrong side of a line above it",
                                cell.0
                            );
                        }
                    }
                }
                Node::Flat => {
                    let flat = self.flat.as_ref().expect("a flat root has its index");
                    for t in 0..flat.len() as u32 {
                        stack.push((t + 1, flat.edge_lines(t).to_vec()));
                    }
                }
                Node::Split { line, front, back } => {
                    let mut lf = lines.clone();
                    lf.push(line);
                    let mut lb = lines;
                    lb.push(line.flipped());
                    stack.push((front, lf));
                    stack.push((back, lb));
                }
            }
        }
        assert!(!reached[0], "OUT* is not a leaf");
        assert!(reached[1..].iter().all(|&r| r), "a cell no leaf reaches");
        for c in &self.cells {
            let umbra_end = c
                .occluders
                .iter()
                .position(|o| !o.umbra)
                .unwrap_or(c.occluders.len());
            assert!(
                c.occluders[umbra_end..].iter().all(|o| !o.umbra),
                "umbra occluders first"
            );
            let mut faces: Vec<_> = c.occluders.iter().map(|o| o.face).collect();
            faces.sort();
            faces.dedup();
            assert_eq!(faces.len(), c.occluders.len(), "duplicate occluder");
        }
    }
}

#[cfg(test)]
mod tests {
    use glam::{DVec2, DVec3};

    use super::*;
    use crate::cells::single::SingleTree;
    use crate::geom::line2::Line2;
    use crate::volumes::shadow::{Critical, EdgeKind, ShadowEdge, SingleShadow};
    use crate::{LightDesc, ObjectDesc, SceneDesc};

    fn edge(a: DVec2, b: DVec2, kind: EdgeKind) -> ShadowEdge {
        ShadowEdge {
            line: Line2::through(a, b).unwrap(),
            kind,
            segment: (a, b),
            smooth: false,
            critical: Critical::None,
        }
    }

    /// An umbra covering most of the receiver, its top edge a hair below the receiver's top:
    /// the cut along it would leave a sliver, is refused, and the cell goes to its larger side,
    /// the umbra (it once went to the penumbra side and the mesh interpolated over dark floor).
    #[test]
    fn a_refused_sliver_cut_leaves_a_cell_on_its_larger_side() {
        let floor = ObjectDesc::quad(
            "floor",
            [
                DVec3::new(-1.0, 0.0, 1.0),
                DVec3::new(1.0, 0.0, 1.0),
                DVec3::new(1.0, 0.0, -1.0),
                DVec3::new(-1.0, 0.0, -1.0),
            ],
        );
        let light = LightDesc::rectangle(DVec3::Y * 3.0, DVec3::X, DVec3::Z, 1.0);
        let scene = crate::Scene::try_new(&SceneDesc {
            objects: vec![floor],
            lights: vec![light],
        })
        .unwrap();
        let rid = FaceId(0);
        let frame = ReceiverFrame::new(scene.face(rid));
        let (lo, hi) = frame
            .poly
            .iter()
            .fold((DVec2::INFINITY, DVec2::NEG_INFINITY), |(l, h), p| {
                (l.min(*p), h.max(*p))
            });
        let tol = scene.tolerances();
        let mut dm = ReceiverDm::new(
            rid,
            frame,
            &scene.light().plane,
            1e-12,
            tol.cell_min_area_rel,
        );
        // Penumbra: the left part up to x = 0.5 of the way (counter-clockwise, inside left).
        let xp = lo.x + 0.75 * (hi.x - lo.x);
        let xu = lo.x + 0.7 * (hi.x - lo.x);
        let top = hi.y - 1e-10 * (hi.y - lo.y);
        let (a, b) = (DVec2::new(xp, hi.y + 1.0), DVec2::new(xp, lo.y - 1.0));
        let pen = vec![
            DVec2::new(lo.x - 1.0, lo.y - 1.0),
            DVec2::new(xp, lo.y - 1.0),
            DVec2::new(xp, hi.y + 1.0),
            DVec2::new(lo.x - 1.0, hi.y + 1.0),
        ];
        let umbra = vec![
            DVec2::new(lo.x - 1.0, lo.y - 1.0),
            DVec2::new(xu, lo.y - 1.0),
            DVec2::new(xu, top),
            DVec2::new(lo.x - 1.0, top),
        ];
        let shadow = SingleShadow {
            occluder: FaceId(1),
            penumbra_poly: pen,
            penumbra: vec![edge(b, a, EdgeKind::Penumbra)],
            umbra_poly: umbra,
            umbra: vec![
                edge(
                    DVec2::new(xu, lo.y - 1.0),
                    DVec2::new(xu, top),
                    EdgeKind::Umbra,
                ),
                edge(
                    DVec2::new(xu, top),
                    DVec2::new(lo.x - 1.0, top),
                    EdgeKind::Umbra,
                ),
            ],
            internal: Vec::new(),
        };
        let tree = SingleTree::new(&shadow, 1e-12);
        dm.merge(&shadow, &tree, crate::model::ObjectId(0));
        let inside = DVec2::new(lo.x + 0.3 * (hi.x - lo.x), 0.5 * (lo.y + hi.y));
        let between = DVec2::new(lo.x + 0.72 * (hi.x - lo.x), 0.5 * (lo.y + hi.y));
        assert!(dm.cells[dm.locate(inside).0 as usize].is_dark());
        assert!(!dm.cells[dm.locate(between).0 as usize].is_dark());
    }
}
