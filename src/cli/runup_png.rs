//! A run-up's order map drawn to a PNG: engine speed across, the tracked orders down, colour
//! the amplitude of each order's twist φ1 (a1 = A1/φst, over the order-tracking window), by
//! our map pipeline offscreen, the labels by egui on top.

use std::path::Path;

use super::CliError;
use super::map_png::{colour, inks, write_picture};
use crate::render::{
    Axis, Frame, Gpu, MapField, MapPlot, PixelRect, PlotArea, PlotTransform, View, ViewContent,
};

/// Margins, in pixels: the title above, tick labels below, the orders' names left, the colour
/// bar and its label right.
const LEFT: f64 = 80.0;
const RIGHT: f64 = 120.0;
const TOP: f64 = 52.0;
const BOTTOM: f64 = 56.0;
const BAR_WIDTH: f64 = 18.0;

/// Columns the rows are resampled to, across the speed range.
const COLUMNS: usize = 480;
/// Rows of the field an order's band holds: the map pipeline blends between neighbouring rows,
/// so an order is drawn as a band of equal rows and only its edges blend.
const BAND_ROWS: usize = 16;

/// What the picture shows: the tracked rows' speeds and each order's a1, the orders.
pub struct OrderMap<'a> {
    pub rows: &'a [(f64, Vec<f64>)],
    pub orders: &'a [f64],
    pub title: String,
}

/// The value of each order at `COLUMNS` speeds evenly across the rows' range, by linear
/// interpolation between the rows (in the order of speed), order by order.
fn resample(rows: &[(f64, Vec<f64>)], orders: usize) -> (f64, f64, Vec<f64>) {
    let mut sorted: Vec<&(f64, Vec<f64>)> = rows.iter().collect();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (lo, hi) = (sorted[0].0, sorted[sorted.len() - 1].0);
    let mut values = vec![f64::NAN; COLUMNS * orders * BAND_ROWS];
    let mut k = 0;
    for i in 0..COLUMNS {
        let n = lo + (hi - lo) * i as f64 / (COLUMNS - 1) as f64;
        while k + 2 < sorted.len() && sorted[k + 1].0 < n {
            k += 1;
        }
        let (a, b) = (sorted[k], sorted[(k + 1).min(sorted.len() - 1)]);
        let t = if b.0 > a.0 {
            ((n - a.0) / (b.0 - a.0)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        for j in 0..orders {
            let v = a.1[j] + t * (b.1[j] - a.1[j]);
            for r in j * BAND_ROWS..(j + 1) * BAND_ROWS {
                values[r * COLUMNS + i] = v;
            }
        }
    }
    (lo, hi, values)
}

/// Draws the order map and writes the PNG atomically.
pub fn write(
    gpu: &Gpu,
    m: &OrderMap<'_>,
    (w, h): (u32, u32),
    dark: bool,
    path: &Path,
) -> Result<(), CliError> {
    let (lo, hi, values) = resample(m.rows, m.orders.len());
    let ny = m.orders.len() * BAND_ROWS;
    if hi <= lo || !(hi - lo).is_finite() {
        return Err(CliError::Run(
            "the run's rows span no speed: nothing to draw".into(),
        ));
    }
    let (wf, hf) = (f64::from(w), f64::from(h));
    let area = PlotArea::new(LEFT, TOP, wf - LEFT - RIGHT, hf - TOP - BOTTOM);
    // the field's rows at y = 0, 1, …: the cells' centres on the axis' ends
    let transform = PlotTransform::new(
        Axis::linear(lo, hi),
        Axis::linear(0.0, (ny - 1) as f64),
        area,
    );
    let field = MapField {
        nx: COLUMNS,
        ny,
        values,
        marked: Vec::new(),
        shaded: Vec::new(),
    };
    let mut plot = MapPlot::new(transform, field);
    let (vlo, vhi) = (plot.scale.min, plot.scale.max);
    if vlo > 0.0 && vhi / vlo > 20.0 {
        // the orders' amplitudes span decades: read in decades
        plot.scale = Axis::log10(vlo, vhi);
    }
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
            let middle = (j * BAND_ROWS) as f64 + 0.5 * (BAND_ROWS - 1) as f64;
            if let Some(y) = plot.transform.y_to_pixel(middle) {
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
