//! An arrangement's regions (triangles joined without crossing a constraint) and the value of
//! each: its occluder list, decided at one point of it.

use glam::DVec2;

use super::ccw;
use crate::cells::dm_tree::{CellValue, Occ};
use crate::cells::grid::{FlatIndex, PointGrid};
use crate::cells::parts::Piece;
use crate::geom::line2::Line2;
use crate::geom::poly2d;
use crate::geom::tolerances::PARTIAL_OVERLAP_REL;

/// The region of each triangle: triangles that share an edge that is not a constraint are in
/// one region (union-find; regions numbered in order of their first triangle).
pub(super) fn regions(
    tris: &[[u32; 3]],
    constraint: &rustc_hash::FxHashSet<(u32, u32)>,
) -> Vec<u32> {
    let mut parent: Vec<u32> = (0..tris.len() as u32).collect();
    fn find(parent: &mut [u32], mut x: u32) -> u32 {
        while parent[x as usize] != x {
            parent[x as usize] = parent[parent[x as usize] as usize];
            x = parent[x as usize];
        }
        x
    }
    let mut by_edge: rustc_hash::FxHashMap<(u32, u32), u32> = Default::default();
    for (t, tri) in tris.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            let key = (a.min(b), a.max(b));
            if constraint.contains(&key) {
                continue;
            }
            match by_edge.get(&key) {
                Some(&u) => {
                    let (ru, rt) = (find(&mut parent, u), find(&mut parent, t as u32));
                    if ru != rt {
                        parent[ru.max(rt) as usize] = ru.min(rt);
                    }
                }
                None => {
                    by_edge.insert(key, t as u32);
                }
            }
        }
    }
    let mut number = vec![u32::MAX; tris.len()];
    let mut next = 0;
    (0..tris.len() as u32)
        .map(|t| {
            let r = find(&mut parent, t) as usize;
            if number[r] == u32::MAX {
                number[r] = next;
                next += 1;
            }
            number[r]
        })
        .collect()
}

/// Each triangle's value: its region's, decided at the centroid of the region's largest
/// triangle; a face some of whose penumbra edges were left out as smooth or hidden (so that its
/// penumbra need not follow the regions; `partial`) is listed in every region its penumbra
/// overlaps, so that lists stay supersets. (Listing such a face only in the triangles it overlaps was tried: the
/// teapot's lists stayed as long, 291 faces a vertex, and adding to them per triangle took its
/// arranging from 92 to 228 s.)
pub(super) fn cell_values(
    flat: &FlatIndex,
    region_of: &[u32],
    (pieces, partial): (&[&Piece], &[bool]),
    light: Option<Line2>,
    eps: f64,
) -> Vec<CellValue> {
    let count = region_of.iter().max().map_or(0, |&m| m as usize + 1);
    let mut best = vec![(f64::NEG_INFINITY, DVec2::ZERO); count];
    for (t, &r) in flat.tris.iter().zip(region_of) {
        let [a, b, c] = *t;
        let area = (b - a).perp_dot(c - a);
        if area > best[r as usize].0 {
            best[r as usize] = (area, (a + b + c) / 3.0);
        }
    }
    let shapes: Vec<_> = pieces
        .iter()
        .map(|p| {
            let pen = ccw(p.shadow.penumbra_poly.clone());
            let umbra = ccw(p.shadow.umbra_poly.clone());
            let bounds = poly2d::bounds(&pen);
            (pen, umbra, bounds)
        })
        .collect();
    // Per region, the partial pieces whose penumbra overlaps it (in piece order).
    let mut overlaps: Vec<Vec<u32>> = vec![Vec::new(); count];
    let mut clipped = Vec::new();
    for (k, (piece, (pen, _, _))) in pieces.iter().zip(&shapes).enumerate() {
        if piece.solid || !(partial[k] || piece.shadow.penumbra.iter().any(|e| e.smooth)) {
            continue;
        }
        for t in flat.overlapping(pen) {
            let r = region_of[t as usize] as usize;
            if overlaps[r].last() == Some(&(k as u32)) {
                continue;
            }
            let [a, b, c] = flat.tris[t as usize];
            let area = 0.5 * (b - a).perp_dot(c - a);
            if flat.clip(t, pen, 0.0, &mut clipped) > PARTIAL_OVERLAP_REL * area {
                overlaps[r].push(k as u32);
            }
        }
    }
    // The pieces that may hold each region's point: those whose box holds it (found per piece
    // through a grid of the points, so the work follows the pieces' sizes), and the partial
    // pieces overlapping it; in piece order.
    let reps: Vec<DVec2> = best.iter().map(|&(_, p)| p).collect();
    let grid = PointGrid::new(&reps);
    let mut near: Vec<Vec<u32>> = overlaps.clone();
    let mut found = Vec::new();
    for (k, (_, _, (lo, hi))) in shapes.iter().enumerate() {
        let e = DVec2::splat(eps);
        grid.in_box(&reps, *lo - e, *hi + e, &mut found);
        for &r in &found {
            near[r as usize].push(k as u32);
        }
    }
    let values: Vec<CellValue> = reps
        .iter()
        .zip(near.iter_mut())
        .zip(&overlaps)
        .map(|((&p, cand), over)| {
            let mut v = CellValue::default();
            if light.is_some_and(|l| l.distance(p) < 0.0) {
                v.behind_light = true;
                return v;
            }
            cand.sort_unstable();
            cand.dedup();
            for &k in cand.iter() {
                let (piece, (pen, umbra, _)) = (pieces[k as usize], &shapes[k as usize]);
                let listed = over.binary_search(&k).is_ok();
                if v.occluders
                    .iter()
                    .any(|o| o.umbra && o.object == piece.object)
                {
                    continue;
                }
                let occ = |umbra| Occ {
                    face: piece.shadow.occluder,
                    object: piece.object,
                    umbra,
                };
                if piece.solid {
                    if inside(pen, p, 0.0) {
                        v.add(occ(true));
                    }
                } else if listed || inside(pen, p, eps) {
                    let s = piece.shadow;
                    let in_umbra =
                        !umbra.is_empty() && (s.umbra.is_empty() || inside(umbra, p, 0.0));
                    v.add(occ(in_umbra));
                }
            }
            v
        })
        .collect();
    region_of
        .iter()
        .map(|&r| values[r as usize].clone())
        .collect()
}

/// Whether `p` lies in convex counter-clockwise `poly` widened by `margin`.
pub(super) fn inside(poly: &[DVec2], p: DVec2, margin: f64) -> bool {
    let n = poly.len();
    n >= 3
        && (0..n).all(|i| {
            Line2::through(poly[i], poly[(i + 1) % n]).is_none_or(|l| l.distance(p) >= -margin)
        })
}
