// Curves: thick anti-aliased segments (capsules), dashes, circle markers and filled rects.
// One instance per primitive, drawn as a screen-space quad; coverage comes from the distance
// of the pixel to the primitive, so joins are round and edges are smooth without MSAA.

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

const KIND_SEGMENT: u32 = 0u;
const KIND_CIRCLE: u32 = 1u;
const KIND_RECT: u32 = 2u;

struct InstanceIn {
    @location(0) p0: vec2<f32>,
    @location(1) p1: vec2<f32>,
    // sRGB (gamma) colour, straight alpha.
    @location(2) color: vec4<f32>,
    // x: half width (or radius), y: dash length, z: gap length, w: arclength at p0 (pixels).
    @location(3) params: vec4<f32>,
    @location(4) kind: u32,
};

struct VsOut {
    @builtin(position) position: vec4<f32>,
    @location(0) local: vec2<f32>,
    @location(1) @interpolate(flat) p0: vec2<f32>,
    @location(2) @interpolate(flat) p1: vec2<f32>,
    @location(3) @interpolate(flat) color: vec4<f32>,
    @location(4) @interpolate(flat) params: vec4<f32>,
    @location(5) @interpolate(flat) kind: u32,
};

fn segment_dir(p0: vec2<f32>, p1: vec2<f32>) -> vec2<f32> {
    let d = p1 - p0;
    let len = length(d);
    if len > 1e-6 {
        return d / len;
    }
    return vec2<f32>(1.0, 0.0);
}

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, inst: InstanceIn) -> VsOut {
    // Two triangles: corners (-1,-1) (1,-1) (1,1) / (-1,-1) (1,1) (-1,1).
    let u = select(-1.0, 1.0, vi == 1u || vi == 2u || vi == 4u);
    let v = select(-1.0, 1.0, vi == 2u || vi == 4u || vi == 5u);
    // One pixel of margin so the anti-aliased fringe is not cut by the quad.
    let r = inst.params.x + 1.0;
    var pos: vec2<f32>;
    if inst.kind == KIND_SEGMENT {
        let dir = segment_dir(inst.p0, inst.p1);
        let nrm = vec2<f32>(-dir.y, dir.x);
        let end = select(inst.p0 - dir * r, inst.p1 + dir * r, u > 0.0);
        pos = end + nrm * (v * r);
    } else if inst.kind == KIND_CIRCLE {
        pos = inst.p0 + vec2<f32>(u, v) * r;
    } else {
        let t = vec2<f32>(u, v) * 0.5 + vec2<f32>(0.5, 0.5);
        pos = mix(inst.p0 - vec2<f32>(1.0, 1.0), inst.p1 + vec2<f32>(1.0, 1.0), t);
    }
    var out: VsOut;
    let ndc = vec2<f32>(pos.x / globals.viewport.x * 2.0 - 1.0, 1.0 - pos.y / globals.viewport.y * 2.0);
    out.position = vec4<f32>(ndc, 0.0, 1.0);
    out.local = pos;
    out.p0 = inst.p0;
    out.p1 = inst.p1;
    out.color = inst.color;
    out.params = inst.params;
    out.kind = inst.kind;
    return out;
}

fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    let lo = c / 12.92;
    let hi = pow((c + vec3<f32>(0.055)) / 1.055, vec3<f32>(2.4));
    return select(hi, lo, c <= vec3<f32>(0.04045));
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
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let p = in.local;
    if any(p < globals.clip_min) || any(p > globals.clip_max) {
        discard;
    }
    let hw = in.params.x;
    var cov: f32;
    if in.kind == KIND_SEGMENT {
        let d = in.p1 - in.p0;
        let len = length(d);
        let dir = segment_dir(in.p0, in.p1);
        let pa = p - in.p0;
        let t = clamp(dot(pa, dir), 0.0, len);
        let dist = length(pa - dir * t);
        cov = clamp(hw + 0.5 - dist, 0.0, 1.0);
        if in.params.y > 0.0 {
            cov = cov * dash_coverage(in.params.w + t, in.params.y, in.params.z);
        }
    } else if in.kind == KIND_CIRCLE {
        cov = clamp(hw + 0.5 - length(p - in.p0), 0.0, 1.0);
    } else {
        let c = (in.p0 + in.p1) * 0.5;
        let h = (in.p1 - in.p0) * 0.5;
        let q = abs(p - c) - h;
        cov = clamp(0.5 - max(q.x, q.y), 0.0, 1.0);
    }
    if cov <= 0.0 {
        discard;
    }
    var rgb = in.color.rgb;
    if globals.srgb_target != 0u {
        rgb = srgb_to_linear(rgb);
    }
    return vec4<f32>(rgb, in.color.a * cov);
}
