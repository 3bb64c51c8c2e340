//! Solving the multi-harmonic balance: Newton at one γ with the number of harmonics chosen to a
//! tolerance, continuation in γ at a few harmonics to find every branch, and the
//! [`SteadySolver`] the rest of the program uses.
//!
//! The choice of H: a solution is accepted once the highest two harmonics kept carry, for each
//! twist, less than `tol` of its first harmonic's amplitude and H reaches past the harmonic
//! that the motion's own stiffness makes resonant (a superharmonic resonance at γ_eff/γ, with
//! γ_eff the frequency ratio at which the loop's secant stiffness would resonate: below it a
//! small tail can hide the harmonic that matters; beyond twice the most harmonics allowed it
//! cannot be reached, and there, far below the resonance, the tail alone decides); with the
//! cap, where the discs stick and slip, the first harmonic must also have settled (see
//! `first_settled`); else H grows and Newton goes on from the solution it has. Where a point
//! has several starts (a sweep's prediction, the neighbour's solution, the trace's guess), each
//! is first tried only as far as Newton converges at its own H; the way up in H from a start
//! that failed there is taken only where no other start converged.

use nalgebra::{DMatrix, DVector};
use std::ops::Range;
use std::sync::Arc;

use super::{Evaluation, Layout, Mhb, Want, hill};
use crate::model::ModelError;
use crate::model::grid::{GammaGrid, Point, Solver};
use crate::model::harmonic::Hb;
use crate::model::solver_api::{SteadySolver, SweepPlan};
use crate::model::steady::SteadyState;
use crate::numerics::continuation::{self, Linear, Residual, Segments};
use crate::numerics::control::Control;
use crate::numerics::newton::{self, NewtonFailure};

/// The default tolerance of the harmonic choice (see the module docs).
pub const DEFAULT_TOL: f64 = 1e-3;

/// The harmonic choice's rules beside the tolerance (see the module docs), in one place: how
/// far H must reach, how much the first harmonic may still change in H, how H climbs, and how
/// the error estimate is made. [`HarmonicChoice::ANSWER`] is every answer's;
/// [`HarmonicChoice::TRACE`] a band's trace's, which only places the peaks. Each figure is
/// measured, not derived; the measurement is beside it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HarmonicChoice {
    /// How much, in units of the tolerance, the first harmonic may change from a layout two
    /// thirds as large where the discs stick and slip (see `first_settled`).
    pub change_share: f64,
    /// The change from half as many harmonics allowed, in units of `change_share`·tol. With the
    /// error going as H⁻² the same error gives 3/1.25 = 2.4 times the change from two thirds;
    /// 2.4 rejected good answers where the error oscillates (housing coupling, γ = 0.05:
    /// 0.03–0.9 % off the simulation from H = 45 to 81, yet a change of 1.2 % from half as
    /// many), 4 (an error of about 0.7 %) keeps them.
    pub half_share: f64,
    /// The share of the harmonics a stick phase holds that H must reach (see
    /// `stick_harmonic`).
    pub stick_share: f64,
    /// Whether H must reach past the harmonic that the loop's own stiffness makes resonant.
    pub resonant_need: bool,
    /// Whether, with the cap, the first harmonic must have settled from two thirds and half of H
    /// (`first_settled`).
    pub settle_check: bool,
    /// A harmonic need beyond this many times the most allowed is not pursued (see `solve`).
    pub unreachable: usize,
    /// How many times one solve may halve a step up in H that Newton did not close.
    pub halvings: usize,
    /// The most harmonics continuation traces with when H is chosen per point.
    pub trace_harmonics: usize,
    /// The error estimate's factor on the first harmonic's change from fewer harmonics. With an
    /// error going as H⁻² the change from two thirds of H is 1.25 times the error and from half
    /// of it 3 times, but with the √ law's corner at reversals and the cap's stick–slip corners
    /// the error decays more slowly and changes sign in H: against the simulation at every
    /// family point (`tests/mhb.rs`), the gap over the largest change has its 95th percentile at
    /// 1.0–1.75 in the four coupling × backbone variants, so 2 bounds at least 95 % in each.
    pub estimate_factor: f64,
    /// The harmonics the first harmonic's answers are checked with, in turn until Newton
    /// closes: against the simulation at every family point (`tests/mhb.rs`) twice the change to
    /// 7 bounds the first harmonic's gap at 97.5 % of the points with the √ law and 99 % with the
    /// cap (to 3: 85 % and 79–86 %; to 9 about the same as to 7, at 1.5 times the cost).
    pub check_harmonics: [usize; 3],
}

impl HarmonicChoice {
    /// Every answer's rules.
    pub const ANSWER: HarmonicChoice = HarmonicChoice {
        change_share: 5.0,
        half_share: 4.0,
        stick_share: 0.6,
        resonant_need: true,
        settle_check: true,
        unreachable: 2,
        halvings: 4,
        trace_harmonics: 3,
        estimate_factor: 2.0,
        check_harmonics: [7, 9, 5],
    };

    /// A band's trace (`extremum`): half the stick rule's harmonics, without the loop's resonant
    /// harmonic and without the cap's check that the first harmonic has settled (two more solves
    /// at every point); its maxima are then solved again by [`HarmonicChoice::ANSWER`].
    pub const TRACE: HarmonicChoice = HarmonicChoice {
        stick_share: 0.3,
        resonant_need: false,
        settle_check: false,
        ..HarmonicChoice::ANSWER
    };
}

/// The simulation that checks a verdict other than stable: at most this many periods, and
/// this many steps a period, and it must settle this near the balance's first harmonics
/// (their truncation error with the cap is about 1 %).
const CONFIRM_PERIODS: usize = 200;
const CONFIRM_STEPS: usize = 5_000;
const CONFIRM_GAP: f64 = 0.02;
/// A check run that has not settled leaves the motion where its gap grows by more than this
/// from a quarter of the way in to the end.
const LEAVING_GROWTH: f64 = 1.5;

/// What a solve's error says where Newton converged but the most harmonics allowed do not meet
/// the tolerance (the motion exists; its accuracy cannot be had here).
pub const UNMET: &str = "do not meet the tolerance";

/// A residual ‖F‖ below this is a solution (F is scaled by the excitation, as for first-harmonic
/// balance).
pub const RESIDUAL_TOL: f64 = 1e-8;

/// What the bounded simulation started on a motion does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Settles {
    /// It settles onto the motion: attracting.
    Onto,
    /// It settles onto another motion: the motion repels.
    Elsewhere,
    /// It neither settles nor leaves within its bound (or cannot run).
    Undecided,
}

/// Whether the states of a point get a stability verdict (Hill's, then a bounded simulation
/// where Hill does not say stable), or none: a band scan needs one only at its answer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    Hill,
    Skip,
}

/// A converged solution in its layout.
#[derive(Clone, Debug)]
pub struct Solution {
    pub lay: Layout,
    pub u: DVector<f64>,
    pub residual: f64,
    /// Amplitude of the friction torque's first harmonic there [N m] (NaN until solved).
    pub m1: f64,
    /// Newton's last evaluation, at `u`, where it carried the loop's points (what the state
    /// reports is then not evaluated again).
    pub at: Option<Arc<Evaluation>>,
    /// The first harmonics' largest relative change from this motion solved with two thirds
    /// and with half of its harmonics, where the harmonic choice solved both afresh at `.0`
    /// = ω: the error estimate reads it instead of solving them again.
    pub coarser: Option<(f64, f64)>,
}

impl Solution {
    /// The first harmonic's (cos, sin) of both twists.
    pub fn first_harmonics(&self) -> [f64; 4] {
        let (a, b) = (self.lay.at(0, 0), self.lay.at(1, 0));
        [self.u[a], self.u[a + 1], self.u[b], self.u[b + 1]]
    }

    /// A start to solve from: motion `u` in `lay`, not yet solved.
    pub fn guess(lay: Layout, u: DVector<f64>) -> Solution {
        Solution {
            lay,
            u,
            residual: f64::INFINITY,
            m1: f64::NAN,
            at: None,
            coarser: None,
        }
    }

    /// The first harmonic's amplitude of `twist` (0: φ1, 1: φ2), over φst.
    pub fn first_amplitude(&self, twist: usize) -> f64 {
        let a = self.lay.at(twist, 0);
        self.u[a].hypot(self.u[a + 1])
    }
}

/// The balance at one layout, as continuation sees it.
struct AtLayout<'a> {
    mhb: &'a Mhb,
    lay: Layout,
}

impl Residual for AtLayout<'_> {
    type Error = ModelError;
    fn dim(&self) -> usize {
        self.lay.dim()
    }

    fn linearise(&self, u: &DVector<f64>, gamma: f64) -> Linear {
        let omega0 = self.mhb.derived.omega0;
        let omega = gamma * omega0;
        let e = self.mhb.evaluate(&self.lay, u, omega, Want::Jacobian);
        Linear {
            f: e.f,
            j: e.j.unwrap_or_else(|| DMatrix::zeros(0, 0)),
            df_dgamma: self.mhb.d_omega(&self.lay, u, omega) * omega0,
        }
    }

    fn starts(&self, gamma: f64) -> Result<Vec<DVector<f64>>, ModelError> {
        let omega = gamma * self.mhb.derived.omega0;
        Ok(self
            .mhb
            .first_harmonic_starts(omega)
            .into_iter()
            .filter_map(|u| {
                let u = self.mhb.first_layout().convert(&u, &self.lay);
                newton(self.mhb, &self.lay, u, omega).ok().map(|s| s.u)
            })
            .collect())
    }
}

impl Mhb {
    /// Every first-harmonic solution at ω (first-harmonic balance's scan), in the first
    /// harmonic's layout of this system, with the mean unknowns where a closed loop would sit.
    pub fn first_harmonic_starts(&self, omega: f64) -> Vec<DVector<f64>> {
        let Ok(hb) = Hb::new(&self.params) else {
            return Vec::new();
        };
        let lay = self.first_layout();
        hb.scan(omega)
            .iter()
            .map(|u| self.from_first_harmonic(&[u[0], u[1], u[2], u[3]], &lay, omega))
            .collect()
    }
}

/// Newton's stops for the balance: converged below ‖F‖ = 1e-10, two orders under
/// [`RESIDUAL_TOL`], where the amplitudes are settled to far better than any tolerance of the
/// harmonic choice; below [`RESIDUAL_TOL`] a solution where it can go no further. Damped steps
/// that do not lower ‖F‖ by a tenth in eight iterations, from the twelfth on, are not closing in
/// (where the torque has corners Newton can crawl for dozens of costly iterations; the slowest
/// that converged, from cold starts past gross slip, halved it in every eight). Below ‖F‖ =
/// 1e-5 the next step is expected to converge (it squares the residual to within a factor of
/// about 0.3 there), so it is evaluated without its Jacobian and with the loop's points, which
/// the state then reports.
const NEWTON: newton::Options = newton::Options {
    max_iter: 40,
    converged: 1e-10,
    accept: RESIDUAL_TOL,
    floor: 0.0,
    step_tol: 1e-12,
    stall: Some(newton::Stall {
        after: 12,
        window: 8,
        share: 0.9,
    }),
    last_step: 1e-5,
    halvings: 30,
};

/// The balance at fixed ω and layout, as Newton sees it.
struct AtOmega<'a> {
    mhb: &'a Mhb,
    lay: &'a Layout,
    omega: f64,
}

impl newton::System for AtOmega<'_> {
    type Eval = Evaluation;
    fn eval(&self, u: &DVector<f64>, need: newton::Need) -> Evaluation {
        let want = match need {
            newton::Need::Residual => Want::Residual,
            newton::Need::Jacobian => Want::Jacobian,
            newton::Need::Final => Want::Loop,
        };
        self.mhb.evaluate(self.lay, u, self.omega, want)
    }
    fn residual(e: &Evaluation) -> &DVector<f64> {
        &e.f
    }
    fn take_jacobian(e: &mut Evaluation) -> Option<DMatrix<f64>> {
        e.j.take()
    }
}

/// Newton at fixed ω and layout ([`newton::solve`] under the balance's stops, `NEWTON`).
pub fn newton(
    mhb: &Mhb,
    lay: &Layout,
    u: DVector<f64>,
    omega: f64,
) -> Result<Solution, NewtonFailure> {
    let s = newton::solve(&AtOmega { mhb, lay, omega }, u, &NEWTON)?;
    let e = s.eval;
    Ok(Solution {
        lay: lay.clone(),
        u: s.u,
        residual: s.residual,
        m1: e.torque.cos[0].hypot(e.torque.sin[0]),
        at: (!e.torque.points.is_empty()).then(|| Arc::new(e)),
        coarser: None,
    })
}

/// Where a harmonic ladder begins.
enum Rung {
    /// At the start's H (or one step fewer), to its end.
    Whole,
    /// As `Whole`, but given up where Newton fails at the first H, before any converged: a
    /// point's other starts are tried first.
    Quick,
    /// Where a `Quick` ladder gave up (the layout Newton failed at, and why), on to its end.
    Past(Layout, String),
}

/// How far a harmonic choice got where it found no solution.
#[derive(Clone, Debug)]
pub(crate) struct Unsolved {
    pub why: String,
    /// The most harmonics tried.
    pub most: usize,
    /// The harmonics of the last layout Newton converged with on the way, if any.
    pub converged: Option<usize>,
}

/// Why a harmonic ladder ended without a solution.
enum Missed {
    /// It ran to its end without a solution.
    After(Unsolved),
    /// A `Quick` ladder gave up at its first layout.
    AtStart(Layout, String),
}

/// A ladder's failure, `good` the last solution it converged on.
fn missed(why: String, most: usize, good: &Option<Solution>) -> Missed {
    Missed::After(Unsolved {
        why,
        most,
        converged: good.as_ref().map(|s| s.lay.highest()),
    })
}

impl Missed {
    fn unsolved(self) -> Unsolved {
        match self {
            Missed::After(u) => u,
            Missed::AtStart(lay, e) => Unsolved {
                why: format!("with {} harmonics, {e}", lay.highest()),
                most: lay.highest(),
                converged: None,
            },
        }
    }
}

impl Mhb {
    /// The larger, over both twists, of the highest two harmonics' amplitude relative to the
    /// first harmonic's.
    pub fn tail(&self, s: &Solution) -> f64 {
        let nk = s.lay.ks.len();
        if nk < 2 {
            return f64::INFINITY;
        }
        (0..2)
            .map(|twist| {
                let amp = |i: usize| {
                    let a = s.lay.at(twist, i);
                    s.u[a].hypot(s.u[a + 1])
                };
                amp(nk - 1).hypot(amp(nk - 2))
                    / self.driven_amplitude(s, twist).max(f64::MIN_POSITIVE)
            })
            .fold(0.0, f64::max)
    }

    /// The harmonic the loop's secant stiffness makes resonant at ω: γ_eff/γ.
    /// Under several orders the secant stiffness is read off the most strongly driven harmonic.
    pub fn resonant_harmonic(&self, s: &Solution, omega: f64) -> usize {
        let k = self.dominant_drive();
        let Some(i) = s.lay.ks.iter().position(|&q| q == k) else {
            return 1;
        };
        let a = s.lay.at(0, i);
        let a1 = s.u[a].hypot(s.u[a + 1]) * self.derived.phi_st;
        let m1 = if k == 1 && s.m1.is_finite() {
            s.m1
        } else {
            let e = self.evaluate(&s.lay, &s.u, omega, Want::Residual);
            e.torque.cos[i].hypot(e.torque.sin[i])
        };
        if !(a1 > 0.0 && m1.is_finite()) {
            return 1;
        }
        let omega_eff = (m1 / a1 / self.derived.iz).sqrt();
        (omega_eff / omega).ceil().min(1e6) as usize
    }

    /// The harmonic H must reach at ω beside the tolerance, from a solution there or near: the
    /// loop's resonant one and two more (where asked for), and with the cap the stick's.
    fn harmonic_need(&self, s: &Solution, omega: f64) -> usize {
        let resonant = if self.choice.resonant_need {
            self.resonant_harmonic(s, omega) + 2
        } else {
            1
        };
        resonant.max(self.stick_harmonic(s))
    }

    /// The smallest layout whose highest harmonic is at least `h` (odd ones only where the
    /// motion is symmetric), within the most allowed.
    fn layout_reaching(&self, h: usize) -> Layout {
        let h = h.min(self.settings.max_harmonics).max(1);
        let lay = self.layout(h);
        if lay.highest() < h && h < self.settings.max_harmonics {
            self.layout(h + 1)
        } else {
            lay
        }
    }

    /// With the cap, the harmonic that resolves the stick after a reversal: the discs go from
    /// the reversal to gross slip over a twist of 2φs, in Δτ = √(2·2φs/|φ1″|); `stick_share`
    /// of the harmonics that period holds, 2π/Δτ, resolve it.
    fn stick_harmonic(&self, s: &Solution) -> usize {
        if self.friction.backbone != crate::model::Backbone::Capped {
            return 1;
        }
        let (x1, _) = self.motion_of(&s.lay, &s.u);
        let span = 2.0 * self.friction.phi_s / self.derived.phi_st;
        let curv = x1
            .stationary_points(0.0)
            .iter()
            .map(|&(t, _)| x1.eval(t)[2].abs())
            .fold(0.0, f64::max);
        if curv.is_nan() || curv <= 0.0 {
            return 1;
        }
        let dtau = (2.0 * span / curv).sqrt();
        (self.choice.stick_share * 2.0 * std::f64::consts::PI / dtau)
            .ceil()
            .min(1e6) as usize
    }

    /// The next layout up from `lay`: half as many harmonics again, at least two more.
    pub(super) fn grown(&self, lay: &Layout) -> Layout {
        let h = lay.highest();
        let step = if self.symmetric { 4 } else { 2 };
        self.layout_reaching(h + step.max(h / 2))
    }

    /// Solves at ω from `start` (any layout), choosing H to the tolerance unless fixed.
    pub fn solve(&self, start: &Solution, omega: f64) -> Result<Solution, String> {
        self.solve_reaching(start, omega).map_err(|u| u.why)
    }

    /// [`Mhb::solve`], and where it fails, how far its choice of H got.
    pub(crate) fn solve_reaching(
        &self,
        start: &Solution,
        omega: f64,
    ) -> Result<Solution, Unsolved> {
        self.solve_sparing(start, omega, usize::MAX)
    }

    /// [`Mhb::solve_reaching`], given up where Newton has failed `failures` times on the way
    /// (for a solve that has a cheaper way to its answer where the balance is hard).
    pub(crate) fn solve_sparing(
        &self,
        start: &Solution,
        omega: f64,
        failures: usize,
    ) -> Result<Solution, Unsolved> {
        self.ladder(start, omega, Rung::Whole, failures)
            .map_err(Missed::unsolved)
    }

    /// The harmonic choice from `start`, begun as `rung` says, given up at the `spare`-th
    /// failure of Newton.
    fn ladder(
        &self,
        start: &Solution,
        omega: f64,
        rung: Rung,
        spare: usize,
    ) -> Result<Solution, Missed> {
        if let Some(h) = self.settings.harmonics {
            let lay = self.layout(h);
            return newton(self, &lay, start.lay.convert(&start.u, &lay), omega).map_err(|e| {
                Missed::After(Unsolved {
                    why: e.to_string(),
                    most: lay.highest(),
                    converged: None,
                })
            });
        }
        let mut lay = start.lay.clone();
        let mut u = start.u.clone();
        // where Newton fails at one H (the √ law's torque is continuous but not smooth where an
        // inner loop is born, and a start far off can land there), the next H is tried from the
        // last solution that converged
        let mut good: Option<Solution> = None;
        let mut failures = 0;
        let mut halvings = 0;
        let mut most = 0;
        let mut spent = 0;
        let mut rounds = 64;
        let quick = matches!(rung, Rung::Quick);
        if let Rung::Past(failed, e) = rung {
            // as the whole ladder goes on from its first failure: one failure, one step up
            most = failed.highest();
            spent = 1;
            rounds -= 1;
            if failed.highest() >= self.settings.max_harmonics {
                return Err(missed(
                    format!("with {} harmonics, {e}", failed.highest()),
                    most,
                    &good,
                ));
            }
            failures = 1;
            lay = self.grown(&failed);
            u = start.lay.convert(&start.u, &lay);
        } else if start.residual.is_finite() && self.tail(start) < self.settings.tol / 30.0 {
            // from a neighbour's solution whose highest harmonics are far below the tolerance,
            // one step fewer: along a sweep H follows what each point needs, down as well as up
            let need = self.harmonic_need(start, omega);
            let step = if self.symmetric { 2 } else { 1 };
            let h = lay.highest();
            if h > need.max(3) + step {
                let smaller = self.layout(h - step);
                u = lay.convert(&u, &smaller);
                lay = smaller;
            }
        }
        for _ in 0..rounds {
            most = most.max(lay.highest());
            let mut s = match newton(self, &lay, u, omega) {
                Ok(s) => s,
                Err(e) => {
                    if quick && good.is_none() {
                        return Err(Missed::AtStart(lay, e.to_string()));
                    }
                    spent += 1;
                    if spent >= spare {
                        return Err(missed(
                            format!(
                                "with {} harmonics, {e} (the choice of H gave up after \
                                 {spent} failure{} of Newton)",
                                lay.highest(),
                                if spent == 1 { "" } else { "s" }
                            ),
                            most,
                            &good,
                        ));
                    }
                    let from = good.clone().unwrap_or_else(|| start.clone());
                    // a step up too far for Newton: half of it, from the last solution that
                    // converged (seen with the cap at γ = 0.056: every step of 4 harmonics
                    // from 41 to 121 converges, 45 to 67 does not)
                    let below = from.lay.highest();
                    let mid = self.layout_reaching((below + lay.highest()) / 2);
                    if halvings < self.choice.halvings
                        && below < mid.highest()
                        && mid.highest() < lay.highest()
                    {
                        halvings += 1;
                        u = from.lay.convert(&from.u, &mid);
                        lay = mid;
                        continue;
                    }
                    failures += 1;
                    // two failures in a row, each from the last solution that converged: more
                    // harmonics are not bringing Newton closer (seen where the discs slip all
                    // period and the torque has corners)
                    if failures >= 2 || lay.highest() >= self.settings.max_harmonics {
                        return Err(missed(
                            format!("with {} harmonics, {e}", lay.highest()),
                            most,
                            &good,
                        ));
                    }
                    let next = self.grown(&lay);
                    u = from.lay.convert(&from.u, &next);
                    lay = next;
                    continue;
                }
            };
            let prev = good.replace(s.clone());
            failures = 0;
            let need = self.harmonic_need(&s, omega);
            // a resonant harmonic beyond twice the most allowed cannot be reached, and so far
            // below the resonance the motion is quasi-static: the tail alone decides
            let max = self.settings.max_harmonics;
            let short = need <= self.choice.unreachable * max && s.lay.highest() < need.min(max);
            let tail_met = !short && self.tail(&s) <= self.settings.tol;
            if tail_met {
                let (settled, coarser) = self.first_settled(&s, prev.as_ref(), omega);
                if settled != Some(false) {
                    s.coarser = coarser.map(|c| (omega, c));
                    return Ok(s);
                }
            }
            if lay.highest() >= self.settings.max_harmonics {
                if tail_met {
                    return Err(missed(
                        format!(
                            "{} harmonics {UNMET} {}: the first harmonic still \
                         changes by more than {} of itself from two thirds as many or {} from \
                         half as many",
                            self.settings.max_harmonics,
                            self.settings.tol,
                            self.choice.change_share * self.settings.tol,
                            self.choice.half_share * self.choice.change_share * self.settings.tol
                        ),
                        most,
                        &good,
                    ));
                }
                return Err(missed(
                    format!(
                        "{} harmonics {UNMET} {} (the highest carry {:.1e} of the \
                     first)",
                        self.settings.max_harmonics,
                        self.settings.tol,
                        self.tail(&s)
                    ),
                    most,
                    &good,
                ));
            }
            let next = if short && need <= self.settings.max_harmonics {
                self.layout_reaching(need.max(lay.highest() + 1))
            } else {
                // beyond the most allowed (γ far below the resonance) a jump there starts
                // Newton too far off: up in steps, each from the last
                self.grown(&lay)
            };
            u = s.lay.convert(&s.u, &next);
            lay = next;
        }
        Err(missed(
            "the harmonic choice did not settle".into(),
            most,
            &good,
        ))
    }

    /// With the cap, where the discs both stick and slip, the first harmonic converges in H far
    /// more slowly than the highest harmonics shrink (corners in the motion; measured: 1.2 % off
    /// the simulation with the highest at 10⁻⁴ of the first, about H⁻² at first): its change
    /// from a layout two thirds as large (about 1.25 times its error there) must stay within
    /// `change_share`·tol, and from one half as large within `half_share` times that (tighter
    /// shares reject good answers: the change is not monotone in H, measured ±0.3 % around 60
    /// harmonics). The error even changes sign as H grows (spurious small inner loops of the
    /// truncated φ1 come and go), so two thirds alone can fall on a zero crossing: seen 1.26 %
    /// off with a change of 0.42 %. `None` where either layout does not converge. Beside the
    /// verdict, the largest change where both layouts were solved afresh (what
    /// [`Mhb::error_estimate`] would solve again).
    fn first_settled(
        &self,
        s: &Solution,
        prev: Option<&Solution>,
        omega: f64,
    ) -> (Option<bool>, Option<f64>) {
        let h = s.lay.highest();
        if !self.choice.settle_check
            || self.friction.backbone != crate::model::Backbone::Capped
            || h < 5
        {
            return (Some(true), None);
        }
        if self
            .evaluate(&s.lay, &s.u, omega, Want::Residual)
            .torque
            .slip_share
            <= 0.0
        {
            return (Some(true), None);
        }
        let first = |x: &Solution, twist: usize| self.driven_amplitude(x, twist);
        let (mut largest, mut fresh) = (0.0f64, true);
        // two thirds and half as many: with the error about H⁻², their changes are about 1.25
        // and 3 times the error; both must agree, as one can fall where the error crosses zero
        for (target, allowed) in [
            (2 * h / 3, self.choice.change_share),
            (h / 2, self.choice.half_share * self.choice.change_share),
        ] {
            let other = match prev {
                // the last H tried, where it was about as far below
                Some(p) if (target * 3 / 4..=target).contains(&p.lay.highest()) => {
                    fresh = false;
                    p.clone()
                }
                _ => {
                    let lay = self.layout_reaching(target);
                    fresh &= lay.highest() < h;
                    match newton(self, &lay, s.lay.convert(&s.u, &lay), omega) {
                        Ok(o) => o,
                        Err(_) => return (None, None),
                    }
                }
            };
            let change = (0..2)
                .map(|t| {
                    (first(s, t) - first(&other, t)).abs() / first(s, t).max(f64::MIN_POSITIVE)
                })
                .fold(0.0, f64::max);
            if change > allowed * self.settings.tol {
                return (Some(false), None);
            }
            largest = largest.max(change);
        }
        (Some(true), fresh.then_some(largest))
    }

    /// The state of a solution, without a stability verdict.
    pub(crate) fn plain_state(&self, s: &Solution, omega: f64) -> SteadyState {
        match &s.at {
            Some(e) => self.state_with(&s.lay, &s.u, omega, s.residual, e),
            None => self.state(&s.lay, &s.u, omega, s.residual),
        }
    }

    /// The relative error of a solution's first harmonics, estimated from the change in H:
    /// `estimate_factor` times the largest, over both twists, of the first harmonic's relative
    /// change from the same motion solved with two thirds and with half of its harmonics, and at
    /// least the highest two harmonics' share (the truncation's own size, where the first
    /// harmonic has long settled). `None` where a smaller layout does not converge.
    pub fn error_estimate(&self, s: &Solution, omega: f64) -> Option<f64> {
        if let Some((at, change)) = s.coarser
            && at == omega
        {
            let estimate = (self.choice.estimate_factor * change).max(self.tail(s));
            return estimate.is_finite().then_some(estimate);
        }
        let h = s.lay.highest();
        let first = |x: &Solution, twist: usize| self.driven_amplitude(x, twist);
        let mut change = 0.0f64;
        for target in [2 * h / 3, h / 2] {
            let lay = self.layout_reaching(target.max(1));
            if lay.highest() >= h {
                continue;
            }
            let other = newton(self, &lay, s.lay.convert(&s.u, &lay), omega).ok()?;
            for t in 0..2 {
                let a = first(s, t).max(f64::MIN_POSITIVE);
                change = change.max((first(&other, t) - a).abs() / a);
            }
        }
        let estimate = (self.choice.estimate_factor * change).max(self.tail(s));
        estimate.is_finite().then_some(estimate)
    }

    /// How far a first-harmonic answer (in [`super::super::harmonic::Hb`]'s unknowns) is off:
    /// `estimate_factor` times the larger relative change of a1 and a2 (of the new a1, a2)
    /// when the same motion is solved with `check_harmonics` harmonics (the next of them
    /// where Newton does not close): Newton from the first harmonic at a small layout, about
    /// 45 µs a state. `None` where none closes.
    pub fn first_harmonic_error(&self, u4: &[f64; 4], omega: f64) -> Option<f64> {
        let a = [u4[0].hypot(u4[1]), u4[2].hypot(u4[3])];
        if !(a[0] > 0.0 && a[1] > 0.0) {
            return None;
        }
        self.choice.check_harmonics.iter().find_map(|&h| {
            let lay = self.layout(h);
            let u = self.from_first_harmonic(u4, &lay, omega);
            let s = newton(self, &lay, u, omega).ok()?;
            // relative to the check's amplitude, the nearer the truth: a first harmonic twice
            // too large is 100 % off, not 50 %
            let change = (0..2)
                .map(|t| {
                    let b = s.first_amplitude(t);
                    (b - a[t]).abs() / b.max(f64::MIN_POSITIVE)
                })
                .fold(0.0, f64::max);
            let e = self.choice.estimate_factor * change;
            e.is_finite().then_some(e)
        })
    }

    /// The state of a solution, with Hill's verdict and the error estimate.
    pub(super) fn state_of(&self, s: &Solution, omega: f64) -> SteadyState {
        let mut st = self.plain_state(s, omega);
        st.error_estimate = self.error_estimate(s, omega);
        let hill = hill::stability(self, &s.lay, &s.u, omega, self.resonant_harmonic(s, omega));
        st.stable = match hill {
            Some(true) => Some(true),
            // Hill's "unstable" stands only where the simulation leaves the motion; where it
            // neither settles nor leaves within its bound (a slowly decaying ring) it cannot
            // be told
            _ => match self.settles_on(&st, omega) {
                Settles::Onto => Some(true),
                Settles::Elsewhere => hill,
                Settles::Undecided => None,
            },
        };
        st
    }

    /// Whether the simulation, started on the first harmonics of `st` (its friction element
    /// loaded to that loop), settles within a bounded run onto the same motion: an attracting
    /// motion, whatever Hill's method says. Hill's reading of the friction element (its
    /// Jacobian taken as if the perturbation were periodic) can show exponents with positive
    /// real parts that no motion has (measured: +0.60 ω with a heavy ring in very viscous oil,
    /// where the simulation settles in a dozen periods).
    fn settles_on(&self, st: &SteadyState, omega: f64) -> Settles {
        use crate::model::time_domain::{SimOptions, Start, simulate};
        let gamma = omega / self.derived.omega0;
        let run = |periods: usize| {
            let opts = SimOptions {
                periods_max: periods,
                max_steps_per_period: CONFIRM_STEPS,
                start: Start::Harmonic {
                    a1: st.a1,
                    phase1: st.phase1,
                    a2: st.a2,
                    phase2: st.phase2,
                },
                ..SimOptions::default()
            };
            let never = Control::default();
            simulate(&self.params, gamma, &opts, &never).ok()
        };
        let gap = |r: &crate::model::time_domain::SimResult| {
            let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(f64::MIN_POSITIVE);
            rel(r.a1, st.a1).max(rel(r.a2, st.a2))
        };
        let Some(last) = run(CONFIRM_PERIODS) else {
            return Settles::Undecided;
        };
        match (last.converged, gap(&last) <= CONFIRM_GAP) {
            (true, true) => Settles::Onto,
            (true, false) => Settles::Elsewhere,
            (false, true) => Settles::Undecided,
            // still on its way: leaving only where the gap grows from a quarter of the way in
            // (a lightly damped slow mode beats about the motion and holds the gap above the
            // bound without growing: the paper's data at γ 1e3 and 1e4)
            (false, false) => match run(CONFIRM_PERIODS / 4) {
                Some(early) if gap(&last) <= LEAVING_GROWTH * gap(&early) => Settles::Undecided,
                _ => Settles::Elsewhere,
            },
        }
    }

    /// Every distinct solution reached from the starts, as a point.
    /// Adds a solve's solution to `found` unless it is one already there; keeps the last error.
    fn keep(
        &self,
        result: Result<Solution, String>,
        found: &mut Vec<Solution>,
        failure: &mut Option<String>,
    ) {
        match result {
            Ok(sol) => {
                let first = Solution::first_harmonics;
                let f = first(&sol);
                let size = f.iter().map(|v| v * v).sum::<f64>().sqrt();
                let dup = found.iter().any(|o| {
                    let g = first(o);
                    f.iter()
                        .zip(g)
                        .map(|(a, b)| (a - b) * (a - b))
                        .sum::<f64>()
                        .sqrt()
                        <= 1e-6 * size
                });
                if !dup {
                    found.push(sol);
                }
            }
            Err(e) => *failure = Some(e),
        }
    }

    /// The first of `alternatives` whose harmonic choice converges at ω. Each is tried first
    /// only as far as Newton converges at its own H: where a predicted start fails there, the
    /// ladder up from it was seen to fail four times more (75 ms with the cap at γ = 0.074)
    /// before the neighbour's own solution converged at once. The ladders given up go on to
    /// their ends, in turn, where no alternative converged so.
    /// Where none converges, the last alternative's failure is the one said, as when each was
    /// tried whole in turn.
    fn first_of(&self, alternatives: &[Solution], omega: f64) -> Result<Solution, String> {
        let mut why = vec![String::from("no start"); alternatives.len().max(1)];
        let mut given_up = Vec::new();
        for (i, s) in alternatives.iter().enumerate() {
            let rung = if alternatives.len() > 1 {
                Rung::Quick
            } else {
                Rung::Whole
            };
            match self.ladder(s, omega, rung, usize::MAX) {
                Ok(sol) => return Ok(sol),
                Err(Missed::AtStart(lay, e)) => given_up.push((i, lay, e)),
                Err(missed) => why[i] = missed.unsolved().why,
            }
        }
        for (i, lay, e) in given_up {
            match self.ladder(&alternatives[i], omega, Rung::Past(lay, e), usize::MAX) {
                Ok(sol) => return Ok(sol),
                Err(missed) => why[i] = missed.unsolved().why,
            }
        }
        Err(why.pop().unwrap_or_default())
    }

    /// Every distinct solution reached at γ, each pass of `starts` tried from its alternatives
    /// in turn until one converges; where one fails and `retry`, first-harmonic balance's
    /// solutions are tried too (not when they were the starts: the same failures again).
    fn point(
        &self,
        gamma: f64,
        starts: Vec<Vec<Solution>>,
        retry: bool,
        verdict: Verdict,
    ) -> (Point, Vec<Solution>) {
        let omega = gamma * self.derived.omega0;
        let mut found: Vec<Solution> = Vec::new();
        let mut failure = None;
        let mut failed = false;
        let mut passes: Vec<Vec<Solution>> = starts;
        let mut round = 0;
        while round < 2 {
            for alternatives in std::mem::take(&mut passes) {
                let result = self.first_of(&alternatives, omega);
                failed |= result.is_err();
                self.keep(result, &mut found, &mut failure);
            }
            round += 1;
            // where a pass found nothing (across a fold the trace did not resolve)
            if round == 1 && failed && retry {
                let lay = self.first_layout();
                passes = self
                    .first_harmonic_starts(omega)
                    .into_iter()
                    .map(|u| vec![Solution::guess(lay.clone(), u)])
                    .collect();
            }
        }
        let mut solutions: Vec<SteadyState> = found
            .iter()
            .map(|s| match verdict {
                Verdict::Hill => self.state_of(s, omega),
                Verdict::Skip => self.plain_state(s, omega),
            })
            .collect();
        let mut order: Vec<usize> = (0..found.len()).collect();
        order.sort_by(|&a, &b| solutions[a].amp1.total_cmp(&solutions[b].amp1));
        solutions = order.iter().map(|&i| solutions[i].clone()).collect();
        let found = order.into_iter().map(|i| found[i].clone()).collect();
        let p = match (solutions.is_empty(), failure) {
            (true, Some(why)) => Point::none(gamma, format!("multi-harmonic balance: {why}")),
            _ => Point::new(gamma, solutions),
        };
        (p, found)
    }

    /// Every solution at γ, from first-harmonic balance's starts.
    pub fn solve_at(&self, gamma: f64) -> (Point, Vec<Solution>) {
        self.solve_at_with(gamma, Verdict::Hill)
    }

    /// [`Mhb::solve_at`], its states with `verdict`.
    pub fn solve_at_with(&self, gamma: f64, verdict: Verdict) -> (Point, Vec<Solution>) {
        let omega = gamma * self.derived.omega0;
        let lay = self.first_layout();
        let starts = self
            .first_harmonic_starts(omega)
            .into_iter()
            .map(|u| vec![Solution::guess(lay.clone(), u)])
            .collect();
        let (p, found) = self.point(gamma, starts, false, verdict);
        if p.solutions.is_empty() && p.why.is_none() {
            return (
                Point::none(
                    gamma,
                    "multi-harmonic balance found no start: first-harmonic balance has no \
                     solution here",
                ),
                found,
            );
        }
        (p, found)
    }

    /// The first harmonic alone (with the mean unknowns where there are any).
    pub fn first_layout(&self) -> Layout {
        self.layout(1)
    }

    /// The layout continuation traces with.
    fn trace_layout(&self) -> Layout {
        self.layout(
            self.settings
                .harmonics
                .unwrap_or(self.choice.trace_harmonics),
        )
    }
}

/// The multi-harmonic solver of one parameter set.
pub struct MhbSolver {
    pub mhb: Mhb,
}

impl MhbSolver {
    /// The solver, or why it cannot be (a mean engine torque with no oil: the ring does not follow
    /// the drivetrain's mean acceleration, and no motion with periodic velocities exists).
    pub fn new(mhb: Mhb) -> Result<MhbSolver, ModelError> {
        if !mhb.symmetric && mhb.params.c == 0.0 {
            return Err(ModelError::NoSolution(
                "with a mean engine torque and no oil (c = 0) the ring does not share the \
                 drivetrain's mean acceleration: no steady state has periodic velocities"
                    .into(),
            ));
        }
        Ok(MhbSolver { mhb })
    }
}

impl MhbSolver {
    /// The sweep's plan, its states with `verdict`.
    fn mhb_plan(&self, grid: &GammaGrid, verdict: Verdict) -> MhbPlan<'_> {
        let lay = self.mhb.trace_layout();
        let r = AtLayout {
            mhb: &self.mhb,
            lay: lay.clone(),
        };
        let opts = continuation::Options {
            max_steps: 5_000,
            ..continuation::Options::default()
        };
        let segments =
            continuation::trace_past_stalls(&r, grid.min, grid.max, &opts).map(Segments::new);
        MhbPlan {
            solver: self,
            grid: *grid,
            lay,
            segments,
            verdict,
        }
    }

    /// Every point of the grid with the solutions behind its states (for warm starts), in one
    /// chain on this thread, the states without a stability verdict.
    pub fn trace(&self, grid: &GammaGrid) -> Vec<(Point, Vec<Solution>)> {
        self.mhb_plan(grid, Verdict::Skip).found(0..grid.n)
    }
}

impl SteadySolver for MhbSolver {
    fn kind(&self) -> Solver {
        Solver::MultiHarmonic
    }

    fn solve_at(&self, gamma: f64) -> Point {
        self.mhb.solve_at(gamma).0
    }

    fn plan<'a>(&'a self, grid: &GammaGrid) -> Box<dyn SweepPlan + 'a> {
        Box::new(self.mhb_plan(grid, Verdict::Hill))
    }
}

struct MhbPlan<'a> {
    solver: &'a MhbSolver,
    grid: GammaGrid,
    lay: Layout,
    segments: Option<Segments>,
    verdict: Verdict,
}

/// Points beyond which a sweep's chunks grow from one point (the explorer's curves have 500).
const LONG_SWEEP: usize = 512;

impl SweepPlan for MhbPlan<'_> {
    /// Small: a point costs about a millisecond, and the two cores should share a sweep.
    fn chunk(&self) -> usize {
        16
    }

    /// One for a long sweep, whose first chunks lie all far below the resonance, where a point
    /// can cost half a second (capped, Mm = 30 N m, γ = 0.05; 128 points took 20 s before the
    /// first was out). A whole chunk up to [`LONG_SWEEP`] points: a chunk's first point is not
    /// warm-started, and at the family points cold starts fall outside their estimate more
    /// often (96.0 % of them bounded with chunks of 16, 94.2 % with chunks of 1, 2, 4, 8).
    fn first_chunk(&self) -> usize {
        if self.grid.n > LONG_SWEEP {
            1
        } else {
            self.chunk()
        }
    }

    fn points(&self, range: Range<usize>) -> Vec<Point> {
        self.found(range).into_iter().map(|(p, _)| p).collect()
    }
}

impl MhbPlan<'_> {
    /// Each point polishes the trace's passes, each from the last point's solution nearest to
    /// it (its harmonics and H included) where there is one.
    fn found(&self, range: Range<usize>) -> Vec<(Point, Vec<Solution>)> {
        let mhb = &self.solver.mhb;
        // the solutions at the last three γ, for the warm start and its predictor
        let mut last: (f64, Vec<Solution>) = (f64::NAN, Vec::new());
        let mut before: (f64, Vec<Solution>) = (f64::NAN, Vec::new());
        let mut earlier: (f64, Vec<Solution>) = (f64::NAN, Vec::new());
        let remember = |last: &mut (f64, Vec<Solution>),
                        before: &mut (f64, Vec<Solution>),
                        earlier: &mut (f64, Vec<Solution>),
                        g: f64,
                        found: Vec<Solution>| {
            *earlier = std::mem::replace(before, std::mem::replace(last, (g, found)));
        };
        range
            .map(|i| {
                let g = self.grid.value(i);
                let Some(seg) = &self.segments else {
                    let (p, found) = mhb.solve_at_with(g, self.verdict);
                    remember(&mut last, &mut before, &mut earlier, g, found.clone());
                    return (p, found);
                };
                let guesses = seg.guesses(g);
                if guesses.is_empty() {
                    // no pass of the trace here: every solution from first-harmonic balance's
                    let (p, found) = mhb.solve_at_with(g, self.verdict);
                    remember(&mut last, &mut before, &mut earlier, g, found.clone());
                    return (p, found);
                }
                let starts: Vec<Vec<Solution>> = guesses
                    .into_iter()
                    .map(|u| {
                        let guess = Solution::guess(self.lay.clone(), u);
                        // the neighbour's solution first (its harmonics and H), the trace's
                        // own guess where that fails (across a fold the trace did not resolve)
                        let Some(warm) = nearest(&last.1, &guess) else {
                            return vec![guess];
                        };
                        let old = nearest(&before.1, &warm);
                        let oldest = old.as_ref().and_then(|o| nearest(&earlier.1, o));
                        let known = [oldest.map(|s| (earlier.0, s)), old.map(|s| (before.0, s))];
                        match predict(&known, (last.0, &warm), g) {
                            Some(ahead) => vec![ahead, warm, guess],
                            None => vec![warm, guess],
                        }
                    })
                    .collect();
                let (p, found) = mhb.point(g, starts, true, self.verdict);
                remember(&mut last, &mut before, &mut earlier, g, found.clone());
                (p, found)
            })
            .collect()
    }
}

/// The start at γ = `g` from the solutions at earlier γ of the sweep (`known`: two before the
/// warm start, either possibly missing), in `warm`'s layout: the parabola through all three, its
/// error third order in the step, or the line through the last two; `None` where `g` is not at
/// most two steps ahead.
fn predict(
    known: &[Option<(f64, Solution)>; 2],
    warm: (f64, &Solution),
    g: f64,
) -> Option<Solution> {
    let (g1, warm) = warm;
    let Some((g0, old)) = &known[1] else {
        return None;
    };
    let t = (g - g1) / (g1 - g0);
    if !(t.is_finite() && t > 0.0 && t <= 2.0) {
        return None;
    }
    let u0 = old.lay.convert(&old.u, &warm.lay);
    let mut u = &warm.u + (&warm.u - &u0) * t;
    if let Some((g2, oldest)) = &known[0] {
        let (g0, g2) = (*g0, *g2);
        // Lagrange's weights at g over g1, g0, g2 (sweeping one way, evenly or not)
        let w1 = (g - g0) * (g - g2) / ((g1 - g0) * (g1 - g2));
        let w0 = (g - g1) * (g - g2) / ((g0 - g1) * (g0 - g2));
        let w2 = (g - g1) * (g - g0) / ((g2 - g1) * (g2 - g0));
        if [w0, w1, w2].iter().all(|w| w.is_finite()) && (g0 - g2) * (g1 - g0) > 0.0 {
            let u2 = oldest.lay.convert(&oldest.u, &warm.lay);
            u = &warm.u * w1 + u0 * w0 + u2 * w2;
        }
    }
    // the warm start's evaluation is not this one's
    Some(Solution {
        u,
        at: None,
        coarser: None,
        ..warm.clone()
    })
}

/// The solution of `pool` whose first harmonics lie within 20 % of `guess`'s, nearest first.
fn nearest(pool: &[Solution], guess: &Solution) -> Option<Solution> {
    let first = Solution::first_harmonics;
    let g = first(guess);
    let size = g.iter().map(|v| v * v).sum::<f64>().sqrt();
    pool.iter()
        .map(|s| {
            let f = first(s);
            let d = f
                .iter()
                .zip(g)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt();
            (d, s)
        })
        .filter(|(d, _)| *d <= 0.2 * size)
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, s)| s.clone())
}

/// One of the capped map's dearest cells (p = 8.83·10⁴ N/m², C = 2.4 N m s, γ = 0.05, where the
/// discs pass from slip to stick): the balance at the default settings, its solution with 19
/// harmonics, and ω.
#[cfg(test)]
pub(super) fn dearest_cell() -> (Mhb, Solution, f64) {
    let params = crate::model::params::DamperParams {
        backbone: crate::model::params::Backbone::Capped,
        p: 8.8344e4,
        c: 2.4,
        ..Default::default()
    };
    let fixed = super::MhbSettings {
        harmonics: Some(19),
        ..Default::default()
    };
    let gamma = 0.05;
    let (_, sols) = Mhb::new(&params, fixed)
        .unwrap()
        .solve_at_with(gamma, Verdict::Skip);
    let start = sols.first().expect("19 harmonics solve").clone();
    let mhb = Mhb::new(&params, super::MhbSettings::default()).unwrap();
    let omega = gamma * mhb.derived.omega0;
    (mhb, start, omega)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::{Backbone, DamperParams};

    /// Where the harmonic choice solved the two smaller layouts itself, the error estimate read
    /// off them is the one solved again, bit for bit.
    #[test]
    fn the_error_estimate_from_the_choice_s_checks_is_the_one_solved_again() {
        let params = DamperParams {
            backbone: Backbone::Capped,
            ..Default::default()
        };
        let mhb = Mhb::new(&params, super::super::MhbSettings::default()).unwrap();
        let gamma = 0.05;
        let (_, sols) = mhb.solve_at_with(gamma, Verdict::Skip);
        let s = sols.first().expect("the point solves");
        let omega = gamma * mhb.derived.omega0;
        assert!(s.coarser.is_some(), "the choice checked the first harmonic");
        let read = mhb.error_estimate(s, omega);
        let solved = mhb.error_estimate(
            &Solution {
                coarser: None,
                ..s.clone()
            },
            omega,
        );
        assert!(read.is_some());
        assert_eq!(read.map(f64::to_bits), solved.map(f64::to_bits));
    }

    /// A start whose Newton fails at its own H gives way to the point's next start, which
    /// converges as it would alone; where it is the only one left, its ladder goes on past that
    /// failure exactly as the whole ladder from it would.
    #[test]
    fn a_start_that_fails_at_its_own_h_gives_way_and_its_ladder_goes_on_as_the_whole_one() {
        let params = DamperParams {
            backbone: Backbone::Capped,
            p: 8.8e4,
            c: 2.4,
            ..Default::default()
        };
        let settings = super::super::MhbSettings {
            tol: 0.01,
            ..Default::default()
        };
        let mhb = Mhb::new(&params, settings).unwrap();
        let gamma = 0.3;
        let omega = gamma * mhb.derived.omega0;
        let (_, found) = mhb.solve_at_with(gamma, Verdict::Skip);
        let good = found.first().expect("a solution at γ = 0.3").clone();
        // starts off the solution by a growing factor, until one fails at its own H
        let bad = [1.3, 1.6, 2.0, 3.0, 5.0]
            .into_iter()
            .map(|k| Solution::guess(good.lay.clone(), &good.u * k))
            .find(|s| {
                matches!(
                    mhb.ladder(s, omega, Rung::Quick, usize::MAX),
                    Err(Missed::AtStart(..))
                )
            })
            .expect("a start off by some factor fails at its own H");
        let Err(Missed::AtStart(lay, e)) = mhb.ladder(&bad, omega, Rung::Quick, usize::MAX) else {
            unreachable!()
        };
        let whole = mhb.ladder(&bad, omega, Rung::Whole, usize::MAX);
        let past = mhb.ladder(&bad, omega, Rung::Past(lay, e), usize::MAX);
        // the way up from that failure reaches a solution, the same both ways
        let whole = whole.ok().expect("the whole ladder converges higher up");
        let past = past
            .ok()
            .expect("the ladder past its first failure converges");
        assert_eq!(whole.lay.highest(), past.lay.highest());
        assert_eq!(whole.u, past.u);
        let alone = mhb.solve(&good, omega).expect("the solution itself solves");
        let first = mhb
            .first_of(&[bad, good], omega)
            .expect("the second start solves");
        assert_eq!(first.u, alone.u);
        // where the bad start's whole ladder had been taken first, the answer would differ
        assert!(whole.lay.highest() != alone.lay.highest() || whole.u != alone.u);
    }

    /// Where the whole ladder from a start fails (with the cap at γ = 0.05, p = 8.83·10⁴ N/m²,
    /// C = 2.4 N m s, one of the capped map's dearest cells), the ladder given up at its own H
    /// and taken on past it fails alike: the same words, the same most harmonics tried.
    #[test]
    fn a_ladder_taken_on_past_its_first_failure_fails_as_the_whole_one() {
        let (mhb, near, omega) = dearest_cell();
        let (bad, lay, e) = [1.3, 1.6, 2.0, 3.0, 5.0]
            .into_iter()
            .find_map(|k| {
                let s = Solution::guess(near.lay.clone(), &near.u * k);
                match mhb.ladder(&s, omega, Rung::Quick, usize::MAX) {
                    Err(Missed::AtStart(lay, e)) => Some((s, lay, e)),
                    _ => None,
                }
            })
            .expect("a start off by some factor fails at its own H");
        let whole = mhb.ladder(&bad, omega, Rung::Whole, usize::MAX);
        let past = mhb.ladder(&bad, omega, Rung::Past(lay, e), usize::MAX);
        let (Err(whole), Err(past)) = (whole, past) else {
            panic!("both ladders should fail here");
        };
        let (whole, past) = (whole.unsolved(), past.unsolved());
        assert_eq!(whole.why, past.why);
        assert_eq!(whole.most, past.most);
        assert_eq!(whole.converged, past.converged);
    }
}
