//! A furnished interior of our own, shaped like the real ones that break meshers: thin
//! parallel partition walls with doorways, open shelves of thin boards, chairs (a seat, four
//! legs and a back each) around tables, under one ceiling panel.

use glam::DVec3;
use shadow_dm::LightDesc;

use super::parts::{Builder, cuboid_faces, q};
use crate::scene_io::GenScene;

const WOOD: [f64; 3] = [0.6, 0.42, 0.25];
const PAINT: [f64; 3] = [0.82, 0.8, 0.76];

fn v(x: f64, y: f64, z: f64) -> DVec3 {
    DVec3::new(q(x), q(y), q(z))
}

/// A chair facing +z: seat, four legs, a back (6 boxes), centred at the origin.
fn chair_faces() -> Vec<Vec<DVec3>> {
    let (w, h, t, l) = (0.4375, 0.4375, 0.03125, 0.03125);
    let s = w / 2.0;
    let mut f = cuboid_faces(v(-s, h - t, -s), v(s, h, s));
    for x in [-s, s - l] {
        for z in [-s, s - l] {
            f.extend(cuboid_faces(v(x, 0.0, z), v(x + l, h - t, z + l)));
        }
    }
    f.extend(cuboid_faces(v(-s, h, -s), v(s, h + 0.4375, -s + t)));
    f
}

/// A table: a top on four legs (5 boxes).
fn table_faces() -> Vec<Vec<DVec3>> {
    let (w, d, h, t, l) = (1.5, 0.875, 0.75, 0.03125, 0.0625);
    let (x, z) = (w / 2.0, d / 2.0);
    let mut f = cuboid_faces(v(-x, h - t, -z), v(x, h, z));
    for sx in [-x + 0.0625, x - 0.0625 - l] {
        for sz in [-z + 0.0625, z - 0.0625 - l] {
            f.extend(cuboid_faces(v(sx, 0.0, sz), v(sx + l, h - t, sz + l)));
        }
    }
    f
}

/// An open shelf unit, its boards along x: two sides and six thin boards (8 boxes).
fn shelf_faces() -> Vec<Vec<DVec3>> {
    let (w, d, h, t) = (1.25, 0.3125, 2.0, 0.025);
    let (x, z) = (w / 2.0, d / 2.0);
    let mut f = cuboid_faces(v(-x, 0.0, -z), v(-x + t, h, z));
    f.extend(cuboid_faces(v(x - t, 0.0, -z), v(x, h, z)));
    for k in 0..6 {
        let y = 0.0625 + k as f64 * 0.375;
        f.extend(cuboid_faces(v(-x + t, y, -z), v(x - t, y + t, z)));
    }
    f
}

/// `interior`: a 9 m x 9 m room, 2.75 m high, cut by three thin partitions (10 cm, each with a
/// doorway), four shelf units against them, three tables with four chairs each; one
/// 1.5 m x 1 m ceiling panel: 25 objects, 741 faces (1,506 triangles).
pub fn interior() -> GenScene {
    let h = 2.75;
    let light = LightDesc::rectangle(v(0.0, h, 0.0), v(0.75, 0.0, 0.0), v(0.0, 0.0, 0.5), 1.0);
    let mut b = Builder::new(light);
    b.room(9.0, h);
    // Partitions along z at three x positions, each two panels around a 1 m doorway.
    for (i, x) in [-2.5, 0.75, 3.0].into_iter().enumerate() {
        let door = -1.5 + i as f64 * 1.25;
        let mut f = cuboid_faces(v(x - 0.05, 0.0, -4.5), v(x + 0.05, 2.375, door - 0.5));
        f.extend(cuboid_faces(
            v(x - 0.05, 0.0, door + 0.5),
            v(x + 0.05, 2.375, 4.5),
        ));
        b.object(&format!("partition{i}"), f, PAINT, true);
    }
    let shelf = b.mesh("shelf", shelf_faces(), WOOD);
    for (i, (x, z)) in [(-2.25, 2.5), (1.0, -3.0), (2.75, 1.5), (-3.75, -2.5)]
        .into_iter()
        .enumerate()
    {
        let yaw = if x > 0.0 { -1.0 } else { 1.0 } * std::f64::consts::FRAC_PI_2;
        b.place(&format!("shelf{i}"), shelf, v(x, 0.0, z), yaw, false);
    }
    let table = b.mesh("table", table_faces(), WOOD);
    let chair = b.mesh("chair", chair_faces(), [0.35, 0.3, 0.28]);
    for (i, (x, z)) in [(-0.875, 0.5), (1.875, -1.0), (-3.5, 1.0)]
        .into_iter()
        .enumerate()
    {
        b.place(&format!("table{i}"), table, v(x, 0.0, z), 0.0, false);
        for (k, (dx, dz, yaw)) in [
            (-0.375, -0.75, 0.0),
            (0.375, -0.75, 0.0),
            (-0.375, 0.75, std::f64::consts::PI),
            (0.375, 0.75, std::f64::consts::PI),
        ]
        .into_iter()
        .enumerate()
        {
            let name = format!("chair{}", 4 * i + k);
            b.place(&name, chair, v(x + dx, 0.0, z + dz), yaw, false);
        }
    }
    b.scene
}
