//! The replays under assets/replays: every one parses and fits its scene; the short ones run
//! to the end with nothing refused and end with the mesh a rebuild from scratch gives; a
//! replay run twice gives the same mesh, bit for bit. (The 2,000-frame one runs locally:
//! `cargo run --release -p game -- replay assets/replays/slow_drag_2000.ron`.)

use std::path::{Path, PathBuf};

use engine::replay::{Replay, ReplayRun};
use shadow_dm::{DiscontinuityMesh, DmOptions, ExactReference, Scene, evaluate, sample_receivers};

fn replays() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/replays");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .collect();
    v.sort();
    v
}

fn start(path: &Path) -> (Replay, ReplayRun) {
    start_with(path, None)
}

/// The replay at `path`, with its `refine` switch replaced when `refine` is given.
fn start_with(path: &Path, refine: Option<bool>) -> (Replay, ReplayRun) {
    let mut r = Replay::load(path).unwrap_or_else(|e| panic!("{e}"));
    if let Some(on) = refine {
        r.refine = on;
    }
    let loaded = engine::scenes::load_builtin(&r.scene)
        .unwrap_or_else(|| panic!("{}: scene '{}' is not built in", path.display(), r.scene))
        .unwrap();
    let scene = Scene::try_new(&loaded.desc).unwrap();
    let run = ReplayRun::new(&r, scene).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    (r, run)
}

fn run_to_end(path: &Path, refine: Option<bool>) -> ReplayRun {
    let (_, mut run) = start_with(path, refine);
    while !run.done() {
        let rec = run.step();
        assert!(
            rec.rejected.is_empty(),
            "{} frame {}: {:?}",
            path.display(),
            rec.frame,
            rec.rejected
        );
    }
    for rec in run.world().dm.receivers() {
        rec.sanity_check();
    }
    run
}

fn short_replays() -> Vec<PathBuf> {
    replays()
        .into_iter()
        .filter(|p| start(p).0.frames <= 200)
        .collect()
}

#[test]
fn every_replay_parses_and_fits_its_scene() {
    let all = replays();
    assert!(all.len() >= 12, "only {} replays", all.len());
    for p in &all {
        start(p);
    }
}

/// Without refinement the mesh is a function of the scene alone: the replayed one and a rebuild
/// give the same irradiance everywhere and have the same cells.
#[test]
fn short_replays_unrefined_end_with_the_mesh_of_a_rebuild() {
    let plain = DmOptions {
        refine: None,
        ..DmOptions::default()
    };
    for p in short_replays() {
        let run = run_to_end(&p, Some(false));
        let w = run.world();
        let fresh = DiscontinuityMesh::build(&w.scene, plain);
        let mut worst: f64 = 0.0;
        for q in sample_receivers(&w.scene, 2000, 3) {
            let f = q.face.unwrap();
            let d = w.dm.irradiance_at(f, q.position) - fresh.irradiance_at(f, q.position);
            worst = worst.max(d.abs());
        }
        assert!(
            worst <= 1e-9,
            "{}: the replayed mesh differs from a rebuild by {worst}",
            p.display()
        );
        assert_eq!(w.dm.counts().cells, fresh.counts().cells, "{}", p.display());
    }
}

/// Refinement depends on the order the mesh was built in, so the refined replayed mesh is not
/// the rebuilt one vertex for vertex; it must be as close to the exact irradiance (DESIGN
/// section 4) as a rebuild is.
#[test]
fn short_replays_refined_are_as_accurate_as_a_rebuild() {
    for p in short_replays() {
        let run = run_to_end(&p, Some(true));
        let w = run.world();
        let fresh = DiscontinuityMesh::build(&w.scene, DmOptions::default());
        let reference = ExactReference::new(&w.scene);
        let points = sample_receivers(&w.scene, 1500, 5);
        let at = |dm: &DiscontinuityMesh| {
            if let Err(e) = shadow_dm::check_mesh(dm, &reference) {
                panic!("{}: {e}", p.display());
            }
            evaluate(&reference, &points, |q| {
                dm.irradiance_at(q.face.unwrap(), q.position)
            })
        };
        let (replayed, rebuilt) = (at(&w.dm), at(&fresh));
        assert!(
            replayed.rms_rel <= rebuilt.rms_rel * 1.5 + 1e-4,
            "{}: rms_rel {} after the replay, {} rebuilt",
            p.display(),
            replayed.rms_rel,
            rebuilt.rms_rel
        );
        assert_eq!(
            (replayed.leaks, replayed.losses),
            (0, 0),
            "{}: {replayed:?}",
            p.display()
        );
    }
}

#[test]
fn a_replay_is_deterministic() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/replays/spawn_despawn.ron");
    let a = run_to_end(&p, None).world().dm.content_hash();
    let b = run_to_end(&p, None).world().dm.content_hash();
    assert_eq!(a, b);
}

#[test]
fn events_naming_unknown_objects_are_refused_before_running() {
    let r = Replay::parse(
        r#"Replay(scene: "15cubes", frames: 5, events: [(frame: 1, action: Grab("cube99"))])"#,
        Path::new("bad.ron"),
    )
    .unwrap();
    let loaded = engine::scenes::load_builtin("15cubes").unwrap().unwrap();
    let err = ReplayRun::new(&r, Scene::try_new(&loaded.desc).unwrap())
        .err()
        .expect("refused");
    // The message names the event and lists the near names.
    assert_eq!(
        err.to_string(),
        "replay event 0 (frame 1): no object named 'cube99' \
         (did you mean 'cube9', 'cube1', 'cube10', 'cube11', 'cube12'?)"
    );
}

#[test]
fn names_are_checked_in_frame_order_not_list_order() {
    let scene = || {
        let loaded = engine::scenes::load_builtin("15cubes").unwrap().unwrap();
        Scene::try_new(&loaded.desc).unwrap()
    };
    let spawn = r#"(frame: 2, action: Spawn(name: "crate", shape: Cuboid(min: (0, 0, 0), max: (0.5, 0.5, 0.5))))"#;
    // Listed before its spawn but at a later frame: fine.
    let ok = format!(
        r#"Replay(scene: "15cubes", frames: 6, events: [(frame: 4, action: Grab("crate")), {spawn}])"#
    );
    let r = Replay::parse(&ok, Path::new("ok.ron")).unwrap();
    let mut run = ReplayRun::new(&r, scene()).unwrap();
    while !run.done() {
        assert!(run.step().rejected.is_empty());
    }
    // On the frame of its spawn, or after its despawn: refused before running.
    for (events, index) in [
        (format!(r#"{spawn}, (frame: 2, action: Grab("crate"))"#), 1),
        (
            format!(
                r#"{spawn}, (frame: 3, action: Despawn("crate")), (frame: 5, action: Release("crate"))"#
            ),
            2,
        ),
    ] {
        let text = format!(r#"Replay(scene: "15cubes", frames: 6, events: [{events}])"#);
        let r = Replay::parse(&text, Path::new("bad.ron")).unwrap();
        let err = ReplayRun::new(&r, scene()).err().expect("refused");
        assert!(
            err.to_string()
                .starts_with(&format!("replay event {index} ")),
            "{err}"
        );
    }
}

#[test]
fn a_light_the_scene_does_not_have_is_refused_and_one_light_moves_alone() {
    let scene = |name: &str| {
        let loaded = engine::scenes::load_builtin(name).unwrap().unwrap();
        Scene::try_new(&loaded.desc).unwrap()
    };
    let text = |name: &str, k: usize| {
        format!(
            r#"Replay(scene: "{name}", frames: 3, events: [(frame: 1, action: Light(scale: 0.5, offset: (0, 0, 0), light: {k}))])"#
        )
    };
    let r = Replay::parse(&text("15cubes", 1), Path::new("bad.ron")).unwrap();
    let err = ReplayRun::new(&r, scene("15cubes")).err().expect("refused");
    assert!(
        err.to_string().contains("no light 1: the scene has 1"),
        "{err}"
    );
    // Under three lights, light 1 alone is halved; the others stay as loaded.
    let before = scene("15cubes_lights");
    let r = Replay::parse(&text("15cubes_lights", 1), Path::new("ok.ron")).unwrap();
    let mut run = ReplayRun::new(&r, scene("15cubes_lights")).unwrap();
    while !run.done() {
        assert!(run.step().rejected.is_empty());
    }
    let after = &run.world().scene;
    assert_eq!(after.light_desc(0), before.light_desc(0));
    assert_eq!(after.light_desc(2), before.light_desc(2));
    let area = |s: &Scene| s.lights()[1].area;
    assert!((area(after) - 0.25 * area(&before)).abs() < 1e-12 * area(&before));
}

#[test]
fn a_release_completes_at_the_frame_the_script_fixes_with_the_same_meshes_every_run() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/replays/drag_15cubes_cube5.ron");
    let per_frame = || {
        let (r, mut run) = start_with(&p, Some(false));
        let mut frames = Vec::new();
        while !run.done() {
            let rec = run.step();
            frames.push((
                run.world().dm.content_hash(),
                rec.pending.map(|p| p.frames_left),
                rec.completed.len(),
                rec.lags,
            ));
        }
        (r, frames)
    };
    let (r, a) = per_frame();
    let (_, b) = per_frame();
    assert_eq!(a, b, "the same meshes, and lags, at the same frames");
    // Its drag frames are swapped in the frame after the move (the script's default lag).
    let lags: Vec<_> = a.iter().flat_map(|f| f.3.iter()).collect();
    assert_eq!(r.drag_lag, 1);
    assert!(lags.iter().any(|l| l.during == "drag"));
    assert!(
        lags.iter()
            .filter(|l| l.during == "drag")
            .all(|l| l.frames == 1),
        "{lags:?}"
    );
    // A move shown by the release: at most the release's frames after it (and the drag
    // frame's, for the one under way when it was dropped).
    let most = r.complete_after + r.drag_lag;
    assert!(
        lags.iter()
            .all(|l| l.during != "release" || l.frames <= most),
        "{lags:?}"
    );
    let released = r
        .events
        .iter()
        .find(|e| matches!(e.action, engine::replay::Action::Release(_)))
        .expect("a release")
        .frame as usize;
    let done = released + r.complete_after as usize;
    assert!(done < a.len(), "the replay runs past the completion");
    for (f, &(hash, pending, completed, _)) in a.iter().enumerate().skip(released) {
        if f < done {
            assert_eq!(
                hash, a[released].0,
                "frame {f} shows the last complete mesh"
            );
            assert_eq!(pending, Some(Some((done - f) as u32)), "frame {f}");
        } else if f == done {
            assert_eq!((pending, completed), (None, 1), "swapped in at frame {f}");
        } else {
            assert_eq!((hash, pending, completed), (a[done].0, None, 0));
        }
    }
    assert_ne!(a[done].0, a[released].0, "the release changes the mesh");
}

#[test]
fn a_rate_or_a_drag_lag_out_of_range_is_refused_with_one_line() {
    for (field, says) in [
        ("hz: 0.0", "hz 0 must be a positive number"),
        ("hz: -90.0", "hz -90 must be a positive number"),
        ("hz: NaN", "hz NaN must be a positive number"),
        ("hz: inf", "hz inf must be a positive number"),
        ("drag_lag: 0", "drag_lag must be at least 1"),
        ("grab_lag: 0", "grab_lag must be at least 1"),
        (
            "hz: 90.0, frame_time: 0.02",
            "hz 90 and frame_time 0.02 disagree",
        ),
    ] {
        let text = format!(r#"Replay(scene: "15cubes", frames: 3, {field})"#);
        let err = Replay::parse(&text, Path::new("bad.ron"))
            .err()
            .unwrap_or_else(|| panic!("{field}: accepted"))
            .to_string();
        assert!(err.contains(says) && !err.contains('\n'), "{field}: {err}");
    }
    let ok = Replay::parse(
        r#"Replay(scene: "15cubes", frames: 3, hz: 90.0, drag_lag: 2, grab_lag: 3)"#,
        Path::new("ok.ron"),
    )
    .unwrap();
    assert_eq!(
        (ok.frame_time, ok.drag_lag, ok.grab_lag),
        (1.0 / 90.0, 2, Some(3))
    );
    assert_eq!(
        Replay::parse(&ok.to_ron(), Path::new("again.ron")).unwrap(),
        ok
    );
}
