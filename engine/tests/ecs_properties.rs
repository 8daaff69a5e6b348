//! Property test (fixed seed): any sequence of moves, drags, releases, spawns and despawns sent
//! through the ECS leaves, once every drag is released, a mesh that passes its strict checks
//! and gives the irradiance a build from scratch of the same scene gives, whether the work that
//! does not fit in a frame runs in it or off it.

mod ecs_common;

use engine::prelude::*;
use glam::{DQuat, DVec3};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use shadow_dm::{DmOptions, LightDesc, ObjectDesc, Scene, SceneDesc};

/// A floor and a wall (static), three boxes and a card, under a rectangular light.
fn room() -> Scene {
    let v = DVec3::new;
    let desc = SceneDesc {
        objects: vec![
            ObjectDesc::quad(
                "floor",
                [
                    v(-3.0, 0.0, 3.0),
                    v(3.0, 0.0, 3.0),
                    v(3.0, 0.0, -3.0),
                    v(-3.0, 0.0, -3.0),
                ],
            )
            .fixed(),
            ObjectDesc::quad(
                "wall",
                [
                    v(-3.0, 0.0, -3.0),
                    v(3.0, 0.0, -3.0),
                    v(3.0, 2.5, -3.0),
                    v(-3.0, 2.5, -3.0),
                ],
            )
            .fixed(),
            ObjectDesc::cuboid("box0", v(-1.5, 0.0, -0.5), v(-0.7, 0.8, 0.3)),
            ObjectDesc::cuboid("box1", v(0.4, 0.0, 0.6), v(1.0, 0.5, 1.2)),
            ObjectDesc::cuboid("box2", v(0.2, 1.0, -1.2), v(0.7, 1.3, -0.7)),
            ObjectDesc::quad(
                "card",
                [
                    v(-0.6, 1.6, 0.4),
                    v(0.2, 1.6, 0.4),
                    v(0.2, 1.7, -0.4),
                    v(-0.6, 1.7, -0.4),
                ],
            ),
        ],
        lights: vec![LightDesc::rectangle(
            v(0.0, 2.5, 0.0),
            v(0.8, 0.0, 0.0),
            v(0.0, 0.0, 0.5),
            1.0,
        )],
    };
    Scene::try_new(&desc).unwrap()
}

#[derive(Clone, Debug)]
enum Op {
    /// Move object `i` (of the movable ones, wrapping) to an offset, turned about y.
    Move(usize, DVec3, f64),
    DragStart(usize),
    DragEnd(usize),
    /// A box at (x, z) of that size, floating at height y or on the floor.
    Spawn(f64, f64, f64, f64),
    Despawn(usize),
    /// Run a frame now (otherwise several operations share one).
    Frame,
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        4 => (0..8usize, -1.2..1.2f64, -0.3..0.6f64, -1.2..1.2f64, -0.6..0.6f64)
            .prop_map(|(i, x, y, z, yaw)| Op::Move(i, DVec3::new(x, y, z), yaw)),
        2 => (0..8usize).prop_map(Op::DragStart),
        2 => (0..8usize).prop_map(Op::DragEnd),
        1 => (-2.0..2.0f64, -2.0..2.0f64, 0.1..0.6f64, 0.0..1.5f64).prop_map(|(x, z, s, y)| Op::Spawn(x, y, z, s)),
        1 => (0..8usize).prop_map(Op::Despawn),
        3 => Just(Op::Frame),
    ]
}

fn movable(app: &mut ShadowApp) -> Vec<Entity> {
    let mut q = app
        .world
        .query_filtered::<Entity, (With<ShadowObject>, Without<Static>)>();
    let mut v: Vec<Entity> = q.iter(&app.world).collect();
    v.sort();
    v
}

/// Runs `ops` in a world whose work off the frame completes as `completion` says, releases
/// every drag, waits for what is pending, and checks the mesh against a rebuild.
/// With `drag_lag` above 0, drag frames are pipelined too.
fn run(ops: &[Op], completion: Completion, drag_lag: u32) -> Result<(), TestCaseError> {
    let mut app = ShadowApp::new(room(), DmOptions::unrefined().on_one_thread());
    app.world.insert_resource(
        ShadowBudget::new(2.0, completion)
            .unwrap()
            .with_drag_lag(drag_lag),
    );
    app.frame();
    let mut spawned = 0;
    for o in ops {
        let m = movable(&mut app);
        let pick = |i: usize| {
            if m.is_empty() {
                None
            } else {
                Some(m[i % m.len()])
            }
        };
        match *o {
            Op::Move(i, t, yaw) => {
                if let Some(e) = pick(i) {
                    let mut tr = app.world.get_mut::<Transform>(e).unwrap();
                    tr.translation = t;
                    tr.rotation = DQuat::from_rotation_y(yaw);
                }
            }
            Op::DragStart(i) => {
                if let Some(e) = pick(i) {
                    app.send(DragStart(e))
                }
            }
            Op::DragEnd(i) => {
                if let Some(e) = pick(i) {
                    app.send(DragEnd(e))
                }
            }
            Op::Spawn(x, y, z, s) => {
                spawned += 1;
                app.send(SpawnObject {
                    desc: ObjectDesc::cuboid(
                        format!("spawned{spawned}"),
                        DVec3::splat(-0.5 * s),
                        DVec3::splat(0.5 * s),
                    ),
                    transform: Transform::from_translation(DVec3::new(x, y + 0.5 * s, z)),
                });
            }
            Op::Despawn(i) => {
                if let Some(e) = pick(i) {
                    app.send(DespawnObject(e))
                }
            }
            Op::Frame => app.frame(),
        }
    }
    app.frame();
    let dragging: Vec<Entity> = {
        let mut q = app.world.query_filtered::<Entity, With<Dragging>>();
        q.iter(&app.world).collect()
    };
    for e in dragging {
        app.send(DragEnd(e));
    }
    app.frame();
    prop_assert!(
        app.world.resource::<ShadowFrame>().rejected.is_empty(),
        "{:?}",
        app.world.resource::<ShadowFrame>().rejected
    );
    app.complete_pending();

    let d = ecs_common::against_rebuild(&app, DmOptions::unrefined().on_one_thread(), 1500, 5);
    prop_assert_eq!(d.receivers.0, d.receivers.1);
    prop_assert!(
        d.worst <= 1e-12,
        "incremental and rebuilt meshes differ by {}",
        d.worst
    );
    prop_assert_eq!(d.cells.0, d.cells.1);
    let sw = app.world.resource::<ShadowWorld>();
    prop_assert!(sw.shadows_at.is_none(), "every shadow where its object is");
    // The buffers follow the mesh.
    let vb = app.world.resource::<VertexBuffers>();
    for r in sw.dm.receivers() {
        let now = engine::lit_mesh::receiver_mesh(&sw.scene, r);
        prop_assert!(vb.receivers[r.face().0 as usize].as_ref() == Some(&now));
    }
    Ok(())
}

proptest! {
    #![proptest_config(Config { cases: 24, rng_seed: RngSeed::Fixed(0xec5), failure_persistence: None, ..Config::default() })]

    /// In its frame, and off it (grabs' bases, releases: swapped in two frames later,
    /// cancelled by a newer update of the same object, taken first by any other), with drag
    /// frames in the frame and pipelined (swapped in one or three frames after they start,
    /// moves meanwhile coalesced, dropped at a release or a despawn).
    #[test]
    fn any_sequence_then_release_equals_a_rebuild(ops in prop::collection::vec(op(), 1..24)) {
        run(&ops, Completion::InFrame, 0)?;
        run(&ops, Completion::AfterFrames(2), 0)?;
        run(&ops, Completion::AfterFrames(2), 1)?;
        run(&ops, Completion::AfterFrames(2), 3)?;
    }
}
