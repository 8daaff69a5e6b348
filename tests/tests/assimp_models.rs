//! Files from Debian's `assimp-testmodels` (the Khronos samples and assimp's own regression
//! models, installed by `.ci/run`): what other tools write loads, or is refused with its cause
//! first, in one line that names the file.

use std::path::{Path, PathBuf};

const MODELS: &str = "/usr/share/assimp/models";

/// The model's path, or none (the test says it is skipped, where `cargo test` shows it).
fn model(test: &str, rel: &str) -> Option<PathBuf> {
    let p = Path::new(MODELS).join(rel);
    if p.exists() {
        return Some(p);
    }
    workspace_tests::skip(
        test,
        &format!(
            "{} is missing (apt-get install assimp-testmodels)",
            p.display()
        ),
    );
    None
}

fn load_error(path: &Path) -> String {
    let Err(e) = engine::scene_io::load_scene(path) else {
        panic!("{} loaded", path.display());
    };
    let msg = e.to_string();
    assert!(msg.starts_with(&path.display().to_string()), "{msg}");
    assert!(!msg.contains('\n'), "one line: {msg}");
    msg
}

#[test]
fn a_node_hierarchy_with_a_cycle_is_refused_not_looped_over() {
    let Some(p) = model("cycle", "glTF2/RecursiveNodes/RecursiveNodes.gltf") else {
        return;
    };
    assert!(load_error(&p).contains("the node hierarchy has a cycle"));
}

#[test]
fn draco_and_gltf_1_say_their_cause_first() {
    if let Some(p) = model("draco", "glTF2/draco/2CylinderEngine.gltf") {
        let e = load_error(&p);
        assert!(e.contains("requires KHR_draco_mesh_compression"), "{e}");
    }
    if let Some(p) = model("gltf1", "glTF/BoxTextured-glTF/BoxTextured.gltf") {
        let e = load_error(&p);
        assert!(
            e.contains("a glTF 2.0 file is needed, this one has version 1.0"),
            "{e}"
        );
    }
}

#[test]
fn a_scene_without_nodes_is_read() {
    let Some(p) = model("empty scene", "glTF2/TestNoRootNode/SceneWithoutNodes.gltf") else {
        return;
    };
    // Valid glTF: read (an empty scene), and refused as a scene to mesh only because it has
    // no light.
    let l = engine::scene_io::load_gltf(&p).unwrap();
    assert!(l.desc.objects.is_empty());
    let e = load_error(&p);
    assert!(e.contains("no area light"), "{e}");
}

/// The Khronos 2CylinderEngine (a real CAD export: 110k triangles in 67 unnamed nodes), cropped
/// to its first small parts (about 1,500 faces) under a light added over them as
/// `game add-light` does: the mesh meets the accuracy bar, no leaks, no losses.
#[test]
fn a_crop_of_the_khronos_engine_meets_the_accuracy_bar() {
    use shadow_dm::{DiscontinuityMesh, DmOptions, ExactReference, Scene};
    let Some(p) = model(
        "engine",
        "glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb",
    ) else {
        return;
    };
    let desc = engine::scene_io::load_gltf(&p).unwrap().desc;
    let scene = Scene::try_new(&engine::scenes::crop_under_light(desc, 1500, 600)).unwrap();
    let dm = DiscontinuityMesh::build(&scene, DmOptions::default());
    let reference = ExactReference::new(&scene);
    let points = shadow_dm::sample_receivers(&scene, 4000, 1);
    workspace_tests::guard("engine crop", &dm, &reference);
    let acc = shadow_dm::evaluate(&reference, &points, |q| {
        dm.irradiance_at(q.face.expect("receiver"), q.position)
    });
    eprintln!(
        "engine crop: {} objects, {} faces, {} cells, {} triangles: {acc:?}",
        scene.objects().len(),
        scene.faces().len(),
        dm.build_stats().cells,
        dm.build_stats().triangles
    );
    assert!(acc.rms_rel <= 0.005, "{acc:?}");
    // A face beside the receiver on a curved part shadows it along their shared edge: leaving
    // that edge out as smooth once gave max_rel 9.4 % here (0.75 % now).
    assert!(acc.max_rel <= 0.05, "{acc:?}");
    assert_eq!((acc.leaks, acc.losses), (0, 0), "{acc:?}");
}
