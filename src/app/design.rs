//! The Design view's studies, on worker threads: the map of an objective over two keys and the
//! best value of one key (its "sweet spot"), each started again when its inputs change.
//!
//! How it works: both run on a rayon pool of their own whose threads yield to the UI thread
//! (`background`), each job a [`Task`] that installs itself on the pool: a job whose inputs are
//! no longer the current ones is cancelled (a map stops after the cells in hand, an
//! optimisation between its evaluations) and its answer dropped, and the next of its kind
//! starts once it has wound down (a drag starts no thread a frame; the inputs then current are
//! the ones computed). A job whose thread ends without an answer (a panic: a bug) is said and
//! not started again until an input changes. The UI never waits: once a frame it takes what
//! the tasks left, keeps the last map drawn (marked stale) until the new one's coarse pass
//! arrives, and never shows a pass of a job it has replaced. The map runs while the Design tab is shown; the sweet spot,
//! once that tab has been opened, follows every change so that its marker on the slider stays
//! true.

use std::sync::{Arc, Mutex};
use std::time::Instant;

use super::task::{Job, Latest, Poll, Repaint, Task, repaint_of};
use crate::format::{si, sig};
use crate::model::solver::SolverSpec;
use crate::model::{Backbone, DamperParams, Key, ModelError};
use crate::render::{MapPlot, Plot};
use crate::study::limits::{Limit, Limits};
use crate::study::map::{self, MapAxis, MapResult, MapSpec, Outcome, Shard};
use crate::study::objective::{Band, Objective, Study};
use crate::study::optimize::{self, DEFAULT_SCAN, Optimization, OptimizeSpec};

/// Points on each axis of a new map: quick on two cores with any solver.
pub const DEFAULT_GRID: usize = 48;
/// Finished maps remembered (for the status line and tests).
const LOG_LEN: usize = 16;

/// What the upper part of the central view shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CentralTab {
    #[default]
    Resonance,
    Design,
    /// The run-up's signal, the Campbell diagram and the order map ([`super::engine_view`]).
    Engine,
}

/// One axis of the map as chosen: a key, its range in SI units, its points and spacing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisChoice {
    pub key: Key,
    pub min: f64,
    pub max: f64,
    pub n: usize,
    pub log: bool,
}

/// An engineering-unit value in SI, to twelve digits: 10 (10⁵ N/m²) is 1e6 N/m², not
/// 999999.9999999999.
pub fn to_si(key: Key, v: f64) -> f64 {
    let si = v / key.ui().factor;
    format!("{si:.11e}").parse().unwrap_or(si)
}

impl AxisChoice {
    /// The key's slider range (SI), log where its slider is; a log range never starts at 0.
    pub fn slider_range(key: Key) -> AxisChoice {
        let sc = key.ui();
        let (mut min, max) = (to_si(key, sc.min), to_si(key, sc.max));
        if sc.log && min <= 0.0 {
            min = max * 1e-4;
        }
        AxisChoice {
            key,
            min,
            max,
            n: DEFAULT_GRID,
            log: sc.log,
        }
    }

    pub fn axis(&self, base: &DamperParams) -> Result<MapAxis, ModelError> {
        MapAxis::new(self.key, self.min, self.max, self.n, self.log, base)
    }
}

/// What the Design view studies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DesignSettings {
    pub x: AxisChoice,
    pub y: AxisChoice,
    pub objective: Objective,
    /// At one γ instead of over the band.
    pub at_one_gamma: bool,
    pub band: (f64, f64),
    pub gamma: f64,
    /// The key whose best value is sought; its slider carries the marker.
    pub sweet_key: Key,
    /// Contour lines across the colour scale.
    pub contours: usize,
    /// A limit on another figure the designs must meet (`--subject-to` on the command line).
    pub limit: Option<Limit>,
    /// The friction law of the study; `None`: the panel's.
    pub backbone: Option<Backbone>,
}

impl Default for DesignSettings {
    /// The friction work per cycle at γ = 0.3 over p × C under the capped law: with the paper's
    /// data it has an optimum inside the pressure range (p ≈ 5.0·10⁴ N/m²), where the discs pass
    /// from gross slip to sticking. The paper's microslip law has none (more pressure is always
    /// less slip: model docs §8), and neither has peak a1 over the band under the cap (it falls
    /// on to the range's end), so neither would answer the question the view is for.
    fn default() -> Self {
        let (min, max) = match Band::default() {
            Band::Range { min, max } => (min, max),
            Band::At(g) => (g, g),
        };
        DesignSettings {
            x: AxisChoice::slider_range(Key::P),
            y: AxisChoice::slider_range(Key::C),
            objective: Objective::WorkDiscs,
            at_one_gamma: true,
            band: (min, max),
            gamma: 0.3,
            sweet_key: Key::P,
            contours: 10,
            limit: None,
            backbone: Some(Backbone::Capped),
        }
    }
}

/// `params` with `keys` at the paper's values: a study's inputs, which moving those keys (the
/// study's own) does not change.
fn base_without(params: &DamperParams, keys: &[Key]) -> DamperParams {
    let paper = DamperParams::default();
    let mut base = *params;
    for &k in keys {
        *base.field_mut(k) = paper.get(k);
    }
    base
}

impl DesignSettings {
    pub fn band(&self) -> Band {
        if self.at_one_gamma {
            Band::At(self.gamma)
        } else {
            Band::Range {
                min: self.band.0,
                max: self.band.1,
            }
        }
    }

    /// The study's parameters: the panel's under the study's friction law, its own keys at
    /// the paper's values.
    fn base(&self, params: &DamperParams, keys: &[Key]) -> DamperParams {
        DamperParams {
            backbone: self.backbone.unwrap_or(params.backbone),
            ..base_without(params, keys)
        }
    }

    /// The objective over the band by the explorer's solver (`solver`: the user's choice).
    pub fn study(&self, solver: &SolverSpec) -> Result<Study, ModelError> {
        let limits = Limits::new(self.limit.as_slice())?;
        Study::new(self.objective, self.band(), *solver)?.with_limits(limits)
    }

    /// The map for the current parameters and solver, or why there is none (e.g. μ and p).
    pub fn map_spec(&self, params: &DamperParams, solver: &SolverSpec) -> Result<MapSpec, String> {
        let base = self.base(params, &[self.x.key, self.y.key]);
        let spec = || -> Result<MapSpec, ModelError> {
            let x = self.x.axis(&base)?;
            let y = self.y.axis(&base)?;
            MapSpec::new(x, y, self.study(solver)?, base)
        };
        spec().map_err(|e| e.to_string())
    }

    /// The range searched for the sweet spot: the map's axis where the key is one, else its
    /// slider's.
    pub fn sweet_range(&self) -> AxisChoice {
        [self.x, self.y]
            .into_iter()
            .find(|a| a.key == self.sweet_key)
            .unwrap_or_else(|| AxisChoice::slider_range(self.sweet_key))
    }

    /// The 1-D optimisation for the current parameters, or why there is none.
    pub fn optimize_spec(
        &self,
        params: &DamperParams,
        solver: &SolverSpec,
    ) -> Result<OptimizeSpec, String> {
        let r = self.sweet_range();
        let base = self.base(params, &[r.key]);
        let spec = || -> Result<OptimizeSpec, ModelError> {
            OptimizeSpec::new(
                r.key,
                (r.min, r.max),
                Some(r.log),
                DEFAULT_SCAN,
                self.study(solver)?,
                base,
            )
        };
        spec().map_err(|e| e.to_string())
    }
}

/// How sure a shown number is: " ± 0.3 %" from multi-harmonic balance's error estimate, else
/// nothing (the first harmonic has none; the solver is named beside the number).
pub fn plus_minus(estimate: Option<f64>) -> String {
    match estimate {
        Some(e) if e.is_finite() && e >= 0.0 => format!(" ± {} %", sig(100.0 * e, 2)),
        _ => String::new(),
    }
}

/// An objective's value as a readout shows it, with its unit.
pub fn show_value(o: Objective, v: f64) -> String {
    if !v.is_finite() {
        return "–".into();
    }
    let unit = o.info().unit;
    match unit {
        "W" | "J" => si(v, unit),
        "count" => format!("{v:.0}"),
        _ => sig(v, 4),
    }
}

/// A duration to come, roughly: "40 s", "12 min", "3 h".
pub fn about(seconds: f64) -> String {
    match seconds {
        s if !s.is_finite() => "–".into(),
        s if s < 90.0 => format!("{:.0} s", s.max(1.0)),
        s if s < 5400.0 => format!("{:.0} min", s / 60.0),
        s => format!("{:.0} h", s / 3600.0),
    }
}

/// Lowers the calling thread's scheduling priority, so that a study never takes the cores
/// from the UI thread (nor from the software rasteriser's threads).
fn background() {
    #[cfg(target_os = "linux")]
    // SAFETY: plain system calls on the calling thread (its id from gettid); no memory is shared
    unsafe {
        let tid = libc::syscall(libc::SYS_gettid) as libc::id_t;
        libc::setpriority(libc::PRIO_PROCESS, tid, 15);
    }
}

/// The pool the Design view's maps and sweet spots run on, below the window's priority,
/// started the first time the Design tab opens.
struct Workers {
    pool: Arc<rayon::ThreadPool>,
}

impl Workers {
    fn new() -> Result<Workers, String> {
        let threads = std::thread::available_parallelism().map_or(2, |n| n.get());
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("design-{i}"))
            .start_handler(|_| background())
            .build()
            .map_err(|e| format!("cannot start the design workers: {e}"))?;
        Ok(Workers {
            pool: Arc::new(pool),
        })
    }
}

/// What a map's task leaves for the UI as it goes.
#[derive(Default)]
struct MapSlot {
    /// The result after the latest pass, until the UI takes it.
    latest: Option<MapResult>,
    /// When the pool took it up.
    began: Option<Instant>,
}

/// A map being computed (a [`Task`] on the design pool); cancelled once dropped.
struct MapJob {
    spec: MapSpec,
    /// How the map ended and how long it ran (s).
    task: Task<(Outcome, f64)>,
    slot: Arc<Mutex<MapSlot>>,
    /// Its thread ended without an answer.
    lost: bool,
}

impl MapJob {
    fn start(
        pool: &Arc<rayon::ThreadPool>,
        spec: MapSpec,
        repaint: Repaint,
    ) -> Result<MapJob, String> {
        let slot = Arc::new(Mutex::new(MapSlot::default()));
        let (s, pool) = (slot.clone(), pool.clone());
        let task = Task::spawn("design map", repaint, move |c| {
            // a repaint every 2 % of the cells: the progress bar moves, the UI is not flooded
            c.report_every(spec.cells() / 50);
            let on_pass = &mut |r: &MapResult| {
                if let Ok(mut slot) = s.lock() {
                    slot.latest = Some(r.clone());
                }
                c.report();
            };
            pool.install(|| {
                // timed from when the pool takes it up
                let t = Instant::now();
                if let Ok(mut slot) = s.lock() {
                    slot.began = Some(t);
                }
                let (_, outcome) = map::compute(&spec, Shard::WHOLE, c, on_pass);
                (outcome, t.elapsed().as_secs_f64())
            })
        })?;
        Ok(MapJob {
            spec,
            task,
            slot,
            lost: false,
        })
    }

    fn progress(&self) -> f32 {
        self.task.done() as f32 / self.spec.cells().max(1) as f32
    }

    /// Seconds left at the pace so far, once a cell is done.
    fn remaining(&self) -> Option<f64> {
        let began = self.slot.lock().ok()?.began?;
        let done = self.task.done();
        let left = self.spec.cells().saturating_sub(done);
        (done > 0).then(|| began.elapsed().as_secs_f64() * left as f64 / done as f64)
    }

    /// How the job ended, if it has (a task lost ended cancelled, with no time), and the latest
    /// pass not yet taken: asked in that order, so an ended job's last pass is taken with it.
    fn take(&mut self) -> (Option<MapResult>, Option<(Outcome, f64)>) {
        let ended = match self.task.poll() {
            Poll::Running => None,
            Poll::Done(end) => Some(end),
            Poll::Lost => {
                self.lost = true;
                Some((Outcome::Cancelled, 0.0))
            }
        };
        let latest = self.slot.lock().ok().and_then(|mut s| s.latest.take());
        (latest, ended)
    }
}

impl Job for MapJob {
    type Inputs = MapSpec;
    fn inputs(&self) -> &MapSpec {
        &self.spec
    }
    fn cancel(&self) {
        self.task.cancel();
    }
}

/// One finished (or cancelled) map.
#[derive(Clone, Debug, PartialEq)]
pub struct MapRecord {
    pub spec: MapSpec,
    pub outcome: Outcome,
    /// Cells computed.
    pub computed: usize,
    pub seconds: f64,
}

/// The map drawn: the latest pass of the latest map that delivered one.
#[derive(Clone, Debug)]
pub struct ShownMap {
    pub result: MapResult,
    pub complete: bool,
    /// How long the whole map took, once complete.
    pub seconds: Option<f64>,
}

/// A sweet spot being sought (a [`Task`] on the design pool; `None` where it was cancelled);
/// cancelled once dropped (replaced by a newer one).
struct OptimumJob {
    spec: OptimizeSpec,
    task: Task<Option<Result<Optimization, String>>>,
}

impl OptimumJob {
    fn start(
        pool: &Arc<rayon::ThreadPool>,
        spec: OptimizeSpec,
        repaint: Repaint,
    ) -> Result<OptimumJob, String> {
        let pool = pool.clone();
        let task = Task::spawn("design optimum", repaint, move |c| {
            let found = pool.install(|| optimize::optimize_until(&spec, c));
            found.map(|r| r.map_err(|e| e.to_string()))
        })?;
        Ok(OptimumJob { spec, task })
    }

    /// The answer once there is one; `Err(lost)` where the job ended without one, cancelled or
    /// (`lost`) its thread ended without an answer.
    fn take(&mut self) -> Result<Option<Result<Optimization, String>>, bool> {
        match self.task.poll() {
            Poll::Running => Ok(None),
            Poll::Done(Some(r)) => Ok(Some(r)),
            Poll::Done(None) => Err(false),
            Poll::Lost => Err(true),
        }
    }
}

impl Job for OptimumJob {
    type Inputs = OptimizeSpec;
    fn inputs(&self) -> &OptimizeSpec {
        &self.spec
    }
    fn cancel(&self) {
        self.task.cancel();
    }
}

/// Most often a map's picture is rebuilt while its passes come in.
pub const PASS_INTERVAL: std::time::Duration = std::time::Duration::from_millis(120);

/// A map picture and what it was built from.
struct CachedPlot {
    key: u64,
    settled: u64,
    built: Instant,
    plot: Arc<MapPlot>,
}

/// A map picture, the key it was built for, the map it shows and when it is due again.
pub(super) type Picture<'a> = (Arc<MapPlot>, u64, &'a ShownMap, Option<std::time::Duration>);

/// The Design view's state: its settings, its workers and what they delivered.
#[derive(Default)]
pub struct Design {
    pub tab: CentralTab,
    pub settings: DesignSettings,
    /// Set once the Design tab has been opened: the studies run from then on.
    active: bool,
    workers: Option<Result<Workers, String>>,
    /// The map under way, and those it replaced (their passes are never shown).
    maps: Latest<MapJob>,
    shown: Option<ShownMap>,
    /// Counts changes of `shown`: part of the map picture's key.
    pub(super) generation: u64,
    /// Why the current settings give no map (e.g. μ and p), if so.
    map_error: Option<String>,
    optima: Latest<OptimumJob>,
    optimum: Option<(OptimizeSpec, Result<Optimization, String>)>,
    optimum_error: Option<String>,
    log: Vec<MapRecord>,
    /// Where the map's data area was drawn in the last frame (points).
    pub(super) map_rect: Option<egui::Rect>,
    /// The map picture last built, and the objective's curve with its key.
    plot: Option<CachedPlot>,
    pub(super) curve: Option<(u64, Arc<Plot>)>,
}

impl Design {
    /// What an exported picture of the explorer shows of this view: the tab, the settings, the
    /// map and the sweet spot as they are (a finished map is not computed again), no workers.
    pub fn for_picture(&self) -> Design {
        Design {
            tab: self.tab,
            settings: self.settings,
            active: self.active,
            shown: self.shown.clone(),
            generation: self.generation,
            optimum: self.optimum.clone(),
            ..Design::default()
        }
    }

    /// The map drawn, if any.
    pub fn shown(&self) -> Option<&ShownMap> {
        self.shown.as_ref()
    }

    /// Why there is no map for the current settings, if there is none.
    pub fn map_error(&self) -> Option<&str> {
        self.map_error.as_deref().or(match &self.workers {
            Some(Err(e)) => Some(e.as_str()),
            _ => None,
        })
    }

    /// The spec of the map under way (or about to start), and its progress (0 to 1).
    pub fn computing(&self) -> Option<(&MapSpec, f32)> {
        let waiting = self.maps.waiting().map(|s| (s, 0.0));
        self.maps
            .running()
            .map(|j| (&j.spec, j.progress()))
            .or(waiting)
    }

    /// Seconds the map under way has left at its pace so far, once it has begun.
    pub fn remaining(&self) -> Option<f64> {
        self.maps.running().and_then(MapJob::remaining)
    }

    /// Whether nothing is being computed or winding down.
    pub fn idle(&self) -> bool {
        self.maps.is_idle() && self.optima.is_idle()
    }

    /// Maps finished or cancelled, oldest first (the last few).
    pub fn log(&self) -> &[MapRecord] {
        &self.log
    }

    /// The last sweet spot found, for the parameters it was sought on.
    pub fn optimum(&self) -> Option<&(OptimizeSpec, Result<Optimization, String>)> {
        self.optimum.as_ref()
    }

    /// The sweet spot being sought (or about to be), if one is.
    pub fn seeking(&self) -> Option<&OptimizeSpec> {
        let job = self.optima.running().map(|j| &j.spec);
        job.or(self.optima.waiting())
    }

    /// Why no sweet spot can be sought for the current settings, if so.
    pub fn optimum_error(&self) -> Option<&str> {
        self.optimum_error.as_deref()
    }

    /// Where the map's data area was drawn in the last frame, in points.
    pub fn map_rect(&self) -> Option<egui::Rect> {
        self.map_rect
    }

    /// The map picture for `key` (built by `build` when the key changed), its key, and the map
    /// it shows. While a map's passes come in, a new pass alone (`settled`, the key without the
    /// pass, unchanged) rebuilds the picture at most every [`PASS_INTERVAL`]: the GPU then draws
    /// the map's shader a few times a second, not in every frame; the time left until the next
    /// rebuild is returned, for a repaint then.
    pub(super) fn picture(
        &mut self,
        key: u64,
        settled: u64,
        build: impl FnOnce(&ShownMap) -> MapPlot,
    ) -> Option<Picture<'_>> {
        let shown = self.shown.as_ref()?;
        if let Some(c) = &self.plot {
            let since = c.built.elapsed();
            if c.key == key {
                return Some((c.plot.clone(), c.key, shown, None));
            }
            if c.settled == settled && since < PASS_INTERVAL && !shown.complete {
                return Some((c.plot.clone(), c.key, shown, Some(PASS_INTERVAL - since)));
            }
        }
        let plot = Arc::new(build(shown));
        self.plot = Some(CachedPlot {
            key,
            settled,
            built: Instant::now(),
            plot: plot.clone(),
        });
        Some((plot, key, shown, None))
    }

    /// Whether the map drawn is of other inputs than the current ones (dimmed); one of the
    /// current inputs still filling in is not.
    pub fn stale(&self, params: &DamperParams, solver: &SolverSpec) -> bool {
        match (&self.shown, self.settings.map_spec(params, solver)) {
            (Some(s), Ok(spec)) => s.result.spec != spec,
            _ => false,
        }
    }

    /// Takes what the workers delivered and starts what the inputs now ask for. Called once a
    /// frame; never blocks.
    pub fn update(&mut self, params: &DamperParams, solver: &SolverSpec, ctx: &egui::Context) {
        if self.tab == CentralTab::Design {
            self.active = true;
        }
        self.poll();
        if !self.active {
            return;
        }
        let repaint = repaint_of(ctx);
        let workers = &mut self.workers;
        let mut pool = move || match workers.get_or_insert_with(Workers::new) {
            Ok(w) => Ok(w.pool.clone()),
            Err(e) => Err(e.clone()),
        };
        if self.tab == CentralTab::Design {
            self.map_error = match self.settings.map_spec(params, solver) {
                Err(e) => {
                    self.maps.ask_none();
                    Some(e)
                }
                Ok(spec) => {
                    let done = self
                        .shown
                        .as_ref()
                        .is_some_and(|s| s.complete && s.result.spec == spec);
                    let r = repaint.clone();
                    let start = |spec| MapJob::start(&pool()?, spec, r);
                    self.maps.ask(spec, done, start).err()
                }
            };
        } else {
            // a map not yet begun is not begun once the tab is left
            self.maps.forget_waiting();
        }
        self.optimum_error = match self.settings.optimize_spec(params, solver) {
            Err(e) => {
                self.optima.ask_none();
                Some(e)
            }
            Ok(spec) => {
                let done = self.optimum.as_ref().is_some_and(|(s, _)| *s == spec);
                let start = |spec| OptimumJob::start(&pool()?, spec, repaint);
                self.optima.ask(spec, done, start).err()
            }
        };
    }

    fn record(&mut self, spec: MapSpec, outcome: Outcome, seconds: f64, computed: usize) {
        self.log.push(MapRecord {
            spec,
            outcome,
            computed,
            seconds,
        });
        if self.log.len() > LOG_LEN {
            self.log.remove(0);
        }
    }

    fn poll(&mut self) {
        if let Some(j) = self.maps.running_mut() {
            let (latest, ended) = j.take();
            let spec = j.spec;
            if let Some(r) = latest {
                self.shown = Some(ShownMap {
                    complete: r.is_complete(),
                    result: r,
                    seconds: None,
                });
                self.generation += 1;
            }
            if let Some((outcome, seconds)) = ended {
                let lost = j.lost;
                self.maps.end(lost);
                let mut computed = 0;
                if let Some(s) = self.shown.as_mut().filter(|s| s.result.spec == spec) {
                    computed = s.result.computed();
                    if s.complete {
                        s.seconds = Some(seconds);
                        self.generation += 1;
                    }
                }
                self.record(spec, outcome, seconds, computed);
            }
        }
        let mut ended = Vec::new();
        self.maps.retain_winding(|j| {
            // the cells a cancelled job had done are counted, not shown
            let (latest, end) = j.take();
            let computed = latest.map_or(0, |r| r.computed());
            match end {
                Some((outcome, seconds)) => {
                    ended.push((j.spec, outcome, seconds, computed));
                    false
                }
                None => true,
            }
        });
        for (spec, outcome, seconds, computed) in ended {
            self.record(spec, outcome, seconds, computed);
        }
        if let Some(j) = self.optima.running_mut() {
            match j.take() {
                Ok(Some(r)) => {
                    self.optimum = Some((j.spec, r));
                    self.optima.end(false);
                }
                Ok(None) => {}
                Err(lost) => {
                    self.optima.end(lost);
                }
            }
        }
        self.optima.retain_winding(|j| matches!(j.take(), Ok(None)));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The first harmonic: these tests are of the view's mechanics, on large maps.
    fn paper() -> SolverSpec {
        crate::app::state::SolverChoice::legacy().spec()
    }

    #[test]
    fn moving_a_study_s_own_keys_leaves_its_inputs_alone() {
        let s = DesignSettings::default();
        let a = DamperParams::default();
        let b = DamperParams {
            p: 3e5,
            c: 7.0,
            ..a
        };
        assert_eq!(s.map_spec(&a, &paper()), s.map_spec(&b, &paper()));
        assert_eq!(s.optimize_spec(&a, &paper()).unwrap(), {
            let b = DamperParams { p: 3e5, ..a };
            s.optimize_spec(&b, &paper()).unwrap()
        });
        // the sweet spot of p depends on C, the map's other key
        assert_ne!(s.optimize_spec(&a, &paper()), s.optimize_spec(&b, &paper()));
        let moved = DamperParams { m0: 20.0, ..a };
        assert_ne!(s.map_spec(&a, &paper()), s.map_spec(&moved, &paper()));
    }

    #[test]
    fn default_ranges_are_the_sliders_in_si() {
        let s = DesignSettings::default();
        assert_eq!((s.x.min, s.x.max, s.x.log), (5e3, 1e6, true));
        // C's slider starts at 0, which a log axis cannot
        assert_eq!((s.y.min, s.y.max), (0.1, 1000.0));
        assert_eq!((s.x.n, s.y.n), (DEFAULT_GRID, DEFAULT_GRID));
        assert!(s.map_spec(&DamperParams::default(), &paper()).is_ok());
        let mu_p = DesignSettings {
            y: AxisChoice::slider_range(Key::Mu),
            ..s
        };
        let e = mu_p
            .map_spec(&DamperParams::default(), &paper())
            .unwrap_err();
        assert!(e.contains("only through their product"), "{e}");
    }

    fn wait(design: &mut Design, params: &DamperParams, ctx: &egui::Context) {
        let t = Instant::now();
        while !design.idle() {
            assert!(t.elapsed().as_secs() < 60, "the workers never finished");
            std::thread::sleep(std::time::Duration::from_millis(5));
            design.update(params, &paper(), ctx);
        }
    }

    #[test]
    fn a_change_cancels_the_map_under_way_and_only_the_new_one_is_shown() {
        let ctx = egui::Context::default();
        let mut d = Design {
            tab: CentralTab::Design,
            ..Design::default()
        };
        // big enough that it cannot finish before the change below
        d.settings.x.n = 256;
        d.settings.y.n = 256;
        let a = DamperParams::default();
        d.update(&a, &paper(), &ctx);
        let first = d.computing().map(|(s, _)| *s).unwrap();
        // under way: its coarse pass is shown
        let t = Instant::now();
        while d.shown().is_none() {
            assert!(t.elapsed().as_secs() < 30);
            std::thread::sleep(std::time::Duration::from_millis(1));
            d.update(&a, &paper(), &ctx);
        }
        assert!(d.computing().is_some(), "finished too soon to be cancelled");
        // its own coarse pass is not dimmed
        assert!(!d.stale(&a, &paper()));
        let b = DamperParams { m0: 20.0, ..a };
        d.update(&b, &paper(), &ctx);
        let second = d.computing().map(|(s, _)| *s).unwrap();
        assert_ne!(first, second);
        assert_eq!(second.base.m0, 20.0);
        // the first map stays drawn (stale) until the second's first pass; none of its later
        // passes is ever shown
        let (t, mut replaced) = (Instant::now(), false);
        let coarse = d.shown().map(|s| s.result.computed());
        while !d.idle() {
            assert!(t.elapsed().as_secs() < 120);
            std::thread::sleep(std::time::Duration::from_millis(1));
            d.update(&b, &paper(), &ctx);
            let s = d.shown().unwrap();
            if s.result.spec == first {
                assert!(!replaced && Some(s.result.computed()) == coarse);
                assert!(d.stale(&b, &paper()));
            } else {
                assert_eq!(s.result.spec, second);
                replaced = true;
            }
        }
        let s = d.shown().unwrap();
        assert!(s.complete);
        let log = d.log();
        let old = log.iter().find(|r| r.spec == first).unwrap();
        assert_eq!(old.outcome, Outcome::Cancelled);
        assert!(old.computed < first.cells());
        let new = log.iter().find(|r| r.spec == second).unwrap();
        assert_eq!(new.outcome, Outcome::Complete);
        assert_eq!(new.computed, second.cells());
        // a cell is the objective computed alone for the new parameters
        let (i, j) = (100, 200);
        let p = DamperParams {
            p: second.x.value(i),
            c: second.y.value(j),
            ..second.base
        };
        let e = second.study.evaluate(&p);
        assert_eq!(s.result.cell(i, j).unwrap().value, e.value);
    }

    #[test]
    fn the_sweet_spot_follows_the_parameters() {
        let ctx = egui::Context::default();
        let mut d = Design {
            tab: CentralTab::Design,
            ..Design::default()
        };
        d.settings.x.n = 8;
        d.settings.y.n = 8;
        let a = DamperParams::default();
        d.update(&a, &paper(), &ctx);
        wait(&mut d, &a, &ctx);
        let (spec, r) = d.optimum().unwrap();
        assert_eq!(spec.key, Key::P);
        let o = r.as_ref().unwrap();
        // the default study's optimum lies inside the pressure range
        let best = &o.optima[0];
        assert!(
            best.at_bound.is_none() && (2e4..2e5).contains(&best.x),
            "{best:?}"
        );
        let b = DamperParams { c: 50.0, ..a };
        d.update(&b, &paper(), &ctx);
        wait(&mut d, &b, &ctx);
        assert_eq!(d.optimum().unwrap().0.base.c, 50.0);
        // under the paper's microslip law peak a1 falls with p all the way: the upper end
        d.settings.backbone = Some(Backbone::Microslip);
        d.settings.objective = Objective::PeakA1;
        d.settings.at_one_gamma = false;
        d.update(&a, &paper(), &ctx);
        wait(&mut d, &a, &ctx);
        let (spec, r) = d.optimum().unwrap();
        assert_eq!(spec.base.backbone, Backbone::Microslip);
        assert_eq!(r.as_ref().unwrap().optima[0].x, 1e6);
    }
}
