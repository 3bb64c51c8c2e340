//! Plots: thick anti-aliased polylines (solid or dashed), circle markers, shaded x-bands and grid
//! lines, all drawn by one instanced pipeline (`shaders/curves.wgsl`).
//!
//! How it works: data arrive as f64 and are mapped by a [`PlotTransform`] to view-local pixels,
//! still in f64; segments are clipped on the CPU to the plot area (so huge or far-away values
//! never reach f32) and only then stored as f32 instances. Each instance is a quad around one
//! primitive, reaching half a pixel beyond it (where the coverage ramp ends); the fragment
//! shader computes coverage from the distance to a capsule (round joins), a circle or a rect.
//! Dashes follow the cumulative arclength in pixels, carried per segment. Non-finite points, and
//! points ≤ 0 on a log axis, break the polyline.
//!
//! Before upload ([`CurvesView::prepare`]), runs of sub-pixel segments are merged into the fewest
//! segments within 0.02 px of the polyline, opaque rects are split into a fully covered interior
//! (drawn without blending) and a blended rim, and each primitive becomes four vertices of an
//! indexed quad. Each kind has its own pipeline; consecutive primitives of one kind make one
//! draw, so drawing order is kept. All of this matters on software rasterisers (llvmpipe), where
//! per-triangle and per-fragment costs dominate; instancing is slow there too.

use super::Rgba;
use super::ticks::{Tick, ticks};
use bytemuck::{Pod, Zeroable};

/// Linear or base-10 logarithmic axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum AxisScale {
    #[default]
    Linear,
    Log10,
}

/// The data range shown on one axis. `min > max` flips the axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Axis {
    pub min: f64,
    pub max: f64,
    pub scale: AxisScale,
}

impl Axis {
    pub fn linear(min: f64, max: f64) -> Self {
        Axis {
            min,
            max,
            scale: AxisScale::Linear,
        }
    }

    pub fn log10(min: f64, max: f64) -> Self {
        Axis {
            min,
            max,
            scale: AxisScale::Log10,
        }
    }

    /// Position of `v` as a fraction of the range (0 at min, 1 at max); None when not mappable.
    pub fn fraction(&self, v: f64) -> Option<f64> {
        let f = match self.scale {
            AxisScale::Linear => (v - self.min) / (self.max - self.min),
            AxisScale::Log10 => {
                if v <= 0.0 || self.min <= 0.0 || self.max <= 0.0 {
                    return None;
                }
                (v.log10() - self.min.log10()) / (self.max.log10() - self.min.log10())
            }
        };
        f.is_finite().then_some(f)
    }
}

/// The plot area in view-local pixels (origin at the view's top left, y down).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlotArea {
    pub left: f64,
    pub top: f64,
    pub width: f64,
    pub height: f64,
}

impl PlotArea {
    pub fn new(left: f64, top: f64, width: f64, height: f64) -> Self {
        PlotArea {
            left,
            top,
            width,
            height,
        }
    }

    pub fn right(&self) -> f64 {
        self.left + self.width
    }

    pub fn bottom(&self) -> f64 {
        self.top + self.height
    }

    fn expanded(&self, m: f64) -> PlotArea {
        PlotArea::new(
            self.left - m,
            self.top - m,
            self.width + 2.0 * m,
            self.height + 2.0 * m,
        )
    }
}

/// Maps data coordinates to view-local pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlotTransform {
    pub x: Axis,
    pub y: Axis,
    pub area: PlotArea,
}

impl PlotTransform {
    pub fn new(x: Axis, y: Axis, area: PlotArea) -> Self {
        PlotTransform { x, y, area }
    }

    /// Pixel x of a data x, or None (non-finite, or ≤ 0 on a log axis).
    pub fn x_to_pixel(&self, x: f64) -> Option<f64> {
        self.x
            .fraction(x)
            .map(|f| self.area.left + f * self.area.width)
    }

    /// Pixel y of a data y (y grows downwards in pixels), or None.
    pub fn y_to_pixel(&self, y: f64) -> Option<f64> {
        self.y
            .fraction(y)
            .map(|f| self.area.top + (1.0 - f) * self.area.height)
    }

    /// Pixel position of a data point, or None when either coordinate is not mappable.
    pub fn to_pixel(&self, p: [f64; 2]) -> Option<[f64; 2]> {
        Some([self.x_to_pixel(p[0])?, self.y_to_pixel(p[1])?])
    }

    /// Ticks of the x axis with their pixel positions.
    pub fn x_ticks(&self, target: usize) -> Vec<(Tick, f64)> {
        with_pixels(ticks(&self.x, target), |v| self.x_to_pixel(v))
    }

    /// Ticks of the y axis with their pixel positions.
    pub fn y_ticks(&self, target: usize) -> Vec<(Tick, f64)> {
        with_pixels(ticks(&self.y, target), |v| self.y_to_pixel(v))
    }
}

fn with_pixels(t: Vec<Tick>, f: impl Fn(f64) -> Option<f64>) -> Vec<(Tick, f64)> {
    t.into_iter()
        .filter_map(|t| f(t.value).map(|p| (t, p)))
        .collect()
}

/// How a polyline is stroked. Lengths in pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LineStyle {
    Solid {
        width: f32,
    },
    /// Dash and gap lengths measured along the curve.
    Dashed {
        width: f32,
        dash: f32,
        gap: f32,
    },
}

impl LineStyle {
    fn width(&self) -> f32 {
        match *self {
            LineStyle::Solid { width } | LineStyle::Dashed { width, .. } => width,
        }
    }
}

/// Filled circles at the data points. Radius in pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MarkerStyle {
    pub radius: f32,
    pub color: Rgba,
}

/// One data series: a polyline, markers, or both.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    pub points: Vec<[f64; 2]>,
    pub color: Rgba,
    pub line: Option<LineStyle>,
    pub markers: Option<MarkerStyle>,
}

impl Series {
    pub fn line(points: Vec<[f64; 2]>, color: Rgba, width: f32) -> Self {
        Series {
            points,
            color,
            line: Some(LineStyle::Solid { width }),
            markers: None,
        }
    }

    pub fn dashed(points: Vec<[f64; 2]>, color: Rgba, width: f32, dash: f32, gap: f32) -> Self {
        Series {
            points,
            color,
            line: Some(LineStyle::Dashed { width, dash, gap }),
            markers: None,
        }
    }

    pub fn markers(points: Vec<[f64; 2]>, color: Rgba, radius: f32) -> Self {
        Series {
            points,
            color,
            line: None,
            markers: Some(MarkerStyle { radius, color }),
        }
    }
}

/// A shaded x-range across the full plot height (e.g. where microslip no longer holds).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Band {
    pub x0: f64,
    pub x1: f64,
    pub color: Rgba,
}

/// Grid lines at the ticks of both axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridStyle {
    pub color: Rgba,
    /// Minor ticks (log axes) use this colour with its alpha halved.
    pub width: f32,
    pub target_ticks: usize,
}

impl Default for GridStyle {
    fn default() -> Self {
        GridStyle {
            color: Rgba::new(0.5, 0.5, 0.5, 0.35),
            width: 1.0,
            target_ticks: 6,
        }
    }
}

/// A plot: transform, optional area background and grid, bands, then series in drawing order.
#[derive(Clone, Debug, PartialEq)]
pub struct Plot {
    pub transform: PlotTransform,
    pub background: Option<Rgba>,
    pub grid: Option<GridStyle>,
    pub bands: Vec<Band>,
    pub series: Vec<Series>,
}

impl Plot {
    pub fn new(transform: PlotTransform) -> Self {
        Plot {
            transform,
            background: None,
            grid: None,
            bands: Vec::new(),
            series: Vec::new(),
        }
    }
}

/// A hysteresis loop: closed (twist, torque) polyline and dashed lines at ±Ms.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopView {
    pub transform: PlotTransform,
    /// (twist, torque) points; the loop is closed if the last point differs from the first.
    pub points: Vec<[f64; 2]>,
    /// Friction moment Ms at which gross slip starts (torque units of the points).
    pub ms: f64,
    pub color: Rgba,
    pub width: f32,
    pub ms_color: Rgba,
    pub grid: Option<GridStyle>,
    pub background: Option<Rgba>,
}

impl LoopView {
    /// The plot that draws this loop.
    pub fn to_plot(&self) -> Plot {
        let mut pts = self.points.clone();
        if let (Some(&first), Some(&last)) = (pts.first(), pts.last())
            && first != last
        {
            pts.push(first);
        }
        let x = [self.transform.x.min, self.transform.x.max];
        let mut plot = Plot::new(self.transform);
        plot.grid = self.grid;
        plot.background = self.background;
        for ms in [self.ms, -self.ms] {
            plot.series.push(Series::dashed(
                vec![[x[0], ms], [x[1], ms]],
                self.ms_color,
                1.5,
                6.0,
                4.0,
            ));
        }
        plot.series.push(Series::line(pts, self.color, self.width));
        plot
    }
}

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

fn f32x2(p: [f64; 2]) -> [f32; 2] {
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

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct Globals {
    viewport: [f32; 2],
    srgb_target: u32,
    _pad: u32,
    clip_min: [f32; 2],
    clip_max: [f32; 2],
}

/// How far (pixels) a merged segment may stray from the polyline it replaces: far below what
/// an 8-bit coverage ramp can show (at most 0.02 of coverage, about 5 of 255 levels).
const MERGE_TOLERANCE: f64 = 0.02;

/// Two segment instances continue one polyline: same style and colour, and the second starts
/// where the first ends (so a clip or a break in the data always ends a chain).
fn continues(a: &Instance, b: &Instance) -> bool {
    a.kind == KIND_SEGMENT
        && b.kind == KIND_SEGMENT
        && a.p1 == b.p0
        && a.color == b.color
        && a.params[..3] == b.params[..3]
}

/// Distance from `p` to the segment a→b (all in pixels).
fn distance_to_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let d = [b[0] - a[0], b[1] - a[1]];
    let pa = [p[0] - a[0], p[1] - a[1]];
    let len2 = d[0] * d[0] + d[1] * d[1];
    let t = if len2 > 0.0 {
        ((pa[0] * d[0] + pa[1] * d[1]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (pa[0] - t * d[0]).hypot(pa[1] - t * d[1])
}

/// Copies `src` to `out`, replacing each chain of contiguous segments by the fewest segments
/// that stay within [`MERGE_TOLERANCE`] of it (Douglas–Peucker). Densely sampled curves have
/// many sub-pixel segments; drawing each one costs a lot on software rasterisers for no visible
/// gain. Dashes keep their phase: a merged segment takes the arclength of its first piece.
fn merge_segments(src: &[Instance], out: &mut Vec<Instance>, keep: &mut Vec<bool>) {
    let mut i = 0;
    while i < src.len() {
        let mut j = i + 1;
        while j < src.len() && continues(&src[j - 1], &src[j]) {
            j += 1;
        }
        let chain = &src[i..j];
        if chain.len() < 3 {
            out.extend_from_slice(chain);
            i = j;
            continue;
        }
        // Vertex k of the chain: the start of piece k, or the end of the last piece.
        let vertex = |k: usize| {
            let p = if k < chain.len() {
                chain[k].p0
            } else {
                chain[k - 1].p1
            };
            [f64::from(p[0]), f64::from(p[1])]
        };
        let n = chain.len() + 1;
        keep.clear();
        keep.resize(n, false);
        keep[0] = true;
        keep[n - 1] = true;
        let mut stack = vec![(0usize, n - 1)];
        while let Some((a, b)) = stack.pop() {
            let (pa, pb) = (vertex(a), vertex(b));
            let mut worst = (0.0f64, 0usize);
            for k in a + 1..b {
                let d = distance_to_segment(vertex(k), pa, pb);
                if d > worst.0 {
                    worst = (d, k);
                }
            }
            if worst.0 > MERGE_TOLERANCE {
                keep[worst.1] = true;
                stack.push((a, worst.1));
                stack.push((worst.1, b));
            }
        }
        let mut start = 0;
        for k in 1..n {
            if keep[k] {
                let mut seg = chain[start];
                seg.p1 = if k < chain.len() {
                    chain[k].p0
                } else {
                    chain[k - 1].p1
                };
                out.push(seg);
                start = k;
            }
        }
        i = j;
    }
}

/// Sets the quads of rect instances (in `params`: min x, min y, max x, max y): the coverage ramp
/// reaches half a pixel beyond the rect, and the quad is cut half a pixel beyond the clip rect
/// (the fragment test makes the exact cut). An opaque rect is split into its interior, the
/// whole pixels it fully covers inside the clip rect (drawn without blending), and up to four
/// blended pieces around it. Other instances pass through unchanged.
fn place_rects(src: &[Instance], clip_min: [f32; 2], clip_max: [f32; 2], out: &mut Vec<Instance>) {
    for inst in src {
        if inst.kind != KIND_RECT {
            out.push(*inst);
            continue;
        }
        let f = |v: f32| f64::from(v);
        let (p0, p1) = (
            [f(inst.p0[0]), f(inst.p0[1])],
            [f(inst.p1[0]), f(inst.p1[1])],
        );
        let (c0, c1) = (
            [f(clip_min[0]), f(clip_min[1])],
            [f(clip_max[0]), f(clip_max[1])],
        );
        let mut q0 = [0.0; 2];
        let mut q1 = [0.0; 2];
        // Interior pixels [b0, b1) (pixel edges): centres with full coverage, inside the clip.
        let mut b0 = [0.0; 2];
        let mut b1 = [0.0; 2];
        for d in 0..2 {
            q0[d] = (p0[d] - 0.5).max(c0[d] - 0.5);
            q1[d] = (p1[d] + 0.5).min(c1[d] + 0.5).max(q0[d]);
            b0[d] = ((p0[d] + 0.5).max(c0[d]) - 0.5).ceil();
            b1[d] = ((p1[d] - 0.5).min(c1[d]) - 0.5).floor() + 1.0;
        }
        let piece = |lo: [f64; 2], hi: [f64; 2]| Instance {
            params: [lo[0] as f32, lo[1] as f32, hi[0] as f32, hi[1] as f32],
            ..*inst
        };
        let opaque = inst.color[3] >= 1.0;
        let interior = (0..2).all(|d| b0[d] < b1[d] && q0[d] <= b0[d] && b1[d] <= q1[d]);
        if !(opaque && interior) {
            out.push(piece(q0, q1));
            continue;
        }
        out.push(Instance {
            kind: KIND_OPAQUE,
            ..piece(b0, b1)
        });
        let bands = [
            ([q0[0], q0[1]], [q1[0], b0[1]]),
            ([q0[0], b1[1]], [q1[0], q1[1]]),
            ([q0[0], b0[1]], [b0[0], b1[1]]),
            ([b1[0], b0[1]], [q1[0], b1[1]]),
        ];
        for (lo, hi) in bands {
            if lo[0] < hi[0] && lo[1] < hi[1] {
                out.push(piece(lo, hi));
            }
        }
    }
}

/// Which pipeline draws an instance: each kind has its own shader entry points.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Shape {
    Segment = 0,
    Dashed = 1,
    Circle = 2,
    Rect = 3,
    Opaque = 4,
}

/// Internal kind (never made by [`build_instances`]): the opaque interior of a rect.
const KIND_OPAQUE: u32 = u32::MAX;

impl Shape {
    const ALL: [Shape; 5] = [
        Shape::Segment,
        Shape::Dashed,
        Shape::Circle,
        Shape::Rect,
        Shape::Opaque,
    ];

    fn of(i: &Instance) -> Shape {
        match i.kind {
            KIND_SEGMENT if i.params[1] > 0.0 => Shape::Dashed,
            KIND_SEGMENT => Shape::Segment,
            KIND_CIRCLE => Shape::Circle,
            KIND_OPAQUE => Shape::Opaque,
            _ => Shape::Rect,
        }
    }

    fn entry_points(self) -> (&'static str, &'static str) {
        match self {
            Shape::Segment => ("vs_segment", "fs_segment"),
            Shape::Dashed => ("vs_segment", "fs_dashed"),
            Shape::Circle => ("vs_circle", "fs_circle"),
            Shape::Rect => ("vs_rect", "fs_rect"),
            Shape::Opaque => ("vs_opaque", "fs_opaque"),
        }
    }
}

/// Vertices per primitive (a quad) and indices per primitive (two triangles).
const QUAD_VERTICES: usize = 4;
const QUAD_INDICES: usize = 6;

/// The curves pipelines for one target format; shared by every [`CurvesView`].
#[derive(Debug)]
pub struct CurvePipeline {
    /// Indexed by [`Shape`].
    pipelines: Vec<wgpu::RenderPipeline>,
    layout: wgpu::BindGroupLayout,
    srgb_target: bool,
}

impl CurvePipeline {
    /// Builds the pipelines; errors surface in the caller's error scope (see `Renderer::new`).
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("curves.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/curves.wgsl").into()),
        });
        let (layout, pipeline_layout) =
            super::uniform_layout(device, "curves globals", size_of::<Globals>() as u64);
        // The instance's `kind` is not read: each kind has its own pipeline.
        let attributes = wgpu::vertex_attr_array![
            0 => Float32x2, 1 => Float32x2, 2 => Float32x4, 3 => Float32x4
        ];
        let pipelines = Shape::ALL
            .iter()
            .map(|shape| {
                let (vs, fs) = shape.entry_points();
                device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                    label: Some(fs),
                    layout: Some(&pipeline_layout),
                    vertex: wgpu::VertexState {
                        module: &shader,
                        entry_point: Some(vs),
                        compilation_options: Default::default(),
                        buffers: &[Some(wgpu::VertexBufferLayout {
                            array_stride: size_of::<Instance>() as u64,
                            step_mode: wgpu::VertexStepMode::Vertex,
                            attributes: &attributes,
                        })],
                    },
                    primitive: wgpu::PrimitiveState::default(),
                    depth_stencil: None,
                    // Deterministic output: no MSAA, coverage comes from the shader.
                    multisample: wgpu::MultisampleState::default(),
                    fragment: Some(wgpu::FragmentState {
                        module: &shader,
                        entry_point: Some(fs),
                        compilation_options: Default::default(),
                        targets: &[Some(wgpu::ColorTargetState {
                            format,
                            blend: (*shape != Shape::Opaque)
                                .then_some(wgpu::BlendState::ALPHA_BLENDING),
                            write_mask: wgpu::ColorWrites::ALL,
                        })],
                    }),
                    multiview_mask: None,
                    cache: None,
                })
            })
            .collect();
        CurvePipeline {
            pipelines,
            layout,
            srgb_target: format.is_srgb(),
        }
    }
}

/// A run of consecutive primitives drawn by one pipeline (drawing order is kept).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Run {
    shape: Shape,
    start: u32,
    end: u32,
}

/// GPU buffers of one plot view. `prepare` uploads, `paint` draws into a pass it does not own.
#[derive(Debug)]
pub struct CurvesView {
    globals: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    /// Four vertices per primitive, each a copy of its [`Instance`].
    vertices: Option<wgpu::Buffer>,
    /// Two triangles per quad; fixed content, only regrown with the capacity.
    indices: Option<wgpu::Buffer>,
    /// In primitives.
    capacity: usize,
    count: u32,
    runs: Vec<Run>,
    /// Reused between frames (boxed: keeps the view small).
    scratch: Box<Scratch>,
}

/// Per-frame work vectors of a [`CurvesView`].
#[derive(Debug, Default)]
struct Scratch {
    /// The plot's instances as built, after merging, and with rects placed (what is drawn).
    built: Vec<Instance>,
    merged: Vec<Instance>,
    placed: Vec<Instance>,
    keep: Vec<bool>,
    vertices: Vec<Instance>,
}

impl CurvesView {
    pub fn new(device: &wgpu::Device, pipeline: &CurvePipeline) -> Self {
        let (globals, bind_group) = super::uniform_binding(
            device,
            &pipeline.layout,
            "curves globals",
            size_of::<Globals>() as u64,
        );
        CurvesView {
            globals,
            bind_group,
            vertices: None,
            indices: None,
            capacity: 0,
            count: 0,
            runs: Vec::new(),
            scratch: Box::default(),
        }
    }

    /// Builds the plot's instances and uploads them; `viewport` is the size in pixels of the
    /// viewport `paint` will run under (the plot area is in that viewport's local pixels).
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        pipeline: &CurvePipeline,
        plot: &Plot,
        viewport: [u32; 2],
    ) {
        let sc = &mut *self.scratch;
        sc.built.clear();
        build_instances(plot, &mut sc.built);
        sc.merged.clear();
        merge_segments(&sc.built, &mut sc.merged, &mut sc.keep);
        let area = plot.transform.area;
        let (clip_min, clip_max) = (
            f32x2([area.left, area.top]),
            f32x2([area.right(), area.bottom()]),
        );
        sc.placed.clear();
        place_rects(&sc.merged, clip_min, clip_max, &mut sc.placed);
        // Indices must stay below u32::MAX; no real plot comes near this.
        sc.placed.truncate((u32::MAX as usize) / QUAD_INDICES);
        let globals = Globals {
            viewport: [viewport[0].max(1) as f32, viewport[1].max(1) as f32],
            srgb_target: u32::from(pipeline.srgb_target),
            _pad: 0,
            clip_min,
            clip_max,
        };
        queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(&globals));
        let n = sc.placed.len();
        if n > self.capacity || self.vertices.is_none() || self.indices.is_none() {
            self.capacity = n.next_power_of_two().max(256);
            self.vertices = Some(device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("curves vertices"),
                size: (self.capacity * QUAD_VERTICES * size_of::<Instance>()) as u64,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }));
            let indices = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("curves indices"),
                size: (self.capacity * QUAD_INDICES * size_of::<u32>()) as u64,
                usage: wgpu::BufferUsages::INDEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let quads: Vec<u32> = (0..self.capacity as u32)
                .flat_map(|k| {
                    let b = k * QUAD_VERTICES as u32;
                    [b, b + 1, b + 2, b, b + 2, b + 3]
                })
                .collect();
            queue.write_buffer(&indices, 0, bytemuck::cast_slice(&quads));
            self.indices = Some(indices);
        }
        self.runs.clear();
        sc.vertices.clear();
        sc.vertices.reserve(n * QUAD_VERTICES);
        for (k, inst) in sc.placed.iter().enumerate() {
            sc.vertices
                .extend(std::iter::repeat_n(*inst, QUAD_VERTICES));
            let shape = Shape::of(inst);
            let k = k as u32;
            match self.runs.last_mut() {
                Some(run) if run.shape == shape => run.end = k + 1,
                _ => self.runs.push(Run {
                    shape,
                    start: k,
                    end: k + 1,
                }),
            }
        }
        if let Some(buf) = &self.vertices
            && !sc.vertices.is_empty()
        {
            queue.write_buffer(buf, 0, bytemuck::cast_slice(&sc.vertices));
        }
        self.count = n as u32;
    }

    /// Records the draws; the caller owns the pass and has set the viewport (and scissor).
    pub fn paint(&self, pipeline: &CurvePipeline, pass: &mut wgpu::RenderPass<'_>) {
        let (Some(vertices), Some(indices)) = (&self.vertices, &self.indices) else {
            return;
        };
        if self.count == 0 {
            return;
        }
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_vertex_buffer(0, vertices.slice(..));
        pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
        let q = QUAD_INDICES as u32;
        for run in &self.runs {
            pass.set_pipeline(&pipeline.pipelines[run.shape as usize]);
            pass.draw_indexed(run.start * q..run.end * q, 0, 0..1);
        }
    }

    /// Number of primitives uploaded by the last `prepare`.
    pub fn instance_count(&self) -> u32 {
        self.count
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tr() -> PlotTransform {
        PlotTransform::new(
            Axis::linear(0.0, 10.0),
            Axis::log10(1.0, 100.0),
            PlotArea::new(10.0, 20.0, 100.0, 50.0),
        )
    }

    #[test]
    fn mapping_linear_and_log() {
        let t = tr();
        assert_eq!(t.to_pixel([0.0, 100.0]), Some([10.0, 20.0]));
        assert_eq!(t.to_pixel([10.0, 1.0]), Some([110.0, 70.0]));
        let p = t.to_pixel([5.0, 10.0]).unwrap();
        assert!((p[0] - 60.0).abs() < 1e-12 && (p[1] - 45.0).abs() < 1e-12);
        assert_eq!(t.to_pixel([1.0, 0.0]), None);
        assert_eq!(t.to_pixel([f64::NAN, 10.0]), None);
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

    fn polyline_instances(points: Vec<[f64; 2]>, style: LineStyle) -> Vec<Instance> {
        let t = PlotTransform::new(
            Axis::linear(0.0, 100.0),
            Axis::linear(0.0, 100.0),
            PlotArea::new(0.0, 0.0, 100.0, 100.0),
        );
        let mut plot = Plot::new(t);
        plot.series.push(Series {
            points,
            color: Rgba::BLACK,
            line: Some(style),
            markers: None,
        });
        let mut out = Vec::new();
        build_instances(&plot, &mut out);
        out
    }

    #[test]
    fn merging_keeps_the_shape_and_the_dash_phase() {
        // A dense straight run, a corner, then a dense arc.
        let mut pts: Vec<[f64; 2]> = (0..=200).map(|i| [f64::from(i) * 0.25, 20.0]).collect();
        pts.extend((0..=200).map(|i| {
            let a = f64::from(i) / 200.0 * std::f64::consts::PI;
            [50.0 + 20.0 * a.sin(), 40.0 - 20.0 * a.cos()]
        }));
        let style = LineStyle::Dashed {
            width: 2.0,
            dash: 4.0,
            gap: 3.0,
        };
        let src = polyline_instances(pts.clone(), style);
        let mut merged = Vec::new();
        merge_segments(&src, &mut merged, &mut Vec::new());
        assert!(
            merged.len() < src.len() / 4,
            "{} of {}",
            merged.len(),
            src.len()
        );
        // The straight run becomes one segment starting at arclength 0.
        assert_eq!(merged[0].p0, [0.0, 80.0]);
        assert_eq!(merged[0].p1, [50.0, 80.0]);
        assert_eq!(merged[0].params[3], 0.0);
        // Still one chain, from the first point to the last.
        assert!(merged.windows(2).all(|w| w[0].p1 == w[1].p0));
        assert_eq!(merged.last().unwrap().p1, src.last().unwrap().p1);
        // Every original vertex stays within the tolerance of the merged polyline, and each
        // merged segment starts with the dash phase of the piece it starts with.
        let f = |p: [f32; 2]| [f64::from(p[0]), f64::from(p[1])];
        for inst in &src {
            let d = merged
                .iter()
                .map(|m| distance_to_segment(f(inst.p0), f(m.p0), f(m.p1)))
                .fold(f64::INFINITY, f64::min);
            assert!(
                d <= MERGE_TOLERANCE + 1e-9,
                "vertex {:?} off by {d}",
                inst.p0
            );
        }
        for m in &merged {
            let piece = src.iter().find(|i| i.p0 == m.p0).unwrap();
            assert_eq!(piece.params, m.params);
        }
        // Different styles or a break are never merged across.
        let a = polyline_instances(vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]], style);
        let mut b = a.clone();
        b[1].color = [1.0, 0.0, 0.0, 1.0];
        let mut out = Vec::new();
        merge_segments(&b, &mut out, &mut Vec::new());
        assert_eq!(out, b);
    }

    #[test]
    fn opaque_rects_split_into_interior_and_ramp() {
        let rect = |color: [f32; 4]| Instance {
            p0: [10.25, 20.0],
            p1: [50.0, 40.75],
            color,
            params: [0.0; 4],
            kind: KIND_RECT,
        };
        let (c0, c1) = ([0.0, 25.0], [45.5, 100.0]);
        let mut out = Vec::new();
        place_rects(&[rect([1.0, 0.0, 0.0, 0.5])], c0, c1, &mut out);
        // Translucent: one quad, the ramp cut half a pixel beyond the clip rect.
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].params, [9.75, 24.5, 46.0, 41.25]);
        out.clear();
        place_rects(&[rect([1.0, 0.0, 0.0, 1.0])], c0, c1, &mut out);
        assert_eq!(out[0].kind, KIND_OPAQUE);
        // Pixels 11..=45 (centres 11.5..45.5, the clip edge included) and 25..=39 are fully
        // covered and inside.
        assert_eq!(out[0].params, [11.0, 25.0, 46.0, 40.0]);
        // The pieces tile the same quad as before, without overlap.
        let area: f32 = out
            .iter()
            .map(|i| (i.params[2] - i.params[0]) * (i.params[3] - i.params[1]))
            .sum();
        assert_eq!(area, (46.0 - 9.75) * (41.25 - 24.5));
        assert!(out[1..].iter().all(|i| i.kind == KIND_RECT));
    }
}
