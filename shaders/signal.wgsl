// A long time signal drawn as its min/max envelope per pixel column, reduced on the GPU.
//
// The samples (time relative to the first, value) sit in an rg32float texture, `row` to a texel
// row, times non-decreasing. Pass 1 (`fs_reduce`) draws one fragment per pixel column of the
// plot area into a 1-pixel-high target: it finds the column's first sample by binary search and
// folds min and max over the samples inside, with the signal interpolated at the column's
// edges, so neighbouring columns meet and a column between two samples still shows the line.
// Every sample counts: a one-sample spike survives any zoom. The target is rgba8unorm (float
// targets are not renderable everywhere): the max's and the min's place down the area, each a
// fraction in 16 bits over two channels, far finer than a pixel. Pass 2 (`vs_draw`) draws one
// quad a column between them, at least a pixel high. A column with no signal in the area holds
// its top below its bottom and draws nothing.

struct Globals {
    viewport: vec2<f32>,
    srgb_target: u32,
    count: u32,
    area_min: vec2<f32>,
    area_size: vec2<f32>,
    // The times at the area's left and right edges, the values at its bottom and top.
    x_range: vec2<f32>,
    y_range: vec2<f32>,
    color: vec4<f32>,
    row: u32,
    columns: u32,
    pad: vec2<u32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;
@group(0) @binding(1) var data: texture_2d<f32>;

fn sample_at(i: u32) -> vec2<f32> {
    return textureLoad(data, vec2<i32>(i32(i % globals.row), i32(i / globals.row)), 0).rg;
}

// The first sample whose time is not below t (count where none is).
fn lower_bound(t: f32) -> u32 {
    var lo = 0u;
    var hi = globals.count;
    loop {
        if lo >= hi {
            break;
        }
        let mid = (lo + hi) / 2u;
        if sample_at(mid).x < t {
            lo = mid + 1u;
        } else {
            hi = mid;
        }
    }
    return lo;
}

// The signal at t, between samples i − 1 and i (0 < i < count).
fn value_at(t: f32, i: u32) -> f32 {
    let a = sample_at(i - 1u);
    let b = sample_at(i);
    let span = b.x - a.x;
    if span <= 0.0 {
        return b.y;
    }
    return mix(a.y, b.y, clamp((t - a.x) / span, 0.0, 1.0));
}

@vertex
fn vs_reduce(@builtin(vertex_index) vi: u32) -> @builtin(position) vec4<f32> {
    // one triangle over the whole target
    let x = f32(i32(vi & 1u) * 4 - 1);
    let y = f32(i32(vi >> 1u) * 4 - 1);
    return vec4<f32>(x, y, 0.0, 1.0);
}

// A fraction in [0, 1] as 16 bits over two unorm8 channels, and back.
fn pack(f: f32) -> vec2<f32> {
    let q = round(clamp(f, 0.0, 1.0) * 65535.0);
    return vec2<f32>(floor(q / 256.0), q % 256.0) / 255.0;
}

fn unpack(c: vec2<f32>) -> f32 {
    return (round(c.x * 255.0) * 256.0 + round(c.y * 255.0)) / 65535.0;
}

@fragment
fn fs_reduce(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<f32> {
    // the top at the area's bottom and the bottom at its top
    let none = vec4<f32>(1.0, 1.0, 0.0, 0.0);
    let n = globals.count;
    if n == 0u {
        return none;
    }
    let column = floor(pos.x);
    let dt = (globals.x_range.y - globals.x_range.x) / globals.area_size.x;
    let ta = globals.x_range.x + column * dt;
    let tb = ta + dt;
    if tb < sample_at(0u).x || ta > sample_at(n - 1u).x {
        return none;
    }
    var lo = 3.0e38;
    var hi = -3.0e38;
    let first = lower_bound(ta);
    if first > 0u && first < n {
        let v = value_at(ta, first);
        lo = v;
        hi = v;
    }
    var i = first;
    loop {
        if i >= n {
            break;
        }
        let s = sample_at(i);
        if s.x > tb {
            break;
        }
        lo = min(lo, s.y);
        hi = max(hi, s.y);
        i = i + 1u;
    }
    if i > 0u && i < n {
        let v = value_at(tb, i);
        lo = min(lo, v);
        hi = max(hi, v);
    }
    let span = globals.y_range.y - globals.y_range.x;
    if hi < globals.y_range.x || lo > globals.y_range.y || !(span > 0.0) {
        return none;
    }
    // down the area: the max's place, then the min's
    return vec4<f32>(pack((globals.y_range.y - hi) / span), pack((globals.y_range.y - lo) / span));
}

@vertex
fn vs_draw(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> @builtin(position) vec4<f32> {
    let c4 = textureLoad(data, vec2<i32>(i32(ii), 0), 0);
    let f_hi = unpack(c4.rg);
    let f_lo = unpack(c4.ba);
    if f_hi > f_lo {
        // nothing in this column: a degenerate quad outside the target
        return vec4<f32>(2.0, 2.0, 0.0, 1.0);
    }
    let top = globals.area_min.y;
    let h = globals.area_size.y;
    let y_hi = top + f_hi * h;
    let y_lo = top + f_lo * h;
    // at least a pixel high, about the middle
    let mid = 0.5 * (y_hi + y_lo);
    let half = max(0.5 * (y_lo - y_hi), 0.5);
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(0.0, 0.0), vec2<f32>(1.0, 0.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(0.0, 0.0), vec2<f32>(1.0, 1.0), vec2<f32>(0.0, 1.0),
    );
    let c = corners[vi % 6u];
    let x = globals.area_min.x + f32(ii) + c.x;
    let y = mid - half + 2.0 * half * c.y;
    return vec4<f32>(x / globals.viewport.x * 2.0 - 1.0, 1.0 - y / globals.viewport.y * 2.0, 0.0, 1.0);
}

@fragment
fn fs_draw() -> @location(0) vec4<f32> {
    if globals.srgb_target != 0u {
        return vec4<f32>(srgb_to_linear(globals.color.rgb), globals.color.a);
    }
    return globals.color;
}
