//! Scene generators: the paper's scenes (`15cubes`, `officeA`, `officeB`, `officecubes`), a
//! smaller-light variant, one with three lights, a Cornell-like room in millimetres, a furnished
//! interior (thin partitions, shelves, chairs), and the cube generator scaled to
//! about 1k, 10k and 100k polygons. Deterministic: the same name always gives the same scene.
//! `game gen-scenes` writes them all to `assets/scenes/`.

pub mod cases;
mod cornell;
mod cubes;
mod interior;
mod office;
mod parts;

use crate::scene_io::{GenScene, LoadError, LoadedScene, load_gltf_slice, scene_gltf_string};

pub use cubes::cubes;
pub use parts::{cuboid_faces, prism_faces, rect};

/// Names of all generated scenes, in catalogue order.
pub const SCENE_NAMES: &[&str] = &[
    "15cubes",
    "15cubes_small",
    "15cubes_lights",
    "officeA",
    "officeB",
    "officecubes",
    "cornell",
    "interior",
    "cubes_1k",
    "cubes_10k",
    "cubes_100k",
];

/// The generated scene of that name.
pub fn generate(name: &str) -> Option<GenScene> {
    Some(match name {
        "15cubes" => cubes(15, 1.0, 15),
        "15cubes_small" => cubes(15, 1.0 / 5f64.sqrt(), 15),
        "15cubes_lights" => cubes::with_lights(cubes(15, 1.0, 15)),
        "officeA" => office::office_a(),
        "officeB" => office::office_b(),
        "officecubes" => office::office_cubes(),
        "cornell" => cornell::cornell(),
        "interior" => interior::interior(),
        "cubes_1k" => cubes(166, 1.0, 1001),
        "cubes_10k" => cubes(1666, 1.0, 10001),
        "cubes_100k" => cubes(16666, 1.0, 100001),
        _ => return None,
    })
}

/// The built-in scene of that name, loaded exactly as its file under `assets/scenes/` would be
/// (written to glTF in memory and read back: same triangles, same merging), without the file.
pub fn load_builtin(name: &str) -> Option<Result<LoadedScene, LoadError>> {
    let scene = generate(name)?;
    let text = scene_gltf_string(&scene);
    Some(load_gltf_slice(
        text.as_bytes(),
        None,
        &format!("built-in {name}"),
    ))
}

impl GenScene {
    /// Number of faces (polygons) over all nodes, the light excluded, before merging.
    pub fn face_count(&self) -> usize {
        self.nodes
            .iter()
            .map(|n| self.meshes[n.mesh].faces.len())
            .sum()
    }
}

/// A crop of a big third-party model: the first objects of `desc` with at most
/// `max_object_faces` faces each, until they hold `faces` faces, under a square light over
/// them (its side a quarter of their box's diagonal, a quarter of the diagonal above the box),
/// as `game add-light` places one. What the tests and the Table 1 bench make of the Khronos
/// 2CylinderEngine.
pub fn crop_under_light(
    desc: shadow_dm::SceneDesc,
    faces: usize,
    max_object_faces: usize,
) -> shadow_dm::SceneDesc {
    use glam::DVec3;
    let mut objects = Vec::new();
    let mut n = 0;
    for o in desc.objects {
        if n >= faces {
            break;
        }
        if o.faces.len() <= max_object_faces {
            n += o.faces.len();
            objects.push(o);
        }
    }
    let pts = objects
        .iter()
        .flat_map(|o| o.faces.iter().flat_map(|f| f.vertices.iter()));
    let (lo, hi) = pts.fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(*v), hi.max(*v))
    });
    let (d, c) = ((hi - lo).length(), 0.5 * (lo + hi));
    let light = shadow_dm::LightDesc::rectangle(
        DVec3::new(c.x, hi.y + 0.25 * d, c.z),
        DVec3::X * 0.125 * d,
        DVec3::Z * 0.125 * d,
        1.0,
    );
    shadow_dm::SceneDesc {
        objects,
        lights: vec![light],
    }
}
