//! The robust optimum: the value of one key that is best at a percentile of the objective
//! over a tolerance study's samples (the 95th of a peak to be kept low, the 5th of a work to be
//! kept high), rather than at the nominal design.
//!
//! At each value x the design about x is solved (from the scan's neighbour, as `optimize`
//! does), then each sample about it from that answer; the samples are the same points of the
//! unit cube at every x (common random numbers), so the percentile's curve is as smooth as the
//! objective's and Brent's method refines it as it does the nominal one. A relative spread of
//! the optimised key follows x. The study's limits apply to the design about x.

use rayon::prelude::*;

use super::ToleranceSpec;
use super::stats::percentile;
use crate::model::ModelError;
use crate::numerics::control::Control;
use crate::study::objective::{Evaluation, Flags, Warm};
use crate::study::optimize::{self, Optimization, OptimizeSpec, Stage};

/// The least share of samples that must have an answer for a percentile to be given.
pub const MIN_ANSWERED: f64 = 0.9;

/// A percentile of the objective over the samples of a tolerance study.
#[derive(Clone, Debug)]
pub struct Robust {
    /// The spreads and samples (its base and objectives are the optimisation's).
    pub tolerance: ToleranceSpec,
    /// 0 < q < 100.
    pub percentile: f64,
}

impl Robust {
    pub fn new(tolerance: ToleranceSpec, percentile: f64) -> Result<Robust, ModelError> {
        if !(percentile > 0.0 && percentile < 100.0) {
            return Err(ModelError::Malformed(format!(
                "--percentile {percentile}: give a percentile between 0 and 100 (95: the worst \
                 twentieth of a figure to keep low; 5: of a figure to keep high)"
            )));
        }
        Ok(Robust {
            tolerance,
            percentile,
        })
    }

    /// The percentile over the samples about the design with the key at x; the warm start
    /// handed on is the design's own.
    pub fn evaluate_from(
        &self,
        spec: &OptimizeSpec,
        x: f64,
        warm: Option<&Warm>,
    ) -> (Evaluation, Option<Warm>) {
        let base = match spec.base.with(spec.key, x) {
            Ok(p) => p,
            Err(e) => return (Evaluation::none(e.to_string()), None),
        };
        let (nominal, nominal_warm) = spec.study.evaluate_from(&base, warm);
        let about = match self.tolerance.about(base) {
            Ok(t) => t,
            Err(e) => return (Evaluation::none(e.to_string()), nominal_warm),
        };
        // the samples about x as a tolerance study solves them, from x's own answer
        let start = super::Nominal {
            evals: vec![nominal.clone()],
            warms: vec![nominal_warm.clone()],
        };
        let values: Vec<Option<f64>> = (0..about.samples)
            .into_par_iter()
            .map(|j| about.evaluate(j, &start).values[0])
            .collect();
        let mut answered: Vec<f64> = values.into_iter().flatten().collect();
        answered.sort_by(f64::total_cmp);
        let n = about.samples;
        if (answered.len() as f64) < MIN_ANSWERED * n as f64 {
            let mut e = Evaluation::none(format!(
                "only {} of the {n} samples about {} have an answer",
                answered.len(),
                super::describe(spec.key, &base)
            ));
            e.limits = nominal.limits;
            return (e, nominal_warm);
        }
        let value = percentile(&answered, self.percentile);
        let flags = Flags(nominal.flags.0 & !Flags::NO_ANSWER.0);
        (
            Evaluation {
                value,
                gamma: None,
                error_estimate: None,
                flags,
                why: None,
                ..nominal
            },
            nominal_warm,
        )
    }
}

/// The robust optimum: [`optimize::optimize_reporting`] of the percentile.
pub fn optimize_robust(
    spec: &OptimizeSpec,
    robust: &Robust,
    control: &Control,
    progress: &(dyn Fn(Stage) + Sync),
) -> Option<Result<Optimization, ModelError>> {
    optimize::optimize_by(
        spec,
        &|x, w| robust.evaluate_from(spec, x, w),
        control,
        progress,
    )
}
