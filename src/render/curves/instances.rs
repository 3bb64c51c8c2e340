//! The CPU side of the curves: a plot becomes primitives (segments, circles, rects) in
//! view-local pixels, clipped in f64 before anything is narrowed to f32.

use bytemuck::{Pod, Zeroable};

use super::{LineStyle, Plot, PlotArea, PlotTransform, Rgba};

/// One primitive as the shader reads it.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct Instance {
    pub p0: [f32; 2],
    pub p1: [f32; 2],
    pub color: [f32; 4],
    /// Half width or radius, dash, gap, arclength at p0.
    pub params: [f32; 4],
    pub kind: u32,
}

pub const KIND_SEGMENT: u32 = 0;
pub const KIND_CIRCLE: u32 = 1;
pub const KIND_RECT: u32 = 2;

/// A pixel position in f32, once it is known to be near the view.
pub(crate) fn f32x2(p: [f64; 2]) -> [f32; 2] {
    [p[0] as f32, p[1] as f32]
}

/// Liang–Barsky: the parameter range of a→b inside `r`, or None when it misses.
fn clip_segment(a: [f64; 2], b: [f64; 2], r: &PlotArea) -> Option<(f64, f64)> {
    let d = [b[0] - a[0], b[1] - a[1]];
    let mut t0 = 0.0f64;
    let mut t1 = 1.0f64;
    let checks = [
        (-d[0], a[0] - r.left),
        (d[0], r.right() - a[0]),
        (-d[1], a[1] - r.top),
        (d[1], r.bottom() - a[1]),
    ];
    for (p, q) in checks {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    (t0 <= t1).then_some((t0, t1))
}

/// Appends the instances of a plot, in drawing order, to `out`.
pub fn build_instances(plot: &Plot, out: &mut Vec<Instance>) {
    let tr = &plot.transform;
    let area = tr.area;
    let rect = |x0: f64, x1: f64, y0: f64, y1: f64, color: Rgba| Instance {
        p0: f32x2([x0.min(x1), y0.min(y1)]),
        p1: f32x2([x0.max(x1), y0.max(y1)]),
        color: color.0,
        params: [0.0; 4],
        kind: KIND_RECT,
    };
    if let Some(bg) = plot.background {
        out.push(rect(area.left, area.right(), area.top, area.bottom(), bg));
    }
    for b in &plot.bands {
        let (Some(x0), Some(x1)) = (tr.x_to_pixel(b.x0), tr.x_to_pixel(b.x1)) else {
            continue;
        };
        let lo = x0.min(x1).max(area.left);
        let hi = x0.max(x1).min(area.right());
        if lo < hi {
            out.push(rect(lo, hi, area.top, area.bottom(), b.color));
        }
    }
    for a in &plot.areas {
        for (x0, x1, y0, y1) in area_columns(tr, &a.points) {
            out.push(rect(x0, x1, y0, y1, a.color));
        }
    }
    if let Some(g) = plot.grid {
        let hw = 0.5 * g.width;
        let minor = g.color.with_alpha(g.color.0[3] * 0.5);
        for (t, px) in tr.x_ticks(g.target_ticks) {
            let c = if t.major { g.color } else { minor };
            push_segment(out, [px, area.top], [px, area.bottom()], c, hw, None, 0.0);
        }
        for (t, py) in tr.y_ticks(g.target_ticks) {
            let c = if t.major { g.color } else { minor };
            push_segment(out, [area.left, py], [area.right(), py], c, hw, None, 0.0);
        }
    }
    for s in &plot.series {
        if let Some(style) = s.line {
            push_polyline(out, tr, &s.points, s.color, style);
        }
        if let Some(m) = s.markers {
            let clip = area.expanded(f64::from(m.radius) + 1.0);
            for p in s.points.iter().filter_map(|&p| tr.to_pixel(p)) {
                if p[0] >= clip.left
                    && p[0] <= clip.right()
                    && p[1] >= clip.top
                    && p[1] <= clip.bottom()
                {
                    out.push(Instance {
                        p0: f32x2(p),
                        p1: f32x2(p),
                        color: m.color.0,
                        params: [m.radius, 0.0, 0.0, 0.0],
                        kind: KIND_CIRCLE,
                    });
                }
            }
        }
    }
}

/// An area's pixel columns inside the plot area: (x0, x1, y0, y1) with x1 = x0 + 1, each column
/// taken by the pair of points whose pixel span holds its centre (a point that does not map,
/// as 0 on a log axis, breaks the area there).
pub(crate) fn area_columns(tr: &PlotTransform, points: &[[f64; 3]]) -> Vec<(f64, f64, f64, f64)> {
    let area = tr.area;
    let px: Vec<Option<[f64; 3]>> = points
        .iter()
        .map(|&[x, lo, hi]| Some([tr.x_to_pixel(x)?, tr.y_to_pixel(lo)?, tr.y_to_pixel(hi)?]))
        .collect();
    let mut out = Vec::new();
    for w in px.windows(2) {
        let (Some(a), Some(b)) = (w[0], w[1]) else {
            continue;
        };
        if b[0] <= a[0] || b[0].is_nan() {
            continue;
        }
        let first = (a[0] - 0.5).ceil().max(area.left.floor());
        let last = (b[0] - 0.5).ceil().min(area.right().ceil());
        let mut c = first;
        while c < last {
            let t = (c + 0.5 - a[0]) / (b[0] - a[0]);
            let lo = a[1] + t * (b[1] - a[1]);
            let hi = a[2] + t * (b[2] - a[2]);
            let (y0, y1) = (lo.min(hi).max(area.top), lo.max(hi).min(area.bottom()));
            if y0 < y1 {
                out.push((c, c + 1.0, y0, y1));
            }
            c += 1.0;
        }
    }
    out
}

/// Pushes the segment a→b; `s0` is the arclength at a, for dashes.
fn push_segment(
    out: &mut Vec<Instance>,
    a: [f64; 2],
    b: [f64; 2],
    color: Rgba,
    half_width: f32,
    dash: Option<(f32, f32)>,
    s0: f64,
) {
    let (dash_on, dash_off) = dash.unwrap_or((0.0, 0.0));
    out.push(Instance {
        p0: f32x2(a),
        p1: f32x2(b),
        color: color.0,
        params: [half_width, dash_on, dash_off, s0 as f32],
        kind: KIND_SEGMENT,
    });
}

fn push_polyline(
    out: &mut Vec<Instance>,
    tr: &PlotTransform,
    points: &[[f64; 2]],
    color: Rgba,
    style: LineStyle,
) {
    let width = style.width();
    if !(width.is_finite() && width > 0.0) {
        return;
    }
    let hw = 0.5 * width;
    let dash = match style {
        LineStyle::Dashed { dash, gap, .. } if dash > 0.0 && gap > 0.0 => Some((dash, gap)),
        _ => None,
    };
    let period = dash.map_or(0.0, |(a, b)| f64::from(a) + f64::from(b));
    let clip = tr.area.expanded(f64::from(hw) + 2.0);
    let mut prev: Option<[f64; 2]> = None;
    let mut s = 0.0f64;
    for &p in points {
        let Some(b) = tr.to_pixel(p) else {
            // Break the line; the next dash pattern starts afresh.
            prev = None;
            s = 0.0;
            continue;
        };
        if let Some(a) = prev {
            let len = (b[0] - a[0]).hypot(b[1] - a[1]);
            if len > 0.0 {
                if let Some((t0, t1)) = clip_segment(a, b, &clip) {
                    let lerp = |t: f64| [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
                    // Reduce in f64 so the f32 arclength stays small and exact enough.
                    let s0 = if period > 0.0 {
                        (s + t0 * len).rem_euclid(period)
                    } else {
                        0.0
                    };
                    push_segment(out, lerp(t0), lerp(t1), color, hw, dash, s0);
                }
                s += len;
            }
        }
        prev = Some(b);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::curves::{Axis, Series};

    fn tr() -> PlotTransform {
        PlotTransform::new(
            Axis::linear(0.0, 10.0),
            Axis::log10(1.0, 100.0),
            PlotArea::new(10.0, 20.0, 100.0, 50.0),
        )
    }

    #[test]
    fn nan_breaks_the_polyline_and_far_points_are_clipped() {
        let mut plot = Plot::new(tr());
        plot.series.push(Series::line(
            vec![
                [0.0, 2.0],
                [1.0, 3.0],
                [f64::NAN, 3.0],
                [2.0, 4.0],
                [3.0, f64::INFINITY],
                [4.0, 5.0],
                [5.0, 5.0],
                [1e300, 5.0],
            ],
            Rgba::BLACK,
            2.0,
        ));
        let mut out = Vec::new();
        build_instances(&plot, &mut out);
        // (0,2)-(1,3), (4,5)-(5,5), and (5,5)-(1e300,5) clipped to the area.
        assert_eq!(out.len(), 3);
        assert!(
            out.iter()
                .all(|i| i.p0.iter().chain(&i.p1).all(|v| v.abs() < 1e4))
        );
    }

    #[test]
    fn dash_phase_follows_arclength() {
        let t = PlotTransform::new(
            Axis::linear(0.0, 100.0),
            Axis::linear(0.0, 100.0),
            PlotArea::new(0.0, 0.0, 100.0, 100.0),
        );
        let mut plot = Plot::new(t);
        plot.series.push(Series::dashed(
            vec![[0.0, 50.0], [7.0, 50.0], [20.0, 50.0]],
            Rgba::BLACK,
            2.0,
            4.0,
            6.0,
        ));
        let mut out = Vec::new();
        build_instances(&plot, &mut out);
        assert_eq!(out.len(), 2);
        assert_eq!(out[0].params[3], 0.0);
        assert_eq!(out[1].params[3], 7.0);
    }
}
