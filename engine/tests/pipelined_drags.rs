//! Pipelined drag frames (issue 33): a grabbed object's move starts its drag frame on the
//! worker, swapped in `k` frames later (moves meanwhile go into the next one); what a frame
//! shows is the in-frame drag's mesh of `k` frames before, bit for bit; a release, a despawn
//! or another object's update meets it first; the dragged object's own faces follow it at once.

mod ecs_common;

use ecs_common::{assert_buffers_current, assert_equals_rebuild, frame, hash};
use engine::prelude::*;
use engine::shadow::pending::{PendingKind, PendingWork};
use glam::DVec3;
use shadow_dm::{DmOptions, ObjectId, Scene};

fn opts() -> DmOptions {
    DmOptions::unrefined().on_one_thread()
}

/// 15cubes with work off the frame swapped in after `after` frames and drag frames after
/// `lag` (0: in the frame; `after` 0: everything in the frame).
fn app(after: u32, lag: u32, opts: DmOptions) -> ShadowApp {
    let loaded = engine::scenes::load_builtin("15cubes").unwrap().unwrap();
    let scene = Scene::try_new(&loaded.desc).unwrap();
    let mut app = ShadowApp::new(scene, opts);
    let completion = match after {
        0 => Completion::InFrame,
        n => Completion::AfterFrames(n),
    };
    let budget = ShadowBudget::new(2.0, completion).unwrap();
    app.world.insert_resource(budget.with_drag_lag(lag));
    app.frame();
    app
}

fn id(app: &mut ShadowApp, name: &str) -> (Entity, ObjectId) {
    let e = app.entity(name).unwrap();
    (e, app.world.get::<ShadowObject>(e).unwrap().0)
}

/// Move `k` of a drag: a small step along x and z.
fn place(app: &mut ShadowApp, e: Entity, k: usize) {
    app.world.get_mut::<Transform>(e).unwrap().translation =
        DVec3::new(0.04 * k as f64, 0.0, 0.02 * k as f64);
}

/// Grabs `e` and waits until its drag's bases are in.
fn grab(app: &mut ShadowApp, e: Entity) {
    app.send(DragStart(e));
    app.frame();
    for _ in 0..8 {
        if frame(app).pending.is_none() {
            return;
        }
        app.frame();
    }
    panic!("the bases are not in after 8 frames");
}

/// Grabs `e` in `now` (drag frames in the frame: nothing to wait for) and in `later`, until
/// its bases are in.
fn grab_both(now: &mut ShadowApp, later: &mut ShadowApp, e: Entity) {
    now.send(DragStart(e));
    now.frame();
    grab(later, e);
}

/// Every buffer of the object's faces lies where the scene has the face (its shadows may be
/// elsewhere).
fn assert_faces_follow(app: &ShadowApp, x: ObjectId) {
    let sw = app.world.resource::<ShadowWorld>();
    let vb = app.world.resource::<VertexBuffers>();
    for f in sw.scene.object(x).face_ids() {
        let plane = sw.scene.face(f).plane;
        let m = vb.face(f).expect("a buffer for each face in the scene");
        for p in &m.positions {
            let d = plane.distance(DVec3::from(p.map(f64::from)));
            assert!(d.abs() < 1e-5, "face {} off its plane by {d}", f.0);
        }
    }
}

#[test]
fn a_pipelined_drag_shows_the_in_frame_drag_one_frame_later() {
    let (mut now, mut later) = (app(0, 0, opts()), app(2, 1, opts()));
    let (e, x) = id(&mut later, "cube3");
    grab_both(&mut now, &mut later, e);
    let mut shown = vec![hash(&later)];
    for k in 1..=6 {
        for a in [&mut now, &mut later] {
            place(a, e, k);
            a.frame();
        }
        shown.push(hash(&now));
        let f = frame(&later);
        assert_eq!(
            hash(&later),
            shown[k - 1],
            "move {k}: the drag frame of move {}",
            k - 1
        );
        assert_eq!(f.pending.map(|p| p.kind), Some(PendingKind::Drag(x)));
        assert!(
            f.updates.len() == usize::from(k > 1),
            "move {k}: only the swap"
        );
        if k > 1 {
            assert_eq!(f.shown.len(), 1);
            assert_eq!((f.shown[0].object, f.shown[0].frames_ago), (x, 1));
        }
        assert_faces_follow(&later, x);
        assert_buffers_current(&later);
    }
    // A frame without a move swaps in the last one.
    later.frame();
    assert_eq!(hash(&later), shown[6]);
    assert!(frame(&later).pending.is_none());
    assert!(later.world.resource::<ShadowWorld>().shadows_at.is_none());
    ecs_common::release_and_complete([&mut now, &mut later], e);
    assert_eq!(hash(&later), hash(&now));
    assert_equals_rebuild(&later, opts());
}

#[test]
fn with_a_lag_of_three_moves_coalesce_into_the_next_drag_frame() {
    let (mut now, mut later) = (app(0, 0, opts()), app(2, 3, opts()));
    let (e, x) = id(&mut later, "cube3");
    grab_both(&mut now, &mut later, e);
    let mut hashes = vec![hash(&now)];
    let mut swaps = Vec::new();
    for k in 1..=10 {
        for a in [&mut now, &mut later] {
            place(a, e, k);
            a.frame();
        }
        hashes.push(hash(&now));
        let f = frame(&later);
        if let Some(s) = f.shown.first() {
            assert_eq!((s.object, s.frames_ago), (x, 3));
            // The drag frame started three frames ago, at the place of the move then.
            assert_eq!(hash(&later), hashes[k - 3], "move {k}");
            swaps.push(k);
        }
        assert_faces_follow(&later, x);
    }
    // Started at moves 1, 4, 7 (each at the swap of the one before), swapped in at 4, 7, 10.
    assert_eq!(swaps, [4, 7, 10]);
}

#[test]
fn a_release_or_a_despawn_drops_the_drag_frame_under_way() {
    for despawn in [false, true] {
        let mut later = app(2, 1, opts());
        let (e, x) = id(&mut later, "cube3");
        grab(&mut later, e);
        place(&mut later, e, 1);
        later.frame();
        place(&mut later, e, 2);
        later.frame(); // move 1's drag frame in; move 2's under way
        let before = hash(&later);
        if despawn {
            later.send(DespawnObject(e));
        } else {
            later.send(DragEnd(e));
        }
        later.frame();
        let f = frame(&later);
        assert_eq!(f.cancelled, 1, "despawn {despawn}: dropped");
        assert!(f.completed.is_empty() && hash(&later) == before);
        for _ in 0..3 {
            later.frame();
            let f = frame(&later);
            assert!(
                f.completed.iter().all(|c| c.kind != PendingKind::Drag(x)),
                "a dropped drag frame is never shown"
            );
        }
        later.complete_pending();
        assert!(later.world.resource::<ShadowWorld>().shadows_at.is_none());
        assert_buffers_current(&later);
        assert_equals_rebuild(&later, opts());
    }
}

#[test]
fn another_objects_move_takes_the_drag_frame_under_way_first() {
    let (mut now, mut later) = (app(0, 0, opts()), app(2, 1, opts()));
    let (c3, _) = id(&mut later, "cube3");
    let (c5, _) = id(&mut later, "cube5");
    grab_both(&mut now, &mut later, c3);
    for a in [&mut now, &mut later] {
        place(a, c3, 1);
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
    assert_eq!(hash(&later), hash(&now));
    assert_buffers_current(&later);
    ecs_common::release_and_complete([&mut now, &mut later], c3);
    assert_eq!(hash(&later), hash(&now));
}

#[test]
fn when_done_the_newest_completed_drag_frame_is_shown() {
    let mut now = app(0, 0, opts());
    let mut later = {
        let loaded = engine::scenes::load_builtin("15cubes").unwrap().unwrap();
        let scene = Scene::try_new(&loaded.desc).unwrap();
        let mut a = ShadowApp::new(scene, opts());
        let budget = ShadowBudget::new(2.0, Completion::WhenDone).unwrap();
        a.world.insert_resource(budget.with_drag_lag(1));
        a.frame();
        a
    };
    let (e, x) = id(&mut later, "cube3");
    for a in [&mut now, &mut later] {
        a.send(DragStart(e));
        a.frame();
    }
    for k in 1..=5 {
        for a in [&mut now, &mut later] {
            place(a, e, k);
            a.frame();
        }
        assert_faces_follow(&later, x);
    }
    // Held still, the last move's drag frame comes in.
    for _ in 0..200 {
        later.frame();
        if frame(&later).pending.is_none() && !later.world.resource::<PendingWork>().is_pending() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    assert_eq!(hash(&later), hash(&now));
    assert_buffers_current(&later);
}

#[test]
fn a_grab_lag_swaps_the_bases_in_sooner_than_the_rest() {
    let mut a = app(6, 1, opts());
    let b = *a.world.resource::<ShadowBudget>();
    a.world.insert_resource(b.with_grab_lag(2));
    let (e, x) = id(&mut a, "cube3");
    a.send(DragStart(e));
    a.frame();
    place(&mut a, e, 1);
    a.frame();
    let f = frame(&a);
    assert_eq!(
        f.pending.map(|p| (p.kind, p.frames_left)),
        Some((PendingKind::Grab(x), Some(1)))
    );
    place(&mut a, e, 2);
    a.frame();
    // Swapped in two frames after the grab; the moves waiting for them go into a drag frame.
    let f = frame(&a);
    assert_eq!(
        f.completed.iter().map(|c| c.kind).collect::<Vec<_>>(),
        [PendingKind::Grab(x)]
    );
    assert_eq!(f.pending.map(|p| p.kind), Some(PendingKind::Drag(x)));
    a.frame();
    let f = frame(&a);
    assert_eq!(
        f.shown.first().map(|s| (s.object, s.frames_ago)),
        Some((x, 1))
    );
    assert_faces_follow(&a, x);
}
