//! The receivers' material: Bevy's `StandardMaterial`, shaded by Bevy's lights as usual but
//! for the RectLights, whose term is replaced by the exact diffuse one: albedo times the exact
//! irradiance over π, times the lights' colour.

use bevy::mesh::MeshVertexBufferLayoutRef;
use bevy::pbr::{
    ExtendedMaterial, MaterialExtension, MaterialExtensionKey, MaterialExtensionPipeline,
};
use bevy::prelude::*;
use bevy::render::render_resource::{
    AsBindGroup, RenderPipelineDescriptor, SpecializedMeshPipelineError,
};
use bevy::shader::{ShaderDefVal, ShaderRef};

/// The material of the meshes the plugin keeps per receiver.
pub type ExactMaterial = ExtendedMaterial<StandardMaterial, ExactDiffuse>;

/// What [`ExactMaterial`] adds to a `StandardMaterial`: the exact diffuse term, whose
/// irradiance rides in the mesh's vertex colour ([`crate::irradiance`]).
#[derive(Asset, AsBindGroup, TypePath, Debug, Clone, Default)]
pub struct ExactDiffuse {
    /// The lights' linear colour (largest component 1; radiance-weighted over the lights).
    #[uniform(100)]
    pub tint: Vec4,
}

pub(crate) const SHADER: &str = "embedded://bevy_shadow_dm/exact_diffuse.wesl";

impl MaterialExtension for ExactDiffuse {
    fn fragment_shader() -> ShaderRef {
        SHADER.into()
    }

    /// Bevy's RectLight loop is left out of these surfaces' shading (its diffuse term would
    /// light them through every shadow; its specular highlight, unshadowed as well, goes
    /// with it); the exact diffuse term takes its place.
    fn specialize(
        _pipeline: &MaterialExtensionPipeline,
        descriptor: &mut RenderPipelineDescriptor,
        _layout: &MeshVertexBufferLayoutRef,
        _key: MaterialExtensionKey<Self>,
    ) -> Result<(), SpecializedMeshPipelineError> {
        if let Some(f) = descriptor.fragment.as_mut() {
            f.shader_defs
                .retain(|d| !matches!(d, ShaderDefVal::Bool(n, _) if n == "AREA_LIGHT_LUTS"));
        }
        Ok(())
    }
}
