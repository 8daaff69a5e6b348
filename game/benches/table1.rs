//! The paper's Table 1 per scene (benchmarked here, in `game`, so that the library is built
//! without its strict checks), its Figure 16 growth curve (1 to 15 cubes), `15cubes` under
//! one light and under three, the scaled cube scenes and the apartment block under a light
//! beside it or over its roof, and the evaluation kernel against the general path: building
//! the discontinuity mesh on one core. Run with `cargo bench -p game --bench table1`; the phase breakdown of one build
//! is printed before each scene's timings.

use shadow_dm::{DiscontinuityMesh, DmOptions, Scene};

fn main() {
    print_machine();
    divan::main();
}

fn print_machine() {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    eprintln!(
        "machine: {cpu}, {} hardware threads; builds below use one thread",
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
}

fn load(name: &str) -> Scene {
    let l = engine::scenes::load_builtin(name)
        .expect("a built-in scene")
        .expect("loads");
    Scene::try_new(&l.desc).expect("valid")
}

/// The first `n` cubes of `15cubes` in its room (as the paper grew its scene).
fn cubes(n: usize) -> Scene {
    let mut g = engine::scenes::generate("15cubes").expect("built in");
    let room = g.nodes.iter().filter(|x| x.is_static).count();
    g.nodes.truncate(room + n);
    let text = engine::scene_io::scene_gltf_string(&g);
    let l = engine::scene_io::load_gltf_slice(text.as_bytes(), None, "cubes").expect("loads");
    Scene::try_new(&l.desc).expect("valid")
}

fn one_core(refine: bool) -> DmOptions {
    let mut o = DmOptions {
        parallel: false,
        ..Default::default()
    };
    if !refine {
        o.refine = None;
    }
    o
}

fn report(label: &str, scene: &Scene) {
    let dm = DiscontinuityMesh::build(scene, one_core(true));
    let s = &dm.build_stats();
    let t = &s.times;
    let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
    eprintln!(
        "{label}: {} faces, {} receivers | total {:.2} ms: ordering {:.2}, make SVs {:.2}, add to TC {:.2}, single DM {:.2}, merge DMs {:.2}, mesh {:.2}, illuminate {:.2}, refinement {:.2} | pairs {} examined / {} interacting | cells {} | DM vertices {}, refinement vertices {}, triangles {} | comparisons per DM vertex {:.2}",
        scene.faces().len(),
        s.receivers,
        ms(t.total),
        ms(t.order),
        ms(t.make_svs),
        ms(t.add_to_tc),
        ms(t.single_dm),
        ms(t.merge_dms),
        ms(t.mesh),
        ms(t.illuminate),
        ms(t.refine),
        s.pairs_examined,
        s.pairs_interacting,
        s.cells,
        s.dm_vertices,
        s.refinement_vertices,
        s.triangles,
        s.illum.comparisons as f64 / s.illum.vertices.max(1) as f64
    );
}

const PAPER: &[&str] = &[
    "15cubes",
    "15cubes_small",
    "officeA",
    "officeB",
    "officecubes",
    "cornell",
];

/// Table 1: each paper scene, with refinement (the default) and without.
#[divan::bench(args = PAPER, sample_count = 10)]
fn table1(bencher: divan::Bencher, name: &str) {
    let scene = load(name);
    report(name, &scene);
    bencher.bench(|| DiscontinuityMesh::build(&scene, one_core(true)));
}

/// The same without refinement: the discontinuity mesh alone.
#[divan::bench(args = PAPER, sample_count = 10)]
fn table1_no_refinement(bencher: divan::Bencher, name: &str) {
    let scene = load(name);
    bencher.bench(|| DiscontinuityMesh::build(&scene, one_core(false)));
}

/// Several lights: `15cubes` under its one light and under three (`15cubes_lights`): what the
/// lights' meshes and their overlay cost.
#[divan::bench(args = ["15cubes", "15cubes_lights"], sample_count = 10)]
fn lights(bencher: divan::Bencher, name: &str) {
    let scene = load(name);
    report(name, &scene);
    bencher.bench(|| DiscontinuityMesh::build(&scene, one_core(true)));
}

/// Figure 16: 1 to 15 cubes in the 15cubes room.
#[divan::bench(args = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15], sample_count = 10)]
fn growth(bencher: divan::Bencher, n: usize) {
    let scene = cubes(n);
    bencher.bench(|| DiscontinuityMesh::build(&scene, one_core(true)));
}

/// The scaled cube scenes (about 1k and 10k polygons).
#[divan::bench(
    args = ["cubes_1k", "cubes_10k", "building_side", "building_roof"],
    sample_count = 1,
    sample_size = 1
)]
fn scaled(bencher: divan::Bencher, name: &str) {
    let scene = load(name);
    report(name, &scene);
    bencher.bench(|| DiscontinuityMesh::build(&scene, one_core(true)));
}

/// A furnished interior of our own (thin partitions, shelves, chairs: 741 faces), shaped like
/// the real scenes that grow meshes the most.
#[divan::bench(args = ["interior"], sample_count = 5)]
fn interior(bencher: divan::Bencher, name: &str) {
    let scene = load(name);
    report(name, &scene);
    bencher.bench(|| DiscontinuityMesh::build(&scene, one_core(true)));
}

/// The Khronos 2CylinderEngine from Debian's `assimp-testmodels`, cropped to its first small
/// parts (about 1,500 faces) under a light over them (skipped, with a line, without the
/// package).
#[divan::bench(sample_count = 5)]
fn khronos_engine_crop(bencher: divan::Bencher) {
    let path = "/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb";
    let Ok(loaded) = engine::scene_io::load_gltf(std::path::Path::new(path)) else {
        eprintln!("khronos_engine_crop: {path} missing (apt-get install assimp-testmodels)");
        return;
    };
    let desc = engine::scenes::crop_under_light(loaded.desc, 1500, 600);
    let scene = Scene::try_new(&desc).expect("a valid crop");
    report("khronos_engine_crop", &scene);
    bencher.bench(|| DiscontinuityMesh::build(&scene, one_core(true)));
}

/// The evaluation kernel against the general path (`DmOptions::evaluation`), timed in one run:
/// the same builds, their vertex values and probes computed one way or the other.
#[divan::bench(
    args = [
        "15cubes/general", "15cubes/kernel",
        "officeA/general", "officeA/kernel",
        "interior/general", "interior/kernel",
    ],
    sample_count = 5
)]
fn evaluation(bencher: divan::Bencher, arg: &str) {
    let (name, how) = arg.split_once('/').expect("scene/evaluation");
    let scene = load(name);
    let evaluation = match how {
        "kernel" => shadow_dm::Evaluation::Kernel,
        _ => shadow_dm::Evaluation::General,
    };
    let opts = DmOptions {
        evaluation,
        ..one_core(true)
    };
    bencher.bench(|| DiscontinuityMesh::build(&scene, opts));
}
