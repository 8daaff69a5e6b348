//! glTF loading: merging, transforms, the light, names and extras, buffers, and bad input.

use engine::scene_io::{GenMesh, GenNode, GenScene, LoadError, load_gltf_slice, scene_gltf_string};
use engine::scenes::{cuboid_faces, rect};
use glam::DVec3;
use serde_json::{Value, json};
use shadow_dm::{LightDesc, Scene, SceneError};

fn light() -> LightDesc {
    LightDesc::rectangle(
        DVec3::new(0.0, 3.0, 0.0),
        DVec3::new(0.5, 0.0, 0.0),
        DVec3::new(0.0, 0.0, 0.5),
        1.0,
    )
}

fn node(name: &str, mesh: usize) -> GenNode {
    GenNode::new(name, mesh)
}

fn cube_scene() -> GenScene {
    GenScene {
        meshes: vec![GenMesh {
            name: "cube".into(),
            faces: cuboid_faces(DVec3::new(-0.5, 0.0, -0.5), DVec3::new(0.5, 1.0, 0.5)),
            albedo: [0.5, 0.4, 0.3],
        }],
        nodes: vec![node("cube", 0)],
        lights: vec![light()],
    }
}

fn load_json(v: &Value) -> Result<engine::scene_io::LoadedScene, LoadError> {
    load_gltf_slice(v.to_string().as_bytes(), None, "test.gltf")
}

fn as_json(scene: &GenScene) -> Value {
    serde_json::from_str(&scene_gltf_string(scene)).unwrap()
}

/// Every face of a closed object points away from its centre.
fn outward(scene: &Scene) -> bool {
    scene.objects().iter().filter(|o| o.closed).all(|o| {
        let faces: Vec<_> = o.face_ids().map(|f| scene.face(f)).collect();
        let c = faces
            .iter()
            .flat_map(|f| f.vertices.iter().copied())
            .sum::<DVec3>()
            / faces.iter().map(|f| f.vertices.len()).sum::<usize>() as f64;
        faces.iter().all(|f| f.plane.distance(c) < 0.0)
    })
}

#[test]
fn a_triangulated_cube_loads_as_six_closed_faces() {
    let l = load_json(&as_json(&cube_scene())).unwrap();
    assert_eq!(l.stats.triangles, 12);
    assert_eq!(l.stats.faces, 6);
    assert_eq!(l.stats.faces_saved(), 6);
    assert_eq!(l.stats.light_triangles, 2);
    let s = Scene::try_new(&l.desc).unwrap();
    assert!(s.objects()[0].closed);
    assert!(outward(&s));
    assert_eq!(s.objects()[0].name, "cube");
    assert_eq!(
        s.faces()[0].albedo,
        [0.5f32 as f64, 0.4f32 as f64, 0.3f32 as f64]
    );
}

#[test]
fn a_nearly_coplanar_wall_quad_stays_two_triangles() {
    let mut g = cube_scene();
    g.meshes[0].faces = vec![
        vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(0.5, 0.0, 0.0),
            DVec3::new(0.0, 0.5, 0.0),
        ],
        vec![
            DVec3::new(0.5, 0.0, 0.0),
            DVec3::new(0.5, 0.5, 0.003),
            DVec3::new(0.0, 0.5, 0.0),
        ],
    ];
    let l = load_json(&as_json(&g)).unwrap();
    assert_eq!(l.stats.faces, 2);
    // ... while the same quad exactly planar merges.
    g.meshes[0].faces[1][1].z = 0.0;
    let l = load_json(&as_json(&g)).unwrap();
    assert_eq!(l.stats.faces, 1);
}

#[test]
fn a_blender_style_root_rotated_180_about_x_and_emissive_factor_alone() {
    // Blender exports with a root rotated 180 degrees about X; the light has an emissive factor
    // and no strength extension.
    let mut g = cube_scene();
    g.lights = vec![LightDesc {
        color: [0.8, 0.6, 0.4],
        ..light()
    }];
    let mut v = as_json(&g);
    let light_mat = v["materials"]
        .as_array()
        .unwrap()
        .iter()
        .position(|m| {
            m.get("emissiveFactor")
                .is_some_and(|e| e[0].as_f64() != Some(0.0))
        })
        .unwrap();
    v["materials"][light_mat]["emissiveFactor"] = json!([0.8, 0.6, 0.4]);
    let n = v["nodes"].as_array().unwrap().len();
    v["nodes"]
        .as_array_mut()
        .unwrap()
        .push(json!({"name": "root", "rotation": [1.0, 0.0, 0.0, 0.0], "children": (0..n).collect::<Vec<_>>()}));
    v["scenes"][0]["nodes"] = json!([n]);
    let l = load_json(&v).unwrap();
    let s = Scene::try_new(&l.desc).unwrap();
    let light = s.light();
    assert!((light.radiance - 0.8f32 as f64).abs() < 1e-12);
    assert!((light.color[1] - 0.75).abs() < 1e-6 && (light.color[2] - 0.5).abs() < 1e-6);
    // Upside down: the light is at y = -3 and shines up, towards the cube's (now lower) top.
    assert!(light.plane.normal.y > 0.999, "{:?}", light.plane.normal);
    assert!(light.vertices.iter().all(|p| (p.y + 3.0).abs() < 1e-6));
    assert!(outward(&s));
    let top = s
        .faces()
        .iter()
        .position(|f| f.plane.normal.y < -0.999)
        .unwrap();
    assert!(s.receives(shadow_dm::FaceId(top as u32)));
}

#[test]
fn emissive_strength_multiplies_the_factor() {
    let l = engine::scenes::load_builtin("cornell").unwrap().unwrap();
    let light = l.desc.lights[0].clone();
    assert_eq!(light.radiance, 5.0);
    assert_eq!(light.color, [1.0, 1.0, 1.0]);
}

#[test]
fn matrices_hierarchies_and_mirrors_are_flattened() {
    let mut g = cube_scene();
    g.nodes[0].scale = DVec3::new(-2.0, 1.0, 1.0); // mirrored
    let mut v = as_json(&g);
    let n = v["nodes"].as_array().unwrap().len();
    // A parent with a column-major matrix translating by (10, 0, 0), holding the cube.
    v["nodes"].as_array_mut().unwrap().push(json!({
        "name": "parent",
        "matrix": [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 10.0, 0.0, 0.0, 1.0],
        "children": [0]
    }));
    v["scenes"][0]["nodes"] = json!([n, n - 1]);
    let l = load_json(&v).unwrap();
    let s = Scene::try_new(&l.desc).unwrap();
    let (lo, hi) = s.faces().iter().map(|f| f.bounds()).fold(
        (glam::DVec3::INFINITY, glam::DVec3::NEG_INFINITY),
        |(lo, hi), (a, b)| (lo.min(a), hi.max(b)),
    );
    assert!(
        (lo.x - 9.0).abs() < 1e-12 && (hi.x - 11.0).abs() < 1e-12,
        "{lo} {hi}"
    );
    assert!(s.objects()[0].closed);
    assert!(outward(&s), "mirrored nodes must keep faces outward");
}

#[test]
fn names_are_kept_made_unique_and_static_extras_read() {
    let mut g = cube_scene();
    g.nodes.push(node("cube", 0));
    g.nodes.push(GenNode {
        is_static: true,
        translation: DVec3::new(3.0, 0.0, 0.0),
        ..node("pillar", 0)
    });
    g.nodes[1].translation = DVec3::new(-3.0, 0.0, 0.0);
    let mut v = as_json(&g);
    v["nodes"][0].as_object_mut().unwrap().remove("name");
    let l = load_json(&v).unwrap();
    let names: Vec<_> = l.desc.objects.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, ["node0", "cube", "pillar"]);
    assert_eq!(
        l.desc
            .objects
            .iter()
            .map(|o| o.is_static)
            .collect::<Vec<_>>(),
        [false, false, true]
    );
    g.nodes[0].name = "cube".into();
    let l = load_json(&as_json(&g)).unwrap();
    let names: Vec<_> = l.desc.objects.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, ["cube#1", "cube#2", "pillar"]);
}

#[test]
fn strips_and_fans_are_read_as_triangles() {
    let mut v = as_json(&cube_scene());
    // Replace the cube's primitive by a fan over a square (4 vertices, indices 0..4).
    let quad = rect(
        DVec3::ZERO,
        DVec3::new(0.0, 0.0, 1.0),
        DVec3::new(1.0, 0.0, 0.0),
    );
    let g = GenScene {
        meshes: vec![GenMesh {
            name: "sq".into(),
            faces: vec![quad],
            albedo: [1.0; 3],
        }],
        nodes: vec![node("sq", 0)],
        lights: vec![light()],
    };
    let mut w = as_json(&g);
    // The square's index accessor is [0, 1, 2, 0, 2, 3]; as a fan, [0, 1, 2, 3] would do, but
    // any 4 leading indices 0,1,2,0 with mode fan give the triangles (0,1,2), (0,2,0).
    let acc = w["meshes"][0]["primitives"][0]["indices"].as_u64().unwrap() as usize;
    w["accessors"][acc]["count"] = json!(4);
    w["meshes"][0]["primitives"][0]["mode"] = json!(6);
    let l = load_json(&w).unwrap();
    assert_eq!(l.stats.triangles, 2);
    assert_eq!(l.stats.degenerate_triangles, 1);
    assert_eq!(l.stats.faces, 1);
    w["meshes"][0]["primitives"][0]["mode"] = json!(5);
    let l = load_json(&w).unwrap();
    assert_eq!(l.stats.triangles, 2);
    // Points are skipped, and counted.
    v["meshes"][0]["primitives"][0]["mode"] = json!(0);
    let l = load_json(&v).unwrap();
    assert_eq!(l.stats.skipped_primitives, 1);
    assert!(l.desc.objects.is_empty());
}

#[test]
fn glb_and_external_buffers_load_like_embedded_ones() {
    let g = cube_scene();
    let embedded = load_json(&as_json(&g)).unwrap();
    // .glb
    let text = scene_gltf_string(&g);
    let mut v: Value = serde_json::from_str(&text).unwrap();
    let uri = v["buffers"][0]["uri"].as_str().unwrap().to_string();
    let bin = base64_decode(uri.split_once(',').unwrap().1);
    v["buffers"][0].as_object_mut().unwrap().remove("uri");
    let glb = make_glb(&v, &bin);
    let from_glb = load_gltf_slice(&glb, None, "x.glb").unwrap();
    assert_eq!(from_glb.desc, embedded.desc);
    // .gltf + .bin beside it (with a space in the name, percent-encoded in the URI)
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("my cube.bin"), &bin).unwrap();
    v["buffers"][0]["uri"] = json!("my%20cube.bin");
    let path = dir.path().join("cube.gltf");
    std::fs::write(&path, v.to_string()).unwrap();
    let external = engine::scene_io::load_gltf(&path).unwrap();
    assert_eq!(external.desc, embedded.desc);

    // Missing buffer file: a clear error naming the file and the buffer.
    std::fs::remove_file(dir.path().join("my cube.bin")).unwrap();
    let e = engine::scene_io::load_gltf(&path).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, LoadError::Buffer { index: 0, .. }), "{msg}");
    assert!(
        msg.contains("cube.gltf") && msg.contains("my cube.bin"),
        "{msg}"
    );
}

#[test]
fn bad_input_gives_one_clear_error_naming_the_file() {
    let g = cube_scene();
    let good = scene_gltf_string(&g);
    // Malformed JSON.
    let e = load_gltf_slice(&good.as_bytes()[..good.len() / 2], None, "half.gltf").unwrap_err();
    assert!(matches!(e, LoadError::Format { .. }), "{e}");
    assert!(e.to_string().starts_with("half.gltf: "), "{e}");
    // Truncated GLB.
    let mut v: Value = serde_json::from_str(&good).unwrap();
    let uri = v["buffers"][0]["uri"].as_str().unwrap().to_string();
    let bin = base64_decode(uri.split_once(',').unwrap().1);
    v["buffers"][0].as_object_mut().unwrap().remove("uri");
    let glb = make_glb(&v, &bin);
    let e = load_gltf_slice(&glb[..glb.len() - 40], None, "cut.glb").unwrap_err();
    assert!(e.to_string().starts_with("cut.glb: "), "{e}");
    assert!(
        e.to_string().contains("truncated: the GLB header says"),
        "a cut GLB says it is truncated: {e}"
    );
    let e = load_gltf_slice(&glb[..7], None, "stub.glb").unwrap_err();
    assert!(
        e.to_string()
            .contains("stub.glb: not a valid glTF file: truncated"),
        "{e}"
    );
    // An accessor reaching past its buffer.
    let mut v: Value = serde_json::from_str(&good).unwrap();
    v["accessors"][0]["count"] = json!(1000);
    let e = load_json(&v).unwrap_err();
    assert!(
        matches!(e, LoadError::Accessor { .. } | LoadError::Format { .. }),
        "{e}"
    );
    // A truncated embedded buffer.
    let mut v: Value = serde_json::from_str(&good).unwrap();
    v["buffers"][0]["byteLength"] = json!(bin.len() + 64);
    let e = load_json(&v).unwrap_err();
    assert!(
        e.to_string().contains("truncated") || matches!(e, LoadError::Format { .. }),
        "{e}"
    );
    // No light: the scene is rejected with NoLight.
    let mut v: Value = serde_json::from_str(&good).unwrap();
    for m in v["materials"].as_array_mut().unwrap() {
        m.as_object_mut().unwrap().remove("emissiveFactor");
    }
    let l = load_json(&v).unwrap();
    assert_eq!(Scene::try_new(&l.desc).unwrap_err(), SceneError::NoLight);
}

#[test]
fn every_convex_emissive_polygon_is_a_light_and_an_emissive_box_gives_six() {
    // Two separate emissive quads of one material: two lights.
    let mut g2 = cube_scene();
    g2.meshes.push(GenMesh {
        name: "second light".into(),
        faces: vec![rect(
            DVec3::new(3.0, 3.0, 0.0),
            DVec3::new(0.5, 0.0, 0.0),
            DVec3::new(0.0, 0.0, 0.5),
        )],
        albedo: [1.0; 3],
    });
    g2.nodes.push(node("lamp2", 1));
    let mut v = as_json(&g2);
    let m = v["meshes"][1]["primitives"][0]["material"]
        .as_u64()
        .unwrap() as usize;
    v["materials"][m]["emissiveFactor"] = json!([1.0, 1.0, 1.0]);
    let l = load_json(&v).unwrap();
    assert_eq!(l.desc.lights.len(), 2);
    let s = Scene::try_new(&l.desc).unwrap();
    assert_eq!(s.lights().len(), 2);
    assert!(s.lights().iter().all(|l| l.plane.normal.y < -0.999));
    // The cube made emissive (half as bright): each of its six faces a light, facing out,
    // besides the ceiling light; nothing is left to receive but nothing is refused.
    let mut v = as_json(&cube_scene());
    let m = v["meshes"][0]["primitives"][0]["material"]
        .as_u64()
        .unwrap() as usize;
    v["materials"][m]["emissiveFactor"] = json!([0.5, 0.25, 0.5]);
    let l = load_json(&v).unwrap();
    assert!(l.desc.objects.is_empty());
    assert_eq!(l.desc.lights.len(), 7);
    let centre = DVec3::new(0.0, 0.5, 0.0);
    let faces: Vec<_> = l.desc.lights.iter().filter(|d| d.radiance == 0.5).collect();
    assert_eq!(faces.len(), 6);
    for d in faces {
        assert_eq!(d.color, [1.0, 0.5, 1.0]);
        let n = (d.vertices[1] - d.vertices[0]).cross(d.vertices[2] - d.vertices[0]);
        assert!(
            n.dot(d.vertices[0] - centre) > 0.0,
            "a face of the box faces out"
        );
    }
}

#[test]
fn nan_coordinates_are_rejected_naming_object_and_face() {
    let g = cube_scene();
    let mut v = as_json(&g);
    let uri = v["buffers"][0]["uri"].as_str().unwrap().to_string();
    let mut bin = base64_decode(uri.split_once(',').unwrap().1);
    // The first accessor is the cube's POSITION; poison its first x.
    bin[0..4].copy_from_slice(&f32::NAN.to_le_bytes());
    v["buffers"][0]["uri"] = json!(format!(
        "data:application/octet-stream;base64,{}",
        base64_encode(&bin)
    ));
    let e = load_json(&v).unwrap_err();
    assert!(
        matches!(&e, LoadError::Accessor { mesh, .. } if mesh == "cube"),
        "{e}"
    );
    assert!(e.to_string().contains("vertex 0 is not finite"), "{e}");
    // The same through the API: the error names the object and the face.
    let mut desc = load_json(&as_json(&g)).unwrap().desc;
    desc.objects[0].faces[2].vertices[1].y = f64::NAN;
    let e = Scene::try_new(&desc).unwrap_err();
    assert!(
        matches!(&e, SceneError::Face { object, face: 2, error: shadow_dm::PolygonError::NonFinite { vertex: 1, .. } } if object == "cube"),
        "{e}"
    );
}

fn base64_decode(s: &str) -> Vec<u8> {
    use base64::Engine as _;
    base64::engine::general_purpose::STANDARD.decode(s).unwrap()
}

fn base64_encode(b: &[u8]) -> String {
    use base64::Engine as _;
    base64::engine::general_purpose::STANDARD.encode(b)
}

fn make_glb(json: &Value, bin: &[u8]) -> Vec<u8> {
    engine::scene_io::glb_bytes(json.to_string().as_bytes(), bin)
}

/// Files other tools write, each with its cause said first, in one line.
#[test]
fn cycles_empty_scenes_unread_extensions_and_old_versions_are_handled() {
    let good = as_json(&cube_scene());
    // A node hierarchy with a cycle (assimp's RecursiveNodes) is refused, not looped over.
    let mut v = good.clone();
    let n = v["nodes"].as_array().unwrap().len();
    v["nodes"][0]["children"] = json!([0]);
    let e = load_json(&v).unwrap_err().to_string();
    assert!(
        e.starts_with("test.gltf: ") && e.contains("cycle") && e.contains("'cube'"),
        "{e}"
    );
    assert!(n > 0);
    // A scene with no nodes (valid glTF) loads, as an empty one, beside the default scene.
    let mut v = good.clone();
    v["scenes"].as_array_mut().unwrap().push(json!({}));
    let l = load_json(&v).unwrap();
    assert_eq!(l.desc.objects.len(), 1);
    let mut v = good.clone();
    v["scenes"] = json!([{}]);
    v.as_object_mut().unwrap().remove("scene");
    let e = load_json(&v).map(|l| l.desc.objects.len());
    assert!(
        matches!(&e, Ok(0))
            || e.as_ref()
                .is_err_and(|e| !e.to_string().contains("missing field")),
        "{e:?}"
    );
    // A required extension the loader does not read: one line, that extension, what to do.
    let mut v = good.clone();
    v["extensionsUsed"] = json!(["KHR_draco_mesh_compression"]);
    v["extensionsRequired"] = json!(["KHR_draco_mesh_compression"]);
    let e = load_json(&v).unwrap_err().to_string();
    assert!(
        e.contains("requires KHR_draco_mesh_compression") && !e.contains('\n'),
        "{e}"
    );
    // glTF 1.0.
    let mut v = good.clone();
    v["asset"]["version"] = json!("1.0");
    let e = load_json(&v).unwrap_err().to_string();
    assert!(
        e.contains("a glTF 2.0 file is needed, this one has version 1.0"),
        "{e}"
    );
}

/// Nodes that share a name (UnityGLTF calls every mesh `mesh`) get their node path, or an index
/// where the path is shared too; a user may still name one by its own name where only one
/// object has it, and is told which names to use where several do.
#[test]
fn shared_node_names_become_unique_paths_and_a_plain_name_resolves_or_lists_them() {
    let mut g = cube_scene();
    g.nodes = vec![
        node("mesh", 0),
        node("mesh", 0),
        node("door", 0),
        node("mesh", 0),
    ];
    for (i, n) in g.nodes.iter_mut().enumerate() {
        n.translation = DVec3::new(3.0 * i as f64, 0.0, 0.0);
    }
    let mut v = as_json(&g);
    // Put nodes 0 and 1 under "Roof" and "Wall": nodes 0..=3 objects, 4 the light.
    let nodes = v["nodes"].as_array_mut().unwrap();
    assert_eq!(nodes.len(), 5);
    nodes.push(serde_json::json!({"name": "Roof", "children": [0]}));
    nodes.push(serde_json::json!({"name": "Wall", "children": [1]}));
    v["scenes"][0]["nodes"] = serde_json::json!([5, 6, 2, 3, 4]);
    let l = load_json(&v).unwrap();
    let names: Vec<&str> = l.desc.objects.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, ["Roof/mesh", "Wall/mesh", "door", "mesh#1"]);
    assert_eq!(engine::names::resolve("Wall/mesh", &names), Ok("Wall/mesh"));
    assert_eq!(engine::names::resolve("door", &names), Ok("door"));
    let e = engine::names::resolve("mesh", &names).unwrap_err();
    assert!(
        e.contains("3 objects are named 'mesh'") && e.contains("'Roof/mesh'"),
        "{e}"
    );
    // Two of them at the root: an index each, in document order.
    v["scenes"][0]["nodes"] = serde_json::json!([0, 1, 2, 3, 4]);
    let l = load_json(&v).unwrap();
    let names: Vec<&str> = l.desc.objects.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, ["mesh#1", "mesh#2", "door", "mesh#3"]);
}
