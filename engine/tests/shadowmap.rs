//! The shadow-map peer method (PCF, PCSS) on a plate over a floor under a square light:
//! dark under the plate's middle, lit far from it, soft in between with PCSS.
//! Skips, saying so in one line, where no adapter can render the maps (Mesa's GL driver cannot
//! render into `R32Float`).

mod common;

use common::shadow_map_gpu;
use engine::render::{ShadowFilter, ShadowMap};
use glam::DVec3;
use shadow_dm::{ExactReference, LightDesc, ObjectDesc, Scene, SceneDesc};

fn quad(name: &str, y: f64, h: f64) -> ObjectDesc {
    ObjectDesc::quad(
        name,
        [
            DVec3::new(-h, y, h),
            DVec3::new(h, y, h),
            DVec3::new(h, y, -h),
            DVec3::new(-h, y, -h),
        ],
    )
}

/// A 0.5 m square light at height 2 over `x`.
fn square_light(x: f64, radiance: f64) -> LightDesc {
    LightDesc::rectangle(
        DVec3::new(x, 2.0, 0.0),
        DVec3::new(0.25, 0.0, 0.0),
        DVec3::new(0.0, 0.0, 0.25),
        radiance,
    )
}

fn plate_scene() -> Scene {
    Scene::try_new(&SceneDesc {
        objects: vec![quad("floor", 0.0, 4.0), quad("plate", 1.0, 0.5)],
        lights: vec![square_light(0.0, 1.0)],
    })
    .unwrap()
}

#[test]
fn pcf_and_pcss_see_the_umbra_the_lit_floor_and_a_penumbra() {
    let Some(gpu) = shadow_map_gpu("pcf_and_pcss_see_the_umbra_the_lit_floor_and_a_penumbra")
    else {
        return;
    };
    let scene = plate_scene();
    let map = ShadowMap::render(&gpu, &scene, 512).unwrap();
    let n = DVec3::Y;
    for filter in [ShadowFilter::Pcf { radius: 1 }, ShadowFilter::Pcss] {
        assert_eq!(map.visibility(DVec3::ZERO, n, filter), 0.0, "{filter:?}");
        assert_eq!(map.visibility(DVec3::new(3.0, 0.0, 3.0), n, filter), 1.0);
        // The plate itself is lit (its top faces the light).
        assert_eq!(map.visibility(DVec3::new(0.2, 1.0, 0.1), n, filter), 1.0);
    }
    // The penumbra of the plate's edge x = 0.5 on the floor is centred on x = 1 (the plate
    // halfway between floor and light); there the exact visibility is about one half (not quite: the cosines weigh the near half of the light more).
    let x = DVec3::new(1.0, 0.0, 0.0);
    let reference = ExactReference::new(&scene);
    let exact = reference.irradiance(x, n) / reference.unoccluded(x, n);
    assert!((exact - 0.5).abs() < 0.1, "{exact}");
    let soft = map.visibility(x, n, ShadowFilter::Pcss);
    assert!((soft - exact).abs() < 0.25, "PCSS {soft} vs exact {exact}");
    // Unfiltered, the map is a point light's: the shadow edge seen from the centre lands at
    // x = 1, dark just inside and lit just outside.
    let hard = |x: f64| map.visibility(DVec3::new(x, 0.0, 0.0), n, ShadowFilter::Pcf { radius: 0 });
    assert_eq!((hard(0.95), hard(1.05)), (0.0, 1.0));
}

#[test]
fn a_wall_beside_the_light_is_in_the_cube_of_maps() {
    let Some(gpu) = shadow_map_gpu("a_wall_beside_the_light_is_in_the_cube_of_maps") else {
        return;
    };
    // A wall at x = 3 reaching up to the light's plane, and a plate hanging between it and
    // the light: the wall's shadowed spot right under the light's height is found (a single
    // map looking down would not cover it).
    let wall = ObjectDesc::quad(
        "wall",
        [
            DVec3::new(3.0, 0.0, -3.0),
            DVec3::new(3.0, 0.0, 3.0),
            DVec3::new(3.0, 2.0, 3.0),
            DVec3::new(3.0, 2.0, -3.0),
        ],
    );
    let card = ObjectDesc::quad(
        "card",
        [
            DVec3::new(1.5, 1.0, -0.5),
            DVec3::new(1.5, 1.0, 0.5),
            DVec3::new(1.5, 2.5, 0.5),
            DVec3::new(1.5, 2.5, -0.5),
        ],
    );
    let scene = Scene::try_new(&SceneDesc {
        objects: vec![quad("floor", 0.0, 4.0), wall, card],
        lights: vec![LightDesc::rectangle(
            DVec3::new(0.0, 2.0, 0.0),
            DVec3::new(0.1, 0.0, 0.0),
            DVec3::new(0.0, 0.0, 0.1),
            1.0,
        )],
    })
    .unwrap();
    let map = ShadowMap::render(&gpu, &scene, 256).unwrap();
    let n = -DVec3::X;
    let reference = ExactReference::new(&scene);
    // On the wall 0.4 below the light's plane, straight across from its centre: the card
    // hides it. Higher up beside it, out of the card's shadow: lit.
    let dark = DVec3::new(3.0, 1.6, 0.0);
    let lit = DVec3::new(3.0, 1.6, 2.5);
    assert_eq!(reference.irradiance(dark, n), 0.0);
    assert!(reference.irradiance(lit, n) > 0.0);
    for filter in [ShadowFilter::Pcf { radius: 1 }, ShadowFilter::Pcss] {
        assert_eq!(map.visibility(dark, n, filter), 0.0, "{filter:?}");
        assert_eq!(map.visibility(lit, n, filter), 1.0, "{filter:?}");
    }
}

#[test]
fn each_light_has_its_own_map() {
    let Some(gpu) = shadow_map_gpu("each_light_has_its_own_map") else {
        return;
    };
    // The plate's light, and a second one far to the side: under the plate's middle the
    // first is hidden and the second is not.
    let scene = Scene::try_new(&SceneDesc {
        objects: vec![quad("floor", 0.0, 4.0), quad("plate", 1.0, 0.5)],
        lights: vec![square_light(0.0, 1.0), square_light(3.0, 2.0)],
    })
    .unwrap();
    let (a, b) = (
        ShadowMap::render_light(&gpu, &scene, 0, 256).unwrap(),
        ShadowMap::render_light(&gpu, &scene, 1, 256).unwrap(),
    );
    let (x, n, f) = (DVec3::ZERO, DVec3::Y, ShadowFilter::Pcf { radius: 1 });
    assert_eq!(a.visibility(x, n, f), 0.0);
    assert_eq!(b.visibility(x, n, f), 1.0);
    // Per light, the unoccluded parts sum to the whole.
    let reference = ExactReference::new(&scene);
    let parts = reference.unoccluded_by(0, x, n) + reference.unoccluded_by(1, x, n);
    assert!((parts - reference.unoccluded(x, n)).abs() <= 1e-12 * parts);
}
