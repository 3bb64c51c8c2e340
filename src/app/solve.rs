//! The solve cache: the curves are re-solved only when the inputs of a solve change.

use std::time::Instant;

use super::Explorer;
use super::status::Status;
use crate::model::claims;
use crate::model::solver::SolverSpec;
use crate::model::sweep;

impl Explorer {
    /// Re-solves when the parameters, the family or the grid changed; keeps the last good curves
    /// (and says why) when the new inputs cannot be solved.
    pub fn solve_if_needed(&mut self) {
        let inputs = match self.state.solve_inputs() {
            Ok(i) => i,
            Err(e) => {
                self.solve_error = Some(e.to_string());
                self.inputs_invalid = true;
                return;
            }
        };
        if self.solved.as_ref() == Some(&inputs) {
            // back to inputs already solved: their curves are the ones shown
            if std::mem::take(&mut self.inputs_invalid) {
                self.solve_error = self.last_solve_error.clone();
            }
            return;
        }
        self.inputs_invalid = false;
        // cancel first: the validation's workers would otherwise delay this solve
        let first = inputs.specs.first().map(|s| s.params);
        if self
            .validation
            .as_ref()
            .is_some_and(|v| Some(v.params) != first)
        {
            self.validation = None; // dropping cancels it
            self.status = Some(Status::Info(
                "validation cancelled: the parameters changed".into(),
            ));
        }
        let t = Instant::now();
        match sweep::solve_family(&inputs.specs, &inputs.grid, &SolverSpec::default()) {
            Ok(c) => {
                self.curves = c;
                self.solve_error = None;
            }
            Err(e) => self.solve_error = Some(e.to_string()),
        }
        self.last_solve_error = self.solve_error.clone();
        self.solve_seconds = t.elapsed().as_secs_f64();
        self.solved = Some(inputs);
        self.generation += 1;
        self.claims = claims::evaluate(
            &self.curves,
            self.state.family.as_ref().map(|f| f.values.as_slice()),
        );
    }
}
