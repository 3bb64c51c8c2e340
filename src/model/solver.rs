//! One interface for every steady-state solver: the closed form, first-harmonic balance and
//! multi-harmonic balance each answer "every steady state at γ" and "along a grid", and say why
//! where they have no answer. Callers (sweeps, maps, the explorer) pick one with [`solver_for`]
//! and bring their own parallelism.

use std::ops::Range;

pub use super::solver_api::{SteadySolver, SweepPlan, for_each_chunk};

use super::ModelError;
use super::closed_form::ClosedForm;
use super::grid::{Curve, CurveSpec, GammaGrid, Point, Solver};
use super::harmonic::Hb;
use super::mhb::solve::MhbSolver;
use super::mhb::{Mhb, MhbSettings};
use super::params::{Backbone, DamperParams};
use super::steady::SteadyState;
use crate::format::approx;
use crate::numerics::continuation::Segments;

/// Which solver, and its settings.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolverSpec {
    /// `None`: [`Solver::DEFAULT`], or the first harmonic where `first_harmonic` is set.
    pub kind: Option<Solver>,
    /// With `kind` `None`: the paper's approximation ([`Solver::first_harmonic_for`]) instead
    /// of the default.
    pub first_harmonic: bool,
    /// How many harmonics multi-harmonic balance keeps.
    pub mhb: MhbSettings,
}

impl From<Option<Solver>> for SolverSpec {
    fn from(kind: Option<Solver>) -> Self {
        SolverSpec {
            kind,
            ..SolverSpec::default()
        }
    }
}

impl SolverSpec {
    /// The first harmonic, as the explorer's "first harmonic" chooses it per parameter set.
    pub fn first_harmonic() -> SolverSpec {
        SolverSpec {
            first_harmonic: true,
            ..SolverSpec::default()
        }
    }

    /// The solver this spec picks for `params`.
    pub fn resolve(&self, params: &DamperParams) -> Solver {
        match (self.kind, self.first_harmonic) {
            (Some(kind), _) => kind,
            (None, true) => Solver::first_harmonic_for(params),
            (None, false) => Solver::DEFAULT,
        }
    }
}

/// The solver `spec` asks for, for `params`; `Err` names what the user can change.
pub fn solver_for(
    params: &DamperParams,
    spec: &SolverSpec,
) -> Result<Box<dyn SteadySolver>, ModelError> {
    let mean = steady_state_exists(params)?;
    match spec.resolve(params) {
        Solver::ClosedForm => Ok(Box::new(ClosedFormSolver {
            cf: ClosedForm::new(params)?,
            hb: Hb::new(params)?,
            check: FirstHarmonicCheck::new(params),
        })),
        Solver::HarmonicBalance => Ok(Box::new(HbSolver {
            hb: Hb::new(params)?,
            mean_torque: mean,
            check: FirstHarmonicCheck::new(params),
        })),
        Solver::MultiHarmonic => Ok(Box::new(multi_harmonic(params, spec.mhb)?)),
    }
}

/// First-harmonic balance without the error check of its states (a multi-harmonic solve each):
/// for a sweep that only places peaks, as the outline of a band whose peaks are followed.
pub fn first_harmonic_outline(params: &DamperParams) -> Result<Box<dyn SteadySolver>, ModelError> {
    let mean = steady_state_exists(params)?;
    Ok(Box::new(HbSolver {
        hb: Hb::new(params)?,
        mean_torque: mean,
        check: FirstHarmonicCheck(None),
    }))
}

/// The multi-harmonic solver itself (what `solver_for` boxes), for the code that needs its
/// solutions and not only its points.
pub fn multi_harmonic(params: &DamperParams, mhb: MhbSettings) -> Result<MhbSolver, ModelError> {
    steady_state_exists(params)?;
    MhbSolver::new(Mhb::new(params, mhb)?)
}

/// The mean friction torque Mm·I2/(I1 + I2 + I3) [N m], or why no steady state exists.
fn steady_state_exists(params: &DamperParams) -> Result<f64, ModelError> {
    let derived = params.derived()?;
    let mean = params.mean_disc_torque(derived.ms);
    if params.backbone == Backbone::Capped && mean.abs() >= derived.ms {
        return Err(ModelError::NoSteadyState(format!(
            "no steady state exists: the mean engine torque puts a mean torque of {} N m on the \
             discs (Mm·I2/(I1 + I2 + I3)), at or beyond their slip torque Ms = {} N m, so they \
             slip ever faster (model docs §9)",
            approx(mean),
            approx(derived.ms)
        )));
    }
    Ok(mean)
}

/// Solves one curve on a grid.
pub fn solve_curve(
    spec: &CurveSpec,
    grid: &GammaGrid,
    solver: &SolverSpec,
) -> Result<Curve, ModelError> {
    solve_curve_reporting(spec, grid, solver, &|_| {})
}

/// As [`solve_curve`], telling `points_done` the points of each finished chunk.
pub fn solve_curve_reporting(
    spec: &CurveSpec,
    grid: &GammaGrid,
    solver: &SolverSpec,
    points_done: &dyn Fn(usize),
) -> Result<Curve, ModelError> {
    grid.validate()?;
    let derived = spec.params.derived()?;
    let s = solver_for(&spec.params, solver)?;
    Ok(Curve {
        label: spec.label.clone(),
        params: spec.params,
        derived,
        solver: s.kind(),
        points: s.sweep_reporting(grid, points_done),
    })
}

/// Tolerance on the residual ‖F‖ (scaled by the excitation) of an accepted first-harmonic state.
pub const FIRST_HARMONIC_TOL: f64 = 1e-8;

/// Keeps the solutions whose residual shows them to be solutions; where none is left, says why.
fn verified(mut p: Point) -> Point {
    let before = p.solutions.len();
    let worst = p
        .solutions
        .iter()
        .map(|s| {
            if s.is_finite() {
                s.residual
            } else {
                f64::INFINITY
            }
        })
        .fold(0.0, f64::max);
    p.solutions
        .retain(|s| s.is_finite() && s.residual <= FIRST_HARMONIC_TOL);
    if before > 0 && p.solutions.is_empty() {
        p.why = Some(format!(
            "Newton stopped at a point that fails the steady-state equations (residual {worst:.1e})"
        ));
    }
    p
}

/// How sure a first-harmonic answer is: the same motion solved again by multi-harmonic balance
/// with a few harmonics ([`Mhb::first_harmonic_error`]). Made for the states a sweep or a
/// figure reports, not for those a band scan passes over.
struct FirstHarmonicCheck(Option<Mhb>);

impl FirstHarmonicCheck {
    fn new(params: &DamperParams) -> FirstHarmonicCheck {
        FirstHarmonicCheck(Mhb::new(params, MhbSettings::default()).ok())
    }

    fn estimated(&self, hb: &Hb, mut p: Point) -> Point {
        let Some(mhb) = &self.0 else {
            return p;
        };
        for s in &mut p.solutions {
            let u = hb.vector_of(s);
            s.error_estimate = mhb.first_harmonic_error(&[u[0], u[1], u[2], u[3]], s.omega);
        }
        p
    }
}

struct ClosedFormSolver {
    cf: ClosedForm,
    hb: Hb,
    check: FirstHarmonicCheck,
}

impl ClosedFormSolver {
    /// The states of the roots, each checked in the four steady-state equations (as harmonic
    /// balance writes them, independently of the quartic) and given its slow-flow stability.
    fn verified(&self, gamma: f64, states: Vec<SteadyState>) -> Point {
        let mut out = Vec::with_capacity(states.len());
        let mut worst = 0.0f64;
        for mut s in states {
            let u = self.hb.vector_of(&s);
            s.residual = self.hb.linearise(&u, s.omega).f.norm();
            if !(s.is_finite() && s.residual <= FIRST_HARMONIC_TOL) {
                worst = worst.max(if s.residual.is_nan() {
                    f64::INFINITY
                } else {
                    s.residual
                });
                continue;
            }
            s.stable = self.hb.stability(&u, s.omega);
            out.push(s);
        }
        if out.is_empty() {
            let why = if worst > 0.0 {
                format!(
                    "the closed form's root fails the steady-state equations (residual {worst:.1e}); \
                     try --solver hb"
                )
            } else {
                "the quartic has no positive root here".into()
            };
            return Point::none(gamma, why);
        }
        Point::new(gamma, out)
    }
}

impl SteadySolver for ClosedFormSolver {
    fn kind(&self) -> Solver {
        Solver::ClosedForm
    }

    fn solve_at(&self, gamma: f64) -> Point {
        self.verified(gamma, self.cf.solve(gamma))
    }

    fn estimated(&self, p: Point) -> Point {
        self.check.estimated(&self.hb, p)
    }

    fn plan<'a>(&'a self, grid: &GammaGrid) -> Box<dyn SweepPlan + 'a> {
        Box::new(ClosedFormPlan {
            solver: self,
            grid: *grid,
        })
    }
}

struct ClosedFormPlan<'a> {
    solver: &'a ClosedFormSolver,
    grid: GammaGrid,
}

impl SweepPlan for ClosedFormPlan<'_> {
    /// Newton at each point starts from the roots of the two before (`ClosedForm::roots_along`).
    fn points(&self, range: Range<usize>) -> Vec<Point> {
        let s = self.solver;
        s.cf.roots_along(range.map(|i| self.grid.value(i)))
            .map(|(gamma, q, roots)| s.estimated(s.verified(gamma, s.cf.states(&q, &roots))))
            .collect()
    }
}

struct HbSolver {
    hb: Hb,
    /// Mean friction torque Mm·I2/(I1 + I2 + I3) [N m].
    mean_torque: f64,
    check: FirstHarmonicCheck,
}

impl HbSolver {
    /// With a mean torque and the cap, a loop that reaches gross slip ratchets (model docs §9):
    /// first-harmonic balance ignores Mm, so such points are refused.
    fn honest(&self, p: Point) -> Point {
        let mut p = verified(p);
        let f = &self.hb.friction;
        if f.backbone != Backbone::Capped || self.mean_torque == 0.0 || p.solutions.is_empty() {
            return p;
        }
        let m = self.mean_torque.abs();
        p.solutions
            .retain(|s| m + s.torque_amplitude.min(f.ms) < f.ms);
        if p.solutions.is_empty() {
            p.why = Some(format!(
                "with the mean friction torque {} N m the loop reaches gross slip on one side, so \
                 the discs ratchet (model docs §9), which first-harmonic balance cannot \
                 represent: use --solver mhb, or simulate",
                approx(self.mean_torque)
            ));
        }
        p
    }
}

impl SteadySolver for HbSolver {
    fn kind(&self) -> Solver {
        Solver::HarmonicBalance
    }

    fn solve_at(&self, gamma: f64) -> Point {
        let omega = gamma * self.hb.derived.omega0;
        let mut solutions: Vec<SteadyState> = self
            .hb
            .scan_solved(omega)
            .iter()
            .map(|s| self.hb.state_solved(s, omega))
            .collect();
        solutions.sort_by(|a, b| a.amp1.total_cmp(&b.amp1));
        let p = if solutions.is_empty() {
            Point::none(
                gamma,
                "harmonic balance found no steady state: its scan of A1 over the whole range where \
                 one can lie found no root",
            )
        } else {
            Point::new(gamma, solutions)
        };
        self.honest(p)
    }

    fn estimated(&self, p: Point) -> Point {
        self.check.estimated(&self.hb, p)
    }

    fn plan<'a>(&'a self, grid: &GammaGrid) -> Box<dyn SweepPlan + 'a> {
        Box::new(HbPlan {
            solver: self,
            grid: *grid,
            // continuation failed as a whole: every point on its own instead
            segments: self.hb.trace(grid.min, grid.max).ok(),
        })
    }
}

struct HbPlan<'a> {
    solver: &'a HbSolver,
    grid: GammaGrid,
    segments: Option<Segments>,
}

impl SweepPlan for HbPlan<'_> {
    fn points(&self, range: Range<usize>) -> Vec<Point> {
        let s = self.solver;
        range
            .map(|i| {
                let g = self.grid.value(i);
                s.estimated(match self.segments.as_ref().map(|seg| seg.guesses(g)) {
                    Some(guesses) if !guesses.is_empty() => s.honest(s.hb.polish(g, guesses)),
                    // no pass of the trace here: every solution from the scan
                    _ => s.solve_at(g),
                })
            })
            .collect()
    }
}
