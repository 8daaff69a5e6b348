//! The ordering BSP: a BSP of the faces whose plane has the whole light on one side (`T'`),
//! with the *offending* faces (whose plane cuts the light) filtered down to its leaves, where
//! they are ordered by a priority graph. Walking it near-side-first gives one front-to-back
//! order valid from every point of the light: at every node the whole light is on the near
//! side of the node's plane.
//!
//! Faces with the light in their plane, and back faces of closed solids, neither receive nor
//! block light and are left out.

use glam::DVec3;

use crate::geom::polygon::{self, clip_convex_by};
use crate::geom::predicates::Sign;
use crate::geom::tolerances::ShadowTolerances;
use crate::model::FaceId;
use crate::scene::LightView;
use crate::volumes::frame::ReceiverFrame;
use crate::volumes::shadow::single_shadow;

/// How a face's plane lies against the light.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum LightSide {
    /// The whole light is strictly in front (it can receive on its whole front).
    Front,
    /// The whole light is behind (it receives nothing; it blocks only if its object is open).
    Back,
    /// The plane cuts the light.
    Offending,
    /// The light lies in the plane: neither receives nor blocks.
    InPlane,
}

/// Classifies a plane against the light's vertices.
pub(crate) fn light_side(scene: &LightView<'_>, plane: &polygon::Plane, eps: f64) -> LightSide {
    let mut pos = false;
    let mut neg = false;
    for v in &scene.light().vertices {
        match Sign::with_tolerance(plane.distance(*v), eps) {
            Sign::Positive => pos = true,
            Sign::Negative => neg = true,
            Sign::Zero => {}
        }
    }
    match (pos, neg) {
        (true, false) => LightSide::Front,
        (false, true) => LightSide::Back,
        (true, true) => LightSide::Offending,
        (false, false) => LightSide::InPlane,
    }
}

/// Whether a face takes part in the shadows at all: not with the light in its plane, and not a
/// back face of a closed solid (its front faces block whatever it would).
pub(crate) fn takes_part(scene: &LightView<'_>, face: &crate::model::Face, eps: f64) -> bool {
    if scene.object(face.object).removed {
        return false;
    }
    match light_side(scene, &face.plane, eps) {
        LightSide::InPlane => false,
        LightSide::Back => !scene.culls_back_faces(face.object),
        _ => true,
    }
}

/// The most offending fragments of one cell that are ordered by a priority graph.
pub(crate) const MAX_PRIORITY_GRAPH: usize = 48;

/// A piece of a face (faces are split by the planes of the BSP).
#[derive(Clone, Debug)]
pub(crate) struct Fragment {
    /// The face it belongs to.
    pub face: FaceId,
    /// Its polygon.
    pub vertices: Vec<DVec3>,
}

#[derive(Clone, Debug)]
enum Node {
    Split {
        /// The splitting face's plane (the first fragment's face).
        plane: polygon::Plane,
        /// Whether the light is on the plane's front side (near side = front).
        light_in_front: bool,
        /// Fragments lying in the plane.
        on: Vec<u32>,
        front: u32,
        back: u32,
    },
    /// A cell of `T'`, holding offending fragments.
    Leaf { offending: Vec<u32> },
}

/// The ordering BSP and the front-to-back order it gives.
#[derive(Clone, Debug)]
pub(crate) struct OrderingBsp {
    nodes: Vec<Node>,
    /// All fragments.
    pub fragments: Vec<Fragment>,
    /// Fragments in front-to-back order, as ranks: fragments of equal rank (a cycle of
    /// offending fragments in one cell) are not ordered among themselves.
    pub order: Vec<(u32, u32)>,
    /// Offending fragments that could not be ordered (in cycles).
    pub cycles: usize,
    /// Offending fragments left in unordered groups (cells with more than
    /// [`MAX_PRIORITY_GRAPH`] of them).
    pub unordered: usize,
    eps: f64,
}

impl OrderingBsp {
    /// Builds the BSP over the faces of `scene` that can receive or block light.
    #[cfg(any(test, feature = "strict-checks"))]
    pub(crate) fn build(scene: &LightView<'_>) -> OrderingBsp {
        OrderingBsp::build_filtered(scene, |_, _| true)
    }

    /// As [`OrderingBsp::build`]; when ordering the offending fragments of one cell, only pairs
    /// for which `may_interact` holds (say, their penumbra volumes meet in the tiling cube) are
    /// tested for a shadow relation.
    pub(crate) fn build_filtered(
        scene: &LightView<'_>,
        may_interact: impl Fn(FaceId, FaceId) -> bool,
    ) -> OrderingBsp {
        let eps = scene.tolerances().dm_eps_rel * scene.size();
        let mut fragments = Vec::new();
        let mut t_prime = Vec::new();
        let mut offending = Vec::new();
        for (i, f) in scene.faces().iter().enumerate() {
            if !takes_part(scene, f, eps) {
                continue;
            }
            let side = light_side(scene, &f.plane, eps);
            let k = fragments.len() as u32;
            fragments.push(Fragment {
                face: FaceId(i as u32),
                vertices: f.vertices.clone(),
            });
            if side == LightSide::Offending {
                offending.push(k);
            } else {
                t_prime.push(k);
            }
        }
        let mut bsp = OrderingBsp {
            nodes: Vec::new(),
            fragments,
            order: Vec::new(),
            cycles: 0,
            unordered: 0,
            eps,
        };
        bsp.build_node(scene, t_prime);
        for k in offending {
            bsp.insert_offending(0, k);
        }
        bsp.compute_order(scene, &may_interact);
        bsp
    }

    fn push(&mut self, n: Node) -> u32 {
        self.nodes.push(n);
        self.nodes.len() as u32 - 1
    }

    /// Splits fragment `k` by `plane`: (front part, back part), either possibly absent.
    fn split(&mut self, k: u32, plane: &polygon::Plane) -> (Option<u32>, Option<u32>, bool) {
        let v = &self.fragments[k as usize].vertices;
        let (mut pos, mut neg) = (false, false);
        for p in v {
            match Sign::with_tolerance(plane.distance(*p), self.eps) {
                Sign::Positive => pos = true,
                Sign::Negative => neg = true,
                Sign::Zero => {}
            }
        }
        match (pos, neg) {
            (false, false) => (None, None, true),
            (true, false) => (Some(k), None, false),
            (false, true) => (None, Some(k), false),
            (true, true) => {
                let mut f = Vec::new();
                let mut b = Vec::new();
                clip_convex_by(v, |p| plane.distance(p), &mut f);
                clip_convex_by(v, |p| -plane.distance(p), &mut b);
                let face = self.fragments[k as usize].face;
                self.fragments[k as usize].vertices = f;
                self.fragments.push(Fragment { face, vertices: b });
                (Some(k), Some(self.fragments.len() as u32 - 1), false)
            }
        }
    }

    fn build_node(&mut self, scene: &LightView<'_>, frags: Vec<u32>) -> u32 {
        let Some(&first) = frags.first() else {
            return self.push(Node::Leaf {
                offending: Vec::new(),
            });
        };
        let face = scene.face(self.fragments[first as usize].face);
        let plane = face.plane;
        let light_in_front = light_side(scene, &plane, self.eps) == LightSide::Front;
        let mut on = vec![first];
        let mut fr = Vec::new();
        let mut bk = Vec::new();
        for &k in &frags[1..] {
            match self.split(k, &plane) {
                (_, _, true) => on.push(k),
                (f, b, false) => {
                    fr.extend(f);
                    bk.extend(b);
                }
            }
        }
        let me = self.push(Node::Leaf {
            offending: Vec::new(),
        });
        let front = self.build_node(scene, fr);
        let back = self.build_node(scene, bk);
        self.nodes[me as usize] = Node::Split {
            plane,
            light_in_front,
            on,
            front,
            back,
        };
        me
    }

    fn insert_offending(&mut self, node: u32, k: u32) {
        let (plane, front, back) = match &mut self.nodes[node as usize] {
            Node::Leaf { offending } => {
                offending.push(k);
                return;
            }
            Node::Split {
                plane, front, back, ..
            } => (*plane, *front, *back),
        };
        match self.split(k, &plane) {
            // In a node's plane: the light is wholly on one side of it, so it is not
            // offending after all at this precision; keep it on the near side.
            (_, _, true) => self.insert_offending(front, k),
            (f, b, false) => {
                if let Some(f) = f {
                    self.insert_offending(front, f);
                }
                if let Some(b) = b {
                    self.insert_offending(back, b);
                }
            }
        }
    }

    /// Cheap necessary condition for fragment `a` to shadow face `b`: part of `a` lies in
    /// front of `b`'s plane, and `b` receives.
    fn may_shadow(&self, scene: &LightView<'_>, a: u32, b: FaceId) -> bool {
        let fb = scene.face(b);
        scene.receives(b)
            && self.fragments[a as usize]
                .vertices
                .iter()
                .any(|v| Sign::with_tolerance(fb.plane.distance(*v), self.eps) == Sign::Positive)
    }

    /// Does fragment `a` cast a shadow on the receiving side of face `b`?
    fn shadows(&self, scene: &LightView<'_>, a: u32, b: u32, tol: &ShadowTolerances) -> bool {
        let fb = scene.face(self.fragments[b as usize].face);
        if !scene.receives(self.fragments[b as usize].face) {
            return false;
        }
        let frame = ReceiverFrame::new(fb);
        let light = scene.light();
        single_shadow(
            &frame,
            &light.vertices,
            &light.plane,
            self.fragments[a as usize].face,
            &self.fragments[a as usize].vertices,
            None,
            tol,
        )
        .is_some()
    }

    fn compute_order(
        &mut self,
        scene: &LightView<'_>,
        may_interact: &impl Fn(FaceId, FaceId) -> bool,
    ) {
        let tol = scene.shadow_tolerances();
        let mut order = Vec::with_capacity(self.fragments.len());
        let mut rank = 0u32;
        let mut stack = vec![(0u32, false)];
        // Iterative near-side-first walk: (node, expanded).
        while let Some((n, expanded)) = stack.pop() {
            match self.nodes[n as usize].clone() {
                Node::Leaf { offending } => {
                    let groups = self.order_cell(scene, &offending, &tol, may_interact);
                    for g in groups {
                        for k in g {
                            order.push((k, rank));
                        }
                        rank += 1;
                    }
                }
                Node::Split {
                    light_in_front,
                    on,
                    front,
                    back,
                    ..
                } => {
                    let (near, far) = if light_in_front {
                        (front, back)
                    } else {
                        (back, front)
                    };
                    if !expanded {
                        // Visit near, then this node's fragments, then far.
                        stack.push((far, false));
                        stack.push((n, true));
                        stack.push((near, false));
                    } else {
                        for k in on {
                            order.push((k, rank));
                        }
                        rank += 1;
                    }
                }
            }
        }
        self.order = order;
    }

    /// Orders the offending fragments of one cell: a priority graph (`a -> b` if `a` shadows
    /// `b`), topologically sorted; fragments in a cycle form one group of equal rank.
    fn order_cell(
        &mut self,
        scene: &LightView<'_>,
        frags: &[u32],
        tol: &ShadowTolerances,
        may_interact: &impl Fn(FaceId, FaceId) -> bool,
    ) -> Vec<Vec<u32>> {
        let n = frags.len();
        if n <= 1 {
            return frags.iter().map(|&k| vec![k]).collect();
        }
        // The priority graph costs a test per pair: past this many fragments in one cell, they
        // stay one unordered group (both directions of every pair are then examined, which
        // loses nothing).
        if n > MAX_PRIORITY_GRAPH {
            self.unordered += n;
            return vec![frags.to_vec()];
        }
        let mut succ = vec![Vec::new(); n];
        for i in 0..n {
            let fi = self.fragments[frags[i] as usize].face;
            for j in 0..n {
                let fj = self.fragments[frags[j] as usize].face;
                if i != j
                    && fi != fj
                    && may_interact(fi, fj)
                    && self.may_shadow(scene, frags[i], fj)
                    && self.shadows(scene, frags[i], frags[j], tol)
                {
                    succ[i].push(j);
                }
            }
        }
        // Tarjan's strongly connected components come out in reverse topological order.
        let sccs = tarjan(&succ);
        let mut groups: Vec<Vec<u32>> = sccs
            .into_iter()
            .rev()
            .map(|c| c.into_iter().map(|i| frags[i]).collect::<Vec<_>>())
            .collect();
        for g in &groups {
            if g.len() > 1 {
                self.cycles += g.len();
            }
        }
        groups.retain(|g| !g.is_empty());
        groups
    }

    /// Checks the invariants: every node reachable, every fragment in exactly one place and on
    /// the correct side of every plane above it (within the tolerance), the fragments of each
    /// face adding up to its area, the light wholly on one side of every node plane, and the
    /// order holding every fragment once with non-decreasing ranks.
    ///
    /// # Panics
    /// On the first broken invariant.
    #[cfg(any(test, feature = "strict-checks"))]
    pub(crate) fn sanity_check(&self, scene: &LightView<'_>) {
        let mut seen = vec![0u32; self.fragments.len()];
        let mut reached = vec![false; self.nodes.len()];
        let mut stack: Vec<(u32, Vec<(polygon::Plane, f64)>)> = vec![(0, Vec::new())];
        let check = |k: u32, planes: &[(polygon::Plane, f64)]| {
            for (pl, s) in planes {
                for v in &self.fragments[k as usize].vertices {
                    assert!(
                        s * pl.distance(*v) >= -crate::geom::tolerances::CHECK_SIDE_EPS * self.eps,
                        "fragment {k} on the wrong side of a plane above it"
                    );
                }
            }
        };
        while let Some((n, planes)) = stack.pop() {
            assert!(!reached[n as usize], "node {n} reached twice");
            reached[n as usize] = true;
            match &self.nodes[n as usize] {
                Node::Leaf { offending } => {
                    for &k in offending {
                        seen[k as usize] += 1;
                        check(k, &planes);
                    }
                }
                Node::Split {
                    plane,
                    light_in_front,
                    on,
                    front,
                    back,
                } => {
                    let ls = light_side(scene, plane, self.eps);
                    assert!(
                        ls == LightSide::Front || ls == LightSide::Back,
                        "light cut by a node plane"
                    );
                    assert_eq!(*light_in_front, ls == LightSide::Front);
                    for &k in on {
                        seen[k as usize] += 1;
                        check(k, &planes);
                    }
                    let mut pf = planes.clone();
                    pf.push((*plane, 1.0));
                    let mut pb = planes;
                    pb.push((*plane, -1.0));
                    stack.push((*front, pf));
                    stack.push((*back, pb));
                }
            }
        }
        assert!(reached.iter().all(|&r| r), "unreachable node");
        assert!(
            seen.iter().all(|&s| s == 1),
            "a fragment is missing or stored twice"
        );
        let mut area = vec![0.0; scene.faces().len()];
        for f in &self.fragments {
            area[f.face.0 as usize] += 0.5 * polygon::newell_normal(&f.vertices).length();
        }
        for f in &self.fragments {
            let face = scene.face(f.face);
            let a = area[f.face.0 as usize];
            assert!(
                (a - face.area).abs() <= crate::geom::tolerances::CHECK_AREA_REL * face.area,
                "fragments of face {} cover {a} of {}",
                f.face.0,
                face.area
            );
        }
        let mut in_order = vec![0u32; self.fragments.len()];
        let mut last = 0;
        for &(k, r) in &self.order {
            in_order[k as usize] += 1;
            assert!(r >= last, "ranks decrease");
            last = r;
        }
        assert!(
            in_order.iter().all(|&c| c == 1),
            "order misses or repeats a fragment"
        );
    }
}

/// Tarjan's strongly connected components (iterative), in reverse topological order.
fn tarjan(succ: &[Vec<usize>]) -> Vec<Vec<usize>> {
    let n = succ.len();
    let mut index = vec![usize::MAX; n];
    let mut low = vec![0; n];
    let mut on_stack = vec![false; n];
    let mut stack = Vec::new();
    let mut out = Vec::new();
    let mut next = 0;
    for root in 0..n {
        if index[root] != usize::MAX {
            continue;
        }
        let mut call: Vec<(usize, usize)> = vec![(root, 0)];
        index[root] = next;
        low[root] = next;
        next += 1;
        stack.push(root);
        on_stack[root] = true;
        while let Some(&mut (v, ref mut i)) = call.last_mut() {
            if *i < succ[v].len() {
                let w = succ[v][*i];
                *i += 1;
                if index[w] == usize::MAX {
                    index[w] = next;
                    low[w] = next;
                    next += 1;
                    stack.push(w);
                    on_stack[w] = true;
                    call.push((w, 0));
                } else if on_stack[w] {
                    low[v] = low[v].min(index[w]);
                }
            } else {
                call.pop();
                if let Some(&(u, _)) = call.last() {
                    low[u] = low[u].min(low[v]);
                }
                if low[v] == index[v] {
                    let mut comp = Vec::new();
                    loop {
                        let w = stack.pop().expect("on stack");
                        on_stack[w] = false;
                        comp.push(w);
                        if w == v {
                            break;
                        }
                    }
                    out.push(comp);
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tarjan_orders_a_chain_and_groups_a_cycle() {
        // 0 -> 1 -> 2, 2 -> 1 (cycle {1, 2}), 3 alone.
        let succ = vec![vec![1], vec![2], vec![1], vec![]];
        let mut comps = tarjan(&succ);
        comps.reverse(); // topological
        let pos = |x: usize| comps.iter().position(|c| c.contains(&x)).unwrap();
        assert!(pos(0) < pos(1));
        assert_eq!(pos(1), pos(2));
        assert_eq!(comps.iter().map(|c| c.len()).sum::<usize>(), 4);
    }
}
