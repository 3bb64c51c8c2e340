// egui's own triangles (text, widget frames) of the layer we draw ourselves.
// Same vertex format and blending as egui-wgpu, but nothing in the fragment stage that the pixel
// does not need: a software rasteriser runs every branch of a shader under a mask, so egui-wgpu's
// optional manual filtering and dithering cost every pixel even when switched off.
// One entry point per target kind (gamma or sRGB), chosen when the pipeline is built.

struct Globals {
    // Size of the target in points (egui's units): positions arrive in points.
    screen_points: vec2<f32>,
    _pad: vec2<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;
@group(0) @binding(1) var atlas: texture_2d<f32>;
@group(0) @binding(2) var atlas_sampler: sampler;

struct VertexOut {
    @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
    // Premultiplied colour in gamma space, 0..1.
    @location(1) color: vec4<f32>,
};

@vertex
fn vs_main(
    @location(0) pos: vec2<f32>,
    @location(1) uv: vec2<f32>,
    @location(2) color: u32,
) -> VertexOut {
    var out: VertexOut;
    let ndc = vec2<f32>(2.0 * pos.x / globals.screen_points.x - 1.0, 1.0 - 2.0 * pos.y / globals.screen_points.y);
    out.position = vec4<f32>(ndc, 0.0, 1.0);
    out.uv = uv;
    out.color = vec4<f32>(
        f32(color & 255u),
        f32((color >> 8u) & 255u),
        f32((color >> 16u) & 255u),
        f32(color >> 24u),
    ) / 255.0;
    return out;
}

// Non-sRGB target (egui's usual case): gamma values go out as they are.
@fragment
fn fs_gamma(in: VertexOut) -> @location(0) vec4<f32> {
    return in.color * textureSample(atlas, atlas_sampler, in.uv);
}

// sRGB target: the hardware encodes, so the colour goes out linear.
@fragment
fn fs_linear(in: VertexOut) -> @location(0) vec4<f32> {
    let c = in.color * textureSample(atlas, atlas_sampler, in.uv);
    let lo = c.rgb / 12.92;
    let hi = pow((c.rgb + vec3<f32>(0.055)) / 1.055, vec3<f32>(2.4));
    return vec4<f32>(select(hi, lo, c.rgb <= vec3<f32>(0.04045)), c.a);
}
