//! Uniform grids that find things by where they are: triangles by a point or a region
//! ([`FlatIndex`], the flat root of an arrangement's tree), points near a point or a segment
//! ([`PointGrid`]), and segments by their boxes ([`BoxGrid`]).

use glam::DVec2;

use crate::geom::line2::Line2;
use crate::geom::poly2d;

/// A uniform grid over triangles: which ones a region may meet, which one holds a point.
#[derive(Debug)]
pub(crate) struct FlatIndex {
    pub(crate) tris: Vec<[DVec2; 3]>,
    lo: DVec2,
    inv: f64,
    nx: usize,
    ny: usize,
    offsets: Vec<u32>,
    items: Vec<u32>,
}

impl FlatIndex {
    pub(crate) fn new(tris: Vec<[DVec2; 3]>) -> FlatIndex {
        let (mut lo, mut hi) = (DVec2::INFINITY, DVec2::NEG_INFINITY);
        for p in tris.iter().flatten() {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        let ext = (hi - lo).max(DVec2::splat(f64::MIN_POSITIVE));
        let side = ((tris.len() as f64).sqrt() / 1.5).clamp(1.0, 512.0);
        let cell = ext.max_element() / side;
        let (nx, ny) = (
            ((ext.x / cell).ceil() as usize).max(1),
            ((ext.y / cell).ceil() as usize).max(1),
        );
        let mut idx = FlatIndex {
            tris,
            lo,
            inv: 1.0 / cell,
            nx,
            ny,
            offsets: vec![0; nx * ny + 1],
            items: Vec::new(),
        };
        let ranges: Vec<_> = idx.tris.iter().map(|t| idx.range(t)).collect();
        for ((x0, x1), (y0, y1)) in &ranges {
            for y in *y0..=*y1 {
                for x in *x0..=*x1 {
                    idx.offsets[y * nx + x + 1] += 1;
                }
            }
        }
        for i in 0..nx * ny {
            idx.offsets[i + 1] += idx.offsets[i];
        }
        let mut fill = idx.offsets.clone();
        idx.items = vec![0; idx.offsets[nx * ny] as usize];
        for (t, ((x0, x1), (y0, y1))) in ranges.iter().enumerate() {
            for y in *y0..=*y1 {
                for x in *x0..=*x1 {
                    let k = &mut fill[y * nx + x];
                    idx.items[*k as usize] = t as u32;
                    *k += 1;
                }
            }
        }
        idx
    }

    pub(crate) fn cell_of(&self, p: DVec2) -> (usize, usize) {
        let q = (p - self.lo) * self.inv;
        (
            (q.x.max(0.0) as usize).min(self.nx - 1),
            (q.y.max(0.0) as usize).min(self.ny - 1),
        )
    }

    pub(crate) fn range(&self, pts: &[DVec2]) -> ((usize, usize), (usize, usize)) {
        let (lo, hi) = poly2d::bounds(pts);
        let (a, b) = (self.cell_of(lo), self.cell_of(hi));
        ((a.0, b.0), (a.1, b.1))
    }

    /// Number of triangles.
    #[cfg(any(test, feature = "strict-checks"))]
    pub(crate) fn len(&self) -> usize {
        self.tris.len()
    }

    /// The triangles whose grid cells `region`'s box meets (sorted, once each).
    pub(crate) fn overlapping(&self, region: &[DVec2]) -> Vec<u32> {
        if region.is_empty() {
            return Vec::new();
        }
        let ((x0, x1), (y0, y1)) = self.range(region);
        let cells = (y0..=y1).flat_map(|y| (x0..=x1).map(move |x| y * self.nx + x));
        let entries =
            |c: usize| &self.items[self.offsets[c] as usize..self.offsets[c + 1] as usize];
        let words = self.tris.len().div_ceil(64);
        let count: usize = cells.clone().map(|c| entries(c).len()).sum();
        if count < words / 4 {
            // Few entries against a big index (a small region of a large floor): sorting them
            // costs less than a bit per triangle.
            let mut out: Vec<u32> = cells.flat_map(entries).copied().collect();
            out.sort_unstable();
            out.dedup();
            return out;
        }
        // A bit per triangle, read back in order: sorted and once each without sorting every
        // grid entry (a drag frame's shadows over a refined base meet thousands).
        let mut seen = vec![0u64; words];
        for c in cells {
            for &t in entries(c) {
                seen[t as usize / 64] |= 1u64 << (t % 64);
            }
        }
        let mut out = Vec::with_capacity(seen.iter().map(|w| w.count_ones() as usize).sum());
        for (w, &bits) in seen.iter().enumerate() {
            let mut b = bits;
            while b != 0 {
                out.push(w as u32 * 64 + b.trailing_zeros());
                b &= b - 1;
            }
        }
        out
    }

    /// `region` clipped to triangle `t` widened by `eps` (into `out`); returns its area.
    pub(crate) fn clip(&self, t: u32, region: &[DVec2], eps: f64, out: &mut Vec<DVec2>) -> f64 {
        let mut cur = region.to_vec();
        for l in self.edge_lines(t) {
            poly2d::clip_halfplane(&cur, l.n, l.c + eps, out);
            std::mem::swap(&mut cur, out);
            if cur.is_empty() {
                break;
            }
        }
        *out = cur;
        poly2d::signed_area(out)
    }

    /// The triangle holding `p` (the one it lies deepest in, among those of its grid cell).
    pub(crate) fn locate(&self, p: DVec2) -> u32 {
        let (x, y) = self.cell_of(p);
        let c = y * self.nx + x;
        let items = &self.items[self.offsets[c] as usize..self.offsets[c + 1] as usize];
        let depth = |t: u32| {
            self.edge_lines(t)
                .iter()
                .map(|l| l.distance(p))
                .fold(f64::INFINITY, f64::min)
        };
        let pick = |it: &mut dyn Iterator<Item = u32>| {
            it.map(|t| (t, depth(t)))
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(t, _)| t)
        };
        pick(&mut items.iter().copied())
            .or_else(|| pick(&mut (0..self.tris.len() as u32)))
            .unwrap_or(0)
    }

    /// Triangle `t`'s edge lines (its inside in front).
    pub(crate) fn edge_lines(&self, t: u32) -> smallvec::SmallVec<[Line2; 3]> {
        let [a, b, c] = self.tris[t as usize];
        [(a, b), (b, c), (c, a)]
            .iter()
            .filter_map(|&(p, q)| Line2::through(p, q))
            .collect()
    }
}

/// The points by cells of a uniform grid.
pub(crate) struct PointGrid {
    lo: DVec2,
    inv: f64,
    n: usize,
    offsets: Vec<u32>,
    items: Vec<u32>,
}

impl PointGrid {
    pub(crate) fn new(pts: &[DVec2]) -> PointGrid {
        let (lo, hi) = poly2d::bounds(pts);
        let n = ((pts.len() as f64).sqrt() as usize).clamp(1, 256);
        let ext = (hi - lo).max_element().max(f64::MIN_POSITIVE);
        let mut g = PointGrid {
            lo,
            inv: n as f64 / ext,
            n,
            offsets: vec![0; n * n + 1],
            items: vec![0; pts.len()],
        };
        let cells: Vec<usize> = pts.iter().map(|&p| g.index(g.cell(p))).collect();
        for &c in &cells {
            g.offsets[c + 1] += 1;
        }
        for i in 0..n * n {
            g.offsets[i + 1] += g.offsets[i];
        }
        let mut fill = g.offsets.clone();
        for (i, &c) in cells.iter().enumerate() {
            g.items[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
        g
    }

    pub(crate) fn cell(&self, p: DVec2) -> (usize, usize) {
        let q = (p - self.lo) * self.inv;
        (
            (q.x.max(0.0) as usize).min(self.n - 1),
            (q.y.max(0.0) as usize).min(self.n - 1),
        )
    }

    pub(crate) fn index(&self, (x, y): (usize, usize)) -> usize {
        y * self.n + x
    }

    /// The points in the box `lo ..= hi` (into `out`).
    pub(crate) fn in_box(&self, pts: &[DVec2], lo: DVec2, hi: DVec2, out: &mut Vec<u32>) {
        out.clear();
        let (c0, c1) = (self.cell(lo), self.cell(hi));
        for y in c0.1..=c1.1 {
            for x in c0.0..=c1.0 {
                let c = self.index((x, y));
                out.extend(
                    self.items[self.offsets[c] as usize..self.offsets[c + 1] as usize]
                        .iter()
                        .copied()
                        .filter(|&v| {
                            let p = pts[v as usize];
                            p.x >= lo.x && p.y >= lo.y && p.x <= hi.x && p.y <= hi.y
                        }),
                );
            }
        }
    }

    /// The points other than `a` and `b` within `eps` of segment `a -> b`, strictly between
    /// them, by their parameter along it (into `out`).
    pub(crate) fn near_segment(
        &self,
        pts: &[DVec2],
        a: u32,
        b: u32,
        eps: f64,
        out: &mut Vec<(f64, u32)>,
    ) {
        out.clear();
        let (pa, pb) = (pts[a as usize], pts[b as usize]);
        let d = pb - pa;
        let len2 = d.length_squared();
        let (c0, c1) = (
            self.cell(pa.min(pb) - DVec2::splat(eps)),
            self.cell(pa.max(pb) + DVec2::splat(eps)),
        );
        for y in c0.1..=c1.1 {
            for x in c0.0..=c1.0 {
                let c = self.index((x, y));
                for &v in &self.items[self.offsets[c] as usize..self.offsets[c + 1] as usize] {
                    if v == a || v == b {
                        continue;
                    }
                    let p = pts[v as usize];
                    let t = (p - pa).dot(d) / len2;
                    if t <= 0.0 || t >= 1.0 {
                        continue;
                    }
                    if (pa + d * t).distance(p) <= eps {
                        out.push((t, v));
                    }
                }
            }
        }
        out.sort_by(|x, y| x.0.total_cmp(&y.0));
    }
}

/// The parts by grid cell of their boxes, to find the part an edge of the triangulation lies
/// on.
pub(crate) struct BoxGrid {
    lo: DVec2,
    inv: f64,
    n: usize,
    pub(crate) cells: Vec<Vec<u32>>,
}

impl BoxGrid {
    /// A grid over `lo ..= hi` holding each of `boxes` in the cells it covers.
    pub(super) fn new(boxes: &[(DVec2, DVec2)], lo: DVec2, hi: DVec2) -> BoxGrid {
        let side = ((boxes.len() as f64).sqrt()).clamp(1.0, 256.0);
        let ext = (hi - lo).max_element().max(f64::MIN_POSITIVE);
        let n = side as usize;
        let mut g = BoxGrid {
            lo,
            inv: n as f64 / ext,
            n,
            cells: vec![Vec::new(); n * n],
        };
        for (i, (blo, bhi)) in boxes.iter().enumerate() {
            let (a, b) = (g.cell(*blo), g.cell(*bhi));
            for y in a.1..=b.1 {
                for x in a.0..=b.0 {
                    g.cells[y * n + x].push(i as u32);
                }
            }
        }
        g
    }

    /// The boxes sharing a cell with the box `lo ..= hi` (sorted, once each; into `out`).
    pub(super) fn query(&self, lo: DVec2, hi: DVec2, out: &mut Vec<u32>) {
        out.clear();
        let (a, b) = (self.cell(lo), self.cell(hi));
        for y in a.1..=b.1 {
            for x in a.0..=b.0 {
                out.extend_from_slice(&self.cells[y * self.n + x]);
            }
        }
        out.sort_unstable();
        out.dedup();
    }

    pub(crate) fn cell(&self, p: DVec2) -> (usize, usize) {
        let q = (p - self.lo) * self.inv;
        (
            (q.x.max(0.0) as usize).min(self.n - 1),
            (q.y.max(0.0) as usize).min(self.n - 1),
        )
    }

    /// The boxes held by the cell that holds `p`.
    pub(crate) fn at(&self, p: DVec2) -> &[u32] {
        let (x, y) = self.cell(p);
        &self.cells[y * self.n + x]
    }
}
