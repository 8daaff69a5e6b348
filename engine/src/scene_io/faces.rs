//! A mesh's triangles as the convex faces of an object, made as the glTF loader makes them
//! (positions welded on exact coordinates, coplanar neighbours merged): for meshes that come
//! from elsewhere than a glTF file (a Bevy `Mesh`, say).

use std::collections::HashMap;

use glam::{DMat4, DVec3};
use shadow_dm::{MergedFaces, Tolerances, merge_coplanar_triangles};

/// A mesh's triangles welded and merged into convex faces, in the mesh's own space.
#[derive(Clone, Debug)]
pub struct MeshFaces {
    /// The welded positions.
    pub positions: Vec<DVec3>,
    /// The faces (loops of indices into `positions`) and the degenerate triangles dropped.
    pub merged: MergedFaces,
    /// Triangles in the mesh.
    pub triangles: usize,
}

impl MeshFaces {
    /// Welds `raw` (finite positions; `triangles` index it) and merges the triangles into
    /// convex faces.
    pub fn new(raw: &[[f32; 3]], triangles: &[[u32; 3]]) -> MeshFaces {
        let (positions, remap) = weld(raw);
        let welded: Vec<[u32; 3]> = triangles
            .iter()
            .map(|t| t.map(|i| remap[i as usize]))
            .collect();
        let merged = merge_coplanar_triangles(&positions, &welded, &Tolerances::default());
        MeshFaces {
            positions,
            merged,
            triangles: triangles.len(),
        }
    }

    /// The faces' corners placed by `world` (counter-clockwise seen from the front: a mirroring
    /// `world` reverses them).
    pub fn placed(&self, world: &DMat4) -> Vec<Vec<DVec3>> {
        let mirrored = world.determinant() < 0.0;
        self.merged
            .faces
            .iter()
            .map(|f| {
                let mut v: Vec<DVec3> = f
                    .iter()
                    .map(|&i| world.transform_point3(self.positions[i as usize]))
                    .collect();
                if mirrored {
                    v.reverse();
                }
                v
            })
            .collect()
    }
}

/// Welds `raw` on exact coordinates (split vertices of exporters share positions bit for bit;
/// `-0` and `0` are one): the distinct positions, and each raw vertex's index among them.
pub fn weld(raw: &[[f32; 3]]) -> (Vec<DVec3>, Vec<u32>) {
    let mut weld: HashMap<[u32; 3], u32> = HashMap::new();
    let mut positions = Vec::new();
    let remap = raw
        .iter()
        .map(|p| {
            let key = p.map(|c| if c == 0.0 { 0u32 } else { c.to_bits() });
            *weld.entry(key).or_insert_with(|| {
                positions.push(DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64));
                positions.len() as u32 - 1
            })
        })
        .collect();
    (positions, remap)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_split_quad_welds_and_merges_into_one_face() {
        // Two triangles of a unit square with their shared corners split (as exporters write
        // them), one corner at -0.
        let raw = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [-0.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let m = MeshFaces::new(&raw, &[[0, 1, 2], [3, 4, 5]]);
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.merged.faces.len(), 1);
        assert_eq!(m.merged.faces[0].len(), 4);
        let mirror = DMat4::from_scale(DVec3::new(-1.0, 1.0, 1.0));
        let placed = m.placed(&mirror);
        let n = |v: &[DVec3]| (v[1] - v[0]).cross(v[2] - v[0]).z;
        assert!(n(&m.placed(&DMat4::IDENTITY)[0]) > 0.0);
        assert!(
            n(&placed[0]) > 0.0,
            "a mirror keeps the face counter-clockwise"
        );
    }
}
