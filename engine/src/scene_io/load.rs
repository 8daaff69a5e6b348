//! glTF scene loading (`.gltf` with external or embedded buffers, and `.glb`).

use std::collections::HashMap;
use std::path::Path;

use glam::{DMat4, DQuat, DVec3};
use shadow_dm::{FaceDesc, LightDesc, ObjectDesc, Scene, SceneDesc, Tolerances};
use shadow_dm::{MergedFaces, merge_coplanar_triangles};

use super::LoadError;
use super::buffers::load_buffers;

/// What loading did, for the user.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LoadStats {
    /// Triangles read (all instances, light excluded).
    pub triangles: usize,
    /// Triangles dropped as degenerate.
    pub degenerate_triangles: usize,
    /// Convex faces after merging coplanar neighbours.
    pub faces: usize,
    /// Objects (mesh nodes with non-emissive geometry).
    pub objects: usize,
    /// Triangles of the emissive (light) primitives.
    pub light_triangles: usize,
    /// Primitives skipped because they are not triangles (points, lines).
    pub skipped_primitives: usize,
}

impl LoadStats {
    /// Faces saved by merging: triangles kept minus faces made.
    pub fn faces_saved(&self) -> usize {
        (self.triangles - self.degenerate_triangles).saturating_sub(self.faces)
    }
}

/// A loaded, not yet validated scene.
#[derive(Clone, Debug)]
pub struct LoadedScene {
    /// The scene description.
    pub desc: SceneDesc,
    /// Counts.
    pub stats: LoadStats,
}

/// Loads and validates a glTF scene.
pub fn load_scene(path: &Path) -> Result<(Scene, LoadStats), LoadError> {
    let loaded = load_gltf(path)?;
    let scene = Scene::try_new(&loaded.desc).map_err(|error| LoadError::Scene {
        file: path.display().to_string(),
        error,
    })?;
    Ok((scene, loaded.stats))
}

/// Loads a glTF file (not validated: see [`load_scene`]).
pub fn load_gltf(path: &Path) -> Result<LoadedScene, LoadError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|error| LoadError::Io {
        file: file.clone(),
        error,
    })?;
    load_gltf_slice(&bytes, path.parent(), &file)
}

/// Loads glTF or GLB bytes; external buffers are looked up in `base_dir`; `file` names the
/// source in error messages.
pub fn load_gltf_slice(
    bytes: &[u8],
    base_dir: Option<&Path>,
    file: &str,
) -> Result<LoadedScene, LoadError> {
    check_glb_length(bytes, file)?;
    let patched = preflight(bytes, file)?;
    let bytes = patched.as_deref().unwrap_or(bytes);
    let gltf = gltf::Gltf::from_slice(bytes).map_err(|e| LoadError::Format {
        file: file.to_string(),
        problem: e.to_string(),
    })?;
    let gltf::Gltf { document, blob } = gltf;
    let buffers = load_buffers(&document, blob, base_dir, file)?;
    Loader {
        file,
        buffers: &buffers,
        tol: Tolerances::default(),
        merged: HashMap::new(),
        stats: LoadStats::default(),
        objects: Vec::new(),
        paths: Vec::new(),
        node_names: Vec::new(),
        light_pools: Vec::new(),
    }
    .run(&document)
}

/// A GLB shorter than its header says is truncated (the parser would only say it "could not
/// completely read the object").
fn check_glb_length(bytes: &[u8], file: &str) -> Result<(), LoadError> {
    if !bytes.starts_with(b"glTF") {
        return Ok(());
    }
    let truncated = |problem: String| LoadError::Format {
        file: file.to_string(),
        problem,
    };
    let Some(len) = bytes.get(8..12) else {
        return Err(truncated(format!(
            "truncated: {} bytes, shorter than a GLB header (12)",
            bytes.len()
        )));
    };
    let want = u32::from_le_bytes(len.try_into().expect("four bytes")) as usize;
    if bytes.len() < want {
        return Err(truncated(format!(
            "truncated: the GLB header says {want} bytes, the file has {}",
            bytes.len()
        )));
    }
    Ok(())
}

/// Extensions a file may require that this loader reads.
const SUPPORTED_EXTENSIONS: &[&str] = &["KHR_materials_emissive_strength"];

/// Looks at the JSON before the glTF parser does, so that the real cause comes first, in one
/// line: a glTF 1.0 file, or a required extension this loader does not read (Draco-compressed
/// meshes, say, whose accessors the parser would otherwise report one by one as missing data).
/// A scene without `nodes` (valid: an empty scene) gets an empty list, which the parser insists
/// on; the patched bytes are returned then.
fn preflight(bytes: &[u8], file: &str) -> Result<Option<Vec<u8>>, LoadError> {
    let bad = |problem: String| LoadError::Format {
        file: file.to_string(),
        problem,
    };
    let glb = bytes.starts_with(b"glTF");
    let json_bytes = if glb {
        match gltf::binary::Glb::from_slice(bytes) {
            Ok(g) => g.json.into_owned(),
            Err(_) => return Ok(None),
        }
    } else {
        bytes.to_vec()
    };
    let Ok(mut v) = serde_json::from_slice::<serde_json::Value>(&json_bytes) else {
        return Ok(None);
    };
    let version = v["asset"]["version"].as_str().unwrap_or("");
    if !version.starts_with("2.") {
        let said = if version.is_empty() {
            "no asset.version".to_string()
        } else {
            format!("version {version}")
        };
        return Err(bad(format!(
            "a glTF 2.0 file is needed, this one has {said} (convert it to glTF 2.0 first, \
             e.g. with Blender or gltf-pipeline)"
        )));
    }
    let required: Vec<&str> = v["extensionsRequired"]
        .as_array()
        .map(|a| a.iter().filter_map(|e| e.as_str()).collect())
        .unwrap_or_default();
    let missing: Vec<&str> = required
        .into_iter()
        .filter(|e| !SUPPORTED_EXTENSIONS.contains(e))
        .collect();
    if !missing.is_empty() {
        return Err(bad(format!(
            "requires {}, which this loader does not read (export without it: for \
             KHR_draco_mesh_compression, turn mesh compression off)",
            missing.join(", ")
        )));
    }
    let mut patched = false;
    if let Some(scenes) = v["scenes"].as_array_mut() {
        for s in scenes.iter_mut().filter_map(|s| s.as_object_mut()) {
            if !s.contains_key("nodes") {
                s.insert("nodes".into(), serde_json::Value::Array(Vec::new()));
                patched = true;
            }
        }
    }
    if !patched {
        return Ok(None);
    }
    let json = serde_json::to_vec(&v).expect("a JSON value serialises");
    if !glb {
        return Ok(Some(json));
    }
    let g = gltf::binary::Glb::from_slice(bytes).expect("parsed above");
    let out = gltf::binary::Glb {
        header: g.header,
        json: std::borrow::Cow::Owned(json),
        bin: g.bin,
    };
    out.to_vec().map(Some).map_err(|e| bad(e.to_string()))
}

/// One primitive's triangles in its mesh's local space, welded, and merged into faces.
struct LocalFaces {
    faces: super::MeshFaces,
    albedo: [f64; 3],
}

struct Loader<'a> {
    file: &'a str,
    buffers: &'a [Vec<u8>],
    tol: Tolerances,
    merged: HashMap<(usize, usize), std::rc::Rc<LocalFaces>>,
    stats: LoadStats,
    objects: Vec<ObjectDesc>,
    /// Per object, its node path (ancestor names and its own, joined by '/').
    paths: Vec<String>,
    /// Every node's name (`node{index}` for an unnamed one).
    node_names: Vec<String>,
    /// The emissive triangles, pooled by radiance and colour (each pool's convex polygons
    /// are lights), in the order first met.
    light_pools: Vec<LightPool>,
}

/// Emissive triangles of one radiance and colour, welded.
#[derive(Default)]
struct LightPool {
    radiance: f64,
    color: [f64; 3],
    positions: Vec<DVec3>,
    weld: HashMap<[u64; 3], u32>,
    triangles: Vec<[u32; 3]>,
}

/// The node's local transform in `f64` (TRS composed in `f64`, so that exact inputs such as a
/// yaw rotation keep heights exact).
fn node_matrix(node: &gltf::Node) -> DMat4 {
    match node.transform() {
        gltf::scene::Transform::Matrix { matrix } => {
            DMat4::from_cols_array_2d(&matrix.map(|c| c.map(f64::from)))
        }
        gltf::scene::Transform::Decomposed {
            translation,
            rotation,
            scale,
        } => {
            let q = DQuat::from_xyzw(
                rotation[0] as f64,
                rotation[1] as f64,
                rotation[2] as f64,
                rotation[3] as f64,
            );
            let q = if q.length_squared() > 0.0 {
                q.normalize()
            } else {
                q
            };
            DMat4::from_scale_rotation_translation(
                DVec3::from_array(scale.map(f64::from)),
                q,
                DVec3::from_array(translation.map(f64::from)),
            )
        }
    }
}

impl Loader<'_> {
    fn run(mut self, doc: &gltf::Document) -> Result<LoadedScene, LoadError> {
        self.node_names = doc
            .nodes()
            .map(|n| {
                n.name()
                    .map(str::to_string)
                    .unwrap_or_else(|| format!("node{}", n.index()))
            })
            .collect();
        let roots: Vec<gltf::Node> = match doc.default_scene().or_else(|| doc.scenes().next()) {
            Some(s) => s.nodes().collect(),
            None => {
                let mut is_child = vec![false; doc.nodes().len()];
                for n in doc.nodes() {
                    for c in n.children() {
                        is_child[c.index()] = true;
                    }
                }
                doc.nodes().filter(|n| !is_child[n.index()]).collect()
            }
        };
        // Depth first, keeping the path from the root: a node met again on its own path is a
        // cycle (glTF forbids them; a loop would never end).
        let mut stack: Vec<(gltf::Node, DMat4, usize)> = roots
            .into_iter()
            .rev()
            .map(|n| (n, DMat4::IDENTITY, 0))
            .collect();
        let mut path: Vec<usize> = Vec::new();
        while let Some((node, parent, depth)) = stack.pop() {
            path.truncate(depth);
            if path.contains(&node.index()) {
                return Err(LoadError::Format {
                    file: self.file.to_string(),
                    problem: format!(
                        "the node hierarchy has a cycle: node {} is its own ancestor",
                        node.name()
                            .map(|n| format!("'{n}'"))
                            .unwrap_or_else(|| format!("#{}", node.index()))
                    ),
                });
            }
            path.push(node.index());
            let local = node_matrix(&node);
            if !local.is_finite() {
                return Err(LoadError::Format {
                    file: self.file.to_string(),
                    problem: format!(
                        "node '{}' has a non-finite transform",
                        node.name()
                            .map(str::to_string)
                            .unwrap_or_else(|| node.index().to_string())
                    ),
                });
            }
            let world = parent * local;
            if let Some(mesh) = node.mesh() {
                self.add_mesh_node(&node, &path, &mesh, &world)?;
            }
            let children: Vec<_> = node.children().collect();
            for c in children.into_iter().rev() {
                stack.push((c, world, depth + 1));
            }
        }
        let lights = self.finish_lights()?;
        let names =
            crate::names::unique_names(self.objects.iter().map(|o| o.name.as_str()), &self.paths);
        for (o, n) in self.objects.iter_mut().zip(names) {
            o.name = n;
        }
        self.stats.objects = self.objects.len();
        self.stats.faces = self.objects.iter().map(|o| o.faces.len()).sum();
        Ok(LoadedScene {
            desc: SceneDesc {
                objects: self.objects,
                lights,
            },
            stats: self.stats,
        })
    }

    /// Adds the object of `node` (at the end of `path`, node indices from the root).
    fn add_mesh_node(
        &mut self,
        node: &gltf::Node,
        path: &[usize],
        mesh: &gltf::Mesh,
        world: &DMat4,
    ) -> Result<(), LoadError> {
        let mirrored = world.determinant() < 0.0;
        let mut faces = Vec::new();
        for prim in mesh.primitives() {
            let material = prim.material();
            let emissive = material.emissive_factor();
            let max_e = emissive.iter().copied().fold(0.0f32, f32::max);
            if max_e > 0.0 {
                self.add_light_primitive(mesh, &prim, world, mirrored, &material)?;
                continue;
            }
            let Some(local) = self.local_faces(mesh, &prim)? else {
                continue;
            };
            self.stats.triangles += local.faces.triangles;
            self.stats.degenerate_triangles += local.faces.merged.degenerate;
            faces.extend(
                local
                    .faces
                    .placed(world)
                    .into_iter()
                    .map(|vertices| FaceDesc {
                        vertices,
                        albedo: local.albedo,
                    }),
            );
        }
        if faces.is_empty() {
            return Ok(());
        }
        let name = self.node_names[node.index()].clone();
        let path: Vec<&str> = path.iter().map(|&i| self.node_names[i].as_str()).collect();
        self.paths.push(path.join("/"));
        let is_static = node
            .extras()
            .as_ref()
            .and_then(|raw| serde_json::from_str::<serde_json::Value>(raw.get()).ok())
            .and_then(|v| v.get("static").and_then(serde_json::Value::as_bool))
            .unwrap_or(false);
        self.objects.push(ObjectDesc {
            name,
            faces,
            is_static,
        });
        Ok(())
    }

    fn local_faces(
        &mut self,
        mesh: &gltf::Mesh,
        prim: &gltf::Primitive,
    ) -> Result<Option<std::rc::Rc<LocalFaces>>, LoadError> {
        let key = (mesh.index(), prim.index());
        if let Some(l) = self.merged.get(&key) {
            return Ok(Some(l.clone()));
        }
        let Some((positions, triangles)) = self.read_triangles(mesh, prim)? else {
            return Ok(None);
        };
        // An export of ours names each face's polygon: take it as it is, unmerged.
        let (positions, merged) = match self.exported_polygon(mesh, prim)? {
            Some(polygon) => {
                let face = (0..polygon.len() as u32).collect();
                (
                    polygon,
                    MergedFaces {
                        faces: vec![face],
                        degenerate: 0,
                    },
                )
            }
            None => {
                let merged = merge_coplanar_triangles(&positions, &triangles, &self.tol);
                (positions, merged)
            }
        };
        let c = prim.material().pbr_metallic_roughness().base_color_factor();
        let local = std::rc::Rc::new(LocalFaces {
            faces: super::MeshFaces {
                positions,
                merged,
                triangles: triangles.len(),
            },
            albedo: [c[0] as f64, c[1] as f64, c[2] as f64],
        });
        self.merged.insert(key, local.clone());
        Ok(Some(local))
    }

    /// The primitive's `extras.polygon` (a face's corners, as `game export` writes them), if it
    /// has one.
    fn exported_polygon(
        &self,
        mesh: &gltf::Mesh,
        prim: &gltf::Primitive,
    ) -> Result<Option<Vec<DVec3>>, LoadError> {
        let Some(raw) = prim.extras() else {
            return Ok(None);
        };
        let value: serde_json::Value = serde_json::from_str(raw.get()).unwrap_or_default();
        let Some(polygon) = value.get("polygon") else {
            return Ok(None);
        };
        let point = |p: &serde_json::Value| -> Option<DVec3> {
            let c: Vec<f64> = p
                .as_array()?
                .iter()
                .map(|c| c.as_f64())
                .collect::<Option<_>>()?;
            // Written as f32: read back exactly those values.
            (c.len() == 3)
                .then(|| DVec3::new(c[0] as f32 as f64, c[1] as f32 as f64, c[2] as f32 as f64))
        };
        let points: Option<Vec<DVec3>> = polygon
            .as_array()
            .and_then(|a| a.iter().map(point).collect());
        match points {
            Some(p) if p.len() >= 3 && p.iter().all(|v| v.is_finite()) => Ok(Some(p)),
            _ => Err(self.accessor_error(
                mesh,
                prim,
                "has an extras.polygon that is not a list of at least 3 [x, y, z] points".into(),
            )),
        }
    }

    fn accessor_error(
        &self,
        mesh: &gltf::Mesh,
        prim: &gltf::Primitive,
        problem: String,
    ) -> LoadError {
        LoadError::Accessor {
            file: self.file.to_string(),
            mesh: mesh
                .name()
                .map(str::to_string)
                .unwrap_or_else(|| mesh.index().to_string()),
            primitive: prim.index(),
            problem,
        }
    }

    /// Checks that an accessor lies inside its buffer view and the view inside its buffer.
    fn check_accessor(&self, acc: &gltf::Accessor) -> Result<(), String> {
        let Some(view) = acc.view() else {
            return Ok(()); // all zeros (or sparse only)
        };
        let buf = &self.buffers[view.buffer().index()];
        let view_end = view.offset() + view.length();
        if view_end > buf.len() {
            return Err(format!(
                "buffer view {} ends at byte {view_end}, past its buffer's {} bytes",
                view.index(),
                buf.len()
            ));
        }
        if acc.count() > 0 {
            let stride = view.stride().unwrap_or(acc.size());
            let end = acc.offset() + stride * (acc.count() - 1) + acc.size();
            if end > view.length() {
                return Err(format!(
                    "accessor {} needs {end} bytes of a {}-byte buffer view",
                    acc.index(),
                    view.length()
                ));
            }
        }
        if acc.sparse().is_some() {
            return Err(format!(
                "accessor {} is sparse, which is not supported",
                acc.index()
            ));
        }
        Ok(())
    }

    /// Welded local positions and triangles of a primitive; `None` for non-triangle modes.
    #[allow(clippy::type_complexity)]
    fn read_triangles(
        &mut self,
        mesh: &gltf::Mesh,
        prim: &gltf::Primitive,
    ) -> Result<Option<(Vec<DVec3>, Vec<[u32; 3]>)>, LoadError> {
        use gltf::mesh::Mode;
        let mode = prim.mode();
        if !matches!(
            mode,
            Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
        ) {
            self.stats.skipped_primitives += 1;
            return Ok(None);
        }
        let pos_acc = prim
            .get(&gltf::Semantic::Positions)
            .ok_or_else(|| self.accessor_error(mesh, prim, "has no POSITION attribute".into()))?;
        if pos_acc.data_type() != gltf::accessor::DataType::F32
            || pos_acc.dimensions() != gltf::accessor::Dimensions::Vec3
        {
            return Err(self.accessor_error(mesh, prim, "POSITION is not a float VEC3".into()));
        }
        self.check_accessor(&pos_acc)
            .map_err(|p| self.accessor_error(mesh, prim, p))?;
        if let Some(idx) = prim.indices() {
            self.check_accessor(&idx)
                .map_err(|p| self.accessor_error(mesh, prim, p))?;
        }
        let buffers = self.buffers;
        let reader = prim.reader(|b| buffers.get(b.index()).map(|d| d.as_slice()));
        let raw: Vec<[f32; 3]> = reader
            .read_positions()
            .ok_or_else(|| self.accessor_error(mesh, prim, "POSITION cannot be read".into()))?
            .collect();
        let indices: Vec<u32> = match reader.read_indices() {
            Some(i) => i.into_u32().collect(),
            None => (0..raw.len() as u32).collect(),
        };
        if let Some(i) = raw.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
            return Err(self.accessor_error(
                mesh,
                prim,
                format!("POSITION of vertex {i} is not finite: {:?}", raw[i]),
            ));
        }
        if let Some(&bad) = indices.iter().find(|&&i| i as usize >= raw.len()) {
            return Err(self.accessor_error(
                mesh,
                prim,
                format!("index {bad} is out of range ({} vertices)", raw.len()),
            ));
        }
        let (positions, remap) = super::faces::weld(&raw);
        let idx: Vec<u32> = indices.iter().map(|&i| remap[i as usize]).collect();
        let triangles = to_triangles(mode, &idx);
        Ok(Some((positions, triangles)))
    }

    fn add_light_primitive(
        &mut self,
        mesh: &gltf::Mesh,
        prim: &gltf::Primitive,
        world: &DMat4,
        mirrored: bool,
        material: &gltf::Material,
    ) -> Result<(), LoadError> {
        let Some((positions, triangles)) = self.read_triangles(mesh, prim)? else {
            return Ok(());
        };
        let e = material.emissive_factor();
        let max_e = e.iter().copied().fold(0.0f32, f32::max) as f64;
        let strength = material.emissive_strength().unwrap_or(1.0) as f64;
        let color = [
            e[0] as f64 / max_e,
            e[1] as f64 / max_e,
            e[2] as f64 / max_e,
        ];
        let radiance = max_e * strength;
        let same = |p: &LightPool| p.radiance == radiance && p.color == color;
        let k = match self.light_pools.iter().position(same) {
            Some(k) => k,
            None => {
                self.light_pools.push(LightPool {
                    radiance,
                    color,
                    ..Default::default()
                });
                self.light_pools.len() - 1
            }
        };
        self.stats.light_triangles += triangles.len();
        let pool = &mut self.light_pools[k];
        for t in triangles {
            let mut ids = t.map(|i| {
                let p = world.transform_point3(positions[i as usize]);
                let key = [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
                *pool.weld.entry(key).or_insert_with(|| {
                    pool.positions.push(p);
                    pool.positions.len() as u32 - 1
                })
            });
            if mirrored {
                ids.swap(1, 2);
            }
            pool.triangles.push(ids);
        }
        Ok(())
    }

    /// Every convex polygon the emissive triangles form (coplanar neighbours of one radiance
    /// and colour merged) is a light; a closed emissive solid gives one light per face.
    fn finish_lights(&mut self) -> Result<Vec<LightDesc>, LoadError> {
        let mut lights = Vec::new();
        for pool in &self.light_pools {
            let merged = merge_coplanar_triangles(&pool.positions, &pool.triangles, &self.tol);
            lights.extend(merged.faces.iter().map(|f| LightDesc {
                vertices: f.iter().map(|&i| pool.positions[i as usize]).collect(),
                radiance: pool.radiance,
                color: pool.color,
            }));
        }
        if lights.is_empty() && !self.light_pools.is_empty() {
            return Err(LoadError::Light {
                file: self.file.to_string(),
                problem: "the emissive primitives have no area (degenerate light)".into(),
            });
        }
        Ok(lights)
    }
}

fn to_triangles(mode: gltf::mesh::Mode, idx: &[u32]) -> Vec<[u32; 3]> {
    use gltf::mesh::Mode;
    match mode {
        Mode::Triangles => idx.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
        Mode::TriangleStrip => (0..idx.len().saturating_sub(2))
            .map(|i| {
                if i % 2 == 0 {
                    [idx[i], idx[i + 1], idx[i + 2]]
                } else {
                    [idx[i + 1], idx[i], idx[i + 2]]
                }
            })
            .collect(),
        Mode::TriangleFan => (1..idx.len().saturating_sub(1))
            .map(|i| [idx[0], idx[i], idx[i + 1]])
            .collect(),
        _ => Vec::new(),
    }
}
