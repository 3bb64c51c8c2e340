//! The Design view: the map of an objective over two keys, drawn by our map pipeline, with its
//! controls, tick labels in the keys' engineering units, a hover readout and click-to-set;
//! beside it the resonance curves and the objective against the sweet spot's key.
//!
//! What is drawn is computed here as plain data ([`map_plot`], [`cell_at`], [`field`]), so that
//! it is tested without a GPU; the map's texture, contours, hatching, colour bar, frame, ticks
//! and markers are our pipeline's, the labels egui's.

use crate::study::objective::{Objective, ObjectiveInfo};
use egui::{Align2, FontId, Pos2, Rect, RichText, Sense, Ui, UiBuilder, Vec2, pos2, vec2};
use std::f32::consts::FRAC_PI_2;
use std::sync::Arc;

use super::Explorer;
use super::design::{AxisChoice, CentralTab, ShownMap, about, plus_minus, show_value, to_si};
use super::design_gpu::paint_map;
use super::panel::gamma_value_ui;
use super::status::ERROR_COLOR;
use super::sweet_spot;
use super::views;
use crate::format::units::XUnit;
use crate::model::{Backbone, DamperParams, KEYS, Key};
use crate::render::{
    Axis, MapField, MapFrame, MapPlot, Plot, PlotArea, PlotTransform, Rgba, Series, inks,
};
use crate::study::limits::{Limit, Relation};
use crate::study::map::{Cell, MapAxis, MapResult, MapSpec};
use crate::study::objective::{Band, Flags, OBJECTIVES};

/// Room around the map's data area (points): tick labels and the x title below, tick labels and
/// the rotated y title to the left, the colour bar, its labels and title to the right.
const LEFT: f32 = 62.0;
const RIGHT: f32 = 104.0;
const TOP: f32 = 8.0;
const BOTTOM: f32 = 40.0;
const BAR_GAP: f32 = 12.0;
const BAR_WIDTH: f32 = 14.0;

/// Where a map's parts go inside its widget (points).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapLayout {
    pub outer: Rect,
    pub map: Rect,
    pub bar: Rect,
}

pub fn map_layout(outer: Rect) -> MapLayout {
    let map = Rect::from_min_max(
        outer.min + vec2(LEFT, TOP),
        pos2(
            (outer.right() - RIGHT).max(outer.left() + LEFT + 1.0),
            (outer.bottom() - BOTTOM).max(outer.top() + TOP + 1.0),
        ),
    );
    let bar = Rect::from_min_max(
        pos2(map.right() + BAR_GAP, map.top()),
        pos2(map.right() + BAR_GAP + BAR_WIDTH, map.bottom()),
    );
    MapLayout { outer, map, bar }
}

/// The grid point nearest `pos` (the grid's first and last points lie on the map's edges), if
/// `pos` is on the map.
pub fn cell_at(spec: &MapSpec, map: Rect, pos: Pos2) -> Option<(usize, usize)> {
    if !map.contains(pos) || map.width() <= 0.0 || map.height() <= 0.0 {
        return None;
    }
    let fx = f64::from((pos.x - map.left()) / map.width());
    let fy = f64::from((map.bottom() - pos.y) / map.height());
    let index = |f: f64, n: usize| ((f * (n - 1) as f64).round().max(0.0) as usize).min(n - 1);
    Some((index(fx, spec.x.n), index(fy, spec.y.n)))
}

/// Where grid point (i, j) is drawn.
pub fn cell_pos(spec: &MapSpec, map: Rect, i: usize, j: usize) -> Pos2 {
    let f = |k: usize, n: usize| k as f32 / (n.max(2) - 1) as f32;
    pos2(
        map.left() + f(i, spec.x.n) * map.width(),
        map.bottom() - f(j, spec.y.n) * map.height(),
    )
}

/// The cell drawn at grid point (i, j): computed, or (during the first passes) the nearest
/// coarser grid point already computed, whose value it shows meanwhile.
fn drawn_cell(r: &MapResult, i: usize, j: usize) -> Option<&Cell> {
    let (nx, ny) = (r.spec.x.n, r.spec.y.n);
    let mut s = 1;
    while s < 2 * nx.max(ny) {
        if let Some(c) = r.cell(i - i % s, j - j % s) {
            return Some(c);
        }
        s *= 2;
    }
    None
}

/// The values and marks to draw: flagged cells are marked (hatched), cells outside the study's
/// limits dimmed, cells not yet computed show their coarse pass's neighbour.
pub fn field(r: &MapResult) -> MapField {
    let nx = r.spec.x.n;
    field_of(r, |k| drawn_cell(r, k % nx, k / nx))
}

/// As [`field`], of the computed cells alone (a finished map's picture: no stand-ins).
pub fn computed_field(r: &MapResult) -> MapField {
    field_of(r, |k| r.cells.get(k).and_then(Option::as_ref))
}

fn field_of<'a>(r: &'a MapResult, cell: impl Fn(usize) -> Option<&'a Cell>) -> MapField {
    let (nx, ny) = (r.spec.x.n, r.spec.y.n);
    let cells: Vec<Option<&Cell>> = (0..nx * ny).map(cell).collect();
    MapField {
        nx,
        ny,
        values: cells
            .iter()
            .map(|c| c.and_then(|c| c.value).unwrap_or(f64::NAN))
            .collect(),
        marked: cells
            .iter()
            .map(|c| c.is_some_and(Cell::doubtful))
            .collect(),
        shaded: cells
            .iter()
            .map(|c| c.is_some_and(Cell::infeasible))
            .collect(),
    }
}

/// A map axis in its key's engineering unit.
fn plot_axis(a: &MapAxis) -> Axis {
    let (lo, hi) = a.ui_span();
    Axis::spaced(lo, hi, a.log)
}

/// The current design's marker colour (orange: apart from viridis' blues, greens and yellow).
const CURRENT: Rgba = Rgba([1.0, 0.5, 0.05, 1.0]);
/// The best unflagged cell's.
const BEST_CLEAN: Rgba = Rgba([0.1, 0.75, 0.95, 1.0]);

/// Physical pixels of `rect` relative to the callback covering `layout.outer`.
fn area_in(layout: &MapLayout, rect: Rect, ppp: f32) -> PlotArea {
    let origin = (layout.outer.min.to_vec2() * ppp).round();
    let min = rect.min.to_vec2() * ppp - origin;
    let size = rect.size() * ppp;
    PlotArea::new(
        f64::from(min.x),
        f64::from(min.y),
        f64::from(size.x),
        f64::from(size.y),
    )
}

/// The map's data transform: keys in engineering units to the callback's pixels.
fn map_transform(spec: &MapSpec, layout: &MapLayout, ppp: f32) -> PlotTransform {
    PlotTransform::new(
        plot_axis(&spec.x),
        plot_axis(&spec.y),
        area_in(layout, layout.map, ppp),
    )
}

/// A marker: a dot of `inner` in a ring of `outer`, radii in points.
fn ring(p: [f64; 2], outer: Rgba, inner: Rgba, ppp: f32) -> [Series; 2] {
    let s = ppp.max(0.5);
    [
        Series::markers(vec![p], outer, 6.0 * s),
        Series::markers(vec![p], inner, 3.5 * s),
    ]
}

/// Everything the map pipeline draws for `shown` in `layout` (the callback covers
/// `layout.outer`): as [`result_plot`], the cells not yet computed showing their coarse
/// neighbour's value. Not the current design: that marker moves with every drag of a slider,
/// and redrawing the map for it would cost a software rasteriser a frame's time
/// ([`current_marker`]).
pub fn map_plot(
    shown: &ShownMap,
    layout: &MapLayout,
    ppp: f32,
    dark: bool,
    contours: usize,
) -> MapPlot {
    let r = &shown.result;
    let look = MapLook {
        ppp,
        dark,
        contours,
    };
    let map = area_in(layout, layout.map, ppp);
    result_plot(r, field(r), map, area_in(layout, layout.bar, ppp), look)
}

/// How a map's picture looks: physical pixels per point (its lines and markers), dark or
/// light, contour lines across the colour scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapLook {
    pub ppp: f32,
    pub dark: bool,
    pub contours: usize,
}

/// The map of `r` as the window and the CLI's PNG draw it: `field` in `area`, the colour bar
/// in `bar`, contours, frame, ticks in engineering units, and the best unflagged cell marked in
/// blue, the best cell in ink where it is another (a flagged one).
pub fn result_plot(
    r: &MapResult,
    field: MapField,
    area: PlotArea,
    bar: PlotArea,
    look: MapLook,
) -> MapPlot {
    let MapLook {
        ppp,
        dark,
        contours,
    } = look;
    let spec = &r.spec;
    let transform = PlotTransform::new(plot_axis(&spec.x), plot_axis(&spec.y), area);
    let mut plot = MapPlot::new(transform, field);
    if let Some((lo, hi)) = r.range()
        && lo > 0.0
        && hi / lo > 20.0
    {
        // a range over decades reads in decades
        plot.scale = Axis::log10(lo, hi);
    }
    plot.contours = contours;
    plot.colorbar = Some(bar);
    let (ink, paper) = inks(dark);
    let s = ppp.max(0.5);
    plot.frame = Some(MapFrame {
        color: ink,
        width: s,
        tick_length: 5.0 * s,
        ..MapFrame::default()
    });
    let at = |k: usize| {
        let (i, j) = spec.position(k);
        spec.point_ui(i, j)
    };
    let clean = r.best(true).map(|(k, _)| k);
    // the best cell's ink ring only where it is another cell: drawn over the blue one it would
    // hide it
    if let Some((k, _)) = r.best(false).filter(|(k, _)| Some(*k) != clean) {
        plot.overlay.extend(ring(at(k), paper, ink, ppp));
    }
    if let Some(k) = clean {
        plot.overlay.extend(ring(at(k), paper, BEST_CLEAN, ppp));
    }
    plot
}

/// The current design's marker, drawn by the curve pipeline over the map's picture (same
/// callback rect and transform as [`map_plot`]); `None` where the current values lie off the
/// map.
pub fn current_marker(
    spec: &MapSpec,
    layout: &MapLayout,
    ppp: f32,
    params: &DamperParams,
    dark: bool,
) -> Option<Plot> {
    let t = map_transform(spec, layout, ppp);
    let here = [
        params.get(spec.x.key) * spec.x.key.ui().factor,
        params.get(spec.y.key) * spec.y.key.ui().factor,
    ];
    let on = |f: Option<f64>| f.is_some_and(|f| (-1e-9..=1.0 + 1e-9).contains(&f));
    if !(on(t.x.fraction(here[0])) && on(t.y.fraction(here[1]))) {
        return None;
    }
    let mut plot = Plot::new(t);
    plot.series.extend(ring(here, inks(dark).0, CURRENT, ppp));
    Some(plot)
}

/// What hovering grid point (i, j) reads.
/// Frequencies in `unit` (engine `order`), each by the cell's own ω0.
pub fn cell_text(r: &MapResult, i: usize, j: usize, unit: XUnit, order: f64) -> String {
    let spec = &r.spec;
    let omega0 = spec
        .params_at(i, j)
        .ok()
        .and_then(|p| p.derived().ok())
        .map(|d| d.omega0);
    let (x, y) = (spec.x.key, spec.y.key);
    let mut s = format!(
        "{} = {}, {} = {}\n",
        x.info().symbol,
        x.ui().sig(spec.x.value(i), 3),
        y.info().symbol,
        y.ui().sig(spec.y.value(j), 3)
    );
    let o = spec.study.objective.info();
    match r.cell(i, j) {
        None => s.push_str("not computed yet"),
        Some(c) => {
            match c.value {
                Some(v) => {
                    s.push_str(&format!(
                        "{} = {}{} ({}, {})",
                        o.name,
                        show_value(o.objective, v),
                        plus_minus(c.error_estimate),
                        o.direction.name(),
                        spec.study.solver.resolve(&spec.base).legend()
                    ));
                    if let Some(g) = c.gamma {
                        s.push_str(&format!(" at {}", unit.at(g, omega0, order)));
                    }
                }
                None => s.push_str(&format!("{}: no answer", o.name)),
            }
            for (f, name, meaning) in Flags::ALL {
                if c.flags.contains(f) {
                    s.push_str(&format!("\n{name}: {meaning}"));
                }
            }
        }
    }
    s.push_str(&format!(
        "\nclick: set {} and {} to these values",
        x.info().symbol,
        y.info().symbol
    ));
    s
}

/// A cell's place and value: "p = …, C = …: peak-a1 = …".
fn cell_line(r: &MapResult, k: usize, c: &Cell) -> String {
    let spec = &r.spec;
    let (i, j) = spec.position(k);
    let o = spec.study.objective;
    format!(
        "{} = {}, {} = {}: {} = {}{}",
        spec.x.key.info().symbol,
        spec.x.key.ui().sig(spec.x.value(i), 3),
        spec.y.key.info().symbol,
        spec.y.key.ui().sig(spec.y.value(j), 3),
        o.name(),
        c.value.map_or("–".into(), |v| show_value(o, v)),
        plus_minus(c.error_estimate)
    )
}

/// The best cells as a line, and what their markers are.
pub fn best_lines(r: &MapResult, dark: bool) -> (String, String) {
    let ink = if dark { "white" } else { "black" };
    let limits = r.spec.study.limits.texts().join(", ");
    let hatch = if limits.is_empty() {
        "hatched: flagged cells (hover for why)".to_string()
    } else {
        format!("hatched: flagged cells (hover for why) · dimmed: outside {limits}")
    };
    let answered = r.cells.iter().flatten().any(|c| c.value.is_some());
    match (r.best(false), r.best(true)) {
        (None, _) if answered && !limits.is_empty() => (format!("no cell meets {limits}"), hatch),
        (None, _) => ("no cell has an answer".into(), hatch),
        (Some((k, c)), None) => (
            format!("best: {} · every cell is flagged", cell_line(r, k, &c)),
            format!("markers: orange the current design, {ink} the best cell · {hatch}"),
        ),
        (Some((k, _)), Some((kc, c))) if k == kc => (
            format!("best (unflagged): {}", cell_line(r, k, &c)),
            format!("markers: orange the current design, blue the best cell · {hatch}"),
        ),
        (Some((k, c)), Some((kc, cc))) => (
            format!(
                "best: {} (flagged) · best unflagged: {}",
                cell_line(r, k, &c),
                cell_line(r, kc, &cc)
            ),
            format!(
                "markers: orange the current design, {ink} the best cell, blue the best \
                 unflagged cell · {hatch}"
            ),
        ),
    }
}

/// The study's limit: off, or a figure, ≤ or ≥, and its bound in the figure's unit. A new
/// limit starts as "no gross slip".
fn limits_ui(ui: &mut Ui, limit: &mut Option<Limit>) {
    let mut on = limit.is_some();
    ui.checkbox(&mut on, "subject to")
        .on_hover_text("designs that break the limit are dimmed and never chosen as the best");
    match (on, limit.as_mut()) {
        (false, _) => *limit = None,
        (true, None) => *limit = Some(Limit::NO_GROSS_SLIP),
        (true, Some(l)) => {
            egui::ComboBox::new("design-limit", "")
                .selected_text(l.objective.name())
                .show_ui(ui, |ui| {
                    for i in &OBJECTIVES {
                        ui.selectable_value(&mut l.objective, i.objective, i.name)
                            .on_hover_text(i.meaning);
                    }
                });
            egui::ComboBox::new("design-limit-relation", "")
                .selected_text(l.relation.sign())
                .width(40.0)
                .show_ui(ui, |ui| {
                    for r in Relation::ALL {
                        ui.selectable_value(&mut l.relation, r, r.sign());
                    }
                });
            let unit = l.objective.info().unit;
            let suffix = if unit == "–" {
                String::new()
            } else {
                format!(" {unit}")
            };
            let speed = (l.bound.abs() * 0.01).max(1e-6);
            ui.add(
                egui::DragValue::new(&mut l.bound)
                    .speed(speed)
                    .suffix(suffix),
            );
        }
    }
}

/// The key chooser of one axis, its range in the key's engineering unit, its points and log
/// spacing; a new key starts on its slider's range.
fn axis_ui(ui: &mut Ui, axis: &mut AxisChoice, name: &str) {
    let sc = axis.key.ui();
    let mut key = axis.key;
    egui::ComboBox::new(format!("design-{name}"), name)
        .selected_text(format!("{} ({})", axis.key.info().symbol, axis.key.name()))
        .show_ui(ui, |ui| {
            for info in &KEYS {
                ui.selectable_value(
                    &mut key,
                    info.key,
                    format!("{} ({})", info.symbol, info.name),
                )
                .on_hover_text(info.meaning);
            }
        });
    if key != axis.key {
        *axis = AxisChoice {
            n: axis.n,
            ..AxisChoice::slider_range(key)
        };
        return;
    }
    let (mut lo, mut hi) = (axis.min * sc.factor, axis.max * sc.factor);
    let speed = |v: f64| (v.abs() * 0.01).max(1e-6);
    let unit = format!(" {}", sc.unit);
    ui.add(
        egui::DragValue::new(&mut lo)
            .speed(speed(axis.min * sc.factor))
            .prefix("from ")
            .suffix(unit.clone()),
    );
    ui.add(
        egui::DragValue::new(&mut hi)
            .speed(speed(axis.max * sc.factor))
            .prefix("to ")
            .suffix(unit),
    );
    // checked where the map is made: a bad range shows its reason instead of the map
    if lo != axis.min * sc.factor {
        axis.min = to_si(axis.key, lo);
    }
    if hi != axis.max * sc.factor {
        axis.max = to_si(axis.key, hi);
    }
    ui.add(
        egui::DragValue::new(&mut axis.n)
            .range(2..=MapAxis::MAX_POINTS)
            .prefix("points "),
    )
    .on_hover_text("grid points on this axis (2 to 512)");
    ui.checkbox(&mut axis.log, format!("log {name}"));
}

impl Explorer {
    /// The switch between the resonance plot and the Design view, at `rect` (the top right of
    /// the central view, in both).
    pub(super) fn central_tabs_ui(&mut self, ui: &mut Ui, rect: Rect) {
        let mut ui = ui.new_child(
            UiBuilder::new()
                .max_rect(rect)
                .layout(egui::Layout::right_to_left(egui::Align::Center)),
        );
        let tab = &mut self.design.tab;
        ui.selectable_value(tab, CentralTab::Engine, "Engine").on_hover_text(
            "the run-up's time signal, the Campbell diagram and the order map of the design under \
             an engine's orders",
        );
        ui.selectable_value(tab, CentralTab::Design, "Design")
            .on_hover_text("a design figure mapped over two parameters, and the best value of one");
        ui.selectable_value(tab, CentralTab::Resonance, "Resonance");
    }

    /// The Design view: controls, the map, and beside it the resonance curves and the
    /// objective against the sweet spot's key.
    pub(super) fn design_ui(&mut self, ui: &mut Ui) {
        ui.horizontal(|ui| {
            ui.label(RichText::new("Design study").strong());
            ui.weak("hover the map for a cell, click to set both parameters");
        });
        self.design_controls_ui(ui);
        let readout_h = 2.0 * ui.text_style_height(&egui::TextStyle::Body) + 8.0;
        let h = (ui.available_height() - readout_h).max(160.0);
        let (row, _) = ui.allocate_exact_size(vec2(ui.available_width(), h), Sense::hover());
        let gap = ui.spacing().item_spacing.x;
        let map_w = (row.width() * 0.58).max(200.0).min(row.width());
        let outer = Rect::from_min_size(row.min, vec2(map_w, h));
        let side = Rect::from_min_max(pos2(outer.right() + gap, row.top()), row.max);
        self.map_ui(ui, outer);
        if side.width() > 80.0 {
            let mut col = ui.new_child(
                UiBuilder::new()
                    .max_rect(side)
                    .layout(egui::Layout::top_down(egui::Align::Min)),
            );
            col.set_clip_rect(side.intersect(ui.clip_rect()));
            self.resonance_ui(&mut col, (h * 0.52).max(80.0), false);
            self.sweet_spot_plot_ui(&mut col);
        }
        if let Some(r) = self.design.shown().map(|s| &s.result) {
            let (best, legend) = best_lines(r, self.state.dark);
            ui.label(best);
            ui.weak(legend);
        }
    }

    fn design_controls_ui(&mut self, ui: &mut Ui) {
        // γ in the frequency unit the resonance view shows, by the current design's ω0
        let unit = self.state.x_unit;
        let omega0 = self.state.params.derived().ok().map(|d| d.omega0);
        let factor = omega0
            .map(|w| unit.factor(w, self.state.order))
            .filter(|f| f.is_finite() && *f > 0.0)
            .unwrap_or(1.0);
        let unit = if factor == 1.0 { XUnit::Gamma } else { unit };
        let s = &mut self.design.settings;
        ui.horizontal_wrapped(|ui| {
            axis_ui(ui, &mut s.x, "x");
            ui.separator();
            axis_ui(ui, &mut s.y, "y");
        });
        ui.horizontal_wrapped(|ui| {
            let o = s.objective.info();
            egui::ComboBox::new("design-objective", "objective")
                .selected_text(format!("{}, {}", objective_title(o), o.direction.name()))
                .show_ui(ui, |ui| {
                    for i in &OBJECTIVES {
                        let text = format!("{}, {}", objective_title(i), i.direction.name());
                        ui.selectable_value(&mut s.objective, i.objective, text)
                            .on_hover_text(i.meaning);
                    }
                })
                .response
                .on_hover_text(o.meaning);
            let (over, at) = match unit {
                XUnit::Gamma => ("over γ", "at γ"),
                _ => ("over a band", "at one frequency"),
            };
            ui.radio_value(&mut s.at_one_gamma, false, over);
            ui.radio_value(&mut s.at_one_gamma, true, at);
            let hover = match (unit, omega0) {
                (XUnit::Gamma, _) | (_, None) => "the frequency ratio γ = ω/ω0".to_string(),
                (_, Some(w)) => format!(
                    "in the resonance view's unit, by the current design's ω0 = {w:.0} rad/s; \
                     the study holds γ (= {}) fixed where its keys move ω0",
                    unit.axis_label(None, self.state.order)
                ),
            };
            if s.at_one_gamma {
                gamma_value_ui(ui, &mut s.gamma, factor, unit, "").on_hover_text(&hover);
            } else {
                let (lo, hi) = &mut s.band;
                gamma_value_ui(ui, lo, factor, unit, "from ").on_hover_text(&hover);
                gamma_value_ui(ui, hi, factor, unit, "to ").on_hover_text(&hover);
            }
            ui.separator();
            let law = |b: Option<Backbone>| match b {
                Some(Backbone::Capped) => "capped (gross slip at Ms)",
                Some(Backbone::Microslip) => "microslip (the paper's)",
                None => "as in the panel",
            };
            egui::ComboBox::new("design-law", "friction law")
                .selected_text(law(s.backbone))
                .show_ui(ui, |ui| {
                    for b in [Some(Backbone::Capped), Some(Backbone::Microslip), None] {
                        ui.selectable_value(&mut s.backbone, b, law(b));
                    }
                })
                .response
                .on_hover_text(
                    "the law the study solves; the paper's microslip law has no pressure \
                     optimum (more pressure is always less slip), the capped one has",
                );
            ui.separator();
            limits_ui(ui, &mut s.limit);
            ui.separator();
            egui::ComboBox::new("design-sweet", "sweet spot of")
                .selected_text(format!(
                    "{} ({})",
                    s.sweet_key.info().symbol,
                    s.sweet_key.name()
                ))
                .show_ui(ui, |ui| {
                    for info in &KEYS {
                        let text = format!("{} ({})", info.symbol, info.name);
                        ui.selectable_value(&mut s.sweet_key, info.key, text);
                    }
                })
                .response
                .on_hover_text(
                    "the key whose best value is sought (over its axis' range where it is one \
                     of the map's, else over its slider's); a marker on its slider shows it",
                );
        });
        let d = &self.design;
        ui.horizontal(|ui| {
            if let Some((spec, p)) = d.computing() {
                let left = d
                    .remaining()
                    .map_or(String::new(), |t| format!(", about {} left", about(t)));
                ui.add(
                    egui::ProgressBar::new(p)
                        .desired_width(220.0)
                        .text(format!("map {:.0} %{left}", 100.0 * p)),
                );
                let shown = d.shown().map(|s| &s.result.spec);
                ui.weak(if shown == Some(spec) {
                    "the coarse passes are shown as they come"
                } else {
                    "the map shown is of the previous inputs (dimmed) until the new one arrives"
                });
            } else if let Some(s) = d.shown().filter(|s| s.complete) {
                let spec = &s.result.spec;
                let solver = spec.study.solver.resolve(&spec.base).name();
                let w0 = spec.base.derived().ok().map(|d| d.omega0);
                let (unit, order) = (self.state.x_unit, self.state.order);
                let band = match spec.study.band {
                    Band::Range { min, max } => format!("over {}", unit.band(min, max, w0, order)),
                    Band::At(g) => format!("at {}", unit.at(g, w0, order)),
                };
                ui.weak(format!(
                    "{} × {} cells {band}, solver {solver}, {} law, in {:.2} s",
                    spec.x.n,
                    spec.y.n,
                    spec.base.backbone.name(),
                    s.seconds.unwrap_or(0.0)
                ));
            }
        });
    }

    /// The map with its labels, hover readout and click; the reason instead where there is none.
    fn map_ui(&mut self, ui: &mut Ui, outer: Rect) {
        let layout = map_layout(outer);
        self.design.map_rect = None;
        if let Some(e) = self.design.map_error() {
            let text = format!("No map: {e}");
            let mut child = ui.new_child(UiBuilder::new().max_rect(layout.map.shrink(12.0)));
            child.add(egui::Label::new(RichText::new(text).color(ERROR_COLOR)).wrap());
            return;
        }
        let Some(spec) = self.design.shown().map(|s| s.result.spec) else {
            ui.painter().text(
                layout.map.center(),
                Align2::CENTER_CENTER,
                "computing the map…",
                FontId::proportional(14.0),
                ui.visuals().weak_text_color(),
            );
            return;
        };
        let dark = self.state.dark;
        let ppp = ui.ctx().pixels_per_point();
        let stale = self
            .design
            .stale(&self.state.params, &self.state.solver.spec());
        let contours = self.design.settings.contours;
        let params = self.state.params;
        // the picture's key: what it is drawn at and of (`settled`: redrawn at once when it
        // changes), then the map's data (a new pass, other base parameters: redrawn at most
        // every `PASS_INTERVAL`, so a drag of another slider does not redraw it every frame)
        let (settled, key) = {
            use std::hash::{Hash, Hasher};
            let mut h = std::collections::hash_map::DefaultHasher::new();
            let size = outer.size();
            (
                dark,
                contours,
                ppp.to_bits(),
                size.x.to_bits(),
                size.y.to_bits(),
            )
                .hash(&mut h);
            format!("{:?}{:?}{:?}", spec.x, spec.y, spec.study).hash(&mut h);
            let settled = h.finish();
            (format!("{:?}", spec.base), self.design.generation).hash(&mut h);
            (settled, h.finish())
        };
        self.design.map_rect = Some(layout.map);
        let Some((plot, key, _, due)) = self
            .design
            .picture(key, settled, |s| map_plot(s, &layout, ppp, dark, contours))
        else {
            return;
        };
        if let Some(after) = due {
            ui.ctx().request_repaint_after(after);
        }
        paint_map(
            ui,
            ui.scope_id().with("design-map"),
            outer,
            plot.clone(),
            key,
        );
        map_labels(ui, &layout, &plot, &spec);
        if stale {
            // dimmed: the inputs have changed since; the new map replaces it pass by pass
            let veil = ui.visuals().panel_fill.gamma_multiply(0.6);
            ui.painter()
                .rect_filled(layout.map.union(layout.bar), 0.0, veil);
        }
        if let Some(marker) = current_marker(&spec, &layout, ppp, &params, dark) {
            let marker_key = {
                use std::hash::{Hash, Hasher};
                let mut h = std::collections::hash_map::DefaultHasher::new();
                format!("{:?}", marker.series).hash(&mut h);
                (settled, format!("{:?}", marker.transform)).hash(&mut h);
                h.finish()
            };
            views::paint_plot(
                ui,
                ui.scope_id().with("design-current"),
                outer,
                Arc::new(marker),
                Some(marker_key),
            );
        }
        let resp = ui.interact(
            layout.map,
            ui.scope_id().with("design-map-input"),
            Sense::click(),
        );
        if resp.clicked()
            && let Some((i, j)) = resp
                .interact_pointer_pos()
                .and_then(|p| cell_at(&spec, layout.map, p))
        {
            let (x, y) = (spec.x.value(i), spec.y.value(j));
            // the sliders' own path: validated (both or neither), solved next frame, one undo
            // step
            let mut p = self.state.params;
            match p.set(spec.x.key, x).and_then(|()| p.set(spec.y.key, y)) {
                Ok(()) => self.state.params = p,
                Err(e) => self.status = Some(super::status::Status::Error(e.to_string())),
            }
        }
        if let (Some((i, j)), Some(shown)) = (
            resp.hover_pos().and_then(|p| cell_at(&spec, layout.map, p)),
            self.design.shown(),
        ) {
            let (unit, order) = (self.state.x_unit, self.state.order);
            resp.on_hover_text_at_pointer(cell_text(&shown.result, i, j, unit, order));
        }
    }

    /// The objective against the sweet spot's key, with its optima and the current value.
    fn sweet_spot_plot_ui(&mut self, ui: &mut Ui) {
        let key = self.design.settings.sweet_key;
        let o = self.design.settings.objective.info();
        ui.label(RichText::new(format!("{} against {}", o.name, key.info().symbol)).strong());
        if let Some(e) = self.design.optimum_error() {
            ui.colored_label(ERROR_COLOR, e);
            return;
        }
        // a copy (a few dozen points): the plot's cache is set below
        let (spec, o) = match self.design.optimum() {
            None => {
                ui.weak("seeking the best value…");
                return;
            }
            Some((_, Err(e))) => {
                ui.colored_label(ERROR_COLOR, e.as_str());
                return;
            }
            Some((spec, Ok(o))) => (*spec, o.clone()),
        };
        let o = &o;
        let h = (ui.available_height() - 4.0).max(60.0);
        let (rect, _) = views::allocate_plot(ui, Vec2::new(ui.available_width(), h));
        let size = views::area_px(ui, rect);
        let current = self.state.params.get(spec.key);
        let dark = self.state.dark;
        let plot_key = {
            use std::hash::{Hash, Hasher};
            let mut hs = std::collections::hash_map::DefaultHasher::new();
            (
                size[0].to_bits(),
                size[1].to_bits(),
                current.to_bits(),
                dark,
            )
                .hash(&mut hs);
            format!("{spec:?}").hash(&mut hs);
            hs.finish()
        };
        let plot = match &self.design.curve {
            Some((k, p)) if *k == plot_key => p.clone(),
            _ => {
                let p = Arc::new(sweet_spot::objective_plot(o, current, size, dark));
                self.design.curve = Some((plot_key, p.clone()));
                p
            }
        };
        let t = plot.transform;
        views::paint_plot(
            ui,
            ui.scope_id().with("sweet-spot"),
            rect,
            plot,
            Some(plot_key),
        );
        let sc = spec.key.ui();
        let x_label = format!("{} [{}]", spec.key.info().symbol, sc.unit);
        let y_label = objective_title(o.spec.study.objective.info());
        views::axes(ui, rect, &t, &x_label, &y_label);
    }
}

/// An objective's name and unit as the view writes it: a ratio names what it is a ratio of
/// ("peak-a1 [A1/φst]"), where files write "–" (which read as a minus sign on screen).
pub fn objective_title(o: &ObjectiveInfo) -> String {
    let unit = match o.objective {
        Objective::PeakA1 => "A1/φst",
        Objective::PeakA2 => "A2/φst",
        Objective::PeakTorqueRatio => "M/Ms",
        Objective::GammaPeakA1 => "ω/ω0",
        _ => o.unit,
    };
    format!("{} [{unit}]", o.name)
}

/// Tick labels, titles and the colour bar's labels around a map.
fn map_labels(ui: &Ui, layout: &MapLayout, plot: &MapPlot, spec: &MapSpec) {
    let ppp = ui.ctx().pixels_per_point();
    let origin = (layout.outer.min.to_vec2() * ppp).round() / ppp;
    let at = |x: f64, y: f64| pos2(origin.x + x as f32 / ppp, origin.y + y as f32 / ppp);
    let painter = ui.painter();
    let color = ui.visuals().text_color();
    let small = FontId::proportional(11.0);
    let normal = FontId::proportional(13.0);
    let a = plot.transform.area;
    // each axis' major labels: where a tick at pixel `v` puts its label, and how it is aligned
    type Place<'a> = &'a dyn Fn(f64) -> Pos2;
    let below = |x: f64| at(x, a.bottom()) + vec2(0.0, 6.0);
    let left = |y: f64| at(a.left, y) - vec2(7.0, 0.0);
    let right = |y: f64| pos2(layout.bar.right() + 7.0, at(0.0, y).y);
    let axes: [(Vec<_>, Place, Align2); 3] = [
        (plot.x_ticks(), &below, Align2::CENTER_TOP),
        (plot.y_ticks(), &left, Align2::RIGHT_CENTER),
        (plot.bar_ticks(), &right, Align2::LEFT_CENTER),
    ];
    for (ticks, place, align) in axes {
        for (t, v) in ticks {
            if t.major && !t.label.is_empty() {
                painter.text(place(v), align, &t.label, small.clone(), color);
            }
        }
    }
    let title = |k: Key| format!("{} [{}]", k.info().symbol, k.ui().unit);
    painter.text(
        pos2(layout.map.center().x, layout.map.bottom() + 20.0),
        Align2::CENTER_TOP,
        title(spec.x.key),
        normal.clone(),
        color,
    );
    let rotated = |s: String, x: f32| {
        let galley = painter.layout_no_wrap(s, normal.clone(), color);
        let w = galley.size().x;
        let pos = pos2(x, layout.map.center().y + 0.5 * w);
        painter.add(egui::epaint::TextShape::new(pos, galley, color).with_angle(-FRAC_PI_2));
    };
    rotated(title(spec.y.key), layout.outer.left() + 2.0);
    let o = spec.study.objective.info();
    rotated(
        objective_title(o),
        (layout.bar.right() + 72.0).min(layout.outer.right() - 16.0),
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::design::DesignSettings;
    use crate::app::state::SolverChoice;
    use crate::numerics::control::Control;
    use crate::study::map::{Shard, compute, passes};

    #[test]
    fn a_ratio_s_title_names_what_it_is_a_ratio_of() {
        let title = |o: Objective| objective_title(o.info());
        assert_eq!(title(Objective::PeakA1), "peak-a1 [A1/φst]");
        assert_eq!(
            title(Objective::PeakTorqueRatio),
            "peak-torque-ratio [M/Ms]"
        );
        assert_eq!(title(Objective::WorkDiscs), "work-discs [J]");
        assert!(
            crate::study::objective::OBJECTIVES
                .iter()
                .all(|o| !objective_title(o).contains('–'))
        );
    }

    fn spec(n: usize) -> MapSpec {
        let mut s = DesignSettings::default();
        s.x.n = n;
        s.y.n = n;
        s.map_spec(&DamperParams::default(), &SolverChoice::legacy().spec())
            .unwrap()
    }

    #[test]
    fn a_pointer_over_a_grid_point_reads_that_point() {
        let s = spec(5);
        let map = Rect::from_min_size(pos2(100.0, 50.0), vec2(400.0, 200.0));
        for (i, j) in [(0, 0), (4, 4), (2, 1), (3, 0)] {
            let p = cell_pos(&s, map, i, j);
            assert_eq!(cell_at(&s, map, p), Some((i, j)));
            // less than half the spacing off still reads the same point
            let q = p + vec2(40.0, -20.0);
            if map.contains(q) {
                assert_eq!(cell_at(&s, map, q), Some((i, j)));
            }
        }
        assert_eq!(cell_at(&s, map, pos2(100.0, 250.0)), Some((0, 0)));
        assert_eq!(cell_at(&s, map, pos2(500.0, 50.0)), Some((4, 4)));
        assert_eq!(cell_at(&s, map, pos2(99.0, 100.0)), None);
        // y grows upwards on the map
        assert_eq!(cell_at(&s, map, pos2(300.0, 70.0)), Some((2, 4)));
    }

    #[test]
    fn a_coarse_pass_fills_the_map_and_the_markers_sit_on_their_cells() {
        let s = spec(40);
        let control = Control::default();
        let mut first = None;
        compute(&s, Shard::WHOLE, &control, &mut |r| {
            if first.is_none() {
                first = Some(r.clone());
            }
        });
        let r = first.unwrap();
        assert_eq!(r.computed(), passes(40, 40)[0].len());
        assert!(r.computed() < s.cells());
        let f = field(&r);
        // every point is drawn, each with its coarse neighbour's value
        assert!(f.values.iter().all(|v| v.is_finite()));
        assert_eq!(f.values[41], r.cell(0, 0).unwrap().value.unwrap());
        let shown = ShownMap {
            result: r,
            complete: false,
            seconds: None,
        };
        let layout = map_layout(Rect::from_min_size(pos2(10.0, 20.0), vec2(600.0, 400.0)));
        let params = DamperParams::default();
        let plot = map_plot(&shown, &layout, 1.0, true, 10);
        // the current design's marker is at the current p and C in engineering units, inside
        // the map, on the map's own transform
        let marker = current_marker(&s, &layout, 1.0, &params, true).unwrap();
        assert_eq!(marker.transform, plot.transform);
        let [x, y] = marker.series[1].points[0];
        assert!((x - 0.6).abs() < 1e-12 && y == 1.0, "{x} {y}");
        let px = plot.transform.to_pixel([x, y]).unwrap();
        let a = plot.transform.area;
        assert!(px[0] > a.left && px[0] < a.right() && px[1] > a.top && px[1] < a.bottom());
        // off the map's range: no marker (not one drawn over the colour bar)
        let off = DamperParams { p: 2e6, ..params };
        assert!(current_marker(&s, &layout, 1.0, &off, true).is_none());
        // the best unflagged cell marked on its cell, last; the best cell, where it is
        // another (a flagged one), before it
        let at = |k: usize| {
            let (i, j) = s.position(k);
            s.point_ui(i, j)
        };
        let (clean, _) = shown.result.best(true).unwrap();
        let (best, _) = shown.result.best(false).unwrap();
        assert_eq!(plot.overlay.last().unwrap().points[0], at(clean));
        assert_eq!(plot.overlay.len(), if best == clean { 2 } else { 4 });
        assert_eq!(plot.overlay[0].points[0], at(best));
        // the map area is the layout's, relative to the callback's rect
        assert_eq!((a.left, a.top), (f64::from(LEFT), f64::from(TOP)));
        // ticks are in 10⁵ N/m²: p from 0.05 to 10
        assert_eq!((plot.transform.x.min, plot.transform.x.max), (0.05, 10.0));
    }
}
