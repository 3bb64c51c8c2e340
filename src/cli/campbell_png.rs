//! The Campbell diagram drawn to a PNG: engine speed against frequency, each order's line
//! f = N n / 60, the damper's resonance as the band of frequencies its a1 peak takes at the
//! orders' torques (it moves with amplitude), each crossing marked where the order meets it,
//! and the running range shaded; by our pipelines offscreen, the labels by egui on top.

use std::path::Path;

use super::CliError;
use super::map_png::{colour, inset, paint_axes, plot_frame, write_picture};
use crate::app::engine_view::{CampbellPlot, campbell_plot, crossing_lines};
use crate::format::short;
use crate::render::{Gpu, PlotArea, inks};
use crate::study::campbell::Crossing;

/// Margins, in pixels: the title and the crossings above, tick labels left and below, the
/// orders' names right.
const LEFT: u32 = 70;
const RIGHT: u32 = 80;
const TOP: u32 = 64;
const BOTTOM: u32 = 52;

/// What the picture shows.
pub struct Diagram<'a> {
    /// Each order and its crossing, or why it has none.
    pub orders: &'a [(f64, Result<Crossing, String>)],
    /// The engine speeds drawn [rpm].
    pub speed: (f64, f64),
    pub running: Option<(f64, f64)>,
    pub label: &'a str,
    /// The solver the resonance is found by.
    pub solver: &'a str,
}

/// The speeds drawn where none are asked for: from 0 to a quarter past the last crossing or
/// the running range's end, whichever is higher.
pub fn default_speed(
    orders: &[(f64, Result<Crossing, String>)],
    running: Option<(f64, f64)>,
) -> (f64, f64) {
    let last = orders
        .iter()
        .filter_map(|(_, c)| c.as_ref().ok().map(|c| c.rpm))
        .chain(running.map(|r| r.1))
        .fold(0.0, f64::max);
    (0.0, if last > 0.0 { 1.25 * last } else { 6000.0 })
}

/// Draws the diagram and writes the PNG atomically.
pub fn write(
    gpu: &Gpu,
    d: &Diagram<'_>,
    (w, h): (u32, u32),
    dark: bool,
    path: &Path,
) -> Result<(), CliError> {
    let (ink, paper) = inks(dark);
    let rect = inset((w, h), (LEFT, RIGHT, TOP, BOTTOM));
    let area = PlotArea::new(0.0, 0.0, f64::from(rect.width), f64::from(rect.height));
    let CampbellPlot { plot, ends } = campbell_plot(d.orders, d.speed, d.running, area);
    let frame = plot_frame(paper, rect, &plot);
    let ink = colour(ink);
    let title = format!(
        "Campbell diagram: {} (resonance: the a1 peak by {})",
        d.label, d.solver
    );
    let lines = crossing_lines(d.orders, d.running);
    let paint = |painter: &egui::Painter| {
        use egui::{Align2, FontId, pos2};
        let small = FontId::proportional(12.0);
        let normal = FontId::proportional(14.0);
        let (x0, y0) = (rect.x as f32, rect.y as f32);
        let (pw, ph) = (rect.width as f32, rect.height as f32);
        let t = &plot.transform;
        paint_axes(painter, rect, t, ink, Some(6));
        for &(order, n, f, c, at_top) in &ends {
            let Some([x, y]) = t.to_pixel([n, f]) else {
                continue;
            };
            let name = format!("{}×", short(order));
            let at = pos2(x0 + x as f32 + 4.0, y0 + y as f32 + 2.0);
            let align = if at_top {
                Align2::LEFT_TOP
            } else {
                Align2::LEFT_CENTER
            };
            painter.text(at, align, name, normal.clone(), colour(c));
        }
        painter.text(pos2(x0, 8.0), Align2::LEFT_TOP, &title, normal.clone(), ink);
        painter.text(
            pos2(x0, 28.0),
            Align2::LEFT_TOP,
            lines.join(" · "),
            small.clone(),
            ink,
        );
        let x_label = "engine speed [rpm]; shaded: the running range (grey), the resonance as \
                       it moves with the orders' torques (amber)";
        let at = pos2(x0 + 0.5 * pw, y0 + ph + 24.0);
        painter.text(at, Align2::CENTER_TOP, x_label, normal.clone(), ink);
        let at = pos2(4.0, y0 + 0.5 * ph);
        painter.text(at, Align2::LEFT_CENTER, "f [Hz]", small, ink);
    };
    write_picture(gpu, &frame, (w, h), &paint, path, "the Campbell diagram")
}
