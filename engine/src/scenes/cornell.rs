//! A Cornell-like box in millimetres: the light is set into (coplanar with) the ceiling.

use glam::{DQuat, DVec3};
use shadow_dm::LightDesc;

use super::parts::{Builder, cuboid_faces, rect};
use crate::scene_io::GenScene;

/// The room (556 x 548.8 x 559 mm), two blocks, and a 130 x 105 mm light in the ceiling.
pub fn cornell() -> GenScene {
    let (w, h, d) = (556.0, 548.75, 559.0);
    let light = LightDesc::rectangle(
        DVec3::new(278.0, h, 279.5),
        DVec3::new(65.0, 0.0, 0.0),
        DVec3::new(0.0, 0.0, 52.5),
        5.0,
    );
    let mut b = Builder::new(light);
    let white = [0.73, 0.71, 0.68];
    let c = DVec3::new(0.5 * w, 0.5 * h, 0.5 * d);
    let (hx, hy, hz) = (
        DVec3::new(0.5 * w, 0.0, 0.0),
        DVec3::new(0.0, 0.5 * h, 0.0),
        DVec3::new(0.0, 0.0, 0.5 * d),
    );
    b.object("floor", vec![rect(c - hy, hz, hx)], white, true);
    b.object("ceiling", vec![rect(c + hy, hx, hz)], white, true);
    b.object("back_wall", vec![rect(c + hz, hy, hx)], white, true);
    b.object(
        "left_wall",
        vec![rect(c + hx, hz, hy)],
        [0.63, 0.065, 0.05],
        true,
    );
    b.object(
        "right_wall",
        vec![rect(c - hx, hy, hz)],
        [0.14, 0.45, 0.091],
        true,
    );
    let short = b.mesh(
        "short_block",
        cuboid_faces(DVec3::new(-82.5, 0.0, -82.5), DVec3::new(82.5, 165.0, 82.5)),
        white,
    );
    b.place_full(
        "short_block",
        short,
        DVec3::new(185.5, 0.0, 169.0),
        DQuat::from_rotation_y(-0.29),
        DVec3::ONE,
        false,
    );
    let tall = b.mesh(
        "tall_block",
        cuboid_faces(DVec3::new(-82.5, 0.0, -82.5), DVec3::new(82.5, 330.0, 82.5)),
        white,
    );
    b.place_full(
        "tall_block",
        tall,
        DVec3::new(368.5, 0.0, 351.0),
        DQuat::from_rotation_y(0.29),
        DVec3::ONE,
        false,
    );
    b.scene
}
