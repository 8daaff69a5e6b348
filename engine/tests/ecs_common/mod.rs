//! What the ECS tests share.

use engine::lit_mesh::{receiver_mesh, unlit_mesh};
use engine::prelude::*;
use shadow_dm::FaceId;

/// Every buffer equals the mesh of its receiver as it is now (none is stale).
pub fn assert_buffers_current(app: &ShadowApp) {
    let sw = app.world.resource::<ShadowWorld>();
    let vb = app.world.resource::<VertexBuffers>();
    assert_eq!(vb.receivers.len(), sw.scene.faces().len());
    for (i, b) in vb.receivers.iter().enumerate() {
        let now = sw
            .dm
            .receiver(FaceId(i as u32))
            .map(|r| receiver_mesh(&sw.scene, r));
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
