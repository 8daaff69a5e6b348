//! The arrangement on small scenes: a receiver's mesh grows with the shadows on it (two shadows
//! far apart cost what each costs alone), and an occluder's surface cut into more faces casts
//! no discontinuities where it goes on unbroken (a box whose faces are each split in four casts
//! nearly the shadow of a box, where the tree casts every split line's). Both meet the accuracy
//! bar.

use glam::DVec3;
use shadow_dm::{
    DiscontinuityMesh, DmOptions, ExactReference, FaceDesc, LightDesc, ObjectDesc, Scene,
    SceneDesc, Structure, evaluate, sample_receivers,
};

fn floor() -> ObjectDesc {
    ObjectDesc::quad(
        "floor",
        [
            DVec3::new(-4.0, 0.0, 4.0),
            DVec3::new(4.0, 0.0, 4.0),
            DVec3::new(4.0, 0.0, -4.0),
            DVec3::new(-4.0, 0.0, -4.0),
        ],
    )
    .fixed()
}

fn light() -> LightDesc {
    LightDesc::rectangle(
        DVec3::new(0.0, 3.0, 0.0),
        DVec3::new(0.6, 0.0, 0.0),
        DVec3::new(0.0, 0.0, 0.4),
        1.0,
    )
}

fn scene(objects: Vec<ObjectDesc>) -> Scene {
    let mut all = vec![floor()];
    all.extend(objects);
    Scene::try_new(&SceneDesc {
        objects: all,
        lights: vec![light()],
    })
    .unwrap()
}

/// A box turned a little about y, standing on the floor at `(x, z)`.
fn standing(name: &str, x: f64, z: f64) -> ObjectDesc {
    let mut b = ObjectDesc::cuboid(name, DVec3::new(-0.3, 0.0, -0.2), DVec3::new(0.3, 0.5, 0.2));
    let (s, c) = 0.3f64.sin_cos();
    for f in &mut b.faces {
        for v in &mut f.vertices {
            *v = DVec3::new(c * v.x + s * v.z + x, v.y, -s * v.x + c * v.z + z);
        }
    }
    b
}

/// The same box with each face split into four quads (shared edges on exact coordinates).
fn split_in_four(b: ObjectDesc) -> ObjectDesc {
    let faces = b
        .faces
        .iter()
        .flat_map(|f| {
            let [a, b, c, d] = [0, 1, 2, 3].map(|i| f.vertices[i]);
            let (ab, bc, cd, da) = ((a + b) * 0.5, (b + c) * 0.5, (c + d) * 0.5, (d + a) * 0.5);
            let m = (ab + cd) * 0.5;
            [
                vec![a, ab, m, da],
                vec![ab, b, bc, m],
                vec![m, bc, c, cd],
                vec![da, m, cd, d],
            ]
            .map(FaceDesc::new)
        })
        .collect();
    ObjectDesc { faces, ..b }
}

fn floor_counts(s: &Scene, structure: Structure) -> (usize, usize) {
    let dm = DiscontinuityMesh::build(
        s,
        DmOptions {
            refine: None,
            structure,
            ..Default::default()
        },
    );
    let r = dm.receiver(shadow_dm::FaceId(0)).unwrap();
    r.sanity_check();
    (r.cell_count(), r.dm_vertex_count())
}

fn meets_the_bar(s: &Scene) {
    let dm = DiscontinuityMesh::build(s, DmOptions::default());
    let reference = ExactReference::new(s);
    let points = sample_receivers(s, 4000, 3);
    if let Err(e) = shadow_dm::check_mesh(&dm, &reference) {
        panic!("{e}");
    }
    let acc = evaluate(&reference, &points, |p| {
        dm.irradiance_at(p.face.unwrap(), p.position)
    });
    assert!(
        acc.rms_rel <= 0.003 && acc.max_rel <= 0.05 && acc.leaks == 0 && acc.losses == 0,
        "{acc:?}"
    );
}

#[test]
fn two_shadows_far_apart_cost_what_each_costs_alone() {
    let (left, right) = (standing("left", -2.0, -1.0), standing("right", 2.0, 1.5));
    let s = Structure::Arrangement;
    let a = floor_counts(&scene(vec![left.clone()]), s).0;
    let b = floor_counts(&scene(vec![right.clone()]), s).0;
    let both = floor_counts(&scene(vec![left.clone(), right.clone()]), s).0;
    // The floor alone is two cells (triangles); each shadow adds its own.
    assert!(both <= a + b, "{a} + {b} cells alone, {both} together");
    meets_the_bar(&scene(vec![left, right]));
}

#[test]
fn a_box_split_into_more_faces_casts_the_shadow_of_a_box() {
    let plain = scene(vec![standing("box", 0.3, 0.2)]);
    let split = scene(vec![split_in_four(standing("box", 0.3, 0.2))]);
    assert_eq!(split.faces().len(), 1 + 24);
    let (_, v_plain) = floor_counts(&plain, Structure::Arrangement);
    let (_, v_split) = floor_counts(&split, Structure::Arrangement);
    // The split faces' shadows meet along edges where the surface goes on, and those edges
    // cast nothing; nor do the outline's midpoints, corners on a straight crease. What is left
    // are the vertices where the split outline's pieces meet (39 floor vertices for the box, 61
    // for the split one). The tree casts every split line's penumbra and internal edges (1,054).
    let (_, v_tree) = floor_counts(&split, Structure::Tree);
    eprintln!(
        "floor DM vertices: box {v_plain}, split box {v_split}, split box as a tree {v_tree}"
    );
    assert!(
        v_split <= 2 * v_plain,
        "{v_split} vertices for the split box, {v_plain} for the box"
    );
    assert!(v_tree > 5 * v_split, "{v_tree} vs {v_split}");
    meets_the_bar(&plain);
    meets_the_bar(&split);
}
