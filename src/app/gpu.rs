//! Our pipelines inside egui: paint callbacks whose `prepare` uploads into per-view buffers kept
//! in egui-wgpu's callback resources and whose `paint` only draws, both through
//! `render::view::Painter` as the offscreen renderer does. Every allocation and upload
//! in a callback runs inside error scopes: a callback cannot return an error, and wgpu's default
//! for an error outside a scope is a panic. What a scope catches goes to [`GpuHealth`], the
//! failed view is dropped (painting nothing rather than an invalid buffer) and the explorer says
//! so on its next frame.

use std::collections::HashMap;
use std::sync::Arc;

pub use super::gpu_health::{Fault, GpuHealth, inject_fault, scoped};

use crate::render::{Painter, Plot, Renderer, SchematicState, SignalPlot, ViewRef};

/// Pipelines for egui's target format and the buffers of every view, by view id.
pub struct GpuResources {
    pub renderer: Renderer,
    /// Each view's buffers and the key of what they hold: an unchanged key skips the upload.
    views: HashMap<egui::Id, (Painter, Option<u64>)>,
}

impl GpuResources {
    pub fn new(renderer: Renderer) -> GpuResources {
        GpuResources {
            renderer,
            views: HashMap::new(),
        }
    }
}

/// Registers our pipelines with an egui-wgpu renderer; `Err` if they cannot be built.
pub fn install(
    device: &wgpu::Device,
    format: wgpu::TextureFormat,
    egui_renderer: &mut egui_wgpu::Renderer,
) -> Result<(), String> {
    let renderer = Renderer::new(device, format).map_err(|e| e.to_string())?;
    #[cfg(feature = "own-ui-meshes")]
    {
        let (meshes, err) = scoped(device, || super::mesh::MeshPipeline::new(device, format));
        if let Some(err) = err {
            return Err(format!("the UI mesh pipeline could not be built: {err}"));
        }
        egui_renderer
            .callback_resources
            .insert(super::mesh::MeshResources::new(meshes));
    }
    egui_renderer
        .callback_resources
        .insert(GpuResources::new(renderer));
    Ok(())
}

/// What one callback draws (a plot shared with the app's cache, not copied per frame).
pub enum Content {
    Plot(Arc<Plot>),
    /// The front view.
    Schematic(SchematicState),
    /// The side section.
    Section(SchematicState),
    /// A long time signal (reduced on the GPU before egui's pass).
    Signal(Arc<SignalPlot>),
}

impl Content {
    fn as_view(&self) -> ViewRef<'_> {
        match self {
            Content::Plot(p) => ViewRef::Plot(p),
            Content::Schematic(s) => ViewRef::Schematic(s),
            Content::Section(s) => ViewRef::Section(s),
            Content::Signal(s) => ViewRef::Signal(s),
        }
    }
}

pub struct ViewCallback {
    pub id: egui::Id,
    pub content: Content,
    /// Identifies the content: a plot whose key is the one uploaded last is not uploaded again.
    pub key: Option<u64>,
    /// Size in physical pixels of the viewport egui sets for the callback's rect.
    pub viewport: [u32; 2],
    pub health: Arc<GpuHealth>,
}

impl egui_wgpu::CallbackTrait for ViewCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen: &egui_wgpu::ScreenDescriptor,
        encoder: &mut wgpu::CommandEncoder,
        resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let Some(res) = resources.get_mut::<GpuResources>() else {
            return Vec::new();
        };
        let (done, err) = scoped(device, || self.upload(device, queue, encoder, res));
        if let Some(err) = err.or(done.err().map(|e| e.to_string())) {
            res.views.remove(&self.id);
            self.health.view_failed(err);
        }
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        let Some(res) = resources.get::<GpuResources>() else {
            return;
        };
        if let Some((painter, _)) = res.views.get(&self.id) {
            painter.paint(&res.renderer, pass);
        }
    }
}

impl ViewCallback {
    fn upload(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        res: &mut GpuResources,
    ) -> Result<(), crate::render::RenderError> {
        inject_fault(device, Fault::View);
        let v = self.content.as_view();
        let r = &res.renderer;
        let (painter, held) = res
            .views
            .entry(self.id)
            .or_insert_with(|| (Painter::new(device, r, v), None));
        if !painter.fits(v) {
            *painter = Painter::new(device, r, v);
            *held = None;
        }
        if self.key.is_none() || *held != self.key {
            painter.prepare(device, queue, encoder, r, v, self.viewport)?;
            *held = self.key;
        }
        Ok(())
    }
}

/// Physical pixel size of the viewport egui-wgpu sets for a callback covering `rect`.
pub fn viewport_px(rect: egui::Rect, pixels_per_point: f32) -> [u32; 2] {
    let px = |a: f32, b: f32| {
        ((b * pixels_per_point).round() - (a * pixels_per_point).round()).max(1.0) as u32
    };
    [px(rect.min.x, rect.max.x), px(rect.min.y, rect.max.y)]
}

/// Adds the callback that draws `content` into `rect`, unless the rect is empty; `key`, where
/// given, must change whenever the content or the rect's size does.
pub fn paint(ui: &egui::Ui, id: egui::Id, rect: egui::Rect, content: Content, key: Option<u64>) {
    if rect.width() < 1.0 || rect.height() < 1.0 {
        return;
    }
    let viewport = viewport_px(rect, ui.ctx().pixels_per_point());
    ui.painter().add(egui_wgpu::Callback::new_paint_callback(
        rect,
        ViewCallback {
            id,
            content,
            key,
            viewport,
            health: GpuHealth::of(ui.ctx()),
        },
    ));
}
