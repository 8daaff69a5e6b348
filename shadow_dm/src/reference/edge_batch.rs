//! The evaluation kernel's form factors: every edge of the polygons one evaluation sums (the
//! visible base, less each shadow) gathered into arrays (each edge's start and end corner in
//! the light's plane, its polygon's weight), and their Lambert terms computed in one pass that
//! the compiler vectorizes for the instruction set `pulp` picks at run time (four lanes with
//! AVX2, two with SSE2: the same numbers). No branch on the data (each choice a blend), one
//! square root and three divisions per edge, the angle from Cephes' `atan` rational with its
//! reduction folded into one division (see [`angle_lane`]). Nothing of the
//! mesh's data structures: the same arrays are what a GPU compute pass would take.

use glam::{DVec2, DVec3};

/// The edges of one evaluation, as directions from the point, with each polygon's weight
/// (+1 for the light's visible base or a fragment, -1 for a shadow taken out of it).
#[derive(Default)]
pub(crate) struct EdgeBatch {
    /// Each edge's start corner and end corner in the plane.
    a: Vec<DVec2>,
    b: Vec<DVec2>,
    w: Vec<f64>,
    terms: Vec<f64>,
    /// The plane of the corners, as directions from the point.
    frame: Option<PlaneFrom>,
}

/// The plane the polygons lie in, as directions from the point: `o + u e1 + v e2` for a
/// corner `(u, v)`.
#[derive(Clone, Copy)]
pub(crate) struct PlaneFrom {
    /// The plane's origin less the point.
    pub o: DVec3,
    /// The plane's axes.
    pub e1: DVec3,
    /// See `e1`.
    pub e2: DVec3,
}

impl EdgeBatch {
    /// Empties the batch.
    pub(crate) fn clear(&mut self, frame: PlaneFrom) {
        self.a.clear();
        self.b.clear();
        self.w.clear();
        self.frame = Some(frame);
    }

    /// Adds the closed polygon with corners `corners` in the batch's plane, weighted by `w`.
    pub(crate) fn push_polygon(&mut self, corners: &[DVec2], w: f64) {
        let Some((&first, rest)) = corners.split_first() else {
            return;
        };
        // Edge i runs from corner i to corner i + 1.
        self.a.extend_from_slice(corners);
        self.b.extend_from_slice(rest);
        self.b.push(first);
        self.w.extend(std::iter::repeat_n(w, corners.len()));
    }

    /// The weighted sum of the polygons' form factors for receiver normal `n`:
    /// `(1 / 2pi) sum w_i gamma_i (u_i . (-n))` over every edge, as
    /// [`super::lambert::polygon_form_factor`] sums one polygon's.
    pub(crate) fn form_factor(&mut self, n: DVec3) -> f64 {
        let Some(PlaneFrom { o, e1, e2 }) = self.frame else {
            return 0.0;
        };
        // Padded to whole lanes with zero edges (a term of 0, added exactly), so that no
        // edge is left to a scalar tail.
        let m = self.a.len().next_multiple_of(LANES);
        self.a.resize(m, DVec2::ZERO);
        self.b.resize(m, DVec2::ZERO);
        self.w.resize(m, 0.0);
        self.terms.clear();
        self.terms.resize(m, 0.0);
        let (a, b, w, out) = (
            &self.a[..m],
            &self.b[..m],
            &self.w[..m],
            &mut self.terms[..m],
        );
        // Compiled once per instruction set and chosen at run time (pulp): four lanes where
        // the processor has AVX2. Every operation is an IEEE one (no fused multiply-add:
        // Rust never contracts), so each term is the same number whichever runs.
        pulp::Arch::new().dispatch(Terms {
            a,
            b,
            w,
            out,
            frame: PlaneFrom { o, e1, e2 },
            n,
        });
        let sum: f64 = self.terms.iter().sum();
        -sum / (2.0 * std::f64::consts::PI)
    }
}

/// Edges a batch is padded to a multiple of (four lanes of AVX2).
const LANES: usize = 4;

/// The Lambert terms of a batch's edges, as one loop the compiler vectorizes for the
/// instruction set `pulp` picks.
struct Terms<'a> {
    a: &'a [DVec2],
    b: &'a [DVec2],
    w: &'a [f64],
    out: &'a mut [f64],
    frame: PlaneFrom,
    n: DVec3,
}

impl pulp::WithSimd for Terms<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        let Terms {
            a,
            b,
            w,
            out,
            frame: PlaneFrom { o, e1, e2 },
            n,
        } = self;
        let m = out.len();
        let (a, b, w) = (&a[..m], &b[..m], &w[..m]);
        for i in 0..out.len() {
            let (p, q) = (a[i], b[i]);
            let (ax, ay, az) = (
                o.x + p.x * e1.x + p.y * e2.x,
                o.y + p.x * e1.y + p.y * e2.y,
                o.z + p.x * e1.z + p.y * e2.z,
            );
            let (bx, by, bz) = (
                o.x + q.x * e1.x + q.y * e2.x,
                o.y + q.x * e1.y + q.y * e2.y,
                o.z + q.x * e1.z + q.y * e2.z,
            );
            let cx = ay * bz - az * by;
            let cy = az * bx - ax * bz;
            let cz = ax * by - ay * bx;
            let len = (cx * cx + cy * cy + cz * cz).sqrt();
            let dot = ax * bx + ay * by + az * bz;
            let nc = n.x * cx + n.y * cy + n.z * cz;
            // A zero edge (a corner repeated) has c = 0: its term is 0 / tiny = 0.
            out[i] = w[i] * (angle_lane(len, dot) * nc / len.max(f64::MIN_POSITIVE));
        }
    }
}

/// 1 where `c` holds, else 0: a choice made by arithmetic, which SSE2 vectorizes (a select
/// it does not).
#[inline(always)]
fn pick(c: bool) -> f64 {
    if c { 1.0 } else { 0.0 }
}

/// `atan2(y, x)` for `y >= 0`: the angle in `[0, pi]` between `(x, y)` and the x axis, with
/// no branch. Cephes' `atan` (S. L. Moshier): the ratio `t = min / max` of `y` and `|x|`, in
/// `[0, 1]`, is reduced to `[-0.21, 0.66]` by `atan t = pi/4 + atan((t - 1)/(t + 1))` above
/// 0.66 (chosen before one division, `(min - max) / (min + max)`), where
/// `t + t^3 P(t^2) / Q(t^2)` (degrees 4 and 5) has a relative error below 2e-16 (Cephes'
/// bound); `pi/2 - r` and `pi - r` add one rounding each. Each choice is a blend by 0 or 1
/// (exact: one side is multiplied by 0 and added). `(0, 0)` gives 0. The unit test holds it
/// within 4e-16 of `atan2` over a sweep of every octant and magnitude.
#[inline(always)]
pub(crate) fn angle_lane(y: f64, x: f64) -> f64 {
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
    const MOREBITS: f64 = 6.123_233_995_736_766e-17; // pi/2 - FRAC_PI_2
    let ax = x.abs();
    let (num, den) = (y.min(ax), y.max(ax));
    let swap = pick(y > ax);
    let reduce = pick(num > 0.66 * den);
    let u = (num - reduce * den) / (den + reduce * num).max(f64::MIN_POSITIVE);
    let z = u * u;
    let p = (((-8.750_608_600_031_904e-1 * z - 1.615_753_718_733_365e1) * z
        - 7.500_855_792_314_705e1)
        * z
        - 1.228_866_684_490_136_2e2)
        * z
        - 6.485_021_904_942_025e1;
    let q = ((((z + 2.485_846_490_142_306_4e1) * z + 1.650_270_098_316_988_4e2) * z
        + 4.328_810_604_912_903e2)
        * z
        + 4.853_903_996_359_137e2)
        * z
        + 1.945_506_571_482_614e2;
    let r = reduce * FRAC_PI_4 + (u + u * z * p / q + reduce * (0.5 * MOREBITS));
    let r = swap * ((FRAC_PI_2 - r) + MOREBITS) + (1.0 - swap) * r;
    let behind = pick(x < 0.0);
    behind * ((PI - r) + 2.0 * MOREBITS) + (1.0 - behind) * r
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::lambert::polygon_form_factor;

    /// The branchless angle against the C library's over a sweep of directions (every
    /// octant, the reduction's boundary, tiny and huge magnitudes, the axes).
    #[test]
    fn the_lane_angle_is_atan2_to_rounding() {
        let mut worst: f64 = 0.0;
        let mut check = |y: f64, x: f64| {
            let (a, b) = (angle_lane(y, x), y.atan2(x));
            let err = (a - b).abs() / b.abs().max(f64::MIN_POSITIVE);
            assert!(err <= 4e-16, "angle_lane({y}, {x}) = {a}, atan2 {b}");
            worst = worst.max(err);
        };
        for i in 0..200_000 {
            let phi = std::f64::consts::PI * i as f64 / 199_999.0;
            for r in [1e-200, 1e-8, 1.0, 3.7e5, 1e200] {
                check((r * phi.sin()).abs(), r * phi.cos());
            }
        }
        for t in [
            0.66,
            0.660_000_000_000_001,
            0.659_999_999_999_999,
            1.0,
            1e-300,
        ] {
            for (y, x) in [(t, 1.0), (1.0, t), (t, -1.0), (1.0, -t)] {
                check(y, x);
            }
        }
        for (y, x) in [(0.0, 1.0), (0.0, -1.0), (1.0, 0.0), (1.0, -0.0)] {
            assert_eq!(angle_lane(y, x), y.atan2(x), "({y}, {x})");
        }
        assert_eq!(angle_lane(0.0, 0.0), 0.0);
        assert!(worst > 0.0, "the sweep compared something");
    }

    /// A batch of a base less two holes equals the general form factors summed one by one,
    /// within 1e-15 of the hemisphere's (1), on random polygons, points and normals; a zero
    /// edge (a repeated corner) adds nothing.
    #[test]
    fn the_batch_is_the_polygons_form_factors_summed() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(12);
        let mut batch = EdgeBatch::default();
        // Convex polygons in the plane y = h, clockwise seen from above (facing down).
        let polygon = |rng: &mut rand_pcg::Pcg64| {
            let c = DVec2::new(rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0));
            let mut ang: Vec<f64> = (0..rng.random_range(3..8))
                .map(|_| rng.random_range(0.0..std::f64::consts::TAU))
                .collect();
            ang.sort_by(f64::total_cmp);
            let r = rng.random_range(0.01..2.0);
            ang.iter()
                .rev()
                .map(|a| c + r * DVec2::new(a.cos(), a.sin()))
                .collect::<Vec<DVec2>>()
        };
        for _ in 0..2_000 {
            let frame = PlaneFrom {
                o: DVec3::new(0.0, rng.random_range(0.01..5.0), 0.0),
                e1: DVec3::X,
                e2: DVec3::Z,
            };
            let lift = |q: &DVec2| frame.o + q.x * frame.e1 + q.y * frame.e2;
            batch.clear(frame);
            let mut polys: Vec<Vec<DVec2>> = (0..3).map(|_| polygon(&mut rng)).collect();
            let first = polys[2][0];
            polys[2].push(first); // a zero edge
            let n = DVec3::new(
                rng.random_range(-0.3..0.3),
                1.0,
                rng.random_range(-0.3..0.3),
            )
            .normalize();
            let mut want = 0.0;
            for (k, p) in polys.iter().enumerate() {
                let w = if k == 0 { 1.0 } else { -1.0 };
                want += w * polygon_form_factor(DVec3::ZERO, n, p.iter().map(lift));
                batch.push_polygon(p, w);
            }
            let got = batch.form_factor(n);
            assert!((got - want).abs() <= 1e-15, "{got} vs {want}");
        }
    }
}
