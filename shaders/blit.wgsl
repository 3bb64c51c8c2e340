// A cached picture: a texture of the viewport's size, drawn earlier, copied to the viewport
// pixel for pixel. The texture holds premultiplied colour (what our pipelines leave on a
// cleared transparent target), so it is blended as such.

@group(0) @binding(0) var picture: texture_2d<f32>;

struct Out {
    @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

@vertex
fn vs_blit(@builtin(vertex_index) vi: u32) -> Out {
    // one triangle over the whole viewport: (0, 0), (2, 0), (0, 2) in uv
    let uv = vec2<f32>(f32((vi << 1u) & 2u), f32(vi & 2u));
    var out: Out;
    out.position = vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 0.0, 1.0);
    out.uv = uv;
    return out;
}

@fragment
fn fs_blit(in: Out) -> @location(0) vec4<f32> {
    let size = vec2<f32>(textureDimensions(picture));
    // pixel centres sit at (i + 0.5) / size: the texel of the same pixel
    let p = vec2<i32>(min(floor(in.uv * size), size - vec2<f32>(1.0)));
    return textureLoad(picture, p, 0);
}
