//! The data every solver takes and returns: the γ grid, one curve's specification, the steady
//! states found at each γ, and the curve. A leaf: it knows no solver.

use super::ModelError;
use super::params::{Backbone, Coupling, DamperParams, Derived};
use super::steady::SteadyState;

/// A grid of frequency ratios γ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GammaGrid {
    pub min: f64,
    pub max: f64,
    pub n: usize,
    pub log: bool,
}

impl Default for GammaGrid {
    fn default() -> Self {
        GammaGrid {
            min: 0.05,
            max: 5.0,
            n: 500,
            log: false,
        }
    }
}

impl GammaGrid {
    pub const MAX_POINTS: usize = 1_000_000;
    /// The accepted γ range (model docs §10): below it the oil and friction terms are lost
    /// against ω² in f64, above it no damper runs.
    pub const MIN_GAMMA: f64 = 1e-4;
    pub const MAX_GAMMA: f64 = 1e4;

    pub fn new(min: f64, max: f64, n: usize, log: bool) -> Result<GammaGrid, ModelError> {
        let g = GammaGrid { min, max, n, log };
        g.validate()?;
        Ok(g)
    }

    /// One γ.
    pub fn single(gamma: f64) -> Result<GammaGrid, ModelError> {
        GammaGrid::new(gamma, gamma, 1, false)
    }

    /// Parses `MIN:MAX:N`, or a single `G` (one point).
    pub fn parse(text: &str, log: bool) -> Result<GammaGrid, ModelError> {
        let bad = || {
            ModelError::Malformed(format!(
                "γ '{text}' is neither a number G nor a range MIN:MAX:N"
            ))
        };
        let number = |s: &str| s.trim().parse::<f64>().map_err(|_| bad());
        let parts: Vec<&str> = text.split(':').collect();
        match parts.as_slice() {
            [g] => GammaGrid::single(number(g)?),
            [a, b, c] => {
                let n: usize = c.trim().parse().map_err(|_| {
                    ModelError::Malformed(format!(
                        "γ range '{text}': N = '{}' is not a whole number of points",
                        c.trim()
                    ))
                })?;
                let (min, max) = (number(a)?, number(b)?);
                if n == 1 && min != max {
                    // one point of a range would silently be its MIN alone
                    return Err(ModelError::Malformed(format!(
                        "γ range '{text}' has one point: give N ≥ 2 points, or the one γ alone"
                    )));
                }
                GammaGrid::new(min, max, n, log)
            }
            _ => Err(bad()),
        }
    }

    pub fn validate(&self) -> Result<(), ModelError> {
        let (lo, hi) = (Self::MIN_GAMMA, Self::MAX_GAMMA);
        for v in [self.min, self.max] {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Err(ModelError::OutOfRange {
                    key: "γ",
                    value: v,
                    range: format!("[{lo:e}, {hi:e}] (γ = ω/ω0)"),
                });
            }
        }
        if self.max < self.min || (self.n > 1 && self.max == self.min) {
            return Err(ModelError::Malformed(format!(
                "γ range {}:{} is empty (MIN must be below MAX)",
                self.min, self.max
            )));
        }
        if self.n == 0 || self.n > Self::MAX_POINTS {
            return Err(ModelError::Malformed(format!(
                "γ range needs between 1 and {} points, not {}",
                Self::MAX_POINTS,
                self.n
            )));
        }
        Ok(())
    }

    pub fn value(&self, i: usize) -> f64 {
        // the ends exactly: exp(ln(x)) need not be x
        if i == 0 || self.n == 1 {
            return self.min;
        }
        if i + 1 == self.n {
            return self.max;
        }
        let t = i as f64 / (self.n - 1) as f64;
        if self.log {
            (self.min.ln() + t * (self.max.ln() - self.min.ln())).exp()
        } else {
            self.min + t * (self.max - self.min)
        }
    }

    pub fn values(&self) -> Vec<f64> {
        (0..self.n).map(|i| self.value(i)).collect()
    }

    /// The same range with at most `n` points (for coarse passes while a slider moves).
    pub fn thinned(&self, n: usize) -> GammaGrid {
        GammaGrid {
            n: self.n.min(n.max(2)),
            ..*self
        }
    }
}

/// Which steady-state solver produced a curve.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Solver {
    /// The paper's quartic (model docs §4), `printed` + `microslip` only.
    ClosedForm,
    /// First-harmonic balance with slow-flow stability (§4, §10).
    HarmonicBalance,
    /// Multi-harmonic balance with Hill stability (§10).
    MultiHarmonic,
}

impl Solver {
    pub const ALL: [Solver; 3] = [
        Solver::ClosedForm,
        Solver::HarmonicBalance,
        Solver::MultiHarmonic,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Solver::ClosedForm => "closed-form",
            Solver::HarmonicBalance => "hb",
            Solver::MultiHarmonic => "mhb",
        }
    }

    /// In words, for messages.
    pub fn description(self) -> &'static str {
        match self {
            Solver::ClosedForm => "the closed form",
            Solver::HarmonicBalance => "first-harmonic balance",
            Solver::MultiHarmonic => "multi-harmonic balance",
        }
    }

    /// In a legend, words a designer reads.
    pub fn legend(self) -> &'static str {
        match self {
            Solver::ClosedForm => "first harmonic, closed form",
            Solver::HarmonicBalance => "first harmonic",
            Solver::MultiHarmonic => "multi-harmonic",
        }
    }

    pub fn parse(text: &str) -> Result<Solver, ModelError> {
        Solver::ALL
            .into_iter()
            .find(|s| s.name() == text)
            .ok_or_else(|| ModelError::UnknownVariant {
                what: "solver",
                value: text.to_string(),
                allowed: "closed-form, hb, mhb",
            })
    }

    /// The solver used wherever the user names none: multi-harmonic balance, the one that
    /// agrees with the simulation (model docs §10).
    pub const DEFAULT: Solver = Solver::MultiHarmonic;

    /// The paper's approximation, as "first harmonic" chooses it: the closed form where it
    /// applies, first-harmonic balance elsewhere, and multi-harmonic balance for the capped
    /// backbone with a mean torque, which the others cannot represent where the discs ratchet
    /// (model docs §9).
    pub fn first_harmonic_for(params: &DamperParams) -> Solver {
        let ms = params.derived().map_or(f64::INFINITY, |d| d.ms);
        if params.backbone == Backbone::Capped && params.mean_disc_torque(ms) != 0.0 {
            Solver::MultiHarmonic
        } else if params.coupling == Coupling::Printed && params.backbone == Backbone::Microslip {
            Solver::ClosedForm
        } else {
            Solver::HarmonicBalance
        }
    }
}

/// One curve to compute: a label and its parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct CurveSpec {
    pub label: String,
    pub params: DamperParams,
}

/// Every steady state found at one γ, and, where there is none, why.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    pub gamma: f64,
    pub solutions: Vec<SteadyState>,
    /// Set exactly when `solutions` is empty.
    pub why: Option<String>,
}

impl Point {
    pub fn new(gamma: f64, solutions: Vec<SteadyState>) -> Point {
        let why = solutions
            .is_empty()
            .then(|| format!("no steady state was found at γ = {gamma}"));
        Point {
            gamma,
            solutions,
            why,
        }
    }

    /// A point with no solution, and the reason.
    pub fn none(gamma: f64, why: impl Into<String>) -> Point {
        Point {
            gamma,
            solutions: Vec::new(),
            why: Some(why.into()),
        }
    }
}

/// A computed resonance curve.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    pub label: String,
    pub params: DamperParams,
    pub derived: Derived,
    pub solver: Solver,
    pub points: Vec<Point>,
}
/// Points of the coarse scan of a band (log-spaced, both ends included), which the band
/// studies and multi-harmonic balance's band extremum share.
pub const SCAN_POINTS: usize = 48;

/// The scan's grid of a band: [`SCAN_POINTS`] log-spaced γ.
pub fn scan_grid(min: f64, max: f64) -> GammaGrid {
    GammaGrid {
        min,
        max,
        n: SCAN_POINTS,
        log: true,
    }
}
