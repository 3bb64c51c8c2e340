//! An engine sweep drawn to a PNG: each order's amplitude against engine speed with the orders
//! together (solid) and the linear estimate (dashed: every order alone, added), and the total
//! twist the same way; by our pipelines offscreen, the labels by egui on top.

use std::path::Path;

use super::CliError;
use super::map_png::{colour, inset, paint_axes, plot_frame, write_picture};
use crate::format::short;
use crate::model::engine_steady::EngineSpeed;
use crate::render::{Axis, Gpu, Plot, PlotArea, PlotTransform, Rgba, Series, inks};

/// Margins, in pixels: the title and the legend above, tick labels left and below, the
/// curves' names right.
const LEFT: u32 = 70;
const RIGHT: u32 = 70;
const TOP: u32 = 64;
const BOTTOM: u32 = 52;

/// What the picture shows.
pub struct Sweep<'a> {
    pub speeds: &'a [EngineSpeed],
    pub orders: &'a [f64],
    pub title: String,
}

/// The lowest amplitude drawn, relative to the highest: the log axis spans at most this.
const DEPTH: f64 = 1e-3;

/// Draws the sweep and writes the PNG atomically.
pub fn write(
    gpu: &Gpu,
    s: &Sweep<'_>,
    (w, h): (u32, u32),
    dark: bool,
    path: &Path,
) -> Result<(), CliError> {
    let (ink, paper) = inks(dark);
    let rect = inset((w, h), (LEFT, RIGHT, TOP, BOTTOM));
    let states: Vec<(f64, &crate::model::engine_steady::EngineState)> = s
        .speeds
        .iter()
        .filter_map(|p| p.state.as_ref().map(|st| (p.rpm, st)))
        .collect();
    // each curve: its points (rpm, value), its colour, solid or the linear estimate
    let mut curves: Vec<(Vec<[f64; 2]>, Rgba, bool, String)> = Vec::new();
    for (i, &order) in s.orders.iter().enumerate() {
        let (_, c) = crate::app::resonance::curve_colors(i, false);
        let pick = |linear: bool| -> Vec<[f64; 2]> {
            states
                .iter()
                .filter_map(|(rpm, st)| {
                    let o = st.orders.get(i)?;
                    let v = if linear { o.linear_a1? } else { o.a1 };
                    Some([*rpm, v])
                })
                .collect()
        };
        curves.push((pick(false), c, false, format!("{}×", short(order))));
        curves.push((pick(true), c, true, String::new()));
    }
    let total: Vec<[f64; 2]> = states
        .iter()
        .map(|(rpm, st)| [*rpm, st.a1_half_peak_to_peak])
        .collect();
    let linear: Vec<[f64; 2]> = states
        .iter()
        .filter_map(|(rpm, st)| Some([*rpm, st.linear_a1_half_peak_to_peak?]))
        .collect();
    curves.push((total, ink, false, "total".into()));
    curves.push((linear, ink, true, String::new()));
    let top = curves
        .iter()
        .flat_map(|c| c.0.iter().map(|p| p[1]))
        .fold(0.0, f64::max);
    if !(top.is_finite() && top > 0.0) {
        return Err(CliError::Run(
            "no speed of the sweep has an answer: nothing to draw".into(),
        ));
    }
    let floor = curves
        .iter()
        .flat_map(|c| c.0.iter().map(|p| p[1]))
        .filter(|v| *v > 0.0)
        .fold(top, f64::min)
        .max(DEPTH * top);
    let (n0, n1) = (
        s.speeds.first().map_or(0.0, |p| p.rpm),
        s.speeds.last().map_or(1.0, |p| p.rpm),
    );
    let area = PlotArea::new(0.0, 0.0, f64::from(rect.width), f64::from(rect.height));
    let mut plot = Plot::new(PlotTransform::new(
        Axis::linear(n0, n1.max(n0 * (1.0 + 1e-9) + 1e-9)),
        Axis::log10(0.8 * floor, 1.25 * top),
        area,
    ));
    let mut ends = Vec::new();
    for (points, color, dashed, name) in &curves {
        // below the axis' floor a log axis has no place: those points are left out
        let points: Vec<[f64; 2]> = points.iter().copied().filter(|p| p[1] >= floor).collect();
        if let (Some(last), false) = (points.last(), name.is_empty()) {
            ends.push((*last, *color, name.clone()));
        }
        plot.series.push(if *dashed {
            Series::dashed(points, color.with_alpha(0.75), 1.3, 6.0, 4.0)
        } else {
            Series::line(points, *color, 2.0)
        });
    }
    let frame = plot_frame(paper, rect, &plot);
    let ink = colour(ink);
    let missing = s.speeds.len() - states.len();
    let note = if missing > 0 {
        format!(" · no steady state at {missing} speeds (the JSON says why)")
    } else {
        String::new()
    };
    let legend = format!(
        "solid: the orders together (multi-harmonic balance) · dashed: the linear estimate, each \
         order alone and added{note}"
    );
    let paint = |painter: &egui::Painter| {
        use egui::{Align2, FontId, pos2};
        let small = FontId::proportional(12.0);
        let normal = FontId::proportional(14.0);
        let (x0, y0) = (rect.x as f32, rect.y as f32);
        let (pw, ph) = (rect.width as f32, rect.height as f32);
        let t = &plot.transform;
        paint_axes(painter, rect, t, ink, Some(6));
        // the names at the curves' ends, moved apart where curves end together
        let mut names: Vec<(f32, f32, egui::Color32, &str)> = ends
            .iter()
            .filter_map(|(p, c, name)| {
                let [x, y] = t.to_pixel(*p)?;
                Some((
                    y0 + y as f32,
                    x0 + x as f32 + 4.0,
                    colour(*c),
                    name.as_str(),
                ))
            })
            .collect();
        names.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut below = f32::NEG_INFINITY;
        for (y, x, c, name) in names {
            let y = y.max(below + 15.0);
            below = y;
            painter.text(pos2(x, y), Align2::LEFT_CENTER, name, normal.clone(), c);
        }
        painter.text(
            pos2(x0, 8.0),
            Align2::LEFT_TOP,
            &s.title,
            normal.clone(),
            ink,
        );
        painter.text(
            pos2(x0, 28.0),
            Align2::LEFT_TOP,
            &legend,
            small.clone(),
            ink,
        );
        let x_label = "engine speed [rpm]; each order's a1 and the total's half peak-to-peak twist \
                       over φst";
        let at = pos2(x0 + 0.5 * pw, y0 + ph + 24.0);
        painter.text(at, Align2::CENTER_TOP, x_label, normal.clone(), ink);
        let at = pos2(4.0, y0 + 0.5 * ph);
        painter.text(at, Align2::LEFT_CENTER, "a1", small, ink);
    };
    write_picture(gpu, &frame, (w, h), &paint, path, "the engine sweep")
}
