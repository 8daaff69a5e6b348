//! Our reconstructions of the scenes a three.js user exports (issue 15's house and condo: we
//! have no copy of the files): unit geometries placed by node transforms (a scaled box, a
//! plane turned flat, yawed chairs, all in `f32`), cylinders and cones of 16 segments as
//! three.js makes them (a cone's side triangles meet at the apex), and objects standing on,
//! against and into one another: a cone roof on a tower's top cap, a gable roof on a box, a
//! chimney through the roof, a tower sunk into the house's corner, a rug on the floor, books
//! stacked askew on a table, a vase on it. The light is the one `game add-light` adds.

use glam::{DQuat, DVec2, DVec3};
use shadow_dm::{DiscontinuityMesh, DmOptions, ExactReference, Scene, evaluate, sample_receivers};

use engine::scenes::BoxSide;

/// three.js's BoxGeometry(1, 1, 1): the unit box about the origin.
fn unit_box() -> Vec<Vec<DVec3>> {
    engine::scenes::cuboid_faces(DVec3::splat(-0.5), DVec3::splat(0.5))
}

/// three.js's CylinderGeometry(top, bottom, height, 16): about the y axis, centred; a radius
/// of 0 is a cone (its side triangles, no cap there).
fn cylinder(top: f64, bottom: f64, height: f64) -> Vec<Vec<DVec3>> {
    const SEGMENTS: usize = 16;
    let ring = |r: f64, y: f64| -> Vec<DVec3> {
        (0..SEGMENTS)
            .map(|k| {
                let t = std::f64::consts::TAU * k as f64 / SEGMENTS as f64;
                DVec3::new(r * t.sin(), y, r * t.cos())
            })
            .collect()
    };
    let (h, lo, hi) = (
        0.5 * height,
        ring(bottom, -0.5 * height),
        ring(top, 0.5 * height),
    );
    let mut faces = Vec::new();
    for k in 0..SEGMENTS {
        let j = (k + 1) % SEGMENTS;
        if top > 0.0 {
            faces.push(vec![lo[k], lo[j], hi[j], hi[k]]);
        } else {
            faces.push(vec![lo[k], lo[j], DVec3::new(0.0, h, 0.0)]);
        }
    }
    if top > 0.0 {
        faces.push(hi.clone());
    }
    if bottom > 0.0 {
        faces.push(lo.iter().rev().copied().collect());
    }
    faces
}

/// A gable roof of width 1 (x), depth 1 (z) and height 1 over y = 0 (a prism of a triangle).
fn gable() -> Vec<Vec<DVec3>> {
    let tri = [
        DVec2::new(-0.5, 0.0),
        DVec2::new(0.5, 0.0),
        DVec2::new(0.0, 1.0),
    ];
    // The prism runs along z; its triangle is in (x, y).
    engine::scenes::prism_faces(&tri, -0.5, 0.5)
        .into_iter()
        .map(|f| f.into_iter().map(|p| DVec3::new(p.x, p.y, p.z)).collect())
        .collect()
}

/// three.js's PlaneGeometry(1, 1): in (x, y), facing +z.
fn plane() -> Vec<Vec<DVec3>> {
    vec![vec![
        DVec3::new(-0.5, -0.5, 0.0),
        DVec3::new(0.5, -0.5, 0.0),
        DVec3::new(0.5, 0.5, 0.0),
        DVec3::new(-0.5, 0.5, 0.0),
    ]]
}

/// Meshes and nodes as a three.js scene graph holds them: a geometry per kind, placed by
/// translation, rotation and scale.
struct Graph {
    b: engine::scenes::Builder,
}

impl Graph {
    /// Without a light: [`Graph::load`] adds the one `game add-light` would.
    fn new() -> Graph {
        Graph {
            b: engine::scenes::Builder {
                scene: engine::scene_io::GenScene {
                    meshes: Vec::new(),
                    nodes: Vec::new(),
                    lights: Vec::new(),
                },
            },
        }
    }

    fn geometry(&mut self, name: &str, faces: Vec<Vec<DVec3>>) -> usize {
        self.b.mesh(name, faces, [0.8; 3])
    }

    fn add(&mut self, name: &str, mesh: usize, at: DVec3, rotation: DQuat, scale: DVec3) {
        self.b.place_full(name, mesh, at, rotation, scale, false);
    }

    /// A scaled unit box whose bottom stands at `base` (its centre over it).
    fn block(&mut self, name: &str, b: usize, base: DVec3, yaw: f64, size: DVec3) {
        let at = base + DVec3::new(0.0, 0.5 * size.y, 0.0);
        self.add(name, b, at, DQuat::from_rotation_y(yaw), size);
    }

    /// Through a glTF file, lit as `game add-light` lights it (over its box, or beside it).
    fn load(self, side: BoxSide) -> Scene {
        let text = engine::scene_io::scene_gltf_string(&self.b.scene);
        let unlit = engine::scene_io::load_gltf_slice(text.as_bytes(), None, "three.gltf");
        let mut desc = unlit.expect("loads").desc;
        let bounds = engine::scenes::desc_bounds(&desc).expect("has faces");
        desc.lights = vec![engine::scenes::light_by_box(bounds, side, 0.25, 0.25, 1.0)];
        Scene::try_new(&desc).expect("a valid scene")
    }
}

/// A house of a box, a gable roof with a chimney through it, a round tower sunk into its
/// corner under a cone roof wider than the tower, a door and windows on its walls, a porch and
/// a tree of stacked cones, on a ground plane turned flat.
fn house(side: BoxSide) -> Scene {
    let mut g = Graph::new();
    let (b, p, r) = (
        g.geometry("box", unit_box()),
        g.geometry("plane", plane()),
        g.geometry("roof", gable()),
    );
    let tower = g.geometry("tower", cylinder(1.5, 1.5, 9.0));
    let cone = g.geometry("cone", cylinder(0.0, 1.8, 3.0));
    let trunk = g.geometry("trunk", cylinder(0.25, 0.3, 2.0));
    let leaves = g.geometry("leaves", cylinder(0.0, 1.6, 2.5));
    let flat = DQuat::from_rotation_x(-std::f64::consts::FRAC_PI_2);
    g.add("ground", p, DVec3::ZERO, flat, DVec3::new(30.0, 30.0, 1.0));
    g.block("body", b, DVec3::ZERO, 0.0, DVec3::new(8.0, 5.0, 6.0));
    g.add(
        "roof",
        r,
        DVec3::new(0.0, 5.0, 0.0),
        DQuat::IDENTITY,
        DVec3::new(8.4, 2.5, 6.4),
    );
    g.block(
        "chimney",
        b,
        DVec3::new(2.0, 5.5, 1.0),
        0.0,
        DVec3::new(0.6, 2.5, 0.6),
    );
    g.add(
        "tower",
        tower,
        DVec3::new(4.0, 4.5, 3.0),
        DQuat::IDENTITY,
        DVec3::ONE,
    );
    g.add(
        "tower_roof",
        cone,
        DVec3::new(4.0, 10.5, 3.0),
        DQuat::IDENTITY,
        DVec3::ONE,
    );
    g.block(
        "door",
        b,
        DVec3::new(-2.0, 0.0, 3.05),
        0.0,
        DVec3::new(1.2, 2.2, 0.1),
    );
    for (k, x) in [-2.5, 0.5, 2.5].into_iter().enumerate() {
        g.block(
            &format!("window{k}"),
            b,
            DVec3::new(x, 2.8, 3.04),
            0.0,
            DVec3::new(1.0, 1.0, 0.08),
        );
    }
    g.block(
        "porch",
        b,
        DVec3::new(-2.0, 0.0, 4.0),
        0.0,
        DVec3::new(3.0, 0.2, 2.0),
    );
    g.block(
        "step",
        b,
        DVec3::new(-2.0, 0.2, 3.6),
        0.0,
        DVec3::new(1.6, 0.15, 1.0),
    );
    g.add(
        "trunk",
        trunk,
        DVec3::new(-7.0, 1.0, 5.0),
        DQuat::IDENTITY,
        DVec3::ONE,
    );
    g.add(
        "leaves_low",
        leaves,
        DVec3::new(-7.0, 2.8, 5.0),
        DQuat::IDENTITY,
        DVec3::ONE,
    );
    g.add(
        "leaves_high",
        leaves,
        DVec3::new(-7.0, 4.0, 5.0),
        DQuat::IDENTITY,
        DVec3::splat(0.8),
    );
    g.load(side)
}

/// The condo's plain boxes: name, where the bottom's centre stands, yaw, size.
const CONDO_BOXES: &[(&str, [f64; 3], f64, [f64; 3])] = &[
    ("wall_back", [0.0, 0.0, -3.1], 0.0, [8.4, 2.7, 0.2]),
    ("wall_left", [-4.1, 0.0, 0.0], 0.0, [0.2, 2.7, 6.0]),
    ("rug", [0.0, 0.0, 0.5], 0.3, [2.4, 0.01, 1.6]),
    ("sofa_base", [-2.6, 0.0, -2.4], 0.0, [2.2, 0.45, 0.9]),
    ("sofa_back", [-2.6, 0.3, -2.8], 0.0, [2.2, 0.6, 0.2]),
    ("sofa_arm_l", [-3.65, 0.0, -2.4], 0.0, [0.2, 0.65, 0.9]),
    ("sofa_arm_r", [-1.55, 0.0, -2.4], 0.0, [0.2, 0.65, 0.9]),
    ("shelf_l", [1.6, 0.0, -2.8], 0.0, [0.04, 1.8, 0.35]),
    ("shelf_r", [2.8, 0.0, -2.8], 0.0, [0.04, 1.8, 0.35]),
    ("bed", [2.6, 0.0, 1.2], 0.0, [1.6, 0.35, 2.1]),
    ("mattress", [2.6, 0.35, 1.2], 0.0, [1.5, 0.2, 2.0]),
];

/// A furnished room without a ceiling: walls of boxes, a table on four legs with a vase and
/// books stacked askew on it, four chairs yawed about it, a sofa of boxes sunk into one
/// another, a rug on the floor, a shelf with boxes on its boards, a bed with pillows, a lamp.
fn condo() -> Scene {
    condo_graph().load(BoxSide::Top)
}

fn condo_graph() -> Graph {
    let mut g = Graph::new();
    let (b, p) = (g.geometry("box", unit_box()), g.geometry("plane", plane()));
    let vase = g.geometry("vase", cylinder(0.08, 0.12, 0.3));
    let pole = g.geometry("pole", cylinder(0.02, 0.02, 1.5));
    let shade = g.geometry("shade", cylinder(0.15, 0.3, 0.3));
    let flat = DQuat::from_rotation_x(-std::f64::consts::FRAC_PI_2);
    g.add("floor", p, DVec3::ZERO, flat, DVec3::new(8.0, 6.0, 1.0));
    for &(name, base, yaw, size) in CONDO_BOXES {
        g.block(name, b, DVec3::from(base), yaw, DVec3::from(size));
    }
    let top = DVec3::new(0.0, 0.725, 0.5);
    g.block("table_top", b, top, 0.0, DVec3::new(1.6, 0.05, 0.9));
    for (k, (x, z)) in [(-0.7, 0.1), (0.7, 0.1), (-0.7, 0.9), (0.7, 0.9)]
        .into_iter()
        .enumerate()
    {
        g.block(
            &format!("leg{k}"),
            b,
            DVec3::new(x, 0.0, z),
            0.0,
            DVec3::new(0.05, 0.725, 0.05),
        );
    }
    let on_table = top.y + 0.05;
    g.add(
        "vase",
        vase,
        DVec3::new(0.4, on_table + 0.15, 0.4),
        DQuat::IDENTITY,
        DVec3::ONE,
    );
    for k in 0..3 {
        let y = on_table + 0.04 * k as f64;
        g.block(
            &format!("book{k}"),
            b,
            DVec3::new(-0.3, y, 0.6),
            0.2 * k as f64 - 0.2,
            DVec3::new(0.3, 0.04, 0.22),
        );
    }
    for (k, (x, z, yaw)) in [
        (-1.1, 0.5, 1.3),
        (1.1, 0.4, -1.7),
        (0.0, -0.3, 0.2),
        (-0.2, 1.3, 3.0),
    ]
    .into_iter()
    .enumerate()
    {
        let (base, q) = (DVec3::new(x, 0.0, z), DQuat::from_rotation_y(yaw));
        g.block(
            &format!("chair{k}_seat"),
            b,
            base + DVec3::Y * 0.42,
            yaw,
            DVec3::new(0.45, 0.05, 0.45),
        );
        g.block(
            &format!("chair{k}_back"),
            b,
            base + q * DVec3::new(0.0, 0.47, -0.2),
            yaw,
            DVec3::new(0.45, 0.5, 0.05),
        );
        for (i, (dx, dz)) in [(-0.2, -0.2), (0.2, -0.2), (-0.2, 0.2), (0.2, 0.2)]
            .into_iter()
            .enumerate()
        {
            g.block(
                &format!("chair{k}_leg{i}"),
                b,
                base + q * DVec3::new(dx, 0.0, dz),
                yaw,
                DVec3::new(0.04, 0.42, 0.04),
            );
        }
    }
    for k in 0..2 {
        let x = -3.1 + 1.0 * k as f64;
        g.block(
            &format!("cushion{k}"),
            b,
            DVec3::new(x, 0.45, -2.35),
            0.0,
            DVec3::new(0.95, 0.12, 0.75),
        );
    }
    for k in 0..4 {
        let y = 0.1 + 0.5 * k as f64;
        g.block(
            &format!("board{k}"),
            b,
            DVec3::new(2.2, y, -2.8),
            0.0,
            DVec3::new(1.16, 0.03, 0.35),
        );
        g.block(
            &format!("item{k}"),
            b,
            DVec3::new(1.9 + 0.15 * k as f64, y + 0.03, -2.8),
            0.1 * k as f64,
            DVec3::new(0.25, 0.2, 0.2),
        );
    }
    for k in 0..2 {
        g.block(
            &format!("pillow{k}"),
            b,
            DVec3::new(2.25 + 0.7 * k as f64, 0.55, 0.45),
            0.05,
            DVec3::new(0.55, 0.12, 0.35),
        );
    }
    g.add(
        "lamp_pole",
        pole,
        DVec3::new(-3.5, 0.75, 1.8),
        DQuat::IDENTITY,
        DVec3::ONE,
    );
    g.add(
        "lamp_shade",
        shade,
        DVec3::new(-3.5, 1.55, 1.8),
        DQuat::IDENTITY,
        DVec3::ONE,
    );
    g
}

/// The mesh against the exact reference over `points` points: (rms_rel, max_rel, leaks,
/// losses).
fn score(scene: &Scene, points: usize) -> (f64, f64, usize, usize) {
    let dm = DiscontinuityMesh::build(scene, DmOptions::default());
    for r in dm.receivers() {
        r.sanity_check();
    }
    let reference = ExactReference::new(scene);
    let points = sample_receivers(scene, points, 11);
    workspace_tests::guard("scene", &dm, &reference);
    let acc = evaluate(&reference, &points, |p| {
        dm.irradiance_at(p.face.unwrap(), p.position)
    });
    (acc.rms_rel, acc.max_rel, acc.leaks, acc.losses)
}

/// Issue 15's bar (rms_rel at most 0.5 %, no leaks, no losses) over `points` points, and a
/// largest error of at most `max_rel`.
fn check(name: &str, scene: &Scene, points: usize, max_rel: f64) {
    let (rms, max, leaks, losses) = score(scene, points);
    eprintln!(
        "{name}: rms_rel {:.3} %, max_rel {:.2} %, {leaks} leaks, {losses} losses",
        rms * 100.0,
        max * 100.0
    );
    assert!(rms <= 0.005, "{name}: rms_rel {rms}");
    assert!(max <= max_rel, "{name}: max_rel {max}");
    assert_eq!((leaks, losses), (0, 0), "{name}: leaks, losses");
}

#[test]
fn a_house_with_a_tower_under_the_light_of_add_light() {
    check("house, light over", &house(BoxSide::Top), 4000, 0.05);
}

#[test]
fn a_house_with_a_tower_lit_from_beside() {
    check("house, light beside", &house(BoxSide::XPlus), 4000, 0.05);
}

/// Before refinement took the penumbrae of low faces into account (see
/// `mesh::refine::penumbra_widths`), a shelf's boards 2.5 cm from the wall left a leak behind
/// them, and the floor along the rug's edges in the table's penumbra was off by up to 14.6 %
/// of the brightest point over these points (rms_rel 0.296 %).
#[test]
fn a_furnished_room_of_stacked_and_yawed_boxes() {
    check("condo", &condo(), 4000, 0.10);
}

/// The condo's floor, its rug (a centimetre thick, yawed) and its table top alone: along the
/// rug's edges, inside the table's penumbra, the rug's own penumbra is a few millimetres wide
/// and bounded in part by events with the table's edges that the mesh does not hold; cells
/// 6 cm wide (the floor's shortest edge before) missed it by up to 19.5 % of the brightest
/// point over these 20,000 points.
#[test]
fn a_thin_rug_in_a_tables_penumbra() {
    let mut g = condo_graph();
    g.b.scene
        .nodes
        .retain(|n| ["floor", "rug", "table_top"].contains(&n.name.as_str()));
    check("rug under a table", &g.load(BoxSide::Top), 20000, 0.03);
}
