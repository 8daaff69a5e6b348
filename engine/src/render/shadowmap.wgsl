// The shadow map from the light's centre: each texel keeps the depth (distance along the
// light's normal) of the nearest surface seen through it.

struct Params {
    // 1 / tan(half field of view), near, far, unused.
    proj: vec4<f32>,
};

@group(0) @binding(0) var<uniform> params: Params;

struct Out {
    @builtin(position) clip: vec4<f32>,
    @location(0) depth: f32,
};

// `p`: the vertex in the light's frame (x, y across the light, z along its normal).
@vertex
fn vs_depth(@location(0) p: vec3<f32>) -> Out {
    let k = params.proj.x;
    let near = params.proj.y;
    let far = params.proj.z;
    var o: Out;
    o.clip = vec4<f32>(p.x * k, p.y * k, (p.z - near) * far / (far - near), p.z);
    o.depth = p.z;
    return o;
}

@fragment
fn fs_depth(i: Out) -> @location(0) vec4<f32> {
    return vec4<f32>(i.depth, 0.0, 0.0, 0.0);
}
