//! An apartment block of our own, shaped like the exported ones that break meshers: a core
//! whose four facades carry, floor by floor and bay by bay, a pier, a sill and a lintel (each a
//! box resting on the wall and on the floor below's), balconies of a thin slab and three thin
//! railings on two facades, a parapet and rooftop units, on a ground plane three times its
//! width; the square light `game add-light` adds (a quarter of the box's diagonal wide and away)
//! over the roof or beside the +x facade.

use glam::DVec3;

use super::parts::{Builder, cuboid_faces, q, rect};
use super::{BoxSide, light_by_box};
use crate::scene_io::GenScene;

const CONCRETE: [f64; 3] = [0.72, 0.7, 0.66];
const TRIM: [f64; 3] = [0.85, 0.84, 0.8];
const RAIL: [f64; 3] = [0.3, 0.32, 0.35];

/// Storey height and bay width (m).
const STOREY: f64 = 3.0;
const BAY: f64 = 3.0;

/// One facade: boxes given in its own coordinates (`t` along it, `out` away from the wall,
/// `y` up) placed in the world.
struct Facade {
    /// Unit normal (out of the wall), horizontal.
    n: DVec3,
    /// Unit direction along the wall (`n` turned a quarter about +y).
    t: DVec3,
    /// Distance of the wall from the centre.
    half: f64,
}

impl Facade {
    fn boxed(&self, t: (f64, f64), out: (f64, f64), y: (f64, f64)) -> Vec<Vec<DVec3>> {
        let at = |t: f64, o: f64, y: f64| self.n * (self.half + o) + self.t * t + DVec3::Y * y;
        let (a, b) = (at(t.0, out.0, y.0), at(t.1, out.1, y.1));
        let (lo, hi) = (a.min(b), a.max(b));
        cuboid_faces(
            DVec3::new(q(lo.x), q(lo.y), q(lo.z)),
            DVec3::new(q(hi.x), q(hi.y), q(hi.z)),
        )
    }
}

/// `building_side` / `building_roof` at full size: 8 storeys of 11 bays a side, 20,186
/// triangles (9,627 faces once coplanar neighbours merge).
pub fn building(side: BoxSide) -> GenScene {
    building_sized(8, 11, side)
}

/// A block of `storeys` storeys and `bays` bays a side, lit from `side`.
pub fn building_sized(storeys: usize, bays: usize, side: BoxSide) -> GenScene {
    let w = bays as f64 * BAY;
    let h = storeys as f64 * STOREY;
    let (s, g) = (0.5 * w, 1.5 * w);
    // The light of `game add-light` for the building's box (ground excluded; balconies and the
    // parapet included).
    let reach = s + 1.3;
    let bounds = (
        DVec3::new(-reach, 0.0, -reach),
        DVec3::new(reach, h + 3.5, reach),
    );
    let mut b = Builder::new(light_by_box(bounds, side, 0.25, 0.25, 1.0));
    b.object(
        "ground",
        vec![rect(
            DVec3::ZERO,
            DVec3::new(0.0, 0.0, g),
            DVec3::new(g, 0.0, 0.0),
        )],
        [0.5, 0.52, 0.48],
        true,
    );
    b.object(
        "core",
        cuboid_faces(DVec3::new(-s, 0.0, -s), DVec3::new(s, h, s)),
        CONCRETE,
        true,
    );
    let facades = [
        ("east", DVec3::X, DVec3::NEG_Z),
        ("west", DVec3::NEG_X, DVec3::Z),
        ("south", DVec3::Z, DVec3::X),
        ("north", DVec3::NEG_Z, DVec3::NEG_X),
    ];
    for (name, n, t) in facades {
        let f = Facade { n, t, half: s };
        for k in 0..storeys {
            let y0 = k as f64 * STOREY;
            let mut trim = Vec::new();
            let mut balconies = Vec::new();
            for bay in 0..bays {
                let t0 = -s + bay as f64 * BAY;
                let (tw, te) = (t0 + 0.3, t0 + BAY);
                trim.extend(f.boxed((t0, tw), (0.0, 0.25), (y0, y0 + STOREY)));
                trim.extend(f.boxed((tw, te), (0.0, 0.1), (y0, y0 + 0.9)));
                trim.extend(f.boxed((tw, te), (0.0, 0.1), (y0 + 2.6, y0 + STOREY)));
                if k > 0 && matches!(name, "south" | "west") {
                    let (a, e) = (t0 + 0.45, t0 + 2.85);
                    let top = y0 + 1.1;
                    balconies.extend(f.boxed((a, e), (0.1, 1.3), (y0, y0 + 0.15)));
                    balconies.extend(f.boxed((a, e), (1.25, 1.3), (y0 + 0.15, top)));
                    balconies.extend(f.boxed((a, a + 0.05), (0.1, 1.25), (y0 + 0.15, top)));
                    balconies.extend(f.boxed((e - 0.05, e), (0.1, 1.25), (y0 + 0.15, top)));
                }
            }
            b.object(&format!("{name}_trim{k}"), trim, TRIM, true);
            if !balconies.is_empty() {
                b.object(&format!("{name}_balconies{k}"), balconies, RAIL, true);
            }
        }
    }
    // A parapet of four walls on the roof's rim, a stair house and four units.
    let mut roof = Vec::new();
    let (p, top) = (0.25, h + 1.0);
    roof.extend(cuboid_faces(
        DVec3::new(-s, h, -s),
        DVec3::new(s, top, -s + p),
    ));
    roof.extend(cuboid_faces(
        DVec3::new(-s, h, s - p),
        DVec3::new(s, top, s),
    ));
    roof.extend(cuboid_faces(
        DVec3::new(-s, h, -s + p),
        DVec3::new(-s + p, top, s - p),
    ));
    roof.extend(cuboid_faces(
        DVec3::new(s - p, h, -s + p),
        DVec3::new(s, top, s - p),
    ));
    b.object("parapet", roof, CONCRETE, true);
    b.object(
        "stair_house",
        cuboid_faces(
            DVec3::new(q(-0.2 * s), h, q(-0.1 * s)),
            DVec3::new(q(0.05 * s), h + 3.0, q(0.15 * s)),
        ),
        CONCRETE,
        true,
    );
    for (i, (x, z)) in [(0.4, 0.4), (0.55, 0.4), (0.4, -0.5), (-0.6, 0.5)]
        .into_iter()
        .enumerate()
    {
        let (x, z) = (q(x * s), q(z * s));
        b.object(
            &format!("unit{i}"),
            cuboid_faces(DVec3::new(x, h, z), DVec3::new(x + 1.5, h + 1.25, z + 1.0)),
            RAIL,
            false,
        );
    }
    b.scene
}
