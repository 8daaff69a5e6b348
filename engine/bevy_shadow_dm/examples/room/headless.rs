//! The room without a window: cube3 dragged along a fixed path, released, the last frame
//! read back and written as a PNG, and a report.

use std::path::Path;

use bevy::camera::RenderTarget;
use bevy::prelude::*;
use bevy::window::ExitCondition;
use bevy::winit::WinitPlugin;
use bevy_shadow_dm::{Dragging, ShadowDm, ShadowDmPlugin, ShadowDmStats, offscreen};

use crate::scene;

const W: u32 = 640;
const H: u32 = 384;

/// The app, rendering to an image; returns it and the image.
fn app() -> (App, Handle<Image>) {
    let mut app = App::new();
    app.add_plugins((
        DefaultPlugins
            .set(WindowPlugin {
                primary_window: None,
                exit_condition: ExitCondition::DontExit,
                ..default()
            })
            .disable::<WinitPlugin>()
            .disable::<bevy::render::pipelined_rendering::PipelinedRenderingPlugin>(),
        ShadowDmPlugin,
    ));
    let target = offscreen::target(&mut app, W, H);
    let t = target.clone();
    app.add_systems(
        Startup,
        move |mut c: Commands,
              mut m: ResMut<Assets<Mesh>>,
              mut s: ResMut<Assets<StandardMaterial>>| {
            let cam = scene::spawn(&mut c, &mut m, &mut s);
            c.entity(cam).insert(RenderTarget::Image(t.clone().into()));
        },
    );
    app.finish();
    app.cleanup();
    (app, target)
}

fn cube3(app: &mut App) -> Entity {
    let mut q = app.world_mut().query::<(Entity, &Name)>();
    q.iter(app.world())
        .find(|(_, n)| n.as_str() == "cube3")
        .map(|(e, _)| e)
        .expect("15cubes has cube3")
}

/// Runs the drag of `frames` frames and writes `out/frame.png` and `out/report.json`.
pub fn run(frames: u32, out: &Path) -> Result<(), String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let (mut app, target) = app();
    if !offscreen::settle(&mut app, 2000) {
        return Err("render pipelines still compiling after 2000 frames".into());
    }
    let cube = cube3(&mut app);
    let start = app
        .world()
        .get::<Transform>(cube)
        .expect("placed")
        .translation;
    app.world_mut().entity_mut(cube).insert(Dragging);
    let (mut times, mut lag_max) = (Vec::new(), 0);
    let mut during = None;
    for k in 1..=frames {
        // 1.2 m along x and back 0.6 m along z, over the drag.
        let s = k as f32 / frames as f32;
        let p = start + Vec3::new(1.2 * s, 0.0, -0.6 * (std::f32::consts::PI * s).sin());
        app.world_mut()
            .get_mut::<Transform>(cube)
            .expect("placed")
            .translation = p;
        app.update();
        let st = app.world().resource::<ShadowDmStats>();
        times.push(st.time.as_secs_f64() * 1e3);
        lag_max = lag_max.max(st.lag_frames);
        if k == frames / 2 {
            during = bevy_shadow_dm::score::accuracy(app.world(), 20_000, 7);
        }
        if k % 30 == 0 || k == frames {
            eprintln!(
                "room: drag frame {k}/{frames}, {:.2} ms",
                times[times.len() - 1]
            );
        }
    }
    app.world_mut().entity_mut(cube).remove::<Dragging>();
    // The release completes off the frame: frames until it is swapped in.
    let mut settle = 0;
    loop {
        app.update();
        settle += 1;
        let dm = app.world().resource::<ShadowDm>();
        let pending = dm.app().is_some_and(|a| {
            a.world
                .resource::<engine::prelude::ShadowFrame>()
                .pending
                .is_some()
        });
        if !pending || settle > 2000 {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    let score = bevy_shadow_dm::score::accuracy(app.world(), 20_000, 7)
        .ok_or("the plugin made no scene")?;
    eprintln!("room: released after {settle} frame(s); {score}");
    let frame = offscreen::read_back(&mut app, &target)?;
    let png = out.join("frame.png");
    frame.write_png(&png)?;
    let ms = engine::replay::Percentiles::of(&times);
    let st = app.world().resource::<ShadowDmStats>();
    let report = serde_json::json!({
        "scene": "15cubes",
        "dragged": "cube3",
        "frames": frames,
        "points": score.points,
        "rms_rel": score.rms_rel,
        "max_rel": score.max_rel,
        "leaks": score.leaks,
        "losses": score.losses,
        "during_drag": during.map(|d| serde_json::json!({
            "frame": frames / 2, "rms_rel": d.rms_rel, "max_rel": d.max_rel,
            "leaks": d.leaks, "losses": d.losses,
        })),
        "frame_ms": {"p50": ms.p50, "p99": ms.p99, "max": ms.max},
        "lag_frames_max": lag_max,
        "release_frames": settle,
        "vertices": st.vertices,
    });
    let path = out.join("report.json");
    std::fs::write(&path, serde_json::to_string_pretty(&report).expect("json"))
        .map_err(|e| format!("{}: {e}", path.display()))?;
    println!("{}", serde_json::to_string_pretty(&report).expect("json"));
    println!("wrote {} and {}", png.display(), path.display());
    Ok(())
}
