//! The shadow-map peer method (PCF, PCSS) on a plate over a floor under a square light:
//! dark under the plate's middle, lit far from it, soft in between with PCSS.
//! Skips, saying so, only when there is no adapter at all.

mod common;

use common::gpu;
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

fn plate_scene() -> Scene {
    Scene::try_new(&SceneDesc {
        objects: vec![quad("floor", 0.0, 4.0), quad("plate", 1.0, 0.5)],
        light: Some(LightDesc::rectangle(
            DVec3::new(0.0, 2.0, 0.0),
            DVec3::new(0.25, 0.0, 0.0),
            DVec3::new(0.0, 0.0, 0.25),
            1.0,
        )),
    })
    .unwrap()
}

#[test]
fn pcf_and_pcss_see_the_umbra_the_lit_floor_and_a_penumbra() {
    let Some(gpu) = gpu() else { return };
    let scene = plate_scene();
    let map = ShadowMap::render(&gpu, &scene, 512).unwrap();
    assert!(map.render_ms > 0.0);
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
    let hard = map.visibility(x, n, ShadowFilter::Pcf { radius: 0 });
    assert!(hard == 0.0 || hard == 1.0);
}
