//! Lit triangle meshes: a receiver's discontinuity-mesh triangles with the exact irradiance at
//! their corners, as the vertex buffers ([`crate::shadow::components::VertexBuffers`]) and the
//! glTF exports ([`crate::scene_io::write_irradiance_glb`]) hold them. No ECS, no GPU.

use shadow_dm::{FaceId, Scene};

/// One receiving face's triangle mesh with per-vertex irradiance.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ExportMesh {
    /// Name (object and face).
    pub name: String,
    /// Vertex positions (world space).
    pub positions: Vec<[f32; 3]>,
    /// Vertex normals.
    pub normals: Vec<[f32; 3]>,
    /// Per-vertex irradiance, written as the float attribute `_IRRADIANCE`.
    pub irradiance: Vec<f32>,
    /// Triangles.
    pub indices: Vec<u32>,
    /// Diffuse colour.
    pub albedo: [f64; 3],
    /// The face's own polygon (its corners in order; empty if not a scene face), written to
    /// the primitive's extras so that a round trip loads the face exactly, not re-merged.
    pub polygon: Vec<[f32; 3]>,
}

/// An object as an export holds it: a node named after it, a primitive per face (face `k` of the
/// object is primitive `k`), so that a round trip loads the same objects with the same faces.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ExportObject {
    /// Object name (the node's and the mesh's).
    pub name: String,
    /// Written as `extras: {"static": true}`.
    pub is_static: bool,
    /// Its faces in order, lit (a receiver) or at irradiance 0 (see [`unlit_mesh`]).
    pub faces: Vec<ExportMesh>,
}

/// Every object of the scene that is not removed, each face taken from `lit` where it has a
/// mesh there and unlit otherwise.
pub fn export_objects(
    scene: &Scene,
    mut lit: impl FnMut(FaceId) -> Option<ExportMesh>,
) -> Vec<ExportObject> {
    scene
        .objects()
        .iter()
        .filter(|o| !o.removed)
        .map(|o| ExportObject {
            name: o.name.clone(),
            is_static: o.is_static,
            faces: o
                .face_ids()
                .map(|f| lit(f).unwrap_or_else(|| unlit_mesh(scene, f)))
                .collect(),
        })
        .collect()
}

/// A receiver's triangles with a vertex per distinct corner value (corners on either side of a
/// contact edge carry different values).
pub fn receiver_mesh(scene: &Scene, r: &shadow_dm::ReceiverResult) -> ExportMesh {
    let f = r.face();
    let face = scene.face(f);
    let obj = scene.object(face.object);
    let n = face.plane.normal.as_vec3().to_array();
    let mut index: std::collections::HashMap<(u32, u64), u32> = std::collections::HashMap::new();
    let mut m = ExportMesh {
        name: format!("{}/face{}", obj.name, f.0 - obj.first_face),
        albedo: face.albedo,
        polygon: face_polygon(scene, f),
        ..Default::default()
    };
    for (t, tri) in r.triangles().iter().enumerate() {
        for (k, &v) in tri.iter().enumerate() {
            let e = r.corner_values()[t][k];
            let id = *index.entry((v, e.to_bits())).or_insert_with(|| {
                let p = r.frame().to_3d(r.positions()[v as usize]);
                m.positions.push(p.as_vec3().to_array());
                m.normals.push(n);
                m.irradiance.push(e as f32);
                m.positions.len() as u32 - 1
            });
            m.indices.push(id);
        }
    }
    m
}

/// A face that receives no light, as a buffer: its polygon as a fan, irradiance 0.
pub fn unlit_mesh(scene: &Scene, f: FaceId) -> ExportMesh {
    let face = scene.face(f);
    let obj = scene.object(face.object);
    let n = face.plane.normal.as_vec3().to_array();
    let k = face.vertices.len() as u32;
    ExportMesh {
        name: format!("{}/face{}", obj.name, f.0 - obj.first_face),
        positions: face
            .vertices
            .iter()
            .map(|v| v.as_vec3().to_array())
            .collect(),
        normals: vec![n; k as usize],
        irradiance: vec![0.0; k as usize],
        indices: (1..k.saturating_sub(1))
            .flat_map(|i| [0, i, i + 1])
            .collect(),
        albedo: face.albedo,
        polygon: face_polygon(scene, f),
    }
}

/// A face's corners in `f32`, as [`ExportMesh::polygon`] holds them.
pub fn face_polygon(scene: &Scene, f: FaceId) -> Vec<[f32; 3]> {
    scene
        .face(f)
        .vertices
        .iter()
        .map(|v| v.as_vec3().to_array())
        .collect()
}
