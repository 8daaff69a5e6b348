//! The single DM-tree of one occluder on one receiver: a linear BSP of the penumbra boundary,
//! the umbra boundary attached at its back, and the internal edges filtered into the penumbra
//! cells (as in the paper's Section 3.3.1).

use glam::DVec2;

use crate::geom::predicates::Sign;
use crate::volumes::shadow::{ShadowEdge, SingleShadow};

/// What a leaf of the single tree is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum SingleCell {
    /// Outside the penumbra: the occluder hides nothing.
    Outside,
    /// In the penumbra: the occluder hides part of the light.
    Penumbra,
    /// In the umbra: the occluder hides all of it.
    Umbra,
}

/// A node of the single tree.
#[derive(Clone, Copy, Debug)]
pub(crate) enum SingleNode {
    /// Splits by an edge's line; the front side is inside.
    Split {
        /// The edge (line, kind, true segment).
        edge: ShadowEdge,
        /// Front child.
        front: u32,
        /// Back child.
        back: u32,
        /// Where a cell goes when cutting it would leave a sliver: the front for penumbra
        /// boundaries (lists stay supersets of the exact ones), the back for umbra boundaries
        /// (no false umbra), the larger part for internal edges.
        prefer_front: Option<bool>,
    },
    /// A cell.
    Leaf(SingleCell),
}

/// The single DM-tree.
#[derive(Clone, Debug)]
pub(crate) struct SingleTree {
    /// Nodes; 0 is the root.
    pub nodes: Vec<SingleNode>,
}

impl SingleTree {
    /// Builds the tree of `shadow`: penumbra edges, then umbra edges, then internal edges.
    pub(crate) fn new(shadow: &SingleShadow, eps: f64) -> SingleTree {
        let mut t = SingleTree { nodes: Vec::new() };
        let inner = t.chain(&shadow.penumbra, SingleCell::Outside, Some(true), |t| {
            if shadow.umbra.is_empty() && shadow.umbra_poly.is_empty() {
                t.leaf(SingleCell::Penumbra)
            } else if shadow.umbra.is_empty() {
                // The umbra fills the penumbra (a contact with nothing but D0 edges).
                t.leaf(SingleCell::Umbra)
            } else {
                // A cut refused as a sliver leaves the cell on its larger side: a cell mostly
                // in the umbra is dark (its sliver outside is within a hair of the umbra's
                // boundary, where the value is near 0), one mostly outside stays penumbra.
                t.chain(&shadow.umbra, SingleCell::Penumbra, None, |t| {
                    t.leaf(SingleCell::Umbra)
                })
            }
        });
        debug_assert_eq!(inner, 0);
        for e in &shadow.internal {
            t.insert(0, *e, e.segment.0, e.segment.1, eps, false);
        }
        t
    }

    /// The tree of a region that is all umbra (a convex solid's, see
    /// `volumes::solid::solid_umbra`): its edges' chain, a refused sliver cut leaving a cell on
    /// its larger side.
    pub(crate) fn umbra_only(shadow: &SingleShadow) -> SingleTree {
        let mut t = SingleTree { nodes: Vec::new() };
        let inner = t.chain(&shadow.penumbra, SingleCell::Outside, None, |t| {
            t.leaf(SingleCell::Umbra)
        });
        debug_assert_eq!(inner, 0);
        t
    }

    /// A tree of contact (D0) segments only: it splits cells along them and changes no value
    /// (for faces that touch the receiver but are not occluders, such as the bottom of a box
    /// standing on it).
    pub(crate) fn contacts(segments: &[ShadowEdge], eps: f64) -> SingleTree {
        let mut t = SingleTree {
            nodes: vec![SingleNode::Leaf(SingleCell::Outside)],
        };
        for e in segments {
            t.insert(0, *e, e.segment.0, e.segment.1, eps, true);
        }
        t
    }

    fn leaf(&mut self, c: SingleCell) -> u32 {
        self.nodes.push(SingleNode::Leaf(c));
        self.nodes.len() as u32 - 1
    }

    /// A linear chain of `edges`: each node's back is a `back` leaf, the last front is `last`.
    /// The first node pushed is the chain's head.
    fn chain(
        &mut self,
        edges: &[ShadowEdge],
        back: SingleCell,
        prefer_front: Option<bool>,
        last: impl FnOnce(&mut Self) -> u32,
    ) -> u32 {
        let Some((e, rest)) = edges.split_first() else {
            return last(self);
        };
        let me = self.leaf(back); // placeholder, replaced below
        let b = self.leaf(back);
        let f = self.chain(rest, back, prefer_front, last);
        self.nodes[me as usize] = SingleNode::Split {
            edge: *e,
            front: f,
            back: b,
            prefer_front,
        };
        me
    }

    /// Filters the segment `a -> b` of `edge` down from `node`; where it reaches a penumbra
    /// leaf (any leaf with `into_any`), the leaf becomes a split by the edge's line.
    fn insert(
        &mut self,
        node: u32,
        edge: ShadowEdge,
        a: DVec2,
        b: DVec2,
        eps: f64,
        into_any: bool,
    ) {
        if (b - a).length() <= eps {
            return;
        }
        match self.nodes[node as usize] {
            SingleNode::Leaf(c) if into_any || c == SingleCell::Penumbra => {
                let f = self.leaf(c);
                let bk = self.leaf(c);
                self.nodes[node as usize] = SingleNode::Split {
                    edge: ShadowEdge {
                        segment: (a, b),
                        ..edge
                    },
                    front: f,
                    back: bk,
                    prefer_front: None,
                };
            }
            SingleNode::Leaf(_) => {}
            SingleNode::Split {
                edge: e,
                front,
                back,
                ..
            } => {
                let (sa, sb) = (e.line.side(a, eps), e.line.side(b, eps));
                match (sa, sb) {
                    (Sign::Zero, Sign::Zero) => {} // on an existing edge
                    (Sign::Negative, Sign::Positive) | (Sign::Positive, Sign::Negative) => {
                        let m = e.line.crossing(a, b);
                        let (pa, pb) = if sa == Sign::Positive {
                            (front, back)
                        } else {
                            (back, front)
                        };
                        self.insert(pa, edge, a, m, eps, into_any);
                        self.insert(pb, edge, m, b, eps, into_any);
                    }
                    _ if sa == Sign::Negative || sb == Sign::Negative => {
                        self.insert(back, edge, a, b, eps, into_any)
                    }
                    _ => self.insert(front, edge, a, b, eps, into_any),
                }
            }
        }
    }
}
