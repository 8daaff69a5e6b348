//! Scene generators: the paper's scenes (`15cubes`, `officeA`, `officeB`, `officecubes`), a
//! smaller-light variant, one with three lights, a Cornell-like room in millimetres, a furnished
//! interior (thin partitions, shelves, chairs), and the cube generator scaled to
//! about 1k, 10k and 100k polygons. Deterministic: the same name always gives the same scene.
//! `game gen-scenes` writes them all to `assets/scenes/`.

mod building;
pub mod cases;
mod cornell;
mod cubes;
mod interior;
mod office;
mod parts;

use crate::scene_io::{GenScene, LoadError, LoadedScene, load_gltf_slice, scene_gltf_string};

pub use building::building_sized;
pub use cubes::cubes;
pub use parts::{Builder, cuboid_faces, prism_faces, rect};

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
    "building_side",
    "building_roof",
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
        "building_side" => building::building(BoxSide::XPlus),
        "building_roof" => building::building(BoxSide::Top),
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

/// Where a light added to a scene goes, relative to its bounding box (glTF is y-up).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BoxSide {
    /// Over the box's top, facing down.
    Top,
    /// Beside the +x side, at half the box's height, facing -x.
    XPlus,
    /// Beside the -x side, facing +x.
    XMinus,
    /// Beside the +z side, facing -z.
    ZPlus,
    /// Beside the -z side, facing +z.
    ZMinus,
}

/// The bounding box of every object's faces, or none without faces.
pub fn desc_bounds(desc: &shadow_dm::SceneDesc) -> Option<(glam::DVec3, glam::DVec3)> {
    let mut it = desc
        .objects
        .iter()
        .flat_map(|o| o.faces.iter().flat_map(|f| f.vertices.iter().copied()));
    let first = it.next()?;
    Some(it.fold((first, first), |(lo, hi), v| (lo.min(v), hi.max(v))))
}

/// A square light of side `size` and radiance `radiance` for the box `lo..hi`, `distance`
/// away from it on `side`, emitting towards the box; `size` and `distance` are fractions of
/// the box's diagonal. What `game add-light` adds.
pub fn light_by_box(
    (lo, hi): (glam::DVec3, glam::DVec3),
    side: BoxSide,
    size: f64,
    distance: f64,
    radiance: f64,
) -> shadow_dm::LightDesc {
    use glam::DVec3;
    let diag = (hi - lo).length();
    let (half, gap) = (0.5 * size * diag, distance * diag);
    let c = 0.5 * (lo + hi);
    let (x, y, z) = (DVec3::X * half, DVec3::Y * half, DVec3::Z * half);
    // `rectangle` emits towards u x v.
    let (center, u, v) = match side {
        BoxSide::Top => (DVec3::new(c.x, hi.y + gap, c.z), x, z),
        BoxSide::XPlus => (DVec3::new(hi.x + gap, c.y, c.z), z, y),
        BoxSide::XMinus => (DVec3::new(lo.x - gap, c.y, c.z), y, z),
        BoxSide::ZPlus => (DVec3::new(c.x, c.y, hi.z + gap), y, x),
        BoxSide::ZMinus => (DVec3::new(c.x, c.y, lo.z - gap), x, y),
    };
    shadow_dm::LightDesc::rectangle(center, u, v, radiance)
}

/// A crop of a big third-party model: the first objects of `desc` with at most
/// `max_object_faces` faces each, until they hold `faces` faces, under the light
/// `game add-light` adds by default (over them, a quarter of their box's diagonal wide and
/// above). What the tests and the Table 1 bench make of the Khronos 2CylinderEngine.
pub fn crop_under_light(
    desc: shadow_dm::SceneDesc,
    faces: usize,
    max_object_faces: usize,
) -> shadow_dm::SceneDesc {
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
    let mut crop = shadow_dm::SceneDesc {
        objects,
        lights: Vec::new(),
    };
    if let Some(b) = desc_bounds(&crop) {
        crop.lights
            .push(light_by_box(b, BoxSide::Top, 0.25, 0.25, 1.0));
    }
    crop
}
