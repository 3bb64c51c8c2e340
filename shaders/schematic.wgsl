// Schematic of the damper seen face-on, drawn by one full-viewport triangle and a signed-distance
// fragment shader: body 1 (housing, outer annulus), the friction interface, body 2 (friction
// discs), the oil gap and body 3 (the ring). Radial marks turn with each body's angle.
// Outside the discs the output is fully transparent, so the background stays untouched.

struct Params {
    viewport: vec2<f32>,
    srgb_target: u32,
    _pad0: u32,
    // Angles of bodies 1, 2, 3 in radians (counter-clockwise), w unused.
    angles: vec4<f32>,
    // 0 stuck, 1 microslip, 2 gross slip; values between blend.
    friction_state: f32,
    // Oil shear rate normalised to 0..1.
    oil_shear: f32,
    _pad1: vec2<f32>,
};

@group(0) @binding(0) var<uniform> params: Params;

struct VsOut {
    @builtin(position) position: vec4<f32>,
    @location(0) local: vec2<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) vi: u32) -> VsOut {
    // One triangle that covers the whole viewport.
    let x = select(-1.0, 3.0, vi == 1u);
    let y = select(-1.0, 3.0, vi == 2u);
    var out: VsOut;
    out.position = vec4<f32>(x, y, 0.0, 1.0);
    out.local = vec2<f32>((x + 1.0) * 0.5 * params.viewport.x, (1.0 - y) * 0.5 * params.viewport.y);
    return out;
}

const TAU: f32 = 6.28318530718;

// Band radii as fractions of the outer radius.
const R_OUTER: f32 = 1.0;
const R_FRICTION: f32 = 0.79;
const R_DISCS: f32 = 0.74;
const R_OIL: f32 = 0.50;
const R_RING: f32 = 0.42;
const R_HOLE: f32 = 0.26;
const R_HUB: f32 = 0.07;

fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    let lo = c / 12.92;
    let hi = pow((c + vec3<f32>(0.055)) / 1.055, vec3<f32>(2.4));
    return select(hi, lo, c <= vec3<f32>(0.04045));
}

// 1 inside radius rb (pixels), 0 outside, one-pixel ramp.
fn inside(r: f32, rb: f32) -> f32 {
    return clamp(rb - r + 0.5, 0.0, 1.0);
}

// Coverage of n radial marks of half width hw (pixels) rotated by rot, at polar (r, ang).
fn marks(ang: f32, rot: f32, n: f32, r: f32, hw: f32) -> f32 {
    let sector = TAU / n;
    let k = (ang - rot) / sector;
    let da = abs(k - round(k)) * sector;
    let dist = r * sin(min(da, 1.5707963));
    return clamp(hw + 0.5 - dist, 0.0, 1.0);
}

// Coverage of the radial band [a, b] (pixels) with a one-pixel ramp at both edges.
fn band(r: f32, a: f32, b: f32) -> f32 {
    return clamp(0.5 - max(a - r, r - b), 0.0, 1.0);
}

fn friction_color(s: f32) -> vec3<f32> {
    let stuck = vec3<f32>(0.20, 0.66, 0.32);
    let micro = vec3<f32>(0.96, 0.72, 0.16);
    let gross = vec3<f32>(0.90, 0.20, 0.16);
    let t = clamp(s, 0.0, 2.0);
    if t <= 1.0 {
        return mix(stuck, micro, t);
    }
    return mix(micro, gross, t - 1.0);
}

fn oil_color(s: f32) -> vec3<f32> {
    let calm = vec3<f32>(0.12, 0.24, 0.52);
    let mid = vec3<f32>(0.15, 0.62, 0.78);
    let hot = vec3<f32>(1.00, 0.86, 0.22);
    let t = clamp(s, 0.0, 1.0) * 2.0;
    if t <= 1.0 {
        return mix(calm, mid, t);
    }
    return mix(mid, hot, t - 1.0);
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let vp = params.viewport;
    let big_r = 0.46 * min(vp.x, vp.y);
    let p = in.local - vp * 0.5;
    let r = length(p);
    // Screen y points down; negate so positive angles turn counter-clockwise.
    let ang = atan2(-p.y, p.x);
    // Fixed light from the upper left; shading does not turn with the bodies, the marks do.
    let light = 0.88 + 0.12 * cos(ang - 2.356);

    let a1 = params.angles.x;
    let a2 = params.angles.y;
    let a3 = params.angles.z;

    // Body 1: housing, with 12 notches and one index mark.
    var col = vec3<f32>(0.55, 0.58, 0.62) * light;
    let r1a = R_FRICTION * big_r;
    let r1b = R_OUTER * big_r;
    let notch = marks(ang, a1, 12.0, r, 1.5) * band(r, r1a + 0.35 * (r1b - r1a), r1b - 2.0);
    col = mix(col, vec3<f32>(0.30, 0.32, 0.35), notch);
    let index1 = marks(ang, a1, 1.0, r, 3.5) * band(r, r1a + 2.0, r1b - 2.0);
    col = mix(col, vec3<f32>(0.95, 0.95, 0.97), index1);

    // Friction interface, coloured by the friction state.
    col = mix(col, friction_color(params.friction_state), inside(r, R_FRICTION * big_r));

    // Body 2: friction discs (bronze), 8 spokes and one index mark.
    let r2a = R_OIL * big_r;
    let r2b = R_DISCS * big_r;
    var disc = vec3<f32>(0.72, 0.52, 0.30) * light;
    let spokes = marks(ang, a2, 8.0, r, 2.0) * band(r, r2a + 3.0, r2b - 3.0);
    disc = mix(disc, vec3<f32>(0.45, 0.30, 0.16), spokes);
    let index2 = marks(ang, a2, 1.0, r, 3.5) * band(r, r2a + 3.0, r2b - 3.0);
    disc = mix(disc, vec3<f32>(1.0, 0.93, 0.78), index2);
    col = mix(col, disc, inside(r, r2b));

    // Oil gap, coloured by the shear rate.
    col = mix(col, oil_color(params.oil_shear), inside(r, r2a));

    // Body 3: the ring, 6 marks and one index mark.
    let r3a = R_HOLE * big_r;
    let r3b = R_RING * big_r;
    var ring = vec3<f32>(0.40, 0.44, 0.52) * light;
    let rmarks = marks(ang, a3, 6.0, r, 1.5) * band(r, r3a + 2.0, r3b - 2.0);
    ring = mix(ring, vec3<f32>(0.22, 0.24, 0.30), rmarks);
    let index3 = marks(ang, a3, 1.0, r, 3.0) * band(r, r3a + 2.0, r3b - 2.0);
    ring = mix(ring, vec3<f32>(0.92, 0.94, 1.0), index3);
    col = mix(col, ring, inside(r, r3b));

    // Shaft hole with a small hub dot on the axis.
    let hub = inside(r, R_HUB * big_r);
    col = mix(col, vec3<f32>(0.18, 0.18, 0.20), hub);
    let alpha = max(inside(r, big_r) * (1.0 - inside(r, r3a)), hub);
    if alpha <= 0.0 {
        discard;
    }
    if params.srgb_target != 0u {
        col = srgb_to_linear(col);
    }
    return vec4<f32>(col, alpha);
}
