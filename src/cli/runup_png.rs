//! A run-up's order map drawn to a PNG: engine speed across, the tracked orders down, colour
//! the amplitude of each order's twist φ1 (a1 = A1/φst, over the order-tracking window), by
//! our map pipeline offscreen, the labels by egui on top.

use std::path::Path;

use super::CliError;
use super::map_png::{colour, write_picture};
use crate::app::engine_view::{order_band_middle, order_map_plot};
use crate::render::{Frame, Gpu, PixelRect, PlotArea, View, ViewContent, inks};

/// Margins, in pixels: the title above, tick labels below, the orders' names left, the colour
/// bar and its label right.
const LEFT: f64 = 80.0;
const RIGHT: f64 = 120.0;
const TOP: f64 = 52.0;
const BOTTOM: f64 = 56.0;
const BAR_WIDTH: f64 = 18.0;

/// What the picture shows: the tracked rows' speeds and each order's a1, the orders.
pub struct OrderMap<'a> {
    pub rows: &'a [(f64, Vec<f64>)],
    pub orders: &'a [f64],
    pub title: String,
}

/// Draws the order map and writes the PNG atomically.
pub fn write(
    gpu: &Gpu,
    m: &OrderMap<'_>,
    (w, h): (u32, u32),
    dark: bool,
    path: &Path,
) -> Result<(), CliError> {
    let (wf, hf) = (f64::from(w), f64::from(h));
    let area = PlotArea::new(LEFT, TOP, wf - LEFT - RIGHT, hf - TOP - BOTTOM);
    let Some(mut plot) = order_map_plot(m.rows, m.orders.len(), area) else {
        return Err(CliError::Run(
            "the run's rows span no speed: nothing to draw".into(),
        ));
    };
    plot.colorbar = Some(PlotArea::new(
        area.right() + 16.0,
        area.top,
        BAR_WIDTH,
        area.height,
    ));
    let (ink, paper) = inks(dark);
    // the frame with ticks across only (the orders are named, not ticked), drawn below
    plot.frame = None;
    let frame = Frame {
        background: paper,
        views: vec![View {
            rect: PixelRect::new(0, 0, w, h),
            content: ViewContent::Map(plot.clone()),
        }],
    };
    let ink = colour(ink);
    let paint = |painter: &egui::Painter| {
        use egui::{Align2, FontId, pos2};
        let small = FontId::proportional(12.0);
        let normal = FontId::proportional(14.0);
        let p = |x: f64, y: f64| pos2(x as f32, y as f32);
        let edge = egui::Rect::from_min_size(
            p(area.left, area.top),
            egui::vec2(area.width as f32, area.height as f32),
        );
        let stroke = egui::Stroke::new(1.0, ink);
        painter.rect_stroke(edge, 0.0, stroke, egui::StrokeKind::Outside);
        for (t, x) in plot.x_ticks() {
            painter.line_segment([p(x, area.bottom()), p(x, area.bottom() + 5.0)], stroke);
            if t.major && !t.label.is_empty() {
                painter.text(
                    p(x, area.bottom() + 8.0),
                    Align2::CENTER_TOP,
                    &t.label,
                    small.clone(),
                    ink,
                );
            }
        }
        for (j, order) in m.orders.iter().enumerate() {
            if let Some(y) = plot.transform.y_to_pixel(order_band_middle(j)) {
                let name = format!("order {}", crate::format::short(*order));
                painter.text(
                    p(area.left - 8.0, y),
                    Align2::RIGHT_CENTER,
                    name,
                    normal.clone(),
                    ink,
                );
            }
        }
        if let Some(bar) = plot.colorbar {
            for (t, y) in plot.bar_ticks() {
                if t.major && !t.label.is_empty() {
                    painter.text(
                        p(bar.right() + 8.0, y),
                        Align2::LEFT_CENTER,
                        &t.label,
                        small.clone(),
                        ink,
                    );
                }
            }
        }
        let x_label = "engine speed [rpm]; colour: each order's a1 = A1/φst over its window";
        painter.text(
            p(area.left + 0.5 * area.width, area.bottom() + 30.0),
            Align2::CENTER_TOP,
            x_label,
            normal.clone(),
            ink,
        );
        painter.text(p(area.left, 10.0), Align2::LEFT_TOP, &m.title, normal, ink);
    };
    write_picture(gpu, &frame, (w, h), &paint, path, "the order map")
}
