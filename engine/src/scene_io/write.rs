//! Writing scenes (generated ones, with shared meshes and TRS nodes) and irradiance exports.

use std::io::Write as _;
use std::path::Path;

use glam::{DQuat, DVec3};
use gltf_json as json;
use shadow_dm::{LightDesc, SceneDesc};

use super::builder::GltfBuilder;
use crate::lit_mesh::ExportObject;

/// A mesh of a generated scene: convex faces in the mesh's local space.
#[derive(Clone, Debug)]
pub struct GenMesh {
    /// Mesh name.
    pub name: String,
    /// Convex faces, counter-clockwise seen from the front.
    pub faces: Vec<Vec<DVec3>>,
    /// Diffuse colour.
    pub albedo: [f64; 3],
}

/// A node placing a mesh.
#[derive(Clone, Debug)]
pub struct GenNode {
    /// Object name.
    pub name: String,
    /// Index into [`GenScene::meshes`].
    pub mesh: usize,
    /// Translation.
    pub translation: DVec3,
    /// Rotation.
    pub rotation: DQuat,
    /// Scale.
    pub scale: DVec3,
    /// Written as `extras: {"static": true}`.
    pub is_static: bool,
}

impl GenNode {
    /// A movable node placing `mesh` as it is (no translation, rotation or scale).
    pub fn new(name: impl Into<String>, mesh: usize) -> GenNode {
        GenNode {
            name: name.into(),
            mesh,
            translation: DVec3::ZERO,
            rotation: DQuat::IDENTITY,
            scale: DVec3::ONE,
            is_static: false,
        }
    }
}

/// A generated scene: meshes, nodes placing them, and the lights.
#[derive(Clone, Debug)]
pub struct GenScene {
    /// Meshes (shared by nodes).
    pub meshes: Vec<GenMesh>,
    /// Objects.
    pub nodes: Vec<GenNode>,
    /// The area lights (world space).
    pub lights: Vec<LightDesc>,
}

fn f32x3(v: DVec3) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

/// Fan triangulation of convex faces into positions and indices.
fn triangulate(faces: &[Vec<DVec3>]) -> (Vec<[f32; 3]>, Vec<u32>) {
    let mut pos = Vec::new();
    let mut idx = Vec::new();
    let mut weld = std::collections::HashMap::new();
    for f in faces {
        let ids: Vec<u32> = f
            .iter()
            .map(|v| {
                let p = f32x3(*v);
                let key = p.map(f32::to_bits);
                *weld.entry(key).or_insert_with(|| {
                    pos.push(p);
                    pos.len() as u32 - 1
                })
            })
            .collect();
        for i in 1..ids.len() - 1 {
            idx.extend_from_slice(&[ids[0], ids[i], ids[i + 1]]);
        }
    }
    (pos, idx)
}

/// `{"static": true}` as glTF extras.
fn static_extras() -> gltf_json::extras::Extras {
    Some(serde_json::value::RawValue::from_string(r#"{"static":true}"#.into()).expect("valid JSON"))
}

/// The node name of light `i`: `light`, `light1`, `light2`, ...
fn light_name(i: usize) -> String {
    if i == 0 {
        "light".into()
    } else {
        format!("light{i}")
    }
}

/// The light as an emissive mesh and its node.
fn push_light(
    b: &mut GltfBuilder,
    light: &LightDesc,
    name: &str,
    is_static: bool,
) -> json::Index<json::Node> {
    let (pos, idx) = triangulate(std::slice::from_ref(&light.vertices));
    let p = b.vec3(&pos, true);
    let i = b.indices(&idx);
    let mat = b.material("light", [1.0; 3], Some((light.color, light.radiance)));
    let prim = GltfBuilder::primitive(vec![(json::mesh::Semantic::Positions, p)], i, mat);
    let mesh = b.mesh("light", vec![prim]);
    b.node(json::Node {
        mesh: Some(mesh),
        name: Some(name.into()),
        extras: if is_static { static_extras() } else { None },
        ..Default::default()
    })
}

/// A face's polygon into its primitive's `extras` (our loader takes it as the face).
fn set_polygon(prim: &mut json::mesh::Primitive, polygon: &[[f32; 3]]) {
    let extras = serde_json::json!({ "polygon": polygon }).to_string();
    prim.extras = Some(serde_json::value::RawValue::from_string(extras).expect("JSON"));
}

/// An object's mesh and node.
fn push_object(
    b: &mut GltfBuilder,
    name: &str,
    is_static: bool,
    prims: Vec<json::mesh::Primitive>,
) -> json::Index<json::Node> {
    let mesh = b.mesh(name, prims);
    b.node(json::Node {
        mesh: Some(mesh),
        name: Some(name.into()),
        extras: if is_static { static_extras() } else { None },
        ..Default::default()
    })
}

/// The scene as a self-contained `.gltf` document.
pub fn scene_gltf_string(scene: &GenScene) -> String {
    let mut b = GltfBuilder::new();
    let mut mesh_ids = Vec::new();
    for m in &scene.meshes {
        let (pos, idx) = triangulate(&m.faces);
        let p = b.vec3(&pos, true);
        let i = b.indices(&idx);
        let mat = b.material(&m.name, m.albedo, None);
        let prim = GltfBuilder::primitive(vec![(json::mesh::Semantic::Positions, p)], i, mat);
        mesh_ids.push(b.mesh(&m.name, vec![prim]));
    }
    let mut nodes = Vec::new();
    for n in &scene.nodes {
        let q = n.rotation;
        nodes.push(b.node(json::Node {
            mesh: Some(mesh_ids[n.mesh]),
            name: Some(n.name.clone()),
            translation: (n.translation != DVec3::ZERO).then(|| f32x3(n.translation)),
            rotation: (q != DQuat::IDENTITY).then_some(json::scene::UnitQuaternion([
                q.x as f32, q.y as f32, q.z as f32, q.w as f32,
            ])),
            scale: (n.scale != DVec3::ONE).then(|| f32x3(n.scale)),
            extras: if n.is_static { static_extras() } else { None },
            ..Default::default()
        }));
    }
    for (i, light) in scene.lights.iter().enumerate() {
        nodes.push(push_light(&mut b, light, &light_name(i), true));
    }
    b.into_gltf_json(nodes)
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename, so that
/// a failed write leaves nothing half-written.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::InvalidInput, "no file name"))?;
    let tmp = dir.join(format!(
        ".{}.tmp{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Writes the scene as a self-contained `.gltf` file.
pub fn write_scene_gltf(scene: &GenScene, path: &Path) -> std::io::Result<()> {
    write_atomically(path, scene_gltf_string(scene).as_bytes())
}

/// Writes objects with `_IRRADIANCE` per vertex (and the lights, emissive) as a `.glb`,
/// atomically: a node and a mesh per object, a primitive per face with the face's polygon in
/// its `extras` (`{"polygon": [[x, y, z], ...]}`), which our loader takes as the face, so that
/// the file loads back as the same scene.
pub fn write_irradiance_glb(
    objects: &[ExportObject],
    lights: &[LightDesc],
    path: &Path,
) -> std::io::Result<()> {
    let mut b = GltfBuilder::new();
    let mut nodes = Vec::new();
    let mut materials = std::collections::HashMap::new();
    for o in objects {
        let mut prims = Vec::new();
        for m in &o.faces {
            let p = b.vec3(&m.positions, true);
            let n = b.vec3(&m.normals, false);
            let e = b.scalars(&m.irradiance);
            let i = b.indices(&m.indices);
            let mat = *materials
                .entry(m.albedo.map(f64::to_bits))
                .or_insert_with(|| b.material(&m.name, m.albedo, None));
            let mut prim = GltfBuilder::primitive(
                vec![
                    (json::mesh::Semantic::Positions, p),
                    (json::mesh::Semantic::Normals, n),
                    (json::mesh::Semantic::Extras("IRRADIANCE".into()), e),
                ],
                i,
                mat,
            );
            if !m.polygon.is_empty() {
                set_polygon(&mut prim, &m.polygon);
            }
            prims.push(prim);
        }
        nodes.push(push_object(&mut b, &o.name, o.is_static, prims));
    }
    for (i, light) in lights.iter().enumerate() {
        nodes.push(push_light(&mut b, light, &light_name(i), false));
    }
    write_atomically(path, &b.into_glb(nodes))
}

/// Writes a scene description as a `.glb`, atomically: a node and a mesh per object (in world
/// space), a primitive per face with its polygon in `extras` (as [`write_irradiance_glb`]
/// does, so the faces load back unmerged), and the lights as emissive quads. What
/// `game add-light` writes.
pub fn write_scene_glb(desc: &SceneDesc, path: &Path) -> std::io::Result<()> {
    let mut b = GltfBuilder::new();
    let mut nodes = Vec::new();
    let mut materials = std::collections::HashMap::new();
    for o in &desc.objects {
        let mut prims = Vec::new();
        for f in &o.faces {
            let (pos, idx) = triangulate(std::slice::from_ref(&f.vertices));
            let p = b.vec3(&pos, true);
            let i = b.indices(&idx);
            let mat = *materials
                .entry(f.albedo.map(f64::to_bits))
                .or_insert_with(|| b.material("surface", f.albedo, None));
            let mut prim =
                GltfBuilder::primitive(vec![(json::mesh::Semantic::Positions, p)], i, mat);
            let polygon: Vec<[f32; 3]> = f.vertices.iter().map(|v| f32x3(*v)).collect();
            set_polygon(&mut prim, &polygon);
            prims.push(prim);
        }
        nodes.push(push_object(&mut b, &o.name, o.is_static, prims));
    }
    for (i, light) in desc.lights.iter().enumerate() {
        nodes.push(push_light(&mut b, light, &light_name(i), true));
    }
    write_atomically(path, &b.into_glb(nodes))
}
