//! `15cubes` in a Bevy app: exact soft shadows of its RectLight while you drag the cubes.
//!
//! `cargo run --release -p bevy_shadow_dm --example room --ignore-rust-version`: a window;
//! left-drag a cube to move it on its plane, right-drag to orbit, the wheel to zoom.
//!
//! `... --example room --ignore-rust-version -- --headless --frames N --out DIR`: no window
//! (offscreen, the software adapter where there is no GPU): cube3 dragged along a fixed path
//! for N frames and released; `DIR/frame.png` (the last frame) and `DIR/report.json` (the
//! irradiance handed to Bevy's meshes against `E*` at 20,000 points, the plugin's time a
//! frame, the vertices).

use std::path::PathBuf;

use bevy::prelude::*;
use bevy_shadow_dm::{Receiver, ShadowCaster, ShadowDmPlugin};
use clap::Parser;

mod headless;
mod scene;

/// The room example.
#[derive(Parser, Debug)]
struct Args {
    /// No window: drag cube3, release it, write the last frame and a report.
    #[arg(long)]
    headless: bool,
    /// Frames of drag (headless).
    #[arg(long, default_value_t = 120, value_parser = clap::value_parser!(u32).range(1..))]
    frames: u32,
    /// Where the headless run writes frame.png and report.json.
    #[arg(long, default_value = "room_out")]
    out: PathBuf,
}

fn main() {
    let args = Args::parse();
    if args.headless {
        if let Err(e) = headless::run(args.frames, &args.out) {
            eprintln!("room: {e}");
            std::process::exit(1);
        }
        return;
    }
    App::new()
        .add_plugins((
            DefaultPlugins.set(WindowPlugin {
                primary_window: Some(Window {
                    title: "bevy_shadow_dm: 15cubes".into(),
                    ..default()
                }),
                ..default()
            }),
            MeshPickingPlugin,
            ShadowDmPlugin,
        ))
        .init_resource::<Grab>()
        .add_systems(
            Startup,
            |mut c: Commands,
             mut m: ResMut<Assets<Mesh>>,
             mut s: ResMut<Assets<StandardMaterial>>| {
                let cam = scene::spawn(&mut c, &mut m, &mut s);
                c.entity(cam).insert(Orbit::default());
            },
        )
        .add_systems(Update, orbit)
        .add_observer(grab)
        .add_observer(drag)
        .add_observer(release)
        .run();
}

/// The cube being dragged, and the height of the plane it moves on.
#[derive(Resource, Default)]
struct Grab(Option<(Entity, f32, Vec3)>);

fn grab(
    ev: On<PointerDragStart>,
    receivers: Query<&Receiver>,
    casters: Query<&ShadowCaster>,
    mut grab: ResMut<Grab>,
    mut commands: Commands,
) {
    if ev.button != PointerButton::Primary {
        return;
    }
    let Ok(r) = receivers.get(ev.entity) else {
        return;
    };
    if casters.get(r.caster) != Ok(&ShadowCaster::Movable) {
        return;
    }
    let Some(p) = ev.hit.position else { return };
    grab.0 = Some((r.caster, p.y, p));
    commands.entity(r.caster).insert(bevy_shadow_dm::Dragging);
    info!("room: grabbed {}", r.caster);
}

fn drag(
    ev: On<PointerDrag>,
    mut grab: ResMut<Grab>,
    cams: Query<(&Camera, &GlobalTransform)>,
    mut transforms: Query<&mut Transform>,
) {
    let Some((caster, h, last)) = grab.0 else {
        return;
    };
    let Ok((cam, cam_t)) = cams.single() else {
        return;
    };
    let Ok(ray) = cam.viewport_to_world(cam_t, ev.pointer.position) else {
        return;
    };
    if ray.direction.y.abs() < 1e-6 {
        return;
    }
    let t = (h - ray.origin.y) / ray.direction.y;
    if t <= 0.0 {
        return;
    }
    let p = ray.origin + ray.direction * t;
    if let Ok(mut tr) = transforms.get_mut(caster) {
        tr.translation += p - last;
    }
    grab.0 = Some((caster, h, p));
}

fn release(ev: On<PointerDragEnd>, mut grab: ResMut<Grab>, mut commands: Commands) {
    if ev.button != PointerButton::Primary {
        return;
    }
    if let Some((caster, _, _)) = grab.0.take() {
        commands.entity(caster).remove::<bevy_shadow_dm::Dragging>();
        info!("room: released {caster}");
    }
}

/// An orbiting camera: its angles and distance about the room's centre.
#[derive(Component)]
struct Orbit {
    yaw: f32,
    pitch: f32,
    distance: f32,
}

impl Default for Orbit {
    fn default() -> Self {
        Orbit {
            yaw: 0.6,
            pitch: 0.8,
            distance: 11.0,
        }
    }
}

fn orbit(
    buttons: Res<ButtonInput<MouseButton>>,
    motion: Res<bevy::input::mouse::AccumulatedMouseMotion>,
    scroll: Res<bevy::input::mouse::AccumulatedMouseScroll>,
    mut cams: Query<(&mut Orbit, &mut Transform)>,
) {
    for (mut o, mut t) in &mut cams {
        if buttons.pressed(MouseButton::Right) {
            o.yaw -= motion.delta.x * 0.005;
            o.pitch = (o.pitch + motion.delta.y * 0.005).clamp(0.05, 1.5);
        }
        o.distance = (o.distance * (1.0 - 0.1 * scroll.delta.y)).clamp(2.0, 40.0);
        *t = scene::orbit_transform(o.yaw, o.pitch, o.distance);
    }
}
