//! The run-up overlay: the first curve's design run up (or coasted down) at a chosen rate
//! through the plot's frequency range, in the engine order the units use, simulated on a worker
//! thread and order-tracked ([`crate::model::time_domain::runup`]); drawn over the steady
//! curves, its peak against theirs said in the status line. It is a view of the current design,
//! not part of the state: a change of the design, the range or the order hides it (and cancels
//! a run under way).

use std::sync::Arc;

use super::Explorer;
use super::status::Status;
use super::task::{Poll, Repaint, Task, repaint_of};
use crate::format::units;
use crate::format::{short, sig};
use crate::model::DamperParams;
use crate::model::time_domain::runup::{RunUpSpec, RunUpSummary, Tracked, run_up_traced};
use crate::numerics::control::Control;
use crate::render::{Signal, SignalBuilder};

/// The engine time a run-up over the plot's range takes at the rate first offered [s].
const DEFAULT_SECONDS: f64 = 20.0;

/// Rows a revolution the overlay draws.
const ROWS_PER_REV: usize = 4;

/// What a run-up is of: the design and the ramp.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunUpKey {
    pub params: DamperParams,
    pub spec: RunUpSpec,
}

/// A finished run-up: its rows, its time signal (φ1 over φst against time, for the Engine
/// view) and summary.
#[derive(Clone, Debug, PartialEq)]
pub struct RunUpShown {
    pub key: RunUpKey,
    pub rows: Vec<Tracked>,
    pub signal: Arc<Signal>,
    pub summary: RunUpSummary,
}

/// Runs `key` on this thread, counting each row by `control`, which stops it.
pub fn solve(key: RunUpKey, control: &Control) -> Result<RunUpShown, String> {
    let spec = &key.spec;
    let mut rows = Vec::new();
    let mut signal =
        SignalBuilder::new((spec.revolutions() * spec.samples_per_rev as f64) as usize);
    let summary = run_up_traced(
        &key.params,
        spec,
        control,
        |row| {
            rows.push(*row);
            control.count(1);
            std::ops::ControlFlow::Continue(())
        },
        |s| signal.push(s.time, s.phi1),
    )
    .map_err(|e| e.to_string())?;
    Ok(RunUpShown {
        key,
        rows,
        signal: Arc::new(signal.finish()),
        summary,
    })
}

/// The overlay's controls and its job.
#[derive(Default)]
pub struct RunUpPanel {
    /// The ramp's rate [rpm/s]; `None` until first offered (then the plot's range in 20 s).
    pub rate: Option<f64>,
    pub down: bool,
    job: Option<Job>,
    shown: Option<RunUpShown>,
    /// Counts the changes of `shown`: the plot is rebuilt when it moves (a run-up and a
    /// coast-down of one range hold as many rows).
    generation: u64,
}

impl RunUpPanel {
    /// Shows `run` (or nothing) from now on.
    pub fn show(&mut self, run: Option<RunUpShown>) {
        self.shown = run;
        self.generation += 1;
    }

    pub fn generation(&self) -> u64 {
        self.generation
    }
}

struct Job {
    key: RunUpKey,
    task: Task<Result<RunUpShown, String>>,
}

impl Job {
    fn start(key: RunUpKey, repaint: Repaint) -> Result<Job, String> {
        let task = Task::spawn("run-up", repaint, move |c| {
            // a repaint a hundred rows, for the progress shown
            c.report_every(100);
            solve(key, c)
        })?;
        Ok(Job { key, task })
    }

    /// The share of the rows done.
    fn progress(&self) -> f32 {
        let spec = &self.key.spec;
        let total =
            ((spec.revolutions() - spec.window_revs as f64) * spec.rows_per_rev as f64).max(1.0);
        (self.task.done() as f64 / total).min(1.0) as f32
    }
}

/// `v` to two significant digits.
fn round2(v: f64) -> f64 {
    if !(v.is_finite() && v > 0.0) {
        return v;
    }
    let e = 10f64.powf(v.log10().floor() - 1.0);
    (v / e).round() * e
}

impl RunUpShown {
    /// "run-up" or "coast-down".
    pub fn what(&self) -> &'static str {
        if self.key.spec.to_rpm > self.key.spec.from_rpm {
            "run-up"
        } else {
            "coast-down"
        }
    }
}

impl RunUpShown {
    /// What the hover says of the run at plot x `x` (the plot's units: `kx`, `ky` convert γ
    /// and a to them, as the first curve's scale does): its row nearest there, if within the
    /// run's speeds.
    pub fn hover_line(&self, x: f64, kx: f64, ky: f64, amp: units::AmpUnit) -> Option<String> {
        let gamma = x / kx;
        let (lo, hi) = self
            .rows
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
                (a.min(r.gamma), b.max(r.gamma))
            });
        if !(lo..=hi).contains(&gamma) {
            return None;
        }
        let r = self
            .rows
            .iter()
            .min_by(|a, b| (a.gamma - gamma).abs().total_cmp(&(b.gamma - gamma).abs()))?;
        Some(format!(
            "{} at {} rpm/s (simulation, order-tracked): a1 = {}, a2 = {} at {} rpm, {:.2} s in",
            self.what(),
            sig(self.key.spec.rate, 3),
            amp.show(r.a1 * ky),
            amp.show(r.a2 * ky),
            sig(r.rpm, 4),
            r.time
        ))
    }
}

/// Whether two runs are of the same design, order and speed range (either way, at any rate):
/// what the overlay stays on while only its controls change.
fn same_run(a: &RunUpKey, b: &RunUpKey) -> bool {
    let (x, y) = (&a.spec, &b.spec);
    a.params == b.params
        && x.order == y.order
        && [x.from_rpm, x.to_rpm]
            .iter()
            .all(|r| [y.from_rpm, y.to_rpm].contains(r))
}

/// The peak of a run against the steady state's, as a sentence.
fn summary_text(shown: &RunUpShown, steady: Option<(f64, f64)>) -> String {
    let spec = &shown.key.spec;
    let what = shown.what();
    let Some(p) = shown.summary.peak else {
        // a run with no row is worth nothing without why it stopped
        return match &shown.summary.stopped {
            Some(why) => format!("{what}: no rows, it stopped early: {why}"),
            None => format!("{what}: no rows"),
        };
    };
    let mut text = format!(
        "{what} at {} rpm/s, order {}: peak a1 {} at {} rpm",
        sig(spec.rate, 3),
        short(spec.order),
        sig(p.a1, 4),
        sig(p.rpm, 4)
    );
    if let Some((a1, rpm)) = steady {
        text += &format!(
            ", {:.1} % of the steady peak ({} at {} rpm), {:+.0} rpm",
            100.0 * p.a1 / a1,
            sig(a1, 4),
            sig(rpm, 4),
            p.rpm - rpm
        );
    }
    if let Some(why) = &shown.summary.stopped {
        text += &format!("; stopped early: {why}");
    }
    text
}

impl Explorer {
    /// The first curve and the plot's frequency range as engine speeds in the units' order
    /// [rpm]: what a run-up and the engine orders span.
    pub(super) fn plot_speeds(&self) -> Result<(&crate::model::grid::Curve, f64, f64), String> {
        let curve = self
            .curves()
            .first()
            .ok_or("no curve: the design has no steady state here")?;
        let rpm = units::XUnit::Rpm.factor(curve.derived.omega0, self.state.order);
        Ok((
            curve,
            rpm * self.state.gamma_min,
            rpm * self.state.gamma_max,
        ))
    }

    /// The run-up the controls ask for on the current design and range, or why there is none.
    pub(super) fn runup_key(&self) -> Result<RunUpKey, String> {
        let (curve, lo, hi) = self.plot_speeds()?;
        let order = self.state.order;
        let rate = self
            .runup
            .rate
            .unwrap_or_else(|| round2((hi - lo) / DEFAULT_SECONDS));
        let (from, to) = if self.runup.down { (hi, lo) } else { (lo, hi) };
        // four rows a revolution: a fast ramp's line is drawn smooth
        let spec = RunUpSpec {
            rows_per_rev: ROWS_PER_REV,
            ..RunUpSpec::new(from, to, rate, order)
        };
        spec.validate().map_err(|e| e.to_string())?;
        Ok(RunUpKey {
            params: curve.params,
            spec,
        })
    }

    /// Starts the run-up the controls ask for (the status line says why where it cannot).
    pub fn start_runup(&mut self, ctx: &egui::Context) {
        match self.runup_key() {
            Ok(key) => {
                self.runup.rate = Some(key.spec.rate);
                match Job::start(key, repaint_of(ctx)) {
                    Ok(job) => self.runup.job = Some(job),
                    Err(e) => self.status = Some(Status::Error(format!("run-up: {e}"))),
                }
            }
            Err(e) => self.status = Some(Status::Error(format!("run-up: {e}"))),
        }
    }

    /// Adopts a finished run-up; cancels one whose design, range or order changed.
    pub(super) fn poll_runup(&mut self) {
        let Some(key) = self.runup.job.as_ref().map(|j| j.key) else {
            return;
        };
        // (controls that make no run for now, a rate typed half-way, leave it running)
        if self.runup_key().is_ok_and(|k| !same_run(&k, &key)) {
            self.runup.job = None;
            self.status = Some(Status::Info(
                "run-up cancelled: the design, its range or the order changed".into(),
            ));
            return;
        }
        let Some(job) = &mut self.runup.job else {
            return;
        };
        let result = match job.task.poll() {
            Poll::Running => return,
            Poll::Done(r) => r,
            Poll::Lost => Err("the run-up stopped without a result".into()),
        };
        self.runup.job = None;
        match result {
            Ok(shown) => {
                // the steady curve's own resonance peak, in the run's speed
                let steady = self.solves.curves().first().and_then(|c| {
                    let rpm = units::XUnit::Rpm.factor(c.derived.omega0, shown.key.spec.order);
                    crate::study::claims::interior_peak(c, |s| s.a1).map(|(g, a1)| (a1, g * rpm))
                });
                self.status = Some(Status::Info(summary_text(&shown, steady)));
                self.runup.show(Some(shown));
            }
            Err(e) => self.status = Some(Status::Error(format!("run-up: {e}"))),
        }
    }

    /// Whether a run-up is under way.
    pub(super) fn runup_busy(&self) -> bool {
        self.runup.job.is_some()
    }

    /// The run-up the plot draws: the last finished one, where it is of the current design,
    /// range and order.
    pub fn runup_shown(&self) -> Option<&RunUpShown> {
        let shown = self.runup.shown.as_ref()?;
        let key = self.runup_key().ok()?;
        same_run(&shown.key, &key).then_some(shown)
    }

    /// The controls, under the frequency range: the rate, the direction, Run up (Cancel and the
    /// progress while it runs) and Clear.
    pub(super) fn runup_ui(&mut self, ui: &mut egui::Ui) {
        ui.separator();
        ui.label(egui::RichText::new("Run-up").strong())
            .on_hover_text(
                "the design run up (or coasted down) through the plot's range at a constant rate \
             in the engine order of the units (simulation, order-tracked), over the steady curves",
            );
        let offered = self.runup_key().map(|k| k.spec.rate).ok();
        ui.horizontal(|ui| {
            let mut rate = self.runup.rate.or(offered).unwrap_or(1000.0);
            // a drag moves the rate by a hundredth of itself a point
            let speed = rate * 0.01;
            let r = ui
                .add(
                    egui::DragValue::new(&mut rate)
                        .range(1e-3..=1e9)
                        .speed(speed)
                        .custom_formatter(|v, _| sig(v, 3))
                        .suffix(" rpm/s"),
                )
                .on_hover_text("the ramp's rate; drag or type");
            if r.changed() {
                self.runup.rate = Some(rate);
            }
            ui.checkbox(&mut self.runup.down, "coast down");
        });
        ui.horizontal(|ui| {
            if let Some(job) = &self.runup.job {
                let p = job.progress();
                if ui.button("Cancel").clicked() {
                    self.runup.job = None;
                    self.status = Some(Status::Info("run-up cancelled".into()));
                } else {
                    ui.add(egui::ProgressBar::new(p).show_percentage());
                }
            } else {
                if ui
                    .button("Run up")
                    .on_hover_text("simulate the ramp on a worker thread and draw it")
                    .clicked()
                {
                    self.start_runup(ui.ctx());
                }
                if self.runup.shown.is_some() && ui.button("Clear").clicked() {
                    self.runup.show(None);
                }
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::{RunUpKey, round2, same_run};
    use crate::model::DamperParams;
    use crate::model::time_domain::runup::RunUpSpec;

    #[test]
    fn a_run_stays_the_same_run_only_while_its_design_range_and_order_do() {
        let key = |p: f64, from: f64, to: f64, rate: f64, order: f64| RunUpKey {
            params: DamperParams {
                p,
                ..DamperParams::default()
            },
            spec: RunUpSpec::new(from, to, rate, order),
        };
        let a = key(6e4, 1e3, 5e3, 100.0, 2.0);
        // the other way, or another rate: the same run
        assert!(same_run(&a, &key(6e4, 5e3, 1e3, 100.0, 2.0)));
        assert!(same_run(&a, &key(6e4, 1e3, 5e3, 900.0, 2.0)));
        for b in [
            key(7e4, 1e3, 5e3, 100.0, 2.0),
            key(6e4, 1e3, 6e3, 100.0, 2.0),
            key(6e4, 1e3, 5e3, 100.0, 4.0),
        ] {
            assert!(!same_run(&a, &b), "{b:?}");
        }
    }

    #[test]
    fn the_hover_reads_the_row_nearest_the_pointer_within_the_run() {
        use super::RunUpShown;
        use crate::model::time_domain::runup::{RunUpSummary, Tracked};
        let row = |gamma: f64, a1: f64| Tracked {
            time: gamma,
            rpm: 1000.0 * gamma,
            gamma,
            a1,
            a2: 2.0 * a1,
            orders: [[0.0; 2]; 8],
            a1_half_peak_to_peak: a1,
            a2_half_peak_to_peak: a1,
        };
        let shown = RunUpShown {
            key: RunUpKey {
                params: DamperParams::default(),
                spec: RunUpSpec::new(500.0, 1500.0, 100.0, 2.0),
            },
            rows: vec![row(0.5, 0.1), row(1.0, 0.4), row(1.5, 0.2)],
            signal: Default::default(),
            summary: RunUpSummary {
                rows: 3,
                peak: None,
                settle_revs: 0,
                settled: true,
                steps: 0,
                events: 0,
                stopped: None,
            },
        };
        // plot x in units twice γ
        let a = crate::format::units::AmpUnit::Ratio;
        let line = shown.hover_line(2.1, 2.0, 1.0, a).expect("inside the run");
        assert!(line.starts_with("run-up at 100 rpm/s"), "{line}");
        assert!(
            line.contains("a1 = 0.4") && line.contains("1000 rpm"),
            "{line}"
        );
        assert!(shown.hover_line(0.9, 2.0, 1.0, a).is_none());
        assert!(shown.hover_line(3.2, 2.0, 1.0, a).is_none());
        // a run that stopped before its first row says why
        let mut empty = shown;
        empty.rows.clear();
        empty.summary.stopped = Some("the step budget ran out at 612 rpm".into());
        let text = super::summary_text(&empty, None);
        assert_eq!(
            text,
            "run-up: no rows, it stopped early: the step budget ran out at 612 rpm"
        );
    }

    #[test]
    fn rates_are_offered_to_two_digits() {
        assert_eq!(round2(9_683.7), 9_700.0);
        assert_eq!(round2(764.2), 760.0);
        assert_eq!(round2(0.0123), 0.012);
    }
}
