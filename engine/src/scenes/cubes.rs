//! The cube generator: `n` randomly sized and turned cubes resting on the floor of a room under
//! a large rectangular ceiling light, as in the paper's `15 cubes`.
//!
//! For `n = 15` the room is 10 m square and 3 m high under a 4 m x 2.5 m light. Larger `n`
//! scale the room, its height and the light by `sqrt(n / 15)` while the cubes keep their size:
//! the density of cubes and the width of their penumbrae stay those of `15 cubes`, so the
//! scaled scenes measure growth, not a different kind of scene.

use glam::DVec3;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use shadow_dm::LightDesc;

use super::parts::{Builder, cuboid_faces, q};
use crate::scene_io::GenScene;

/// `n` cubes; `light_scale` scales the light's sides (1 / sqrt 5 gives a light with a fifth of
/// the area); `seed` fixes the placement.
pub fn cubes(n: usize, light_scale: f64, seed: u64) -> GenScene {
    let k = (n as f64 / 15.0).sqrt().max(1.0);
    let size = q(10.0 * k);
    let height = q(3.0 * k);
    let light = LightDesc::rectangle(
        DVec3::new(0.0, height, 0.0),
        DVec3::new(q(2.0 * k * light_scale), 0.0, 0.0),
        DVec3::new(0.0, 0.0, q(1.25 * k * light_scale)),
        1.0,
    );
    let mut b = Builder::new(light);
    b.room(size, height);
    let unit = b.mesh(
        "cube",
        cuboid_faces(DVec3::splat(-0.5), DVec3::splat(0.5)),
        [0.8, 0.55, 0.3],
    );
    // One cube per cell of a grid, in random cells: no two cubes overlap.
    let g = (n as f64).sqrt().ceil() as usize;
    let cell = size / g as f64;
    let mut cells: Vec<usize> = (0..g * g).collect();
    let mut rng = Pcg64::seed_from_u64(seed);
    cells.shuffle(&mut rng);
    for (i, &c) in cells.iter().take(n).enumerate() {
        let s = q(cell * rng.random_range(0.16..0.4));
        let r = 0.5 * s * std::f64::consts::SQRT_2;
        let free = 0.5 * cell - r;
        let cx = -0.5 * size + (c % g) as f64 * cell + 0.5 * cell;
        let cz = -0.5 * size + (c / g) as f64 * cell + 0.5 * cell;
        let at = DVec3::new(
            q(cx + rng.random_range(-free..free)),
            0.5 * s,
            q(cz + rng.random_range(-free..free)),
        );
        let yaw = rng.random_range(0.0..std::f64::consts::FRAC_PI_2);
        b.place_full(
            &format!("cube{}", i + 1),
            unit,
            at,
            glam::DQuat::from_rotation_y(yaw),
            DVec3::splat(s),
            false,
        );
    }
    b.scene
}

/// `15 cubes` lit by three lights instead of one: two 1.5 m x 1.25 m ceiling panels of
/// different radiance over either half of the room, set into the ceiling, and a small warm
/// lamp tilted towards one wall at 2 m: several lights that overlap on most of the floor.
pub fn with_lights(mut scene: GenScene) -> GenScene {
    let h = 3.0;
    let panel = |x: f64, radiance: f64| {
        LightDesc::rectangle(
            DVec3::new(x, h, -0.5),
            DVec3::new(0.75, 0.0, 0.0),
            DVec3::new(0.0, 0.0, 0.625),
            radiance,
        )
    };
    let (t, s) = (0.35f64, 0.25);
    let lamp = LightDesc {
        color: [1.0, 0.8, 0.6],
        ..LightDesc::rectangle(
            DVec3::new(1.5, 2.0, 2.5),
            DVec3::new(s, 0.0, 0.0),
            DVec3::new(0.0, s * t.sin(), s * t.cos()),
            4.0,
        )
    };
    scene.lights = vec![panel(-2.5, 1.0), panel(2.5, 0.6), lamp];
    scene
}
