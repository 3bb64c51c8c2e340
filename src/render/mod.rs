//! The wgpu renderer: plots (thick anti-aliased curves, markers, bands, grid), the hysteresis
//! loop, the damper schematic, maps (a colour-mapped field with contours and a colour bar) and
//! long time signals (min/max per pixel column, reduced on the GPU), drawn offscreen or inside someone else's render pass.
//!
//! How it works: every view draws in its own local pixel space, `(0, 0)` at the top left of the
//! viewport the caller set. Offscreen, [`FrameRenderer`] sets one viewport per [`View`]; inside an
//! egui paint callback, egui sets it to the callback's rect. Each view keeps its own GPU buffers
//! ([`CurvesView`], [`SchematicView`], [`MapView`]): `prepare` writes them, `paint` only records draws into a
//! pass it does not own, so two plots can coexist in one pass.
//!
//! Colours are sRGB (gamma) with straight alpha. Pipelines are built for one target format; when
//! that format is sRGB the shaders write linear values, otherwise gamma values (egui's case).
//! There is no MSAA and no dithering, so offscreen images are deterministic.

pub mod axis;
pub mod blit;
pub mod curves;
pub mod instant;
pub mod map;
mod offscreen;
pub mod schematic;
pub mod section;
pub mod signal;
pub mod svg;
pub mod ticks;
pub mod view;

pub use axis::{Axis, AxisScale, PlotArea, PlotTransform};
pub use blit::{BlitPipeline, Picture};
pub use curves::{
    Area, Band, CurvePipeline, CurvesView, GridStyle, LineStyle, LoopView, MarkerStyle, Plot,
    Series,
};
pub use instant::SchematicState;
pub use map::{MapField, MapFrame, MapPipeline, MapPlot, MapView, VIRIDIS, colormap};
pub use offscreen::{
    OffscreenRenderer, RgbaImage, read_png, read_texture, target_texture, write_png_atomic,
};
pub use schematic::{SchematicPipeline, SchematicView};
pub use section::{SectionFrame, SectionPipeline, SectionView};
pub use signal::{Signal, SignalBuilder, SignalPipeline, SignalPlot, SignalView};
pub use ticks::{Tick, ticks};
pub use view::{Painter, ViewRef};

/// The colours every pipeline shares (WGSL has no includes).
const COLOUR_WGSL: &str = include_str!("../../shaders/colour.wgsl");

/// A shader module from a source of `shaders/`, with [`COLOUR_WGSL`] before it.
pub(crate) fn shader_module(
    device: &wgpu::Device,
    label: &str,
    source: &str,
) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(format!("{COLOUR_WGSL}\n{source}").into()),
    })
}

/// Errors of the renderer. GPU validation errors are caught in error scopes and returned here
/// rather than left to wgpu's default handler, which panics.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No adapter for the requested backends (headless Linux needs Mesa's llvmpipe or lavapipe).
    #[error("no GPU adapter found (backends {backends:?}): {reason}")]
    NoAdapter {
        backends: wgpu::Backends,
        reason: String,
    },
    #[error("could not open the GPU device: {0}")]
    RequestDevice(#[from] wgpu::RequestDeviceError),
    #[error("GPU error: {0}")]
    Gpu(String),
    #[error("waiting for the GPU failed: {0}")]
    Poll(#[from] wgpu::PollError),
    #[error("reading the frame back failed: {0}")]
    Readback(String),
    #[error("invalid target size {width}x{height} (limit {max})")]
    InvalidSize { width: u32, height: u32, max: u32 },
    #[error(
        "unsupported offscreen format {0:?} (use Rgba8Unorm, Rgba8UnormSrgb, Bgra8Unorm or Bgra8UnormSrgb)"
    )]
    UnsupportedFormat(wgpu::TextureFormat),
    #[error("view rect {0:?} lies outside the {1}x{2} target")]
    ViewOutside(PixelRect, u32, u32),
    #[error("PNG encoding failed: {0}")]
    PngEncode(#[from] png::EncodingError),
    #[error("PNG decoding failed: {0}")]
    PngDecode(#[from] png::DecodingError),
    #[error("PNG has an unsupported layout: {0}")]
    PngLayout(String),
    #[error("I/O error on {path}: {source}")]
    Io {
        path: std::path::PathBuf,
        source: std::io::Error,
    },
}

/// The pipeline layout of one bind group.
pub(crate) fn pipeline_layout(
    device: &wgpu::Device,
    label: &str,
    group: &wgpu::BindGroupLayout,
) -> wgpu::PipelineLayout {
    device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &[Some(group)],
        immediate_size: 0,
    })
}

/// Binding 0: a uniform block of `size` bytes, seen by both stages.
fn uniform_entry(size: u64) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding: 0,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: wgpu::BufferSize::new(size),
        },
        count: None,
    }
}

/// The one bind group layout of our pipelines (a uniform block of `size` bytes, seen by both
/// stages) and the pipeline layout around it.
fn uniform_layout(
    device: &wgpu::Device,
    label: &str,
    size: u64,
) -> (wgpu::BindGroupLayout, wgpu::PipelineLayout) {
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries: &[uniform_entry(size)],
    });
    let pipeline_layout = pipeline_layout(device, label, &layout);
    (layout, pipeline_layout)
}

/// A pipeline without vertex buffers (its vertex shader makes the vertices from their index)
/// drawing into one target of `format`: every view pipeline but the curves'.
fn screen_pipeline(
    device: &wgpu::Device,
    label: &str,
    shader: &wgpu::ShaderModule,
    layout: &wgpu::PipelineLayout,
    [vs, fs]: [&str; 2],
    format: wgpu::TextureFormat,
    blend: Option<wgpu::BlendState>,
) -> wgpu::RenderPipeline {
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module: shader,
            entry_point: Some(vs),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: None,
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module: shader,
            entry_point: Some(fs),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format,
                blend,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// A 2-D texture of one mip level and one sample.
pub(crate) fn texture_2d(
    device: &wgpu::Device,
    label: &str,
    [width, height]: [u32; 2],
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
}

/// Writes the whole of `texture` from `bytes`, rows of `bytes_per_row` packed tight.
pub(crate) fn upload_2d(
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    bytes: &[u8],
    bytes_per_row: u32,
) {
    let size = texture.size();
    queue.write_texture(
        texture.as_image_copy(),
        bytes,
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(bytes_per_row),
            rows_per_image: Some(size.height),
        },
        size,
    );
}

/// A render pass into `target` alone, cleared to `clear` first (kept where `None`).
pub(crate) fn target_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    label: &str,
    target: &wgpu::TextureView,
    clear: Option<wgpu::Color>,
) -> wgpu::RenderPass<'e> {
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: target,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: clear.map_or(wgpu::LoadOp::Load, wgpu::LoadOp::Clear),
                store: wgpu::StoreOp::Store,
            },
        })],
        depth_stencil_attachment: None,
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

/// A bind group layout of a uniform block of `size` bytes (both stages) and an unfiltered 2-D
/// float texture seen by `texture_stage`.
pub(crate) fn uniform_texture_layout(
    device: &wgpu::Device,
    label: &str,
    size: u64,
    texture_stage: wgpu::ShaderStages,
) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(label),
        entries: &[
            uniform_entry(size),
            wgpu::BindGroupLayoutEntry {
                visibility: texture_stage,
                ..texture_entry(1)
            },
        ],
    })
}

/// The bind group of [`uniform_texture_layout`]: `uniform` and `texture`.
pub(crate) fn uniform_texture_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    uniform: &wgpu::Buffer,
    texture: &wgpu::TextureView,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: uniform.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::TextureView(texture),
            },
        ],
    })
}

/// A fragment-stage binding of an unfiltered 2-D float texture (read with `textureLoad`).
fn texture_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: false },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

/// A view's uniform buffer of `size` bytes and its bind group in `layout`.
fn uniform_binding(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    label: &str,
    size: u64,
) -> (wgpu::Buffer, wgpu::BindGroup) {
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: buffer.as_entire_binding(),
        }],
    });
    (buffer, bind_group)
}

/// A colour in sRGB (gamma) space with straight (not premultiplied) alpha, components 0..1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rgba(pub [f32; 4]);

impl Rgba {
    pub const TRANSPARENT: Rgba = Rgba([0.0, 0.0, 0.0, 0.0]);
    pub const WHITE: Rgba = Rgba([1.0, 1.0, 1.0, 1.0]);
    pub const BLACK: Rgba = Rgba([0.0, 0.0, 0.0, 1.0]);

    pub const fn new(r: f32, g: f32, b: f32, a: f32) -> Self {
        Rgba([r, g, b, a])
    }

    /// From 8-bit sRGB components.
    pub fn from_srgba_u8(c: [u8; 4]) -> Self {
        Rgba(c.map(|v| f32::from(v) / 255.0))
    }

    /// The same colour with another alpha.
    pub fn with_alpha(self, a: f32) -> Self {
        Rgba([self.0[0], self.0[1], self.0[2], a])
    }

    /// In the space the target wants: linear for sRGB formats (the hardware re-encodes).
    fn for_target(self, srgb_target: bool) -> [f32; 4] {
        if srgb_target {
            let [r, g, b, a] = self.0;
            [srgb_to_linear(r), srgb_to_linear(g), srgb_to_linear(b), a]
        } else {
            self.0
        }
    }

    /// As a clear colour for a pass on a target of the given kind.
    pub fn to_clear_color(self, srgb_target: bool) -> wgpu::Color {
        let [r, g, b, a] = self.for_target(srgb_target);
        wgpu::Color {
            r: f64::from(r),
            g: f64::from(g),
            b: f64::from(b),
            a: f64::from(a),
        }
    }
}

/// A picture's ink (frames, ticks, labels, markers' rings) and paper, dark or light: light grey
/// on near black, or near black on white; the Design view's map and every CLI picture use it.
pub fn inks(dark: bool) -> (Rgba, Rgba) {
    if dark {
        (
            Rgba::new(0.85, 0.85, 0.85, 1.0),
            Rgba::new(0.1, 0.1, 0.1, 1.0),
        )
    } else {
        (Rgba::new(0.12, 0.12, 0.12, 1.0), Rgba::WHITE)
    }
}

impl From<[u8; 4]> for Rgba {
    fn from(c: [u8; 4]) -> Self {
        Rgba::from_srgba_u8(c)
    }
}

impl From<[f32; 4]> for Rgba {
    fn from(c: [f32; 4]) -> Self {
        Rgba(c)
    }
}

fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// A rectangle of whole pixels in the render target, origin top left.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PixelRect {
    pub x: u32,
    pub y: u32,
    pub width: u32,
    pub height: u32,
}

impl PixelRect {
    pub const fn new(x: u32, y: u32, width: u32, height: u32) -> Self {
        PixelRect {
            x,
            y,
            width,
            height,
        }
    }

    fn fits_in(&self, width: u32, height: u32) -> bool {
        self.width > 0
            && self.height > 0
            && u64::from(self.x) + u64::from(self.width) <= u64::from(width)
            && u64::from(self.y) + u64::from(self.height) <= u64::from(height)
    }
}

/// A GPU context: instance, adapter, device and queue.
#[derive(Clone, Debug)]
pub struct Gpu {
    pub instance: wgpu::Instance,
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
}

impl Gpu {
    /// Opens a device on the backends chosen by the environment (`WGPU_BACKEND`, all by default).
    pub fn new() -> Result<Self, RenderError> {
        Self::from_descriptor(wgpu::InstanceDescriptor::new_without_display_handle_from_env())
    }

    /// Opens a device on the given backends only; an empty set yields [`RenderError::NoAdapter`].
    pub fn with_backends(backends: wgpu::Backends) -> Result<Self, RenderError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        desc.backends = backends;
        Self::from_descriptor(desc)
    }

    fn from_descriptor(desc: wgpu::InstanceDescriptor) -> Result<Self, RenderError> {
        let backends = desc.backends;
        let instance = wgpu::Instance::new(desc);
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::from_env().unwrap_or_default(),
            force_fallback_adapter: false,
            compatible_surface: None,
            apply_limit_buckets: false,
        }))
        .map_err(|e| RenderError::NoAdapter {
            backends,
            reason: e.to_string(),
        })?;
        // Vertex and uniform buffers only, so WebGL2-level limits suffice; take the adapter's
        // texture size so large offscreen frames work.
        let limits = wgpu::Limits::downlevel_webgl2_defaults().using_resolution(adapter.limits());
        let (device, queue) =
            pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
                label: Some("damper-explorer"),
                required_limits: limits,
                ..Default::default()
            }))?;
        Ok(Gpu {
            instance,
            adapter,
            device,
            queue,
        })
    }

    /// Adapter name and backend, for logs and reports.
    pub fn describe(&self) -> String {
        let info = self.adapter.get_info();
        format!("{} ({:?})", info.name, info.backend)
    }
}

/// The pipelines for one target format.
#[derive(Debug)]
pub struct Renderer {
    pub curves: CurvePipeline,
    pub schematic: SchematicPipeline,
    pub map: MapPipeline,
    pub signal: SignalPipeline,
    format: wgpu::TextureFormat,
}

impl Renderer {
    /// Builds every pipeline for `format`; shader or pipeline errors come back as [`RenderError::Gpu`].
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Result<Self, RenderError> {
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let curves = CurvePipeline::new(device, format);
        let schematic = SchematicPipeline::new(device, format);
        let map = MapPipeline::new(device, format);
        let signal = SignalPipeline::new(device, format);
        if let Some(err) = pollster::block_on(scope.pop()) {
            return Err(RenderError::Gpu(err.to_string()));
        }
        Ok(Renderer {
            curves,
            schematic,
            map,
            signal,
            format,
        })
    }

    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }
}

/// What a view shows.
#[derive(Clone, Debug)]
pub enum ViewContent {
    Plot(Plot),
    Loop(LoopView),
    /// The damper's front view.
    Schematic(SchematicState),
    /// The damper's side section.
    Section(SchematicState),
    Map(MapPlot),
    Signal(SignalPlot),
}

impl ViewContent {
    pub fn as_view(&self) -> ViewRef<'_> {
        match self {
            ViewContent::Plot(p) => ViewRef::Plot(p),
            ViewContent::Loop(l) => ViewRef::Loop(l),
            ViewContent::Schematic(s) => ViewRef::Schematic(s),
            ViewContent::Section(s) => ViewRef::Section(s),
            ViewContent::Map(m) => ViewRef::Map(m),
            ViewContent::Signal(s) => ViewRef::Signal(s),
        }
    }
}

/// One view of a frame: content and where it goes in the target.
#[derive(Clone, Debug)]
pub struct View {
    pub rect: PixelRect,
    pub content: ViewContent,
}

/// Everything drawn into one target.
#[derive(Clone, Debug)]
pub struct Frame {
    pub background: Rgba,
    pub views: Vec<View>,
}

/// Draws a [`Frame`] into any texture view of the renderer's format; keeps per-view buffers.
#[derive(Debug)]
pub struct FrameRenderer {
    renderer: Renderer,
    painters: Vec<Painter>,
}

impl FrameRenderer {
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Result<Self, RenderError> {
        Ok(FrameRenderer {
            renderer: Renderer::new(device, format)?,
            painters: Vec::new(),
        })
    }

    pub fn renderer(&self) -> &Renderer {
        &self.renderer
    }

    /// Uploads the frame's data and records one render pass into `encoder` that clears `target`
    /// (of `size` pixels, in the renderer's format) and draws every view in its rect.
    pub fn encode(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        size: (u32, u32),
        frame: &Frame,
    ) -> Result<(), RenderError> {
        let (width, height) = size;
        if let Some(v) = frame.views.iter().find(|v| !v.rect.fits_in(width, height)) {
            return Err(RenderError::ViewOutside(v.rect, width, height));
        }
        let r = &self.renderer;
        self.painters.truncate(frame.views.len());
        for (i, view) in frame.views.iter().enumerate() {
            let viewport = [view.rect.width, view.rect.height];
            let v = view.content.as_view();
            if !self.painters.get(i).is_some_and(|p| p.fits(v)) {
                let p = Painter::new(device, r, v);
                if i < self.painters.len() {
                    self.painters[i] = p;
                } else {
                    self.painters.push(p);
                }
            }
            self.painters[i].prepare(device, queue, encoder, r, v, viewport)?;
        }

        let srgb = self.renderer.format.is_srgb();
        let clear = frame.background.to_clear_color(srgb);
        let mut pass = target_pass(encoder, "frame", target, Some(clear));
        for (view, painter) in frame.views.iter().zip(&self.painters) {
            let rc = view.rect;
            pass.set_viewport(
                rc.x as f32,
                rc.y as f32,
                rc.width as f32,
                rc.height as f32,
                0.0,
                1.0,
            );
            pass.set_scissor_rect(rc.x, rc.y, rc.width, rc.height);
            painter.paint(&self.renderer, &mut pass);
        }
        Ok(())
    }
}
