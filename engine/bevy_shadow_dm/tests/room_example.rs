//! The room example's headless run, shortened: it drags cube3, releases it and writes a frame
//! and a report that scores the irradiance handed to Bevy's meshes.

#[path = "../examples/room/headless.rs"]
mod headless;
#[path = "../examples/room/scene.rs"]
mod scene;

#[test]
fn the_headless_room_writes_its_frame_and_a_clean_report() {
    let dir = tempfile::tempdir().expect("a temporary directory");
    headless::run(12, dir.path()).expect("the run");
    let report: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("report.json")).expect("a report"),
    )
    .expect("json");
    assert_eq!(report["points"], 20_000);
    assert!(report["rms_rel"].as_f64().unwrap() < 0.003, "{report}");
    assert_eq!(report["leaks"], 0, "{report}");
    assert_eq!(report["losses"], 0, "{report}");
    assert!(report["vertices"].as_u64().unwrap() > 1000);
    assert!(report["frame_ms"]["p99"].as_f64().unwrap() > 0.0);
    let png = std::fs::read(dir.path().join("frame.png")).expect("a frame");
    let decoder = png::Decoder::new(std::io::Cursor::new(png));
    let info = decoder.read_info().expect("a PNG").info().clone();
    assert_eq!((info.width, info.height), (640, 384));
}
