// Surfaces lit by their per-vertex irradiance (interpolated across each triangle, as the
// discontinuity mesh gives it), times albedo, plus a little ambient, tone-mapped; the light
// emissive; overlays in flat colours.

struct Uniforms {
    view_proj: mat4x4<f32>,
    // x: exposure (1 / reference irradiance), y: ambient, z: 1 to encode sRGB by hand
    // (the target format is linear), w: unused.
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> u: Uniforms;

fn encode(c: vec3<f32>) -> vec3<f32> {
    if (u.params.z > 0.5) {
        return pow(max(c, vec3<f32>(0.0)), vec3<f32>(1.0 / 2.2));
    }
    return c;
}

struct SurfaceIn {
    @location(0) pos: vec3<f32>,
    @location(1) albedo: vec3<f32>,
    @location(2) irradiance: f32,
    @location(3) emit: f32,
};

struct SurfaceOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) albedo: vec3<f32>,
    @location(1) irradiance: f32,
    @location(2) emit: f32,
};

@vertex
fn vs_surface(v: SurfaceIn) -> SurfaceOut {
    var o: SurfaceOut;
    o.clip = u.view_proj * vec4<f32>(v.pos, 1.0);
    o.albedo = v.albedo;
    o.irradiance = v.irradiance;
    o.emit = v.emit;
    return o;
}

@fragment
fn fs_surface(i: SurfaceOut) -> @location(0) vec4<f32> {
    var c: vec3<f32>;
    if (i.emit > 0.5) {
        c = i.albedo;
    } else {
        let x = i.albedo * (max(i.irradiance, 0.0) * u.params.x + u.params.y);
        c = vec3<f32>(1.0) - exp(-2.0 * x);
    }
    return vec4<f32>(encode(c), 1.0);
}

struct ColorIn {
    @location(0) pos: vec3<f32>,
    @location(1) color: vec4<f32>,
};

struct ColorOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
};

@vertex
fn vs_color(v: ColorIn) -> ColorOut {
    var o: ColorOut;
    o.clip = u.view_proj * vec4<f32>(v.pos, 1.0);
    o.color = v.color;
    return o;
}

@fragment
fn fs_color(i: ColorOut) -> @location(0) vec4<f32> {
    return vec4<f32>(encode(i.color.rgb), i.color.a);
}
