//! egui's own triangles of the main layer (panels, text, widget frames), drawn by our pipeline
//! (`shaders/ui_mesh.wgsl`) instead of egui-wgpu's.
//!
//! Why: egui-wgpu's fragment shader carries an optional manual texture filter behind a uniform
//! branch. A software rasteriser (Mesa's llvmpipe) runs both sides of such a branch under a mask,
//! integer divisions included, so every pixel of every glyph pays for it: about three times the
//! cost of a plain textured fill, which made egui's widgets the larger half of a frame there.
//!
//! How: at the end of the UI pass the layer's shapes are tessellated here (as egui would), and
//! each run of them between two of our paint callbacks is replaced by one callback that draws
//! the run's meshes in the same order, with the same clip rects, blending and font atlas. Runs
//! that use another texture than the font atlas, and every other layer (tooltips, menus), are
//! left to egui-wgpu.
//!
//! Contained: behind the default cargo feature `own-ui-meshes` (without it egui-wgpu draws
//! everything); egui's vertex layout is checked at compile time; the uploads run in error scopes
//! and a GPU error hands the UI back to egui-wgpu for good
//! ([`super::gpu_health::GpuHealth`]). The font atlas is uploaded only when it changed; egui
//! 0.37 tells an eframe app of a change only in the frame's output, after the UI pass that needs
//! it, so the pass compares egui's copy of the atlas with ours.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use egui::epaint::{ClippedPrimitive, Primitive, Vertex};
use egui::{Color32, LayerId, Shape, TextureId};

use super::gpu_health::{self, GpuHealth};

// `shaders/ui_mesh.wgsl` reads egui's vertices as they are: position, uv, then an sRGBA colour
const _: () = {
    assert!(std::mem::size_of::<Vertex>() == 20);
    assert!(std::mem::offset_of!(Vertex, pos) == 0);
    assert!(std::mem::offset_of!(Vertex, uv) == 8);
    assert!(std::mem::offset_of!(Vertex, color) == 16);
    assert!(std::mem::size_of::<Color32>() == 4);
};

/// Versions of atlas copies, unique in the process: the GPU side keeps its texture while the
/// version it was made from is current, whichever `UiMeshes` made it.
static ATLAS_VERSIONS: AtomicU64 = AtomicU64::new(0);

/// The CPU copy of egui's font atlas that our texture is made from; `version` changes with it.
struct Atlas {
    version: u64,
    size: [usize; 2],
    pixels: Vec<Color32>,
}

/// What the explorer keeps between frames for this: the atlas copy.
#[derive(Default)]
pub struct UiMeshes {
    atlas: Option<Arc<Atlas>>,
    copies: u64,
    batches: usize,
}

impl UiMeshes {
    /// How many runs of shapes the last pass took over.
    pub fn batches(&self) -> usize {
        self.batches
    }

    /// Counts the copies of the font atlas made so far (one more each time it changed).
    pub fn atlas_copies(&self) -> u64 {
        self.copies
    }

    /// Replaces the shapes of `layer` (from this pass) by callbacks that draw them; returns how
    /// many runs were taken over. Must be the layer's last painter in the pass: a later change
    /// to one of its shapes is lost (egui's label selection hides a lost selection that way,
    /// so for one frame such a highlight stays).
    pub fn take_over(&mut self, ctx: &egui::Context, layer: LayerId) -> usize {
        self.sync_atlas(ctx);
        self.batches = 0;
        let Some(atlas) = self.atlas.clone() else {
            return 0;
        };
        let health = GpuHealth::of(ctx);
        // runs of shapes between callbacks, each with the index of its first shape
        let mut runs: Vec<(usize, Vec<egui::epaint::ClippedShape>)> = Vec::new();
        ctx.graphics(|g| {
            let mut run: Option<(usize, Vec<_>)> = None;
            for (i, s) in g
                .get(layer)
                .into_iter()
                .flat_map(|l| l.all_entries())
                .enumerate()
            {
                if matches!(s.shape, Shape::Callback(_)) {
                    runs.extend(run.take());
                } else {
                    run.get_or_insert_with(|| (i, Vec::new())).1.push(s.clone());
                }
            }
            runs.extend(run);
        });
        let ppp = ctx.pixels_per_point();
        let screen = ctx.viewport_rect();
        let mut batches = 0;
        for (first, shapes) in runs {
            let end = first + shapes.len();
            let prims = ctx.tessellate(shapes, ppp);
            let ours = prims.iter().all(|p| match &p.primitive {
                Primitive::Mesh(m) => m.texture_id == TextureId::default(),
                Primitive::Callback(_) => false,
            });
            if !ours {
                continue;
            }
            let callback = egui_wgpu::Callback::new_paint_callback(
                screen,
                MeshBatch {
                    index: batches,
                    prims,
                    atlas: atlas.clone(),
                    health: health.clone(),
                },
            );
            ctx.graphics_mut(|g| {
                let list = g.entry(layer);
                list.set(egui::layers::ShapeIdx(first), screen, callback.into());
                for i in first + 1..end {
                    list.reset_shape(egui::layers::ShapeIdx(i));
                }
            });
            batches += 1;
        }
        self.batches = batches;
        batches
    }

    /// Copies egui's font atlas when it differs from the copy (new glyphs, a new size).
    fn sync_atlas(&mut self, ctx: &egui::Context) {
        // egui hands out only a copy of the atlas: one allocation, copy and compare a frame
        let image = ctx.fonts(|f| f.image());
        let same = self
            .atlas
            .as_ref()
            .is_some_and(|a| a.size == image.size && a.pixels == image.pixels);
        if !same {
            let egui::ColorImage { size, pixels, .. } = image;
            self.copies += 1;
            self.atlas = Some(Arc::new(Atlas {
                version: ATLAS_VERSIONS.fetch_add(1, Ordering::Relaxed) + 1,
                size,
                pixels,
            }));
        }
    }
}

/// The pipeline for one target format.
pub struct MeshPipeline {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    uniform: wgpu::Buffer,
}

const UNIFORM_SIZE: u64 = 16;

impl MeshPipeline {
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> MeshPipeline {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("ui mesh"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/ui_mesh.wgsl").into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("ui mesh"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::VERTEX,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: wgpu::BufferSize::new(UNIFORM_SIZE),
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let pipeline_layout = crate::render::pipeline_layout(device, "ui mesh", &layout);
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("ui mesh"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<Vertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x2, 2 => Uint32],
                })],
            },
            primitive: wgpu::PrimitiveState::default(),
            // one sample, no depth: eframe's pass as the explorer opens it, like our other views
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some(if format.is_srgb() {
                    "fs_linear"
                } else {
                    "fs_gamma"
                }),
                compilation_options: Default::default(),
                // premultiplied alpha, as egui-wgpu blends
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: Some(wgpu::BlendState {
                        color: wgpu::BlendComponent {
                            src_factor: wgpu::BlendFactor::One,
                            dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
                            operation: wgpu::BlendOperation::Add,
                        },
                        alpha: wgpu::BlendComponent {
                            src_factor: wgpu::BlendFactor::OneMinusDstAlpha,
                            dst_factor: wgpu::BlendFactor::One,
                            operation: wgpu::BlendOperation::Add,
                        },
                    }),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        // egui's font texture options: linear filtering, clamped
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("ui mesh atlas"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("ui mesh globals"),
            size: UNIFORM_SIZE,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        MeshPipeline {
            pipeline,
            layout,
            sampler,
            uniform,
        }
    }
}

/// GPU state of the meshes: the pipeline, the atlas texture and one buffer pair per batch.
pub struct MeshResources {
    pipeline: MeshPipeline,
    atlas: Option<(u64, wgpu::BindGroup)>,
    batches: Vec<BatchBuffers>,
    /// The target size in points last written to the uniform.
    screen_points: Option<[f32; 2]>,
    /// Scratch for a batch's vertices and indices, kept to spare the allocations every frame.
    vertices: Vec<Vertex>,
    indices: Vec<u32>,
}

impl MeshResources {
    pub fn new(pipeline: MeshPipeline) -> MeshResources {
        MeshResources {
            pipeline,
            atlas: None,
            batches: Vec::new(),
            screen_points: None,
            vertices: Vec::new(),
            indices: Vec::new(),
        }
    }
}

/// One draw: a mesh's index range in the batch's buffers and its scissor rect in pixels.
struct Draw {
    indices: std::ops::Range<u32>,
    scissor: [u32; 4],
}

struct BatchBuffers {
    vertices: Option<wgpu::Buffer>,
    indices: Option<wgpu::Buffer>,
    draws: Vec<Draw>,
    target: [u32; 2],
}

/// A run of the layer's meshes, drawn in its place.
struct MeshBatch {
    index: usize,
    prims: Vec<ClippedPrimitive>,
    atlas: Arc<Atlas>,
    health: Arc<GpuHealth>,
}

/// egui-wgpu's rounding of a clip rect to a scissor rect, so both clip the same pixels.
fn scissor(clip: egui::Rect, ppp: f32, target: [u32; 2]) -> [u32; 4] {
    let px = |v: f32| (v * ppp).round().max(0.0) as u32;
    let x0 = px(clip.min.x).min(target[0]);
    let y0 = px(clip.min.y).min(target[1]);
    let x1 = px(clip.max.x).clamp(x0, target[0]);
    let y1 = px(clip.max.y).clamp(y0, target[1]);
    [x0, y0, x1 - x0, y1 - y0]
}

/// A buffer of `usage` holding `bytes`, reusing `held` when it is large enough.
fn upload(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    held: &mut Option<wgpu::Buffer>,
    usage: wgpu::BufferUsages,
    bytes: &[u8],
) {
    // vertices (20 bytes) and u32 indices are whole multiples of the copy alignment
    let size = bytes.len() as u64;
    if held.as_ref().is_none_or(|b| b.size() < size) {
        *held = Some(device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("ui mesh"),
            size: size.next_power_of_two(),
            usage: usage | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        }));
    }
    if let Some(b) = held {
        queue.write_buffer(b, 0, bytes);
    }
}

impl MeshResources {
    fn sync_atlas(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, atlas: &Atlas) {
        if self
            .atlas
            .as_ref()
            .is_some_and(|(v, _)| *v == atlas.version)
        {
            return;
        }
        let size = wgpu::Extent3d {
            width: atlas.size[0] as u32,
            height: atlas.size[1] as u32,
            depth_or_array_layers: 1,
        };
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("ui mesh atlas"),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            // gamma values, as egui-wgpu keeps them: the shader multiplies before converting
            format: wgpu::TextureFormat::Rgba8Unorm,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        queue.write_texture(
            texture.as_image_copy(),
            bytemuck::cast_slice(&atlas.pixels),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * size.width),
                rows_per_image: Some(size.height),
            },
            size,
        );
        let view = texture.create_view(&Default::default());
        let p = &self.pipeline;
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("ui mesh"),
            layout: &p.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: p.uniform.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&view),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(&p.sampler),
                },
            ],
        });
        self.atlas = Some((atlas.version, bind_group));
    }
}

impl egui_wgpu::CallbackTrait for MeshBatch {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        screen: &egui_wgpu::ScreenDescriptor,
        _encoder: &mut wgpu::CommandEncoder,
        resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let Some(res) = resources.get_mut::<MeshResources>() else {
            return Vec::new();
        };
        let ((), err) = gpu_health::scoped(device, || self.upload(device, queue, screen, res));
        if let Some(err) = err {
            // nothing of ours is drawn this frame; egui-wgpu takes the UI from the next
            res.batches.clear();
            res.atlas = None;
            self.health.meshes_failed(err);
        }
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        let Some(res) = resources.get::<MeshResources>() else {
            return;
        };
        let (Some((_, bind_group)), Some(b)) = (&res.atlas, res.batches.get(self.index)) else {
            return;
        };
        let (Some(vb), Some(ib)) = (&b.vertices, &b.indices) else {
            return;
        };
        pass.set_viewport(0.0, 0.0, b.target[0] as f32, b.target[1] as f32, 0.0, 1.0);
        pass.set_pipeline(&res.pipeline.pipeline);
        pass.set_bind_group(0, bind_group, &[]);
        pass.set_vertex_buffer(0, vb.slice(..));
        pass.set_index_buffer(ib.slice(..), wgpu::IndexFormat::Uint32);
        for d in &b.draws {
            let [x, y, w, h] = d.scissor;
            pass.set_scissor_rect(x, y, w, h);
            pass.draw_indexed(d.indices.clone(), 0, 0..1);
        }
    }
}

impl MeshBatch {
    fn upload(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        screen: &egui_wgpu::ScreenDescriptor,
        res: &mut MeshResources,
    ) {
        gpu_health::inject_fault(device, gpu_health::Fault::Mesh);
        res.sync_atlas(device, queue, &self.atlas);
        let ppp = screen.pixels_per_point;
        let target = screen.size_in_pixels;
        let points = [target[0] as f32 / ppp, target[1] as f32 / ppp];
        if res.screen_points != Some(points) {
            let uniform = [points[0], points[1], 0.0, 0.0];
            queue.write_buffer(&res.pipeline.uniform, 0, bytemuck::cast_slice(&uniform));
            res.screen_points = Some(points);
        }

        let (vertices, indices) = (&mut res.vertices, &mut res.indices);
        vertices.clear();
        indices.clear();
        let mut draws = Vec::new();
        for p in &self.prims {
            let Primitive::Mesh(m) = &p.primitive else {
                continue;
            };
            let scissor = scissor(p.clip_rect, ppp, target);
            if m.indices.is_empty() || scissor[2] == 0 || scissor[3] == 0 {
                continue;
            }
            // indices are offset here: base vertices are not on every GL
            let base = vertices.len() as u32;
            let first = indices.len() as u32;
            vertices.extend_from_slice(&m.vertices);
            indices.extend(m.indices.iter().map(|i| i + base));
            draws.push(Draw {
                indices: first..indices.len() as u32,
                scissor,
            });
        }
        while res.batches.len() <= self.index {
            res.batches.push(BatchBuffers {
                vertices: None,
                indices: None,
                draws: Vec::new(),
                target,
            });
        }
        let b = &mut res.batches[self.index];
        b.target = target;
        b.draws = draws;
        if !b.draws.is_empty() {
            upload(
                device,
                queue,
                &mut b.vertices,
                wgpu::BufferUsages::VERTEX,
                bytemuck::cast_slice(vertices.as_slice()),
            );
            upload(
                device,
                queue,
                &mut b.indices,
                wgpu::BufferUsages::INDEX,
                bytemuck::cast_slice(indices.as_slice()),
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scissor_rounds_and_clamps_like_egui_wgpu() {
        let r = |a, b, c, d| egui::Rect::from_min_max(egui::pos2(a, b), egui::pos2(c, d));
        assert_eq!(
            scissor(r(10.4, 10.6, 20.5, 30.0), 1.0, [100, 100]),
            [10, 11, 11, 19]
        );
        assert_eq!(
            scissor(r(10.0, 10.0, 20.0, 30.0), 2.0, [100, 100]),
            [20, 20, 20, 40]
        );
        // outside the target: empty, never an underflow
        assert_eq!(
            scissor(r(-50.0, 120.0, -10.0, 200.0), 1.0, [100, 100])[2..],
            [0, 0]
        );
        assert_eq!(
            scissor(r(90.0, 90.0, 500.0, 500.0), 1.0, [100, 100]),
            [90, 90, 10, 10]
        );
    }
}
