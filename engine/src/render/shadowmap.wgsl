// One face of the shadow cube around the light's centre: each texel keeps the distance from
// the centre of the nearest surface seen through it.

struct Params {
    // near, far, unused, unused.
    proj: vec4<f32>,
};

@group(0) @binding(0) var<uniform> params: Params;

struct Out {
    @builtin(position) clip: vec4<f32>,
    @location(0) p: vec3<f32>,
};

// `p`: the vertex in this face's frame (x right, y up, z along the face's axis), relative to
// the light's centre; a 90-degree frustum.
@vertex
fn vs_depth(@location(0) p: vec3<f32>) -> Out {
    let near = params.proj.x;
    let far = params.proj.y;
    var o: Out;
    o.clip = vec4<f32>(p.x, p.y, (p.z - near) * far / (far - near), p.z);
    o.p = p;
    return o;
}

@fragment
fn fs_depth(i: Out) -> @location(0) vec4<f32> {
    return vec4<f32>(length(i.p), 0.0, 0.0, 0.0);
}
