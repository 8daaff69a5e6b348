//! Merging coplanar adjacent triangles back into convex faces ("model no more than a scene
//! needs": a triangulated cube is 12 triangles but 6 faces).
//!
//! Greedy region growing: each seed triangle (largest first) grows across its boundary edges
//! by absorbing an adjacent, consistently oriented triangle whose vertices lie within
//! [`Tolerances::coplanar_merge_rel`] of the seed's plane, as long as the polygon stays convex.
//! Two triangles that are only *nearly* coplanar (a quad with a corner 3 mm off over 0.5 m)
//! stay separate.
//!
//! Greedy growth can stop short: a convex polygon triangulated with interior and boundary
//! vertices (a discontinuity mesh, as `game export` writes it) has unions of its triangles that
//! are not convex on the way to the whole. So a second pass ([`regions`]) takes each connected
//! coplanar region the greedy pass left in several faces and, where its boundary is one loop
//! that is convex once collinear vertices are dropped, makes it one face.

use std::collections::HashMap;

use glam::DVec3;

mod regions;

use super::convexity::reflex_vertex;
use super::polygon;
use super::tolerances::Tolerances;

/// The result of [`merge_coplanar_triangles`].
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct MergedFaces {
    /// Convex faces as loops of vertex indices, counter-clockwise like their triangles.
    pub faces: Vec<Vec<u32>>,
    /// Triangles dropped as degenerate (repeated vertices or no area).
    pub degenerate: usize,
}

/// Merges the `triangles` (indices into `positions`, counter-clockwise seen from the front)
/// into convex planar faces. Adjacency is by shared vertex index: weld positions first.
/// Collinear vertices on a face's boundary are dropped unless another face uses them (a
/// T-junction where a neighbour's edge ends).
pub fn merge_coplanar_triangles(
    positions: &[DVec3],
    triangles: &[[u32; 3]],
    tol: &Tolerances,
) -> MergedFaces {
    let mut degenerate = 0;
    let mut live: Vec<usize> = Vec::with_capacity(triangles.len());
    let mut normals = vec![DVec3::ZERO; triangles.len()];
    let mut areas = vec![0.0; triangles.len()];
    for (t, tri) in triangles.iter().enumerate() {
        let [a, b, c] = tri.map(|i| positions[i as usize]);
        let n = (b - a).cross(c - a);
        let d = polygon::diameter(&[a, b, c]);
        let area = 0.5 * n.length();
        if tri[0] == tri[1]
            || tri[1] == tri[2]
            || tri[0] == tri[2]
            || !(area.is_finite() && area > tol.min_area_rel * d * d)
        {
            degenerate += 1;
            continue;
        }
        normals[t] = n / (2.0 * area);
        areas[t] = area;
        live.push(t);
    }
    // Every live triangle starts as a face; faces then absorb adjacent faces (largest seed
    // first) while the union stays planar and convex.
    live.sort_by(|&a, &b| areas[b].total_cmp(&areas[a]).then(a.cmp(&b)));
    let mut loops: Vec<Vec<u32>> = Vec::with_capacity(live.len());
    let mut planes: Vec<(DVec3, DVec3)> = Vec::with_capacity(live.len());
    let mut alive: Vec<bool> = Vec::with_capacity(live.len());
    // Directed edge -> faces that have (or once had) it; stale entries are filtered on use.
    let mut edge_faces: HashMap<(u32, u32), Vec<u32>> = HashMap::new();
    for &t in &live {
        let f = loops.len() as u32;
        let tri = triangles[t];
        for k in 0..3 {
            edge_faces
                .entry((tri[k], tri[(k + 1) % 3]))
                .or_default()
                .push(f);
        }
        loops.push(tri.to_vec());
        planes.push((normals[t], positions[tri[0] as usize]));
        alive.push(true);
    }
    let mut union = Vec::new();
    let mut pts = Vec::new();
    for f in 0..loops.len() {
        if !alive[f] {
            continue;
        }
        let (normal, origin) = planes[f];
        let mut grew = true;
        while grew {
            grew = false;
            let m = loops[f].len();
            'edges: for i in 0..m {
                let a = loops[f][i];
                let b = loops[f][(i + 1) % m];
                let Some(neighbours) = edge_faces.get(&(b, a)) else {
                    continue;
                };
                for &g in neighbours {
                    let g = g as usize;
                    if g == f || !alive[g] || planes[g].0.dot(normal) <= 0.0 {
                        continue;
                    }
                    if !has_edge(&loops[g], b, a) || !try_union(&loops[f], i, &loops[g], &mut union)
                    {
                        continue;
                    }
                    pts.clear();
                    pts.extend(union.iter().map(|&v| positions[v as usize]));
                    let tolerance = tol.coplanar_merge_rel * polygon::diameter(&pts)
                        + tol.f32_noise_rel * polygon::max_abs_coordinate(&pts);
                    let planar = loops[g]
                        .iter()
                        .all(|&v| normal.dot(positions[v as usize] - origin).abs() <= tolerance);
                    if !planar || reflex_vertex(&pts, normal, tolerance).is_some() {
                        continue;
                    }
                    alive[g] = false;
                    std::mem::swap(&mut loops[f], &mut union);
                    let n = loops[f].len();
                    for k in 0..n {
                        edge_faces
                            .entry((loops[f][k], loops[f][(k + 1) % n]))
                            .or_default()
                            .push(f as u32);
                    }
                    grew = true;
                    break 'edges;
                }
            }
        }
    }
    let faces: Vec<Vec<u32>> = loops
        .into_iter()
        .zip(alive)
        .filter_map(|(l, a)| a.then_some(l))
        .collect();
    let faces = regions::recover_convex_regions(positions, faces, tol);
    MergedFaces { faces, degenerate }
}

fn has_edge(face: &[u32], a: u32, b: u32) -> bool {
    let m = face.len();
    (0..m).any(|k| face[k] == a && face[(k + 1) % m] == b)
}

/// The loop of `p` united with `q` across the shared edge `p[i] -> p[i + 1]` (which `q` has
/// reversed), extended to the whole shared chain; false if the union would not be a simple
/// loop.
fn try_union(p: &[u32], i: usize, q: &[u32], out: &mut Vec<u32>) -> bool {
    let m = p.len();
    let twin = |k: usize| has_edge(q, p[(k + 1) % m], p[k]);
    // Extend the chain of shared edges backwards and forwards from edge i.
    let mut s = i;
    let mut steps = 1;
    while steps < m && twin((s + m - 1) % m) {
        s = (s + m - 1) % m;
        steps += 1;
    }
    let mut e = (i + 1) % m; // chain runs p[s] -> ... -> p[e]
    while steps < m && twin(e) {
        e = (e + 1) % m;
        steps += 1;
    }
    if steps >= m {
        return false;
    }
    out.clear();
    // p from p[e] forward to p[s], inclusive.
    let mut k = e;
    loop {
        out.push(p[k]);
        if k == s {
            break;
        }
        k = (k + 1) % m;
    }
    // q after p[s] up to (not including) p[e].
    let Some(qs) = q.iter().position(|&v| v == p[s]) else {
        return false;
    };
    let n = q.len();
    let mut k = (qs + 1) % n;
    while q[k] != p[e] {
        if out.contains(&q[k]) {
            return false;
        }
        out.push(q[k]);
        k = (k + 1) % n;
        if k == qs {
            return false;
        }
    }
    out.len() >= 3
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube() -> (Vec<DVec3>, Vec<[u32; 3]>) {
        let p: Vec<DVec3> = (0..8)
            .map(|i| DVec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64))
            .collect();
        let quads: [[u32; 4]; 6] = [
            [0, 4, 6, 2],
            [1, 3, 7, 5],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 2, 3, 1],
            [4, 5, 7, 6],
        ];
        let tris = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        (p, tris)
    }

    #[test]
    fn a_triangulated_cube_becomes_six_quads() {
        let (p, t) = cube();
        let m = merge_coplanar_triangles(&p, &t, &Tolerances::default());
        assert_eq!(m.faces.len(), 6);
        assert!(m.faces.iter().all(|f| f.len() == 4));
        assert_eq!(m.degenerate, 0);
    }

    #[test]
    fn a_grid_floor_becomes_one_face_and_a_bent_quad_stays_two() {
        // 3 x 3 grid of quads, 18 triangles: one quad once its collinear vertices are dropped.
        let n = 4;
        let p: Vec<DVec3> = (0..n * n)
            .map(|i| DVec3::new((i % n) as f64, 0.0, -((i / n) as f64)))
            .collect();
        let mut t = Vec::new();
        for r in 0..n - 1 {
            for c in 0..n - 1 {
                let i = (r * n + c) as u32;
                let (a, b, cc, d) = (i, i + 1, i + 1 + n as u32, i + n as u32);
                t.push([a, b, cc]);
                t.push([a, cc, d]);
            }
        }
        let m = merge_coplanar_triangles(&p, &t, &Tolerances::default());
        assert_eq!(m.faces.len(), 1, "{:?}", m.faces);
        assert_eq!(m.faces[0].len(), 4, "collinear boundary vertices dropped");

        // A 0.5 m wall quad whose 4th corner is 3 mm off the plane of the other three.
        let p = vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(0.5, 0.0, 0.0),
            DVec3::new(0.5, 0.5, 0.003),
            DVec3::new(0.0, 0.5, 0.0),
        ];
        let t = vec![[0, 1, 3], [1, 2, 3]];
        let m = merge_coplanar_triangles(&p, &t, &Tolerances::default());
        assert_eq!(m.faces.len(), 2);
    }

    #[test]
    fn an_l_shape_stays_convex_pieces_and_degenerates_are_counted() {
        // An L of three unit squares in the plane z = 0: cannot be one convex face.
        let p = vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(2.0, 0.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(2.0, 1.0, 0.0),
            DVec3::new(0.0, 2.0, 0.0),
            DVec3::new(1.0, 2.0, 0.0),
        ];
        let t = vec![
            [0, 1, 4],
            [0, 4, 3],
            [1, 2, 5],
            [1, 5, 4],
            [3, 4, 7],
            [3, 7, 6],
            [0, 0, 1],
        ];
        let m = merge_coplanar_triangles(&p, &t, &Tolerances::default());
        assert_eq!(m.degenerate, 1);
        assert_eq!(m.faces.len(), 2);
        let area: f64 = m
            .faces
            .iter()
            .map(|f| {
                let v: Vec<DVec3> = f.iter().map(|&i| p[i as usize]).collect();
                0.5 * polygon::newell_normal(&v).length()
            })
            .sum();
        assert!((area - 3.0).abs() < 1e-12);
    }
}
