// The damper in side section (src/render/section.rs): axis-aligned boxes in the section's own
// units (x along the shaft, r the radius over the plunger's), one instance per part drawn back
// to front as two quads (above and below the axis, the lower mirroring the upper), each with a
// one-pixel coverage ramp and a darker outline. A fragment works on its own part only, which
// keeps the per-pixel cost to one box on a software rasteriser. Each body's rotation shows as
// marks on its rim seen side-on; the springs are two zig-zag coils. Where nothing is drawn the
// background stays untouched.

struct Params {
    viewport: vec2<f32>,
    srgb_target: u32,
    _pad0: u32,
    // Pixel x of the section's x = 0, pixels per unit of x, pixel y of the axis, pixels per unit of r.
    frame: vec4<f32>,
    // 0 stuck, 1 microslip, 2 gross slip; values between blend.
    friction_state: f32,
    // Oil shear rate normalised to 0..1.
    oil_shear: f32,
    _pad1: vec2<f32>,
    // x0, r0, x1, r1 of each part, in the order of PARTS in section.rs.
    boxes: array<vec4<f32>, 9>,
    // Colour of each part (sRGB); w: its body (1, 2, 3) or 0 for a part without marks.
    colors: array<vec4<f32>, 9>,
    // Springs: centre lines of the two coils as shares of the box height, turns, half height.
    coils: vec4<f32>,
    // The rim marks of bodies 1, 2, 3, eight each: (sin, cos) of each mark's angle, two to a
    // vec4; mark 0 of each body is its index mark.
    marks: array<vec4<f32>, 12>,
};

@group(0) @binding(0) var<uniform> params: Params;

struct VsOut {
    @builtin(position) position: vec4<f32>,
    @location(0) local: vec2<f32>,
    @location(1) @interpolate(flat) part: u32,
};

const TAU: f32 = 6.28318530718;
// Indices into boxes and colors (PARTS in section.rs).
const PLUNGER: u32 = 3u;
const OIL: u32 = 4u;
const INTERFACE: u32 = 6u;
const SPRINGS: u32 = 8u;
const PARTS: u32 = 9u;
// Marks on each body's rim.
const MARKS: u32 = 8u;

// Part `ii`'s box as two quads, above and below the axis, half a pixel and a ramp wider.
@vertex
fn vs_main(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> VsOut {
    let f = params.frame;
    let vp = params.viewport;
    let b = params.boxes[ii];
    let c = vi % 6u;
    let a = select(0.0, 1.0, c == 1u || c == 2u || c == 4u);
    let t = select(0.0, 1.0, c == 2u || c == 4u || c == 5u);
    let x = mix(f.x + b.x * f.y - 1.5, f.x + b.z * f.y + 1.5, a);
    // upper quad from r0 to r1; lower from -r1 to -r0
    let r_px = mix(b.y * f.w - 1.5, b.w * f.w + 1.5, t);
    let y = select(f.z - r_px, f.z + r_px, vi >= 6u);
    var out: VsOut;
    out.position = vec4<f32>(x / vp.x * 2.0 - 1.0, 1.0 - y / vp.y * 2.0, 0.0, 1.0);
    out.local = vec2<f32>(x, y);
    out.part = ii;
    return out;
}

// Signed distance in pixels from (x, |r|) to box b (negative inside).
fn box_dist(x: f32, ar: f32, b: vec4<f32>) -> f32 {
    let f = params.frame;
    let dx = max(b.x - x, x - b.z) * f.y;
    let dr = max(b.y - ar, ar - b.w) * f.w;
    return max(dx, dr);
}

// (sin, cos) of mark j of body b (0-based).
fn mark(b: u32, j: u32) -> vec2<f32> {
    let k = b * MARKS + j;
    let v = params.marks[k / 2u];
    return select(v.xy, v.zw, k % 2u == 1u);
}

// Coverage of a body's rim marks at signed radius r: (ordinary marks, index mark).
fn marks(r: f32, b: u32, rim: f32) -> vec2<f32> {
    var m = 0.0;
    var idx = 0.0;
    for (var j = 0u; j < MARKS; j++) {
        let sc = mark(b, j);
        if sc.y <= 0.05 {
            continue;
        }
        let dist = abs(r - rim * sc.x) * params.frame.w;
        if j == 0u {
            idx = clamp(1.2 + 1.4 * sc.y + 0.5 - dist, 0.0, 1.0);
        } else {
            m = max(m, clamp(0.5 + 0.9 * sc.y + 0.5 - dist, 0.0, 1.0));
        }
    }
    return vec2<f32>(m, idx);
}

// Coverage of the spring coils in box b at (x, |r|).
fn coils(x: f32, ar: f32, b: vec4<f32>) -> f32 {
    let f = params.frame;
    let k = params.coils;
    let h = b.w - b.y;
    let w = b.z - b.x;
    if x < b.x || x > b.z || w <= 0.0 {
        return 0.0;
    }
    let u = (x - b.x) / w * k.z;
    let tri = 4.0 * abs(fract(u) - 0.5) - 1.0;
    // slope of the wire in pixels per pixel, to turn the vertical gap into a distance
    let slope = 4.0 * k.w * h * f.w * k.z / (w * f.y);
    var cov = 0.0;
    for (var i = 0u; i < 2u; i++) {
        let centre = b.y + select(k.x, k.y, i == 1u) * h;
        let wire = centre + k.w * h * tri;
        let dist = abs(ar - wire) * f.w / sqrt(1.0 + slope * slope);
        cov = max(cov, clamp(1.1 + 0.5 - dist, 0.0, 1.0));
    }
    return cov;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let f = params.frame;
    let x = (in.local.x - f.x) / max(f.y, 1e-6);
    let r = (f.z - in.local.y) / max(f.w, 1e-6);
    let ar = abs(r);
    let i = in.part;
    let b = params.boxes[i];
    let d = box_dist(x, ar, b);
    var cov = clamp(0.5 - d, 0.0, 1.0);
    if i == SPRINGS && cov > 0.0 {
        cov = coils(x, ar, b);
    }
    if i == PLUNGER {
        // hollow: the oil fills it
        cov = cov * clamp(0.5 + box_dist(x, ar, params.boxes[OIL]), 0.0, 1.0);
    }
    if cov <= 0.0 {
        discard;
    }
    var c = params.colors[i].xyz;
    if i == OIL {
        c = oil_color(params.oil_shear);
    } else if i == INTERFACE {
        c = friction_color(params.friction_state);
    } else if i != SPRINGS {
        let body = u32(params.colors[i].w + 0.5);
        if body >= 1u && body <= 3u {
            let mk = marks(r, body - 1u, b.w);
            c = mix(c, c * 0.55, mk.x);
            c = mix(c, vec3<f32>(1.0, 0.97, 0.88), mk.y);
        }
        // a darker edge separates touching parts
        c = mix(c, c * 0.6, clamp(d + 1.5, 0.0, 1.0));
    }
    if params.srgb_target != 0u {
        c = srgb_to_linear(c);
    }
    return vec4<f32>(c, cov);
}
