//! A tolerance study drawn to a PNG: the first objective's histogram (the 5, 50 and 95 %
//! percentiles, the nominal value and a limit on it marked) and, beside it, the 5–95 % envelope
//! of a1 and a2 (with `--envelope`) or the Sobol' indices (with `--indices`), by our pipelines
//! offscreen, the labels by egui on top.

use std::path::Path;

use super::CliError;
use super::map_png::{colour, write_picture};
use crate::app::tolerance::{histogram_plot, indices_plot, percentiles_text};
use crate::render::{
    Area, Axis, Frame, Gpu, PixelRect, Plot, PlotArea, PlotTransform, Rgba, Series, View,
    ViewContent, inks,
};
use crate::study::tolerance::{Envelope, FigureSummary, ToleranceResult};

/// Margins of each panel, in pixels: the title above, tick labels left and below.
const LEFT: u32 = 70;
const RIGHT: u32 = 24;
const TOP: u32 = 48;
const BOTTOM: u32 = 52;

/// Checks the picture's size and finds a GPU before any work.
pub fn prepare(width: u32, height: u32) -> Result<Gpu, CliError> {
    super::map_png::prepare_picture((width, height), "a tolerance picture", "the study")
}

/// One panel: where it sits and what it says around its plot.
struct Panel {
    rect: PixelRect,
    plot: Plot,
    title: String,
    x_label: String,
    y_label: String,
    /// Tick labels on the y axis (the indices' rows are named instead).
    y_ticks: bool,
    rows: Vec<String>,
}

/// Draws the study and writes the PNG atomically.
pub fn write(
    gpu: &Gpu,
    r: &ToleranceResult,
    envelope: Option<&Envelope>,
    (w, h): (u32, u32),
    dark: bool,
    path: &Path,
) -> Result<(), CliError> {
    let f = r.figure(0);
    let Some(sum) = &f.summary else {
        return Err(CliError::Run(format!(
            "no sample of {} has an answer: nothing to draw",
            f.study.objective.name()
        )));
    };
    let (ink, paper) = inks(dark);
    let second = envelope.is_some() || !f.indices.is_empty();
    let half = if second { w / 2 } else { w };
    let inner = |x0: u32, width: u32| {
        PixelRect::new(
            x0 + LEFT,
            TOP,
            width.saturating_sub(LEFT + RIGHT).max(1),
            h.saturating_sub(TOP + BOTTOM).max(1),
        )
    };
    let size = |p: PixelRect| [f64::from(p.width), f64::from(p.height)];
    let limit = r
        .spec
        .limits
        .iter()
        .find(|l| l.objective == f.study.objective)
        .map(|l| l.bound);
    let left = inner(0, half);
    let mut panels = vec![Panel {
        rect: left,
        plot: histogram_plot(sum, f.nominal, limit, size(left), dark),
        title: histogram_title(&f, r),
        x_label: crate::app::design_view::objective_title(f.study.objective.info()),
        y_label: "designs".into(),
        y_ticks: true,
        rows: Vec::new(),
    }];
    if second {
        let right = inner(half, w - half);
        panels.push(match envelope {
            Some(e) => Panel {
                rect: right,
                plot: envelope_plot(e, size(right), dark),
                title: format!(
                    "5–95 % of {} samples' curves (shaded), their median (line): a2 dark, a1 light",
                    e.curves
                ),
                x_label: "γ = ω/ω0".into(),
                y_label: "a = A/φst".into(),
                y_ticks: true,
                rows: Vec::new(),
            },
            None => Panel {
                rect: right,
                plot: indices_plot(&f.indices, size(right), dark),
                title: "Sobol' indices: total (wide), first order (narrow), 95 % (line)".into(),
                x_label: "share of the variance".into(),
                y_label: String::new(),
                y_ticks: false,
                rows: r
                    .spec
                    .spreads
                    .iter()
                    .map(|s| s.key.info().symbol.to_string())
                    .collect(),
            },
        });
    }
    let frame = Frame {
        background: paper,
        views: panels
            .iter()
            .map(|p| View {
                rect: p.rect,
                content: ViewContent::Plot(p.plot.clone()),
            })
            .collect(),
    };
    let ink = colour(ink);
    let paint = |painter: &egui::Painter| {
        for p in &panels {
            paint_panel(painter, p, ink);
        }
    };
    write_picture(gpu, &frame, (w, h), &paint, path, "the study")
}

fn histogram_title(f: &FigureSummary, r: &ToleranceResult) -> String {
    let Some(s) = &f.summary else {
        return String::new();
    };
    format!(
        "{} over {} samples ({}): {}",
        f.study.objective.name(),
        s.answered,
        f.study.solver.resolve(&r.spec.base).legend(),
        percentiles_text(f.study.objective, s)
    )
}

fn paint_panel(painter: &egui::Painter, p: &Panel, ink: egui::Color32) {
    use egui::{Align2, FontId, pos2};
    let small = FontId::proportional(12.0);
    let normal = FontId::proportional(14.0);
    let (x0, y0) = (p.rect.x as f32, p.rect.y as f32);
    let (w, h) = (p.rect.width as f32, p.rect.height as f32);
    let t = &p.plot.transform;
    super::map_png::paint_axes(painter, p.rect, t, ink, p.y_ticks.then_some(5));
    let n = p.rows.len().max(1) as f32;
    for (i, row) in p.rows.iter().enumerate() {
        painter.text(
            pos2(x0 - 6.0, y0 + h * (i as f32 + 0.5) / n),
            Align2::RIGHT_CENTER,
            row,
            normal.clone(),
            ink,
        );
    }
    painter.text(
        pos2(x0, y0 - 10.0),
        Align2::LEFT_BOTTOM,
        &p.title,
        normal.clone(),
        ink,
    );
    painter.text(
        pos2(x0 + 0.5 * w, y0 + h + 24.0),
        Align2::CENTER_TOP,
        &p.x_label,
        normal.clone(),
        ink,
    );
    if !p.y_label.is_empty() {
        painter.text(
            pos2(x0 - LEFT as f32 + 4.0, y0 + 0.5 * h),
            Align2::LEFT_CENTER,
            &p.y_label,
            small,
            ink,
        );
    }
}

/// The envelope on a log amplitude axis: a2's and a1's 5–95 % bands and their medians.
fn envelope_plot(e: &Envelope, size: [f64; 2], dark: bool) -> Plot {
    let all = e.a1.iter().chain(&e.a2).flatten().flatten().copied();
    let (lo, hi) = all
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
    let (lo, hi) = match lo < hi {
        true => (lo / 1.3, hi * 1.3),
        false => (0.1, 10.0),
    };
    let (g0, g1) = (e.gamma[0], e.gamma[e.gamma.len() - 1]);
    let area = PlotArea::new(0.0, 0.0, size[0], size[1]);
    let tr = PlotTransform::new(Axis::linear(g0, g1), Axis::log10(lo, hi), area);
    let mut plot = Plot::new(tr);
    let (a2, a1) = crate::app::resonance::curve_colors(0, false);
    for (band, c, width) in [(&e.a2, a2, 2.0), (&e.a1, a1, 1.4)] {
        let [r, g, b, _] = c.0;
        let points: Vec<[f64; 3]> = e
            .gamma
            .iter()
            .enumerate()
            .map(|(k, &x)| match (band[0][k], band[2][k]) {
                (Some(l), Some(h)) => [x, l, h],
                _ => [f64::NAN; 3],
            })
            .collect();
        plot.areas.push(Area {
            points,
            color: Rgba::new(r, g, b, if dark { 0.3 } else { 0.25 }),
        });
        let median: Vec<[f64; 2]> = e
            .gamma
            .iter()
            .zip(&band[1])
            .map(|(&x, m)| [x, m.unwrap_or(f64::NAN)])
            .collect();
        plot.series.push(Series::line(median, c, width));
    }
    plot
}
