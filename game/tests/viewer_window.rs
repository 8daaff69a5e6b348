//! The viewer in a real window, under Xvfb, driven by synthetic mouse input (xdotool): a
//! screenshot, a drag of one object, a screenshot after the release; the shadow moved.
//!
//! Needs `Xvfb` and `xdotool` (CI installs both, with Mesa's software Vulkan); skips, saying
//! so, where either is missing.

use std::io::{BufRead, BufReader, Write as _};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{Receiver, channel};
use std::time::{Duration, Instant};

use engine::render::Image;
use engine::view::Camera;
use glam::{Vec2, Vec3};

fn found(tool: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {tool}")])
        .stdout(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// Kills the child when dropped (the test may fail half-way).
struct Killed(Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn wait_for(rx: &Receiver<String>, prefix: &str, secs: u64) -> String {
    let end = Instant::now() + Duration::from_secs(secs);
    loop {
        let left = end.saturating_duration_since(Instant::now());
        match rx.recv_timeout(left) {
            Ok(l) if l.starts_with(prefix) => return l,
            Ok(_) => continue,
            Err(e) => panic!("no '{prefix}' line from the viewer within {secs} s ({e})"),
        }
    }
}

fn xdo(display: &str, args: &[&str]) {
    let st = Command::new("xdotool")
        .args(args)
        .env("DISPLAY", display)
        .status()
        .expect("xdotool runs");
    assert!(st.success(), "xdotool {args:?} failed");
}

/// Pixels of the 3-D view (right of the panel) that differ by more than 24 in some channel.
fn changed_pixels(a: &Image, b: &Image, x0: u32) -> usize {
    let mut n = 0;
    for y in 0..a.height {
        for x in x0..a.width {
            let (p, q) = (a.pixel(x, y), b.pixel(x, y));
            if (0..3).any(|k| p[k].abs_diff(q[k]) > 24) {
                n += 1;
            }
        }
    }
    n
}

#[test]
fn dragging_an_object_in_the_window_moves_its_shadow() {
    if !found("Xvfb") || !found("xdotool") {
        // Straight to stderr, so that `cargo test` shows it (print macros are captured); under
        // CI=true a skip fails the test (CI installs what every test needs).
        let _ = writeln!(
            std::io::stderr(),
            "SKIPPED dragging_an_object_in_the_window_moves_its_shadow: needs Xvfb and xdotool \
             (apt-get install xvfb xdotool)"
        );
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "the window test was skipped under CI=true"
        );
        return;
    }
    let display = format!(":{}", 50 + std::process::id() % 200);
    let _xvfb = Killed(
        Command::new("Xvfb")
            .args([
                display.as_str(),
                "-screen",
                "0",
                "1100x760x24",
                "-nolisten",
                "tcp",
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("Xvfb starts"),
    );
    std::thread::sleep(Duration::from_millis(800));
    let shots = tempfile::tempdir().unwrap();
    let (w, h) = (1000u32, 700u32);
    let mut viewer = Killed(
        Command::new(env!("CARGO_BIN_EXE_game"))
            .args([
                "view",
                "15cubes",
                "--log",
                "--width",
                &w.to_string(),
                "--height",
                &h.to_string(),
            ])
            .arg("--screenshot-dir")
            .arg(shots.path())
            .env("DISPLAY", &display)
            .env_remove("WAYLAND_DISPLAY")
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("the viewer starts"),
    );
    let out = viewer.0.stdout.take().unwrap();
    let (tx, rx) = channel();
    std::thread::spawn(move || {
        for l in BufReader::new(out).lines().map_while(Result::ok) {
            eprintln!("viewer: {l}");
            if tx.send(l).is_err() {
                break;
            }
        }
    });
    let ready = wait_for(&rx, "ready ", 180);
    // "ready WxH camera YAW,PITCH,DIST,TX,TY,TZ"
    let mut parts = ready.split_whitespace().skip(1);
    let size: Vec<f32> = parts
        .next()
        .unwrap()
        .split('x')
        .map(|v| v.parse().unwrap())
        .collect();
    let size = Vec2::new(size[0], size[1]);
    assert_eq!(parts.next(), Some("camera"));
    let cam = Camera::parse(parts.next().unwrap(), &Camera::fit(Vec3::ZERO, Vec3::ONE)).unwrap();

    // The object to drag: the cube whose top lands furthest right of the panel, near the
    // middle of the window.
    let loaded = engine::scenes::load_builtin("15cubes").unwrap().unwrap();
    let scene = shadow_dm::Scene::try_new(&loaded.desc).unwrap();
    let (name, px) = scene
        .objects()
        .iter()
        .filter(|o| !o.is_static && o.name.starts_with("cube"))
        .filter_map(|o| {
            let faces =
                &scene.faces()[o.first_face as usize..(o.first_face + o.face_count) as usize];
            let top = faces
                .iter()
                .max_by(|a, b| a.plane.normal.y.total_cmp(&b.plane.normal.y))?;
            let c =
                top.vertices.iter().map(|v| v.as_vec3()).sum::<Vec3>() / top.vertices.len() as f32;
            let p = cam.project(c, size)?;
            Some((o.name.clone(), p))
        })
        .filter(|(_, p)| p.x > 380.0 && p.x < size.x - 160.0 && p.y > 120.0 && p.y < size.y - 160.0)
        .min_by(|a, b| {
            (a.1 - 0.5 * size)
                .length()
                .total_cmp(&(b.1 - 0.5 * size).length())
        })
        .expect("a cube in view");

    let win = String::from_utf8(
        Command::new("xdotool")
            .args(["search", "--sync", "--name", "shadow_dm"])
            .env("DISPLAY", &display)
            .output()
            .unwrap()
            .stdout,
    )
    .unwrap();
    let win = win.lines().next().expect("the viewer's window").to_string();
    xdo(&display, &["windowfocus", "--sync", &win]);
    xdo(&display, &["key", "F12"]);
    let before = wait_for(&rx, "screenshot ", 60);

    let (x, y) = (px.x.round() as i32, px.y.round() as i32);
    xdo(
        &display,
        &[
            "mousemove",
            "--window",
            &win,
            &x.to_string(),
            &y.to_string(),
        ],
    );
    std::thread::sleep(Duration::from_millis(300));
    xdo(&display, &["mousedown", "1"]);
    let grabbed = wait_for(&rx, "grab ", 30);
    assert_eq!(grabbed, format!("grab {name}"));
    for k in 1..=12 {
        let (nx, ny) = (x + 9 * k, y + 5 * k);
        xdo(
            &display,
            &[
                "mousemove",
                "--window",
                &win,
                &nx.to_string(),
                &ny.to_string(),
            ],
        );
        std::thread::sleep(Duration::from_millis(80));
    }
    xdo(&display, &["mouseup", "1"]);
    assert_eq!(wait_for(&rx, "release ", 30), format!("release {name}"));
    std::thread::sleep(Duration::from_millis(1500));
    xdo(&display, &["key", "F12"]);
    let after = wait_for(&rx, "screenshot ", 60);
    xdo(&display, &["key", "Escape"]);
    let end = Instant::now() + Duration::from_secs(20);
    let status = loop {
        if let Some(s) = viewer.0.try_wait().unwrap() {
            break s;
        }
        assert!(Instant::now() < end, "the viewer did not close on Escape");
        std::thread::sleep(Duration::from_millis(100));
    };
    assert!(status.success(), "the viewer exited with {status}");

    let path = |l: &str| PathBuf::from(l.trim_start_matches("screenshot "));
    let (a, b) = (
        Image::load_png(&path(&before)).unwrap(),
        Image::load_png(&path(&after)).unwrap(),
    );
    assert_eq!(
        (a.width, a.height),
        (w, h),
        "screenshots are of the whole window"
    );
    // Keep them for a look when the test runs locally.
    let keep = Path::new(env!("CARGO_TARGET_TMPDIR")).join("viewer_window");
    std::fs::create_dir_all(&keep).unwrap();
    a.save_png(&keep.join("before.png")).unwrap();
    b.save_png(&keep.join("after.png")).unwrap();
    // The object and its shadow moved: many pixels of the 3-D view changed...
    let changed = changed_pixels(&a, &b, 320);
    assert!(changed > 1500, "only {changed} pixels of the view changed");
    // ...but not the far background: the top right corner stays as it was.
    let corner = (0..40).flat_map(|y| (w - 40..w).map(move |x| (x, y)));
    for (x, y) in corner {
        assert_eq!(
            a.pixel(x, y),
            b.pixel(x, y),
            "background pixel {x},{y} changed"
        );
    }
}
