// The closed form's band scan for a map, one invocation per cell, in f32 (see src/gpu_map.rs):
// the same log-spaced scan as the CPU's (model::band_scan), the quartic's largest root at each
// point by safeguarded Newton, the objective's figure of it, golden section between the
// neighbours of the best point, and a search for jump regions between the scan's points. The
// CPU polishes the answer in f64 and confirms it with the solver; a cell with a jump region or
// a non-finite figure is left to the CPU (status > 0), and so is one whose two best maxima are
// too close to tell apart in f32 (the runner-up's value comes back for that).

struct Cell {
    n: f32,
    delta: f32,
    p1: f32,
    beta1: f32,
    z: f32,
    omega0: f32,
    phi_st: f32,
    // torque over Ms per √A1, and π κ (the loop's area is π κ A1^{3/2})
    torque: f32,
    pi_kappa: f32,
    pad0: f32,
    pad1: f32,
    pad2: f32,
};

struct Params {
    count: u32,
    points: u32,
    // 0 a1, 1 a2, 2 torque ratio, 3 work, 4 heat in the discs
    kind: u32,
    pad: u32,
    ln_min: f32,
    ln_max: f32,
    pad1: f32,
    pad2: f32,
};

@group(0) @binding(0) var<storage, read> cells: array<Cell>;
@group(0) @binding(1) var<storage, read_write> result: array<vec4<f32>>;
@group(0) @binding(2) var<uniform> params: Params;

const MAX_POINTS: u32 = 64u;
const GOLDEN: f32 = 0.381966;

struct Quartic {
    a: f32,
    c: f32,
    scale: f32,
    sqrt_w: f32,
    omega: f32,
};

fn quartic(cell: Cell, ln_gamma: f32) -> Quartic {
    let om = exp(ln_gamma) * cell.omega0;
    let w2 = om * om;
    let nw = cell.n * om;
    let g = (nw - 2.0 * w2) / (5.0 * cell.delta);
    let h = (w2 + 2.0 * nw) / (5.0 * cell.delta);
    let w = g * g + h * h;
    let alpha = cell.p1 * om;
    let q = alpha * h / w + 2.0 * cell.beta1;
    let r = alpha * g / w + cell.beta1;
    let scale = sqrt(cell.z / w2);
    return Quartic(q / w2 / scale, r / w2 / scale, scale, sqrt(w), om);
}

fn p_and_slope(y: f32, a: f32, c: f32) -> vec2<f32> {
    let t = y - a;
    let q = t * t + c * c;
    return vec2<f32>(y * y * q - 1.0, 2.0 * y * (q + y * t));
}

// The largest positive root of Y²[(Y − a)² + c²] = 1, as model::band_scan's largest_root.
fn largest_root(a: f32, c: f32, start: f32) -> f32 {
    let s = sqrt(a * a + 4.0);
    var hi = 2.0 / (s - a);
    if a >= 0.0 {
        hi = 0.5 * (a + s);
    }
    var lo = 0.0;
    let disc = a * a - 8.0 * c * c;
    if a > 0.0 && disc > 0.0 {
        let sd = sqrt(disc);
        let y1 = 0.25 * (3.0 * a - sd);
        let y2 = 0.25 * (3.0 * a + sd);
        if p_and_slope(y2, a, c).x <= 0.0 {
            lo = y2;
        } else {
            hi = y1;
        }
    }
    var y = hi;
    if start > 0.0 {
        y = clamp(start, lo, hi);
    }
    for (var i = 0; i < 60; i++) {
        let f = p_and_slope(y, a, c);
        if f.x == 0.0 {
            return y;
        }
        if f.x > 0.0 {
            hi = y;
        } else {
            lo = y;
        }
        let step = f.x / f.y;
        if abs(step) <= 1e-6 * abs(y) {
            return y - step;
        }
        var next = y - step;
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if hi - lo <= 5e-7 * hi {
            return next;
        }
        y = next;
    }
    return y;
}

// The objective's figure of the largest root, and the root (as a start for the next point).
fn figure(cell: Cell, ln_gamma: f32, start: f32) -> vec2<f32> {
    let q = quartic(cell, ln_gamma);
    let y = largest_root(q.a, q.c, start);
    let x = q.scale * y;
    var v = x * x / cell.phi_st;
    switch params.kind {
        case 1u: {
            v = x / q.sqrt_w / cell.phi_st;
        }
        case 2u: {
            v = cell.torque * x;
        }
        case 3u: {
            v = cell.pi_kappa * x * x * x;
        }
        case 4u: {
            v = cell.pi_kappa * x * x * x * q.omega / 6.2831853;
        }
        default: {}
    }
    return vec2<f32>(v, y);
}

// As model::band_scan's jump_margin: positive exactly where the quartic has three positive roots.
fn margin(cell: Cell, ln_gamma: f32) -> f32 {
    let q = quartic(cell, ln_gamma);
    let a = q.a;
    let c = q.c;
    if a <= 0.0 {
        return -9.0 + a;
    }
    let disc = a * a - 8.0 * c * c;
    if disc <= 0.0 {
        return -abs(p_and_slope(0.75 * a, a, c).x) + disc / (a * a + c * c);
    }
    let sd = sqrt(disc);
    let y1 = 0.25 * (3.0 * a - sd);
    let y2 = 0.25 * (3.0 * a + sd);
    return min(p_and_slope(y1, a, c).x, -p_and_slope(y2, a, c).x);
}

fn ln_at(k: u32) -> f32 {
    let n = params.points;
    if k == 0u {
        return params.ln_min;
    }
    if k + 1u >= n {
        return params.ln_max;
    }
    return params.ln_min + (params.ln_max - params.ln_min) * f32(k) / f32(n - 1u);
}

// Golden section for the figure's maximum between the neighbours of scan point k (value vk):
// (ln γ, value) of the best point seen.
fn refine(cell: Cell, k: u32, vk: f32) -> vec2<f32> {
    let n = min(params.points, MAX_POINTS);
    var lo = ln_at(max(k, 1u) - 1u);
    var hi = ln_at(min(k + 1u, n - 1u));
    var x1 = lo + GOLDEN * (hi - lo);
    var x2 = hi - GOLDEN * (hi - lo);
    var f1 = figure(cell, x1, -1.0).x;
    var f2 = figure(cell, x2, -1.0).x;
    // f32 cannot place a smooth top closer than a few 1e-4 in ln γ: 16 steps shrink the
    // bracket (about 0.2) to that
    for (var i = 0; i < 16; i++) {
        if f1 > f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = lo + GOLDEN * (hi - lo);
            f1 = figure(cell, x1, -1.0).x;
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = hi - GOLDEN * (hi - lo);
            f2 = figure(cell, x2, -1.0).x;
        }
    }
    var out = vec2<f32>(ln_at(k), vk);
    if f1 > out.y {
        out = vec2<f32>(x1, f1);
    }
    if f2 > out.y {
        out = vec2<f32>(x2, f2);
    }
    return out;
}

// The indices of the (at most) three largest local maxima of a[0..n], largest first (a plateau
// once, at its first point), and how many local maxima there are in all.
fn top_maxima(a: ptr<function, array<f32, 64>>, n: u32) -> vec4<u32> {
    var top = array<u32, 3>(0u, 0u, 0u);
    var found = 0u;
    for (var k = 0u; k < n; k++) {
        let up = k == 0u || (*a)[k] > (*a)[k - 1u];
        let down = k + 1u == n || (*a)[k] >= (*a)[k + 1u];
        if up && down {
            var pos = min(found, 3u);
            while pos > 0u && (*a)[top[pos - 1u]] < (*a)[k] {
                if pos < 3u {
                    top[pos] = top[pos - 1u];
                }
                pos -= 1u;
            }
            if pos < 3u {
                top[pos] = k;
            }
            found += 1u;
        }
    }
    return vec4<u32>(top[0], top[1], top[2], found);
}

@compute @workgroup_size(64)
fn scan(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= params.count {
        return;
    }
    let cell = cells[id.x];
    let n = min(params.points, MAX_POINTS);
    var values: array<f32, 64>;
    var margins: array<f32, 64>;
    var start = -1.0;
    var finite = true;
    var jump = false;
    for (var k = 0u; k < n; k++) {
        let f = figure(cell, ln_at(k), start);
        start = f.y;
        values[k] = f.x;
        margins[k] = margin(cell, ln_at(k));
        finite = finite && abs(f.x) < 3e38 && f.x == f.x;
        jump = jump || margins[k] > 0.0;
    }
    // the three best local maxima of the figure, as the CPU refines them
    let maxima = top_maxima(&values, n);
    var top = array<u32, 3>(maxima.x, maxima.y, maxima.z);
    let found = maxima.w;
    // jump regions narrower than the spacing: climb the margin near its three best local
    // maxima, stopping at the first positive margin
    let mmaxima = top_maxima(&margins, n);
    var mtop = array<u32, 3>(mmaxima.x, mmaxima.y, mmaxima.z);
    let mfound = mmaxima.w;
    for (var m = 0u; m < min(mfound, 3u) && !jump; m++) {
        let k = mtop[m];
        var lo = ln_at(max(k, 1u) - 1u);
        var hi = ln_at(min(k + 1u, n - 1u));
        var x1 = lo + GOLDEN * (hi - lo);
        var x2 = hi - GOLDEN * (hi - lo);
        var f1 = margin(cell, x1);
        var f2 = margin(cell, x2);
        for (var i = 0; i < 24 && !jump; i++) {
            jump = f1 > 0.0 || f2 > 0.0;
            if f1 > f2 {
                hi = x2;
                x2 = x1;
                f2 = f1;
                x1 = lo + GOLDEN * (hi - lo);
                f1 = margin(cell, x1);
            } else {
                lo = x1;
                x1 = x2;
                f1 = f2;
                x2 = hi - GOLDEN * (hi - lo);
                f2 = margin(cell, x2);
            }
        }
        jump = jump || f1 > 0.0 || f2 > 0.0;
    }
    // golden section between each maximum's neighbours; the best, and the runner-up's value
    var best = vec2<f32>(0.0, -3e38);
    var second = -3e38;
    for (var m = 0u; m < min(found, 3u); m++) {
        let r = refine(cell, top[m], values[top[m]]);
        if r.y > best.y {
            second = best.y;
            best = r;
        } else if r.y > second {
            second = r.y;
        }
    }
    var status = 0.0;
    if found == 0u {
        status = 1.0;
    }
    if jump {
        status = 2.0;
    }
    if !finite {
        status = 3.0;
    }
    result[id.x] = vec4<f32>(best.x, best.y, status, second);
}
