//! The discontinuity mesh on the paper's scenes and the Cornell-like room: invariants, a
//! conforming mesh, exact vertex values, and the accuracy bar (DESIGN section 4).

use std::collections::HashMap;

use shadow_dm::SamplePoint;
use shadow_dm::{DiscontinuityMesh, DmOptions, ExactReference, Scene, evaluate, sample_receivers};

fn check_structure(name: &str, scene: &Scene, dm: &DiscontinuityMesh) {
    for r in dm.receivers() {
        r.sanity_check();
        let face = scene.face(r.face());
        // Triangles cover the face exactly once, and every interior edge has two triangles:
        // no cracks and no T-junctions.
        let (positions, triangles) = (r.positions(), r.triangles());
        let area: f64 = triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| positions[i as usize]);
                0.5 * (b - a).perp_dot(c - a)
            })
            .sum();
        assert!(
            (area - face.area).abs() <= 1e-9 * face.area,
            "{name}: triangles cover {area} of {}",
            face.area
        );
        let mut edges: HashMap<(u32, u32), i32> = HashMap::new();
        for t in triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *edges.entry((a, b)).or_default() += 1;
            }
        }
        let poly = &r.frame().poly;
        let on_boundary = |p: glam::DVec2| {
            (0..poly.len()).any(|i| {
                let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
                let d = (p - a).perp_dot(b - a).abs() / (b - a).length();
                d <= 1e-9 * (1.0 + a.length())
            })
        };
        for (&(a, b), &n) in &edges {
            assert_eq!(n, 1, "{name}: directed edge used twice");
            if !edges.contains_key(&(b, a)) {
                let mid = 0.5 * (positions[a as usize] + positions[b as usize]);
                if !on_boundary(mid) {
                    let cells: Vec<_> = (0..triangles.len())
                        .filter(|&t| triangles[t].contains(&a) || triangles[t].contains(&b))
                        .map(|t| r.triangle_cells()[t])
                        .collect();
                    for c in cells.iter().take(4) {
                        let poly = r.cell_polygon(*c);
                        let tris = r.triangle_cells().iter().filter(|&&t| t == *c).count();
                        eprintln!(
                            "cell {} ({} vertices, {} triangles, area {:e}): {:?}",
                            c.0,
                            poly.len(),
                            tris,
                            r.cell_area(*c),
                            poly
                        );
                    }
                    panic!(
                        "{name}: edge {a}-{b} at {:?}-{:?} has one triangle but is inside the face (T-junction or crack)",
                        positions[a as usize], positions[b as usize]
                    );
                }
            }
        }
    }
}

fn check_vertex_values(name: &str, scene: &Scene, dm: &DiscontinuityMesh) -> (usize, usize) {
    // Every DM vertex value equals E* there, except at contact vertices, whose corners carry
    // one-sided limits.
    let reference = ExactReference::new(scene);
    let (mut checked, mut contact) = (0, 0);
    for r in dm.receivers() {
        for v in 0..r.dm_vertex_count() as u32 {
            let vid = shadow_dm::VertexId(v);
            let x = r.frame().to_3d(r.vertex_position(vid));
            let touches = scene
                .faces()
                .iter()
                .enumerate()
                .any(|(i, f)| i as u32 != r.face().0 && f.is_near(x, 1e-8 * scene.size()));
            if touches {
                contact += 1;
                continue;
            }
            let values = r.vertex_values(&reference, vid);
            let exact = reference
                .irradiance_with_scratch(
                    &SamplePoint {
                        face: Some(r.face()),
                        position: x,
                        normal: r.frame().plane.normal,
                    },
                    &mut Default::default(),
                )
                .0;
            let full = reference.unoccluded(x, r.frame().plane.normal);
            for (c, e) in values {
                if r.cell(c).is_dark() {
                    assert!(
                        exact <= 1e-9 * full.max(1e-300),
                        "{name}: dark corner but E* = {exact} at {x}; {:?} umbra face {:?}",
                        r.cell(c),
                        r.cell(c)
                            .occluders()
                            .first()
                            .map(|o| scene.face(o.face).vertices.clone())
                    );
                } else {
                    if (e - exact).abs() > 1e-9 * full {
                        let sp = SamplePoint {
                            face: Some(r.face()),
                            position: x,
                            normal: r.frame().plane.normal,
                        };
                        let blockers: Vec<u32> = (0..scene.faces().len() as u32)
                            .filter(|&f| {
                                reference.irradiance_with_occluders(&sp, [shadow_dm::FaceId(f)])
                                    < full * (1.0 - 1e-9)
                            })
                            .collect();
                        let lists: Vec<Vec<u32>> = r
                            .vertex_cells(vid)
                            .map(|c| r.cell(c).occluders().iter().map(|o| o.face.0).collect())
                            .collect();
                        panic!(
                            "{name}: vertex at {x:?} on {:?}: {e} vs E* {exact}; blockers {blockers:?}; lists {lists:?}",
                            r.face()
                        );
                    }
                }
            }
            checked += 1;
        }
    }
    (checked, contact)
}

fn bar(name: &str) {
    bar_scene(name, &workspace_tests::load(name));
}

fn bar_scene(name: &str, scene: &Scene) {
    let scene = scene.clone();
    // The broad phase misses no interacting pair.
    let (interacting, pairs, unordered) = shadow_dm::check_broad_phase(&scene, 32);
    eprintln!(
        "{name}: tiling cube pairs {pairs} in order, {unordered} without, for {interacting} \
         interacting pairs"
    );
    let reference = ExactReference::new(&scene);
    let points = sample_receivers(&scene, 20_000, 1);
    let dm = DiscontinuityMesh::build(&scene, DmOptions::default());
    check_structure(name, &scene, &dm);
    workspace_tests::guard(name, &dm, &reference);
    let acc = evaluate(&reference, &points, |p| {
        dm.irradiance_at(p.face.unwrap(), p.position)
    });
    let plain = DiscontinuityMesh::build(&scene, DmOptions::unrefined());
    workspace_tests::guard(name, &plain, &reference);
    let acc0 = evaluate(&reference, &points, |p| {
        plain.irradiance_at(p.face.unwrap(), p.position)
    });
    let (checked, contact) = check_vertex_values(name, &scene, &plain);
    eprintln!(
        "{name}: refined rms {:.3}% max {:.2}% leaks {} losses {}; unrefined rms {:.3}% max {:.2}% leaks {} losses {}; {checked} vertex values exact, {contact} contact vertices",
        100.0 * acc.rms_rel,
        100.0 * acc.max_rel,
        acc.leaks,
        acc.losses,
        100.0 * acc0.rms_rel,
        100.0 * acc0.max_rel,
        acc0.leaks,
        acc0.losses
    );
    assert!(acc.rms_rel <= 0.01, "{name}: {acc:?}");
    assert!(acc.max_rel <= 0.10, "{name}: {acc:?}");
    assert_eq!((acc.leaks, acc.losses), (0, 0), "{name}: {acc:?}");
    // Enough vertices to mean something (the arrangement's meshes have fewer: cornell 73).
    assert!(checked > 50, "{name}: {checked} vertex values checked");
}

#[test]
fn fifteen_cubes() {
    bar("15cubes");
}

#[test]
fn fifteen_cubes_small_light() {
    bar("15cubes_small");
}

#[test]
fn office_a() {
    bar("officeA");
}

#[test]
fn office_b() {
    bar("officeB");
}

#[test]
fn office_cubes() {
    bar("officecubes");
}

#[test]
fn cornell_in_millimetres() {
    bar("cornell");
}

#[test]
fn furnished_interior() {
    // Thin partitions, open shelves of thin boards, chairs around tables (our own scene shaped
    // like the real interiors of issue 14).
    bar("interior");
}

/// `building_side` and `building_roof` cut down to two storeys of three bays a side (615
/// faces; the full ones are in the benchmarks): trim resting on the walls and on one another,
/// balconies of thin slabs and railings, under a light over the roof or beside a facade.
fn small_building(side: engine::scenes::BoxSide) -> Scene {
    let g = engine::scenes::building_sized(2, 3, side);
    let text = engine::scene_io::scene_gltf_string(&g);
    let loaded = engine::scene_io::load_gltf_slice(text.as_bytes(), None, "small building")
        .expect("the generated building loads");
    Scene::try_new(&loaded.desc).expect("a valid scene")
}

#[test]
fn a_building_lit_from_over_its_roof() {
    bar_scene(
        "small building_roof",
        &small_building(engine::scenes::BoxSide::Top),
    );
}

#[test]
fn a_building_lit_from_beside_a_facade() {
    bar_scene(
        "small building_side",
        &small_building(engine::scenes::BoxSide::XPlus),
    );
}

#[test]
fn a_build_on_every_thread_is_the_single_thread_build_bit_for_bit() {
    // Shadow volumes (per object), vertex values (per chunk of vertices) and refinement's
    // probes (per pass) of one receiver are shared out to every thread where there are many
    // (interior's floor and partitions have enough): the same values, so the same mesh.
    let scene = workspace_tests::load("interior");
    let build = |parallel| {
        DiscontinuityMesh::build(
            &scene,
            DmOptions {
                parallel,
                ..Default::default()
            },
        )
    };
    let (one, every) = (build(false), build(true));
    assert!(
        one.build_stats().refinement_vertices > 1000,
        "{:?}",
        one.build_stats()
    );
    assert_eq!(
        one.build_stats().refinement_probes,
        every.build_stats().refinement_probes
    );
    assert_eq!(one.build_stats().illum, every.build_stats().illum);
    assert_eq!(
        one.build_stats().pairs_examined,
        every.build_stats().pairs_examined
    );
    assert_eq!(one.receiver_count(), every.receiver_count());
    for (a, b) in one.receivers().zip(every.receivers()) {
        assert_eq!(a.face(), b.face());
        assert_eq!(a.triangles(), b.triangles(), "face {:?}", a.face());
        assert_eq!(a.positions(), b.positions(), "face {:?}", a.face());
        assert_eq!(a.corner_values(), b.corner_values(), "face {:?}", a.face());
    }
}
