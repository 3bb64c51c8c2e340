//! The Campbell diagram drawn to a PNG: engine speed against frequency, each order's line
//! f = N n / 60, the damper's resonance as the band of frequencies its a1 peak takes at the
//! orders' torques (it moves with amplitude), each crossing marked where the order meets it,
//! and the running range shaded; by our pipelines offscreen, the labels by egui on top.

use std::path::Path;

use super::CliError;
use super::map_png::{colour, inks, inset, paint_axes, plot_frame, write_picture};
use crate::format::short;
use crate::model::campbell::Crossing;
use crate::render::{Area, Axis, Band, Gpu, Plot, PlotArea, PlotTransform, Rgba, Series};

/// Margins, in pixels: the title and the crossings above, tick labels left and below, the
/// orders' names right.
const LEFT: u32 = 70;
const RIGHT: u32 = 80;
const TOP: u32 = 64;
const BOTTOM: u32 = 52;

/// The marks' colours: the resonance band, the running range, the crossings.
const RESONANCE: Rgba = Rgba::new(0.93, 0.55, 0.1, 0.35);
const RUNNING: Rgba = Rgba::new(0.5, 0.5, 0.5, 0.18);
const CROSSING: Rgba = Rgba::new(0.85, 0.1, 0.1, 1.0);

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
    let crossings: Vec<&Crossing> = d
        .orders
        .iter()
        .filter_map(|(_, c)| c.as_ref().ok())
        .collect();
    let hz: Vec<f64> = crossings.iter().map(|c| c.hz).collect();
    let (lo_hz, hi_hz) = hz
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let (n0, n1) = d.speed;
    // room above the highest resonance for the orders to rise through it
    let top = if hi_hz.is_finite() {
        1.6 * hi_hz
    } else {
        d.orders
            .iter()
            .map(|(n, _)| n * n1 / 60.0)
            .fold(1.0, f64::max)
    };
    let area = PlotArea::new(0.0, 0.0, f64::from(rect.width), f64::from(rect.height));
    let mut plot = Plot::new(PlotTransform::new(
        Axis::linear(n0, n1),
        Axis::linear(0.0, top),
        area,
    ));
    if let Some((a, b)) = d.running {
        plot.bands.push(Band {
            x0: a,
            x1: b,
            color: RUNNING,
        });
    }
    if hi_hz.is_finite() {
        // at least a line's width where every order meets the resonance at one frequency
        let pad = (0.004 * top).max(0.5 * (hi_hz - lo_hz)) - 0.5 * (hi_hz - lo_hz);
        plot.areas.push(Area {
            points: vec![
                [n0, lo_hz - pad, hi_hz + pad],
                [n1, lo_hz - pad, hi_hz + pad],
            ],
            color: RESONANCE,
        });
    }
    let mut ends = Vec::new();
    for (i, &(order, _)) in d.orders.iter().enumerate() {
        // the line up to the plot's edge, right or top
        let f_end = (order * n1 / 60.0).min(top);
        let n_end = 60.0 * f_end / order;
        let (_, c) = crate::app::resonance::curve_colors(i, false);
        let from = [n0, order * n0 / 60.0];
        plot.series
            .push(Series::line(vec![from, [n_end, f_end]], c, 1.6));
        ends.push((order, n_end, f_end, c));
    }
    let marks: Vec<[f64; 2]> = crossings.iter().map(|c| [c.rpm, c.hz]).collect();
    plot.series.push(Series::markers(marks, CROSSING, 5.0));
    let frame = plot_frame(paper, rect, &plot);
    let ink = colour(ink);
    let title = format!(
        "Campbell diagram: {} (resonance: the a1 peak by {})",
        d.label, d.solver
    );
    let lines: Vec<String> = d
        .orders
        .iter()
        .map(|(order, c)| match c {
            Ok(c) => format!(
                "order {}: {:.0} rpm, {:.1} Hz{}",
                short(*order),
                c.rpm,
                c.hz,
                match d.running {
                    Some((a, b)) if (a..=b).contains(&c.rpm) => " (running)",
                    Some(_) => " (outside the running range)",
                    None => "",
                }
            ),
            Err(why) => format!("order {}: no crossing ({why})", short(*order)),
        })
        .collect();
    let paint = |painter: &egui::Painter| {
        use egui::{Align2, FontId, pos2};
        let small = FontId::proportional(12.0);
        let normal = FontId::proportional(14.0);
        let (x0, y0) = (rect.x as f32, rect.y as f32);
        let (pw, ph) = (rect.width as f32, rect.height as f32);
        let t = &plot.transform;
        paint_axes(painter, rect, t, ink, Some(6));
        for &(order, n, f, c) in &ends {
            let Some([x, y]) = t.to_pixel([n, f]) else {
                continue;
            };
            let name = format!("{}×", short(order));
            let at = pos2(x0 + x as f32 + 4.0, y0 + y as f32 + 2.0);
            let align = if f >= top {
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
