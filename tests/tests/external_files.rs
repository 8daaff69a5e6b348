//! A file nobody on this project wrote: McGuire's Cornell box as exported by Blender (one root
//! node rotated 180 degrees about X, emissiveFactor without a strength extension).

use rand::SeedableRng;
use shadow_dm::{ExactReference, irradiance_mc, sample_receivers};

#[test]
fn blender_cornell_box_loads_right() {
    let Some(path) = workspace_tests::external("mcguire_gltf_colintan95/cornell_box.gltf") else {
        workspace_tests::skip(
            "blender_cornell_box_loads_right",
            "../shared/external/mcguire_gltf_colintan95 is not beside this checkout",
        );
        return;
    };
    let (scene, stats) = engine::scene_io::load_scene(&path).unwrap();
    assert_eq!(stats.triangles, 30);
    assert_eq!(stats.light_triangles, 2);
    assert_eq!(stats.faces, 16);
    assert_eq!(stats.faces_saved(), 14);
    assert_eq!(scene.objects().len(), 1);
    assert_eq!(scene.objects()[0].name, "cornell_box");
    let light = scene.light();
    assert_eq!(light.radiance, 1.0);
    // After the root's 180-degree turn the ceiling is at y = -1.99 and the light faces +y,
    // towards the floor at y = 0, which receives it.
    assert!(light.plane.normal.y > 0.999, "{:?}", light.plane.normal);
    assert!(light.vertices.iter().all(|v| (v.y + 1.98).abs() < 0.011));
    let (floor_id, floor) = scene
        .faces()
        .iter()
        .enumerate()
        .find(|(_, f)| f.vertices.iter().all(|v| v.y.abs() < 1e-6) && f.area > 3.0)
        .expect("a floor");
    let floor_id = shadow_dm::FaceId(floor_id as u32);
    assert!(scene.receives(floor_id) && floor.plane.normal.y < -0.999);
    let r = ExactReference::new(&scene);
    let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
    for p in sample_receivers(&scene, 12, 5) {
        let e = r.irradiance_on(p.face.unwrap(), p.position);
        let mc = irradiance_mc(&scene, r.bvh(), p.position, p.normal, p.face, 32, &mut rng);
        assert!(
            (e - mc.mean).abs() <= 3.0 * mc.std_error + 1e-12,
            "{p:?}: {e} vs {mc:?}"
        );
    }
}
