//! The `game` binary: the main job, exports checked against the exact reference, and bad input.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use shadow_dm::{ExactReference, SamplePoint};

fn game() -> Command {
    Command::new(env!("CARGO_BIN_EXE_game"))
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn run(cmd: &mut Command) -> Output {
    let out = cmd.output().expect("game runs");
    if !out.status.success() {
        eprintln!("stderr: {}", String::from_utf8_lossy(&out.stderr));
    }
    out
}

/// Reads an export: per face ("object/faceK", the object's K-th primitive), positions and
/// `_IRRADIANCE`.
fn read_export(path: &Path) -> Vec<(String, Vec<[f32; 3]>, Vec<f32>)> {
    let bytes = std::fs::read(path).unwrap();
    let g = gltf::Gltf::from_slice(&bytes).unwrap();
    let blob = g.blob.clone().unwrap();
    let mut out = Vec::new();
    for mesh in g.document.meshes() {
        for (k, prim) in mesh.primitives().enumerate() {
            let reader = prim.reader(|_| Some(blob.as_slice()));
            let pos: Vec<[f32; 3]> = reader.read_positions().unwrap().collect();
            let irr = prim
                .attributes()
                .find(|(s, _)| *s == gltf::Semantic::Extras("IRRADIANCE".into()));
            let Some((_, acc)) = irr else {
                assert_eq!(mesh.name(), Some("light"));
                continue;
            };
            assert!(prim.get(&gltf::Semantic::Normals).is_some());
            let view = acc.view().unwrap();
            let start = view.offset() + acc.offset();
            let e: Vec<f32> = (0..acc.count())
                .map(|i| {
                    let b = &blob[start + 4 * i..start + 4 * i + 4];
                    f32::from_le_bytes([b[0], b[1], b[2], b[3]])
                })
                .collect();
            out.push((format!("{}/face{k}", mesh.name().unwrap()), pos, e));
        }
    }
    out
}

#[test]
fn export_writes_exact_irradiance_that_an_outside_reader_can_check() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("officeA.glb");
    let scene_file = root().join("assets/scenes/officeA.gltf");
    let o = run(game()
        .args(["export", "--scene"])
        .arg(&scene_file)
        .arg("--out")
        .arg(&out)
        .args(["--method", "grid", "--grid", "3"]));
    assert!(o.status.success());
    let meshes = read_export(&out);
    let (scene, _) = engine::scene_io::load_scene(&scene_file).unwrap();
    assert_eq!(meshes.len(), scene.faces().len());
    let reference = ExactReference::new(&scene);
    let mut checked = 0;
    // E* jumps across D0 contact edges, so a vertex on a face's boundary, rounded to f32 for the
    // file, may land on the other side of a contact: compare interior vertices only.
    let interior = |f: &shadow_dm::Face, p: glam::DVec3| {
        let n = f.vertices.len();
        (0..n).all(|i| {
            let (a, b) = (f.vertices[i], f.vertices[(i + 1) % n]);
            let d = (p - a).cross(b - a).length() / (b - a).length();
            d > 1e-6 * f.diameter
        })
    };
    for (name, pos, e) in &meshes {
        let (obj, face) = name.rsplit_once("/face").unwrap();
        let oid = scene.object_by_name(obj).unwrap();
        let fid = shadow_dm::FaceId(scene.object(oid).first_face + face.parse::<u32>().unwrap());
        let f = scene.face(fid);
        if !scene.receivers().any(|r| r == fid) {
            // Faces that receive no light are written as they are, at 0.
            assert!(
                e.iter().all(|&e| e == 0.0) && pos.len() == f.vertices.len(),
                "{name}"
            );
            continue;
        }
        // Quads get (N + 1)^2 vertices.
        if f.vertices.len() == 4 {
            assert_eq!(pos.len(), 16, "{name}");
        }
        for (p, &e) in pos.iter().zip(e) {
            let p = glam::DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64);
            if !interior(f, p) {
                continue;
            }
            let exact = reference.irradiance_with_scratch(
                &SamplePoint {
                    face: Some(fid),
                    position: p,
                    normal: f.plane.normal,
                },
                &mut Default::default(),
            );
            // f32 positions and values: agree to f32 precision (the position rounding moves
            // the point by ~1e-7 m, which changes E* by far less than 1e-4 of the light's).
            assert!(
                (exact.0 - e as f64).abs() <= 1e-4 * (1.0 + exact.0),
                "{name}: {} vs {e}",
                exact.0
            );
            checked += 1;
        }
    }
    assert!(checked > 100, "{checked}");
}

#[test]
fn a_dm_export_carries_the_exact_irradiance_at_its_vertices() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cornell.glb");
    let scene_file = root().join("assets/scenes/cornell.gltf");
    let o = run(game()
        .args(["export", "--check", "--scene"])
        .arg(&scene_file)
        .arg("--out")
        .arg(&out));
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("guard: "));
    let (scene, _) = engine::scene_io::load_scene(&scene_file).unwrap();
    let reference = ExactReference::new(&scene);
    let mut checked = 0;
    for (name, pos, e) in read_export(&out) {
        let (obj, face) = name.rsplit_once("/face").unwrap();
        let oid = scene.object_by_name(obj).unwrap();
        let fid = shadow_dm::FaceId(scene.object(oid).first_face + face.parse::<u32>().unwrap());
        let f = scene.face(fid);
        for (p, &e) in pos.iter().zip(&e) {
            let p = glam::DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64);
            // Skip vertices on contacts (where the value jumps) and on the face's boundary.
            let near_contact = scene
                .faces()
                .iter()
                .any(|g| !std::ptr::eq(g, f) && g.is_near(p, 1e-3));
            if near_contact {
                continue;
            }
            let exact = reference.irradiance_on(fid, p);
            assert!(
                (exact - e as f64).abs() <= 1e-4 * (1.0 + exact),
                "{name} at {p}: {e} vs E* {exact}"
            );
            checked += 1;
        }
    }
    assert!(checked > 200, "{checked}");
}

#[test]
fn export_works_on_every_scene_and_on_a_blender_file() {
    let dir = tempfile::tempdir().unwrap();
    let mut scenes: Vec<PathBuf> = engine::scenes::SCENE_NAMES
        .iter()
        .map(|n| root().join(format!("assets/scenes/{n}.gltf")))
        .collect();
    let blender = root().join("../shared/external/mcguire_gltf_colintan95/cornell_box.gltf");
    if blender.exists() {
        scenes.push(blender);
    }
    for s in scenes {
        let out = dir.path().join("x.glb");
        // The discontinuity mesh on every scene up to 1k polygons; the uniform grid beyond
        // (the 10k and 100k meshes and the buildings take too long for a debug-build test).
        let name = s.to_string_lossy();
        let big = name.contains("cubes_10") || name.contains("building");
        let method: &[&str] = if big {
            &["--method", "grid", "--grid", "1"]
        } else {
            &["--method", "dm"]
        };
        let o = run(game()
            .args(["export"])
            .args(method)
            .arg("--scene")
            .arg(&s)
            .arg("--out")
            .arg(&out));
        assert!(o.status.success(), "{}", s.display());
        let meshes = read_export(&out);
        assert!(!meshes.is_empty());
        assert!(
            meshes
                .iter()
                .all(|m| m.2.iter().all(|e| e.is_finite() && *e >= 0.0))
        );
        assert!(meshes.iter().any(|m| m.2.iter().any(|e| *e > 0.0)));
    }
}

/// One line on stderr naming `file`, a failure exit code, and nothing written.
fn assert_clean_failure(o: &Output, file: &str, out_dir: &Path) {
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    let lines: Vec<_> = err.lines().collect();
    assert_eq!(lines.len(), 1, "{err}");
    assert!(
        lines[0].starts_with("error: ") && lines[0].contains(file),
        "{err}"
    );
    let left: Vec<_> = std::fs::read_dir(out_dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert!(
        left.iter().all(|n| !n.to_string_lossy().contains("out")),
        "left behind: {left:?}"
    );
}

#[test]
fn bad_input_fails_cleanly_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = d.join("out.glb");
    let good = std::fs::read_to_string(root().join("assets/scenes/15cubes.gltf")).unwrap();
    let cases: Vec<(&str, String)> = vec![
        ("truncated.gltf", good[..good.len() / 3].to_string()),
        ("missing_buffer.gltf", {
            let mut v: serde_json::Value = serde_json::from_str(&good).unwrap();
            v["buffers"][0]["uri"] = serde_json::json!("nowhere.bin");
            v.to_string()
        }),
        (
            "no_light.gltf",
            good.replace("emissiveFactor", "emissiveFactorX"),
        ),
        ("nan.gltf", {
            // JSON has no NaN: poison the first coordinate in the binary buffer.
            use base64::Engine as _;
            let b64 = base64::engine::general_purpose::STANDARD;
            let mut v: serde_json::Value = serde_json::from_str(&good).unwrap();
            let uri = v["buffers"][0]["uri"].as_str().unwrap().to_string();
            let (head, data) = uri.split_once(',').unwrap();
            let mut bin = b64.decode(data).unwrap();
            bin[0..4].copy_from_slice(&f32::NAN.to_le_bytes());
            v["buffers"][0]["uri"] = serde_json::json!(format!("{head},{}", b64.encode(&bin)));
            v.to_string()
        }),
        ("degenerate_light.gltf", {
            let mut v: serde_json::Value = serde_json::from_str(&good).unwrap();
            let last = v["nodes"].as_array().unwrap().len() - 1;
            v["nodes"][last]["scale"] = serde_json::json!([1.0, 1.0, 0.0]);
            v.to_string()
        }),
    ];
    for (name, text) in &cases {
        let path = d.join(name);
        std::fs::write(&path, text).unwrap();
        let o = run(game()
            .args(["export", "--scene"])
            .arg(&path)
            .arg("--out")
            .arg(&out));
        assert_clean_failure(&o, name, d);
        std::fs::remove_file(&path).unwrap();
    }
    // A file that does not exist.
    let o = run(game()
        .args(["export", "--scene"])
        .arg(d.join("absent.gltf"))
        .arg("--out")
        .arg(&out));
    assert_clean_failure(&o, "absent.gltf", d);
    // An unwritable output path.
    let o = run(game()
        .args(["export", "--scene"])
        .arg(root().join("assets/scenes/15cubes.gltf"))
        .arg("--out")
        .arg(d.join("no/such/dir/out.glb")));
    assert_clean_failure(&o, "out.glb", d);
}

#[test]
fn the_main_job_writes_a_picture_and_a_report() {
    let dir = tempfile::tempdir().unwrap();
    // No arguments at all: the README's run command, here without a display.
    let o = run(game()
        .current_dir(dir.path())
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY"));
    assert!(o.status.success());
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("headless"), "{stdout}");
    let png = dir.path().join("out/demo.png");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("out/demo.json")).unwrap())
            .unwrap();
    assert_eq!(report["faces"], 93);
    // The built-in replay ran first: a drag of cube3 and its release.
    let replay = &report["replay"];
    assert_eq!(replay["frames"], 70);
    assert!(replay["frame_ms"]["p50"].as_f64().unwrap() > 0.0);
    assert_eq!(replay["final_mesh_hash"].as_str().unwrap().len(), 16);
    assert!(stdout.contains("final mesh hash"), "{stdout}");
    let dm = &report["discontinuity_mesh"];
    assert_eq!(
        (dm["leaks"].as_u64(), dm["losses"].as_u64()),
        (Some(0), Some(0))
    );
    assert!(dm["rms_rel"].as_f64().unwrap() <= 0.01);
    assert!(dir.path().join("out/demo_exact.png").exists());
    assert_eq!(report["picture"]["width"], 640);
    let mc = &report["monte_carlo_check"];
    assert_eq!(mc["within_3_sigma"], mc["points"]);
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&png).unwrap()));
    let reader = decoder.read_info().unwrap();
    assert_eq!((reader.info().width, reader.info().height), (640, 400));
}

#[test]
fn export_moves_and_drags_objects_through_the_incremental_path() {
    let dir = tempfile::tempdir().unwrap();
    let still = dir.path().join("still.glb");
    let moved = dir.path().join("moved.glb");
    assert!(
        run(game()
            .args(["export", "--scene", "15cubes", "--no-refine", "--out"])
            .arg(&still))
        .status
        .success()
    );
    assert!(
        run(game()
            .args([
                "export",
                "--scene",
                "15cubes",
                "--no-refine",
                "--move",
                "cube3=0.5,0,0",
                "--drag",
                "cube5=0,0,0.3",
                "--out"
            ])
            .arg(&moved))
        .status
        .success()
    );
    let faces = |path: &Path, name: &str| -> Vec<[f32; 3]> {
        read_export(path)
            .into_iter()
            .filter(|m| m.0.starts_with(&format!("{name}/")))
            .flat_map(|m| m.1)
            .collect()
    };
    let mean_x = |v: &[[f32; 3]]| v.iter().map(|p| p[0] as f64).sum::<f64>() / v.len() as f64;
    let (a, b) = (faces(&still, "cube3"), faces(&moved, "cube3"));
    assert!(!a.is_empty() && !b.is_empty());
    let shift = mean_x(&b) - mean_x(&a);
    assert!((shift - 0.5).abs() < 0.05, "cube3 moved by {shift}");
    // An unknown name is refused before any work, and nothing is written.
    let bad = dir.path().join("bad.glb");
    let o = run(game()
        .args([
            "export",
            "--scene",
            "15cubes",
            "--move",
            "nosuch=1,0,0",
            "--out",
        ])
        .arg(&bad));
    assert!(!o.status.success() && !bad.exists());
    assert!(String::from_utf8_lossy(&o.stderr).contains("no object named 'nosuch'"));
}

#[test]
fn a_replay_reports_frame_times_accuracy_pictures_and_its_mesh_hash() {
    let dir = tempfile::tempdir().unwrap();
    let replay = root().join("assets/replays/spawn_despawn.ron");
    let report = dir.path().join("r/report.json");
    let frames = dir.path().join("frames");
    let o = run(game()
        .arg("replay")
        .arg(&replay)
        .arg("--report")
        .arg(&report)
        .args([
            "--accuracy-every",
            "25",
            "--points",
            "1500",
            "--frames-every",
            "16",
            "--size",
            "160x100",
            "--hz",
            "90",
        ])
        .arg("--out")
        .arg(&frames)
        .arg("--timeline")
        .arg(dir.path().join("t/timeline.png")));
    assert!(o.status.success());
    let stdout = String::from_utf8_lossy(&o.stdout);
    for ext in ["png", "svg"] {
        let p = dir.path().join(format!("t/timeline.{ext}"));
        assert!(
            std::fs::metadata(&p).unwrap().len() > 1000,
            "{}",
            p.display()
        );
    }
    assert!(stdout.contains("budget 2 ms: "), "{stdout}");
    let hash = stdout
        .lines()
        .find_map(|l| l.strip_prefix("final mesh hash "))
        .expect("the hash is printed")
        .to_string();
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(r["final_mesh_hash"], hash.as_str());
    assert_eq!(r["frames"], 60);
    assert_eq!(r["per_frame"].as_array().unwrap().len(), 60);
    // Off the frame, each swapped in by the next update that needs it or the default 6
    // frames after it started: the spawn at frame 2 (taken by the grab at frame 5), the
    // grab's bases (due at frame 11; the crate's moves from frame 6 wait for them), the
    // release at frame 35 (taken by the spawn at frame 40), that spawn (due at frame 46), the
    // despawn at frame 50 (taken by the next one, frame 55) and that one (waited for at the
    // last frame); the frames between say what is pending. The crate's drag frames, from
    // the frame its bases came in to its release, are swapped in a frame after each starts.
    assert_eq!(r["complete_after"], 6);
    assert_eq!(
        (r["hz"].as_f64(), r["drag_lag"].as_u64()),
        (Some(90.0), Some(1))
    );
    assert!((r["frame_time"].as_f64().unwrap() - 1.0 / 90.0).abs() < 1e-15);
    assert_eq!(r["lag_frames_dragging"]["max"], 1.0);
    assert!(r["lag_frames"]["max"].as_f64().unwrap() >= 1.0);
    assert!(stdout.contains("lag_frames over "), "{stdout}");
    let per = r["per_frame"].as_array().unwrap();
    let done: Vec<(u64, &str, u64)> = per
        .iter()
        .flat_map(|f| {
            let at = f["frame"].as_u64().unwrap();
            let c = f["completed"].as_array().unwrap();
            c.iter().map(move |c| {
                (
                    at,
                    c["what"].as_str().unwrap(),
                    c["frames"].as_u64().unwrap(),
                )
            })
        })
        .collect();
    let (drags, done): (Vec<_>, Vec<_>) = done
        .into_iter()
        .partition(|d| d.1 == "drag frame of object 18");
    assert_eq!(
        drags,
        (12..35).map(|f| (f, drags[0].1, 1)).collect::<Vec<_>>()
    );
    let spawn = "1 spawned, 0 despawned";
    let despawn = "0 spawned, 1 despawned";
    assert_eq!(
        done,
        [
            (5, spawn, 3),
            (11, "drag bases of object 18", 6),
            (40, "release of object 18", 5),
            (46, spawn, 6),
            (55, despawn, 5),
            (59, despawn, 4)
        ]
    );
    let pending: Vec<usize> = (0..60).filter(|&k| !per[k]["pending"].is_null()).collect();
    let expected: Vec<usize> = [2..46, 50..60].into_iter().flatten().collect();
    assert_eq!(pending, expected);
    assert!(per.iter().all(|f| f["over_budget"].is_boolean()));
    let fm = &r["frame_ms"];
    assert!(fm["p50"].as_f64().unwrap() <= fm["p99"].as_f64().unwrap());
    assert!(fm["p99"].as_f64().unwrap() <= fm["max"].as_f64().unwrap());
    // Accuracy at frames 0, 25 (mid-drag: extremal detail, unrefined where the crate's
    // shadow falls), 50 and the last.
    let acc = r["accuracy"].as_array().unwrap();
    assert_eq!(acc.len(), 4);
    for a in acc {
        assert_eq!(
            (a["leaks"].as_u64(), a["losses"].as_u64()),
            (Some(0), Some(0))
        );
        let dragging = a["frame"] == 25;
        assert_eq!(a["dragging"].as_bool(), Some(dragging), "{a}");
        // What the frame shows, scored with the crate where it is (its shadows a frame
        // behind mid-drag): the same score where nothing lags.
        let shown = &a["as_shown"];
        assert!(shown["rms_rel"].as_f64().unwrap() < 0.05, "{a}");
        if !dragging {
            assert_eq!(shown["rms_rel"], a["rms_rel"], "{a}");
        }
        let bar = if dragging { 0.05 } else { 0.01 };
        assert!(a["rms_rel"].as_f64().unwrap() < bar, "{a}");
    }
    // Pictures every 16 frames and at the last; the spawned crate, dropped at frame 35, and
    // the copy spawned at frame 40 (shown from frame 46, once its shadows are in) show at
    // frame 48. (During the drag the floor keeps its refinement, so frame 32 differs from
    // frame 0 by the crate alone, a few pixels here.)
    for f in [0, 16, 32, 48, 59] {
        assert!(
            frames.join(format!("frame_{f:05}.png")).exists(),
            "frame {f}"
        );
    }
    let a = engine::render::Image::load_png(&frames.join("frame_00000.png")).unwrap();
    let b = engine::render::Image::load_png(&frames.join("frame_00048.png")).unwrap();
    let changed = a.diff(&b, 12).unwrap().pixels_over;
    assert!(changed > 20, "{changed} pixels changed");
    // The same replay again gives the same mesh.
    let o2 = run(game().arg("replay").arg(&replay));
    assert!(String::from_utf8_lossy(&o2.stdout).contains(&format!("final mesh hash {hash}")));
}

#[test]
fn a_bad_replay_fails_with_one_clear_line_and_writes_no_report() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.ron");
    std::fs::write(
        &bad,
        r#"Replay(scene: "15cubes", frames: 10, events: [(frame: 3, action: Release("nobody"))])"#,
    )
    .unwrap();
    let report = dir.path().join("report.json");
    let o = game()
        .arg("replay")
        .arg(&bad)
        .arg("--report")
        .arg(&report)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("replay event 0 (frame 3): no object named 'nobody'"),
        "{err}"
    );
    assert!(!report.exists());
    std::fs::write(&bad, "Replay(scene: 15cubes").unwrap();
    let o = game().arg("replay").arg(&bad).output().unwrap();
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("bad.ron"),
        "names the file"
    );
    // A rate that is not a positive number: one line, nothing written.
    let good = root().join("assets/replays/drag_15cubes_cube3.ron");
    for hz in ["0", "-90", "NaN", "inf"] {
        let o = game()
            .arg("replay")
            .arg(&good)
            .args(["--hz", hz, "--report"])
            .arg(&report)
            .output()
            .unwrap();
        assert!(!o.status.success(), "--hz {hz}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(err.trim().lines().count(), 1, "--hz {hz}: {err}");
        assert!(
            err.contains("must be a positive number of frames a second"),
            "{err}"
        );
        assert!(!report.exists());
    }
}

#[test]
fn chart_scores_every_method_and_draws_the_chart() {
    // By default into out/charts of the working folder: the tracked docs/ are left alone.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out/charts");
    // Without a Wayland session (as on a server), nothing but our own lines on stderr.
    let o = run(game()
        .current_dir(dir.path())
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("WAYLAND_DISPLAY")
        .args(["chart", "--scenes", "15cubes", "--quick", "--points", "600"])
        .args(["--drag-frames", "4", "--probes", "100", "--drags"])
        .arg(root().join("assets/replays/slow_drag_2000.ron")));
    assert!(o.status.success());
    assert!(!dir.path().join("docs").exists());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("XDG_RUNTIME_DIR"), "{err}");
    for (stem, ext) in [
        ("speed_accuracy_15cubes", "png"),
        ("speed_accuracy_15cubes", "svg"),
        ("drag_slow_drag_2000", "png"),
        ("drag_slow_drag_2000", "svg"),
        ("timeline_slow_drag_2000", "png"),
        ("timeline_slow_drag_2000", "svg"),
    ] {
        let p = out.join(format!("{stem}.{ext}"));
        assert!(
            std::fs::metadata(&p).unwrap().len() > 1000,
            "{}",
            p.display()
        );
    }
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("speed_accuracy.json")).unwrap())
            .unwrap();
    let rows = v.as_array().unwrap();
    let methods: std::collections::BTreeSet<&str> =
        rows.iter().map(|r| r["method"].as_str().unwrap()).collect();
    for m in [
        "DM full",
        "DM extremal-only",
        "grid, exact E*",
        "Monte Carlo per vertex",
    ] {
        assert!(methods.contains(m), "{m} missing: {methods:?}");
    }
    // Shadow maps need an adapter that renders into R32Float (the software Vulkan one in CI);
    // without one they are skipped.
    let adapter = engine::render::Gpu::headless().is_ok_and(|g| {
        g.check_renderable(engine::render::TextureFormat::R32Float)
            .is_ok()
    });
    assert_eq!(methods.contains("shadow map PCSS"), adapter);
    // The full mesh at its tolerance beats every other method's best on this scene.
    let best = |m: &str| {
        rows.iter()
            .filter(|r| r["method"] == m)
            .map(|r| r["rms_rel"].as_f64().unwrap())
            .fold(f64::INFINITY, f64::min)
    };
    for m in methods.iter().filter(|m| **m != "DM full") {
        assert!(best("DM full") < best(m), "{m}");
    }
}

#[test]
fn stability_scores_every_method_on_every_case_and_measures_flicker() {
    // By default into out/ of the working folder; the README only when named.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let readme = dir.path().join("README.md");
    std::fs::write(
        &readme,
        "# x\n\nbefore\n<!-- stability -->\nold table\n<!-- /stability -->\nafter\n",
    )
    .unwrap();
    let o = run(game()
        .args([
            "stability",
            "--quick",
            "--drag-frames",
            "6",
            "--probes",
            "120",
        ])
        .args(["--points", "600", "--drags"])
        .arg(root().join("assets/replays/slow_drag_2000.ron"))
        .arg("--readme")
        .arg(&readme)
        .current_dir(dir.path()));
    assert!(o.status.success());
    let text = std::fs::read_to_string(&readme).unwrap();
    assert!(
        text.starts_with("# x\n\nbefore\n<!-- stability -->\n"),
        "{text}"
    );
    assert!(text.ends_with("<!-- /stability -->\nafter\n"), "{text}");
    assert!(!text.contains("old table"));
    for (name, _) in engine::scenes::cases::CASES {
        assert!(text.contains(&format!("`{name}`")), "{name}");
    }
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("stability.json")).unwrap())
            .unwrap();
    // The full mesh meets the bar on every case, with no leaks or losses.
    for r in v["cases"].as_array().unwrap() {
        if r["method"].as_str().unwrap().starts_with("DM full") {
            assert!(r["rms_rel"].as_f64().unwrap() < 0.01, "{r}");
            assert_eq!(
                (r["leaks"].as_u64(), r["losses"].as_u64()),
                (Some(0), Some(0)),
                "{r}"
            );
        }
    }
    let drags = v["drags"].as_array().unwrap();
    let flicker = |prefix: &str| {
        drags
            .iter()
            .find(|d| d["method"].as_str().unwrap().starts_with(prefix))
            .unwrap_or_else(|| panic!("{prefix}"))["flicker"]
            .as_f64()
            .unwrap()
    };
    // Fresh noise every frame flickers more than exact values on a grid.
    assert!(flicker("Monte Carlo") > flicker("grid"), "{drags:?}");
    // A slow drag moves shadows by a millimetre a frame: the engine's mesh follows without
    // jumps (a twentieth of a percent of E_max at most, frame to frame, on average).
    assert!(flicker("DM, drag frames off") < 5e-4, "{drags:?}");
    // Beside it, the drag with its frames in the frame, refined bases and unrefined.
    assert!(flicker("DM, drag frames in the frame") < 5e-4, "{drags:?}");
    assert!(flicker("DM, in the frame, unrefined") < 5e-3, "{drags:?}");
    assert!(out.join("charts/drag_slow_drag_2000.png").exists());
}

/// Runs `game` with `args` in `dir`; it must fail with one line on stderr that contains every
/// one of `want`.
fn fails_with(dir: &Path, args: &[&str], want: &[&str]) {
    let o = game().current_dir(dir).args(args).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{args:?} succeeded");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{args:?}: {err}");
    assert!(lines[0].starts_with("error: "), "{args:?}: {err}");
    for w in want {
        assert!(lines[0].contains(w), "{args:?}: '{w}' not in {err}");
    }
}

#[test]
fn careless_input_gets_one_clear_line_and_leaves_nothing_behind() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let good = std::fs::read_to_string(root().join("assets/scenes/15cubes.gltf")).unwrap();
    std::fs::write(
        d.join("no_light.gltf"),
        good.replace("emissiveFactor", "emissiveFactorX"),
    )
    .unwrap();
    // Options are checked before any work, and a failed run makes no folder.
    fails_with(d, &["demo", "--width", "0", "--out", "D1"], &["--width 0"]);
    fails_with(
        d,
        &["demo", "--scene", "no_light.gltf", "--out", "D2"],
        &["no_light.gltf"],
    );
    fails_with(
        d,
        &["picture", "--height", "9000", "--out", "D3/p.png"],
        &["--height 9000"],
    );
    fails_with(
        d,
        &["render", "--move", "nosuch=1,0,0", "--out", "D4/r.png"],
        &["no object named 'nosuch' (the objects: floor"],
    );
    for left in ["D1", "D2", "D3", "D4"] {
        assert!(!d.join(left).exists(), "{left} left behind");
    }
    // An accuracy over no points is refused.
    fails_with(d, &["dm", "--points", "0"], &["--points 0"]);
    // The guard checks the discontinuity mesh: a grid export has none to check.
    fails_with(
        d,
        &[
            "export", "--scene", "15cubes", "--out", "g.glb", "--method", "grid", "--check",
        ],
        &["--check", "--method dm"],
    );
    assert!(!d.join("g.glb").exists());
    // Names that match nothing list the near ones (or the names there are).
    fails_with(
        d,
        &[
            "export",
            "--scene",
            "15cubes",
            "--out",
            "x.glb",
            "--move",
            "cueb3=1,0,0",
        ],
        &["no object named 'cueb3' (did you mean 'cube3'"],
    );
    fails_with(
        d,
        &["dm-picture", "--object", "nosuch", "--out", "dm"],
        &["no object named 'nosuch' (the objects:"],
    );
    let o = game()
        .current_dir(d)
        .args(["dm-picture", "--object", "nosuch"])
        .output()
        .unwrap();
    assert!(
        !String::from_utf8_lossy(&o.stderr).contains("Some("),
        "no debug text"
    );
    std::fs::write(
        d.join("typo.ron"),
        r#"Replay(scene: "15cubes", frames: 4, events: [(frame: 0, action: Grab("cueb3"))])"#,
    )
    .unwrap();
    fails_with(
        d,
        &["replay", "typo.ron"],
        &["typo.ron", "did you mean 'cube3'"],
    );
    // A truncated GLB says so, and names the file.
    let glb = d.join("whole.glb");
    let o = run(game()
        .current_dir(d)
        .args(["export", "--scene", "15cubes", "--out", "whole.glb"]));
    assert!(o.status.success());
    let bytes = std::fs::read(&glb).unwrap();
    std::fs::write(d.join("cut.glb"), &bytes[..bytes.len() / 2]).unwrap();
    fails_with(
        d,
        &["info", "--scene", "cut.glb"],
        &["cut.glb", "truncated"],
    );
    assert!(!d.join("x.glb").exists() && !d.join("dm.svg").exists());
}

#[test]
fn a_light_that_faces_away_from_every_face_is_warned_about() {
    let dir = tempfile::tempdir().unwrap();
    let mut v: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("assets/scenes/15cubes.gltf")).unwrap(),
    )
    .unwrap();
    // Turned over (180 degrees about x) and lifted above the room: it shines at the sky.
    let last = v["nodes"].as_array().unwrap().len() - 1;
    assert_eq!(v["nodes"][last]["name"], "light");
    v["nodes"][last]["rotation"] = serde_json::json!([1.0, 0.0, 0.0, 0.0]);
    v["nodes"][last]["translation"] = serde_json::json!([0.0, 16.0, 0.0]);
    let path = dir.path().join("upside_down.gltf");
    std::fs::write(&path, v.to_string()).unwrap();
    let o = run(game().args(["dm", "--points", "200", "--scene"]).arg(&path));
    assert!(o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("warning: ") && err.contains("the light faces away from every face"),
        "{err}"
    );
    // The scene as built has no such warning.
    let o = run(game().args(["dm", "--points", "200", "--scene", "15cubes"]));
    assert!(!String::from_utf8_lossy(&o.stderr).contains("warning"));
}

/// `game export` then loading the file gives back the scene: the same objects (names, static,
/// closed), the same faces to `f32` precision, the same light; and the discontinuity mesh of
/// the file scores like the original's (a merged export once came back with non-convex faces).
#[test]
fn an_export_loads_back_as_the_same_scene() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["15cubes", "officeA"] {
        let out = dir.path().join(format!("{name}.glb"));
        let o = run(game()
            .args(["export", "--scene", name, "--no-refine", "--out"])
            .arg(&out));
        assert!(o.status.success(), "{name}");
        let original =
            shadow_dm::Scene::try_new(&engine::scenes::load_builtin(name).unwrap().unwrap().desc)
                .unwrap();
        let (back, _) = engine::scene_io::load_scene(&out).unwrap();
        let live: Vec<_> = original.objects().iter().filter(|o| !o.removed).collect();
        assert_eq!(back.objects().len(), live.len(), "{name}");
        for (a, b) in live.iter().zip(back.objects()) {
            assert_eq!(
                (&a.name, a.is_static, a.closed, a.face_count),
                (&b.name, b.is_static, b.closed, b.face_count),
                "{name}"
            );
            for (fa, fb) in a.face_ids().zip(b.face_ids()) {
                let (va, vb) = (&original.face(fa).vertices, &back.face(fb).vertices);
                assert_eq!(va.len(), vb.len(), "{name} {}", a.name);
                for (p, q) in va.iter().zip(vb) {
                    assert_eq!(p.as_vec3(), q.as_vec3(), "{name} {}", a.name);
                }
            }
        }
        let (la, lb) = (original.light(), back.light());
        assert_eq!(la.vertices.len(), lb.vertices.len());
        assert!((la.radiance - lb.radiance).abs() < 1e-6);
        // The same shadows: the file's unrefined mesh is cell for cell the one of the original
        // with its coordinates rounded to f32 (as a file holds them).
        let mut desc = engine::scenes::load_builtin(name).unwrap().unwrap().desc;
        let round = |v: &mut glam::DVec3| *v = v.as_vec3().as_dvec3();
        for o in &mut desc.objects {
            o.faces
                .iter_mut()
                .flat_map(|f| &mut f.vertices)
                .for_each(round);
        }
        desc.lights
            .iter_mut()
            .flat_map(|l| &mut l.vertices)
            .for_each(round);
        let rounded = shadow_dm::Scene::try_new(&desc).unwrap();
        let opts = || shadow_dm::DmOptions::unrefined();
        let cells = |s: &shadow_dm::Scene| -> usize {
            let dm = shadow_dm::DiscontinuityMesh::build(s, opts());
            dm.receivers().map(|r| r.cell_count()).sum()
        };
        let (ca, cb) = (cells(&rounded), cells(&back));
        assert_eq!(
            ca, cb,
            "{name}: cells of the rounded original and of the round trip"
        );
    }
}

/// A file whose nodes share a name: each object gets a unique name; the shared one alone is
/// refused with the unique names listed, one of those (or a name only one node has) works.
#[test]
fn objects_that_share_a_name_are_named_by_their_unique_names() {
    let dir = tempfile::tempdir().unwrap();
    let mut g = engine::scenes::generate("15cubes").unwrap();
    for n in g.nodes.iter_mut().filter(|n| n.name.starts_with("cube")) {
        n.name = if n.name == "cube1" { "Lamp" } else { "Cube" }.into();
    }
    let file = dir.path().join("same.gltf");
    engine::scene_io::write_scene_gltf(&g, &file).unwrap();
    let f = file.to_str().unwrap();
    let out = dir.path().join("out.glb");
    let o = out.to_str().unwrap();
    fails_with(
        dir.path(),
        &[
            "export",
            "--scene",
            f,
            "--no-refine",
            "--move",
            "Cube=0.1,0,0",
            "--out",
            o,
        ],
        &["14 objects are named 'Cube'", "'Cube#1'", "and 9 more"],
    );
    assert!(!out.exists());
    for name in ["Cube#3", "Lamp"] {
        let r = run(game().args([
            "export",
            "--scene",
            f,
            "--no-refine",
            "--move",
            &format!("{name}=0.1,0,0"),
            "--out",
            o,
        ]));
        assert!(r.status.success(), "{name}");
    }
}

/// A file with no light (most third-party models): every command says how to add one, and
/// `game add-light` writes a copy with a light over it (or beside it) that loads, meshes and
/// scores clean; bad arguments and the input as the output are refused.
#[test]
fn a_file_without_a_light_gets_one_from_add_light() {
    use engine::scene_io::{GenMesh, GenNode, GenScene, write_scene_gltf};
    use glam::DVec3;
    let dir = tempfile::tempdir().unwrap();
    let unlit = dir.path().join("unlit.gltf");
    let boxy = shadow_dm::ObjectDesc::cuboid("box", DVec3::ZERO, DVec3::new(0.5, 0.4, 0.5));
    let floor = shadow_dm::ObjectDesc::quad(
        "floor",
        [
            DVec3::new(-1.5, 0.0, -1.5),
            DVec3::new(-1.5, 0.0, 1.5),
            DVec3::new(1.5, 0.0, 1.5),
            DVec3::new(1.5, 0.0, -1.5),
        ],
    );
    let mesh = |o: &shadow_dm::ObjectDesc| GenMesh {
        name: o.name.clone(),
        faces: o.faces.iter().map(|f| f.vertices.clone()).collect(),
        albedo: [0.7; 3],
    };
    let scene = GenScene {
        meshes: vec![mesh(&floor), mesh(&boxy)],
        nodes: vec![GenNode::new("floor", 0), GenNode::new("box", 1)],
        lights: vec![],
    };
    write_scene_gltf(&scene, &unlit).unwrap();
    let o = game().args(["dm", "--scene"]).arg(&unlit).output().unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("no area light") && err.contains("game add-light"),
        "{err}"
    );

    for (side, out) in [("top", "lit.glb"), ("x-plus", "lit_side.glb")] {
        let lit = dir.path().join(out);
        let o = run(game()
            .args(["add-light", "--side", side, "--scene"])
            .arg(&unlit)
            .arg("--out")
            .arg(&lit));
        assert!(o.status.success(), "{side}");
        let (s, _) = engine::scene_io::load_scene(&lit).unwrap();
        assert_eq!((s.objects().len(), s.lights().len()), (2, 1), "{side}");
        let n = s.light().plane.normal;
        let want = if side == "top" { -DVec3::Y } else { -DVec3::X };
        assert!((n - want).length() < 1e-6, "{side}: the light faces {n}");
        let o = run(game()
            .args(["dm", "--points", "2000", "--check", "--scene"])
            .arg(&lit));
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(
            o.status.success() && text.contains("leaks 0, losses 0"),
            "{side}: {text}"
        );
        assert!(
            text.contains("guard: ") && text.contains("vertex values exact"),
            "{text}"
        );
        assert!(text.contains("memory: peak"), "{text}");
    }
    // Bad arguments, and the input as the output: refused, the input untouched.
    let before = std::fs::read(&unlit).unwrap();
    for args in [
        vec!["--size", "-1"],
        vec!["--radiance", "nan"],
        vec!["--distance", "-0.5"],
    ] {
        let o = game()
            .args(["add-light", "--scene"])
            .arg(&unlit)
            .args(["--out"])
            .arg(dir.path().join("bad.glb"))
            .args(&args)
            .output()
            .unwrap();
        assert!(!o.status.success(), "{args:?}");
        assert!(!dir.path().join("bad.glb").exists(), "{args:?}");
    }
    let o = game()
        .args(["add-light", "--scene"])
        .arg(&unlit)
        .arg("--out")
        .arg(&unlit)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("is the input"));
    assert_eq!(std::fs::read(&unlit).unwrap(), before);
}

/// A build that outgrows the memory it is allowed stops with one line saying how far it got,
/// and scores nothing; a limit that is not a positive number is refused.
#[test]
fn a_build_over_its_memory_limit_stops_with_a_clear_line() {
    let o = game()
        .args([
            "dm",
            "--scene",
            "cubes_1k",
            "--points",
            "100",
            "--max-memory",
            "22",
        ])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("MiB allowed (--max-memory)"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(!String::from_utf8_lossy(&o.stdout).contains("accuracy"));
    for bad in ["0", "nan"] {
        let o = game()
            .args(["dm", "--scene", "15cubes", "--max-memory", bad])
            .output()
            .unwrap();
        assert!(!o.status.success(), "{bad}");
        assert!(
            String::from_utf8_lossy(&o.stderr).contains("--max-memory"),
            "{bad}"
        );
    }
}

/// A few broken copies of a scene file and a replay (a byte flipped, cut, a stretch repeated)
/// through `game dm` and `game replay`, each alone in a folder: a run that fails says so in
/// one line naming the file, none panics, and none leaves anything in the folder.
#[test]
fn broken_files_fail_in_one_line_and_write_nothing() {
    let cases = [
        (
            "assets/scenes/15cubes.gltf",
            vec!["dm", "--points", "50", "--scene"],
        ),
        ("assets/replays/drag_15cubes_cube3.ron", vec!["replay"]),
    ];
    for (file, args) in cases {
        let bytes = std::fs::read(root().join(file)).unwrap();
        let name = Path::new(file)
            .file_name()
            .unwrap()
            .to_string_lossy()
            .to_string();
        for (k, at) in [bytes.len() / 3, bytes.len() / 2, 2 * bytes.len() / 3]
            .into_iter()
            .enumerate()
        {
            let broken = match k {
                0 => [&bytes[..at], b"#", &bytes[at + 1..]].concat(),
                1 => bytes[..at].to_vec(),
                _ => [&bytes[..at + 40], &bytes[at..]].concat(),
            };
            let dir = tempfile::tempdir().unwrap();
            std::fs::write(dir.path().join(&name), &broken).unwrap();
            let o = game()
                .current_dir(dir.path())
                .args(&args)
                .arg(&name)
                .output()
                .unwrap();
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(!err.contains("panicked"), "{name} #{k}: {err}");
            if !o.status.success() {
                let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
                assert_eq!(lines.len(), 1, "{name} #{k}: {err}");
                assert!(lines[0].contains(&name), "{name} #{k}: {err}");
            }
            let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
            assert_eq!(left.len(), 1, "{name} #{k}: the run wrote into its folder");
        }
    }
}

#[cfg(unix)]
#[test]
fn a_reader_that_stops_reading_ends_the_run_quietly() {
    use std::io::Read;
    use std::os::unix::process::ExitStatusExt;
    use std::process::Stdio;
    // `game dm ... | head -1`: the reader takes the first line and goes while the mesh is
    // built; the run ends by SIGPIPE at its next write, as a Unix tool's does, with no panic.
    let mut child = game()
        .args([
            "dm",
            "--scene",
            "15cubes",
            "--no-refine",
            "--points",
            "2000",
            "--worst",
            "500",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("game runs");
    let mut first = [0u8; 16];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap();
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(out.status.signal(), Some(13), "{:?}", out.status); // SIGPIPE
}

/// `game dm --evaluation general` runs the general path alone, and says so; the kernel's mesh
/// (the default's) has the same counts and scores to the digits printed, from as many
/// evaluations, which the report breaks down by kind.
#[test]
fn both_evaluations_give_the_same_mesh_to_the_digits_printed() {
    let lines = |e: &str| -> (String, String, String, String, String) {
        let mut args = vec!["dm", "--points", "2000", "--scene", "officeA"];
        if !e.is_empty() {
            args.extend(["--evaluation", e]);
        }
        let o = run(game().args(args));
        assert!(o.status.success());
        let out = String::from_utf8_lossy(&o.stdout).to_string();
        let line = |k: &str| {
            out.lines()
                .find(|l| l.contains(k))
                .unwrap_or_default()
                .to_string()
        };
        (
            line("exact values"),
            line("triangles"),
            line("accuracy over"),
            line("evaluations from lists"),
            line("kept structure") + &line("general path  "),
        )
    };
    let (k, g, d) = (lines("kernel"), lines("general"), lines(""));
    assert!(k.3.starts_with("  evaluations from lists: "), "{k:?}");
    assert_eq!(k.3, g.3, "as many evaluations");
    assert!(
        k.4.contains("kept structure") && !k.4.contains("general path"),
        "{k:?}"
    );
    assert!(g.4.contains("(100.0 %)") && !g.4.contains("kept"), "{g:?}");
    assert!(
        k.0.contains("the evaluation kernel") && g.0.contains("the general path"),
        "{k:?} {g:?}"
    );
    assert_eq!(
        (&d.0, &d.1, &d.2, &d.3),
        (&k.0, &k.1, &k.2, &k.3),
        "the default is the kernel"
    );
    let counts = |s: &str| s.split("):").nth(1).unwrap_or_default().to_string();
    assert_eq!(counts(&k.0), counts(&g.0));
    assert_eq!((k.1, k.2), (g.1, g.2));
}
