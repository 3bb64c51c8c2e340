//! The map inside egui: a paint callback whose `prepare` draws the map (only when its key
//! changed) into a cached picture with the pipelines `gpu::install` built, and whose `paint`
//! copies that picture: on a software rasteriser the map's own shader is too dear to run in
//! every frame (see `render::blit`). Its uploads run inside `gpu::scoped`, like every view's: a
//! failed one drops the view (drawn again on the next frame) and is said in the status line.

use std::collections::HashMap;
use std::sync::Arc;

use super::gpu::{Fault, GpuHealth, GpuResources, inject_fault, scoped, viewport_px};
use crate::render::{BlitPipeline, MapPlot, MapView, Picture, Renderer};

/// One map view's GPU buffers, its cached picture and the key of what they hold.
struct Cached {
    view: MapView,
    picture: Picture,
    key: Option<u64>,
}

/// Every map view, and the copy's pipeline (built on first use; `None` inside where it could
/// not be: the map is then drawn directly in every frame).
#[derive(Default)]
pub struct MapViews {
    views: HashMap<egui::Id, Cached>,
    blit: Option<Option<BlitPipeline>>,
}

fn blit_pipeline(device: &wgpu::Device, format: wgpu::TextureFormat) -> Option<BlitPipeline> {
    let (pipeline, err) = scoped(device, || BlitPipeline::new(device, format));
    err.is_none().then_some(pipeline)
}

pub struct MapCallback {
    id: egui::Id,
    plot: Arc<MapPlot>,
    key: u64,
    viewport: [u32; 2],
    health: Arc<GpuHealth>,
}

impl egui_wgpu::CallbackTrait for MapCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen: &egui_wgpu::ScreenDescriptor,
        _encoder: &mut wgpu::CommandEncoder,
        resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        // out of the resources while it is worked on: the pipelines are borrowed from beside it
        let mut maps = resources.remove::<MapViews>().unwrap_or_default();
        let mut out = Vec::new();
        if let Some(res) = resources.get::<GpuResources>() {
            let (commands, err) = scoped(device, || {
                self.upload(device, queue, &res.renderer, &mut maps)
            });
            match err {
                None => out.extend(commands),
                Some(err) => {
                    maps.views.remove(&self.id);
                    self.health.view_failed(err);
                }
            }
        }
        resources.insert(maps);
        out
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        let (Some(maps), Some(res)) =
            (resources.get::<MapViews>(), resources.get::<GpuResources>())
        else {
            return;
        };
        let Some(c) = maps.views.get(&self.id).filter(|c| c.key.is_some()) else {
            return;
        };
        match maps.blit.as_ref().and_then(Option::as_ref) {
            Some(blit) => c.picture.paint(blit, pass),
            None => c
                .view
                .paint((&res.renderer.map, &res.renderer.curves), pass),
        }
    }
}

impl MapCallback {
    /// Uploads the map and redraws its picture where its key changed; the picture's commands.
    fn upload(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        r: &Renderer,
        maps: &mut MapViews,
    ) -> Option<wgpu::CommandBuffer> {
        inject_fault(device, Fault::View);
        let blit = maps
            .blit
            .get_or_insert_with(|| blit_pipeline(device, r.format()))
            .as_ref();
        let c = maps.views.entry(self.id).or_insert_with(|| Cached {
            view: MapView::new(device, &r.curves),
            picture: Picture::default(),
            key: None,
        });
        if c.key == Some(self.key) {
            return None;
        }
        // a map the view refuses (a grid under 2 × 2) is simply not drawn
        let ok = c
            .view
            .prepare(
                device,
                queue,
                (&r.map, &r.curves),
                &self.plot,
                self.viewport,
            )
            .is_ok();
        c.key = ok.then_some(self.key);
        let (true, Some(blit)) = (ok, blit) else {
            return None;
        };
        let view = &c.view;
        Some(c.picture.record(device, blit, self.viewport, |pass| {
            view.paint((&r.map, &r.curves), pass)
        }))
    }
}

/// Adds the callback that draws `plot` into `rect`; `key` must change whenever the plot or the
/// rect's size does.
pub fn paint_map(ui: &egui::Ui, id: egui::Id, rect: egui::Rect, plot: Arc<MapPlot>, key: u64) {
    if rect.width() < 1.0 || rect.height() < 1.0 {
        return;
    }
    let viewport = viewport_px(rect, ui.ctx().pixels_per_point());
    ui.painter().add(egui_wgpu::Callback::new_paint_callback(
        rect,
        MapCallback {
            id,
            plot,
            key,
            viewport,
            health: GpuHealth::of(ui.ctx()),
        },
    ));
}
