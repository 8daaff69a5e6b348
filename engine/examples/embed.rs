//! The shadow system in your own bevy_ecs app: your world, your schedule, your systems; the
//! shadow system's resources and systems added to them. A system of ours drags a cube of the
//! built-in `15cubes` scene around a circle, releases it, then spawns a crate; a stand-in
//! renderer uploads only the vertex buffers that changed.
//!
//! `cargo run --release -p engine --example embed`

use engine::prelude::*;
use glam::{DQuat, DVec3};
use shadow_dm::{DmOptions, ObjectDesc, Scene};

/// How many frames the drag lasts.
#[derive(Resource)]
struct Script {
    frame: u32,
    drag_frames: u32,
}

/// What our stand-in renderer uploaded.
#[derive(Resource, Default)]
struct Uploads {
    buffers: usize,
    triangles: usize,
}

/// Our game logic: pick up cube3, carry it round a circle, put it down, drop in a crate.
fn script(
    mut s: ResMut<Script>,
    mut cubes: Query<(Entity, &ObjectName, &mut Transform)>,
    mut start: MessageWriter<DragStart>,
    mut end: MessageWriter<DragEnd>,
    mut spawn: MessageWriter<SpawnObject>,
) {
    let Some((cube, _, mut t)) = cubes.iter_mut().find(|(_, n, _)| n.0 == "cube3") else {
        return;
    };
    let k = s.frame;
    if k == 0 {
        start.write(DragStart(cube));
    }
    if k < s.drag_frames {
        let a = std::f64::consts::TAU * k as f64 / s.drag_frames as f64;
        t.translation = DVec3::new(0.6 * a.cos() - 0.6, 0.0, 0.6 * a.sin());
        t.rotation = DQuat::from_rotation_y(0.5 * a);
    } else if k == s.drag_frames {
        end.write(DragEnd(cube));
    } else if k == s.drag_frames + 1 {
        spawn.write(SpawnObject {
            desc: ObjectDesc::cuboid(
                "crate",
                DVec3::new(-0.3, 0.0, -0.3),
                DVec3::new(0.3, 0.4, 0.3),
            ),
            transform: Transform::from_translation(DVec3::new(1.0, 0.0, 1.0)),
        });
    }
    s.frame += 1;
}

/// A renderer would upload these to the GPU; we count them.
fn upload(mut buffers: ResMut<VertexBuffers>, mut uploads: ResMut<Uploads>) {
    for f in buffers.take_dirty() {
        uploads.buffers += 1;
        if let Some(m) = &buffers.receivers[f.0 as usize] {
            uploads.triangles += m.indices.len() / 3;
        }
    }
}

/// Runs the app for `drag_frames` frames of drag and a few more; returns the world.
pub fn run(drag_frames: u32) -> World {
    let loaded = engine::scenes::load_builtin("15cubes").unwrap().unwrap();
    let scene = Scene::try_new(&loaded.desc).unwrap();

    let mut world = World::new();
    add_shadow_resources(&mut world, scene, DmOptions::default());
    world.insert_resource(Script {
        frame: 0,
        drag_frames,
    });
    world.init_resource::<Uploads>();

    let mut frame = Schedule::default();
    frame.add_systems(script);
    let mut shadows = Schedule::default();
    add_shadow_systems(&mut shadows);
    add_buffer_systems(&mut shadows);
    shadows.add_systems(upload.after(ShadowSet::Buffers));

    for k in 0..drag_frames + 3 {
        frame.run(&mut world);
        shadows.run(&mut world);
        let f = world.resource::<ShadowFrame>();
        let ms = f
            .updates
            .iter()
            .map(|u| u.time.as_secs_f64() * 1e3)
            .fold(0.0, |a, b| a + b);
        if k % 8 == 0 || k >= drag_frames {
            println!(
                "frame {k:3}: {} update(s), {} receiver(s) changed, {} vertices lit, {ms:.2} ms{}",
                f.updates.len(),
                f.changed.len(),
                f.vertices_relit(),
                if f.rejected.is_empty() {
                    String::new()
                } else {
                    format!(", refused: {:?}", f.rejected)
                }
            );
        }
    }
    let u = world.resource::<Uploads>();
    println!(
        "uploaded {} buffers, {} triangles in all",
        u.buffers, u.triangles
    );
    world
}

#[allow(dead_code)]
fn main() {
    run(48);
}
