//! `EvaluationCounts`: what a build's evaluations from lists were. One test in its own binary,
//! as the counts are the process's.

use glam::DVec3;
use shadow_dm::{
    DiscontinuityMesh, DmOptions, Evaluation, EvaluationCounts, LightDesc, ObjectDesc, Scene,
    SceneDesc,
};

/// Two boxes, one floating over the other's shadow (overlapping shadows), and a tilted card.
fn scene() -> Scene {
    let mut objects = vec![ObjectDesc::square_floor(3.0).fixed()];
    objects.push(ObjectDesc::cuboid(
        "low",
        DVec3::new(-0.4, 0.0, -0.3),
        DVec3::new(0.2, 0.5, 0.3),
    ));
    objects.push(ObjectDesc::cuboid(
        "high",
        DVec3::new(-0.2, 1.0, -0.2),
        DVec3::new(0.5, 1.3, 0.4),
    ));
    objects.push(ObjectDesc::quad(
        "card",
        [
            DVec3::new(0.8, 0.6, 0.5),
            DVec3::new(1.4, 0.7, 0.5),
            DVec3::new(1.4, 0.9, 1.1),
            DVec3::new(0.8, 0.8, 1.1),
        ],
    ));
    let light = LightDesc::rectangle(
        DVec3::new(0.2, 2.5, 0.0),
        DVec3::new(0.5, 0.0, 0.0),
        DVec3::new(0.0, 0.0, 0.4),
        1.0,
    );
    Scene::try_new(&SceneDesc {
        objects,
        lights: vec![light],
    })
    .unwrap()
}

fn counts_of_build(scene: &Scene, evaluation: Evaluation) -> (EvaluationCounts, DiscontinuityMesh) {
    EvaluationCounts::take();
    let opts = DmOptions {
        evaluation,
        ..DmOptions::default()
    };
    let dm = DiscontinuityMesh::build(scene, opts.on_one_thread());
    (EvaluationCounts::take(), dm)
}

#[test]
fn counts_say_how_each_evaluation_went() {
    let scene = scene();
    let (k, dm) = counts_of_build(&scene, Evaluation::Kernel);
    let stats = dm.build_stats();
    // Every vertex value not lit or dark and every probe is an evaluation (a contact's
    // one-sided limit adds one; a vertex hidden from the light by its horizon none).
    assert!(k.evaluations > 0);
    assert!(k.evaluations as usize <= 2 * (stats.illum.vertices + stats.refinement_probes));
    assert_eq!(k.evaluations, k.kept + k.rewalked + k.fresh + k.general);
    assert_eq!(k.general, 0);
    assert!(k.kept > 0 && k.fresh > 0, "{k:?}");
    assert!(k.overlapping > 0 && k.overlapping <= k.evaluations, "{k:?}");
    assert!(k.kept_ns > 0 && k.fresh_ns > 0, "{k:?}");
    // Nothing is counted but evaluations from lists: none left over, none from the
    // reference's own path.
    assert_eq!(EvaluationCounts::take(), EvaluationCounts::default());
    let e = shadow_dm::ExactReference::new(&scene);
    let _ = e.irradiance_many(&shadow_dm::sample_receivers(&scene, 50, 1));
    assert_eq!(EvaluationCounts::take().evaluations, 0);

    let (g, _) = counts_of_build(&scene, Evaluation::General);
    assert_eq!(g.evaluations, k.evaluations, "the same points valued");
    assert_eq!(g.general, g.evaluations);
    assert_eq!((g.kept, g.rewalked, g.fresh, g.projective), (0, 0, 0, 0));
    assert_eq!(g.overlapping, k.overlapping, "the same shadows overlap");
    let shown = k.to_string();
    assert!(shown.contains("kept structure") && !shown.contains("general path"));
}
