//! The explorer rendered offscreen: the same `Explorer::ui`, egui-wgpu and our pipelines, into a
//! texture instead of a window. Used by `render`, the PNG export, the frame benchmark and tests;
//! its [`OffscreenEgui`] also draws the labels of the command line's pictures.

use std::path::Path;

use super::design::Design;
use super::state::AppState;
use super::{Explorer, gpu};
use crate::model::grid::Curve;
use crate::render::{Gpu, RgbaImage, read_texture, target_texture, write_png_atomic};

const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// What an image shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Picture {
    /// The whole explorer, as the window shows it.
    Explorer,
    /// The resonance plot alone, with its axes, labels and legend.
    Plot,
    /// One pane of the Engine view alone (a run-up is run first where the scene has none).
    Engine(super::engine_view::Pane),
}

/// Renders `picture` on `state` at `width`×`height` pixels and writes a PNG atomically.
pub fn render_png(
    state: &AppState,
    width: u32,
    height: u32,
    picture: Picture,
    out: &Path,
) -> Result<(), String> {
    render_png_with(state, Scene::default(), width, height, picture, out)
}

/// What a picture shows beyond the state: the pinned curves, and the Design view as the window
/// has it (its tab included).
#[derive(Default)]
pub struct Scene {
    pub pinned: Vec<Curve>,
    /// A run-up drawn over the curves, as the window has it.
    pub runup: Option<super::runup::RunUpShown>,
    /// The engine-orders overlay, as the window has it.
    pub orders: Option<super::orders::OrdersShown>,
    pub design: Option<Design>,
    /// Told (points done, points in all) as the state's curves are solved.
    pub progress: Option<std::sync::Arc<dyn Fn(usize, usize) + Send + Sync>>,
}

/// As [`render_png`], with the window's `scene`.
pub fn render_png_with(
    state: &AppState,
    scene: Scene,
    width: u32,
    height: u32,
    picture: Picture,
    out: &Path,
) -> Result<(), String> {
    let gpu = Gpu::new().map_err(|e| e.to_string())?;
    let img = render_with(&gpu, state, scene, width, height, picture)?;
    write_png_atomic(out, &img).map_err(|e| e.to_string())
}

/// `picture` on `state` as an image (animation frozen at its start).
pub fn render(
    gpu: &Gpu,
    state: &AppState,
    width: u32,
    height: u32,
    picture: Picture,
) -> Result<RgbaImage, String> {
    render_with(gpu, state, Scene::default(), width, height, picture)
}

/// As [`render`], with the window's `scene`.
pub fn render_with(
    gpu: &Gpu,
    state: &AppState,
    scene: Scene,
    width: u32,
    height: u32,
    picture: Picture,
) -> Result<RgbaImage, String> {
    let still = AppState {
        animate: false,
        ..state.clone()
    };
    let progress = scene
        .progress
        .unwrap_or_else(|| std::sync::Arc::new(|_, _| {}));
    let mut w = Window::reporting(
        gpu,
        still,
        width,
        height,
        Rendering::Predictable,
        progress.as_ref(),
    )?;
    w.explorer.plot_only = picture == Picture::Plot;
    w.explorer.pins.set(scene.pinned);
    w.explorer.runup.show(scene.runup);
    w.explorer.orders.adopt(scene.orders);
    if let Some(d) = scene.design {
        w.explorer.design = d;
    }
    if let Picture::Engine(pane) = picture {
        w.explorer.design.tab = super::design::CentralTab::Engine;
        w.explorer.engine.only = Some(pane);
        if pane == super::engine_view::Pane::RunUp && w.explorer.runup_shown().is_none() {
            let key = w.explorer.runup_key().map_err(|e| format!("run-up: {e}"))?;
            let shown = super::runup::solve(key, &crate::numerics::control::Control::default())?;
            w.explorer.runup.show(Some(shown));
        }
    }
    // the first passes settle the layout (panel sizes, fonts); the last one is read back
    w.frame(gpu)?;
    w.frame(gpu)?;
    w.frame(gpu)?;
    w.image(gpu)
}

/// How egui's own pipeline samples its textures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rendering {
    /// egui-wgpu filters by hand and does not dither: the same pixels on every GPU (images,
    /// tests). Our mesh pipeline (`mesh`) filters in hardware; glyphs sit on whole texels, so
    /// only scaled pre-drawn discs (small circles) may differ between GPUs.
    Predictable,
    /// What the window uses (hardware filtering): for frame timings.
    AsWindow,
}

/// egui drawn offscreen: its context and egui-wgpu's renderer, for the explorer without a
/// window and for the labels over the command line's pictures.
pub struct OffscreenEgui {
    pub ctx: egui::Context,
    pub renderer: egui_wgpu::Renderer,
}

impl OffscreenEgui {
    /// For targets of `format`.
    pub fn new(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        options: egui_wgpu::RendererOptions,
    ) -> OffscreenEgui {
        OffscreenEgui {
            ctx: egui::Context::default(),
            renderer: egui_wgpu::Renderer::new(device, format, options),
        }
    }

    /// Uploads the textures a pass of egui set (the fonts, on its first).
    pub fn upload(&mut self, gpu: &Gpu, delta: &egui::TexturesDelta) {
        for (id, deltas) in &delta.set {
            for delta in deltas {
                self.renderer
                    .update_texture(&gpu.device, &gpu.queue, *id, delta);
            }
        }
    }

    /// Records `output` drawn over the `[w, h]` pixels of `target` (cleared to `clear` where
    /// given) in a pass named `label`, its textures and buffers uploaded first and the textures
    /// it let go freed; returns the uploads' command buffers, to submit before `encoder`'s.
    pub fn encode(
        &mut self,
        gpu: &Gpu,
        encoder: &mut wgpu::CommandEncoder,
        target: (&wgpu::TextureView, [u32; 2]),
        clear: Option<wgpu::Color>,
        label: &str,
        output: egui::FullOutput,
    ) -> Vec<wgpu::CommandBuffer> {
        let prims = self.ctx.tessellate(output.shapes, output.pixels_per_point);
        self.upload(gpu, &output.textures_delta);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: target.1,
            pixels_per_point: output.pixels_per_point,
        };
        let buffers =
            self.renderer
                .update_buffers(&gpu.device, &gpu.queue, encoder, &prims, &screen);
        {
            let mut pass =
                crate::render::target_pass(encoder, label, target.0, clear).forget_lifetime();
            self.renderer.render(&mut pass, &prims, &screen);
        }
        for id in &output.textures_delta.free {
            self.renderer.free_texture(id);
        }
        buffers
    }
}

/// A window without a window: the explorer, egui and a target texture.
pub struct Window {
    pub explorer: Explorer,
    egui: OffscreenEgui,
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    size: [u32; 2],
    pixels_per_point: f32,
    /// Largest texture side, told to egui as the window does (it sets the font atlas's width).
    max_texture_side: usize,
}

impl Window {
    pub fn new(
        gpu: &Gpu,
        state: AppState,
        width: u32,
        height: u32,
        rendering: Rendering,
    ) -> Result<Window, String> {
        Window::reporting(gpu, state, width, height, rendering, &|_, _| {})
    }

    /// As [`Window::new`], the state's solve telling `progress` (points done, points in all).
    pub fn reporting(
        gpu: &Gpu,
        state: AppState,
        width: u32,
        height: u32,
        rendering: Rendering,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<Window, String> {
        let max = gpu.device.limits().max_texture_dimension_2d;
        if width == 0 || height == 0 || width > max || height > max {
            return Err(format!(
                "an image of {width}×{height} pixels cannot be rendered (1 to {max} each way)"
            ));
        }
        let options = match rendering {
            Rendering::Predictable => egui_wgpu::RendererOptions::PREDICTABLE,
            Rendering::AsWindow => egui_wgpu::RendererOptions::default(),
        };
        let mut egui = OffscreenEgui::new(&gpu.device, FORMAT, options);
        gpu::install(&gpu.device, FORMAT, &mut egui.renderer)?;
        let texture = target_texture(&gpu.device, "explorer offscreen", width, height, FORMAT);
        let view = texture.create_view(&Default::default());
        let mut explorer = Explorer::offscreen_reporting(state, progress);
        explorer.own_ui_meshes();
        Ok(Window {
            explorer,
            egui,
            texture,
            view,
            size: [width, height],
            pixels_per_point: 1.0,
            // eframe opens its device with egui-wgpu's 8192 limit, whatever the adapter offers
            max_texture_side: max.min(8192) as usize,
        })
    }

    /// The window's egui context (for what the explorer needs one for: presentation mode).
    pub fn context(&self) -> &egui::Context {
        &self.egui.ctx
    }

    /// Physical pixels per egui point (a HiDPI display's scale); 1 unless set.
    pub fn set_pixels_per_point(&mut self, ppp: f32) {
        self.pixels_per_point = ppp;
    }

    /// The last frame, read back.
    pub fn image(&self, gpu: &Gpu) -> Result<RgbaImage, String> {
        read_texture(gpu, &self.texture).map_err(|e| e.to_string())
    }

    /// One whole frame: UI pass (solving if the inputs changed), tessellation, upload, our
    /// callbacks' prepare, the render pass; waits for the GPU.
    pub fn frame(&mut self, gpu: &Gpu) -> Result<(), String> {
        let [width, height] = self.size;
        let ppp = self.pixels_per_point;
        // as a window integration does: the zoom (presentation mode) scales points to pixels
        let points_per_px = 1.0 / (ppp * self.egui.ctx.zoom_factor());
        let mut input = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(width as f32, height as f32) * points_per_px,
            )),
            max_texture_side: Some(self.max_texture_side),
            ..Default::default()
        };
        input
            .viewports
            .entry(egui::ViewportId::ROOT)
            .or_default()
            .native_pixels_per_point = Some(ppp);
        let explorer = &mut self.explorer;
        let output = self.egui.ctx.run_ui(input, |ui| explorer.ui(ui));
        let bg = self.egui.ctx.global_style().visuals.panel_fill;
        let bg = bg.to_normalized_gamma_f32();
        let clear = wgpu::Color {
            r: f64::from(bg[0]),
            g: f64::from(bg[1]),
            b: f64::from(bg[2]),
            a: 1.0,
        };
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        let mut buffers = self.egui.encode(
            gpu,
            &mut encoder,
            (&self.view, [width, height]),
            Some(clear),
            "explorer",
            output,
        );
        buffers.push(encoder.finish());
        let index = gpu.queue.submit(buffers);
        gpu.device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(index),
                timeout: None,
            })
            .map_err(|e| e.to_string())?;
        Ok(())
    }
}
