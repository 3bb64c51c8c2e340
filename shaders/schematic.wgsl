// Schematic of the damper seen face-on, drawn by a signed-distance fragment shader on a mesh
// that hugs what is visible: a ring of quads around the annuli (outside the housing and inside
// the ring's hole nothing is drawn) and a small quad for the hub dot. Body 1 (housing, outer
// annulus), the friction interface, body 2 (friction discs), the oil gap and body 3 (the ring).
// Radial marks turn with each body's angle. Where the output is transparent the background
// stays untouched.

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

// Sides of the polygons that bound the ring mesh.
const SIDES: u32 = 16u;
// The mesh has 6 * SIDES + 6 vertices (two triangles per side, two for the hub quad); the
// draw call in schematic.rs uses that count.

// Outer radius of the housing in pixels.
fn outer_radius(vp: vec2<f32>) -> f32 {
    return 0.46 * min(vp.x, vp.y);
}

@vertex
fn vs_main(@builtin(vertex_index) vi: u32) -> VsOut {
    let vp = params.viewport;
    let big_r = outer_radius(vp);
    // Visible pixels have r < big_r + 0.5 and r > R_HOLE * big_r - 0.5, or lie on the hub
    // (r < R_HUB * big_r + 0.5). Polygon corners: outside (circumscribed) on the outer circle,
    // on the inner one, so the polygons' edges stay beyond each circle by a margin.
    let half_side = cos(3.14159265 / f32(SIDES));
    let r_out = (big_r + 1.0) / half_side;
    var r_in = max(R_HOLE * big_r - 1.0, 0.0);
    var hub = R_HUB * big_r + 1.0;
    // On tiny views the hub quad would reach into the ring mesh: close the ring instead.
    if hub * 1.41421356 > r_in * half_side {
        r_in = 0.0;
        hub = 0.0;
    }
    var pos: vec2<f32>;
    let c = vi % 6u;
    // Corners of a quad as two triangles: (0,0) (1,0) (1,1) / (0,0) (1,1) (0,1).
    let a = select(0u, 1u, c == 1u || c == 2u || c == 4u);
    let b = select(0u, 1u, c == 2u || c == 4u || c == 5u);
    if vi < 6u * SIDES {
        let k = vi / 6u + a;
        let ang = f32(k % SIDES) * (TAU / f32(SIDES));
        let rr = select(r_in, r_out, b == 1u);
        pos = vec2<f32>(cos(ang), sin(ang)) * rr;
    } else {
        pos = (vec2<f32>(f32(a), f32(b)) * 2.0 - vec2<f32>(1.0, 1.0)) * hub;
    }
    let local = pos + vp * 0.5;
    var out: VsOut;
    out.position = vec4<f32>(local.x / vp.x * 2.0 - 1.0, 1.0 - local.y / vp.y * 2.0, 0.0, 1.0);
    out.local = local;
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

// Direction of the light, from the upper left.
const LIGHT_ANGLE: f32 = 2.356;

// The marks of one body: angle, count and half width of the marks, half width of the index
// mark, the radial band of the marks [band_a, band_b] and of the index mark [index_a, band_b],
// and their colours.
struct Body {
    rot: f32,
    n: f32,
    hw: f32,
    index_hw: f32,
    band_a: f32,
    index_a: f32,
    band_b: f32,
    mark: vec3<f32>,
    index: vec3<f32>,
};

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let vp = params.viewport;
    let big_r = outer_radius(vp);
    let p = in.local - vp * 0.5;
    let r = length(p);
    // Screen y points down; negate so positive angles turn counter-clockwise.
    let ang = atan2(-p.y, p.x);
    // Fixed light from the upper left; shading does not turn with the bodies, the marks do.
    // cos(ang - L) = (x cos L + y sin L) / r, with y = -p.y.
    let cl = dot(vec2<f32>(p.x, -p.y), vec2<f32>(cos(LIGHT_ANGLE), sin(LIGHT_ANGLE)));
    let light = 0.88 + 0.12 * cl / max(r, 1e-6);

    let r1a = R_FRICTION * big_r;
    let r1b = R_OUTER * big_r;
    let r2a = R_OIL * big_r;
    let r2b = R_DISCS * big_r;
    let r3a = R_HOLE * big_r;
    let r3b = R_RING * big_r;

    // Each body's marks vanish outside its own band, so only the body whose band the pixel can
    // be in needs them: split at the middle of the friction interface and of the oil gap.
    var body: Body;
    if r >= 0.765 * big_r {
        // Body 1: housing, with 12 notches and one index mark.
        body = Body(params.angles.x, 12.0, 1.5, 3.5, r1a + 0.35 * (r1b - r1a), r1a + 2.0,
            r1b - 2.0, vec3<f32>(0.30, 0.32, 0.35), vec3<f32>(0.95, 0.95, 0.97));
    } else if r >= 0.46 * big_r {
        // Body 2: friction discs (bronze), 8 spokes and one index mark.
        body = Body(params.angles.y, 8.0, 2.0, 3.5, r2a + 3.0, r2a + 3.0, r2b - 3.0,
            vec3<f32>(0.45, 0.30, 0.16), vec3<f32>(1.0, 0.93, 0.78));
    } else {
        // Body 3: the ring, 6 marks and one index mark.
        body = Body(params.angles.z, 6.0, 1.5, 3.0, r3a + 2.0, r3a + 2.0, r3b - 2.0,
            vec3<f32>(0.22, 0.24, 0.30), vec3<f32>(0.92, 0.94, 1.0));
    }
    let m = marks(ang, body.rot, body.n, r, body.hw) * band(r, body.band_a, body.band_b);
    let idx = marks(ang, body.rot, 1.0, r, body.index_hw) * band(r, body.index_a, body.band_b);
    let sel1 = r >= 0.765 * big_r;
    let sel2 = !sel1 && r >= 0.46 * big_r;
    let sel3 = !sel1 && !sel2;

    var col = vec3<f32>(0.55, 0.58, 0.62) * light;
    if sel1 {
        col = mix(mix(col, body.mark, m), body.index, idx);
    }

    // Friction interface, coloured by the friction state.
    col = mix(col, friction_color(params.friction_state), inside(r, r1a));

    var disc = vec3<f32>(0.72, 0.52, 0.30) * light;
    if sel2 {
        disc = mix(mix(disc, body.mark, m), body.index, idx);
    }
    col = mix(col, disc, inside(r, r2b));

    // Oil gap, coloured by the shear rate.
    col = mix(col, oil_color(params.oil_shear), inside(r, r2a));

    var ring = vec3<f32>(0.40, 0.44, 0.52) * light;
    if sel3 {
        ring = mix(mix(ring, body.mark, m), body.index, idx);
    }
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
