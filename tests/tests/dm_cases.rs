//! The cases of DESIGN section 6 that must not break, each a small scene of
//! `engine::scenes::cases`: the discontinuity mesh meets the accuracy bar there, its cells are
//! classified as expected, and nothing panics.

use glam::DVec3;
use shadow_dm::EdgeKind;
use shadow_dm::{
    DiscontinuityMesh, DmOptions, ExactReference, FaceId, Scene, evaluate, sample_receivers,
};

fn v(x: f64, y: f64, z: f64) -> DVec3 {
    DVec3::new(x, y, z)
}

struct Built {
    scene: Scene,
    dm: DiscontinuityMesh,
}

/// Builds the mesh and checks the accuracy bar (DESIGN section 4) over area-uniform points.
fn built(name: &str) -> Built {
    let desc = engine::scenes::cases::case(name).unwrap();
    let scene = Scene::try_new(&desc).unwrap();
    let dm = DiscontinuityMesh::build(&scene, DmOptions::default());
    for r in dm.receivers() {
        r.sanity_check();
    }
    let reference = ExactReference::new(&scene);
    let points = sample_receivers(&scene, 4000, 3);
    workspace_tests::guard(name, &dm, &reference);
    let acc = evaluate(&reference, &points, |p| {
        dm.irradiance_at(p.face.unwrap(), p.position)
    });
    eprintln!(
        "{name}: rms {:.3}% max {:.2}% leaks {} losses {}",
        100.0 * acc.rms_rel,
        100.0 * acc.max_rel,
        acc.leaks,
        acc.losses
    );
    if !(acc.rms_rel <= 0.01 && acc.max_rel <= 0.10) {
        let exact = reference.irradiance_many(&points);
        let mut w: Vec<(f64, usize)> = points
            .iter()
            .enumerate()
            .map(|(i, p)| {
                (
                    (dm.irradiance_at(p.face.unwrap(), p.position) - exact[i]).abs(),
                    i,
                )
            })
            .collect();
        w.sort_by(|a, b| b.0.total_cmp(&a.0));
        for &(d, i) in w.iter().take(5) {
            let p = &points[i];
            let r = dm.receiver(p.face.unwrap()).unwrap();
            let cell = r.locate(r.frame().to_2d(p.position));
            eprintln!(
                "  {d:.4} at {:.4} face {:?}: E* {:.4}, cell {} {:?}",
                p.position,
                p.face,
                exact[i],
                cell.0,
                r.cell(cell)
            );
        }
    }
    assert!(
        acc.rms_rel <= 0.01 && acc.max_rel <= 0.10,
        "{name}: {acc:?}"
    );
    assert_eq!((acc.leaks, acc.losses), (0, 0), "{name}: {acc:?}");
    Built { scene, dm }
}

impl Built {
    fn face(&self, object: &str, k: u32) -> FaceId {
        let o = self.scene.object_by_name(object).unwrap();
        FaceId(self.scene.object(o).first_face + k)
    }

    fn cell(&self, face: FaceId, p: DVec3) -> &shadow_dm::CellValue {
        let r = self.dm.receiver(face).unwrap();
        r.cell(r.locate(r.frame().to_2d(p)))
    }

    fn has_edge(&self, face: FaceId, kind: EdgeKind) -> bool {
        let r = self.dm.receiver(face).unwrap();
        r.carriers().iter().any(|c| c.kind == kind)
    }

    fn e(&self, face: FaceId, p: DVec3) -> (f64, f64) {
        let reference = ExactReference::new(&self.scene);
        (
            self.dm.irradiance_at(face, p),
            reference.irradiance_on(face, p),
        )
    }
}

#[test]
fn contact_shadows_under_a_box() {
    let b = built("contact");
    let f = b.face("floor", 0);
    assert!(b.has_edge(f, EdgeKind::D0));
    // Under the box: no light at all; just outside the contact edge: the exact value.
    let (inside, _) = b.e(f, v(0.0, 0.0, 0.49));
    assert!(inside <= 1e-9, "{inside}");
    let (out, exact) = b.e(f, v(0.0, 0.0, 0.501));
    assert!(
        exact > 0.01 && (out - exact).abs() <= 0.03 * exact,
        "{out} vs {exact}"
    );
}

#[test]
fn an_occluder_crossing_the_receivers_plane_and_the_lights_plane() {
    // A box sunk into the floor, and a post through the light's plane.
    let b = built("crossing_planes");
    let f = b.face("floor", 0);
    assert!(b.e(f, v(-1.1, 0.0, -0.1)).0 <= 1e-9, "inside the sunk box");
    assert!(b.has_edge(f, EdgeKind::D0));
}

#[test]
fn a_light_below_the_top_of_an_occluder_and_walls_beside_it() {
    // The light at 1.5 m beside a 2.5 m pillar; a wall beside the light reaching above its
    // plane; a card standing under the light, whose plane cuts the light (the light straddles
    // its horizon).
    let b = built("low_light_walls");
    let wall = b.face("wall", 0);
    assert!(b.scene.receives(wall));
    // Above the light's plane, the wall gets nothing: behind-light cells.
    assert!(b.cell(wall, v(-1.0, 2.0, 0.0)).behind_light());
    assert!(b.has_edge(wall, EdgeKind::LightPlane));
    let standing = b.face("standing", 0);
    assert!(b.scene.receives(standing));
}

#[test]
fn coplanar_and_nearly_coplanar_faces() {
    // The floor in two coplanar pieces, a sheet lying on it, a card 0.1 mm above it.
    let b = built("coplanar");
    // A sheet lying on the floor hides nothing (zero thickness); the hovering card does.
    let fa = b.face("floor_a", 0);
    let (e, exact) = b.e(fa, v(-0.75, 0.0, 0.75));
    assert!((e - exact).abs() <= 0.01 * exact.max(1e-9));
    let fb = b.face("floor_b", 0);
    assert!(b.e(fb, v(0.75, 0.0, 0.75)).1 <= 1e-9);
}

#[test]
fn nearly_parallel_critical_edges_thin_and_tiny_occluders() {
    let b = built("thin_tiny_parallel");
    let f = b.face("floor", 0);
    // The tiny cube's penumbra is on the floor: some cell lists it.
    let r = b.dm.receiver(f).unwrap();
    let tiny = b.scene.object_by_name("tiny").unwrap();
    assert!(
        r.cells()
            .any(|c| c.occluders().iter().any(|o| o.object == tiny))
    );
}

#[test]
fn many_overlapping_penumbrae() {
    let b = built("overlapping_penumbrae");
    let f = b.face("floor", 0);
    let r = b.dm.receiver(f).unwrap();
    assert!(r.cells().map(|c| c.occluders().len()).max().unwrap() >= 6);
}

#[test]
fn tiny_and_huge_lights() {
    let tiny = built("tiny_light");
    let f = tiny.face("floor", 0);
    assert!(
        tiny.cell(f, v(0.0, 0.0, 0.0)).is_dark(),
        "umbra under the box"
    );
    let huge = built("huge_light");
    let f = huge.face("floor", 0);
    assert!(
        !huge.cell(f, v(0.0, 0.0, 0.0)).is_dark(),
        "no umbra under a small box from a huge light"
    );
}

#[test]
fn a_light_set_into_the_ceiling() {
    let b = built("light_in_ceiling");
    // The ceiling neither receives nor blocks.
    let c = b.face("ceiling", 0);
    assert!(!b.scene.receives(c) && b.dm.receiver(c).is_none());
    let f = b.face("floor", 0);
    let (e, exact) = b.e(f, v(1.5, 0.0, 1.5));
    assert!(exact > 0.0 && (e - exact).abs() <= 0.01 * exact);
}

#[test]
fn open_cards_and_bottomless_boxes() {
    let b = built("open_geometry");
    let f = b.face("floor", 0);
    assert!(!b.scene.objects()[1].closed);
    assert!(
        b.e(f, v(0.9, 0.0, -0.1)).0 <= 1e-9,
        "inside the bottomless box"
    );
    assert!(
        b.e(f, v(-1.0, 0.0, 0.0)).0 <= 1e-9,
        "under the back-facing card"
    );
}

#[test]
fn millimetres_and_metres_give_the_same_mesh_values() {
    let scene_at =
        |name: &str| Scene::try_new(&engine::scenes::cases::case(name).unwrap()).unwrap();
    let (m, mm) = (scene_at("metres"), scene_at("millimetres"));
    let (dm, dmm) = (
        DiscontinuityMesh::build(&m, DmOptions::default()),
        DiscontinuityMesh::build(&mm, DmOptions::default()),
    );
    let (rm, rmm) = (ExactReference::new(&m), ExactReference::new(&mm));
    let points = sample_receivers(&m, 2000, 9);
    let points_mm: Vec<_> = points
        .iter()
        .map(|p| shadow_dm::SamplePoint {
            position: p.position * 1000.0,
            ..*p
        })
        .collect();
    workspace_tests::guard("metres", &dm, &rm);
    workspace_tests::guard("millimetres", &dmm, &rmm);
    let a = evaluate(&rm, &points, |p| {
        dm.irradiance_at(p.face.unwrap(), p.position)
    });
    let b = evaluate(&rmm, &points_mm, |p| {
        dmm.irradiance_at(p.face.unwrap(), p.position)
    });
    eprintln!("metres: {a:?}\nmillimetres: {b:?}");
    // Tolerances are relative, so both meet the bar, with the same structure (up to decisions
    // that rounding flips) and nearly the same error.
    for acc in [a, b] {
        assert!(
            acc.rms_rel <= 0.01 && acc.max_rel <= 0.10 && acc.leaks == 0 && acc.losses == 0,
            "{acc:?}"
        );
    }
    assert!((a.e_max - b.e_max).abs() <= 1e-9 * a.e_max);
    assert!(
        (a.rms_rel - b.rms_rel).abs() <= 0.2 * a.rms_rel.max(b.rms_rel),
        "{} vs {}",
        a.rms_rel,
        b.rms_rel
    );
    let cells = |d: &DiscontinuityMesh| d.build_stats().cells as f64;
    assert!(
        (cells(&dm) - cells(&dmm)).abs() <= 0.02 * cells(&dm),
        "{} vs {} cells",
        cells(&dm),
        cells(&dmm)
    );
}

/// Regression (property test, seed 0xd1c0): a thin box passing through the light polygon. Its
/// back faces are then seen from the part of the light inside it, so they are not culled.
#[test]
fn an_occluder_through_the_light() {
    let b = built("through_the_light");
    assert!(!b.scene.culls_back_faces(shadow_dm::ObjectId(1)));
    let f = b.face("floor", 0);
    let (e, exact) = b.e(f, v(-3.0, 0.0, 3.0) * 0.999);
    assert!((e - exact).abs() <= 1e-6 + 0.01 * exact, "{e} vs {exact}");
}

#[test]
fn a_thin_slab_is_dark_where_it_hides_the_light_though_no_face_of_it_does() {
    let b = built("thin_slabs");
    let f = b.face("floor", 0);
    // Behind slab x3 (z 1.6 .. 1.7): its top and its side each leave part of the light
    // visible from here, the slab as a whole none. The paper's per-face umbrae left this
    // inside a penumbra cell, interpolated to 0.009 (a leak).
    let p = v(-0.6859, 0.0, 1.934);
    let (mesh, exact) = b.e(f, p);
    assert!(exact <= 1e-12, "{exact}");
    assert!(mesh <= 1e-12, "{mesh}");
    assert!(b.cell(f, p).is_dark());
}

#[test]
fn a_box_a_hair_above_the_floor_darkens_the_floor_under_it() {
    let b = built("hovering");
    let f = b.face("floor", 0);
    // Under the box, a millimetre in from its edge: the light is hidden by its bottom, whose
    // umbra line runs a tenth of a millimetre inside its penumbra line. On another mesher's
    // `wall` model a sliver of a cell corner outside such an umbra sent the whole cell to the
    // penumbra side (a leak; `dmtree::receiver`'s unit test pins the rule).
    let (mesh, exact) = b.e(f, v(-0.058, 0.0, -0.9));
    assert!(exact <= 1e-12 && mesh <= 1e-9, "{mesh} vs {exact}");
}

#[test]
fn several_lights_from_every_side_and_one_whose_plane_cuts_the_floor() {
    let b = built("several_lights");
    assert_eq!(b.scene.lights().len(), 3);
    let f = b.face("floor", 0);
    // Under the box's middle: every light hidden (the wall light is too low to see under it).
    let (mesh, exact) = b.e(f, v(0.0, 0.0, 0.0));
    assert!(exact <= 1e-12 && mesh <= 1e-9, "{mesh} vs {exact}");
    // Behind the wall light's plane (x > -2) the floor gets none of it; in front, some: the
    // mesh follows the exact sum on both sides, within the refinement's tolerance.
    let tol = b.dm.refine_tolerance().unwrap();
    for x in [-2.3, -1.7] {
        let (mesh, exact) = b.e(f, v(x, 0.0, 1.5));
        assert!(
            (mesh - exact).abs() <= 2.0 * tol,
            "{x}: {mesh} vs {exact} (tolerance {tol})"
        );
    }
}
