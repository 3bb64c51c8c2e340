//! Time-domain validation of the current curve on a worker thread: progress, cancel, and a
//! parameter change cancels it; once done, a one-line summary of its gap to the curve's solver.

use super::Explorer;
use super::status::Status;
use super::task::{Poll, Repaint, Task, repaint_of};
use crate::format::units::XUnit;
use crate::model::DamperParams;
use crate::model::grid::Curve;
use crate::model::time_domain::{self, SimOptions, SimResult};

/// Most points a validation simulates: the grid is thinned to this.
const VALIDATION_POINTS: usize = 40;

pub struct Validation {
    pub params: DamperParams,
    pub gammas: Vec<f64>,
    task: Task<Result<Vec<SimResult>, String>>,
}

impl Validation {
    /// Starts simulating `params` at each γ; `repaint` is called as points finish.
    pub fn start(
        params: DamperParams,
        gammas: Vec<f64>,
        repaint: Repaint,
    ) -> Result<Validation, String> {
        let g = gammas.clone();
        let task = Task::spawn("validation", repaint, move |c| {
            // the control wakes the window at each point simulated
            let run = || {
                time_domain::sweep(&params, &g, &SimOptions::default(), c)
                    .map_err(|e| e.to_string())
            };
            // its own workers, so the UI's solves never queue behind long simulations
            match rayon::ThreadPoolBuilder::new().build() {
                Ok(pool) => pool.install(run),
                Err(_) => run(),
            }
        })?;
        Ok(Validation {
            params,
            gammas,
            task,
        })
    }

    pub fn progress(&self) -> f32 {
        self.task.done() as f32 / self.gammas.len().max(1) as f32
    }

    /// The finished result, once.
    fn take(&mut self) -> Option<Result<Vec<SimResult>, String>> {
        match self.task.poll() {
            Poll::Running => None,
            Poll::Done(r) => Some(r),
            Poll::Lost => Some(Err("the simulation stopped without a result".into())),
        }
    }
}

/// The validator: the time-domain check of the first curve on its worker, and its last result.
#[derive(Default)]
pub struct Validator {
    running: Option<Validation>,
    /// The last validation's simulated points, with the parameters they were simulated for.
    pub validated: Option<(DamperParams, Vec<SimResult>)>,
}

impl Validator {
    /// Starts simulating `curve` at up to `VALIDATION_POINTS` of its γ, forgetting the last
    /// result.
    pub fn start(&mut self, curve: &Curve, repaint: Repaint) -> Result<(), String> {
        let step = curve.points.len().div_ceil(VALIDATION_POINTS).max(1);
        let gammas: Vec<f64> = curve.points.iter().step_by(step).map(|p| p.gamma).collect();
        self.validated = None;
        self.running = Some(Validation::start(curve.params, gammas, repaint)?);
        Ok(())
    }

    /// The validation under way, if any.
    pub fn running(&self) -> Option<&Validation> {
        self.running.as_ref()
    }

    /// Stops the validation under way (dropping it cancels its task).
    pub fn stop(&mut self) {
        self.running = None;
    }

    /// Where the validation under way has finished: what the status line says of it, and
    /// whether it brought new points to draw.
    fn poll(&mut self, first: Option<&Curve>, unit: XUnit, order: f64) -> Option<(Status, bool)> {
        let v = self.running.as_mut()?;
        let r = v.take()?;
        let params = v.params;
        self.running = None;
        Some(match r {
            Ok(results) => {
                let gap = largest_gap(first, &results, unit, order);
                self.validated = Some((params, results));
                (Status::Info(gap), true)
            }
            Err(e) => (Status::Error(format!("validation: {e}")), false),
        })
    }

    /// The simulated points the plot marks: those of the first curve's parameters (a family's
    /// first curve, too), once they are ready.
    pub fn shown<'a>(&'a self, curves: &[Curve]) -> Option<&'a [SimResult]> {
        shown(&self.validated, curves)
    }
}

impl Explorer {
    pub(super) fn start_validation(&mut self, ctx: egui::Context) {
        let Some(curve) = self.solves.curves().first() else {
            return;
        };
        if let Err(e) = self.validator.start(curve, repaint_of(&ctx)) {
            self.status = Some(Status::Error(format!("validation: {e}")));
        }
    }

    pub(super) fn poll_validation(&mut self) {
        let (unit, order) = (self.state.x_unit, self.state.order);
        if let Some((status, fresh)) =
            self.validator
                .poll(self.solves.curves().first(), unit, order)
        {
            self.status = Some(status);
            if fresh {
                self.validations += 1;
            }
        }
    }

    /// The simulated points the plot marks (see [`Validator::shown`]).
    pub fn validation_shown(&self) -> Option<&[SimResult]> {
        self.validator.shown(self.solves.curves())
    }
}

fn shown<'a>(
    validated: &'a Option<(DamperParams, Vec<SimResult>)>,
    curves: &[Curve],
) -> Option<&'a [SimResult]> {
    let first = curves.first().map(|c| c.params);
    validated
        .as_ref()
        .filter(|(p, _)| Some(*p) == first)
        .map(|(_, r)| r.as_slice())
}

/// The largest relative gap between simulation and the curve's solver, as a sentence.
/// Where it lies is given in the unit the plot shows (`unit`, engine `order`).
fn largest_gap(curve: Option<&Curve>, results: &[SimResult], unit: XUnit, order: f64) -> String {
    let Some(curve) = curve else {
        return String::new();
    };
    let mut worst = (0.0f64, 0.0f64, "a2");
    for r in results {
        let Some(p) = curve.points.iter().min_by(|a, b| {
            (a.gamma - r.gamma)
                .abs()
                .total_cmp(&(b.gamma - r.gamma).abs())
        }) else {
            continue;
        };
        let Some(s) = p
            .solutions
            .iter()
            .min_by(|a, b| (a.a2 - r.a2).abs().total_cmp(&(b.a2 - r.a2).abs()))
        else {
            continue;
        };
        for (name, hb, td) in [("a1", s.a1, r.a1), ("a2", s.a2, r.a2)] {
            let g = (td / hb - 1.0).abs();
            if g > worst.0 {
                worst = (g, r.gamma, name);
            }
        }
    }
    let unconverged = results.iter().filter(|r| !r.converged).count();
    format!(
        "validated {} points: largest gap between simulation and {} {:.1} % ({} at {}){}",
        results.len(),
        curve.solver.description(),
        100.0 * worst.0,
        worst.2,
        unit.at(worst.1, Some(curve.derived.omega0), order),
        if unconverged > 0 {
            format!("; {unconverged} did not converge")
        } else {
            String::new()
        }
    )
}
