//! An offscreen frame on the software adapter: the pixels in a cube's penumbra and in the
//! open are in the ratio of `E*` at those points (within 5 %).

mod common;

use bevy::camera::{Exposure, RenderTarget};
use bevy::prelude::*;
use bevy::render::view::{DebandDither, Msaa, Tonemapping};
use bevy_shadow_dm::offscreen;
use common::*;
use glam::DVec3;
use shadow_dm::{ExactReference, FaceId, SamplePoint};

#[test]
fn penumbra_and_open_pixels_are_in_the_ratio_of_e_star() {
    let mut app = app(true, in_frame());
    let target = offscreen::target(&mut app, 256, 256);
    room(&mut app, Vec3::ZERO);
    app.insert_resource(GlobalAmbientLight {
        brightness: 0.0,
        ..default()
    });
    let cam = app
        .world_mut()
        .spawn((
            Camera3d::default(),
            RenderTarget::Image(target.clone().into()),
            Transform::from_xyz(0.0, 8.0, 0.0).looking_at(Vec3::ZERO, Vec3::NEG_Z),
            Tonemapping::None,
            DebandDither::Disabled,
            Msaa::Off,
        ))
        .id();
    app.finish();
    app.cleanup();
    app.update();

    let pen = DVec3::new(0.6, 0.0, 0.0);
    let open = DVec3::new(1.6, 0.0, 1.6);
    let floor = floor(shadow_world(&app));
    let exact = exact_at(&app, floor, &[pen, open]);
    let ratio_exact = exact[0] / exact[1];
    assert!(
        (0.15..0.85).contains(&ratio_exact),
        "a point in the penumbra: E* {} of the open's {}",
        exact[0],
        exact[1]
    );
    // Exposure for the open floor (albedo 0.8) at about 0.6: a E / π / (1.2 · 2^ev100).
    let ev100 = (0.8 * exact[1] / std::f64::consts::PI / (1.2 * 0.6)).log2() as f32;
    app.world_mut().entity_mut(cam).insert(Exposure { ev100 });
    let frame = offscreen::read_back(&mut app, &target).expect("a frame");
    let ((p_pen, q_pen), (p_open, q_open)) = (
        pixel(&mut app, cam, &frame, pen),
        pixel(&mut app, cam, &frame, open),
    );
    let e = exact_at(&app, floor, &[q_pen, q_open]);
    assert!(
        p_open > 0.3 && p_open < 0.95,
        "the open floor is exposed: {p_open}"
    );
    let (ratio, ratio_exact) = (p_pen / p_open, e[0] / e[1]);
    eprintln!("penumbra / open: pixels {p_pen:.4} / {p_open:.4} = {ratio:.4}, E* {ratio_exact:.4}");
    assert!(
        (ratio / ratio_exact - 1.0).abs() < 0.05,
        "pixels {p_pen:.4} / {p_open:.4} = {ratio:.4}, E* {ratio_exact:.4}"
    );
    if let Ok(dir) = std::env::var("BEVY_SHADOW_DM_FRAME") {
        frame
            .write_png(&std::path::Path::new(&dir).join("offscreen_test.png"))
            .expect("written");
    }

    // Bevy's other lights shade these surfaces as Bevy shades them: a point light above
    // brightens both pixels.
    app.world_mut().spawn((
        PointLight {
            intensity: 400.0 * 2f32.powf(ev100),
            range: 50.0,
            ..default()
        },
        Transform::from_xyz(1.0, 4.0, 1.0),
    ));
    let lit = offscreen::read_back(&mut app, &target).expect("a frame");
    let (pen2, open2) = (
        pixel(&mut app, cam, &lit, pen).0,
        pixel(&mut app, cam, &lit, open).0,
    );
    eprintln!("with a point light: {p_pen:.4} -> {pen2:.4}, {p_open:.4} -> {open2:.4}");
    assert!(
        pen2 > p_pen + 0.02 && open2 > p_open + 0.02,
        "a point light adds to both: {p_pen:.4} -> {pen2:.4}, {p_open:.4} -> {open2:.4}"
    );
}

/// The linear red of the pixel holding `p`, and the floor point at its centre (MSAA off: what
/// the pixel shows is the mesh there).
fn pixel(app: &mut App, cam: Entity, frame: &offscreen::Frame, p: DVec3) -> (f64, DVec3) {
    let world = app.world_mut();
    let mut q = world.query::<(&Camera, &GlobalTransform)>();
    let (c, g) = q.get(world, cam).expect("the camera");
    let v = c
        .world_to_viewport(g, Vec3::new(p.x as f32, p.y as f32, p.z as f32))
        .expect("in view");
    let (x, y) = (v.x.floor(), v.y.floor());
    let ray = c
        .viewport_to_world(g, Vec2::new(x + 0.5, y + 0.5))
        .expect("a ray");
    let t = -ray.origin.y / ray.direction.y;
    let hit = ray.origin + ray.direction * t;
    let value = frame.linear(x as u32, y as u32, 0);
    (value, DVec3::new(hit.x as f64, 0.0, hit.z as f64))
}

/// `E*` at floor points `ps`.
fn exact_at(app: &App, floor: FaceId, ps: &[DVec3]) -> Vec<f64> {
    let sw = shadow_world(app);
    let points: Vec<SamplePoint> = ps
        .iter()
        .map(|&p| SamplePoint {
            face: Some(floor),
            position: p,
            normal: DVec3::Y,
        })
        .collect();
    ExactReference::new(&sw.scene).irradiance_many(&points)
}
