//! A band figure by multi-harmonic balance without point solves from cold: the band's peaks
//! followed along the branch and, across a map or a scan, from one parameter set to the next.
//!
//! **The peak of one branch.** At a solution u(γ) the branch's tangent comes from the Jacobian
//! the solve already has: J·du/d ln γ = −ω ∂F/∂ω. The objective's rate along the branch,
//! D = dv/d ln γ, is the objective's change along that tangent (exact for the twists' first
//! harmonics, central differences of the state's figure otherwise). The peak is the root of D,
//! found by the secant method with a bracket once D has changed sign (bisection where a secant
//! step leaves it); each step starts Newton from the tangent's prediction, H chosen to the
//! tolerance as everywhere. That is Newton on the balance augmented by D = 0, with D's own
//! derivative taken by secants. A peak that reaches an end of the band with D still pointing
//! out is the end's value (a boundary maximum stays one).
//!
//! **The band once.** Where no neighbour is known the band is traced as a sweep traces it
//! (every branch, warm starts, the states without stability verdicts) on
//! [`SCAN_POINTS`](crate::model::grid::SCAN_POINTS) log-spaced γ, with H chosen to ten
//! times the tolerance, without the loop's resonant harmonic, with half the stick rule's
//! harmonics (`HarmonicChoice::TRACE`) and without the cap's check that the first harmonic has
//! settled in H (two more solves at every point): a trace only places the peaks. Each of its
//! best local maxima, and both ends of the band, are solved again to the tolerance from the
//! trace's solution, and the maxima climbed from there. One that the tolerance cannot resolve
//! or where Newton fails `FINE_FAILURES` times on the way to it, and a γ of the trace without
//! an answer, are simulated (below; an end inside a maximum's bracket so simulated is not
//! solved again: that run included it); where that fails too, or the
//! trace has a γ with several states, the band is traced again to the tolerance (the coarse H
//! can miss a stick–slip motion the fine one finds).
//!
//! **The next parameter set.** A [`Warm`] keeps the peaks worth following: the next, nearby
//! parameter set solves each from the neighbour's solution and climbs it again, a few Newton
//! solves instead of a band's worth. Where the neighbour is far (its motion leaves more than
//! `FAR_RESIDUAL` of the excitation unbalanced here, as a tolerance study's samples do about
//! the nominal design), or Newton from it fails, the start is the motion a short simulation
//! from rest settles on, projected on the harmonics: with the cap near γ = 0.05, Newton from a
//! design whose amplitude differs by a third stalls in four samples of five, and from the
//! simulation's motion converges in a few steps (the run itself 2–5 ms). A peak that runs off
//! the range it is followed in is gone; a peak that the first harmonic's outline of the band
//! shows (its local maxima, a cheap sweep) and that no followed peak is near is solved there
//! and climbed. The band is traced afresh ([`Found::retraced`]) where that outline has a jump
//! region or a γ without an answer, or a followed peak cannot be solved or climbed (one at a
//! band's end that the most harmonics allowed cannot resolve there is simulated instead, as an
//! end without a peak is). A climb that reaches γ where the most harmonics allowed do not meet
//! the tolerance stops at the best point it resolved and marks the answer partial, as a trace
//! would. Hill's stability is decided once, at the answer.
//!
//! **Where the balance cannot resolve the band.** With the cap, stick–slip near the band's low
//! end can need more harmonics than allowed (p ≈ 8·10⁴ N/m², γ 0.05–0.06: a1's harmonics fall
//! off as about k⁻²·⁵, and 81 do not settle a1 to the tolerance). There the figure is taken
//! from the simulation from rest (bounded: `SIM_PERIODS`, `SIM_STEPS`, and no more runs in a
//! band once `SIM_FAILURES` have not settled; such a run settles in 10–35 periods, a few
//! milliseconds, 150–270 with a thousandth of the oil): at a trace's γ without an answer, and
//! over the stretch a climb could not resolve, beyond its last resolved point toward the
//! band's end or `FOLLOW_RANGE` (Brent's method in ln γ, the stretch's ends included). Where a
//! simulated value is the band's best, the answer is the simulation's state, flagged
//! ([`Found::simulated`]) and not partial; only a stretch no run settles on stays partial.
//! A band end the balance could not resolve is simulated at the next design of a chain
//! without a cold solve there first (its `why` says so): 3.5 % of the 32 × 32 capped map.
//! Before, such a cell read its value off whichever γ the balance converged at: 3.0 and 4.2
//! in neighbouring cells of a column whose simulated values lie between 4.42 and 4.37. The √
//! law is resolved everywhere and never simulated.
//!
//! **Folds and failed steps.** A step uphill that Newton cannot solve (or that lands on another
//! branch) marks a wall: the climb closes in on it by halving, and once close (within
//! `WALL_PROBE`) solves at the wall itself from there. A branch that goes on is then followed
//! past it (the long step's prediction was only poor); one that ends there is a fold, whose top
//! is the peak. A step where Newton converged on the way up in H and failed only with the most
//! harmonics allowed is no wall: the motion is there but unresolved, and the climb stops as it
//! does where the tolerance is not met.
//!
//! **The answer's harmonics.** The answer keeps the H its climb ended with. Followed from a
//! neighbour that needed more harmonics, that H can be more than a solve from cold would choose
//! (a solve from a neighbour's many harmonics goes down one step at a time), so the answer is
//! then closer to the simulation, not further: with the cap at p = 8.8·10⁴ N/m² and γ = 0.05,
//! a1 1.2407 and 1.1823 against the simulation's 1.2417 and 1.1835, where a second solve up
//! from a few harmonics gave 1.2488 and 1.1891 and cost a quarter of a map's time. A cell so
//! depends on the cells it was followed from, which the map's tiles fix (`study::map`): a
//! sharded map's cells equal the whole map's bit for bit.

use nalgebra::DVector;

use super::solve::{MhbSolver, Solution, UNMET, Verdict};
use super::{Layout, Mhb, Want};
use crate::format::short;
use crate::model::grid::{GammaGrid, Point, scan_grid};
use crate::model::params::{Backbone, DamperParams};
use crate::model::solver::first_harmonic_outline;
use crate::model::steady::SteadyState;
use crate::model::time_domain::{SimOptions, SimResult, simulate};
use crate::numerics::control::Control;
use crate::numerics::search::{local_maxima, max_on_stretch};

/// The trace's tolerance against the answer's.
const TRACE_TOL_FACTOR: f64 = 10.0;
/// Local maxima of the trace climbed.
const CLIMBED: usize = 3;
/// A peak is followed to the next parameter set where it was at least this share of the best.
const FOLLOWED_SHARE: f64 = 0.5;
/// Steps of one climb, at most (a fold takes about 25 halvings to close in on).
const CLIMB_STEPS: usize = 60;
/// Newton's failures after which a coarse trace's maximum or end, solved to the tolerance,
/// is given up for the simulation (a few milliseconds there, where each failure with many
/// harmonics costs 40–100 ms). On the 32 × 32 capped map 368 of 382 such solves converged
/// without a failure; the rest, after 1 to 8, cost 0.2–0.6 s each and were the map's dearest
/// cells. Given up, they make 40 cells the simulation's (a tile's first cell, whose chain then
/// simulates that end at the cells it follows): those moved by up to 0.67 %, to the
/// simulation's value, within 1.05 times the balance's estimates (0.1–2.8 %). Given up at the
/// second failure instead, two tiles' first cells still took 0.45–0.52 s in a slow hour.
const FINE_FAILURES: usize = 1;
/// A climb has converged once its step in ln γ is below this: the value is then off by about
/// its square times the peak's curvature, far below any tolerance of the harmonic choice.
const CLIMB_TOL: f64 = 1e-7;
/// The first step of a climb without a bracket, in ln γ, doubled while the slope keeps its sign.
const FIRST_STEP: f64 = 0.01;
/// How far in ln γ a followed peak may move from the neighbour's before it counts as lost.
const FOLLOW_RANGE: f64 = 0.4;
/// Within this distance in ln γ of a wall the climb solves at the wall itself once: from close
/// by, a branch that goes on is followed past it (the failure was a long step's poor
/// prediction), and only one that ends there is closed in on as a fold.
const WALL_PROBE: f64 = 1e-3;
/// A neighbour's solution that leaves more than this of the excitation unbalanced (‖F‖, which
/// reads as a share of z) is far: a simulation gives the start first. Measured with the cap:
/// in a 32 × 32 map the neighbours' stay below 0.1 and Newton from them nearly always
/// converges; a tolerance study's samples start 0.03–0.5 from the nominal design, where
/// Newton from it failed in 106 of 128 and from the simulation's motion in 8.
const FAR_RESIDUAL: f64 = 0.05;
/// Where a solve from a neighbour's solution fails, it is tried again from this many harmonics.
const FEW_HARMONICS: usize = 3;

/// Newton failing after the harmonic choice climbed to this many times the start's H: not tried
/// again from few harmonics ([`Mhb::solve_near`]).
const CLIMBED_PAST: usize = 2;
/// A solve that lands farther than this share of the motion from the tangent's prediction has
/// left the branch (past a fold).
const BRANCH_GAP: f64 = 0.2;
/// The central difference's step in ln γ for the slope of a figure read off the state.
const SLOPE_STEP: f64 = 1e-6;
/// The simulation's run where multi-harmonic balance has no answer: from rest, at most this
/// many periods and steps (with the cap at p = 8.2·10⁴ N/m² it settles at γ = 0.05 in 10–35
/// periods, a few milliseconds).
const SIM_PERIODS: usize = 400;
const SIM_STEPS: usize = 2_000_000;
/// The step budget of a simulation that only gives Newton a start (about 70 ms; at γ = 0.05
/// with the cap such runs take 2–5 ms).
const SEED_STEPS: usize = 200_000;
/// Brent's tolerance in ln γ, and its most runs, for the simulated figure's peak on a stretch.
const SIM_PEAK_TOL: f64 = 1e-3;
const SIM_PEAK_EVALS: usize = 16;

/// A band's simulation from rest, bounded by [`SIM_PERIODS`] and [`SIM_STEPS`].
fn band_run() -> SimOptions {
    SimOptions {
        periods_max: SIM_PERIODS,
        max_steps: SIM_STEPS,
        ..SimOptions::default()
    }
}

/// What the band's peaks are peaks of.
#[derive(Clone, Copy)]
pub enum Figure<'a> {
    /// The first harmonic's amplitude over φst of twist 0 (φ1, a1) or 1 (φ2, a2).
    Twist(usize),
    /// A figure read off the steady state.
    State(&'a (dyn Fn(&SteadyState) -> f64 + Sync)),
}

impl Figure<'_> {
    /// The figure of a state.
    pub fn of_state(&self, s: &SteadyState) -> f64 {
        match self {
            Figure::Twist(0) => s.a1,
            Figure::Twist(_) => s.a2,
            Figure::State(f) => f(s),
        }
    }
}

/// A local maximum of the objective over the band, at one solution.
#[derive(Clone, Debug)]
pub struct Peak {
    pub gamma: f64,
    pub value: f64,
    pub solution: Solution,
    /// The climb stopped where the most harmonics allowed do not meet the tolerance, with the
    /// objective still rising: the best point it could resolve, the γ it could not, and why.
    pub unresolved: Option<(f64, String)>,
}

/// A band figure's value by the simulation, where multi-harmonic balance has no answer.
#[derive(Clone, Debug)]
struct Simulated {
    gamma: f64,
    value: f64,
    state: SteadyState,
    /// Why multi-harmonic balance has no answer there.
    why: String,
}

/// The simulation's share of one band figure, the runs that did not settle: such a run is the
/// dear one (up to `SIM_STEPS`, about 0.7 s), so after `SIM_FAILURES` of them the band runs no
/// more and what is left unresolved stays partial.
type SimBudget = std::cell::Cell<usize>;

/// Runs that did not settle after which a band figure simulates no more.
const SIM_FAILURES: usize = 2;

/// The climbs that stopped short of γ the tolerance resolves, carried on by the simulation over
/// the stretch beyond: toward the γ not resolved, to the band's end or `FOLLOW_RANGE` in ln γ,
/// whichever is nearer. A stretch whose simulated figure still rises at a far end short of the
/// band's leaves its peak unresolved.
fn simulate_unresolved(
    mhb: &Mhb,
    figure: Figure<'_>,
    band: (f64, f64),
    peaks: &mut [Peak],
    budget: &SimBudget,
) -> Vec<Simulated> {
    let mut out = Vec::new();
    for p in peaks.iter_mut() {
        let Some((toward, why)) = &p.unresolved else {
            continue;
        };
        let far = if *toward < p.gamma {
            (p.gamma * (-FOLLOW_RANGE).exp()).max(band.0)
        } else {
            (p.gamma * FOLLOW_RANGE.exp()).min(band.1)
        };
        let Some(sim) = mhb.simulated_peak(figure, p.gamma, far, why, budget) else {
            continue;
        };
        let at_far = (sim.gamma.ln() - far.ln()).abs() < 2.0 * SIM_PEAK_TOL;
        if !at_far || far == band.0 || far == band.1 {
            p.unresolved = None;
            out.push(sim);
        }
    }
    out
}

/// The band by the first harmonic: where its local maxima are, and whether it can be read.
#[derive(Clone, Debug, PartialEq)]
struct Outline {
    /// (γ, figure) of each local maximum, best first.
    maxima: Vec<(f64, f64)>,
    most_states: usize,
    partial: bool,
}

/// What a parameter set's band figure leaves for the next one to start from.
#[derive(Clone, Debug)]
pub struct Warm {
    peaks: Vec<Peak>,
    /// The trace it comes from had points without a steady state.
    partial: bool,
    why: Option<String>,
    /// The band's ends (low, high) that the balance could not resolve and the simulation gave,
    /// with the balance's reason: a neighbour simulates them without trying the balance again
    /// (a cold solve that fails there costs up to 0.4 s).
    unsolved_ends: [Option<String>; 2],
}

/// The answer for one parameter set.
#[derive(Clone, Debug)]
pub struct Found {
    /// The best peak's state, with Hill's verdict (`None`: no peak).
    pub point: Option<Point>,
    /// Most coexisting states the trace saw (1 where the peaks were followed).
    pub most_states: usize,
    /// Some γ of the trace had no steady state by either the balance or the simulation, or a
    /// climb stopped short of what the tolerance resolves (inherited where the peaks were
    /// followed).
    pub partial: bool,
    pub why: Option<String>,
    /// The band was traced although a neighbour was given: its peaks could not be followed.
    pub retraced: bool,
    /// The answer is the simulation's: where the band's best lies, multi-harmonic balance
    /// had no answer (`why` says where and why).
    pub simulated: bool,
    pub warm: Option<Warm>,
}

impl Mhb {
    /// [`Mhb::solve`] from a coarse trace's solution, given up at Newton's `FINE_FAILURES`-th
    /// failure (the caller then simulates); where that fails, again from its first few harmonics
    /// alone, as sparingly. The harmonic choice accepts the first H on its way up that meets the
    /// tolerance, and from a neighbour's many harmonics it can only go down one step: where the
    /// neighbour needed more than this point does, the checks at two thirds and half of the
    /// neighbour's H can fail where the way up from few harmonics succeeds.
    ///
    /// Not tried again where Newton itself failed after the choice had climbed to at least
    /// `CLIMBED_PAST` times the start's H: that is not the case above (there Newton converges and
    /// the checks fail), and at the capped map's dearest cells the way up from few harmonics was
    /// seen to climb to the same failure (0.4 s a time, before the failures were limited).
    pub fn solve_near(&self, start: &Solution, omega: f64) -> Result<Solution, String> {
        let from = start.lay.highest();
        match self.solve_sparing(start, omega, FINE_FAILURES) {
            Ok(s) => Ok(s),
            Err(u) if from <= FEW_HARMONICS => Err(u.why),
            Err(u) if u.most >= CLIMBED_PAST * from && !u.why.contains(UNMET) => Err(u.why),
            Err(_) => self
                .solve_sparing(&self.few_of(start), omega, FINE_FAILURES)
                .map_err(|u| u.why),
        }
    }

    /// A neighbouring design's solution at γ solved here. Newton from it, where it is near
    /// (it leaves at most [`FAR_RESIDUAL`] of the excitation unbalanced here), else first from
    /// the motion a short simulation from rest settles on: far below the resonance, where the
    /// loop has corners, Newton from a design whose amplitude differs by a third stalls, and
    /// from the simulation's motion converges in a few steps. Last from the neighbour's first
    /// few harmonics alone. None of them is tried where Newton converged and the most
    /// harmonics allowed miss the tolerance.
    fn solve_from(
        &self,
        start: &Solution,
        gamma: f64,
        budget: &SimBudget,
    ) -> Result<Solution, String> {
        let omega = gamma * self.derived.omega0;
        let far = self
            .evaluate(&start.lay, &start.u, omega, Want::Residual)
            .f
            .norm()
            > FAR_RESIDUAL;
        let seeded = || {
            let seed = self.seed(&start.lay, gamma, budget)?;
            self.solve(&seed, omega).ok()
        };
        if far && let Some(s) = seeded() {
            return Ok(s);
        }
        let first = self.solve(start, omega);
        // Newton converged there and the most harmonics allowed still miss the tolerance:
        // another start finds the same motion
        if first.as_ref().is_ok() || first.as_ref().is_err_and(|e| e.contains(UNMET)) {
            return first;
        }
        if !far && let Some(s) = seeded() {
            return Ok(s);
        }
        if start.lay.highest() <= FEW_HARMONICS {
            return first;
        }
        self.solve(&self.few_of(start), omega)
    }

    /// The motion in `lay` of a bounded simulation from rest at γ, projected on its
    /// harmonics; `None` where the run does not settle (counted against `budget`) or the
    /// motion drifts (the mean unknowns are not read off a run).
    fn seed(&self, lay: &Layout, gamma: f64, budget: &SimBudget) -> Option<Solution> {
        if !self.symmetric {
            return None;
        }
        let opts = SimOptions {
            periods_max: SIM_PERIODS,
            max_steps: SEED_STEPS,
            // a few samples a period of the highest harmonic, so that it is not aliased
            samples: (3 * lay.highest())
                .next_power_of_two()
                .max(SimOptions::default().samples),
            ..SimOptions::default()
        };
        let run = self.settled_run(gamma, &opts, budget)?;
        let omega = gamma * self.derived.omega0;
        let (phi_st, n) = (self.derived.phi_st, run.trace.len() as f64);
        let mut u = DVector::zeros(lay.dim());
        for (i, &k) in lay.ks.iter().enumerate() {
            for twist in 0..2 {
                let (mut c, mut s) = (0.0, 0.0);
                for row in &run.trace {
                    let (sin, cos) = (k as f64 * omega * row[0]).sin_cos();
                    let x = row[1 + twist] / phi_st;
                    c += x * cos;
                    s += x * sin;
                }
                let a = lay.at(twist, i);
                (u[a], u[a + 1]) = (2.0 * c / n, 2.0 * s / n);
            }
        }
        Some(Solution::guess(lay.clone(), u))
    }

    /// A simulation from rest at γ that settled; `None` where the band's budget is spent or
    /// the run does not settle (which spends from it).
    fn settled_run(&self, gamma: f64, opts: &SimOptions, budget: &SimBudget) -> Option<SimResult> {
        if budget.get() >= SIM_FAILURES {
            return None;
        }
        let never = Control::default();
        let run = simulate(&self.params, gamma, opts, &never).ok();
        if run.as_ref().is_none_or(|r| !r.converged) {
            budget.set(budget.get() + 1);
        }
        run.filter(|r| r.converged)
    }

    /// `start` cut to its first few harmonics, to solve from.
    fn few_of(&self, start: &Solution) -> Solution {
        let lay = self.layout(FEW_HARMONICS);
        let u = start.lay.convert(&start.u, &lay);
        Solution::guess(lay, u)
    }

    /// The figure by a bounded simulation from rest at γ, where the motion has no answer by
    /// multi-harmonic balance (`why`); the cap only, whose stick–slip corners are what the
    /// harmonics resolve slowly. `None` where the run does not settle.
    fn simulated(
        &self,
        figure: Figure<'_>,
        gamma: f64,
        why: &str,
        budget: &SimBudget,
    ) -> Option<Simulated> {
        if self.friction.backbone != Backbone::Capped {
            return None;
        }
        let opts = band_run();
        let run = self.settled_run(gamma, &opts, budget)?;
        let state = run.steady_state(&self.params, &opts).ok()?;
        let value = figure.of_state(&state);
        (value.is_finite() && state.is_finite()).then(|| Simulated {
            gamma,
            value,
            state,
            why: why.to_string(),
        })
    }

    /// The simulated figure's largest value on the stretch between γ `a` and `b`, both ends
    /// included (`max_on_stretch` in ln γ: Brent's method unless the figure falls from an
    /// end); `None` where no run settles.
    fn simulated_peak(
        &self,
        figure: Figure<'_>,
        a: f64,
        b: f64,
        why: &str,
        budget: &SimBudget,
    ) -> Option<Simulated> {
        let mut best: Option<Simulated> = None;
        let (xa, xb) = (a.ln(), b.ln());
        // the ends exactly as given (exp(ln a) need not be a)
        let gamma = |x: f64| match x {
            x if x == xa => a,
            x if x == xb => b,
            x => x.exp(),
        };
        let run = |x: f64| match self.simulated(figure, gamma(x), why, budget) {
            Some(s) => {
                let v = s.value;
                if best.as_ref().is_none_or(|b| v > b.value) {
                    best = Some(s);
                }
                v
            }
            None => f64::NAN,
        };
        max_on_stretch(run, xa, xb, SIM_PEAK_TOL, SIM_PEAK_EVALS);
        best
    }

    /// `found` with an error estimate where the balance's answer has none (its motion solved
    /// with two thirds or half of its harmonics did not converge): with the cap, the larger
    /// relative gap of a1 and a2 to a bounded simulation from rest at the answer's γ (32 × 32
    /// capped map: 25 cells of 1 024, 6 ms a run). The √ law's answers, simulated ones and
    /// runs that do not settle are left as they are.
    fn estimated(&self, mut found: Found, budget: &SimBudget) -> Found {
        if found.simulated || self.friction.backbone != Backbone::Capped {
            return found;
        }
        let Some(point) = found.point.as_mut() else {
            return found;
        };
        let gamma = point.gamma;
        for state in point.solutions.iter_mut() {
            if state.error_estimate.is_some() {
                continue;
            }
            let opts = band_run();
            if let Some(run) = self.settled_run(gamma, &opts, budget) {
                let gap = |a: f64, s: f64| (a - s).abs() / s.abs().max(f64::MIN_POSITIVE);
                let estimate = gap(state.a1, run.a1).max(gap(state.a2, run.a2));
                state.error_estimate = estimate.is_finite().then_some(estimate);
            }
        }
        found
    }

    /// The figure of the motion `u` at ω (what its state reports).
    pub fn figure(&self, figure: Figure<'_>, lay: &Layout, u: &DVector<f64>, omega: f64) -> f64 {
        match figure {
            Figure::Twist(t) => u[lay.at(t, 0)].hypot(u[lay.at(t, 0) + 1]),
            Figure::State(f) => f(&self.state(lay, u, omega, 0.0)),
        }
    }

    /// The figure at a solution, its rate d/d ln γ along the branch, and the branch's tangent
    /// du/d ln γ; `None` where the Jacobian is singular.
    fn slope(
        &self,
        figure: Figure<'_>,
        s: &Solution,
        omega: f64,
    ) -> Option<(f64, f64, DVector<f64>)> {
        let e = self.evaluate(&s.lay, &s.u, omega, Want::Jacobian);
        let j = e.j?;
        let rhs = -self.d_omega(&s.lay, &s.u, omega) * omega;
        let t = j.lu().solve(&rhs)?;
        let v = self.figure(figure, &s.lay, &s.u, omega);
        let d = match figure {
            // the first harmonic's amplitude: exact
            Figure::Twist(tw) => {
                let (a, b) = (s.lay.at(tw, 0), s.lay.at(tw, 0) + 1);
                (s.u[a] * t[a] + s.u[b] * t[b]) / v.max(f64::MIN_POSITIVE)
            }
            Figure::State(_) => {
                let h = SLOPE_STEP;
                let up = self.figure(figure, &s.lay, &(&s.u + &t * h), omega * h.exp());
                let down = self.figure(figure, &s.lay, &(&s.u - &t * h), omega * (-h).exp());
                (up - down) / (2.0 * h)
            }
        };
        (v.is_finite() && d.is_finite()).then_some((v, d, t))
    }

    /// The local maximum of the objective along the branch of `start` (a solution at γ0),
    /// within [lo, hi] (ends of the band where they are `band`'s).
    pub fn climb(
        &self,
        figure: Figure<'_>,
        start: &Solution,
        gamma0: f64,
        (lo, hi): (f64, f64),
        band: (f64, f64),
    ) -> Result<Peak, Climb> {
        let omega0 = self.derived.omega0;
        let (xlo, xhi) = (lo.ln(), hi.ln());
        let gamma_of = |x: f64| {
            if x <= xlo {
                lo
            } else if x >= xhi {
                hi
            } else {
                x.exp()
            }
        };
        let mut x = gamma0.ln().clamp(xlo, xhi);
        let mut s = start.clone();
        let mut prev: Option<(f64, f64)> = None;
        // the last points seen with the slope up and down
        let (mut up, mut down): (Option<f64>, Option<f64>) = (None, None);
        // the nearest γ uphill where the branch could not be followed: a fold lies before it,
        // unless a solve from close by gets there (a long step's prediction was only poor)
        let mut wall: Option<f64> = None;
        let mut probed = false;
        // where the last solve at the wall started from: a probe from there would repeat it
        let mut failed_from: Option<f64> = None;
        let mut step = FIRST_STEP;
        let mut here = None;
        for _ in 0..CLIMB_STEPS {
            let gamma = gamma_of(x);
            let (v, d, t) = match here.take() {
                Some(h) => h,
                None => self.slope(figure, &s, gamma * omega0).ok_or_else(|| {
                    Climb::Failed(format!("at γ = {}: the Jacobian is singular", short(gamma)))
                })?,
            };
            let peak = || Peak {
                gamma,
                value: v,
                solution: s.clone(),
                unresolved: None,
            };
            // an end with the slope pointing out of the range
            if (x >= xhi && d >= 0.0) || (x <= xlo && d <= 0.0) {
                let at_band_end = if x >= xhi { hi == band.1 } else { lo == band.0 };
                return if at_band_end {
                    Ok(peak())
                } else {
                    Err(Climb::Left)
                };
            }
            if d == 0.0 {
                return Ok(peak());
            }
            if d > 0.0 {
                up = Some(up.map_or(x, |u: f64| u.max(x)));
            } else {
                down = Some(down.map_or(x, |w: f64| w.min(x)));
            }
            let secant = prev.and_then(|(xp, dp)| {
                let m = (d - dp) / (x - xp);
                (m < 0.0 && m.is_finite()).then(|| x - d / m)
            });
            let mut next = match (secant, up, down) {
                (Some(n), Some(a), Some(b)) if n > a.min(b) && n < a.max(b) => n,
                (_, Some(a), Some(b)) => 0.5 * (a + b),
                (Some(n), _, _) => n,
                _ => {
                    let n = x + step * d.signum();
                    step *= 2.0;
                    n
                }
            };
            if let (Some(a), Some(b)) = (up, down)
                && (a - b).abs() < CLIMB_TOL
            {
                return Ok(peak());
            }
            next = next.clamp(xlo, xhi);
            if let Some(w) = wall {
                // the branch ends (a fold) between here and the wall: its top is the peak
                if (w - x).abs() < CLIMB_TOL {
                    return Ok(peak());
                }
                if (next - x) * (w - x) > 0.0 && (next - x).abs() >= (w - x).abs() {
                    next = if !probed && (w - x).abs() < WALL_PROBE && failed_from != Some(x) {
                        probed = true;
                        w
                    } else {
                        0.5 * (x + w)
                    };
                }
            }
            if (next - x).abs() < CLIMB_TOL {
                return Ok(peak());
            }
            let predicted = Solution {
                u: &s.u + &t * (next - x),
                at: None,
                coarser: None,
                ..s.clone()
            };
            let g = gamma_of(next);
            // from the tangent's prediction alone: a step that fails is shortened (the wall
            // below); a second start from few harmonics climbs H all over again and fails
            // where this one did (a climb toward a fold near the band's end: 4 s of one
            // cell's 6.6 s; the answers the same)
            let solved = self.solve_reaching(&predicted, g * omega0);
            // beyond here the motion exists but cannot be resolved to the tolerance: as a scan
            // would, the band's answer is the best point resolved, marked. So too where Newton
            // converged one step below the most harmonics allowed and failed only above: that
            // is no fold (seen with the cap at γ = 0.054: 15 steps toward such a "wall", each
            // converging with 77 harmonics and failing with 79 and 81, 3.6 s of one cell)
            let max = self.settings.max_harmonics;
            let below_max = |h: usize| self.grown(&self.layout(h)).highest() >= max;
            if let Err(u) = &solved
                && (u.why.contains(UNMET) || (u.most >= max && u.converged.is_some_and(below_max)))
            {
                return Ok(Peak {
                    unresolved: Some((
                        g,
                        format!("at γ = {}: multi-harmonic balance: {}", short(g), u.why),
                    )),
                    ..peak()
                });
            }
            // past a fold Newton fails, or lands on another branch far from the prediction
            let followed = solved.ok().and_then(|n| {
                let size = predicted.u.norm().max(f64::MIN_POSITIVE);
                let gap = (&n.lay.convert(&n.u, &predicted.lay) - &predicted.u).norm();
                if gap > BRANCH_GAP * size {
                    return None;
                }
                let next_slope = self.slope(figure, &n, g * omega0)?;
                Some((n, next_slope))
            });
            match followed {
                Some((n, h)) => {
                    if wall == Some(next) {
                        wall = None;
                    }
                    s = n;
                    here = Some(h);
                    prev = Some((x, d));
                    x = next;
                }
                None if (next - x) * d > 0.0 => {
                    if wall != Some(next) {
                        probed = false;
                    }
                    wall = Some(next);
                    failed_from = Some(x);
                }
                None => {
                    return Err(Climb::Failed(format!(
                        "at γ = {}: the branch could not be followed",
                        short(g)
                    )));
                }
            }
        }
        Err(Climb::Failed(format!(
            "the peak was not located in {CLIMB_STEPS} steps near γ = {}",
            short(gamma_of(x))
        )))
    }
}

/// Why a climb found no peak.
#[derive(Clone, Debug, PartialEq)]
pub enum Climb {
    /// The objective still rises at an end of the range that is not the band's: the peak is
    /// elsewhere (or gone).
    Left,
    /// Newton failed on the way, or the climb did not settle.
    Failed(String),
}

/// The band by the first harmonic, `None` where first-harmonic balance has no solver here.
fn outline(params: &DamperParams, figure: Figure<'_>, grid: &GammaGrid) -> Option<Outline> {
    let hb = first_harmonic_outline(params).ok()?;
    let points = hb.sweep(grid);
    let values: Vec<Option<f64>> = points
        .iter()
        .map(|p| {
            p.solutions
                .iter()
                .map(|s| figure.of_state(s))
                .filter(|v| v.is_finite())
                .reduce(f64::max)
        })
        .collect();
    let maxima = local_maxima(&values, usize::MAX)
        .into_iter()
        .filter_map(|i| Some((points[i].gamma, values[i]?)))
        .collect();
    Some(Outline {
        maxima,
        most_states: points.iter().map(|p| p.solutions.len()).max().unwrap_or(0),
        partial: points.iter().any(|p| p.solutions.is_empty()),
    })
}

/// The band's peaks of `figure` over [min, max], from a neighbour's where one is given and
/// its peaks can be followed, else from a trace of the band.
pub fn band_peaks(
    solver: &MhbSolver,
    figure: Figure<'_>,
    (min, max): (f64, f64),
    warm: Option<&Warm>,
) -> Found {
    let mhb = &solver.mhb;
    let budget = SimBudget::new(0);
    if let Some(w) = warm
        && let Some(o) = outline(&mhb.params, figure, &scan_grid(min, max))
        && o.most_states <= 1
        && !o.partial
        && let Some(found) = follow(mhb, figure, (min, max), w, &o, &budget)
    {
        return mhb.estimated(found, &budget);
    }
    let mut found = trace(solver, figure, (min, max), &budget);
    found.retraced = warm.is_some();
    mhb.estimated(found, &budget)
}

/// The neighbour's peaks, each solved from its solution and climbed again (a peak that runs
/// off its range is gone), and every peak of the first harmonic's outline worth having that
/// none of them is near, climbed from its own solve; `None` where nothing is left.
fn follow(
    mhb: &Mhb,
    figure: Figure<'_>,
    band: (f64, f64),
    warm: &Warm,
    outline: &Outline,
    budget: &SimBudget,
) -> Option<Found> {
    let near = |g: f64| {
        (
            (g * (-FOLLOW_RANGE).exp()).max(band.0),
            (g * FOLLOW_RANGE.exp()).min(band.1),
        )
    };
    let at_end = |g: f64, end: f64| (g.ln() - end.ln()).abs() < 1e3 * CLIMB_TOL;
    let mut peaks = Vec::with_capacity(warm.peaks.len());
    // the band's ends where the neighbour's peak sat and the balance cannot resolve it here
    let mut failed_ends: [Option<String>; 2] = Default::default();
    for p in &warm.peaks {
        let s = match mhb.solve_from(&p.solution, p.gamma, budget) {
            Ok(s) => s,
            Err(e) => match [band.0, band.1]
                .iter()
                .position(|&end| at_end(p.gamma, end))
            {
                // simulated below, as an end without a peak is
                Some(k) => {
                    let why = format!("at γ = {}: multi-harmonic balance: {e}", short(p.gamma));
                    failed_ends[k] = Some(why);
                    continue;
                }
                // a peak that cannot be solved may still be there: only a trace can tell
                None => return None,
            },
        };
        match mhb.climb(figure, &s, p.gamma, near(p.gamma), band) {
            Ok(peak) => peaks.push(peak),
            Err(Climb::Left) => {}
            Err(Climb::Failed(_)) => return None,
        }
    }
    let top = outline.maxima.first().map_or(0.0, |m| m.1);
    for &(g, v) in &outline.maxima {
        let known = peaks
            .iter()
            .any(|p| (p.gamma.ln() - g.ln()).abs() <= 0.5 * FOLLOW_RANGE);
        if known || v < FOLLOWED_SHARE * top {
            continue;
        }
        // a peak the neighbour did not have
        let best = best_solved(mhb, figure, g).ok()?;
        peaks.push(
            mhb.climb(figure, &best.solution, g, near(g), band)
                .unwrap_or(best),
        );
    }
    // the band's ends, where no peak sits already: the figure can rise to an end that the
    // neighbour's peaks and the first harmonic's outline both miss (with the cap, a1 rising to
    // 2.47 at γ = 0.05 where the first harmonic says 0.074; followed from a cell without that
    // rise, the answer was the interior peak, 0.167, unflagged). An end without a steady state
    // is simulated, from the end inwards; where no run settles only a trace can tell
    let mut sims = simulate_unresolved(mhb, figure, band, &mut peaks, budget);
    let mut unsolved_ends: [Option<String>; 2] = Default::default();
    for (k, end) in [band.0, band.1].into_iter().enumerate() {
        if peaks.iter().any(|p| at_end(p.gamma, end)) || sims.iter().any(|s| at_end(s.gamma, end)) {
            continue;
        }
        let (solved, shown) = match (&failed_ends[k], &warm.unsolved_ends[k]) {
            (Some(why), _) => (Err(why.clone()), why.clone()),
            (None, Some(why)) => (
                Err(why.clone()),
                format!("{why} (at a neighbouring design)"),
            ),
            (None, None) => {
                let solved = best_solved(mhb, figure, end);
                let shown = solved.as_ref().err().cloned().unwrap_or_default();
                (solved, shown)
            }
        };
        match solved {
            Ok(p) => peaks.push(p),
            Err(why) => {
                let inward = if end == band.0 {
                    (end * FOLLOW_RANGE.exp()).min(band.1)
                } else {
                    (end * (-FOLLOW_RANGE).exp()).max(band.0)
                };
                sims.push(mhb.simulated_peak(figure, end, inward, &shown, budget)?);
                unsolved_ends[k] = Some(why);
            }
        }
    }
    if peaks.is_empty() && sims.is_empty() {
        return None;
    }
    let why = warm.why.clone();
    Some(answer(
        mhb,
        peaks,
        sims,
        unsolved_ends,
        1,
        warm.partial,
        why,
    ))
}

/// The solution at γ, solved afresh, with the best finite figure, as an unclimbed peak; why
/// there is none where there is none.
fn best_solved(mhb: &Mhb, figure: Figure<'_>, gamma: f64) -> Result<Peak, String> {
    let (point, sols) = mhb.solve_at_with(gamma, Verdict::Skip);
    let omega = gamma * mhb.derived.omega0;
    let (value, s) = sols
        .iter()
        .map(|s| (mhb.figure(figure, &s.lay, &s.u, omega), s))
        .filter(|(v, _)| v.is_finite())
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .ok_or_else(|| {
            let why = point.why.unwrap_or_else(|| "no finite figure".into());
            format!("at γ = {}: {why}", short(gamma))
        })?;
    Ok(Peak {
        gamma,
        value,
        solution: s.clone(),
        unresolved: None,
    })
}

/// The trace's solver: H chosen to a looser tolerance and looser rules where it is chosen per
/// point.
fn coarse_of(solver: &MhbSolver) -> Option<MhbSolver> {
    let settings = solver.mhb.settings;
    if settings.harmonics.is_some() {
        return None;
    }
    let mut mhb = solver.mhb.clone();
    mhb.settings.tol = (settings.tol * TRACE_TOL_FACTOR).min(0.1);
    mhb.choice = super::solve::HarmonicChoice::TRACE;
    Some(MhbSolver { mhb })
}

/// The band traced once and its best local maxima climbed: first to a looser tolerance, its
/// maxima and ends then solved to the tolerance; where one of those cannot be, the band traced
/// again to the tolerance (a stick–slip point the coarse trace misses: with the cap at
/// p = 8.2·10⁴ N/m², C = 0.40 N m s, a1 of 4.47 at γ = 0.05, as the simulation says, only the
/// fine trace reaches; the coarse one gave the interior peak, 0.239).
fn trace(solver: &MhbSolver, figure: Figure<'_>, band: (f64, f64), budget: &SimBudget) -> Found {
    coarse_of(solver)
        .and_then(|coarse| trace_with(solver, Some(&coarse), figure, band, budget))
        .or_else(|| trace_with(solver, None, figure, band, budget))
        .unwrap_or(Found {
            point: None,
            most_states: 0,
            partial: true,
            why: Some("the band's trace found no steady state".into()),
            retraced: false,
            simulated: false,
            warm: None,
        })
}

/// [`trace`] with the trace's own solver (`coarse`, or the answer's where `None`); `None`
/// where a coarse trace's maximum or end cannot be solved to the tolerance.
fn trace_with(
    solver: &MhbSolver,
    coarse: Option<&MhbSolver>,
    figure: Figure<'_>,
    band: (f64, f64),
    budget: &SimBudget,
) -> Option<Found> {
    let mhb = &solver.mhb;
    let omega0 = mhb.derived.omega0;
    let grid = scan_grid(band.0, band.1);
    let traced = coarse.unwrap_or(solver).trace(&grid);
    let gammas: Vec<f64> = (0..grid.n)
        .map(|i| match i {
            0 => band.0,
            i if i + 1 == grid.n => band.1,
            i => grid.value(i),
        })
        .collect();
    // each point's best solution and its figure
    let best: Vec<Option<(f64, &Solution)>> = traced
        .iter()
        .zip(&gammas)
        .map(|((_, sols), &g)| {
            sols.iter()
                .map(|s| (mhb.figure(figure, &s.lay, &s.u, g * omega0), s))
                .filter(|(v, _)| v.is_finite())
                .max_by(|a, b| a.0.total_cmp(&b.0))
        })
        .collect();
    // a γ without a multi-harmonic answer: the simulation's figure there
    let sim_at: Vec<Option<Simulated>> = traced
        .iter()
        .zip(&gammas)
        .map(|((p, _), &g)| {
            if !p.solutions.is_empty() {
                return None;
            }
            let why = p.why.as_deref().unwrap_or("no steady state");
            mhb.simulated(figure, g, &format!("at γ = {}: {why}", short(g)), budget)
        })
        .collect();
    let values: Vec<Option<f64>> = best
        .iter()
        .zip(&sim_at)
        .map(|(b, sim)| b.map(|(v, _)| v).or(sim.as_ref().map(|s| s.value)))
        .collect();
    let unanswered = |i: usize| traced[i].0.solutions.is_empty() && sim_at[i].is_none();
    let partial = (0..traced.len()).any(unanswered);
    let why = (0..traced.len()).filter(|&i| unanswered(i)).find_map(|i| {
        let p = &traced[i].0;
        p.why
            .as_ref()
            .map(|w| format!("at γ = {}: {w}", short(p.gamma)))
    });
    let most_states = traced
        .iter()
        .map(|(p, _)| p.solutions.len())
        .max()
        .unwrap_or(0);
    // a γ without an answer or with several: the coarse trace cannot tell what the fine one
    // would, so the fine one says it
    if coarse.is_some() && (partial || most_states > 1) {
        return None;
    }
    let n = gammas.len();
    let mut peaks: Vec<Peak> = Vec::new();
    let mut sims: Vec<Simulated> = Vec::new();
    let mut unsolved_ends: [Option<String>; 2] = Default::default();
    // the brackets of maxima the balance could not resolve, which the simulation gave: the
    // ends inside them are simulated too
    let mut simulated_brackets: Vec<((f64, f64), String)> = Vec::new();
    let maxima = local_maxima(&values, CLIMBED);
    // the coarse trace's choice of H can miss a rise to the band's end that the tolerance
    // shows (with the cap, a1 of 4.47 at γ = 0.05 where the coarse trace said less than the
    // interior peak, 0.239): both ends are solved to the tolerance too
    let ends = [0, n - 1]
        .into_iter()
        .filter(|i| coarse.is_some() && !maxima.contains(i));
    for (i, climbed) in maxima
        .iter()
        .map(|&i| (i, true))
        .chain(ends.map(|i| (i, false)))
    {
        let bracket = (gammas[i.saturating_sub(1)], gammas[(i + 1).min(n - 1)]);
        // a maximum or an end the balance cannot resolve: the simulation's, on its bracket
        let simulate_here = |why: &str| {
            if climbed {
                mhb.simulated_peak(figure, bracket.0, bracket.1, why, budget)
            } else {
                mhb.simulated(figure, gammas[i], why, budget)
            }
        };
        let end = [0, n - 1].iter().position(|&e| e == i);
        let Some((v, s)) = best[i] else {
            // the grid point's own run stands where its bracket's search settles nowhere
            if let Some(sim) = &sim_at[i] {
                let found = if climbed {
                    simulate_here(&sim.why)
                } else {
                    None
                };
                if found.is_some() {
                    simulated_brackets.push((bracket, sim.why.clone()));
                }
                sims.push(found.unwrap_or_else(|| sim.clone()));
                if let Some(k) = end {
                    unsolved_ends[k] = Some(sim.why.clone());
                }
            }
            continue;
        };
        // an end inside the bracket of a maximum the balance could not resolve: simulated
        // (a few milliseconds) where the balance would likely fail the same way (0.2 s)
        if let Some(k) = end
            && let Some((_, beside)) = simulated_brackets
                .iter()
                .find(|((lo, hi), _)| (*lo..=*hi).contains(&gammas[i]))
        {
            let why = format!(
                "at γ = {}: simulated with the maximum beside it, where {beside}",
                short(gammas[i])
            );
            if let Some(sim) = mhb.simulated(figure, gammas[i], &why, budget) {
                sims.push(sim);
                unsolved_ends[k] = Some(why);
                continue;
            }
        }
        let omega = gammas[i] * omega0;
        // the coarse trace's point solved to the tolerance, to climb from
        let fine;
        let (v, s) = if coarse.is_some() {
            match mhb.solve_near(s, omega) {
                Ok(f) => fine = f,
                Err(e) => {
                    let why = format!("at γ = {}: multi-harmonic balance: {e}", short(gammas[i]));
                    sims.push(simulate_here(&why)?);
                    if climbed {
                        simulated_brackets.push((bracket, why.clone()));
                    }
                    if let Some(k) = end {
                        unsolved_ends[k] = Some(why);
                    }
                    continue;
                }
            }
            (mhb.figure(figure, &fine.lay, &fine.u, omega), &fine)
        } else {
            (v, s)
        };
        let stands = Peak {
            gamma: gammas[i],
            value: v,
            solution: s.clone(),
            unresolved: None,
        };
        if !climbed {
            peaks.push(stands);
            continue;
        }
        match mhb.climb(figure, s, gammas[i], bracket, band) {
            Ok(p) if p.value >= v => peaks.push(p),
            // a climb that failed or fell below its start: the trace's point stands
            _ => peaks.push(stands),
        }
    }
    sims.extend(simulate_unresolved(mhb, figure, band, &mut peaks, budget));
    Some(answer(
        mhb,
        peaks,
        sims,
        unsolved_ends,
        most_states,
        partial,
        why,
    ))
}

/// The answer from the peaks and the simulated stretches: the best one's state (Hill's verdict
/// for a peak of the balance), and the peaks worth following.
fn answer(
    mhb: &Mhb,
    mut peaks: Vec<Peak>,
    sims: Vec<Simulated>,
    unsolved_ends: [Option<String>; 2],
    most_states: usize,
    mut partial: bool,
    mut why: Option<String>,
) -> Found {
    if let Some((_, w)) = peaks.iter().find_map(|p| p.unresolved.clone()) {
        partial = true;
        why = why.or(Some(w));
    }
    peaks.sort_by(|a, b| b.value.total_cmp(&a.value));
    // two maxima of the trace can climb to one peak
    let mut distinct: Vec<Peak> = Vec::with_capacity(peaks.len());
    for p in peaks {
        if !distinct
            .iter()
            .any(|q| (q.gamma.ln() - p.gamma.ln()).abs() < 1e3 * CLIMB_TOL)
        {
            distinct.push(p);
        }
    }
    let mut peaks = distinct;
    let best_sim = sims.into_iter().max_by(|a, b| a.value.total_cmp(&b.value));
    let balance_top = peaks.first().map(|p| p.value);
    let (point, simulated) = match best_sim {
        Some(sim) if balance_top.is_none_or(|t| sim.value > t) => {
            why = Some(match why {
                Some(w) => format!("{}; the value there by the simulation; {w}", sim.why),
                None => format!("{}; the value there by the simulation", sim.why),
            });
            (Some(Point::new(sim.gamma, vec![sim.state])), true)
        }
        _ => {
            let point = peaks.first().map(|p| {
                let omega = p.gamma * mhb.derived.omega0;
                Point::new(p.gamma, vec![mhb.state_of(&p.solution, omega)])
            });
            (point, false)
        }
    };
    let top = balance_top.unwrap_or(0.0);
    peaks.retain(|p| p.value >= FOLLOWED_SHARE * top);
    // the loop's points are not needed to start from
    for p in &mut peaks {
        p.solution.at = None;
    }
    let warm = (!peaks.is_empty()).then(|| Warm {
        peaks,
        partial,
        why: why.clone(),
        unsolved_ends,
    });
    Found {
        point,
        most_states,
        partial,
        why,
        retraced: false,
        simulated,
        warm,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::mhb::MhbSettings;
    use crate::model::mhb::solve::Unsolved;

    /// A band figure runs no more simulations once `SIM_FAILURES` runs did not settle: the same
    /// point a fresh budget simulates is refused at once by a spent one.
    #[test]
    fn a_spent_simulation_budget_runs_no_more() {
        let params = DamperParams {
            p: 8.203e4,
            c: 0.7318,
            backbone: Backbone::Capped,
            ..Default::default()
        };
        let mhb = Mhb::new(&params, MhbSettings::default()).unwrap();
        let fresh = SimBudget::new(0);
        let sim = mhb.simulated(Figure::Twist(0), 0.05, "why", &fresh);
        assert!(
            sim.is_some_and(|s| s.value > 4.0),
            "the stick–slip point simulates"
        );
        assert_eq!(fresh.get(), 0);
        let spent = SimBudget::new(SIM_FAILURES);
        assert!(
            mhb.simulated(Figure::Twist(0), 0.05, "why", &spent)
                .is_none()
        );
    }

    /// With the cap at γ = 0.05, where the discs pass from slip to stick (p = 8.83·10⁴ N/m²,
    /// C = 2.4 N m s, one of the capped map's dearest cells), the harmonic choice from 19
    /// harmonics climbs past twice that before Newton fails, and says how far; the way up from
    /// few harmonics fails too. `solve_near` gives up once Newton has failed `FINE_FAILURES`
    /// times and says so.
    #[test]
    fn a_solve_that_climbed_far_before_failing_says_how_far_and_few_harmonics_fail_alike() {
        let (mhb, start, omega) = crate::model::mhb::solve::dearest_cell();
        let start = &start;
        let Unsolved { why, most, .. } = mhb.solve_reaching(start, omega).unwrap_err();
        assert!(most >= CLIMBED_PAST * 19, "climbed to {most}: {why}");
        assert!(why.contains("Newton") && !why.contains(UNMET), "{why}");
        assert!(why.contains(&format!("{most} harmonics")), "{most}: {why}");
        let few = mhb.solve(&mhb.few_of(start), omega);
        assert!(few.is_err(), "from few harmonics: {few:?}");
        let near = mhb.solve_near(start, omega).unwrap_err();
        let spent = format!("gave up after {FINE_FAILURES} failure");
        assert!(near.contains(&spent), "{near}");
    }

    /// A design a quarter more friction away from its neighbour, with the cap at γ = 0.05 where
    /// the loop has corners: solved from the neighbour's solution, by way of the simulation's
    /// motion (the neighbour is far), it agrees with the simulation of the design itself.
    #[test]
    fn a_far_neighbour_s_solution_is_solved_from_the_simulation_s_motion() {
        let near = DamperParams {
            backbone: Backbone::Capped,
            ..Default::default()
        };
        let far = DamperParams {
            mu: 1.25 * near.mu,
            ..near
        };
        let gamma = 0.05;
        let from = Mhb::new(&near, MhbSettings::default()).unwrap();
        let (_, sols) = from.solve_at_with(gamma, Verdict::Skip);
        let start = sols.first().expect("the neighbour solves");
        let mhb = Mhb::new(&far, MhbSettings::default()).unwrap();
        let omega = gamma * mhb.derived.omega0;
        let r0 = mhb
            .evaluate(&start.lay, &start.u, omega, Want::Residual)
            .f
            .norm();
        assert!(r0 > FAR_RESIDUAL, "the neighbour is near: ‖F‖ = {r0}");
        let budget = SimBudget::new(0);
        let s = mhb.solve_from(start, gamma, &budget).unwrap();
        assert_eq!(budget.get(), 0, "the seed's run settled");
        let never = Control::default();
        let sim = simulate(&far, gamma, &SimOptions::default(), &never).unwrap();
        assert!(sim.converged);
        let a1 = s.first_amplitude(0);
        assert!(
            (a1 / sim.a1 - 1.0).abs() < 5e-3,
            "a1 {a1} against the simulation's {}",
            sim.a1
        );
    }
}
