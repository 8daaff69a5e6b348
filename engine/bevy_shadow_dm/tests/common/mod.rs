//! A headless Bevy app with the plugin, and a small room: a floor, a cube, a RectLight.

#![allow(dead_code)]

use bevy::prelude::*;
use bevy::render::RenderPlugin;
use bevy::render::settings::WgpuSettings;
use bevy::window::ExitCondition;
use bevy::winit::WinitPlugin;
use bevy_shadow_dm::{Receiver, ShadowDm, ShadowDmPlugin, ShadowDmSettings};
use engine::prelude::{ShadowBudget, VertexBuffers};

/// An app with the plugin and no window; without a GPU backend (`render`: false) the
/// plugin's systems run but nothing is drawn.
pub fn app(render: bool, settings: ShadowDmSettings) -> App {
    let mut app = App::new();
    let wgpu = if render {
        WgpuSettings::default()
    } else {
        WgpuSettings {
            backends: None,
            ..default()
        }
    };
    app.add_plugins(
        DefaultPlugins
            .set(WindowPlugin {
                primary_window: None,
                exit_condition: ExitCondition::DontExit,
                ..default()
            })
            .set(RenderPlugin {
                render_creation: wgpu.into(),
                ..default()
            })
            .disable::<WinitPlugin>()
            .disable::<bevy::render::pipelined_rendering::PipelinedRenderingPlugin>()
            .disable::<bevy::log::LogPlugin>(),
    )
    .insert_resource(settings)
    .add_plugins(ShadowDmPlugin);
    app
}

/// Every change complete in the frame that makes it.
pub fn in_frame() -> ShadowDmSettings {
    ShadowDmSettings {
        budget: ShadowBudget::default(),
        ..default()
    }
}

/// Spawns a 4 m floor (one face, at y = 0), a 1 m cube on it at `cube` and a 1 x 1 m RectLight 3 m up facing down;
/// returns (floor, cube, light).
pub fn room(app: &mut App, cube: Vec3) -> (Entity, Entity, Entity) {
    let world = app.world_mut();
    let floor_mesh = world
        .resource_mut::<Assets<Mesh>>()
        .add(Plane3d::default().mesh().size(4.0, 4.0));
    let cube_mesh = world
        .resource_mut::<Assets<Mesh>>()
        .add(Cuboid::new(1.0, 1.0, 1.0));
    let floor = world
        .spawn((
            Mesh3d(floor_mesh),
            Transform::IDENTITY,
            bevy_shadow_dm::ShadowCaster::Static,
        ))
        .id();
    let cube = world
        .spawn((
            Mesh3d(cube_mesh),
            Transform::from_translation(cube + Vec3::Y * 0.5),
            bevy_shadow_dm::ShadowCaster::Movable,
        ))
        .id();
    let light = world
        .spawn((
            RectLight {
                width: 1.0,
                height: 1.0,
                intensity: 1000.0,
                ..default()
            },
            Transform::from_xyz(0.0, 3.0, 0.0).looking_at(Vec3::ZERO, Vec3::Z),
        ))
        .id();
    (floor, cube, light)
}

/// Each receiver's irradiance in its Bevy mesh, and the engine's buffer of that face; and
/// the receivers' casters.
pub fn receivers(app: &mut App) -> Vec<(Receiver, Vec<f32>, Vec<f32>)> {
    let world = app.world_mut();
    let mut q = world.query::<(&Receiver, &Mesh3d)>();
    let found: Vec<(Receiver, Handle<Mesh>)> =
        q.iter(world).map(|(r, m)| (*r, m.0.clone())).collect();
    let meshes = world.resource::<Assets<Mesh>>();
    let dm = world.resource::<ShadowDm>();
    let buffers = dm
        .app()
        .expect("an engine")
        .world
        .resource::<VertexBuffers>();
    found
        .into_iter()
        .map(|(r, h)| {
            let mine = bevy_shadow_dm::irradiance(meshes.get(&h).expect("a mesh")).expect("E");
            let engine = buffers.face(r.face).expect("a buffer").irradiance.clone();
            (r, mine, engine)
        })
        .collect()
}

/// The engine's scene and mesh inside the plugin.
pub fn shadow_world(app: &App) -> &engine::prelude::ShadowWorld {
    let dm = app.world().resource::<ShadowDm>();
    dm.app()
        .expect("an engine")
        .world
        .resource::<engine::prelude::ShadowWorld>()
}

/// Moves entity `e` to `x` along the x axis.
pub fn set_x(app: &mut App, e: Entity, x: f32) {
    app.world_mut()
        .get_mut::<Transform>(e)
        .expect("a transform")
        .translation
        .x = x;
}

/// The floor (the face at y = 0 facing up).
pub fn floor(sw: &engine::prelude::ShadowWorld) -> shadow_dm::FaceId {
    sw.scene
        .receivers()
        .find(|&f| sw.scene.face(f).plane.normal.y > 0.9 && sw.scene.face(f).vertices[0].y == 0.0)
        .expect("the floor")
}

/// The engine's irradiance at `p` on the floor, as the mesh has it.
pub fn floor_irradiance(app: &App, p: glam::DVec3) -> f64 {
    let sw = shadow_world(app);
    let f = floor(sw);
    sw.dm.irradiance_at(f, p)
}
