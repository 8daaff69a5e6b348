//! The shadow system in an ECS (bevy_ecs): entities with a [`components::Transform`] and a
//! [`components::ShadowObject`]; transform changes become incremental updates of the
//! discontinuity mesh (extremal detail while [`components::Dragging`], full on release);
//! spawns and despawns; CPU vertex buffers rewritten only for the receivers that changed. No
//! window and no GPU: a renderer reads [`components::VertexBuffers`] and uploads the dirty ones.

pub mod components;
pub mod pending;
pub mod plugin;
pub mod systems;
