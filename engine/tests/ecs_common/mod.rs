//! What the ECS tests share (each test crate uses a part of it).
#![allow(dead_code)]

use engine::lit_mesh::{receiver_mesh, unlit_mesh};
use engine::prelude::*;
use shadow_dm::{DiscontinuityMesh, DmOptions, FaceId, sample_receivers};

/// How the mesh compares with one built from scratch for the scene as it is now.
pub struct AgainstRebuild {
    /// The largest difference at the points asked.
    pub worst: f64,
    /// Cells: (the mesh's, the rebuild's).
    pub cells: (usize, usize),
    /// Receivers: (the mesh's, the rebuild's).
    pub receivers: (usize, usize),
}

/// The mesh against one built from scratch with `opts` for the scene as it is now (every
/// receiver sanity-checked first), at `points` points (seed `seed`).
pub fn against_rebuild(
    app: &ShadowApp,
    opts: DmOptions,
    points: usize,
    seed: u64,
) -> AgainstRebuild {
    let sw = app.world.resource::<ShadowWorld>();
    for r in sw.dm.receivers() {
        r.sanity_check();
    }
    let fresh = DiscontinuityMesh::build(&sw.scene, opts);
    let worst = sample_receivers(&sw.scene, points, seed)
        .iter()
        .map(|p| {
            let f = p.face.unwrap();
            (sw.dm.irradiance_at(f, p.position) - fresh.irradiance_at(f, p.position)).abs()
        })
        .fold(0.0, f64::max);
    AgainstRebuild {
        worst,
        cells: (sw.dm.counts().cells, fresh.counts().cells),
        receivers: (sw.dm.receiver_count(), fresh.receiver_count()),
    }
}

/// Every buffer equals the mesh of its receiver as it is now (none is stale).
pub fn assert_buffers_current(app: &ShadowApp) {
    let sw = app.world.resource::<ShadowWorld>();
    let vb = app.world.resource::<VertexBuffers>();
    assert_eq!(vb.receivers.len(), sw.scene.faces().len());
    for (i, b) in vb.receivers.iter().enumerate() {
        let now = sw.shown_mesh(FaceId(i as u32));
        assert!(
            now == sw
                .dm
                .receiver(FaceId(i as u32))
                .map(|r| receiver_mesh(&sw.scene, r))
                || sw
                    .shadows_at
                    .is_some_and(|(x, _)| sw.scene.face(FaceId(i as u32)).object == x),
            "face {i}: only the object whose shadows lag is placed apart"
        );
        assert!(*b == now, "buffer of face {i} is stale");
        // A face of an object in the scene that receives no light has its polygon, unlit.
        let f = FaceId(i as u32);
        let live = !sw.scene.object(sw.scene.face(f).object).removed;
        let unlit = (now.is_none() && live).then(|| unlit_mesh(&sw.scene, f));
        assert!(vb.unlit[i] == unlit, "unlit buffer of face {i} is stale");
        assert!(
            vb.face(f).is_some() == live,
            "face {i}: a buffer iff its object is in the scene"
        );
    }
}

/// The mesh's content hash.
pub fn hash(app: &ShadowApp) -> u64 {
    app.world.resource::<ShadowWorld>().dm.content_hash()
}

/// What the last frame did.
pub fn frame(app: &ShadowApp) -> ShadowFrame {
    app.world.resource::<ShadowFrame>().clone()
}

/// Releases `e` in each app and waits for what is pending.
pub fn release_and_complete(apps: [&mut ShadowApp; 2], e: Entity) {
    for a in apps {
        a.send(DragEnd(e));
        a.frame();
        a.complete_pending();
    }
}

/// The mesh agrees with one built from scratch with `opts` for the scene as it is now
/// (2,000 points, seed 5): values within 1e-12, the same cells.
pub fn assert_equals_rebuild(app: &ShadowApp, opts: DmOptions) {
    let d = against_rebuild(app, opts, 2000, 5);
    let worst = d.worst;
    assert!(worst <= 1e-12, "the mesh differs from a rebuild by {worst}");
    assert_eq!(d.cells.0, d.cells.1);
}
