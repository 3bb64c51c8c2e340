// Maps: a scalar field on a grid, colour-mapped into the plot area, with contour lines, hatching
// over marked cells, and a colour bar. One quad per instance, no vertex buffer: instance 0 is the
// map, instance 1 the colour bar.
//
// The field texture holds one texel per grid point (rg32float: r = the value's fraction of the
// colour scale, negative where there is none; g = 1 where the cell is marked). The fragment
// interpolates r bilinearly between the four grid points around it by hand (float textures are
// not filterable everywhere) and falls back to the nearest point where one of them has no value.
// Contours follow the interpolated fraction; derivatives are taken in uniform control flow.

struct Globals {
    viewport: vec2<f32>,
    srgb_target: u32,
    // Contour levels strictly inside the scale, at fractions k / (levels + 1).
    levels: u32,
    map_min: vec2<f32>,
    map_max: vec2<f32>,
    // bar_max.x <= bar_min.x: no colour bar.
    bar_min: vec2<f32>,
    bar_max: vec2<f32>,
    grid: vec2<u32>,
    // Contour line width in pixels, and the period of the hatching.
    line_width: f32,
    hatch_period: f32,
    contour: vec4<f32>,
    missing: vec4<f32>,
    hatch: vec4<f32>,
    // The colour map's stops, evenly spaced in [0, 1], sRGB.
    stops: array<vec4<f32>, 9>,
};

@group(0) @binding(0) var<uniform> globals: Globals;
@group(0) @binding(1) var field: texture_2d<f32>;

struct Out {
    @builtin(position) position: vec4<f32>,
    @location(0) local: vec2<f32>,
    @location(1) @interpolate(flat) which: u32,
};

fn target_color(c: vec4<f32>) -> vec4<f32> {
    if globals.srgb_target != 0u {
        return vec4<f32>(srgb_to_linear(c.rgb), c.a);
    }
    return c;
}

@vertex
fn vs_map(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> Out {
    // two triangles: (0,0) (1,0) (1,1) and (0,0) (1,1) (0,1)
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(0.0, 0.0), vec2<f32>(1.0, 0.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(0.0, 0.0), vec2<f32>(1.0, 1.0), vec2<f32>(0.0, 1.0),
    );
    let c = corners[vi % 6u];
    var lo = globals.map_min;
    var hi = globals.map_max;
    if ii == 1u {
        lo = globals.bar_min;
        hi = globals.bar_max;
    }
    let pos = mix(lo, hi, c);
    var out: Out;
    let ndc = vec2<f32>(pos.x / globals.viewport.x * 2.0 - 1.0, 1.0 - pos.y / globals.viewport.y * 2.0);
    out.position = vec4<f32>(ndc, 0.0, 1.0);
    out.local = pos;
    out.which = ii;
    return out;
}

fn colormap(t: f32) -> vec3<f32> {
    let x = clamp(t, 0.0, 1.0) * 8.0;
    let k = min(u32(floor(x)), 7u);
    let f = x - f32(k);
    return mix(globals.stops[k].rgb, globals.stops[k + 1u].rgb, f);
}

fn texel(i: vec2<i32>) -> vec2<f32> {
    return textureLoad(field, i, 0).rg;
}

@fragment
fn fs_map(in: Out) -> @location(0) vec4<f32> {
    let n = vec2<i32>(globals.grid) - vec2<i32>(1);
    var t = 0.0;
    var valid = true;
    var marked = false;
    var shaded = false;
    var on_bar = false;
    if in.which == 1u {
        let h = globals.bar_max.y - globals.bar_min.y;
        t = (globals.bar_max.y - in.local.y) / h;
        on_bar = true;
    } else {
        let size = globals.map_max - globals.map_min;
        let u = clamp((in.local.x - globals.map_min.x) / size.x, 0.0, 1.0);
        let v = clamp((globals.map_max.y - in.local.y) / size.y, 0.0, 1.0);
        let g = vec2<f32>(u, v) * vec2<f32>(n);
        let i0 = min(vec2<i32>(floor(g)), max(n - vec2<i32>(1), vec2<i32>(0)));
        let i1 = min(i0 + vec2<i32>(1), n);
        let f = clamp(g - vec2<f32>(i0), vec2<f32>(0.0), vec2<f32>(1.0));
        let a = texel(i0);
        let b = texel(vec2<i32>(i1.x, i0.y));
        let c = texel(vec2<i32>(i0.x, i1.y));
        let d = texel(i1);
        let near = texel(vec2<i32>(round(g)));
        // the marks are bits: 1 hatched, 2 dimmed
        let bits = u32(near.y + 0.5);
        marked = (bits & 1u) != 0u;
        shaded = (bits & 2u) != 0u;
        if min(min(a.x, b.x), min(c.x, d.x)) >= 0.0 {
            t = mix(mix(a.x, b.x, f.x), mix(c.x, d.x, f.x), f.y);
        } else {
            t = near.x;
            valid = near.x >= 0.0;
        }
    }
    // contours: distance in pixels to the nearest level of the interpolated fraction
    let s = t * f32(globals.levels + 1u);
    let w = max(fwidth(s), 1e-6);
    let level = round(s);
    let inside = level >= 1.0 && level <= f32(globals.levels);
    let dist = abs(s - level) / w;
    var line = clamp(0.5 * globals.line_width + 0.5 - dist, 0.0, 1.0);
    if !inside || !valid {
        line = 0.0;
    }
    var rgb = colormap(t);
    if !valid {
        rgb = globals.missing.rgb;
    }
    rgb = mix(rgb, globals.contour.rgb, line * globals.contour.a);
    // a design outside the study's limits: its colour greyed and darkened, still readable
    if shaded && !on_bar {
        let grey = dot(rgb, vec3<f32>(0.2126, 0.7152, 0.0722));
        rgb = mix(rgb, vec3<f32>(grey), 0.75) * 0.55;
    }
    // hatching over marked cells and cells without a value: thin diagonal lines in pixel space
    if (marked || !valid) && !on_bar {
        let p = in.local.x + in.local.y;
        let m = p - floor(p / globals.hatch_period) * globals.hatch_period;
        let cov = clamp(1.0 - abs(m - 0.5 * globals.hatch_period), 0.0, 1.0);
        rgb = mix(rgb, globals.hatch.rgb, cov * globals.hatch.a);
    }
    return target_color(vec4<f32>(rgb, 1.0));
}
