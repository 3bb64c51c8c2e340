//! A cached picture: a view drawn once into a texture of its viewport's size and copied to the
//! viewport pixel for pixel in every frame until it changes (`shaders/blit.wgsl`).
//!
//! Why: on a software rasteriser a map's fragment shader (five texel loads, derivatives for
//! the contours, hatching) costs several milliseconds a frame at the explorer's size, whether
//! or not the map changed; the copy costs one load a pixel.
//!
//! How: [`Picture::record`] begins a pass on the picture's own texture (cleared to transparent,
//! in the target's format, so any of our pipelines for that format draws into it as into the
//! target) and hands it to the caller; [`Picture::paint`] draws the texture into the caller's
//! pass, blended as premultiplied colour (which is what alpha blending onto a transparent
//! target leaves).

/// The copy's pipeline for one target format.
#[derive(Debug)]
pub struct BlitPipeline {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    format: wgpu::TextureFormat,
}

impl BlitPipeline {
    /// Builds the pipeline; errors surface in the caller's error scope.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("blit.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/blit.wgsl").into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("blit"),
            entries: &[super::texture_entry(0)],
        });
        let pipeline_layout = super::pipeline_layout(device, "blit", &layout);
        let pipeline = super::screen_pipeline(
            device,
            "blit",
            &shader,
            &pipeline_layout,
            ["vs_blit", "fs_blit"],
            format,
            Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
        );
        BlitPipeline {
            pipeline,
            layout,
            format,
        }
    }
}

/// A picture's texture and its binding.
#[derive(Debug)]
struct Target {
    view: wgpu::TextureView,
    bind_group: wgpu::BindGroup,
    size: [u32; 2],
}

/// One cached picture; its texture is made anew only when its size changes.
#[derive(Debug, Default)]
pub struct Picture {
    target: Option<Target>,
}

impl Picture {
    /// Redraws the picture at `size` pixels: `draw` records into a pass on its texture, cleared
    /// to transparent, whose viewport is the whole texture. Returns the commands to submit
    /// before the pass that paints it.
    pub fn record(
        &mut self,
        device: &wgpu::Device,
        pipeline: &BlitPipeline,
        size: [u32; 2],
        draw: impl FnOnce(&mut wgpu::RenderPass<'_>),
    ) -> wgpu::CommandBuffer {
        let size = [size[0].max(1), size[1].max(1)];
        if self.target.as_ref().is_none_or(|t| t.size != size) {
            let texture = super::texture_2d(
                device,
                "picture",
                size,
                pipeline.format,
                wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            );
            let view = texture.create_view(&Default::default());
            let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("picture"),
                layout: &pipeline.layout,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&view),
                }],
            });
            self.target = Some(Target {
                view,
                bind_group,
                size,
            });
        }
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("picture"),
        });
        if let Some(t) = &self.target {
            let clear = Some(wgpu::Color::TRANSPARENT);
            let mut pass = super::target_pass(&mut encoder, "picture", &t.view, clear);
            draw(&mut pass);
        }
        encoder.finish()
    }

    /// Copies the picture into the caller's pass (its viewport set to the picture's size).
    pub fn paint(&self, pipeline: &BlitPipeline, pass: &mut wgpu::RenderPass<'_>) {
        if let Some(t) = &self.target {
            pass.set_pipeline(&pipeline.pipeline);
            pass.set_bind_group(0, &t.bind_group, &[]);
            pass.draw(0..3, 0..1);
        }
    }
}
