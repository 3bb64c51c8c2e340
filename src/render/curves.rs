//! Plots: thick anti-aliased polylines (solid or dashed), circle markers, shaded x-bands and grid
//! lines, all drawn by one instanced pipeline (`shaders/curves.wgsl`).
//!
//! How it works: data arrive as f64 and are mapped by a [`PlotTransform`] to view-local pixels,
//! still in f64; segments are clipped on the CPU to the plot area (so huge or far-away values
//! never reach f32) and only then stored as f32 instances. Each instance is a quad around one
//! primitive; the fragment shader computes coverage from the distance to a capsule (round joins),
//! a circle or a rect. Dashes follow the cumulative arclength in pixels, carried per segment.
//! Non-finite points, and points ≤ 0 on a log axis, break the polyline.

use super::ticks::{Tick, ticks};
use super::{RenderError, Rgba};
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

/// The curves pipeline for one target format; shared by every [`CurvesView`].
#[derive(Debug)]
pub struct CurvePipeline {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    srgb_target: bool,
}

impl CurvePipeline {
    /// Builds the pipeline; errors surface in the caller's error scope (see `Renderer::new`).
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("curves.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/curves.wgsl").into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("curves globals"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: wgpu::BufferSize::new(size_of::<Globals>() as u64),
                },
                count: None,
            }],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("curves"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let attributes = wgpu::vertex_attr_array![
            0 => Float32x2, 1 => Float32x2, 2 => Float32x4, 3 => Float32x4, 4 => Uint32
        ];
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("curves"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: size_of::<Instance>() as u64,
                    step_mode: wgpu::VertexStepMode::Instance,
                    attributes: &attributes,
                })],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            // Deterministic output: no MSAA, coverage comes from the shader.
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        CurvePipeline {
            pipeline,
            layout,
            srgb_target: format.is_srgb(),
        }
    }
}

/// GPU buffers of one plot view. `prepare` uploads, `paint` draws into a pass it does not own.
#[derive(Debug)]
pub struct CurvesView {
    globals: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    instances: Option<wgpu::Buffer>,
    capacity: usize,
    count: u32,
    scratch: Vec<Instance>,
}

impl CurvesView {
    pub fn new(device: &wgpu::Device, pipeline: &CurvePipeline) -> Self {
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("curves globals"),
            size: size_of::<Globals>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("curves globals"),
            layout: &pipeline.layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: globals.as_entire_binding(),
            }],
        });
        CurvesView {
            globals,
            bind_group,
            instances: None,
            capacity: 0,
            count: 0,
            scratch: Vec::new(),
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
        self.scratch.clear();
        build_instances(plot, &mut self.scratch);
        let area = plot.transform.area;
        let globals = Globals {
            viewport: [viewport[0].max(1) as f32, viewport[1].max(1) as f32],
            srgb_target: u32::from(pipeline.srgb_target),
            _pad: 0,
            clip_min: f32x2([area.left, area.top]),
            clip_max: f32x2([area.right(), area.bottom()]),
        };
        queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(&globals));
        if self.scratch.len() > self.capacity || self.instances.is_none() {
            self.capacity = self.scratch.len().next_power_of_two().max(256);
            self.instances = Some(device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("curves instances"),
                size: (self.capacity * size_of::<Instance>()) as u64,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }));
        }
        if let Some(buf) = &self.instances
            && !self.scratch.is_empty()
        {
            queue.write_buffer(buf, 0, bytemuck::cast_slice(&self.scratch));
        }
        self.count = u32::try_from(self.scratch.len()).unwrap_or(u32::MAX);
    }

    /// Records the draw; the caller owns the pass and has set the viewport (and scissor).
    pub fn paint(&self, pipeline: &CurvePipeline, pass: &mut wgpu::RenderPass<'_>) {
        let Some(buf) = &self.instances else { return };
        if self.count == 0 {
            return;
        }
        pass.set_pipeline(&pipeline.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_vertex_buffer(0, buf.slice(..));
        pass.draw(0..6, 0..self.count);
    }

    /// Number of primitives uploaded by the last `prepare`.
    pub fn instance_count(&self) -> u32 {
        self.count
    }
}

/// Validates a plot's transform: finite, non-degenerate ranges, positive bounds on log axes.
pub fn check_transform(t: &PlotTransform) -> Result<(), RenderError> {
    let ok_axis = |a: &Axis| {
        a.min.is_finite()
            && a.max.is_finite()
            && a.min != a.max
            && (a.scale == AxisScale::Linear || (a.min > 0.0 && a.max > 0.0))
    };
    let a = t.area;
    if ok_axis(&t.x)
        && ok_axis(&t.y)
        && a.width > 0.0
        && a.height > 0.0
        && a.left.is_finite()
        && a.top.is_finite()
    {
        Ok(())
    } else {
        Err(RenderError::InvalidTransform(format!("{t:?}")))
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
}
