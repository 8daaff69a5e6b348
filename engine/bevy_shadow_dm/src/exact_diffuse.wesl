// The receivers' fragment shader: Bevy's StandardMaterial lighting (the RectLight loop left out
// by the material's specialisation), plus the exact diffuse term as emitted light, so that the
// camera's exposure applies to it as to every light.
import bevy_pbr::render::{
    pbr_fragment::pbr_input_from_standard_material,
    pbr_functions::alpha_discard,
    forward_io::{VertexOutput, FragmentOutput},
    pbr_functions::{apply_pbr_lighting, main_pass_post_lighting_processing},
};

struct ExactDiffuse {
    tint: vec4<f32>,
}

@group(constants::MATERIAL_BIND_GROUP) @binding(100)
var<uniform> exact_diffuse: ExactDiffuse;

const INV_PI: f32 = 0.31830988618379067;

@fragment
fn fragment(
    vertex_output: VertexOutput,
    @builtin(front_facing) is_front: bool,
) -> FragmentOutput {
    var in = vertex_output;
    // The exact irradiance is the vertex colour's red channel; the colour is the material's.
    var e = 0.0;
@if(VERTEX_COLORS) {
    e = in.color.r;
    in.color = vec4<f32>(1.0);
}
    var pbr_input = pbr_input_from_standard_material(in, is_front);
    pbr_input.material.base_color = alpha_discard(
        pbr_input.material.flags,
        pbr_input.material.alpha_cutoff,
        pbr_input.material.base_color
    );
    let albedo = pbr_input.material.base_color.rgb * (1.0 - pbr_input.material.metallic);
    let exact = albedo * exact_diffuse.tint.rgb * (e * INV_PI);
    pbr_input.material.emissive = vec4<f32>(pbr_input.material.emissive.rgb + exact, 1.0);

    var out: FragmentOutput;
    out.color = apply_pbr_lighting(pbr_input);
    out.color = main_pass_post_lighting_processing(pbr_input, out.color);
    return out;
}
