//! The second merge pass: a connected coplanar region left in several faces becomes one face
//! when its boundary is a single loop that is convex once collinear vertices are dropped, and
//! every face loses its collinear vertices (so that edges of neighbouring faces match again,
//! which closed solids need).

use std::collections::{HashMap, HashSet};

use glam::DVec3;

use super::polygon;
use crate::geom::convexity::reflex_vertex;
use crate::geom::tolerances::Tolerances;

/// `faces` (convex loops of indices into `positions`) with every recoverable region made one
/// face; the order of untouched faces is kept, a region's face takes its first face's place.
pub(super) fn recover_convex_regions(
    positions: &[DVec3],
    faces: Vec<Vec<u32>>,
    tol: &Tolerances,
) -> Vec<Vec<u32>> {
    let regions = coplanar_regions(positions, &faces, tol);
    let shared = shared_vertices(positions.len(), &faces, &regions);
    let mut replaced: Vec<Option<Vec<u32>>> = vec![None; faces.len()];
    let mut dropped = vec![false; faces.len()];
    for region in &regions {
        if let [f] = region[..] {
            if faces[f].len() > 3 {
                replaced[f] = Some(simplified(positions, &faces[f], &shared, tol));
            }
        } else if let Some(face) = region_face(positions, &faces, region, &shared, tol) {
            let first = *region.iter().min().expect("non-empty");
            for &f in region {
                dropped[f] = f != first;
            }
            replaced[first] = Some(face);
        }
    }
    faces
        .into_iter()
        .enumerate()
        .filter(|&(f, _)| !dropped[f])
        .map(|(f, l)| replaced[f].take().unwrap_or(l))
        .collect()
}

/// A convex face without its collinear vertices (greedy growth keeps them: a face triangulated
/// with vertices on its sides, or a grid).
fn simplified(positions: &[DVec3], face: &[u32], shared: &[bool], tol: &Tolerances) -> Vec<u32> {
    let pts: Vec<DVec3> = face.iter().map(|&i| positions[i as usize]).collect();
    let out = drop_collinear(positions, face, shared, plane_tolerance(tol, &pts));
    if out.len() >= 3 && out.len() < face.len() {
        // Keep the loop's first kept vertex first, as the greedy pass had it.
        let lead = face
            .iter()
            .find(|v| out.contains(v))
            .expect("kept vertices");
        let first = out.iter().position(|v| v == lead).expect("kept");
        out[first..].iter().chain(&out[..first]).copied().collect()
    } else {
        face.to_vec()
    }
}

fn unit_normal(positions: &[DVec3], face: &[u32]) -> (DVec3, f64) {
    let pts: Vec<DVec3> = face.iter().map(|&i| positions[i as usize]).collect();
    let n = polygon::newell_normal(&pts);
    let len = n.length();
    (if len > 0.0 { n / len } else { DVec3::ZERO }, 0.5 * len)
}

fn plane_tolerance(tol: &Tolerances, pts: &[DVec3]) -> f64 {
    Extent::of(pts).plane_tolerance(tol)
}

/// Bounds and largest coordinate of a growing point set: its plane tolerance without going
/// over every point again as a region grows.
#[derive(Clone, Copy)]
struct Extent {
    lo: DVec3,
    hi: DVec3,
    max_abs: f64,
}

impl Extent {
    fn of(pts: &[DVec3]) -> Extent {
        let e = Extent {
            lo: DVec3::INFINITY,
            hi: DVec3::NEG_INFINITY,
            max_abs: 0.0,
        };
        e.with(pts.iter().copied())
    }

    fn with(mut self, pts: impl Iterator<Item = DVec3>) -> Extent {
        for p in pts {
            self.lo = self.lo.min(p);
            self.hi = self.hi.max(p);
            self.max_abs = self.max_abs.max(p.abs().max_element());
        }
        self
    }

    /// As the greedy pass's: `coplanar_merge_rel` of the diameter plus the `f32` noise.
    fn plane_tolerance(&self, tol: &Tolerances) -> f64 {
        tol.coplanar_merge_rel * (self.hi - self.lo).length() + tol.f32_noise_rel * self.max_abs
    }
}

/// Faces grouped by flood fill across shared edges, largest seed first: a face joins when it
/// faces the same way and its vertices lie within the plane tolerance of the seed's plane.
fn coplanar_regions(positions: &[DVec3], faces: &[Vec<u32>], tol: &Tolerances) -> Vec<Vec<usize>> {
    let mut edge_face: HashMap<(u32, u32), usize> = HashMap::new();
    for (f, l) in faces.iter().enumerate() {
        for k in 0..l.len() {
            edge_face.insert((l[k], l[(k + 1) % l.len()]), f);
        }
    }
    let planes: Vec<(DVec3, f64)> = faces.iter().map(|l| unit_normal(positions, l)).collect();
    let mut order: Vec<usize> = (0..faces.len()).collect();
    order.sort_by(|&a, &b| planes[b].1.total_cmp(&planes[a].1).then(a.cmp(&b)));
    let mut region_of = vec![usize::MAX; faces.len()];
    let mut regions = Vec::new();
    for seed in order {
        if region_of[seed] != usize::MAX {
            continue;
        }
        let (normal, origin) = (planes[seed].0, positions[faces[seed][0] as usize]);
        let id = regions.len();
        region_of[seed] = id;
        let mut members = vec![seed];
        let point = |i: &u32| positions[*i as usize];
        let mut extent = Extent::of(&faces[seed].iter().map(point).collect::<Vec<_>>());
        let mut next = 0;
        while next < members.len() {
            let f = members[next];
            next += 1;
            let l = &faces[f];
            for k in 0..l.len() {
                let Some(&g) = edge_face.get(&(l[(k + 1) % l.len()], l[k])) else {
                    continue;
                };
                if region_of[g] != usize::MAX || planes[g].0.dot(normal) <= 0.0 {
                    continue;
                }
                let grown = extent.with(faces[g].iter().map(point));
                let t = grown.plane_tolerance(tol);
                if faces[g]
                    .iter()
                    .all(|i| normal.dot(point(i) - origin).abs() <= t)
                {
                    region_of[g] = id;
                    members.push(g);
                    extent = grown;
                }
            }
        }
        regions.push(members);
    }
    regions
}

/// The region's boundary as one convex loop without collinear vertices, or `None`.
fn region_face(
    positions: &[DVec3],
    faces: &[Vec<u32>],
    region: &[usize],
    shared: &[bool],
    tol: &Tolerances,
) -> Option<Vec<u32>> {
    let mut edges: HashSet<(u32, u32)> = HashSet::new();
    for &f in region {
        let l = &faces[f];
        for k in 0..l.len() {
            edges.insert((l[k], l[(k + 1) % l.len()]));
        }
    }
    let mut next: HashMap<u32, u32> = HashMap::new();
    for &(a, b) in &edges {
        if !edges.contains(&(b, a)) && next.insert(a, b).is_some() {
            return None; // the boundary touches itself
        }
    }
    let start = *next.keys().min()?;
    let mut boundary = vec![start];
    let mut v = next[&start];
    while v != start {
        if boundary.len() > next.len() {
            return None;
        }
        boundary.push(v);
        v = *next.get(&v)?;
    }
    if boundary.len() != next.len() {
        return None; // holes or several loops
    }
    let all: Vec<DVec3> = region
        .iter()
        .flat_map(|&f| faces[f].iter().map(|&i| positions[i as usize]))
        .collect();
    let t = plane_tolerance(tol, &all);
    let seed = region[0];
    let (normal, _) = unit_normal(positions, &faces[seed]);
    let origin = positions[faces[seed][0] as usize];
    if !all.iter().all(|p| normal.dot(*p - origin).abs() <= t) {
        return None;
    }
    let face = drop_collinear(positions, &boundary, shared, t);
    let pts: Vec<DVec3> = face.iter().map(|&i| positions[i as usize]).collect();
    (face.len() >= 3 && reflex_vertex(&pts, normal, t).is_none()).then_some(face)
}

/// Vertices that faces of more than one region use: a T-junction where another face's edge
/// ends is a vertex of the mesh (closed solids are matched edge by edge), never dropped.
fn shared_vertices(n: usize, faces: &[Vec<u32>], regions: &[Vec<usize>]) -> Vec<bool> {
    let mut first = vec![usize::MAX; n];
    let mut shared = vec![false; n];
    for (r, region) in regions.iter().enumerate() {
        for &f in region {
            for &v in &faces[f] {
                let v = v as usize;
                if first[v] == usize::MAX {
                    first[v] = r;
                } else if first[v] != r {
                    shared[v] = true;
                }
            }
        }
    }
    shared
}

/// The loop with every vertex that lies within `t` of the segment joining the kept vertices
/// around it dropped, unless it is `shared`. Starts at the vertex farthest from the centroid (a
/// true corner) and extends each kept edge as far as every skipped vertex stays within `t`.
fn drop_collinear(positions: &[DVec3], lp: &[u32], shared: &[bool], t: f64) -> Vec<u32> {
    let n = lp.len();
    let p = |k: usize| positions[lp[k % n] as usize];
    let centroid = lp.iter().map(|&i| positions[i as usize]).sum::<DVec3>() / n as f64;
    let start = (0..n)
        .max_by(|&a, &b| {
            (p(a) - centroid)
                .length_squared()
                .total_cmp(&(p(b) - centroid).length_squared())
        })
        .expect("non-empty");
    let within = |i: usize, j: usize| {
        let (a, b) = (p(i), p(j));
        let d = b - a;
        let len2 = d.length_squared();
        len2 > 0.0
            && (i + 1..j).all(|k| {
                if shared[lp[k % n] as usize] {
                    return false;
                }
                let q = p(k) - a;
                let s = q.dot(d) / len2;
                s > 0.0 && s < 1.0 && (q - d * s).length() <= t
            })
    };
    let mut out = Vec::new();
    let mut i = start;
    while i < start + n {
        out.push(lp[i % n]);
        let mut j = i + 1;
        while j < start + n && within(i, j + 1) {
            j += 1;
        }
        i = j;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::merge_coplanar_triangles;
    use super::*;

    /// A unit square with vertices on its sides and inside, triangulated as a fan around an
    /// interior point and then split so that greedy growth stalls: comes back as one quad.
    #[test]
    fn a_convex_face_triangulated_with_boundary_and_interior_vertices_is_one_face() {
        let mut p = vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(0.5, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(1.0, 0.3, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(0.2, 1.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(0.0, 0.6, 0.0),
        ];
        let n = p.len() as u32;
        p.push(DVec3::new(0.45, 0.55, 0.0));
        p.push(DVec3::new(0.3, 0.25, 0.0));
        let (c, d) = (n, n + 1);
        let mut t: Vec<[u32; 3]> = (0..n).map(|k| [k, (k + 1) % n, c]).collect();
        // Split the first fan triangle by the second interior point.
        t[0] = [0, 1, d];
        t.push([1, c, d]);
        t.push([0, d, c]);
        let m = merge_coplanar_triangles(&p, &t, &Tolerances::default());
        assert_eq!(m.faces.len(), 1, "{:?}", m.faces);
        let mut corners = m.faces[0].clone();
        corners.sort();
        assert_eq!(corners, vec![0, 2, 4, 6]);
    }

    #[test]
    fn an_l_shaped_region_and_a_region_with_a_hole_are_left_as_they_are() {
        // A 3 x 3 grid of unit squares without the centre: one region, two boundary loops.
        let k = 4;
        let p: Vec<DVec3> = (0..k * k)
            .map(|i| DVec3::new((i % k) as f64, (i / k) as f64, 0.0))
            .collect();
        let mut faces = Vec::new();
        for r in 0..3u32 {
            for c in 0..3u32 {
                if (r, c) != (1, 1) {
                    let i = r * 4 + c;
                    faces.push(vec![i, i + 1, i + 5, i + 4]);
                }
            }
        }
        let out = recover_convex_regions(&p, faces.clone(), &Tolerances::default());
        assert_eq!(out, faces);
        // An L of three squares: one loop, not convex.
        let l = vec![faces[0].clone(), faces[1].clone(), faces[3].clone()];
        assert_eq!(
            recover_convex_regions(&p, l.clone(), &Tolerances::default()),
            l
        );
    }

    #[test]
    fn collinear_runs_are_dropped_but_a_real_corner_is_kept() {
        let p = vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(0.25, 0.0, 0.0),
            DVec3::new(0.5, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(0.5, 1.001, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        ];
        let lp: Vec<u32> = (0..7).collect();
        let mut out = drop_collinear(&p, &lp, &[false; 7], 1e-6);
        out.sort();
        assert_eq!(out, vec![0, 3, 4, 5, 6]);
        // A vertex another face uses (a T-junction) stays.
        let mut shared = [false; 7];
        shared[2] = true;
        let mut out = drop_collinear(&p, &lp, &shared, 1e-6);
        out.sort();
        assert_eq!(out, vec![0, 2, 3, 4, 5, 6]);
    }
}
