//! The damper in side section, after the paper's Fig. 1: the engine side and the shaft on the
//! left, the plunger (1) filled with oil in which the ring (4) floats, the friction discs (2)
//! pressed against the plunger by the springs (3) held by a retainer on the shaft. The model's
//! three bodies share one axis: I1 is the plunger with the engine side, the shaft and the
//! retainer, I2 the disc pack, I3 the ring.
//!
//! How it works: [`PARTS`] is the one description of the drawing, boxes in the section's own
//! units (x along the shaft, r the radius over the plunger's); [`SectionFrame`] maps them to
//! pixels, and the same boxes and colours go to `shaders/section.wgsl` in the uniform, so labels
//! drawn by a UI at [`SectionFrame::anchor`] point at what the shader drew. Each body's rotation
//! shows as marks on its rim seen side-on: a mark at angle φ sits at height R sin φ and is seen
//! while cos φ > 0; the index mark (φ = the body's angle) is brighter.

use bytemuck::{Pod, Zeroable};

use super::instant::SchematicState;

/// A part of the section.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Part {
    Engine,
    Shaft,
    Plunger,
    Oil,
    Ring,
    Interface,
    Discs,
    Springs,
    Retainer,
}

/// Which of the model's bodies a part belongs to (1, 2 or 3; 0 for the oil between them).
pub fn body(part: Part) -> u32 {
    match part {
        Part::Engine | Part::Shaft | Part::Plunger | Part::Retainer => 1,
        Part::Discs => 2,
        Part::Ring => 3,
        Part::Oil | Part::Interface | Part::Springs => 0,
    }
}

/// A box of the section: x from the engine side (0) to the shaft's end (1), r over the plunger's
/// outer radius (0 the axis, 1 the rim); the lower half mirrors the upper.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PartBox {
    pub x0: f32,
    pub r0: f32,
    pub x1: f32,
    pub r1: f32,
}

const fn b(x0: f32, r0: f32, x1: f32, r1: f32) -> PartBox {
    PartBox { x0, r0, x1, r1 }
}

/// The drawing, back to front (the shader draws in this order; the oil is the plunger's cavity).
pub const PARTS: [(Part, PartBox); 9] = [
    (Part::Engine, b(0.00, 0.00, 0.10, 0.72)),
    (Part::Shaft, b(0.10, 0.00, 1.00, 0.09)),
    (Part::Retainer, b(0.84, 0.09, 0.88, 0.90)),
    (Part::Plunger, b(0.28, 0.09, 0.60, 1.00)),
    (Part::Oil, b(0.32, 0.22, 0.56, 0.92)),
    (Part::Ring, b(0.36, 0.32, 0.52, 0.82)),
    (Part::Interface, b(0.60, 0.30, 0.615, 0.90)),
    (Part::Discs, b(0.615, 0.14, 0.70, 0.90)),
    (Part::Springs, b(0.70, 0.40, 0.84, 0.80)),
];

/// Whether a part shows its body's rotation marks (the shaft is too thin to read them on).
pub fn marked(part: Part) -> bool {
    body(part) != 0 && part != Part::Shaft
}

/// The base colour of each part (sRGB); the oil and the interface are coloured by the state.
pub fn color(part: Part) -> [f32; 3] {
    match part {
        Part::Engine => [0.44, 0.47, 0.52],
        Part::Shaft | Part::Plunger | Part::Retainer => [0.64, 0.67, 0.72],
        Part::Discs => [0.78, 0.56, 0.30],
        Part::Ring => [0.40, 0.46, 0.70],
        Part::Springs => [0.90, 0.90, 0.93],
        Part::Oil => [0.12, 0.24, 0.52],
        Part::Interface => [0.96, 0.72, 0.16],
    }
}

/// Where a label goes: its text, the part's point it names (x, r; r < 0 in the lower half),
/// and the label's x; above the section if the point is in the upper half, else below.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Label {
    pub part: Part,
    pub text: &'static str,
    pub at: [f32; 2],
    pub label_x: f32,
    /// 0 or 1: the row of labels, counted away from the section.
    pub row: u32,
}

pub const LABELS: [Label; 7] = [
    Label {
        part: Part::Engine,
        text: "engine side",
        at: [0.05, 0.45],
        label_x: 0.07,
        row: 1,
    },
    Label {
        part: Part::Plunger,
        text: "1 plunger",
        at: [0.30, 0.96],
        label_x: 0.27,
        row: 0,
    },
    Label {
        part: Part::Oil,
        text: "oil",
        at: [0.54, 0.87],
        label_x: 0.50,
        row: 1,
    },
    Label {
        part: Part::Discs,
        text: "2 friction discs",
        at: [0.66, 0.80],
        label_x: 0.73,
        row: 0,
    },
    Label {
        part: Part::Ring,
        text: "4 ring",
        at: [0.44, -0.57],
        label_x: 0.44,
        row: 0,
    },
    Label {
        part: Part::Springs,
        text: "3 springs",
        // on the outer coil's centre line where its wire crosses it (turn 3¼ of 6)
        at: [0.70 + 3.25 * 0.14 / 6.0, -0.72],
        label_x: 0.76,
        row: 0,
    },
    Label {
        part: Part::Shaft,
        text: "shaft",
        at: [0.95, -0.04],
        label_x: 0.95,
        row: 1,
    },
];

/// The springs: the centre lines of the two coils (as a share of the spring box's height),
/// the turns of each across the box and their half height (as a share of the box's height).
pub const COILS: [f32; 4] = [0.2, 0.8, 6.0, 0.13];

/// The box of a part.
pub fn part_box(part: Part) -> PartBox {
    PARTS
        .iter()
        .find(|(p, _)| *p == part)
        .map_or(b(0.0, 0.0, 0.0, 0.0), |(_, b)| *b)
}

/// The section placed in a viewport of `viewport` pixels: room above and below for labels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SectionFrame {
    /// Pixel x of the section's x = 0, and pixels per unit of x.
    pub left: f32,
    pub width: f32,
    /// Pixel y of the axis, and pixels per unit of r.
    pub axis: f32,
    pub radius: f32,
    /// Pixel y of the label rows above (row 0 nearest) and below.
    pub rows_above: [f32; 2],
    pub rows_below: [f32; 2],
}

/// Pixels of x per pixel of radius: the shape of the drawing.
const ASPECT: f32 = 2.6;

impl SectionFrame {
    pub fn new(viewport: [f32; 2]) -> SectionFrame {
        SectionFrame::with_label_row(viewport, 0.0)
    }

    /// As [`SectionFrame::new`], with rows of labels at least `label_row` pixels apart (the
    /// drawing shrinks to keep them inside).
    pub fn with_label_row(viewport: [f32; 2], label_row: f32) -> SectionFrame {
        let [w, h] = [viewport[0].max(1.0), viewport[1].max(1.0)];
        let pad = 0.04 * w;
        let least = if label_row.is_finite() {
            label_row
        } else {
            0.0
        };
        let row = (0.075 * h).clamp(4.0, 18.0).max(least.min(0.2 * h));
        // two rows of labels above and below
        let radius = (0.34 * h)
            .min(0.5 * h - 2.1 * row)
            .min((w - 2.0 * pad).max(1.0) / ASPECT)
            .max(0.5);
        let width = ASPECT * radius;
        let axis = 0.5 * h;
        let top = axis - radius;
        let bottom = axis + radius;
        SectionFrame {
            left: 0.5 * (w - width),
            width,
            axis,
            radius,
            rows_above: [top - 0.55 * row, top - 1.55 * row],
            rows_below: [bottom + 0.55 * row, bottom + 1.55 * row],
        }
    }

    /// The pixel of section point (x, r).
    pub fn to_px(&self, x: f32, r: f32) -> [f32; 2] {
        [self.left + x * self.width, self.axis - r * self.radius]
    }

    /// The point a label names, in pixels.
    pub fn anchor(&self, label: &Label) -> [f32; 2] {
        self.to_px(label.at[0], label.at[1])
    }

    /// The centre of the label's text, in pixels.
    pub fn label_pos(&self, label: &Label) -> [f32; 2] {
        let x = self.left + label.label_x * self.width;
        let row = label.row.min(1) as usize;
        let y = if label.at[1] >= 0.0 {
            self.rows_above[row]
        } else {
            self.rows_below[row]
        };
        [x, y]
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct Params {
    viewport: [f32; 2],
    srgb_target: u32,
    _pad0: u32,
    /// left, width, axis, radius of the [`SectionFrame`].
    frame: [f32; 4],
    friction_state: f32,
    oil_shear: f32,
    _pad1: [f32; 2],
    /// x0, r0, x1, r1 of each part, in [`PARTS`] order.
    boxes: [[f32; 4]; 9],
    /// Colour of each part, w: the body it belongs to.
    colors: [[f32; 4]; 9],
    coils: [f32; 4],
    /// (sin, cos) of the eight rim marks of each body, two to an entry.
    marks: [[f32; 4]; 12],
}

/// Marks on each body's rim; the first is its index mark.
const MARKS: usize = 8;

/// (sin, cos) of each body's marks: sines and cosines once a frame, not once a pixel.
fn mark_table(angles: [f64; 3]) -> [[f32; 4]; 12] {
    let mut out = [[0.0; 4]; 12];
    for (b, a) in angles.iter().enumerate() {
        for j in 0..MARKS {
            let phi = a + std::f64::consts::TAU * j as f64 / MARKS as f64;
            let k = b * MARKS + j;
            let (s, c) = if phi.is_finite() {
                phi.sin_cos()
            } else {
                (0.0, 0.0)
            };
            out[k / 2][2 * (k % 2)] = s as f32;
            out[k / 2][2 * (k % 2) + 1] = c as f32;
        }
    }
    out
}

/// The section pipeline for one target format.
#[derive(Debug)]
pub struct SectionPipeline {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    srgb_target: bool,
}

impl SectionPipeline {
    /// Builds the pipeline; errors surface in the caller's error scope (see `Renderer::new`).
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let shader = super::shader_module(
            device,
            "section.wgsl",
            include_str!("../../shaders/section.wgsl"),
        );
        let (layout, pipeline_layout) =
            super::uniform_layout(device, "section params", size_of::<Params>() as u64);
        let pipeline = super::screen_pipeline(
            device,
            "section",
            &shader,
            &pipeline_layout,
            ["vs_main", "fs_main"],
            format,
            Some(wgpu::BlendState::ALPHA_BLENDING),
        );
        SectionPipeline {
            pipeline,
            layout,
            srgb_target: format.is_srgb(),
        }
    }
}

/// GPU buffers of one section view.
#[derive(Debug)]
pub struct SectionView {
    params: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
}

impl SectionView {
    pub fn new(device: &wgpu::Device, pipeline: &SectionPipeline) -> Self {
        let (params, bind_group) = super::uniform_binding(
            device,
            &pipeline.layout,
            "section params",
            size_of::<Params>() as u64,
        );
        SectionView { params, bind_group }
    }

    /// Uploads the state; `viewport` is the size in pixels of the viewport `paint` runs under.
    pub fn prepare(
        &self,
        queue: &wgpu::Queue,
        pipeline: &SectionPipeline,
        state: &SchematicState,
        viewport: [u32; 2],
    ) {
        let vp = [viewport[0].max(1) as f32, viewport[1].max(1) as f32];
        let f = SectionFrame::with_label_row(vp, state.label_row);
        let finite_or = |v: f32, d: f32| if v.is_finite() { v } else { d };
        let mut boxes = [[0.0; 4]; 9];
        let mut colors = [[0.0; 4]; 9];
        for (i, (part, pb)) in PARTS.iter().enumerate() {
            boxes[i] = [pb.x0, pb.r0, pb.x1, pb.r1];
            let [r, g, b] = color(*part);
            let marks = if marked(*part) { body(*part) } else { 0 };
            colors[i] = [r, g, b, marks as f32];
        }
        let p = Params {
            viewport: vp,
            srgb_target: u32::from(pipeline.srgb_target),
            _pad0: 0,
            frame: [f.left, f.width, f.axis, f.radius],
            friction_state: finite_or(state.friction_state, 0.0).clamp(0.0, 2.0),
            oil_shear: finite_or(state.oil_shear, 0.0).clamp(0.0, 1.0),
            _pad1: [0.0; 2],
            boxes,
            colors,
            coils: COILS,
            marks: mark_table(state.angles),
        };
        queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&p));
    }

    /// Records the draw into a pass the caller owns, under the viewport it has set.
    pub fn paint(&self, pipeline: &SectionPipeline, pass: &mut wgpu::RenderPass<'_>) {
        pass.set_pipeline(&pipeline.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        // each part two quads, one instance each, in drawing order
        pass.draw(0..12, 0..PARTS.len() as u32);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_label_points_into_its_part() {
        for l in &LABELS {
            let b = part_box(l.part);
            let (x, r) = (l.at[0], l.at[1].abs());
            assert!(
                (b.x0..=b.x1).contains(&x) && (b.r0..=b.r1).contains(&r),
                "{} at {:?} outside {b:?}",
                l.text,
                l.at
            );
            // and not into a part drawn over it
            let later = PARTS.iter().skip_while(|(p, _)| *p != l.part).skip(1);
            for (p, o) in later {
                let inside = (o.x0..=o.x1).contains(&x) && (o.r0..=o.r1).contains(&r);
                assert!(!inside, "{} is covered by {p:?}", l.text);
            }
        }
    }

    #[test]
    fn the_frame_fits_the_viewport_with_room_for_labels() {
        for vp in [
            [400.0, 300.0],
            [300.0, 400.0],
            [1200.0, 200.0],
            [30.0, 20.0],
        ] {
            let f = SectionFrame::new(vp);
            let [x0, y0] = f.to_px(0.0, 1.0);
            let [x1, y1] = f.to_px(1.0, -1.0);
            assert!(
                x0 >= 0.0 && x1 <= vp[0] && y0 >= 0.0 && y1 <= vp[1],
                "{vp:?}: {f:?}"
            );
            assert!(
                f.rows_above[1] >= 0.0 && f.rows_below[1] <= vp[1],
                "{vp:?}: {f:?}"
            );
        }
    }
}
