//! A map drawn to a PNG: the explorer's map view (`app::design_view::result_plot`: colour-mapped
//! field, contours, hatching over flagged cells, colour bar, frame and ticks, the best cells
//! marked) with its labels laid out and drawn by egui on top, offscreen.

use std::f32::consts::FRAC_PI_2;
use std::path::Path;

use super::CliError;
use crate::app::design_view::{MapLook, computed_field, result_plot};
use crate::app::headless::OffscreenEgui;
use crate::format::{short, sig};
use crate::render::{
    Frame, FrameRenderer, Gpu, MapPlot, PixelRect, PlotArea, PlotTransform, Rgba, View,
    ViewContent, inks, read_texture, target_texture, write_png_atomic,
};
use crate::study::map::{MapAxis, MapResult};
use crate::study::objective::{Band, Flags};
use clap::Args;

const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// How a map is drawn to a PNG.
#[derive(Args, Debug, Clone)]
pub struct PictureArgs {
    /// PNG width in pixels.
    #[arg(long, default_value_t = 1000, allow_negative_numbers = true,
          value_parser = clap::builder::RangedI64ValueParser::<u32>::new().range(1..=8192))]
    pub width: u32,
    /// PNG height in pixels.
    #[arg(long, default_value_t = 760, allow_negative_numbers = true,
          value_parser = clap::builder::RangedI64ValueParser::<u32>::new().range(1..=8192))]
    pub height: u32,
    /// Contour lines across the colour scale (0: none; at most 1000).
    #[arg(long, default_value_t = 10, allow_negative_numbers = true,
          value_parser = clap::builder::RangedI64ValueParser::<usize>::new().range(0..=1000))]
    pub contours: usize,
    /// Dark background instead of light.
    #[arg(long)]
    pub dark: bool,
}

/// Margins around the map, in pixels: room for the title, tick labels and the colour bar.
const LEFT: f64 = 88.0;
const TOP: f64 = 64.0;
const BOTTOM: f64 = 58.0;
const RIGHT: f64 = 132.0;
const BAR_WIDTH: f64 = 18.0;

/// The GPU and the pictures' settings, opened before any work so that a missing adapter stops
/// a long map before it starts.
pub struct Painter {
    gpu: Gpu,
    picture: PictureArgs,
}

pub(super) fn colour(c: Rgba) -> egui::Color32 {
    let [r, g, b, a] = c.0.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8);
    egui::Color32::from_rgba_unmultiplied(r, g, b, a)
}

fn title_of(a: &MapAxis) -> String {
    format!("{} [{}]", a.key.info().symbol, a.key.ui().unit)
}

impl Painter {
    pub fn new(picture: &PictureArgs) -> Result<Painter, CliError> {
        let (w, h) = (picture.width, picture.height);
        if !(320..=8192).contains(&w) || !(240..=8192).contains(&h) {
            return Err(CliError::Input(format!(
                "image size {w}×{h}: a map needs 320 to 8192 pixels across and 240 to 8192 down"
            )));
        }
        let gpu = Gpu::new().map_err(|e| CliError::Run(format!("cannot draw the map: {e}")))?;
        Ok(Painter {
            gpu,
            picture: picture.clone(),
        })
    }

    /// The map view of a result, laid out for the picture's size, as the explorer draws it.
    pub fn plot(&self, r: &MapResult) -> MapPlot {
        let (w, h) = (
            f64::from(self.picture.width),
            f64::from(self.picture.height),
        );
        let area = PlotArea::new(LEFT, TOP, w - LEFT - RIGHT, h - TOP - BOTTOM);
        let bar = PlotArea::new(area.right() + 16.0, area.top, BAR_WIDTH, area.height);
        let look = MapLook {
            ppp: 1.0,
            dark: self.picture.dark,
            contours: self.picture.contours,
        };
        result_plot(r, computed_field(r), area, bar, look)
    }

    /// Draws the map and its labels and writes the PNG atomically.
    pub fn write(&mut self, r: &MapResult, path: &Path) -> Result<(), CliError> {
        let (w, h) = (self.picture.width, self.picture.height);
        let plot = self.plot(r);
        let (ink, paper) = inks(self.picture.dark);
        let frame = Frame {
            background: paper,
            views: vec![View {
                rect: PixelRect::new(0, 0, w, h),
                content: ViewContent::Map(plot.clone()),
            }],
        };
        let labels = Labels {
            r,
            plot: &plot,
            ink: colour(ink),
        };
        write_picture(
            &self.gpu,
            &frame,
            (w, h),
            &|p| labels.paint(p),
            path,
            "the map",
        )
    }
}

/// Checks a picture's size (480 to 8192 pixels across, 320 to 8192 down) and finds a GPU
/// before any work; `kind` and `what` name the picture in the refusals.
pub(super) fn prepare_picture(
    (width, height): (u32, u32),
    kind: &str,
    what: &str,
) -> Result<Gpu, CliError> {
    if !(480..=8192).contains(&width) || !(320..=8192).contains(&height) {
        return Err(CliError::Input(format!(
            "image size {width}×{height}: {kind} needs 480 to 8192 pixels across and 320 to \
             8192 down"
        )));
    }
    Gpu::new().map_err(|e| CliError::Run(format!("cannot draw {what}: {e}")))
}

/// The plot's place in a `w` × `h` picture with margins (left, right, top, bottom).
pub(super) fn inset(
    (w, h): (u32, u32),
    (left, right, top, bottom): (u32, u32, u32, u32),
) -> PixelRect {
    PixelRect::new(
        left,
        top,
        w.saturating_sub(left + right).max(1),
        h.saturating_sub(top + bottom).max(1),
    )
}

/// A picture of one plot in `rect` on `paper`.
pub(super) fn plot_frame(paper: Rgba, rect: PixelRect, plot: &crate::render::Plot) -> Frame {
    Frame {
        background: paper,
        views: vec![View {
            rect,
            content: ViewContent::Plot(plot.clone()),
        }],
    }
}

/// A plot's frame in `rect` and its major ticks' labels below it and, with `y_ticks`, left of
/// it: what every picture's plot has around it.
pub(super) fn paint_axes(
    painter: &egui::Painter,
    rect: PixelRect,
    t: &PlotTransform,
    ink: egui::Color32,
    y_ticks: Option<usize>,
) {
    use egui::{Align2, FontId, Stroke, pos2};
    let small = FontId::proportional(12.0);
    let (x0, y0) = (rect.x as f32, rect.y as f32);
    let (w, h) = (rect.width as f32, rect.height as f32);
    let frame = egui::Rect::from_min_size(pos2(x0, y0), egui::vec2(w, h));
    painter.rect_stroke(frame, 0.0, Stroke::new(1.0, ink), egui::StrokeKind::Outside);
    for (tick, x) in t.x_ticks(6) {
        if tick.major && !tick.label.is_empty() {
            let at = pos2(x0 + x as f32, y0 + h + 4.0);
            painter.text(at, Align2::CENTER_TOP, &tick.label, small.clone(), ink);
        }
    }
    for (tick, y) in y_ticks.map_or_else(Vec::new, |n| t.y_ticks(n)) {
        if tick.major && !tick.label.is_empty() {
            let at = pos2(x0 - 6.0, y0 + y as f32);
            painter.text(at, Align2::RIGHT_CENTER, &tick.label, small.clone(), ink);
        }
    }
}

/// Draws `frame` with the labels `paint` lays out over it (egui, offscreen) and writes the
/// PNG atomically; `what` names the picture in messages.
pub fn write_picture(
    g: &Gpu,
    frame: &Frame,
    (w, h): (u32, u32),
    paint: &dyn Fn(&egui::Painter),
    path: &Path,
    what: &str,
) -> Result<(), CliError> {
    let run = |e: String| CliError::Run(format!("cannot draw {what}: {e}"));
    let texture = target_texture(&g.device, "picture", w, h, FORMAT);
    let view = texture.create_view(&Default::default());
    let mut frames = FrameRenderer::new(&g.device, FORMAT).map_err(|e| run(e.to_string()))?;
    let mut encoder = g.device.create_command_encoder(&Default::default());
    frames
        .encode(&g.device, &g.queue, &mut encoder, &view, (w, h), frame)
        .map_err(|e| run(e.to_string()))?;
    let mut all = draw_labels(g, &mut encoder, &view, (w, h), paint);
    all.push(encoder.finish());
    let index = g.queue.submit(all);
    g.device
        .poll(wgpu::PollType::Wait {
            submission_index: Some(index),
            timeout: None,
        })
        .map_err(|e| run(e.to_string()))?;
    let img = read_texture(g, &texture).map_err(|e| run(e.to_string()))?;
    write_png_atomic(path, &img)
        .map_err(|e| CliError::Run(format!("cannot write {}: {e}", path.display())))
}

/// What the labels say and where.
struct Labels<'a> {
    r: &'a MapResult,
    plot: &'a MapPlot,
    ink: egui::Color32,
}

impl Labels<'_> {
    fn paint(&self, painter: &egui::Painter) {
        use egui::{Align2, FontId, Pos2, pos2};
        let spec = &self.r.spec;
        let small = FontId::proportional(12.0);
        let normal = FontId::proportional(14.0);
        let a = self.plot.transform.area;
        let p = |x: f64, y: f64| pos2(x as f32, y as f32);
        let text = |pos: Pos2, anchor: Align2, s: &str, font: &FontId| {
            painter.text(pos, anchor, s, font.clone(), self.ink);
        };
        for (t, x) in self.plot.x_ticks() {
            if t.major && !t.label.is_empty() {
                text(p(x, a.bottom() + 8.0), Align2::CENTER_TOP, &t.label, &small);
            }
        }
        for (t, y) in self.plot.y_ticks() {
            if t.major && !t.label.is_empty() {
                text(p(a.left - 8.0, y), Align2::RIGHT_CENTER, &t.label, &small);
            }
        }
        if let Some(bar) = self.plot.colorbar {
            for (t, y) in self.plot.bar_ticks() {
                if t.major && !t.label.is_empty() {
                    text(
                        p(bar.right() + 8.0, y),
                        Align2::LEFT_CENTER,
                        &t.label,
                        &small,
                    );
                }
            }
        }
        text(
            p(a.left + 0.5 * a.width, a.bottom() + 30.0),
            Align2::CENTER_TOP,
            &title_of(&spec.x),
            &normal,
        );
        let rotated = |s: String, x: f64| {
            let galley = painter.layout_no_wrap(s, normal.clone(), self.ink);
            let width = galley.size().x;
            let pos = p(x, a.top + 0.5 * a.height + 0.5 * f64::from(width));
            painter.add(egui::epaint::TextShape::new(pos, galley, self.ink).with_angle(-FRAC_PI_2));
        };
        rotated(title_of(&spec.y), 16.0);
        let o = spec.study.objective.info();
        if let Some(bar) = self.plot.colorbar {
            rotated(format!("{} [{}]", o.name, o.unit), bar.right() + 96.0);
        }
        let band = match spec.study.band {
            Band::Range { min, max } => format!("over γ from {} to {}", short(min), short(max)),
            Band::At(g) => format!("at γ = {}", short(g)),
        };
        let solver = spec.study.solver.resolve(&spec.base).name();
        text(
            p(a.left, 10.0),
            Align2::LEFT_TOP,
            &format!(
                "{} ({}, {}) {band}, solver {solver}",
                o.name,
                o.unit,
                o.direction.name()
            ),
            &normal,
        );
        let mut notes = Vec::new();
        let mut seen = Flags::default();
        for c in self.r.cells.iter().flatten() {
            seen.insert(c.flags);
        }
        if seen.contains(Flags::INFEASIBLE) {
            notes.push(format!(
                "dimmed: outside {}",
                spec.study.limits.texts().join(", ")
            ));
        }
        // simulated cells are not doubtful: said, not hatched
        if seen.doubtful() {
            notes.push(format!("hatched: {}", seen.doubts().names().join(", ")));
        }
        if seen.contains(Flags::SIMULATED) {
            notes.push("some cells by the simulation (flag simulated)".into());
        }
        let at = |k: usize| {
            let (i, j) = spec.position(k);
            format!(
                "{} = {}, {} = {}",
                spec.x.key.info().symbol,
                spec.x.key.ui().show(spec.x.value(i)),
                spec.y.key.info().symbol,
                spec.y.key.ui().show(spec.y.value(j))
            )
        };
        let value = |c: &crate::study::map::Cell| c.value.map_or("–".into(), |v| sig(v, 4));
        let clean = self.r.best(true);
        match self.r.best(false) {
            Some((k, c)) if clean.is_some_and(|(b, _)| b == k) => {
                notes.push(format!("best (blue dot): {}: {}", at(k), value(&c)));
            }
            Some((k, c)) => {
                notes.push(format!("best (ink dot, flagged): {}: {}", at(k), value(&c)));
                if let Some((k, c)) = clean {
                    notes.push(format!(
                        "best unflagged (blue dot): {}: {}",
                        at(k),
                        value(&c)
                    ));
                }
            }
            None => {}
        }
        text(
            p(a.left, 32.0),
            Align2::LEFT_TOP,
            &notes.join("   "),
            &small,
        );
    }
}

/// Lays the labels out with egui and records their drawing on top of `view`; returns egui's
/// upload command buffers (submitted before the encoder).
fn draw_labels(
    g: &Gpu,
    encoder: &mut wgpu::CommandEncoder,
    view: &wgpu::TextureView,
    (w, h): (u32, u32),
    paint: &dyn Fn(&egui::Painter),
) -> Vec<wgpu::CommandBuffer> {
    let options = egui_wgpu::RendererOptions::PREDICTABLE;
    let mut egui = OffscreenEgui::new(&g.device, FORMAT, options);
    let input = || egui::RawInput {
        screen_rect: Some(egui::Rect::from_min_size(
            egui::Pos2::ZERO,
            egui::vec2(w as f32, h as f32),
        )),
        max_texture_side: Some(g.device.limits().max_texture_dimension_2d.min(8192) as usize),
        ..Default::default()
    };
    // the first pass loads the fonts; both passes' textures are uploaded, the last is drawn
    let first = egui.ctx.run_ui(input(), |ui| paint(ui.painter()));
    egui.upload(g, &first.textures_delta);
    let output = egui.ctx.run_ui(input(), |ui| paint(ui.painter()));
    egui.encode(g, encoder, (view, [w, h]), None, "map labels", output)
}
