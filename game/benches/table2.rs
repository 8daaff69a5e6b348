//! The paper's Table 2 per scene and moved object, on one core with refinement (the default
//! options): delete (the object removed and the mesh updated), add (it put back: inserted and
//! the mesh updated), move (a small step, delete and add in one update), rebuild without (a
//! build of the scene without it), rebuild total (a build of the whole scene); then a drag frame
//! (extremal detail, after five frames of drag) and the release (full detail). Run with
//! `cargo bench -p game --bench table2`: the table of medians and ratios is printed first, then
//! divan times each measure again.

use std::time::{Duration, Instant};

use game::measure::time_median;
use glam::{DAffine3, DVec3};
use shadow_dm::{Detail, DiscontinuityMesh, DmOptions, FaceDesc, ObjectDesc, ObjectId, Scene};

/// Scene and moved objects, as in the paper's Table 2.
const CASES: &[(&str, &str)] = &[
    ("15cubes", "cube3"),
    ("15cubes", "cube5"),
    ("officeA", "cursor"),
    ("officeA", "bookcase"),
    ("officeB", "desk1"),
    ("officeB", "bookcase"),
    ("officecubes", "cube1"),
    ("officecubes", "cube3"),
];

/// The step of a drag frame and of a move.
const STEP: DVec3 = DVec3::new(0.01, 0.0, 0.005);

fn main() {
    table();
    divan::main();
}

fn opts() -> DmOptions {
    DmOptions {
        parallel: false,
        ..Default::default()
    }
}

struct Case {
    scene: Scene,
    id: ObjectId,
    dm: DiscontinuityMesh,
}

fn case(arg: &str) -> Case {
    let (name, object) = arg.split_once('/').expect("scene/object");
    let l = engine::scenes::load_builtin(name)
        .expect("built in")
        .expect("loads");
    let scene = Scene::try_new(&l.desc).expect("valid");
    let id = scene.object_by_name(object).expect("object");
    let dm = DiscontinuityMesh::build(&scene, opts());
    Case { scene, id, dm }
}

/// The object as it stands, to insert again.
fn desc_of(scene: &Scene, id: ObjectId) -> ObjectDesc {
    let o = scene.object(id);
    ObjectDesc {
        name: o.name.clone(),
        faces: o
            .face_ids()
            .map(|f| FaceDesc {
                vertices: scene.face(f).vertices.clone(),
                albedo: scene.face(f).albedo,
            })
            .collect(),
        is_static: o.is_static,
    }
}

fn delete(c: &Case) -> (Scene, DiscontinuityMesh, Duration) {
    let (mut s, mut dm) = (c.scene.clone(), c.dm.clone());
    let t = Instant::now();
    s.remove_object(c.id).expect("removable");
    dm.update_object(&s, c.id, Detail::Full);
    (s, dm, t.elapsed())
}

fn add(after_delete: &(Scene, DiscontinuityMesh), desc: &ObjectDesc) -> Duration {
    let (mut s, mut dm) = (after_delete.0.clone(), after_delete.1.clone());
    let t = Instant::now();
    let id = s.try_insert_object(desc).expect("valid");
    dm.update_object(&s, id, Detail::Full);
    t.elapsed()
}

fn step(c: &Case) -> Duration {
    let (mut s, mut dm) = (c.scene.clone(), c.dm.clone());
    let t = Instant::now();
    s.try_set_transform(c.id, DAffine3::from_translation(STEP))
        .expect("movable");
    dm.update_object(&s, c.id, Detail::Full);
    t.elapsed()
}

/// Five frames of drag, as the state a drag frame starts from.
fn dragged(c: &Case) -> (Scene, DiscontinuityMesh) {
    let (mut s, mut dm) = (c.scene.clone(), c.dm.clone());
    for k in 1..=5 {
        s.try_set_transform(c.id, DAffine3::from_translation(STEP * k as f64))
            .expect("movable");
        dm.update_object(&s, c.id, Detail::Extremal);
    }
    (s, dm)
}

fn drag_frame(d: &(Scene, DiscontinuityMesh), id: ObjectId) -> Duration {
    let (mut s, mut dm) = (d.0.clone(), d.1.clone());
    let t = Instant::now();
    s.try_set_transform(id, DAffine3::from_translation(STEP * 6.0))
        .expect("movable");
    dm.update_object(&s, id, Detail::Extremal);
    t.elapsed()
}

fn release(d: &(Scene, DiscontinuityMesh), id: ObjectId) -> Duration {
    let mut dm = d.1.clone();
    let t = Instant::now();
    dm.update_object(&d.0, id, Detail::Full);
    t.elapsed()
}

fn build(s: &Scene) -> Duration {
    let t = Instant::now();
    let dm = DiscontinuityMesh::build(s, opts());
    let e = t.elapsed();
    drop(dm);
    e
}

fn table() {
    let n = 11;
    eprintln!(
        "Table 2 (one core, refinement on; medians of {n} runs, ms; {} hardware threads here)",
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
    eprintln!(
        "{:<22} {:>8} {:>8} {:>8} {:>9} {:>9} {:>9} | {:>8} {:>8} {:>8} {:>9}",
        "scene / object",
        "delete",
        "add",
        "move",
        "rebuild-",
        "rebuild",
        "delete %",
        "drag",
        "drag %",
        "release",
        "release %"
    );
    for &(scene, object) in CASES {
        let c = case(&format!("{scene}/{object}"));
        let desc = desc_of(&c.scene, c.id);
        let del = time_median(|| delete(&c).2, n);
        let (s_without, dm_without, _) = delete(&c);
        let without = (s_without, dm_without);
        let add_ms = time_median(|| add(&without, &desc), n);
        let move_ms = time_median(|| step(&c), n);
        let rebuild_without = time_median(|| build(&without.0), n);
        let rebuild = time_median(|| build(&c.scene), n);
        let d = dragged(&c);
        let drag = time_median(|| drag_frame(&d, c.id), n);
        let rel = time_median(|| release(&d, c.id), n);
        eprintln!(
            "{:<22} {:>8.2} {:>8.2} {:>8.2} {:>9.2} {:>9.2} {:>8.1}% | {:>8.2} {:>7.1}% {:>8.2} {:>8.1}%",
            format!("{scene} / {object}"),
            del,
            add_ms,
            move_ms,
            rebuild_without,
            rebuild,
            100.0 * del / rebuild,
            drag,
            100.0 * drag / rebuild,
            rel,
            100.0 * rel / rebuild
        );
    }
}

fn args() -> Vec<String> {
    CASES.iter().map(|(s, o)| format!("{s}/{o}")).collect()
}

/// Delete: the object removed and the mesh updated.
#[divan::bench(args = args(), sample_count = 10)]
fn delete_object(bencher: divan::Bencher, arg: &str) {
    let c = case(arg);
    bencher.bench(|| delete(&c));
}

/// A drag frame (extremal), after five frames of drag.
#[divan::bench(args = args(), sample_count = 10)]
fn drag_frame_extremal(bencher: divan::Bencher, arg: &str) {
    let c = case(arg);
    let d = dragged(&c);
    bencher.bench(|| drag_frame(&d, c.id));
}

/// The release (full detail) after five frames of drag.
#[divan::bench(args = args(), sample_count = 10)]
fn release_full(bencher: divan::Bencher, arg: &str) {
    let c = case(arg);
    let d = dragged(&c);
    bencher.bench(|| release(&d, c.id));
}
