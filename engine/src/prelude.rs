//! What an app embedding the shadow system usually needs, bevy_ecs's prelude included.

pub use bevy_ecs::prelude::*;

pub use crate::shadow::components::{
    AreaLight, DespawnObject, DragEnd, DragStart, Draggable, Dragging, LightIndex, ObjectName,
    ShadowFrame, ShadowObject, ShadowWorld, SpawnObject, Static, Transform, VertexBuffers,
};
pub use crate::shadow::pending::{Completion, ShadowBudget};
pub use crate::shadow::plugin::{
    ShadowApp, ShadowSet, add_buffer_systems, add_shadow_resources, add_shadow_systems,
};
