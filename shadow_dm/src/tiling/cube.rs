//! The tiling cube: a gridded box around the scene. Each fragment's penumbra volume is cut by
//! the box's sides and scan-converted into their grids, in front-to-back order; the fragments
//! already stored in the cells it covers are its candidate occluders. Instead of testing all
//! sides, the walk starts on the side where the ray from the light's centre through the
//! fragment leaves the box and crosses to a neighbouring side only where the penumbra crosses
//! that side's edge (Haines and Greenberg's light buffer).

use glam::{DVec2, DVec3};

use crate::geom::poly2d;
use crate::geom::polygon::{self, Plane};
use crate::geom::tolerances::ShadowTolerances;
use crate::geom::tolerances::{CUBE_MARGIN, CUBE_PAD_REL};
use crate::model::FaceId;
use crate::order::bsp::OrderingBsp;
use crate::scene::LightView;
use crate::volumes::frame::ReceiverFrame;
use crate::volumes::shadow::single_shadow;

/// Counts of the broad phase.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TilingStats {
    /// Grid cells per side edge.
    pub resolution: usize,
    /// Sides visited by the walks (at most 6 per fragment).
    pub sides_visited: usize,
    /// Grid cells covered, summed over fragments.
    pub cells_covered: usize,
    /// Distinct (occluder, receiver) face pairs found.
    pub pairs: usize,
}

/// The tiling cube and the candidate pairs it found.
#[derive(Clone)]
pub(crate) struct TilingCube {
    lo: DVec3,
    hi: DVec3,
    g: usize,
    /// Per side, per cell: fragment indices stored there.
    cells: Vec<Vec<u32>>,
    /// Per face: the cells its penumbra volume covers (side * g * g + cell).
    pub covered: Vec<Vec<u32>>,
    /// Per receiving face: its candidate occluder faces, sorted.
    pub candidates: Vec<Vec<FaceId>>,
    /// Counts.
    pub stats: TilingStats,
}

/// The runs of consecutive cells in `cells` (sorted cell indices of a `g x g` grid per side),
/// as (row, first column, last column); a row is `side * g + j`.
fn runs(cells: &[u32], g: u32) -> impl Iterator<Item = (u32, u32, u32)> + '_ {
    let mut k = 0;
    std::iter::from_fn(move || {
        let &first = cells.get(k)?;
        let (row, i0) = (first / g, first % g);
        let mut last = first;
        k += 1;
        while let Some(&c) = cells.get(k) {
            if c != last + 1 || c / g != row {
                break;
            }
            last = c;
            k += 1;
        }
        Some((row, i0, last % g))
    })
}

/// Side `s`: axis `s / 2`, at the low (`s` even) or high end; the inward normal points into
/// the box.
fn side_axes(s: usize) -> (usize, usize, usize) {
    let a = s / 2;
    (a, (a + 1) % 3, (a + 2) % 3)
}

impl TilingCube {
    /// The cube around `scene` (bounds grown by 5%), with `g x g` cells per side, filled with
    /// the faces of `order` in its front-to-back order (see [`TilingCube::new`] and
    /// [`TilingCube::pair`]).
    #[cfg(any(test, feature = "strict-checks"))]
    pub(crate) fn build(scene: &LightView<'_>, order: &OrderingBsp, g: usize) -> TilingCube {
        let mut cube = TilingCube::new(scene, g);
        cube.pair(scene, order);
        cube
    }

    /// The cube with every face's penumbra volume scan-converted (faces that neither receive
    /// nor block light are left out).
    pub(crate) fn new(scene: &LightView<'_>, g: usize) -> TilingCube {
        let (lo, hi) = scene.bounds();
        let pad = (hi - lo).max_element() * CUBE_MARGIN + CUBE_PAD_REL * scene.size();
        let (lo, hi) = (lo - DVec3::splat(pad), hi + DVec3::splat(pad));
        let g = g.max(1);
        let mut cube = TilingCube {
            lo,
            hi,
            g,
            cells: vec![Vec::new(); 6 * g * g],
            covered: Vec::new(),
            candidates: vec![Vec::new(); scene.faces().len()],
            stats: TilingStats {
                resolution: g,
                ..Default::default()
            },
        };
        let eps = scene.tolerances().dm_eps_rel * scene.size();
        // Scanning is conservative: only empty penumbrae are dropped.
        let tol = scene.scan_tolerances();
        let nf = scene.faces().len();
        let mut covered = vec![Vec::new(); nf];
        for (f, cov) in covered.iter_mut().enumerate() {
            let face = scene.face(FaceId(f as u32));
            if crate::order::bsp::takes_part(scene, face, eps) {
                *cov = cube.scan(scene, FaceId(f as u32), &face.vertices, &tol);
                cube.stats.cells_covered += cov.len();
            }
        }
        cube.covered = covered;
        cube
    }

    /// Faces stored in the cells that face `f` covers (after [`TilingCube::pair`], every face
    /// that takes part is stored), `f` excluded.
    pub(crate) fn faces_sharing_cells(&self, f: FaceId) -> Vec<FaceId> {
        let mut out: Vec<FaceId> = self.covered[f.0 as usize]
            .iter()
            .flat_map(|&c| self.cells[c as usize].iter().map(|&g| FaceId(g)))
            .filter(|&g| g != f)
            .collect();
        out.sort();
        out.dedup();
        out
    }

    /// Whether the box `[lo, hi]` lies inside the cube.
    pub(crate) fn contains(&self, lo: DVec3, hi: DVec3) -> bool {
        lo.cmpge(self.lo).all() && hi.cmple(self.hi).all()
    }

    /// Makes room for faces added to the scene since the cube was built.
    pub(crate) fn grow(&mut self, faces: usize) {
        if self.covered.len() < faces {
            self.covered.resize(faces, Vec::new());
        }
    }

    /// Takes face `f` out of its cells and scans it again at its current place.
    pub(crate) fn rescan(&mut self, scene: &LightView<'_>, f: FaceId) {
        for c in std::mem::take(&mut self.covered[f.0 as usize]) {
            self.cells[c as usize].retain(|&g| g != f.0);
        }
        let eps = scene.tolerances().dm_eps_rel * scene.size();
        // Scanning is conservative: only empty penumbrae are dropped.
        let tol = scene.scan_tolerances();
        let face = scene.face(f);
        if crate::order::bsp::takes_part(scene, face, eps) {
            let cov = self.scan(scene, f, &face.vertices, &tol);
            for &c in &cov {
                self.cells[c as usize].push(f.0);
            }
            self.covered[f.0 as usize] = cov;
        }
    }

    /// Do the penumbra volumes of faces `a` and `b` meet a common cell?
    pub(crate) fn overlap(&self, a: FaceId, b: FaceId) -> bool {
        let (x, y) = (&self.covered[a.0 as usize], &self.covered[b.0 as usize]);
        let (mut i, mut j) = (0, 0);
        while i < x.len() && j < y.len() {
            match x[i].cmp(&y[j]) {
                std::cmp::Ordering::Less => i += 1,
                std::cmp::Ordering::Greater => j += 1,
                std::cmp::Ordering::Equal => return true,
            }
        }
        false
    }

    /// Stores the faces in the cells in `order`'s front-to-back order and collects, for each
    /// receiving face, the faces found in its cells when it was processed.
    pub(crate) fn pair(&mut self, scene: &LightView<'_>, order: &OrderingBsp) {
        let cube = self;
        // Faces, not fragments, are scanned: a face enters the cube at the rank of its first
        // fragment and asks for its candidate occluders at the rank of its last one, so that
        // it is paired with every face having a fragment before one of its own.
        let nf = scene.faces().len();
        let mut first = vec![u32::MAX; nf];
        let mut last = vec![0u32; nf];
        let mut rep = vec![u32::MAX; nf]; // a fragment standing for the face: the face itself
        for &(k, r) in &order.order {
            let f = order.fragments[k as usize].face.0 as usize;
            first[f] = first[f].min(r);
            last[f] = last[f].max(r);
            rep[f] = k;
        }
        let mut events: Vec<(u32, u8, u32)> = Vec::new(); // (rank, 0 = query / 1 = insert, face)
        for f in 0..nf {
            if rep[f] != u32::MAX {
                events.push((first[f], 1, f as u32));
                if scene.receives(FaceId(f as u32)) {
                    events.push((last[f], 0, f as u32));
                }
            }
        }
        cube.pair_events(events);
    }

    /// Stores every face that takes part in its cells and collects, for each receiving face
    /// that takes part, every face sharing a cell with it (a superset of [`TilingCube::pair`]'s
    /// candidates: no order filters out the faces behind it, whose shadow volumes are empty).
    ///
    /// A face's cells in one row of a side are one run (the rasterisation covers a band of
    /// the row at a time), so two faces share a cell where their runs in a row overlap: each
    /// receiver looks its runs up among the row's, sorted by start. The work follows the rows
    /// two faces share, not their cells (a light beside a facade spreads every face's penumbra
    /// volume over most of the far side: `building_side`'s pairing took 40 s cell by cell).
    pub(crate) fn pair_all(&mut self, scene: &LightView<'_>) {
        for c in &mut self.cells {
            c.clear();
        }
        for c in &mut self.candidates {
            c.clear();
        }
        let g = self.g as u32;
        let mut rows: Vec<Vec<(u32, u32, u32)>> = vec![Vec::new(); 6 * self.g];
        for (f, cov) in self.covered.iter().enumerate() {
            for &c in cov {
                self.cells[c as usize].push(f as u32);
            }
            for (row, i0, i1) in runs(cov, g) {
                rows[row as usize].push((i0, i1, f as u32));
            }
        }
        for r in &mut rows {
            r.sort_unstable();
        }
        let mut stamp = vec![u32::MAX; self.candidates.len()];
        let mut pairs = 0usize;
        for f in 0..scene.faces().len() {
            if !scene.receives(FaceId(f as u32)) {
                continue;
            }
            let fu = f as u32;
            for (row, a, b) in runs(&self.covered[f], g) {
                let list = &rows[row as usize];
                let end = list.partition_point(|&(i0, _, _)| i0 <= b);
                for &(_, i1, o) in &list[..end] {
                    if i1 >= a && o != fu && stamp[o as usize] != fu {
                        stamp[o as usize] = fu;
                        self.candidates[f].push(FaceId(o));
                        pairs += 1;
                    }
                }
            }
        }
        self.stats.pairs = pairs;
        for c in &mut self.candidates {
            c.sort();
        }
    }

    /// Runs `events` (rank, 0 = query / 1 = insert, face): an insert stores the face in the
    /// cells it covers, a query collects the faces stored in its own as its candidates
    /// (sorted).
    fn pair_events(&mut self, mut events: Vec<(u32, u8, u32)>) {
        // Within a rank, queries see the faces inserted at that rank too (equal rank: not
        // ordered among themselves), so inserts go first.
        events.sort_by_key(|&(r, kind, f)| (r, std::cmp::Reverse(kind), f));
        for c in &mut self.cells {
            c.clear();
        }
        for c in &mut self.candidates {
            c.clear();
        }
        let mut stamp = vec![u32::MAX; self.candidates.len()];
        let mut pairs = 0usize;
        for &(_, kind, f) in &events {
            let fu = f as usize;
            if kind == 1 {
                for &c in &self.covered[fu] {
                    self.cells[c as usize].push(f);
                }
            } else {
                for &c in &self.covered[fu] {
                    for &o in &self.cells[c as usize] {
                        if o != f && stamp[o as usize] != f {
                            stamp[o as usize] = f;
                            self.candidates[fu].push(FaceId(o));
                            pairs += 1;
                        }
                    }
                }
            }
        }
        self.stats.pairs = pairs;
        for c in &mut self.candidates {
            c.sort();
        }
    }

    /// The side's plane (inward normal), frame axes and rectangle.
    fn side_frame(&self, s: usize) -> (ReceiverFrame, [DVec2; 4]) {
        let (a, u, v) = side_axes(s);
        let low = s.is_multiple_of(2);
        let mut n = DVec3::ZERO;
        n[a] = if low { 1.0 } else { -1.0 };
        let mut origin = self.lo;
        origin[a] = if low { self.lo[a] } else { self.hi[a] };
        let mut e1 = DVec3::ZERO;
        e1[u] = 1.0;
        let mut e2 = DVec3::ZERO;
        e2[v] = 1.0;
        // Keep e1 x e2 along the inward normal.
        if e1.cross(e2).dot(n) < 0.0 {
            std::mem::swap(&mut e1, &mut e2);
        }
        let plane = Plane::from_point_normal(origin, n);
        let size = (self.hi - self.lo).max_element();
        // A receiver polygon far larger than the side, so that the penumbra is not clipped.
        let big = 1e3 * size;
        let c = 0.5 * (self.lo + self.hi);
        let mut center = c;
        center[a] = origin[a];
        let quad = [
            center - e1 * big - e2 * big,
            center + e1 * big - e2 * big,
            center + e1 * big + e2 * big,
            center - e1 * big + e2 * big,
        ];
        let frame = ReceiverFrame::with_axes(origin, plane, (e1, e2), &quad);
        let mut corners = [DVec2::ZERO; 4];
        let mut p = self.lo;
        p[a] = origin[a];
        let mut q = self.hi;
        q[a] = origin[a];
        let (p2, q2) = (frame.to_2d(p), frame.to_2d(q));
        let (mn, mx) = (p2.min(q2), p2.max(q2));
        corners[0] = mn;
        corners[1] = DVec2::new(mx.x, mn.y);
        corners[2] = mx;
        corners[3] = DVec2::new(mn.x, mx.y);
        (frame, corners)
    }

    /// The side where the ray from `from` towards `to` leaves the box.
    fn exit_side(&self, from: DVec3, to: DVec3) -> usize {
        let d = to - from;
        let mut best = (f64::INFINITY, 0);
        for s in 0..6 {
            let a = s / 2;
            if d[a] == 0.0 {
                continue;
            }
            let wall = if s.is_multiple_of(2) {
                self.lo[a]
            } else {
                self.hi[a]
            };
            let t = (wall - from[a]) / d[a];
            if t > 0.0 && t < best.0 {
                best = (t, s);
            }
        }
        best.1
    }

    /// Scan-converts the penumbra volume of fragment `k` onto the cube: the cells it covers.
    fn scan(
        &mut self,
        scene: &LightView<'_>,
        face: FaceId,
        vertices: &[DVec3],
        tol: &ShadowTolerances,
    ) -> Vec<u32> {
        let light = scene.light();
        let start = self.exit_side(
            polygon::centroid_of_vertices(&light.vertices),
            polygon::area_centroid(vertices),
        );
        let mut visited = [false; 6];
        let mut queue = vec![start];
        visited[start] = true;
        let mut out = Vec::new();
        while let Some(s) = queue.pop() {
            self.stats.sides_visited += 1;
            let (frame, rect) = self.side_frame(s);
            let Some(sh) = single_shadow(
                &frame,
                &light.vertices,
                &light.plane,
                face,
                vertices,
                None,
                tol,
            ) else {
                continue;
            };
            let poly = &sh.penumbra_poly;
            // Neighbours across the edges the penumbra crosses.
            let (mn, mx) = (rect[0], rect[2]);
            let (_, u, v) = side_axes(s);
            let beyond = [
                poly.iter().any(|p| p.x < mn.x),
                poly.iter().any(|p| p.x > mx.x),
                poly.iter().any(|p| p.y < mn.y),
                poly.iter().any(|p| p.y > mx.y),
            ];
            // Which world axis do the frame's x and y run along?
            let ax = if frame.e1[u].abs() > 0.5 { u } else { v };
            let ay = if ax == u { v } else { u };
            let neighbours = [
                2 * ax + usize::from(frame.e1[ax] < 0.0),
                2 * ax + usize::from(frame.e1[ax] > 0.0),
                2 * ay + usize::from(frame.e2[ay] < 0.0),
                2 * ay + usize::from(frame.e2[ay] > 0.0),
            ];
            for (b, &nb) in beyond.iter().zip(&neighbours) {
                if *b && !visited[nb] {
                    visited[nb] = true;
                    queue.push(nb);
                }
            }
            // Conservative rasterisation of the part inside the side.
            let mut clipped = poly.clone();
            let mut tmp = Vec::new();
            for (n, c) in [
                (DVec2::X, -mn.x),
                (-DVec2::X, mx.x),
                (DVec2::Y, -mn.y),
                (-DVec2::Y, mx.y),
            ] {
                poly2d::clip_halfplane(&clipped, n, c, &mut tmp);
                std::mem::swap(&mut clipped, &mut tmp);
            }
            if clipped.len() < 3 {
                continue;
            }
            let g = self.g;
            let (du, dv) = ((mx.x - mn.x) / g as f64, (mx.y - mn.y) / g as f64);
            let (plo, phi) = poly2d::bounds(&clipped);
            let j0 = (((plo.y - mn.y) / dv).floor().max(0.0) as usize).min(g - 1);
            let j1 = (((phi.y - mn.y) / dv).floor().max(0.0) as usize).min(g - 1);
            let mut band = Vec::new();
            for j in j0..=j1 {
                let (y0, y1) = (mn.y + j as f64 * dv, mn.y + (j + 1) as f64 * dv);
                poly2d::clip_halfplane(&clipped, DVec2::Y, -y0, &mut tmp);
                poly2d::clip_halfplane(&tmp, -DVec2::Y, y1, &mut band);
                if band.is_empty() {
                    continue;
                }
                let (blo, bhi) = poly2d::bounds(&band);
                let i0 = (((blo.x - mn.x) / du).floor().max(0.0) as usize).min(g - 1);
                let i1 = (((bhi.x - mn.x) / du).floor().max(0.0) as usize).min(g - 1);
                for i in i0..=i1 {
                    out.push((s * g * g + j * g + i) as u32);
                }
            }
        }
        out.sort();
        out.dedup();
        out
    }

    /// Checks completeness against testing every pair: each (occluder, receiver) pair whose
    /// penumbra meets the receiver is a candidate, and lies in the hull of the light and the
    /// receiver (which the narrow phase tests first). Returns the number of such pairs. Quadratic:
    /// for tests.
    ///
    /// # Panics
    /// On a missed pair.
    #[cfg(any(test, feature = "strict-checks"))]
    pub(crate) fn sanity_check(&self, scene: &LightView<'_>) -> usize {
        use crate::order::bsp::{LightSide, light_side};
        let eps = scene.tolerances().dm_eps_rel * scene.size();
        let tol = scene.shadow_tolerances();
        let light = scene.light();
        let mut interacting = 0;
        for r in scene.receivers() {
            let frame = ReceiverFrame::new(scene.face(r));
            let hull = crate::volumes::light_hull::LightHull::new(
                &light.vertices,
                &scene.face(r).vertices,
                tol.eps3,
            );
            for (i, o) in scene.faces().iter().enumerate() {
                let oid = FaceId(i as u32);
                if oid == r {
                    continue;
                }
                let side = light_side(scene, &o.plane, eps);
                if side == LightSide::InPlane
                    || (side == LightSide::Back && scene.culls_back_faces(o.object))
                {
                    continue;
                }
                if single_shadow(
                    &frame,
                    &light.vertices,
                    &light.plane,
                    oid,
                    &o.vertices,
                    None,
                    &tol,
                )
                .is_some()
                {
                    interacting += 1;
                    assert!(
                        self.candidates[r.0 as usize].binary_search(&oid).is_ok(),
                        "face {} shadows receiver {} but the tiling cube did not pair them",
                        oid.0,
                        r.0
                    );
                    assert!(
                        hull.may_meet(&o.vertices),
                        "face {} shadows receiver {} but lies outside the hull of the light \
                         and the receiver",
                        oid.0,
                        r.0
                    );
                }
            }
        }
        interacting
    }
}
