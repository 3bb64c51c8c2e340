//! The solve cache: the curves are re-solved only when the inputs of a solve change. A solve
//! that fits in a frame (the closed form, first-harmonic balance on a moderate grid) runs in
//! it; the others run on the worker ([`super::worker`]), a preview while a slider is dragged and
//! the full answer after, with the last curves left on screen meanwhile.

use std::time::Instant;

use super::Explorer;
use super::state::{AppState, SolveInputs};
use super::status::Status;
use super::worker::{Job, SolveWorker};
use crate::model::grid::{Curve, Solver};
use crate::numerics::control::Control;
use crate::study::claims;
use crate::study::sweep;

/// The longest solve the frame takes on itself [s]: past it the worker solves.
const FRAME_BUDGET: f64 = 0.004;

/// A solve's cost before it runs [s], from the bench's medians on this project's 2-core machine
/// with margin: the closed form 0.04 µs a point, continuation 2.8 µs a point, multi-harmonic
/// balance 0.5 ms a point (a point with the cap and a mean torque can cost more: 12 curves of
/// 20 000 points took 188 s where this says 120 s).
fn expected_seconds(inputs: &SolveInputs) -> f64 {
    let n = inputs.grid.n as f64;
    inputs
        .specs
        .iter()
        .map(|c| match inputs.solver.resolve(&c.params) {
            Solver::ClosedForm => 1e-7 * n,
            Solver::HarmonicBalance => 4e-6 * n + 5e-4,
            Solver::MultiHarmonic => 5e-4 * n,
        })
        .sum()
}

impl SolveInputs {
    /// What solving these takes, about \[s\] (see `expected_seconds`).
    pub fn expected_seconds(&self) -> f64 {
        expected_seconds(self)
    }
}

/// The paper's first harmonic of the current inputs, drawn faded behind the curves where
/// `first_harmonic_overlay` asks for it.
#[derive(Default)]
pub struct FirstHarmonicOverlay {
    curves: Vec<Curve>,
    /// The inputs the curves were solved for.
    inputs: Option<SolveInputs>,
    /// Counts changes of the curves: part of the resonance plot's key.
    generation: u64,
}

impl FirstHarmonicOverlay {
    pub fn curves(&self) -> &[Curve] {
        &self.curves
    }

    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// Solves the overlay of `state` where it changed: in the frame (it is fast: the closed
    /// form, or first-harmonic balance), each curve whose first harmonic would itself need
    /// multi-harmonic balance (the cap with a mean torque) left out. While a slider is dragged
    /// it waits for the drag's end where it would not fit a frame.
    fn update(&mut self, state: &AppState, dragging: bool) {
        let wanted = state.first_harmonic_overlay && state.solver.multi;
        if !wanted && self.inputs.is_none() {
            return;
        }
        let inputs = match wanted.then(|| state.solve_inputs()) {
            Some(Ok(mut i)) => {
                i.solver = crate::model::solver::SolverSpec::first_harmonic();
                let solver = i.solver;
                i.specs
                    .retain(|c| solver.resolve(&c.params) != Solver::MultiHarmonic);
                Some(i)
            }
            _ => None,
        };
        if inputs == self.inputs {
            return;
        }
        let Some(inputs) = inputs else {
            self.curves.clear();
            self.inputs = None;
            self.generation += 1;
            return;
        };
        if dragging && expected_seconds(&inputs) > FRAME_BUDGET {
            return;
        }
        // where the paper's approximation has no answer the overlay is simply absent: the
        // accurate curves and their messages are what the view is about
        self.curves =
            sweep::solve_family(&inputs.specs, &inputs.grid, &inputs.solver).unwrap_or_default();
        self.inputs = Some(inputs);
        self.generation += 1;
    }
}

/// The curves shown and how they came: the solve cache. It re-solves only when the inputs of a
/// solve change, in the frame where that fits one and on the worker where not (a preview while
/// a slider is dragged, the full answer after); the last good curves stay shown, with the reason,
/// where new inputs cannot be solved.
#[derive(Default)]
pub struct Solves {
    curves: Vec<Curve>,
    /// The inputs the curves answer (not a preview's).
    solved: Option<SolveInputs>,
    error: Option<String>,
    /// The error of the last solve itself, and whether the inputs now cannot be solved at all.
    last_error: Option<String>,
    inputs_invalid: bool,
    seconds: f64,
    /// The paper's claims on the curves, evaluated once per solve.
    claims: Vec<claims::Claim>,
    /// Counts solves: part of the resonance plot's key.
    generation: u64,
    /// Solves that do not fit in a frame, off the UI thread (started at the first such solve).
    worker: Option<SolveWorker>,
    /// What the worker was last asked for.
    requested: Option<Job>,
    /// The curves shown are a preview of it.
    preview: bool,
}

impl Solves {
    pub fn curves(&self) -> &[Curve] {
        &self.curves
    }

    /// Why the current inputs have no curves of their own, if so.
    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    /// How long the last solve took, in seconds.
    pub fn seconds(&self) -> f64 {
        self.seconds
    }

    pub fn claims(&self) -> &[claims::Claim] {
        &self.claims
    }

    pub fn generation(&self) -> u64 {
        self.generation
    }

    pub fn preview(&self) -> bool {
        self.preview
    }

    /// A solve is under way on the worker (the curves shown are older, or a preview).
    pub fn solving(&self) -> bool {
        self.worker.as_ref().is_some_and(|w| w.busy()) || self.preview
    }

    /// The curves shown are the full answer to `state`'s inputs (or they cannot be solved and
    /// say why).
    pub fn settled(&self, state: &AppState) -> bool {
        !self.solving()
            && match state.solve_inputs() {
                Ok(inputs) => self.solved.as_ref() == Some(&inputs),
                Err(_) => true,
            }
    }

    /// The window the worker wakes as a solve ends.
    pub fn set_repaint(&self, ctx: &egui::Context) {
        if let Some(w) = &self.worker {
            w.set_repaint(ctx);
        }
    }

    /// What is to be solved for `state` now, having taken the worker's finished solve: `None`
    /// where the curves shown answer it (back to inputs already solved: their error is said
    /// again), or where it cannot be solved (the error says why).
    pub fn wanted(&mut self, state: &AppState) -> Option<SolveInputs> {
        let inputs = match state.solve_inputs() {
            Ok(i) => i,
            Err(e) => {
                self.error = Some(e.to_string());
                self.inputs_invalid = true;
                return None;
            }
        };
        self.adopt_finished(&inputs, state);
        if self.solved.as_ref() == Some(&inputs) {
            if std::mem::take(&mut self.inputs_invalid) {
                self.error = self.last_error.clone();
            }
            return None;
        }
        self.inputs_invalid = false;
        Some(inputs)
    }

    /// Solves `inputs` (of `state`): in the frame where `in_frame` or where it fits one, else on
    /// the worker, a preview where `dragging`.
    pub fn start(&mut self, inputs: SolveInputs, state: &AppState, in_frame: bool, dragging: bool) {
        if in_frame || expected_seconds(&inputs) <= FRAME_BUDGET {
            // a slower solve of older inputs (another solver, say) would keep the spinner on
            if self.requested.take().is_some()
                && let Some(w) = &mut self.worker
            {
                w.cancel();
            }
            self.solve_here(inputs, state, &Control::default());
            return;
        }
        let job = Job {
            inputs,
            preview: dragging,
        };
        if self.requested.as_ref() != Some(&job) {
            let w = self.worker.get_or_insert_with(SolveWorker::new);
            if !w.available() {
                // no thread to be had: in the frame, as before
                let t = Instant::now();
                let result =
                    sweep::solve_family(&job.inputs.specs, &job.inputs.grid, &job.inputs.solver)
                        .map_err(|e| e.to_string());
                self.show(job.inputs, state, result, t.elapsed().as_secs_f64(), false);
                return;
            }
            w.request(job.clone());
            self.requested = Some(job);
        }
    }

    /// Solves `inputs` on this thread and shows them, counting the points by `control`.
    pub fn solve_here(&mut self, inputs: SolveInputs, state: &AppState, control: &Control) {
        let t = Instant::now();
        let result =
            sweep::solve_family_reporting(&inputs.specs, &inputs.grid, &inputs.solver, control)
                .map_err(|e| e.to_string());
        self.show(inputs, state, result, t.elapsed().as_secs_f64(), false);
    }

    /// Takes the worker's finished solve: shown if it is of the current inputs (a preview until
    /// the full one comes), dropped if they have changed since.
    fn adopt_finished(&mut self, inputs: &SolveInputs, state: &AppState) {
        let Some(done) = self.worker.as_mut().and_then(SolveWorker::take) else {
            return;
        };
        if &done.job.inputs != inputs {
            return;
        }
        let preview = done.job.preview;
        if !preview && self.requested.as_ref() == Some(&done.job) {
            self.requested = None;
        }
        self.show(done.job.inputs, state, done.result, done.seconds, preview);
    }

    /// Shows a solve's curves (or keeps the last ones and says why there are none).
    fn show(
        &mut self,
        inputs: SolveInputs,
        state: &AppState,
        result: Result<Vec<Curve>, String>,
        seconds: f64,
        preview: bool,
    ) {
        match result {
            Ok(c) => {
                self.curves = c;
                self.error = None;
            }
            Err(e) => self.error = Some(e),
        }
        self.last_error = self.error.clone();
        self.seconds = seconds;
        self.preview = preview;
        // a preview leaves the inputs unsolved: the full solve follows once the drag ends
        self.solved = (!preview).then_some(inputs);
        self.generation += 1;
        self.claims = claims::evaluate(
            &self.curves,
            state.family.as_ref().map(|f| f.values.as_slice()),
        );
    }
}

impl Explorer {
    /// The first-harmonic overlay of the current inputs, where it changed.
    pub fn first_harmonic_if_needed(&mut self) {
        self.first_harmonic.update(&self.state, self.dragging);
    }

    /// Solves the current inputs here and now, telling `progress` as chunks finish; inputs
    /// that cannot be solved are left to [`Explorer::solve_if_needed`] to explain.
    pub(super) fn solve_now(&mut self, progress: &(dyn Fn(usize, usize) + Sync)) {
        if let Ok(inputs) = self.state.solve_inputs() {
            let control = Control::reporting(progress);
            self.solves.solve_here(inputs, &self.state, &control);
        }
    }

    /// Re-solves when the parameters, the family, the grid or the solver changed; a validation
    /// of other parameters is cancelled first (its workers would otherwise delay the solve).
    pub fn solve_if_needed(&mut self) {
        let Some(inputs) = self.solves.wanted(&self.state) else {
            return;
        };
        let first = inputs.specs.first().map(|s| s.params);
        if self
            .validator
            .running()
            .is_some_and(|v| Some(v.params) != first)
        {
            self.validator.stop();
            self.status = Some(Status::Info(
                "validation cancelled: the parameters changed".into(),
            ));
        }
        self.solves
            .start(inputs, &self.state, self.synchronous, self.dragging);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cheap_solves_fit_in_a_frame_and_multi_harmonic_ones_do_not() {
        let mut st = AppState::default();
        // the default, multi-harmonic balance, runs on the worker
        assert!(expected_seconds(&st.solve_inputs().unwrap()) > 10.0 * FRAME_BUDGET);
        st.solver.multi = false;
        assert!(expected_seconds(&st.solve_inputs().unwrap()) < FRAME_BUDGET);
        st.params.coupling = crate::model::Coupling::Housing;
        assert!(expected_seconds(&st.solve_inputs().unwrap()) < FRAME_BUDGET);
    }
}
