// Curves: thick anti-aliased segments (capsules), dashes, circle markers and filled rects.
// One quad per primitive (four vertices that repeat the primitive, drawn with a shared index
// buffer rather than instancing, which is slow on software rasterisers); coverage comes from the
// distance of the pixel to the primitive, so joins are round and edges are smooth without MSAA.
// Each kind has its own entry points (and pipeline), so no fragment pays for another kind's math.
// Quads reach exactly half a pixel beyond the shape: that is where the coverage ramp ends, and
// pixels are sampled at their centres, so no lit pixel is left out.

struct Globals {
    // Size of the viewport (the view's rect) in pixels.
    viewport: vec2<f32>,
    // 1 when the target format is sRGB: the hardware encodes, so we must write linear values.
    srgb_target: u32,
    _pad: u32,
    // Plot area in view-local pixels; fragments outside are discarded.
    clip_min: vec2<f32>,
    clip_max: vec2<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;

struct PrimIn {
    @location(0) p0: vec2<f32>,
    @location(1) p1: vec2<f32>,
    // sRGB (gamma) colour, straight alpha.
    @location(2) color: vec4<f32>,
    // x: half width (or radius), y: dash length, z: gap length, w: arclength at p0 (pixels).
    @location(3) params: vec4<f32>,
};

// Corner of the quad for this vertex: (-1,-1) (1,-1) (1,1) (-1,1) for vertex_index % 4.
fn corner(vi: u32) -> vec2<f32> {
    let c = vi & 3u;
    let u = select(-1.0, 1.0, c == 1u || c == 2u);
    let v = select(-1.0, 1.0, c >= 2u);
    return vec2<f32>(u, v);
}

fn to_clip(pos: vec2<f32>) -> vec4<f32> {
    let ndc = vec2<f32>(pos.x / globals.viewport.x * 2.0 - 1.0, 1.0 - pos.y / globals.viewport.y * 2.0);
    return vec4<f32>(ndc, 0.0, 1.0);
}

// The colour as the target wants it (once per vertex, not per fragment).
fn target_color(c: vec4<f32>) -> vec4<f32> {
    if globals.srgb_target != 0u {
        return vec4<f32>(srgb_to_linear(c.rgb), c.a);
    }
    return c;
}

fn outside_clip(p: vec2<f32>) -> bool {
    return any(p < globals.clip_min) || any(p > globals.clip_max);
}

// ---- Segments (capsules), solid or dashed ----

struct SegOut {
    @builtin(position) position: vec4<f32>,
    @location(0) local: vec2<f32>,
    // Position in the segment's frame: x along p0→p1 from p0, y across (pixels).
    @location(1) along: vec2<f32>,
    @location(2) @interpolate(flat) color: vec4<f32>,
    // x: length, y: half width, z: dash length, w: gap length.
    @location(3) @interpolate(flat) seg: vec4<f32>,
    // Arclength at p0.
    @location(4) @interpolate(flat) s0: f32,
};

@vertex
fn vs_segment(@builtin(vertex_index) vi: u32, prim: PrimIn) -> SegOut {
    let uv = corner(vi);
    let d = prim.p1 - prim.p0;
    let len = length(d);
    var dir = vec2<f32>(1.0, 0.0);
    if len > 1e-6 {
        dir = d / len;
    }
    let nrm = vec2<f32>(-dir.y, dir.x);
    let hw = prim.params.x;
    let r = hw + 0.5;
    let t = select(-r, len + r, uv.x > 0.0);
    let n = uv.y * r;
    let pos = prim.p0 + dir * t + nrm * n;
    var out: SegOut;
    out.position = to_clip(pos);
    out.local = pos;
    out.along = vec2<f32>(t, n);
    out.color = target_color(prim.color);
    out.seg = vec4<f32>(len, hw, prim.params.y, prim.params.z);
    out.s0 = prim.params.w;
    return out;
}

fn segment_coverage(in: SegOut) -> f32 {
    let len = in.seg.x;
    let dx = in.along.x - clamp(in.along.x, 0.0, len);
    let dist = length(vec2<f32>(dx, in.along.y));
    return clamp(in.seg.y + 0.5 - dist, 0.0, 1.0);
}

@fragment
fn fs_segment(in: SegOut) -> @location(0) vec4<f32> {
    if outside_clip(in.local) {
        discard;
    }
    let cov = segment_coverage(in);
    if cov <= 0.0 {
        discard;
    }
    return vec4<f32>(in.color.rgb, in.color.a * cov);
}

// Coverage of the dash pattern at arclength s: 1 inside a dash, 0 in a gap, a one-pixel ramp between.
fn dash_coverage(s: f32, on: f32, off: f32) -> f32 {
    let period = on + off;
    let m = s - floor(s / period) * period;
    var sd: f32;
    if m <= on {
        sd = -min(m, on - m);
    } else {
        sd = min(m - on, period - m);
    }
    return clamp(0.5 - sd, 0.0, 1.0);
}

@fragment
fn fs_dashed(in: SegOut) -> @location(0) vec4<f32> {
    if outside_clip(in.local) {
        discard;
    }
    let t = clamp(in.along.x, 0.0, in.seg.x);
    let cov = segment_coverage(in) * dash_coverage(in.s0 + t, in.seg.z, in.seg.w);
    if cov <= 0.0 {
        discard;
    }
    return vec4<f32>(in.color.rgb, in.color.a * cov);
}

// ---- Circles ----

struct CircleOut {
    @builtin(position) position: vec4<f32>,
    @location(0) local: vec2<f32>,
    // Offset from the centre (pixels).
    @location(1) rel: vec2<f32>,
    @location(2) @interpolate(flat) color: vec4<f32>,
    @location(3) @interpolate(flat) radius: f32,
};

@vertex
fn vs_circle(@builtin(vertex_index) vi: u32, prim: PrimIn) -> CircleOut {
    let rel = corner(vi) * (prim.params.x + 0.5);
    let pos = prim.p0 + rel;
    var out: CircleOut;
    out.position = to_clip(pos);
    out.local = pos;
    out.rel = rel;
    out.color = target_color(prim.color);
    out.radius = prim.params.x;
    return out;
}

@fragment
fn fs_circle(in: CircleOut) -> @location(0) vec4<f32> {
    if outside_clip(in.local) {
        discard;
    }
    let cov = clamp(in.radius + 0.5 - length(in.rel), 0.0, 1.0);
    if cov <= 0.0 {
        discard;
    }
    return vec4<f32>(in.color.rgb, in.color.a * cov);
}

// ---- Rects (p0 = min corner, p1 = max corner; params = the quad drawn, min xy, max zw) ----

struct RectOut {
    @builtin(position) position: vec4<f32>,
    @location(0) local: vec2<f32>,
    @location(1) @interpolate(flat) color: vec4<f32>,
    // xy: centre, zw: half size.
    @location(2) @interpolate(flat) rect: vec4<f32>,
};

@vertex
fn vs_rect(@builtin(vertex_index) vi: u32, prim: PrimIn) -> RectOut {
    // The quad comes from the CPU: the rect's coverage ramp cut to the clip rect, or one piece
    // of it around an opaque interior drawn by `fs_opaque`.
    let t = corner(vi) * 0.5 + vec2<f32>(0.5, 0.5);
    let pos = mix(prim.params.xy, prim.params.zw, t);
    var out: RectOut;
    out.position = to_clip(pos);
    out.local = pos;
    out.color = target_color(prim.color);
    out.rect = vec4<f32>((prim.p0 + prim.p1) * 0.5, (prim.p1 - prim.p0) * 0.5);
    return out;
}

@fragment
fn fs_rect(in: RectOut) -> @location(0) vec4<f32> {
    if outside_clip(in.local) {
        discard;
    }
    let q = abs(in.local - in.rect.xy) - in.rect.zw;
    let cov = clamp(0.5 - max(q.x, q.y), 0.0, 1.0);
    if cov <= 0.0 {
        discard;
    }
    return vec4<f32>(in.color.rgb, in.color.a * cov);
}

// ---- Opaque interiors: whole pixels of an opaque rect that are fully covered and inside the
// clip rect (params = the quad, on pixel edges). Drawn without blending, which gives the same
// values as blending at alpha 1 and lets the rasteriser fill them fast. ----

struct FlatOut {
    @builtin(position) position: vec4<f32>,
    @location(0) @interpolate(flat) color: vec4<f32>,
};

@vertex
fn vs_opaque(@builtin(vertex_index) vi: u32, prim: PrimIn) -> FlatOut {
    let t = corner(vi) * 0.5 + vec2<f32>(0.5, 0.5);
    var out: FlatOut;
    out.position = to_clip(mix(prim.params.xy, prim.params.zw, t));
    out.color = target_color(prim.color);
    return out;
}

@fragment
fn fs_opaque(in: FlatOut) -> @location(0) vec4<f32> {
    return in.color;
}
