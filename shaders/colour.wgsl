// Colours shared by the pipelines: prepended to each shader's source at load
// (`render::shader_module`), as WGSL has no includes.

// sRGB to linear, for targets that do not encode (colours are given as sRGB).
fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    let lo = c / 12.92;
    let hi = pow((c + vec3<f32>(0.055)) / 1.055, vec3<f32>(2.4));
    return select(hi, lo, c <= vec3<f32>(0.04045));
}

// The friction contact's state: 0 stuck (green), 1 microslip (amber), 2 gross slip (red).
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

// The oil's shear, 0 to 1: calm blue through cyan to hot yellow.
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
