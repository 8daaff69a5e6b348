//! Work off the frame (the frame-budget issue): a release's full update and a light change's
//! rebuild run on a worker thread while the frames show the last complete mesh; swapped in
//! whole, they give the mesh of the same update done in its frame, bit for bit; a newer update
//! of the same thing cancels them, anything else takes their result first.

mod ecs_common;

use ecs_common::{assert_buffers_current, assert_equals_rebuild, frame, hash};
use engine::prelude::*;
use glam::DVec3;
use shadow_dm::{DmOptions, Scene};

/// Refined, as the viewer shows it (the refinement runs off the frame too), on one thread.
fn refined() -> DmOptions {
    DmOptions {
        parallel: false,
        ..Default::default()
    }
}

/// The same scene twice: its work done in the frame, and completed as `later` says.
fn pair(name: &str, later: Completion, opts: DmOptions) -> (ShadowApp, ShadowApp) {
    (app(name, Completion::InFrame, opts), app(name, later, opts))
}

fn app(name: &str, completion: Completion, opts: DmOptions) -> ShadowApp {
    let loaded = engine::scenes::load_builtin(name).unwrap().unwrap();
    let scene = Scene::try_new(&loaded.desc).unwrap();
    let mut app = ShadowApp::new(scene, opts);
    app.world
        .insert_resource(ShadowBudget::new(2.0, completion).unwrap());
    app.frame();
    app
}

/// Grabs `name` and drags it through `steps` small moves.
fn drag(app: &mut ShadowApp, name: &str, steps: usize) {
    let e = app.entity(name).unwrap();
    app.send(DragStart(e));
    app.frame();
    for k in 1..=steps {
        app.world.get_mut::<Transform>(e).unwrap().translation =
            DVec3::new(0.05 * k as f64, 0.0, -0.03 * k as f64);
        app.frame();
        assert!(frame(app).rejected.is_empty(), "{:?}", frame(app).rejected);
    }
}

fn release(app: &mut ShadowApp, name: &str) {
    let e = app.entity(name).unwrap();
    app.send(DragEnd(e));
    app.frame();
}

#[test]
fn a_release_off_the_frame_is_swapped_in_whole_and_equals_the_release_in_its_frame() {
    let (mut now, mut later) = pair("15cubes", Completion::AfterFrames(2), refined());
    for a in [&mut now, &mut later] {
        drag(a, "cube3", 3);
    }
    assert_eq!(hash(&now), hash(&later), "drag frames are the same");
    let dragged = hash(&later);
    later.world.resource_mut::<VertexBuffers>().take_dirty();
    release(&mut now, "cube3");
    release(&mut later, "cube3");
    assert!(
        frame(&now).pending.is_none(),
        "in its frame: nothing pending"
    );
    for k in 0..2 {
        let f = frame(&later);
        let p = f.pending.expect("the release is pending");
        assert!(p.receivers > 0, "it rebuilds the receivers the drag left");
        assert_eq!((p.frames, p.frames_left), (k, Some(2 - k)));
        assert!(f.changed.is_empty() && f.updates.is_empty());
        assert_eq!(hash(&later), dragged, "the last complete mesh stays");
        assert!(later.world.resource::<VertexBuffers>().dirty.is_empty());
        later.frame();
    }
    let f = frame(&later);
    assert!(f.pending.is_none());
    assert_eq!(f.completed.len(), 1);
    assert_eq!(f.completed[0].frames, 2);
    assert_eq!(f.updates.len(), 1);
    assert!(!f.changed.is_empty());
    assert_eq!(hash(&later), hash(&now), "bit for bit the release's mesh");
    assert_buffers_current(&later);
    assert_equals_rebuild(&later, refined());
}

#[test]
fn a_regrab_or_a_despawn_cancels_pending_work_and_another_object_takes_it_first() {
    let mut app = app(
        "15cubes",
        Completion::AfterFrames(3),
        DmOptions::unrefined().on_one_thread(),
    );
    // Grabbed again before the release completes: cancelled, the drag goes on.
    drag(&mut app, "cube3", 2);
    release(&mut app, "cube3");
    assert!(frame(&app).pending.is_some());
    drag(&mut app, "cube3", 2);
    // (the grab cancels it: the drag goes on from the bases it had)
    assert!(frame(&app).pending.is_none());
    release(&mut app, "cube3");
    app.complete_pending();
    assert_eq!(frame(&app).completed.len(), 1);
    assert_buffers_current(&app);
    assert_equals_rebuild(&app, DmOptions::unrefined().on_one_thread());

    // Another object moved while a release is pending: the release is swapped in first.
    drag(&mut app, "cube3", 1);
    release(&mut app, "cube3");
    let cube5 = app.entity("cube5").unwrap();
    app.world.get_mut::<Transform>(cube5).unwrap().translation = DVec3::new(-0.1, 0.0, 0.1);
    app.frame();
    let f = frame(&app);
    assert_eq!((f.completed.len(), f.cancelled), (1, 0));
    assert_eq!(f.updates.len(), 2, "the release, then the move");
    assert!(f.pending.is_none());
    assert_buffers_current(&app);
    assert_equals_rebuild(&app, DmOptions::unrefined().on_one_thread());

    // Despawned while its release is pending: cancelled, the despawn's update stands.
    drag(&mut app, "cube5", 1);
    release(&mut app, "cube5");
    let e = app.entity("cube5").unwrap();
    app.send(DespawnObject(e));
    app.frame();
    let f = frame(&app);
    assert_eq!((f.completed.len(), f.cancelled), (0, 1));
    assert!(app.entity("cube5").is_none());
    // The despawn itself runs off the frame, as any despawn does.
    assert!(matches!(
        f.pending.map(|p| p.kind),
        Some(engine::shadow::pending::PendingKind::SpawnDespawn {
            spawned: 0,
            despawned: 1
        })
    ));
    app.complete_pending();
    assert_buffers_current(&app);
    assert_equals_rebuild(&app, DmOptions::unrefined().on_one_thread());
}

#[test]
fn a_light_change_rebuilds_off_the_frame_and_a_newer_change_cancels_it() {
    let mut app = app(
        "15cubes",
        Completion::AfterFrames(2),
        DmOptions::unrefined().on_one_thread(),
    );
    let light = {
        let mut q = app.world.query_filtered::<Entity, With<AreaLight>>();
        q.single(&app.world).unwrap()
    };
    let before = hash(&app);
    for k in 1..=2 {
        let mut l = app.world.get_mut::<AreaLight>(light).unwrap();
        for v in &mut l.0.vertices {
            *v += DVec3::new(0.1 * k as f64, 0.0, 0.0);
        }
        app.frame();
        assert_eq!(
            frame(&app).cancelled,
            k - 1,
            "the second change cancels the first"
        );
        assert!(frame(&app).pending.is_some());
        assert_eq!(hash(&app), before);
    }
    app.frame();
    app.frame();
    let f = frame(&app);
    assert_eq!(f.completed.len(), 1);
    let n = app.world.resource::<ShadowWorld>().scene.objects().len();
    assert_eq!(f.moved.len(), n, "every object's faces are rewritten");
    assert_buffers_current(&app);
    assert_equals_rebuild(&app, DmOptions::unrefined().on_one_thread());
}

#[test]
fn when_done_work_is_swapped_in_once_the_worker_finishes() {
    let (mut now, mut later) = pair(
        "15cubes",
        Completion::WhenDone,
        DmOptions::unrefined().on_one_thread(),
    );
    for a in [&mut now, &mut later] {
        drag(a, "cube3", 2);
        release(a, "cube3");
    }
    let mut frames = 0;
    while frame(&later).pending.is_some() {
        std::thread::sleep(std::time::Duration::from_millis(5));
        later.frame();
        frames += 1;
        assert!(frames < 10_000, "the worker never finished");
    }
    assert_eq!(hash(&later), hash(&now));
    assert_buffers_current(&later);
}

#[test]
fn a_budget_that_is_not_a_positive_number_is_refused() {
    for ms in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = ShadowBudget::new(ms, Completion::WhenDone)
            .unwrap_err()
            .to_string();
        assert!(e.contains("above 0"), "{e}");
    }
    assert_eq!(ShadowBudget::default().frame_ms(), 2.0);
    let text = r#"Replay(scene: "15cubes", frames: 3, budget_ms: 0.0)"#;
    let e = engine::replay::Replay::parse(text, std::path::Path::new("x.ron")).unwrap_err();
    assert!(e.to_string().contains("budget_ms"), "{e}");
}

#[test]
fn a_grab_builds_the_drags_bases_off_the_frame_and_its_frames_are_the_same() {
    use engine::shadow::pending::PendingKind;
    let (mut now, mut later) = pair("officeA", Completion::AfterFrames(3), refined());
    let e = later.entity("cursor").unwrap();
    let id = later.world.get::<ShadowObject>(e).unwrap().0;
    let before = hash(&later);
    for a in [&mut now, &mut later] {
        a.send(DragStart(e));
        a.frame();
    }
    assert!(frame(&now).pending.is_none());
    let p = frame(&later).pending.expect("the bases are being built");
    assert_eq!(p.kind, PendingKind::Grab(id));
    assert!(frame(&later).changed.is_empty(), "nothing shown changes");
    later.world.resource_mut::<VertexBuffers>().take_dirty();
    for k in 1..=4 {
        for a in [&mut now, &mut later] {
            a.world.get_mut::<Transform>(e).unwrap().translation =
                DVec3::new(-0.1 * k as f64, 0.0, 0.05 * k as f64);
            a.frame();
        }
        let f = frame(&later);
        if k < 3 {
            // Its moves wait for the bases: the last complete mesh stays; only the cursor's
            // own faces are rewritten, placed where it is now, lit as the mesh has them.
            assert!(f.pending.is_some() && f.updates.is_empty(), "move {k}");
            assert_eq!(hash(&later), before, "move {k}");
            let own = faces_of(&mut later, "cursor");
            let mut vb = later.world.resource_mut::<VertexBuffers>();
            assert!(vb.take_dirty().iter().all(|f| own.contains(f)), "move {k}");
            assert_buffers_current(&later);
            continue;
        }
        // Three frames after the grab the bases are taken, and the drag frame is the one at
        // the cursor's place then, as in the frame; after, every frame is the same.
        assert_eq!(f.completed.len(), usize::from(k == 3), "move {k}");
        assert!(f.pending.is_none());
        assert_eq!(hash(&later), hash(&now), "move {k}: the same drag frame");
        assert_buffers_current(&later);
    }
    // Held still while the bases are built: they are swapped in when due, and its last
    // move's drag frame with them.
    for a in [&mut now, &mut later] {
        a.send(DragEnd(e));
        a.frame();
        a.complete_pending();
        a.send(DragStart(e));
        a.frame();
        a.world.get_mut::<Transform>(e).unwrap().translation = DVec3::new(0.2, 0.0, 0.1);
        a.frame();
    }
    assert!(frame(&later).updates.is_empty() && frame(&later).pending.is_some());
    later.frame();
    later.frame();
    let f = frame(&later);
    assert_eq!(
        (f.completed.len(), f.updates.len()),
        (1, 2),
        "the bases, then the move"
    );
    assert_eq!(hash(&later), hash(&now));
    assert_buffers_current(&later);
}

/// Another object's update while a grabbed object's move waits for its bases: the bases are
/// taken and the waiting move runs first (the scene has the object where it moved).
#[test]
fn a_waiting_drag_frame_runs_before_any_other_update() {
    let (mut now, mut later) = pair(
        "15cubes",
        Completion::AfterFrames(4),
        DmOptions::unrefined().on_one_thread(),
    );
    let (c3, c5) = (
        later.entity("cube3").unwrap(),
        later.entity("cube5").unwrap(),
    );
    for a in [&mut now, &mut later] {
        a.send(DragStart(c3));
        a.frame();
        a.world.get_mut::<Transform>(c3).unwrap().translation = DVec3::new(0.1, 0.0, 0.0);
        a.frame();
        a.world.get_mut::<Transform>(c5).unwrap().translation = DVec3::new(-0.1, 0.0, 0.1);
        a.frame();
    }
    let f = frame(&later);
    assert_eq!(
        (f.completed.len(), f.cancelled),
        (1, 0),
        "taken, not dropped"
    );
    assert_eq!(
        f.updates.len(),
        3,
        "the bases, cube3's drag frame, then cube5's move"
    );
    assert_eq!(hash(&later), hash(&now));
    assert_buffers_current(&later);
    ecs_common::release_and_complete([&mut now, &mut later], c3);
    assert_eq!(hash(&later), hash(&now));
    assert_equals_rebuild(&later, DmOptions::unrefined().on_one_thread());
}

#[test]
fn a_spawn_takes_a_pending_release_first_and_every_buffer_follows_the_mesh() {
    let mut app = app(
        "15cubes",
        Completion::AfterFrames(4),
        DmOptions::unrefined().on_one_thread(),
    );
    drag(&mut app, "cube3", 2);
    release(&mut app, "cube3");
    assert!(frame(&app).pending.is_some());
    app.send(a_box("crate", [0.6, 0.0, 0.2], [1.0, 0.4, 0.6]));
    app.frame();
    let f = frame(&app);
    assert_eq!(
        (f.completed.len(), f.updates.len()),
        (1, 1),
        "the release swapped in; the spawn under way"
    );
    assert!(f.pending.is_some());
    app.complete_pending();
    assert_eq!(frame(&app).updates.len(), 1, "the spawn");
    // The release's buffers were made on the worker; the spawn changed some of the same
    // receivers again: those show the spawn.
    assert_buffers_current(&app);
    assert_equals_rebuild(&app, DmOptions::unrefined().on_one_thread());
}

#[test]
fn a_click_without_a_move_cancels_the_grabs_bases() {
    let mut app = app(
        "15cubes",
        Completion::AfterFrames(4),
        DmOptions::unrefined().on_one_thread(),
    );
    let before = hash(&app);
    let e = app.entity("cube3").unwrap();
    app.send(DragStart(e));
    app.frame();
    assert!(frame(&app).pending.is_some(), "the bases are being built");
    app.send(DragEnd(e));
    app.frame();
    let f = frame(&app);
    assert_eq!((f.cancelled, f.completed.len()), (1, 0));
    // The release itself runs off the frame, as any release does.
    assert!(matches!(
        f.pending.map(|p| p.kind),
        Some(engine::shadow::pending::PendingKind::Object(_))
    ));
    app.complete_pending();
    assert_eq!(hash(&app), before, "nothing moved: the mesh it had");
    assert_buffers_current(&app);
}

/// A spawn of a movable box from `lo` to `hi`, where it stands.
fn a_box(name: &str, lo: [f64; 3], hi: [f64; 3]) -> SpawnObject {
    SpawnObject {
        desc: shadow_dm::ObjectDesc::cuboid(name, DVec3::from(lo), DVec3::from(hi)),
        transform: Transform::default(),
    }
}

/// The faces of the object named `name` (in the scene, shown or not).
fn faces_of(app: &mut ShadowApp, name: &str) -> Vec<shadow_dm::FaceId> {
    let e = app.entity(name).unwrap();
    let id = app.world.get::<ShadowObject>(e).unwrap().0;
    let sw = app.world.resource::<ShadowWorld>();
    sw.scene.object(id).face_ids().collect()
}

fn shown(app: &ShadowApp, faces: &[shadow_dm::FaceId]) -> usize {
    let vb = app.world.resource::<VertexBuffers>();
    faces.iter().filter(|f| vb.face(**f).is_some()).count()
}

#[test]
fn spawns_and_despawns_off_the_frame_show_nothing_half_built_and_equal_their_frames() {
    spawns_and_despawns_off_the_frame(DmOptions::unrefined().on_one_thread(), true);
    // Refined: the same bit for bit as in the frame (a spawn that brightens the scene leaves
    // receivers refined finer than a rebuild would, in the frame as off it: no rebuild check).
    spawns_and_despawns_off_the_frame(refined(), false);
}

fn spawns_and_despawns_off_the_frame(opts: DmOptions, against_rebuild: bool) {
    use engine::shadow::pending::PendingKind;
    let (mut now, mut later) = pair("15cubes", Completion::AfterFrames(2), opts);
    let before = hash(&later);
    for a in [&mut now, &mut later] {
        a.send(SpawnObject {
            desc: shadow_dm::ObjectDesc::cuboid(
                "crate",
                DVec3::new(-0.3, 0.0, -0.3),
                DVec3::new(0.3, 0.6, 0.3),
            ),
            transform: Transform::from_translation(DVec3::new(0.6, 0.0, 0.2)),
        });
        a.send(SpawnObject {
            desc: shadow_dm::ObjectDesc::cuboid(
                "plinth",
                DVec3::new(-1.0, 0.0, 0.6),
                DVec3::new(-0.6, 0.3, 1.0),
            )
            .fixed(),
            transform: Transform::default(),
        });
        // Refused: a NaN transform (logged, nothing changes).
        a.send(SpawnObject {
            desc: shadow_dm::ObjectDesc::cuboid("bad", DVec3::ZERO, DVec3::ONE),
            transform: Transform::from_translation(DVec3::new(f64::NAN, 0.0, 0.0)),
        });
        a.frame();
        assert_eq!(frame(a).rejected.len(), 1, "{:?}", frame(a).rejected);
    }
    assert!(frame(&now).pending.is_none());
    let p = frame(&later).pending.expect("the spawns are pending");
    assert_eq!(
        p.kind,
        PendingKind::SpawnDespawn {
            spawned: 2,
            despawned: 0
        }
    );
    let new_faces = [
        faces_of(&mut later, "crate"),
        faces_of(&mut later, "plinth"),
    ]
    .concat();
    for _ in 0..2 {
        assert_eq!(hash(&later), before, "the last complete mesh stays");
        assert_eq!(
            shown(&later, &new_faces),
            0,
            "the spawned are not shown yet"
        );
        later.frame();
    }
    let f = frame(&later);
    assert_eq!((f.completed.len(), f.updates.len()), (1, 2));
    assert_eq!(
        hash(&later),
        hash(&now),
        "bit for bit the spawns in their frame"
    );
    assert_eq!(shown(&later, &new_faces), new_faces.len());
    assert_buffers_current(&later);
    if against_rebuild {
        assert_equals_rebuild(&later, opts);
    }

    // Two despawns in one frame: shown with their shadows until the swap takes them out.
    let gone = [faces_of(&mut later, "crate"), faces_of(&mut later, "cube5")].concat();
    let spawned = hash(&later);
    for a in [&mut now, &mut later] {
        for name in ["crate", "cube5"] {
            let e = a.entity(name).unwrap();
            a.send(DespawnObject(e));
        }
        a.frame();
        assert!(a.entity("crate").is_none() && a.entity("cube5").is_none());
    }
    for _ in 0..2 {
        assert!(frame(&later).pending.is_some());
        assert_eq!(hash(&later), spawned);
        assert_eq!(shown(&later, &gone), gone.len(), "shown until the swap");
        later.frame();
    }
    assert_eq!(frame(&later).completed.len(), 1);
    assert_eq!(
        hash(&later),
        hash(&now),
        "bit for bit the despawns in their frame"
    );
    assert_eq!(shown(&later, &gone), 0);
    assert_buffers_current(&later);
    if against_rebuild {
        assert_equals_rebuild(&later, opts);
    }

    // A move of another object while a spawn is pending takes the spawn first.
    for a in [&mut now, &mut later] {
        a.send(a_box("crate2", [0.5, 0.0, 0.5], [0.9, 0.4, 0.9]));
        a.frame();
        let e = a.entity("cube3").unwrap();
        a.world.get_mut::<Transform>(e).unwrap().translation = DVec3::new(-0.1, 0.0, 0.1);
        a.frame();
    }
    let f = frame(&later);
    assert_eq!(
        (f.completed.len(), f.updates.len()),
        (1, 2),
        "the spawn, then the move"
    );
    assert!(f.pending.is_none());
    assert_eq!(hash(&later), hash(&now));
    assert_buffers_current(&later);
    if against_rebuild {
        assert_equals_rebuild(&later, opts);
    }
}
