//! The damper schematic seen face-on: housing (body 1), friction discs (body 2) and the ring in
//! its oil gap (body 3), each with radial marks that make its rotation visible.
//!
//! How it works: a mesh built in the vertex shader (a 16-sided ring of quads around the annuli,
//! leaving out the empty corners and the shaft hole, plus a small quad for the hub dot) covers
//! every visible pixel, and `shaders/schematic.wgsl` evaluates signed distances to the annuli
//! per pixel (one-pixel coverage ramps, no MSAA); only the marks of the body a pixel can belong
//! to are evaluated. All inputs sit in one small uniform buffer, so a frame costs a 48-byte
//! upload and a 102-vertex draw without vertex buffers.

use bytemuck::{Pod, Zeroable};
use std::f64::consts::TAU;

pub use super::instant::{GROSS_SLIP, MICROSLIP, STUCK, SchematicState};

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct Params {
    viewport: [f32; 2],
    srgb_target: u32,
    _pad0: u32,
    angles: [f32; 4],
    friction_state: f32,
    oil_shear: f32,
    _pad1: [f32; 2],
}

/// Vertices of the schematic's mesh: `6 * SIDES + 6` in `shaders/schematic.wgsl`.
const MESH_VERTICES: u32 = 6 * 16 + 6;

/// Reduce in f64 first: large accumulated angles would lose the marks' position in f32.
fn wrap(a: f64) -> f32 {
    if a.is_finite() {
        a.rem_euclid(TAU) as f32
    } else {
        0.0
    }
}

/// The schematic pipelines for one target format: the front view, and the side section
/// ([`super::section`]).
#[derive(Debug)]
pub struct SchematicPipeline {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    srgb_target: bool,
    section: super::section::SectionPipeline,
}

impl SchematicPipeline {
    /// Builds the pipeline; errors surface in the caller's error scope (see `Renderer::new`).
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let shader = super::shader_module(
            device,
            "schematic.wgsl",
            include_str!("../../shaders/schematic.wgsl"),
        );
        let (layout, pipeline_layout) =
            super::uniform_layout(device, "schematic params", size_of::<Params>() as u64);
        let pipeline = super::screen_pipeline(
            device,
            "schematic",
            &shader,
            &pipeline_layout,
            ["vs_main", "fs_main"],
            format,
            Some(wgpu::BlendState::ALPHA_BLENDING),
        );
        SchematicPipeline {
            pipeline,
            layout,
            srgb_target: format.is_srgb(),
            section: super::section::SectionPipeline::new(device, format),
        }
    }

    /// The side section's pipeline.
    pub fn section(&self) -> &super::section::SectionPipeline {
        &self.section
    }
}

/// GPU buffers of one schematic view.
#[derive(Debug)]
pub struct SchematicView {
    params: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
}

impl SchematicView {
    pub fn new(device: &wgpu::Device, pipeline: &SchematicPipeline) -> Self {
        let (params, bind_group) = super::uniform_binding(
            device,
            &pipeline.layout,
            "schematic params",
            size_of::<Params>() as u64,
        );
        SchematicView { params, bind_group }
    }

    /// Uploads the state; `viewport` is the size in pixels of the viewport `paint` runs under.
    pub fn prepare(
        &self,
        queue: &wgpu::Queue,
        pipeline: &SchematicPipeline,
        state: &SchematicState,
        viewport: [u32; 2],
    ) {
        let [a1, a2, a3] = state.angles;
        let finite_or = |v: f32, d: f32| if v.is_finite() { v } else { d };
        let p = Params {
            viewport: [viewport[0].max(1) as f32, viewport[1].max(1) as f32],
            srgb_target: u32::from(pipeline.srgb_target),
            _pad0: 0,
            angles: [wrap(a1), wrap(a2), wrap(a3), 0.0],
            friction_state: finite_or(state.friction_state, 0.0).clamp(0.0, 2.0),
            oil_shear: finite_or(state.oil_shear, 0.0).clamp(0.0, 1.0),
            _pad1: [0.0; 2],
        };
        queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&p));
    }

    /// Records the draw into a pass the caller owns, under the viewport it has set.
    pub fn paint(&self, pipeline: &SchematicPipeline, pass: &mut wgpu::RenderPass<'_>) {
        pass.set_pipeline(&pipeline.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.draw(0..MESH_VERTICES, 0..1);
    }
}
