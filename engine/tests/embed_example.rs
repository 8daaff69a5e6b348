//! The embedding example (`examples/embed.rs`) runs, and its world ends as it should: the drag
//! released, the crate spawned, every buffer uploaded at least once.

#[path = "../examples/embed.rs"]
mod embed;

use engine::prelude::*;

#[test]
fn the_embedding_example_runs() {
    let mut world = embed::run(12);
    let mut names = world.query::<(&ObjectName, Option<&Dragging>)>();
    let all: Vec<(String, bool)> = names
        .iter(&world)
        .map(|(n, d)| (n.0.clone(), d.is_some()))
        .collect();
    assert!(
        all.iter().any(|(n, _)| n == "crate"),
        "the crate was not spawned"
    );
    assert!(all.iter().all(|(_, d)| !d), "a drag was left on");
    let sw = world.resource::<ShadowWorld>();
    let cube = sw.scene.object_by_name("cube3").unwrap();
    assert_ne!(sw.scene.object(cube).transform, glam::DAffine3::IDENTITY);
    assert!(
        world.resource::<VertexBuffers>().dirty.is_empty(),
        "the renderer took every upload"
    );
}
