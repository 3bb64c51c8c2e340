//! The Tolerance section (side panel, under Run-up): a tolerance study of the Design view's
//! objective about the design the sliders set, under the scatter given by the ± beside the
//! sliders, on a worker thread. Its figures sharpen as the samples arrive: the percentiles, the
//! histogram (the 5, 50 and 95 % percentiles, the nominal value and the Design view's limit
//! marked), the Sobol' indices as bars (which scatter matters), and, once the samples are in,
//! the 5–95 % envelope of a1 and a2 shaded behind the resonance curves. All drawn by our
//! pipelines. Like the run-up it is a view of the current design: a change of the design, the
//! spreads or the objective hides it (and cancels a study under way).

use std::sync::{Arc, Mutex};

use egui::{FontId, RichText, Ui, Vec2};

use super::Explorer;
use super::design::show_value;
use super::status::{ERROR_COLOR, Status};
use super::task::{Poll, Repaint, Task, repaint_of};
use super::views;
use crate::format::short;
use crate::model::DamperParams;
use crate::model::grid::GammaGrid;
use crate::render::{Area, Axis, Plot, PlotArea, PlotTransform, Rgba, Series};
use crate::study::figures::Objective;
use crate::study::limits::Limit;
use crate::study::map::Shard;
use crate::study::objective::Study;
use crate::study::tolerance::stats::Proportion;
use crate::study::tolerance::{
    self, Envelope, FigureSummary, Sampling, Spread, ToleranceResult, ToleranceSpec, stats,
};

/// The sample counts offered.
pub const SAMPLE_CHOICES: [usize; 3] = [64, 256, 1024];
/// Resonance curves of the envelope: the first samples' sweeps.
pub const ENVELOPE_CURVES: usize = 16;
/// Points of each envelope curve, at most.
const ENVELOPE_POINTS: usize = 200;

/// What a study is of.
#[derive(Clone, Debug, PartialEq)]
pub struct ToleranceKey {
    /// The design under the Design view's friction law (its figures').
    pub params: DamperParams,
    /// The design as the curves show it (the envelope's).
    pub curve_params: DamperParams,
    pub spreads: Vec<Spread>,
    pub study: Study,
    pub limit: Option<Limit>,
    pub samples: usize,
    pub indices: bool,
    pub grid: GammaGrid,
}

/// A study as far as it has come, with its figures (summarised once, not every frame).
#[derive(Clone, Debug)]
pub struct ToleranceShown {
    pub key: ToleranceKey,
    pub result: ToleranceResult,
    pub figure: FigureSummary,
    pub limits: Vec<(Limit, Proportion)>,
    /// How many samples carry each flag of the objective.
    pub flagged: Vec<(&'static str, usize)>,
    pub envelope: Option<Envelope>,
}

impl ToleranceShown {
    fn new(key: ToleranceKey, result: ToleranceResult, envelope: Option<Envelope>) -> Self {
        ToleranceShown {
            figure: result.figure(0),
            limits: result.limits(),
            flagged: result.flag_counts(0),
            key,
            result,
            envelope,
        }
    }
}

/// The section's controls, its job and what it shows.
pub struct TolerancePanel {
    pub samples: usize,
    pub indices: bool,
    job: Option<Job>,
    shown: Option<Arc<ToleranceShown>>,
    /// Counts the changes of `shown` (the plots are rebuilt when it moves).
    generation: u64,
    /// Moves only when the envelope shown changes (a batch's partial result carries none), so
    /// the resonance plot under it is not rebuilt at every batch.
    envelope_generation: u64,
    robust_job: Option<RobustJob>,
    robust: Option<RobustShown>,
    /// Whether `shown` and `robust` are of the current inputs: decided once a frame, when the
    /// jobs are polled, not by every reader.
    current: bool,
    robust_current: bool,
    /// The section's plots, built when their key moves.
    plots: [Option<(u64, Arc<Plot>)>; 2],
}

impl Default for TolerancePanel {
    fn default() -> Self {
        TolerancePanel {
            samples: SAMPLE_CHOICES[0],
            indices: true,
            job: None,
            shown: None,
            generation: 0,
            envelope_generation: 0,
            robust_job: None,
            robust: None,
            current: false,
            robust_current: false,
            plots: [None, None],
        }
    }
}

impl TolerancePanel {
    pub fn generation(&self) -> u64 {
        self.generation
    }

    pub fn envelope_generation(&self) -> u64 {
        self.envelope_generation
    }

    /// Plot `i` of the section, built again only where its key moved.
    fn plot(&mut self, i: usize, key: u64, build: impl FnOnce() -> Plot) -> Arc<Plot> {
        match &self.plots[i] {
            Some((k, p)) if *k == key => p.clone(),
            _ => {
                let p = Arc::new(build());
                self.plots[i] = Some((key, p.clone()));
                p
            }
        }
    }

    fn show(&mut self, s: Option<Arc<ToleranceShown>>) {
        let envelope =
            |s: &Option<Arc<ToleranceShown>>| s.as_ref().is_some_and(|s| s.envelope.is_some());
        if envelope(&self.shown) || envelope(&s) {
            self.envelope_generation += 1;
        }
        self.shown = s;
        self.generation += 1;
    }
}

/// The samples and the envelope (or why there is none), or `None` where it was cancelled.
type Finished = Option<(ToleranceResult, Result<Envelope, String>)>;

struct Job {
    key: ToleranceKey,
    total: usize,
    /// The samples solved so far, as the study hands them over.
    partial: Arc<Mutex<Option<ToleranceResult>>>,
    task: Task<Finished>,
}

impl Job {
    fn start(key: ToleranceKey, repaint: Repaint) -> Result<Job, String> {
        let spec = ToleranceSpec::new(
            key.params,
            key.spreads.clone(),
            vec![key.study],
            key.limit.into_iter().collect(),
            key.samples,
            Sampling::Sobol,
            tolerance::DEFAULT_SEED,
            key.indices,
        )
        .map_err(|e| e.to_string())?;
        let partial = Arc::new(Mutex::new(None));
        let total = spec.rows();
        let envelope_spec = spec.about(key.curve_params).map_err(|e| e.to_string())?;
        let (slot, grid) = (partial.clone(), key.grid);
        let task = Task::spawn("tolerance study", repaint, move |c| {
            // each batch wakes the window with what it solved; the count alone need not
            c.report_every(usize::MAX);
            let publish = |r: &ToleranceResult| {
                if let Ok(mut s) = slot.lock() {
                    *s = Some(r.clone());
                }
                c.report();
            };
            let result = tolerance::compute(&spec, Shard::WHOLE, c, &mut |r| publish(r))?;
            // every sample shown while the envelope is solved
            publish(&result);
            let envelope = tolerance::envelope(&envelope_spec, ENVELOPE_CURVES, &grid, c)?;
            Some((result, envelope.map_err(|e| e.to_string())))
        })?;
        Ok(Job {
            key,
            total,
            partial,
            task,
        })
    }

    fn progress(&self) -> f32 {
        (self.task.done() as f32 / self.total.max(1) as f32).min(1.0)
    }
}

impl Explorer {
    /// The study the section asks for, or why there is none.
    fn tolerance_key(&self) -> Result<ToleranceKey, String> {
        let spreads = self.state.spreads().map_err(|e| e.to_string())?;
        if spreads.is_empty() {
            return Err("no scatter yet: give a parameter one with ± beside its slider".into());
        }
        let set = &self.design.settings;
        let study = Study::new(set.objective, set.band(), self.state.solver.spec())
            .map_err(|e| e.to_string())?;
        let grid = self
            .state
            .grid()
            .map_err(|e| e.to_string())?
            .thinned(ENVELOPE_POINTS);
        let curve_params = self.state.params;
        Ok(ToleranceKey {
            params: DamperParams {
                backbone: set.backbone.unwrap_or(curve_params.backbone),
                ..curve_params
            },
            curve_params,
            spreads,
            study,
            limit: set.limit,
            samples: self.tolerance.samples,
            indices: self.tolerance.indices,
            grid,
        })
    }

    fn start_tolerance(&mut self, ctx: egui::Context) {
        match self
            .tolerance_key()
            .and_then(|k| Job::start(k, repaint_of(&ctx)))
        {
            Ok(job) => {
                self.tolerance.job = Some(job);
                self.tolerance.show(None);
            }
            Err(e) => self.status = Some(Status::Error(format!("tolerance: {e}"))),
        }
    }

    /// Adopts what the worker has; cancels a study whose inputs changed; decides whether
    /// what is shown is of the current inputs.
    pub(super) fn poll_tolerance(&mut self) {
        let key = self.tolerance_key().ok();
        self.adopt_tolerance(key.as_ref());
        self.tolerance.current = match (&self.tolerance.shown, &key) {
            (Some(shown), Some(k)) => shown.key == *k,
            _ => false,
        };
    }

    fn adopt_tolerance(&mut self, current: Option<&ToleranceKey>) {
        let Some(job) = &mut self.tolerance.job else {
            return;
        };
        if current.is_some_and(|k| *k != job.key) {
            self.tolerance.job = None;
            self.status = Some(Status::Info(
                "tolerance study cancelled: the design, its scatter or the objective changed"
                    .into(),
            ));
            return;
        }
        let key = job.key.clone();
        let finished = match job.task.poll() {
            Poll::Running => {
                let partial = job.partial.lock().ok().and_then(|mut p| p.take());
                if let Some(result) = partial {
                    let shown = ToleranceShown::new(key, result, None);
                    self.tolerance.show(Some(Arc::new(shown)));
                }
                return;
            }
            Poll::Done(None) => {
                self.tolerance.job = None;
                return;
            }
            Poll::Done(Some(f)) => Ok(f),
            Poll::Lost => Err("the study stopped without a result".to_string()),
        };
        self.tolerance.job = None;
        match finished {
            Ok((result, envelope)) => {
                let mut line = String::new();
                let envelope = envelope
                    .map_err(|why| line = format!("; no envelope: {why}"))
                    .ok();
                let shown = ToleranceShown::new(key, result, envelope);
                self.status = Some(Status::Info(summary_line(&shown.figure) + &line));
                self.tolerance.show(Some(Arc::new(shown)));
            }
            Err(e) => self.status = Some(Status::Error(format!("tolerance: {e}"))),
        }
    }

    /// The study shown: the last one, while it is of the current design and settings.
    pub fn tolerance_shown(&self) -> Option<&ToleranceShown> {
        self.tolerance_shown_arc_ref().map(|s| &**s)
    }

    fn tolerance_shown_arc_ref(&self) -> Option<&Arc<ToleranceShown>> {
        self.tolerance
            .shown
            .as_ref()
            .filter(|_| self.tolerance.current)
    }

    /// The envelope the resonance plot shades.
    pub fn envelope_shown(&self) -> Option<&Envelope> {
        self.tolerance_shown()?.envelope.as_ref()
    }

    /// The section: the spreads, the sample count, Run (Cancel and progress while it runs),
    /// the figures, the histogram and the indices.
    pub(super) fn tolerance_ui(&mut self, ui: &mut Ui) {
        ui.separator();
        ui.label(RichText::new("Tolerance").strong()).on_hover_text(
            "the Design view's objective (under its friction law) for the design of the \
             sliders, sampled over the scatter set with ± beside them (scrambled Sobol' points, \
             each design solved by the Model's solver): its percentiles, histogram and \
             sensitivity indices; and the 5–95 % envelope of the curves shown, shaded behind them",
        );
        let spreads = self.state.spreads();
        match &spreads {
            Ok(s) if s.is_empty() => {
                ui.weak("give parameters a scatter with ± beside their sliders");
            }
            Ok(s) => {
                let text: Vec<String> = s.iter().map(Spread::text).collect();
                ui.label(text.join(", "));
            }
            Err(e) => {
                ui.colored_label(ERROR_COLOR, e.to_string());
            }
        }
        ui.horizontal(|ui| {
            egui::ComboBox::new("tolerance-samples", "samples")
                .width(64.0)
                .selected_text(self.tolerance.samples.to_string())
                .show_ui(ui, |ui| {
                    for n in SAMPLE_CHOICES {
                        ui.selectable_value(&mut self.tolerance.samples, n, n.to_string());
                    }
                });
            ui.checkbox(&mut self.tolerance.indices, "sensitivity")
                .on_hover_text(
                    "Sobol' indices too: samples × (keys + 2) designs (Saltelli's design)",
                );
        });
        ui.horizontal(|ui| {
            if let Some(job) = &self.tolerance.job {
                let p = job.progress();
                if ui.button("Cancel").clicked() {
                    self.tolerance.job = None;
                    self.status = Some(Status::Info("tolerance study cancelled".into()));
                } else {
                    ui.add(egui::ProgressBar::new(p).show_percentage());
                }
            } else {
                let ok = matches!(&spreads, Ok(s) if !s.is_empty());
                if ui
                    .add_enabled(ok, egui::Button::new("Run study"))
                    .on_hover_text("sample the scatter on a worker thread")
                    .clicked()
                {
                    self.start_tolerance(ui.ctx().clone());
                }
                if self.tolerance.shown.is_some() && ui.button("Clear").clicked() {
                    self.tolerance.show(None);
                }
            }
        });
        self.robust_ui(ui);
        let Some(shown) = self.tolerance_shown_arc_ref().cloned() else {
            return;
        };
        let fig = &shown.figure;
        let name = fig.study.objective.name();
        let Some(sum) = &fig.summary else {
            ui.weak(format!("{name}: no sample has an answer yet"));
            return;
        };
        let solver = fig.study.solver.resolve(&shown.key.params).legend();
        ui.label(format!(
            "{name} ({solver}, {} of {} samples): {}; σ {}{}",
            fig.solved,
            shown.result.spec.samples,
            percentiles_text(fig.study.objective, sum),
            show_value(fig.study.objective, sum.std),
            fig.nominal
                .map(|v| format!("; nominal {}", show_value(fig.study.objective, v)))
                .unwrap_or_default()
        ));
        if !shown.flagged.is_empty() {
            let list: Vec<String> = shown
                .flagged
                .iter()
                .map(|(name, n)| format!("{name} {n}"))
                .collect();
            ui.weak(format!("flagged samples: {}", list.join(", ")))
                .on_hover_text("`damper-explorer objectives` says what each flag means");
        }
        for (l, p) in &shown.limits {
            if p.of > 0 {
                ui.label(format!(
                    "breaks {}: {:.1} % of the designs (95 %: {:.1}–{:.1} %)",
                    l.text(),
                    100.0 * p.p,
                    100.0 * p.lo,
                    100.0 * p.hi
                ));
            }
        }
        let dark = self.state.dark;
        let width = ui.available_width();
        let (rect, _) = views::allocate_plot(ui, Vec2::new(width, 130.0));
        let size = views::area_px(ui, rect);
        let limit = shown
            .key
            .limit
            .filter(|l| l.objective == fig.study.objective);
        let generation = self.tolerance.generation;
        let key = plot_key(generation, size, dark, 1);
        let plot = self.tolerance.plot(0, key, || {
            histogram_plot(sum, fig.nominal, limit.map(|l| l.bound), size, dark)
        });
        let t = plot.transform;
        views::paint_plot(
            ui,
            ui.scope_id().with("tolerance-hist"),
            rect,
            plot,
            Some(key),
        );
        views::axes(
            ui,
            rect,
            &t,
            &crate::app::design_view::objective_title(fig.study.objective.info()),
            "designs",
        );
        if shown.key.indices && !fig.indices.is_empty() {
            ui.add_space(4.0);
            ui.label("Sobol' indices (bar: total; inner: first order; line: 95 %)");
            let n = fig.indices.len();
            let h = 18.0 * n as f32 + 24.0;
            let (outer, _) = ui.allocate_exact_size(Vec2::new(width, h), egui::Sense::hover());
            let rect = egui::Rect::from_min_max(
                outer.min + Vec2::new(44.0, 2.0),
                outer.max - Vec2::new(8.0, 18.0),
            );
            let size = views::area_px(ui, rect);
            let key = plot_key(generation, size, dark, 2);
            let plot = self
                .tolerance
                .plot(1, key, || indices_plot(&fig.indices, size, dark));
            views::paint_plot(
                ui,
                ui.scope_id().with("tolerance-bars"),
                rect,
                plot,
                Some(key),
            );
            let painter = ui.painter();
            let text = ui.visuals().text_color();
            let font = FontId::proportional(11.0);
            let row = rect.height() / n as f32;
            for (i, s) in shown.key.spreads.iter().enumerate() {
                let y = rect.top() + row * (i as f32 + 0.5);
                painter.text(
                    egui::pos2(rect.left() - 6.0, y),
                    egui::Align2::RIGHT_CENTER,
                    s.key.info().symbol,
                    font.clone(),
                    text,
                );
            }
            for v in [0.0f32, 0.5, 1.0] {
                painter.text(
                    egui::pos2(rect.left() + v * rect.width(), rect.bottom() + 2.0),
                    egui::Align2::CENTER_TOP,
                    format!("{v}"),
                    font.clone(),
                    ui.visuals().weak_text_color(),
                );
            }
            painter.rect_stroke(
                rect,
                0.0,
                egui::Stroke::new(1.0, ui.visuals().weak_text_color()),
                egui::StrokeKind::Outside,
            );
        }
    }
}

/// "5 % 442 µJ, median 1.32 mJ, 95 % 1.47 mJ", as every view of a study writes it: with the
/// objective's unit, as its readouts show it.
pub fn percentiles_text(o: Objective, s: &stats::Summary) -> String {
    let q = |p: f64| s.at(p).map_or("–".into(), |v| show_value(o, v));
    format!("5 % {}, median {}, 95 % {}", q(5.0), q(50.0), q(95.0))
}

/// A study's figures as one status line.
fn summary_line(f: &FigureSummary) -> String {
    let name = f.study.objective.name();
    match &f.summary {
        None => format!("tolerance: {name} has no answer in any sample"),
        Some(s) => format!(
            "tolerance: {name} over {} samples: {}",
            s.answered,
            percentiles_text(f.study.objective, s)
        ),
    }
}

fn plot_key(generation: u64, size: [f64; 2], dark: bool, which: u8) -> u64 {
    views::key_of((
        generation,
        size[0].to_bits(),
        size[1].to_bits(),
        dark,
        which,
    ))
}

fn ink(dark: bool) -> Rgba {
    if dark { Rgba::WHITE } else { Rgba::BLACK }
}

/// The histogram: bars, the 5 and 95 % percentiles dashed, the median solid, the nominal value
/// in orange (the current design's colour in the Design view) and a limit in red.
pub fn histogram_plot(
    s: &stats::Summary,
    nominal: Option<f64>,
    limit: Option<f64>,
    size: [f64; 2],
    dark: bool,
) -> Plot {
    let h = &s.histogram;
    let (mut lo, mut hi) = (h.lo, h.hi);
    for v in nominal.into_iter().chain(limit) {
        if v.is_finite() {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    let pad = match hi > lo {
        true => 0.04 * (hi - lo),
        false => 0.01 * lo.abs().max(1e-12),
    };
    let (lo, hi) = (lo - pad, hi + pad);
    let top = *h.counts.iter().max().unwrap_or(&1) as f64 * 1.15;
    let area = PlotArea::new(0.0, 0.0, size[0], size[1]);
    let tr = PlotTransform::new(Axis::linear(lo, hi), Axis::linear(0.0, top.max(1.0)), area);
    let mut plot = Plot::new(tr);
    let bins = h.counts.len();
    let w = (h.hi - h.lo) / bins as f64;
    let mut pts = Vec::with_capacity(2 * bins);
    for (b, &c) in h.counts.iter().enumerate() {
        let (x0, x1) = match w > 0.0 {
            true => (h.lo + w * b as f64, h.lo + w * (b + 1) as f64),
            // one value: one bar a fiftieth of the axis wide
            false => (h.lo - (hi - lo) / 100.0, h.lo + (hi - lo) / 100.0),
        };
        if w > 0.0 || c > 0 {
            pts.push([x0, 0.0, c as f64]);
            pts.push([x1, 0.0, c as f64]);
        }
    }
    let bar = if dark {
        Rgba::new(0.35, 0.6, 1.0, 0.75)
    } else {
        Rgba::new(0.15, 0.35, 0.8, 0.7)
    };
    plot.areas.push(Area {
        points: pts,
        color: bar,
    });
    let vline = |x: f64| vec![[x, 0.0], [x, top]];
    let ink = ink(dark);
    for (q, v) in &s.percentiles {
        plot.series.push(match *q == 50.0 {
            true => Series::line(vline(*v), ink, 1.5),
            false => Series::dashed(vline(*v), ink, 1.2, 5.0, 4.0),
        });
    }
    if let Some(n) = nominal {
        plot.series
            .push(Series::line(vline(n), Rgba::new(1.0, 0.55, 0.1, 1.0), 2.0));
    }
    if let Some(l) = limit {
        plot.series
            .push(Series::line(vline(l), Rgba::new(0.9, 0.15, 0.15, 1.0), 2.0));
    }
    plot
}

/// The indices as horizontal bars, one row a key: the total index wide and faded, the
/// first-order index narrow on it, each total's 95 % interval as a thin line.
pub fn indices_plot(indices: &[Option<stats::Indices>], size: [f64; 2], dark: bool) -> Plot {
    let n = indices.len().max(1) as f64;
    let area = PlotArea::new(0.0, 0.0, size[0], size[1]);
    let tr = PlotTransform::new(Axis::linear(0.0, 1.0), Axis::linear(n, 0.0), area);
    let mut plot = Plot::new(tr);
    let (total, first) = if dark {
        (
            Rgba::new(0.35, 0.6, 1.0, 0.45),
            Rgba::new(0.55, 0.8, 1.0, 1.0),
        )
    } else {
        (
            Rgba::new(0.15, 0.35, 0.8, 0.35),
            Rgba::new(0.1, 0.25, 0.65, 1.0),
        )
    };
    // a bar from 0 to v over rows [y + a, y + b]
    let bar = |v: f64, y: f64, (a, b): (f64, f64), color: Rgba| Area {
        points: vec![[0.0, y + a, y + b], [v.clamp(0.0, 1.0), y + a, y + b]],
        color,
    };
    for (i, ix) in indices.iter().enumerate() {
        let Some(ix) = ix else { continue };
        let y = i as f64;
        plot.areas.push(bar(ix.total, y, (0.15, 0.85), total));
        plot.areas.push(bar(ix.first, y, (0.35, 0.65), first));
        let (a, b) = ix.total_ci;
        plot.series.push(Series::line(
            vec![[a.clamp(0.0, 1.0), y + 0.5], [b.clamp(0.0, 1.0), y + 0.5]],
            ink(dark),
            1.2,
        ));
    }
    plot
}

/// Samples of the robust sweet spot's percentile (the same points at every value).
pub const ROBUST_SAMPLES: usize = 32;

/// The robust sweet spot's colour: purple, beside the nominal one's green.
pub const ROBUST_MARKER: [u8; 3] = [150, 70, 200];

/// What a robust sweet spot is of.
#[derive(Clone, Debug, PartialEq)]
pub struct RobustKey {
    pub spec: crate::study::optimize::OptimizeSpec,
    pub spreads: Vec<Spread>,
}

/// A robust sweet spot beside the nominal one, each at the other's criterion too.
#[derive(Clone, Debug, PartialEq)]
pub struct RobustShown {
    pub key: RobustKey,
    pub percentile: f64,
    /// (value of the key, its percentile, its nominal objective)
    pub robust: (f64, Option<f64>, Option<f64>),
    pub nominal: Option<(f64, Option<f64>, Option<f64>)>,
}

/// The robust search on its worker.
pub struct RobustJob {
    key: RobustKey,
    /// `None` where the search was cancelled.
    task: Task<Option<Result<RobustShown, String>>>,
}

impl RobustJob {
    fn start(key: RobustKey, repaint: Repaint) -> Result<Self, String> {
        use crate::study::objective::Direction;
        use crate::study::tolerance::robust::{Robust, optimize_robust};
        let spec = key.spec;
        let q = match spec.study.objective.direction() {
            Direction::Minimise => 95.0,
            Direction::Maximise => 5.0,
        };
        let t = ToleranceSpec::new(
            spec.base,
            key.spreads.clone(),
            vec![spec.study],
            Vec::new(),
            ROBUST_SAMPLES,
            Sampling::Sobol,
            tolerance::DEFAULT_SEED,
            false,
        )
        .map_err(|e| e.to_string())?;
        let robust = Robust::new(t, q).map_err(|e| e.to_string())?;
        let k = key.clone();
        let task = Task::spawn("robust sweet spot", repaint, move |c| {
            c.report_every(10);
            let progress = |_| c.count(1);
            let found = optimize_robust(&spec, &robust, c, &progress)?;
            let at = |x: f64| {
                (
                    x,
                    robust.evaluate_from(&spec, x, None).0.value,
                    spec.evaluate(x).value,
                )
            };
            let out = found.map_err(|e| e.to_string()).and_then(|o| {
                let best = o.optima.first().ok_or("no optimum in the range")?;
                let nominal = crate::study::optimize::optimize_until(&spec, c)
                    .and_then(Result::ok)
                    .and_then(|n| n.optima.first().map(|b| at(b.x)));
                Ok(RobustShown {
                    key: k,
                    percentile: q,
                    robust: at(best.x),
                    nominal,
                })
            });
            (!c.cancelled()).then_some(out)
        })?;
        Ok(RobustJob { key, task })
    }
}

impl Explorer {
    fn robust_key(&self) -> Result<RobustKey, String> {
        let spreads = self.state.spreads().map_err(|e| e.to_string())?;
        if spreads.is_empty() {
            return Err("no scatter yet".into());
        }
        let spec = self
            .design
            .settings
            .optimize_spec(&self.state.params, &self.state.solver.spec())?;
        Ok(RobustKey { spec, spreads })
    }

    /// The robust sweet spot shown: the last one, while it is of the current settings.
    pub fn robust_shown(&self) -> Option<&RobustShown> {
        self.tolerance
            .robust
            .as_ref()
            .filter(|_| self.tolerance.robust_current)
    }

    /// Adopts a finished search, cancels one whose inputs changed, and decides whether the
    /// one shown is of the current inputs.
    pub(super) fn poll_robust(&mut self) {
        let key = self.robust_key().ok();
        self.adopt_robust(key.as_ref());
        self.tolerance.robust_current = match (&self.tolerance.robust, &key) {
            (Some(shown), Some(k)) => shown.key == *k,
            _ => false,
        };
    }

    fn adopt_robust(&mut self, current: Option<&RobustKey>) {
        let Some(job) = &mut self.tolerance.robust_job else {
            return;
        };
        if current.is_some_and(|k| *k != job.key) {
            self.tolerance.robust_job = None;
            return;
        }
        let result = match job.task.poll() {
            Poll::Running => return,
            Poll::Done(None) => {
                self.tolerance.robust_job = None;
                return;
            }
            Poll::Done(Some(r)) => r,
            Poll::Lost => Err("the search stopped without a result".into()),
        };
        self.tolerance.robust_job = None;
        match result {
            Ok(r) => self.tolerance.robust = Some(r),
            Err(e) => self.status = Some(Status::Error(format!("robust sweet spot: {e}"))),
        }
    }

    /// The robust sweet spot's button, progress and answer.
    fn robust_ui(&mut self, ui: &mut Ui) {
        ui.horizontal(|ui| {
            if let Some(job) = &self.tolerance.robust_job {
                let n = job.task.done();
                if ui.button("Cancel").clicked() {
                    self.tolerance.robust_job = None;
                } else {
                    ui.spinner();
                    ui.weak(format!("seeking the robust value: {n} evaluated"));
                }
            } else {
                let key = self.robust_key();
                let tip = match &key {
                    Ok(k) => format!(
                        "the value of {} best at the worst twentieth of {} over {ROBUST_SAMPLES} \
                         samples of the scatter (the 95th percentile of a figure to keep low, the \
                         5th of one to keep high), marked in purple under its slider",
                        k.spec.key.name(),
                        k.spec.study.objective.name()
                    ),
                    Err(e) => e.clone(),
                };
                if ui
                    .add_enabled(key.is_ok(), egui::Button::new("Robust sweet spot"))
                    .on_hover_text(tip)
                    .clicked()
                    && let Ok(k) = key
                {
                    match RobustJob::start(k, repaint_of(ui.ctx())) {
                        Ok(j) => self.tolerance.robust_job = Some(j),
                        Err(e) => self.status = Some(Status::Error(format!("robust: {e}"))),
                    }
                }
            }
        });
        if let Some(r) = self.robust_shown() {
            let key = r.key.spec.key;
            let sc = key.ui();
            let objective = r.key.spec.study.objective;
            let v = |x: Option<f64>| x.map_or("–".into(), |x| show_value(objective, x));
            let show = |x: f64| sc.sig(x, 4);
            let name = objective.name();
            let q = short(r.percentile);
            let mut text = format!(
                "robust {} = {}: {q} % of {name} {}, nominal {}",
                key.info().symbol,
                show(r.robust.0),
                v(r.robust.1),
                v(r.robust.2)
            );
            if let Some(n) = r.nominal {
                text += &format!(
                    "\nnominal best {} = {}: {q} % {}, nominal {}",
                    key.info().symbol,
                    show(n.0),
                    v(n.1),
                    v(n.2)
                );
            }
            ui.label(text);
        }
    }

    /// The robust sweet spot's note for its slider's tooltip.
    pub(super) fn robust_notes(&self) -> Vec<(crate::model::Key, String)> {
        let Some(r) = self.robust_shown() else {
            return Vec::new();
        };
        let key = r.key.spec.key;
        let sc = key.ui();
        vec![(
            key,
            format!(
                "robust sweet spot {} (the purple mark): best at the {} % percentile of {} \
                 over {ROBUST_SAMPLES} samples of the scatter",
                sc.sig(r.robust.0, 4),
                short(r.percentile),
                r.key.spec.study.objective.name()
            ),
        )]
    }

    /// The purple mark under the robust sweet spot's slider.
    pub(super) fn robust_marker(&self, ui: &Ui, sliders: &super::panel::Sliders) {
        let Some(r) = self.robust_shown() else {
            return;
        };
        let [cr, cg, cb] = ROBUST_MARKER;
        let color = egui::Color32::from_rgb(cr, cg, cb);
        super::sweet_spot::rail_marker(ui, sliders, r.key.spec.key, r.robust.0, color);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The percentiles carry the objective's unit as its readouts do: work in joules with an
    /// SI prefix, a ratio bare.
    #[test]
    fn percentiles_are_written_in_the_objective_s_unit() {
        let s = stats::Summary::of(&[4.4e-4, 1.3e-3, 1.5e-3], &[]).unwrap();
        let work = percentiles_text(Objective::WorkDiscs, &s);
        assert!(work.contains("µJ") && work.contains("mJ"), "{work}");
        let ratio = percentiles_text(Objective::PeakA1, &s);
        assert!(!ratio.contains('J'), "{ratio}");
    }
}
