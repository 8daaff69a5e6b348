//! The scene files under assets/scenes/ are exactly what the generators write, and load right.

use engine::scene_io::{load_scene, scene_gltf_string};
use engine::scenes::{SCENE_NAMES, generate};
use workspace_tests::scene_path;

#[test]
fn every_scene_file_is_what_gen_scenes_writes() {
    for name in SCENE_NAMES {
        let on_disk = std::fs::read_to_string(scene_path(name))
            .unwrap_or_else(|e| panic!("{name}: {e} (run `cargo run -p game -- gen-scenes`)"));
        let generated = scene_gltf_string(&generate(name).unwrap());
        assert!(
            on_disk == generated,
            "assets/scenes/{name}.gltf is stale: run `cargo run -p game -- gen-scenes`"
        );
    }
}

#[test]
fn every_scene_loads_with_the_expected_counts() {
    // (name, objects, faces after merging, receiving faces at least)
    let expected = [
        ("15cubes", 18, 93),
        ("15cubes_small", 18, 93),
        ("15cubes_lights", 18, 93),
        ("officeA", 7, 110),
        ("officeB", 9, 123),
        ("officecubes", 14, 177),
        ("cornell", 7, 17),
        ("interior", 25, 741),
        ("building_side", 54, 9_627),
        ("building_roof", 54, 9_627),
        ("cubes_1k", 169, 999),
        ("cubes_10k", 1669, 9_999),
        ("cubes_100k", 16_669, 99_999),
    ];
    assert_eq!(expected.len(), SCENE_NAMES.len());
    for (name, objects, faces) in expected {
        let (scene, stats) = load_scene(&scene_path(name)).unwrap();
        assert_eq!(scene.objects().len(), objects, "{name}");
        assert_eq!(scene.faces().len(), faces, "{name}");
        assert_eq!(stats.faces, faces, "{name}");
        assert!(
            stats.faces_saved() >= faces / 2,
            "{name}: merging saved {}",
            stats.faces_saved()
        );
        assert!(scene.receivers().count() > faces / 3, "{name}");
        // Names are unique; the room is static; movable solids are closed.
        let mut names: Vec<_> = scene.objects().iter().map(|o| o.name.clone()).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), objects, "{name}: duplicate names");
        // (Static objects may be closed too: the interior's partitions are boxes.)
        for o in scene.objects() {
            assert!(
                o.is_static || o.closed,
                "{name}: {} moves but is not closed",
                o.name
            );
        }
        // Rectangular lights facing down (one large one, or three); beside the building's
        // east facade, facing west.
        let n = if name == "15cubes_lights" { 3 } else { 1 };
        assert_eq!(scene.lights().len(), n, "{name}");
        for light in scene.lights() {
            assert_eq!(light.vertices.len(), 4, "{name}");
            if name == "building_side" {
                assert!(light.plane.normal.x < -0.9, "{name}");
            } else {
                assert!(light.plane.normal.y < -0.9, "{name}");
            }
        }
    }
}

#[test]
fn the_small_light_has_a_fifth_of_the_area() {
    let big = workspace_tests::load("15cubes");
    let small = workspace_tests::load("15cubes_small");
    let ratio = big.light().area / small.light().area;
    assert!((ratio - 5.0).abs() < 0.01, "{ratio}");
}

#[test]
fn cubes_rest_exactly_on_the_floor() {
    // Contacts survive the round trip through f32 glTF: every cube's lowest vertices are at
    // y = 0 exactly (D0 contact shadows depend on it).
    let s = workspace_tests::load("15cubes");
    for o in s.objects().iter().filter(|o| o.name.starts_with("cube")) {
        let low = o
            .face_ids()
            .flat_map(|f| s.face(f).vertices.clone())
            .map(|v| v.y)
            .fold(f64::INFINITY, f64::min);
        assert_eq!(low, 0.0, "{}", o.name);
    }
}
