//! The paper's office scenes: desks, a bookcase, a computer, a large polyhedral cursor, and
//! random cubes, in a room under a large ceiling light.

use glam::{DQuat, DVec2, DVec3};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use shadow_dm::LightDesc;

use super::parts::{Builder, cuboid_faces, prism_faces, q};
use crate::scene_io::GenScene;

const ROOM: f64 = 8.0;
const HEIGHT: f64 = 3.0;
const WOOD: [f64; 3] = [0.6, 0.42, 0.25];

fn v(x: f64, y: f64, z: f64) -> DVec3 {
    DVec3::new(x, y, z)
}

fn room() -> Builder {
    let light = LightDesc::rectangle(v(0.0, HEIGHT, 0.0), v(1.5, 0.0, 0.0), v(0.0, 0.0, 1.0), 1.0);
    let mut b = Builder::new(light);
    b.room(ROOM, HEIGHT);
    b
}

/// A desk: top slab on four legs (5 boxes, 30 faces), footprint centred at the origin.
fn desk_faces() -> Vec<Vec<DVec3>> {
    let (w, d, h, t, l) = (1.6, 0.8, 0.75, 0.04, 0.05);
    let mut f = cuboid_faces(v(-w / 2.0, h - t, -d / 2.0), v(w / 2.0, h, d / 2.0));
    for sx in [-1.0, 1.0] {
        for sz in [-1.0, 1.0] {
            let x = sx * (w / 2.0 - 0.04) - l / 2.0;
            let z = sz * (d / 2.0 - 0.04) - l / 2.0;
            f.extend(cuboid_faces(v(x, 0.0, z), v(x + l, h - t, z + l)));
        }
    }
    f
}

/// A bookcase, open towards +z: two sides, top, bottom, back and three shelves (8 boxes).
fn bookcase_faces() -> Vec<Vec<DVec3>> {
    let (w, d, h, t) = (1.0, 0.375, 1.875, 0.03125);
    let (x0, x1, z0, z1) = (-w / 2.0, w / 2.0, -d / 2.0, d / 2.0);
    let mut f = Vec::new();
    f.extend(cuboid_faces(v(x0, 0.0, z0), v(x0 + t, h, z1)));
    f.extend(cuboid_faces(v(x1 - t, 0.0, z0), v(x1, h, z1)));
    f.extend(cuboid_faces(v(x0 + t, h - t, z0), v(x1 - t, h, z1)));
    f.extend(cuboid_faces(v(x0 + t, 0.0, z0), v(x1 - t, 0.0625, z1)));
    f.extend(cuboid_faces(
        v(x0 + t, 0.0625, z0),
        v(x1 - t, h - t, z0 + 0.015625),
    ));
    for y in [0.5, 0.9375, 1.375] {
        f.extend(cuboid_faces(
            v(x0 + t, y, z0 + 0.015625),
            v(x1 - t, y + t, z1),
        ));
    }
    f
}

/// A computer: monitor on a stand and base, and a keyboard (4 boxes).
fn computer_faces() -> Vec<Vec<DVec3>> {
    let mut f = Vec::new();
    f.extend(cuboid_faces(
        v(-0.25, 0.125, -0.03125),
        v(0.25, 0.453125, 0.0),
    ));
    f.extend(cuboid_faces(
        v(-0.03125, 0.015625, -0.0625),
        v(0.03125, 0.125, -0.03125),
    ));
    f.extend(cuboid_faces(
        v(-0.125, 0.0, -0.15625),
        v(0.125, 0.015625, 0.0),
    ));
    f.extend(cuboid_faces(
        v(-0.21875, 0.0, 0.125),
        v(0.21875, 0.015625, 0.28125),
    ));
    f
}

/// A large 3-D arrow cursor: a triangular prism head on a box shaft.
fn cursor_faces() -> Vec<Vec<DVec3>> {
    let head = [
        DVec2::new(-0.2, 0.0),
        DVec2::new(0.2, 0.0),
        DVec2::new(0.0, 0.375),
    ];
    let mut f = prism_faces(&head, -0.046875, 0.046875);
    f.extend(cuboid_faces(
        v(-0.0625, -0.375, -0.046875),
        v(0.0625, 0.0, 0.046875),
    ));
    f
}

/// A drawer unit (one box).
fn drawers_faces() -> Vec<Vec<DVec3>> {
    cuboid_faces(v(-0.1875, 0.0, -0.25), v(0.1875, 0.625, 0.25))
}

/// officeA: desk, bookcase, computer and a large polyhedral cursor.
pub fn office_a() -> GenScene {
    let mut b = room();
    let desk = b.mesh("desk", desk_faces(), WOOD);
    b.place("desk", desk, v(0.0, 0.0, -1.0), 0.0, false);
    let pc = b.mesh("computer", computer_faces(), [0.2, 0.2, 0.22]);
    b.place("computer", pc, v(0.125, 0.75, -1.125), 0.0, false);
    let bc = b.mesh("bookcase", bookcase_faces(), WOOD);
    b.place(
        "bookcase",
        bc,
        v(-3.8125, 0.0, -1.0),
        std::f64::consts::FRAC_PI_2,
        false,
    );
    let cur = b.mesh("cursor", cursor_faces(), [0.9, 0.9, 0.95]);
    b.place_full(
        "cursor",
        cur,
        v(0.75, 1.625, 0.25),
        DQuat::from_euler(glam::EulerRot::YXZ, 0.6, -0.9, 0.4),
        DVec3::splat(1.5),
        false,
    );
    b.scene
}

/// officeB: two desks, one raised above the floor, a bookcase.
pub fn office_b() -> GenScene {
    let mut b = room();
    let desk = b.mesh("desk", desk_faces(), WOOD);
    b.place("desk1", desk, v(-1.0, 0.0, -1.25), 0.0, false);
    b.place("desk2", desk, v(1.25, 0.5, 0.5), 0.3, false);
    let dr = b.mesh("drawers", drawers_faces(), [0.5, 0.5, 0.55]);
    b.place("drawers1", dr, v(-0.375, 0.0, -1.25), 0.0, false);
    b.place("drawers2", dr, v(-2.5, 0.0, 0.75), 0.0, false);
    let lamp = b.mesh(
        "box",
        cuboid_faces(v(-0.125, 0.0, -0.125), v(0.125, 0.3125, 0.125)),
        [0.7, 0.3, 0.3],
    );
    b.place("box", lamp, v(1.25, 1.25, 0.5), 0.3, false);
    let bc = b.mesh("bookcase", bookcase_faces(), WOOD);
    b.place(
        "bookcase",
        bc,
        v(3.8125, 0.0, -0.5),
        -std::f64::consts::FRAC_PI_2,
        false,
    );
    b.scene
}

/// officecubes: three desks, a bookcase, drawers and six random cubes.
pub fn office_cubes() -> GenScene {
    let mut b = room();
    let desk = b.mesh("desk", desk_faces(), WOOD);
    b.place("desk1", desk, v(-2.0, 0.0, -2.25), 0.0, false);
    b.place("desk2", desk, v(0.5, 0.0, -2.25), 0.0, false);
    b.place(
        "desk3",
        desk,
        v(2.5, 0.0, 1.0),
        std::f64::consts::FRAC_PI_2,
        false,
    );
    let dr = b.mesh("drawers", drawers_faces(), [0.5, 0.5, 0.55]);
    b.place("drawers", dr, v(-0.75, 0.0, -2.25), 0.0, false);
    let bc = b.mesh("bookcase", bookcase_faces(), WOOD);
    b.place(
        "bookcase",
        bc,
        v(-3.8125, 0.0, 1.0),
        std::f64::consts::FRAC_PI_2,
        false,
    );
    let cube = b.mesh(
        "cube",
        cuboid_faces(DVec3::splat(-0.5), DVec3::splat(0.5)),
        [0.8, 0.55, 0.3],
    );
    let mut rng = Pcg64::seed_from_u64(184);
    let mut placed = 0;
    // Free area: x in [-3, 1.5], z in [-1, 3.5], away from the furniture.
    let mut spots: Vec<(f64, f64, f64)> = Vec::new();
    while placed < 6 {
        let s = q(rng.random_range(0.25..0.6));
        let x = q(rng.random_range(-3.0..1.5));
        let z = q(rng.random_range(-1.0..3.5));
        if spots
            .iter()
            .any(|&(px, pz, ps)| (px - x).hypot(pz - z) < 0.75 * (s + ps) + 0.1)
        {
            continue;
        }
        spots.push((x, z, s));
        placed += 1;
        let yaw = rng.random_range(0.0..std::f64::consts::FRAC_PI_2);
        b.place_full(
            &format!("cube{placed}"),
            cube,
            v(x, 0.5 * s, z),
            DQuat::from_rotation_y(yaw),
            DVec3::splat(s),
            false,
        );
    }
    b.scene
}
