//! The GPU side of the curves: rect placement, the pipelines (one per primitive kind) and a
//! view's buffers, uploaded in `prepare` and drawn in `paint`.

use bytemuck::{Pod, Zeroable};

use super::Plot;
use super::instances::{Instance, KIND_CIRCLE, KIND_RECT, KIND_SEGMENT, build_instances, f32x2};
use super::simplify::merge_segments;

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct Globals {
    viewport: [f32; 2],
    srgb_target: u32,
    _pad: u32,
    clip_min: [f32; 2],
    clip_max: [f32; 2],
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
        let shader = crate::render::shader_module(
            device,
            "curves.wgsl",
            include_str!("../../../shaders/curves.wgsl"),
        );
        let (layout, pipeline_layout) =
            crate::render::uniform_layout(device, "curves globals", size_of::<Globals>() as u64);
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
        let (globals, bind_group) = crate::render::uniform_binding(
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
