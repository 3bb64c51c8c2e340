//! The Engine view (the central tab beside Resonance and Design): the design as a
//! torsional-vibration report shows it. Above, the last run-up's time signal, φ1 over φst
//! against time, every sample reduced to its min and max a pixel column on the GPU
//! ([`crate::render::signal`]), with the order-tracked amplitude over it. Below, the Campbell
//! diagram of the design under the engine's orders (each order's line, the resonance as it
//! moves with the orders' torques, the crossings, the plot's speeds shaded as the running
//! range; [`crate::study::campbell`]) and the order map of its steady state under all orders at
//! once (speed across, the orders down, colour each order's a1; the engine-orders solve of
//! [`super::orders`]). The Campbell diagram and the orders are solved on workers while the
//! view is open and the design has moved on; the run-up is started from the panel or here.
//!
//! The pictures' plots are built here for the explorer and the command line alike (`campbell
//! --format png`, `runup --format png`, `render --view`).

use egui::{Align2, FontId, Pos2, Rect, RichText, Ui, Vec2};
use std::sync::Arc;

use super::Explorer;
use super::status::Status;
use super::task::{Poll, Task, repaint_of};
use super::views::{self, color32};
use crate::format::{short, sig};
use crate::model::DamperParams;
use crate::model::grid::GammaGrid;
use crate::model::solver::SolverSpec;
use crate::render::{
    Area, Axis, Band, MapField, MapPlot, Plot, PlotArea, PlotTransform, Rgba, Series, SignalPlot,
};
use crate::study::campbell::{Crossing, crossings};

/// The Engine view's three pictures (each alone: `render --view`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pane {
    RunUp,
    Campbell,
    Orders,
}

impl Pane {
    pub fn parse(s: &str) -> Option<Pane> {
        match s {
            "runup" => Some(Pane::RunUp),
            "campbell" => Some(Pane::Campbell),
            "orders" => Some(Pane::Orders),
            _ => None,
        }
    }
}

/// The Campbell diagram's marks: the resonance band, the running range, the crossings.
const RESONANCE: Rgba = Rgba::new(0.93, 0.55, 0.1, 0.35);
const RUNNING: Rgba = Rgba::new(0.5, 0.5, 0.5, 0.18);
const CROSSING: Rgba = Rgba::new(0.85, 0.1, 0.1, 1.0);

/// Where an order's line ends: the order, the speed and frequency there, its colour, and
/// whether it ends on the plot's top edge (else its right edge).
pub type CampbellEnd = (f64, f64, f64, Rgba, bool);

/// A Campbell diagram's plot and where each order's line ends (for its name).
pub struct CampbellPlot {
    pub plot: Plot,
    pub ends: Vec<CampbellEnd>,
}

/// The Campbell diagram over speeds `speed` \[rpm\] in `area`: each order's line f = N n / 60, the
/// band of frequencies the resonance takes at the orders' torques, each crossing marked where
/// its numbers put it, and the running range shaded.
pub fn campbell_plot(
    orders: &[(f64, Result<Crossing, String>)],
    speed: (f64, f64),
    running: Option<(f64, f64)>,
    area: PlotArea,
) -> CampbellPlot {
    let crossings: Vec<&Crossing> = orders.iter().filter_map(|(_, c)| c.as_ref().ok()).collect();
    let (lo_hz, hi_hz) = crossings
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), c| {
            (a.min(c.hz), b.max(c.hz))
        });
    let (n0, n1) = speed;
    // room above the highest resonance for the orders to rise through it
    let top = if hi_hz.is_finite() {
        1.6 * hi_hz
    } else {
        orders
            .iter()
            .map(|(n, _)| n * n1 / 60.0)
            .fold(1.0, f64::max)
    };
    let mut plot = Plot::new(PlotTransform::new(
        Axis::linear(n0, n1),
        Axis::linear(0.0, top),
        area,
    ));
    if let Some((a, b)) = running {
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
    for (i, &(order, _)) in orders.iter().enumerate() {
        // the line up to the plot's edge, right or top
        let f_end = (order * n1 / 60.0).min(top);
        let n_end = 60.0 * f_end / order;
        let (_, c) = super::resonance::curve_colors(i, false);
        let from = [n0, order * n0 / 60.0];
        plot.series
            .push(Series::line(vec![from, [n_end, f_end]], c, 1.6));
        ends.push((order, n_end, f_end, c, f_end >= top));
    }
    let marks: Vec<[f64; 2]> = crossings.iter().map(|c| [c.rpm, c.hz]).collect();
    plot.series.push(Series::markers(marks, CROSSING, 5.0));
    CampbellPlot { plot, ends }
}

/// Each order's crossing as a short line: speed, frequency, the response there (the a1 peak)
/// and whether it falls in `running`.
pub fn crossing_lines(
    orders: &[(f64, Result<Crossing, String>)],
    running: Option<(f64, f64)>,
) -> Vec<String> {
    orders
        .iter()
        .map(|(order, c)| match c {
            Ok(c) => format!(
                "order {}: {:.0} rpm, {:.1} Hz, a1 {}{}",
                short(*order),
                c.rpm,
                c.hz,
                sig(c.a1, 3),
                match running {
                    Some((a, b)) if (a..=b).contains(&c.rpm) => " (running)",
                    Some(_) => " (outside the running range)",
                    None => "",
                }
            ),
            Err(why) => format!("order {}: no crossing ({why})", short(*order)),
        })
        .collect()
}

/// Columns an order map's rows are resampled to, across the speed range.
const COLUMNS: usize = 480;
/// Rows of the field an order's band holds: the map pipeline blends between neighbouring rows,
/// so an order is drawn as a band of equal rows and only its edges blend.
pub const BAND_ROWS: usize = 16;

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

/// The order map of `rows` (speed \[rpm\], each order's a1) in `area`: speed across, the orders
/// down in bands of [`BAND_ROWS`] field rows, a log colour scale where the amplitudes span
/// decades; `None` where the rows span no speed.
pub fn order_map_plot(rows: &[(f64, Vec<f64>)], orders: usize, area: PlotArea) -> Option<MapPlot> {
    if rows.len() < 2 || orders == 0 {
        return None;
    }
    let (lo, hi, values) = resample(rows, orders);
    if hi <= lo || !(hi - lo).is_finite() {
        return None;
    }
    let ny = orders * BAND_ROWS;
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
    Some(plot)
}

/// The field row in the middle of order `j`'s band: where its name goes.
pub fn order_band_middle(j: usize) -> f64 {
    (j * BAND_ROWS) as f64 + 0.5 * (BAND_ROWS - 1) as f64
}

/// What a Campbell diagram is of: the design, the band its resonance is sought in and the
/// solver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CampbellKey {
    pub params: DamperParams,
    pub grid: GammaGrid,
    pub solver: SolverSpec,
}

/// A finished Campbell diagram: each order's crossing, or why it has none.
#[derive(Clone, Debug, PartialEq)]
pub struct CampbellShown {
    pub key: CampbellKey,
    pub orders: Vec<(f64, Result<Crossing, String>)>,
}

/// Solves `key` on this thread: each of the engine's orders at its torque (M0 the first's, the
/// others in the file's proportions).
pub fn solve_campbell(key: CampbellKey) -> Result<CampbellShown, String> {
    let (_, orders) = super::orders::engine()?;
    let m0 = key.params.m0;
    let pairs: Vec<(f64, f64)> = orders
        .as_slice()
        .iter()
        .map(|o| (o.order, m0 * o.amplitude))
        .collect();
    let found =
        crossings(&key.params, &pairs, &key.grid, &key.solver).map_err(|e| e.to_string())?;
    Ok(CampbellShown {
        key,
        orders: pairs.iter().map(|p| p.0).zip(found).collect(),
    })
}

/// The Engine view's own state: its Campbell diagram's job and result, and the pictures last
/// built (rebuilt only when what they show changes).
#[derive(Default)]
pub struct EnginePanel {
    job: Option<(CampbellKey, Task<Result<CampbellShown, String>>)>,
    campbell: Option<CampbellShown>,
    /// Why the last Campbell diagram failed, for its design.
    failed: Option<(CampbellKey, String)>,
    /// Draws only this pane, filling the view (`render --view`).
    pub only: Option<Pane>,
    signal: Option<(u64, Arc<SignalPlot>)>,
    /// The Campbell plot and where its orders' lines end.
    campbell_plot: Option<(u64, Arc<Plot>, Vec<CampbellEnd>)>,
    /// The order map, or `None` where the solve has no speeds to map.
    map: Option<(u64, Option<Arc<MapPlot>>)>,
    /// Counts the changes of `campbell`: the Campbell plot is rebuilt when it moves.
    generation: u64,
}

impl EnginePanel {
    /// Shows `shown` from now on.
    pub fn adopt(&mut self, shown: Option<CampbellShown>) {
        self.campbell = shown;
        self.generation += 1;
    }
}

/// The run-up's time signal as the Engine view draws it, in `size` pixels: φ1 over φst against
/// the time since the ramp began, and (where no mean torque makes the twist drift) ± the
/// order-tracked a1 over it.
pub fn signal_plot(shown: &super::runup::RunUpShown, size: [f64; 2], dark: bool) -> SignalPlot {
    let s = &shown.signal;
    let (t0, t1) = s.time_range().unwrap_or((0.0, 1.0));
    let (lo, hi) = s.value_range().unwrap_or((-1.0, 1.0));
    let reach = lo.abs().max(hi.abs()).max(1e-12) * 1.08;
    let (y0, y1) = if lo < 0.0 && hi > 0.0 {
        (-reach, reach)
    } else {
        let pad = 0.05 * (hi - lo).max(1e-12);
        (lo - pad, hi + pad)
    };
    let area = PlotArea::new(0.0, 0.0, size[0], size[1]);
    let mut plot = Plot::new(PlotTransform::new(
        Axis::linear(t0, t1.max(t0 + 1e-9)),
        Axis::linear(y0, y1),
        area,
    ));
    plot.grid = Some(crate::render::GridStyle::default());
    let (c, tracked) = super::resonance::curve_colors(0, false);
    if shown.key.params.mm == 0.0 {
        for sign in [1.0, -1.0] {
            let pts = shown.rows.iter().map(|r| [r.time, sign * r.a1]).collect();
            plot.series.push(Series::line(pts, tracked, 2.0));
        }
    }
    let signal_colour = if dark { c.with_alpha(0.85) } else { c };
    SignalPlot {
        plot,
        signal: s.clone(),
        color: signal_colour,
    }
}

impl Explorer {
    /// The Campbell diagram the current design calls for, or why there is none.
    fn campbell_key(&self) -> Result<CampbellKey, String> {
        let curve = self
            .solves
            .curves()
            .first()
            .ok_or("no curve to draw it for")?;
        Ok(CampbellKey {
            params: curve.params,
            grid: self.state.grid().map_err(|e| e.to_string())?,
            solver: self.state.solver.spec(),
        })
    }

    /// Adopts a finished Campbell diagram and starts the next where the design moved on (not
    /// while a slider is dragged); offscreen, solves it in the frame.
    pub(super) fn poll_engine(&mut self, ctx: &egui::Context) {
        if let Some((key, task)) = &mut self.engine.job {
            let done = match task.poll() {
                Poll::Running => return,
                Poll::Done(r) => r,
                Poll::Lost => Err("the solve stopped without a result".into()),
            };
            let key = *key;
            self.engine.job = None;
            self.adopt_campbell(key, done);
        }
        if self.design.tab != super::design::CentralTab::Engine || self.dragging {
            return;
        }
        let Ok(key) = self.campbell_key() else {
            return;
        };
        let current = self.engine.campbell.as_ref().is_some_and(|c| c.key == key)
            || self.engine.failed.as_ref().is_some_and(|f| f.0 == key);
        if current {
            return;
        }
        if self.synchronous {
            self.adopt_campbell(key, solve_campbell(key));
            return;
        }
        match Task::spawn("Campbell diagram", repaint_of(ctx), move |_| {
            solve_campbell(key)
        }) {
            Ok(task) => self.engine.job = Some((key, task)),
            Err(e) => self.status = Some(Status::Error(format!("Campbell diagram: {e}"))),
        }
    }

    /// Shows a finished Campbell diagram of `key`, or says why it failed (not tried again for
    /// that design).
    fn adopt_campbell(&mut self, key: CampbellKey, result: Result<CampbellShown, String>) {
        match result {
            Ok(shown) => self.engine.adopt(Some(shown)),
            Err(e) => {
                self.status = Some(Status::Error(format!("Campbell diagram: {e}")));
                self.engine.failed = Some((key, e));
            }
        }
    }

    /// The last finished Campbell diagram, where it is of the current design.
    pub fn campbell_shown(&self) -> Option<&CampbellShown> {
        let c = self.engine.campbell.as_ref()?;
        (Ok(c.key) == self.campbell_key()).then_some(c)
    }

    /// The Engine view: the run-up's signal above, the Campbell diagram and the order map
    /// below (or the one pane `engine.only` names, filling it).
    pub(super) fn engine_ui(&mut self, ui: &mut Ui) {
        let full = ui.available_size();
        match self.engine.only {
            Some(Pane::RunUp) => return self.runup_pane_ui(ui, full),
            Some(Pane::Campbell) => return self.campbell_pane_ui(ui, full),
            Some(Pane::Orders) => return self.orders_pane_ui(ui, full),
            None => {}
        }
        ui.horizontal(|ui| {
            ui.label(RichText::new("Engine").strong());
            ui.weak(
                "the design under the illustrative four-cylinder's orders (assets/engine-4cyl.toml), \
                 over the plot's speeds in the units' order",
            );
        });
        let top = (ui.available_height() * 0.48).max(120.0);
        self.runup_pane_ui(ui, Vec2::new(ui.available_width(), top));
        let h = (ui.available_height() - 4.0).max(120.0);
        let w = ui.available_width();
        let gap = ui.spacing().item_spacing.x;
        let (row, _) = ui.allocate_exact_size(Vec2::new(w, h), egui::Sense::hover());
        let half = 0.5 * (row.width() - gap);
        let left = Rect::from_min_size(row.min, Vec2::new(half, h));
        let right = Rect::from_min_size(row.min + Vec2::new(half + gap, 0.0), Vec2::new(half, h));
        for (r, pane) in [(left, Pane::Campbell), (right, Pane::Orders)] {
            let mut c = ui.new_child(
                egui::UiBuilder::new()
                    .max_rect(r)
                    .layout(egui::Layout::top_down(egui::Align::Min)),
            );
            c.set_clip_rect(r.intersect(ui.clip_rect()));
            match pane {
                Pane::Campbell => self.campbell_pane_ui(&mut c, r.size()),
                _ => self.orders_pane_ui(&mut c, r.size()),
            }
        }
    }

    /// A pane's message where it has nothing to draw yet.
    fn pane_note_ui(ui: &mut Ui, size: Vec2, text: &str) {
        let (rect, _) = ui.allocate_exact_size(size, egui::Sense::hover());
        ui.painter().text(
            rect.center(),
            Align2::CENTER_CENTER,
            text,
            FontId::proportional(13.0),
            ui.visuals().weak_text_color(),
        );
    }

    fn runup_pane_ui(&mut self, ui: &mut Ui, size: Vec2) {
        let top = ui.cursor().top();
        // what the header says, from the run shown (borrowed, not copied: it holds every sample)
        let header = self.runup_shown().map(|s| {
            let spec = &s.key.spec;
            let (held, given) = (s.signal.len(), s.signal.given());
            let samples = if given > held {
                format!("{held} of its {given} samples, each block's min and max")
            } else {
                format!("{held} samples")
            };
            format!(
                "{} at {} rpm/s, order {} · {samples} (simulation), min and max a pixel column · \
                 ± the order-tracked a1",
                s.what(),
                sig(spec.rate, 3),
                short(spec.order),
            )
        });
        let drawable = self.runup_shown().is_some_and(|s| !s.signal.is_empty());
        ui.horizontal(|ui| {
            ui.label(RichText::new("Run-up: the time signal").strong());
            match header {
                Some(text) => {
                    ui.add(egui::Label::new(RichText::new(text).weak()).truncate());
                }
                None if self.runup_busy() => {
                    ui.spinner();
                    ui.weak("running up…");
                }
                None => {
                    if ui
                        .button("Run up")
                        .on_hover_text("simulate the run-up the panel's Run-up sets, on a worker")
                        .clicked()
                    {
                        self.start_runup(ui.ctx());
                    }
                }
            }
        });
        let used = ui.cursor().top() - top;
        let size = Vec2::new(size.x, (size.y - used).max(60.0));
        if !drawable {
            let note = "no run-up yet: Run up (here, or the panel's Run-up) simulates the design \
                        through the plot's speeds";
            return Self::pane_note_ui(ui, size, note);
        }
        let (rect, resp) = views::allocate_plot(ui, size);
        let px = views::area_px(ui, rect);
        let dark = self.state.dark;
        let key = views::key_of((
            self.runup.generation(),
            px[0].to_bits(),
            px[1].to_bits(),
            dark,
        ));
        if self.engine.signal.as_ref().is_none_or(|(k, _)| *k != key)
            && let Some(shown) = self.runup_shown()
        {
            let p = Arc::new(signal_plot(shown, px, dark));
            self.engine.signal = Some((key, p));
        }
        let (Some((_, plot)), Some(shown)) = (&self.engine.signal, self.runup_shown()) else {
            return;
        };
        let t = plot.plot.transform;
        super::gpu::paint(
            ui,
            ui.scope_id().with("runup-signal"),
            rect,
            super::gpu::Content::Signal(plot.clone()),
            Some(key),
        );
        views::axes(ui, rect, &t, "time since the ramp began [s]", "φ1/φst");
        // the engine speed over the time axis's major ticks
        let ppp = f64::from(ui.ctx().pixels_per_point());
        let inside = |x: f64| x > 30.0 * ppp && x < t.area.width - 30.0 * ppp;
        for (tick, x) in t
            .x_ticks(7)
            .into_iter()
            .filter(|(t, x)| t.major && inside(*x))
        {
            let Some(row) = nearest_row(&shown.rows, tick.value) else {
                continue;
            };
            ui.painter().text(
                Pos2::new(rect.left() + (x / ppp) as f32, rect.top() + 2.0),
                Align2::CENTER_TOP,
                format!("{} rpm", sig(row.rpm, 3)),
                FontId::proportional(11.0),
                ui.visuals().weak_text_color(),
            );
        }
        if let Some(pos) = resp.hover_pos().filter(|p| rect.contains(*p)) {
            let col = f64::from(pos.x - rect.left()) * ppp;
            let dt = (t.x.max - t.x.min) / t.area.width.max(1.0);
            let ta = t.x.min + col.floor() * dt;
            let mut text = format!("t = {} s", sig(ta, 4));
            if let Some((lo, hi)) = shown.signal.range_between(ta, ta + dt) {
                text += &format!(
                    ": φ1/φst from {} to {} in this pixel column (simulation)",
                    sig(lo, 3),
                    sig(hi, 3)
                );
            }
            if let Some(row) = nearest_row(&shown.rows, ta) {
                text += &format!(
                    "\n{:.0} rpm: order-tracked a1 = {}, a2 = {}",
                    row.rpm,
                    sig(row.a1, 4),
                    sig(row.a2, 4)
                );
            }
            resp.on_hover_text_at_pointer(text);
        }
    }

    fn campbell_pane_ui(&mut self, ui: &mut Ui, size: Vec2) {
        let top = ui.cursor().top();
        let speeds = self
            .plot_speeds()
            .ok()
            .map(|(_, lo, hi)| (lo.min(hi), lo.max(hi)));
        ui.label(RichText::new("Campbell diagram").strong())
            .on_hover_text(
                "each order's excitation frequency against engine speed, the damper's resonance \
                 (the a1 peak at each order's torque, by the panel's solver; amber: the band it \
                 moves through), each crossing marked, the plot's speeds shaded as the running \
                 range",
            );
        if let Some(c) = self.campbell_shown() {
            let lines = crossing_lines(&c.orders, speeds).join(" · ");
            ui.add(egui::Label::new(RichText::new(lines).weak().small()).wrap());
        }
        let used = ui.cursor().top() - top;
        let size = Vec2::new(size.x, (size.y - used).max(60.0));
        if self.campbell_shown().is_none() {
            let note = match (&self.engine.failed, self.campbell_key()) {
                (Some((k, e)), Ok(now)) if *k == now => format!("no Campbell diagram: {e}"),
                _ => "solving each order's resonance…".into(),
            };
            return Self::pane_note_ui(ui, size, &note);
        }
        let (rect, resp) = views::allocate_plot(ui, size);
        let px = views::area_px(ui, rect);
        let key = views::key_of((
            self.engine.generation,
            speeds.map(|(a, b)| (a.to_bits(), b.to_bits())),
            px[0].to_bits(),
            px[1].to_bits(),
        ));
        if self
            .engine
            .campbell_plot
            .as_ref()
            .is_none_or(|(k, ..)| *k != key)
            && let Some(c) = self.campbell_shown()
        {
            let last = c
                .orders
                .iter()
                .filter_map(|(_, c)| c.as_ref().ok().map(|c| c.rpm))
                .chain(speeds.map(|s| s.1))
                .fold(0.0, f64::max);
            let speed = (0.0, if last > 0.0 { 1.15 * last } else { 6000.0 });
            let area = PlotArea::new(0.0, 0.0, px[0], px[1]);
            let cp = campbell_plot(&c.orders, speed, speeds, area);
            self.engine.campbell_plot = Some((key, Arc::new(cp.plot), cp.ends));
        }
        let Some((_, plot, ends)) = &self.engine.campbell_plot else {
            return;
        };
        let t = plot.transform;
        views::paint_plot(
            ui,
            ui.scope_id().with("campbell"),
            rect,
            plot.clone(),
            Some(key),
        );
        views::axes(ui, rect, &t, "engine speed [rpm]", "f [Hz]");
        let ppp = f64::from(ui.ctx().pixels_per_point());
        for &(order, n, f, colour, at_top) in ends {
            let Some([x, y]) = t.to_pixel([n, f]) else {
                continue;
            };
            let at = Pos2::new(
                rect.left() + (x / ppp) as f32 - 2.0,
                rect.top() + (y / ppp) as f32 + 2.0,
            );
            let align = if at_top {
                Align2::RIGHT_TOP
            } else {
                Align2::RIGHT_BOTTOM
            };
            let font = FontId::proportional(12.0);
            let name = format!("{}×", short(order));
            ui.painter().text(at, align, name, font, color32(colour));
        }
        if let Some(pos) = resp.hover_pos().filter(|p| rect.contains(*p)) {
            let fx = f64::from((pos.x - rect.left()) / rect.width().max(1.0));
            let n = t.x.min + fx * (t.x.max - t.x.min);
            let parts: Vec<String> = ends
                .iter()
                .map(|(order, ..)| format!("{}× {:.1} Hz", short(*order), order * n / 60.0))
                .collect();
            resp.on_hover_text_at_pointer(format!("{n:.0} rpm: {}", parts.join(", ")));
        }
    }

    fn orders_pane_ui(&mut self, ui: &mut Ui, size: Vec2) {
        let top = ui.cursor().top();
        ui.label(RichText::new("Order map").strong()).on_hover_text(
            "the design's steady state under all the engine's orders at once (multi-harmonic \
                 balance on the orders' base): speed across, each order's a1 = A1/φst in colour",
        );
        let used = ui.cursor().top() - top;
        let size = Vec2::new(size.x, (size.y - used).max(60.0));
        if self.orders_solved().is_none() {
            return Self::pane_note_ui(ui, size, "solving the steady state under every order…");
        }
        let (outer, resp) = ui.allocate_exact_size(size, egui::Sense::hover());
        // the orders' names left, the colour bar and its ticks right, the speeds below
        let map_rect = Rect::from_min_max(
            outer.min + Vec2::new(62.0, 4.0),
            outer.max - Vec2::new(74.0, 38.0),
        );
        let bar_rect = Rect::from_min_max(
            Pos2::new(map_rect.right() + 10.0, map_rect.top()),
            Pos2::new(map_rect.right() + 24.0, map_rect.bottom()),
        );
        let ppp = ui.ctx().pixels_per_point();
        let in_px = |r: Rect| {
            let origin = (outer.min.to_vec2() * ppp).round();
            let min = r.min.to_vec2() * ppp - origin;
            PlotArea::new(
                f64::from(min.x),
                f64::from(min.y),
                f64::from(r.width() * ppp),
                f64::from(r.height() * ppp),
            )
        };
        let key = views::key_of((
            self.orders.generation(),
            outer.width().to_bits(),
            outer.height().to_bits(),
            ppp.to_bits(),
        ));
        if self.engine.map.as_ref().is_none_or(|(k, _)| *k != key)
            && let Some(o) = self.orders_solved()
        {
            let map =
                order_map_plot(&order_rows(o), o.orders.len(), in_px(map_rect)).map(|mut m| {
                    m.colorbar = Some(in_px(bar_rect));
                    m.frame = None;
                    Arc::new(m)
                });
            self.engine.map = Some((key, map));
        }
        let (Some((_, Some(plot))), Some(o)) = (&self.engine.map, self.orders_solved()) else {
            return Self::pane_note_ui(ui, size, "the steady state has no speeds to map");
        };
        super::design_gpu::paint_map(
            ui,
            ui.scope_id().with("order-map"),
            outer,
            plot.clone(),
            key,
        );
        let painter = ui.painter();
        let ink = ui.visuals().text_color();
        let weak = ui.visuals().weak_text_color();
        let small = FontId::proportional(11.0);
        let stroke = egui::Stroke::new(1.0, weak);
        painter.rect_stroke(map_rect, 0.0, stroke, egui::StrokeKind::Outside);
        let x_at = |x: f64| outer.left() + x as f32 / ppp;
        let y_at = |y: f64| outer.top() + y as f32 / ppp;
        for (tick, x) in plot.x_ticks() {
            if tick.major && !tick.label.is_empty() {
                let at = Pos2::new(x_at(x), map_rect.bottom() + 4.0);
                painter.text(at, Align2::CENTER_TOP, &tick.label, small.clone(), ink);
            }
        }
        for (j, order) in o.orders.iter().enumerate() {
            if let Some(y) = plot.transform.y_to_pixel(order_band_middle(j)) {
                let at = Pos2::new(map_rect.left() - 6.0, y_at(y));
                let name = format!("order {}", short(*order));
                painter.text(at, Align2::RIGHT_CENTER, name, small.clone(), ink);
            }
        }
        for (tick, y) in plot.bar_ticks() {
            if tick.major && !tick.label.is_empty() {
                let at = Pos2::new(bar_rect.right() + 4.0, y_at(y));
                painter.text(at, Align2::LEFT_CENTER, &tick.label, small.clone(), ink);
            }
        }
        painter.text(
            Pos2::new(map_rect.center().x, map_rect.bottom() + 20.0),
            Align2::CENTER_TOP,
            "engine speed [rpm]; colour: each order's a1",
            FontId::proportional(13.0),
            ink,
        );
        if let Some(pos) = resp.hover_pos().filter(|q| map_rect.contains(*q)) {
            let fx = f64::from((pos.x - map_rect.left()) / map_rect.width().max(1.0));
            let t = &plot.transform;
            let n = t.x.min + fx * (t.x.max - t.x.min);
            let speed = o
                .speeds
                .iter()
                .filter(|s| s.state.is_some())
                .min_by(|a, b| (a.rpm - n).abs().total_cmp(&(b.rpm - n).abs()));
            if let Some(st) = speed.and_then(|s| s.state.as_ref().map(|st| (s.rpm, st))) {
                let parts: Vec<String> =
                    st.1.orders
                        .iter()
                        .map(|x| format!("{}× a1 = {}", short(x.order), sig(x.a1, 4)))
                        .collect();
                resp.on_hover_text_at_pointer(format!(
                    "{:.0} rpm (multi-harmonic balance, all orders at once): {}",
                    st.0,
                    parts.join(", ")
                ));
            }
        }
    }
}

/// Each speed with a steady state, and each order's a1 there.
fn order_rows(o: &super::orders::OrdersShown) -> Vec<(f64, Vec<f64>)> {
    o.speeds
        .iter()
        .filter_map(|s| {
            let st = s.state.as_ref()?;
            Some((s.rpm, st.orders.iter().map(|x| x.a1).collect()))
        })
        .collect()
}

/// The tracked row nearest time `t`.
fn nearest_row(
    rows: &[crate::model::time_domain::runup::Tracked],
    t: f64,
) -> Option<&crate::model::time_domain::runup::Tracked> {
    rows.iter()
        .min_by(|a, b| (a.time - t).abs().total_cmp(&(b.time - t).abs()))
}
