//! Digital simulation of the reduced equations (2.5, or the `housing` form) from rest, with the
//! hysteretic element's branch switches as located events (model docs §2, §3, §8).
//!
//! Variables are scaled so that one tolerance serves every γ: τ = ωt, x = φ/φst, u = φ'/(ωφst).
//! A reversal counts once the velocity against the branch exceeds a dead band; the new branch
//! starts at the extreme twist reached. Below the dead band the element follows its branch back
//! elastically: without it, the √ law's unbounded stiffness at a turning point makes the motion
//! chatter through ever smaller reversals. The first harmonics are projected from the velocity,
//! which stays periodic when a mean torque makes φ2 drift.

mod analysis;
mod convergence;
mod events;
pub mod runup;

use rayon::prelude::*;
use std::collections::VecDeque;
use std::f64::consts::PI;

use super::ModelError;
use super::friction::Friction;
use super::hysteresis::Element;
use super::params::{Coupling, DamperParams, Derived};
use crate::numerics::control::Control;
use crate::numerics::ode::{self, State, Step};
use analysis::{Run, Sample};
use events::Event;

/// Where a simulation starts.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Start {
    /// At rest and untwisted, as the paper simulates.
    #[default]
    Rest,
    /// On a first-harmonic motion, in the convention of [`super::steady::SteadyState`]
    /// (a = A/φst, φ1 = a1 cos(τ − ϕ1), φ2 = a2 cos(τ − ϕ1 − ϕ2)), at the sample nearest φ1's
    /// maximum, the friction element loaded along its virgin curve to there: from the next
    /// reversal on, it runs the steady loop of that amplitude. This reaches a branch that
    /// motion from rest does not (the upper one of a jump region).
    Harmonic {
        a1: f64,
        phase1: f64,
        a2: f64,
        phase2: f64,
    },
}

/// Settings of one simulation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimOptions {
    /// Give up after this many periods (the result says it did not converge).
    pub periods_max: usize,
    /// Converged when a1 and a2 change by less than this (relative) from one period to the next.
    pub tol: f64,
    /// Velocity dead band for a reversal, relative to ω φst.
    pub dead_band: f64,
    pub rtol: f64,
    pub atol: f64,
    /// Samples per period for the projections and the trace.
    pub samples: usize,
    /// Periods averaged once converged.
    pub average_periods: usize,
    /// Where the motion starts (at rest unless set).
    pub start: Start,
    /// The step budget: give up (not converged, with the reason) once one period takes more
    /// accepted steps than this.
    pub max_steps_per_period: usize,
    /// The whole run's step budget: give up (not converged, with the reason) after this many
    /// accepted steps, however many periods that is.
    pub max_steps: usize,
    /// Highest harmonic reported.
    pub harmonics: usize,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            periods_max: 5000,
            tol: 1e-6,
            dead_band: 1e-7,
            rtol: 1e-9,
            atol: 1e-11,
            samples: 128,
            average_periods: 4,
            start: Start::Rest,
            max_steps_per_period: 20_000,
            max_steps: MAX_STEPS,
            harmonics: 15,
        }
    }
}

/// The default step budget of one run: about 3 s of one core on the project's machine, and
/// 2 000 steps a period over the default 5 000 periods (a run that settles takes some
/// thousands). A run whose friction chatters (p = 10⁸ N/m², μ = 2 at γ = 0.3: 10 700 steps a
/// period) stops there instead of after 20 s.
pub const MAX_STEPS: usize = 10_000_000;

/// Work per period in the last simulated period \[J\].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnergyBalance {
    pub input: f64,
    pub discs: f64,
    pub oil: f64,
    /// Kinetic energy at the period's end minus at its start.
    pub kinetic_change: f64,
}

/// A steady state found by simulation.
#[derive(Clone, Debug, PartialEq)]
pub struct SimResult {
    pub gamma: f64,
    /// First-harmonic a1 = A1/φst, a2 = A2/φst, averaged over the last periods.
    pub a1: f64,
    pub a2: f64,
    /// Phases as in the steady state of harmonic balance \[rad\].
    pub phase1: f64,
    pub phase2: f64,
    pub a1_half_peak_to_peak: f64,
    pub a2_half_peak_to_peak: f64,
    /// 3rd and 5th harmonic of φ1 relative to its 1st.
    pub a1_h3: f64,
    pub a1_h5: f64,
    /// Amplitude of harmonic k of φ1 and φ2 over φst at index k (0 at index 0), from the
    /// velocities: the same meaning as multi-harmonic balance's.
    pub harmonics1: Vec<f64>,
    pub harmonics2: Vec<f64>,
    /// Net slip of φ1 per period over φst (the discs ratchet where it is not zero).
    pub drift_per_period: f64,
    pub periods: usize,
    pub converged: bool,
    /// Why the run stopped before converging, where it did for another reason than the period cap.
    pub stopped: Option<String>,
    pub energy: EnergyBalance,
    /// (t \[s\], φ1 \[rad\], φ2 \[rad\], M [N m]) over the last period.
    pub trace: Vec<[f64; 4]>,
    /// Accepted steps and branch events (reversals, rejoins).
    pub steps: usize,
    pub events: usize,
}

impl SimResult {
    /// The settled motion as a steady state: its first harmonics, the friction and oil work of
    /// its last period, the loop's peak torque and the share of the period at Ms (the cap's
    /// gross slip; the √ law's share is not read off a run). Stable: the motion a run from rest
    /// settles on attracts. Its `residual` is the run's settling tolerance (the relative change
    /// of a1 and a2 from one period to the next), and it carries no error estimate: the
    /// simulation is the reference the other solvers are measured against.
    pub fn steady_state(
        &self,
        params: &DamperParams,
        opts: &SimOptions,
    ) -> Result<super::steady::SteadyState, ModelError> {
        let d = params.derived()?;
        let f = Friction::of(params, &d);
        let omega = self.gamma * d.omega0;
        let mut st = super::steady::SteadyState::new(
            params,
            &d,
            &f,
            omega,
            [self.a1 * d.phi_st, self.a2 * d.phi_st],
            [self.phase1, self.phase2],
        );
        let peak = self.trace.iter().map(|r| r[3].abs()).fold(0.0, f64::max);
        st.torque_amplitude = peak;
        st.within_microslip = peak < d.ms;
        if params.backbone == super::params::Backbone::Capped && !self.trace.is_empty() {
            let at_ms = self
                .trace
                .iter()
                .filter(|r| r[3].abs() >= d.ms * (1.0 - 1e-9));
            st.gross_slip_share = at_ms.count() as f64 / self.trace.len() as f64;
        }
        st.energy_discs = self.energy.discs;
        st.energy_oil = self.energy.oil;
        let to_power = omega / (2.0 * PI);
        st.heat_discs = st.energy_discs * to_power;
        st.heat_oil = st.energy_oil * to_power;
        st.stable = Some(true);
        st.residual = opts.tol;
        Ok(st)
    }
}

/// The excitation over τ: Σ_j r_j cos(N_j α(τ) + ψ_j) for the engine orders N_j with their
/// amplitudes r_j (over M0) and phases ψ_j, where the crank angle α starts at α0 from τ0 with
/// rate dα/dτ = `rate` and changes that rate by `accel` a unit of τ (a steady simulation: one
/// order 1 of amplitude 1, α = τ: cos τ exactly).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Profile<'a> {
    /// The steady simulation's profile: the excitation is cos τ, computed as such on the
    /// integrator's innermost path.
    steady: bool,
    /// Borrowed: a profile is copied at every sample, and the orders with their tables are
    /// kilobytes (copied, they slowed `runup_50s` by a quarter).
    orders: &'a runup::Orders,
    tau0: f64,
    alpha0: f64,
    rate: f64,
    accel: f64,
    /// rpm a unit of dα/dτ (60 ω0/2π), where an order's amplitude changes with speed.
    rpm_per_rate: f64,
}

impl Profile<'_> {
    const STEADY: Profile<'static> = Profile {
        steady: true,
        orders: &runup::Orders::single(1.0),
        tau0: 0.0,
        alpha0: 0.0,
        rate: 1.0,
        accel: 0.0,
        rpm_per_rate: 0.0,
    };

    /// The excitation over M0 at τ.
    fn excitation(&self, tau: f64) -> f64 {
        if self.steady {
            tau.cos()
        } else {
            self.ramp_excitation(tau)
        }
    }

    /// The general sum, kept out of line: inlined, it kept the integrator's right-hand side
    /// from being inlined into its steps (`time_domain_point` 2.05 ms against 1.62 ms).
    #[inline(never)]
    fn ramp_excitation(&self, tau: f64) -> f64 {
        let alpha = self.alpha(tau);
        let rpm = self.rpm_per_rate * self.alpha_rate(tau);
        self.orders
            .as_slice()
            .iter()
            .map(|o| {
                let amplitude = match &o.table {
                    None => o.amplitude,
                    Some(t) => t.at(rpm),
                };
                amplitude * (o.order * alpha + o.phase).cos()
            })
            .sum()
    }

    fn alpha(&self, tau: f64) -> f64 {
        let s = tau - self.tau0;
        self.alpha0 + s * (self.rate + 0.5 * self.accel * s)
    }

    /// dα/dτ at τ.
    fn alpha_rate(&self, tau: f64) -> f64 {
        self.rate + self.accel * (tau - self.tau0)
    }
}

struct System<'a> {
    p: &'a DamperParams,
    d: &'a Derived,
    omega: f64,
    housing: f64,
    profile: Profile<'a>,
}

impl System<'_> {
    fn new<'a>(p: &'a DamperParams, d: &'a Derived, omega: f64) -> System<'a> {
        System {
            p,
            d,
            omega,
            housing: if p.coupling == Coupling::Housing {
                1.0
            } else {
                0.0
            },
            profile: Profile::STEADY,
        }
    }

    fn rhs(&self, tau: f64, y: &State, m: f64) -> State {
        let (d, w) = (self.d, self.omega);
        let s = w * w * d.phi_st;
        let v_oil = w * d.phi_st * (y[3] + self.housing * y[1]);
        let excitation = self.profile.excitation(tau);
        [
            y[1],
            (d.z * excitation + d.b - d.p1 * v_oil - m / d.iz) / s,
            y[3],
            (-d.n * v_oil + m / self.p.i2) / s,
        ]
    }
}

/// The integration with the friction element: accepted steps, each cut at the element's first
/// branch event, which [`Stepper::commit`] then applies.
struct Stepper<'a> {
    sys: System<'a>,
    elem: Element,
    phi_st: f64,
    rtol: f64,
    atol: f64,
    dead_band: f64,
    /// The longest step (a sample's spacing: the dense output stays accurate between samples).
    h_max: f64,
    tau: f64,
    y: State,
    f0: State,
    h: f64,
}

impl<'a> Stepper<'a> {
    fn new(
        sys: System<'a>,
        elem: Element,
        opts: &SimOptions,
        h_max: f64,
        tau: f64,
        y: State,
    ) -> Self {
        let phi_st = sys.d.phi_st;
        let mut st = Stepper {
            sys,
            elem,
            phi_st,
            rtol: opts.rtol,
            atol: opts.atol,
            dead_band: opts.dead_band,
            h_max,
            tau,
            y,
            f0: [0.0; 4],
            h: h_max,
        };
        st.f0 = st.rhs_now();
        st
    }

    fn torque(&self, x: f64) -> f64 {
        self.elem.torque(x * self.phi_st)
    }

    fn rhs_now(&self) -> State {
        self.sys.rhs(self.tau, &self.y, self.torque(self.y[0]))
    }

    fn step(&self, h: f64) -> Step {
        ode::step(
            &|t, yy| self.sys.rhs(t, yy, self.torque(yy[0])),
            self.tau,
            &self.y,
            &self.f0,
            h,
            self.rtol,
            self.atol,
        )
    }

    /// The next accepted step and the branch event it ends at; `None` where the step size
    /// would fall below 10⁻¹⁴ (of τ).
    fn next(&mut self) -> Option<(Step, Option<Event>)> {
        loop {
            let s = self.step(self.h);
            if s.err > 1.0 || !s.err.is_finite() {
                self.h = ode::next_h(self.h, if s.err.is_finite() { s.err } else { 1e10 });
                if self.h < 1e-14 {
                    return None;
                }
                continue;
            }
            let event = events::first(&s, &self.elem, self.phi_st, self.dead_band);
            // cut the step at the event (a step of zero length where it is at the start)
            let s = match event {
                Some(e) if e.at() * s.h > 1e-15 => self.step(e.at() * s.h),
                Some(_) => self.step(0.0),
                None => s,
            };
            return Some((s, event));
        }
    }

    /// Moves to the end of `s` and applies its event (samples inside it, taken before, see
    /// the branch it was taken on).
    fn commit(&mut self, s: &Step, event: Option<Event>) {
        let y_old = self.y;
        self.tau = s.t1();
        self.y = s.y1;
        match event {
            Some(Event::Reversal(_)) => {
                // the turn: the extreme twist inside this last piece
                let dir = self.elem.direction();
                let x_ext = if s.h > 0.0 {
                    s.at(events::turn(s, dir))[0]
                } else {
                    y_old[0]
                };
                self.elem.reverse(x_ext * self.phi_st);
                self.f0 = self.rhs_now();
            }
            Some(Event::Rejoin(_)) => {
                self.elem.rejoin();
                self.f0 = self.rhs_now();
            }
            None => {
                if self.elem.direction() == 0.0 && self.y[1].abs() > self.dead_band {
                    self.elem.start_moving(self.y[1]);
                }
                self.f0 = s.f1;
                self.h = ode::next_h(s.h, s.err).min(self.h_max);
            }
        }
    }
}

/// The state at the start and the first sample index; the element is set up to match.
fn initial(start: Start, dtau: f64, elem: &mut Element) -> Result<(f64, State, usize), ModelError> {
    match start {
        Start::Rest => Ok((0.0, [0.0; 4], 1)),
        Start::Harmonic {
            a1,
            phase1,
            a2,
            phase2,
        } => {
            if ![a1, phase1, a2, phase2].iter().all(|v| v.is_finite()) || a1 <= 0.0 || a2 < 0.0 {
                return Err(ModelError::Malformed(format!(
                    "a start on a1 = {a1}, ϕ1 = {phase1}, a2 = {a2}, ϕ2 = {phase2} needs \
                     a1 > 0, a2 ≥ 0 and finite phases"
                )));
            }
            let k0 = (phase1.rem_euclid(2.0 * PI) / dtau).round() as usize;
            let t0 = k0 as f64 * dtau;
            let (t1, t2) = (t0 - phase1, t0 - phase1 - phase2);
            elem.start_moving(1.0);
            Ok((
                t0,
                [a1 * t1.cos(), -a1 * t1.sin(), a2 * t2.cos(), -a2 * t2.sin()],
                k0 + 1,
            ))
        }
    }
}

/// Simulates at frequency ratio γ until the first harmonics settle, the period cap is reached,
/// or a period exceeds the step budget.
pub fn simulate(
    params: &DamperParams,
    gamma: f64,
    opts: &SimOptions,
    control: &Control,
) -> Result<SimResult, ModelError> {
    super::grid::GammaGrid::single(gamma)?;
    if opts.samples < 8 || opts.average_periods == 0 || opts.periods_max < 2 {
        return Err(ModelError::Malformed(
            "simulation needs ≥ 8 samples, ≥ 2 periods".into(),
        ));
    }
    let d = params.derived()?;
    let omega = d.omega(gamma);
    let mut elem = Element::new(Friction::of(params, &d));
    let ns = opts.samples;
    let dtau = 2.0 * PI / ns as f64;
    // samples stay on the grid k·dtau, so every block of `ns` of them is one whole period
    let (tau, y, mut next_sample) = initial(opts.start, dtau, &mut elem)?;
    let mut st = Stepper::new(System::new(params, &d, omega), elem, opts, dtau, tau, y);
    let keep = opts.average_periods.max(1) + 1;
    let mut periods: VecDeque<Vec<Sample>> = VecDeque::with_capacity(keep + 1);
    let mut current: Vec<Sample> = Vec::with_capacity(ns);
    let mut monitor = convergence::Monitor::new(opts.tol);
    let mut run = Run {
        converged: false,
        periods: 0,
        steps: 0,
        events: 0,
        stopped: None,
    };
    let mut converged_at: Option<usize> = None;
    let mut steps_this_period = 0usize;

    while run.periods < opts.periods_max {
        let Some((s, event)) = st.next() else {
            return Err(ModelError::NoSolution(format!(
                "the simulation at γ = {gamma} needs a step below 1e-14 of a period"
            )));
        };
        run.steps += 1;
        steps_this_period += 1;
        if run.steps >= opts.max_steps {
            run.stopped = Some(format!(
                "the simulation's budget of {} integrator steps ran out after {} periods (about \
                 {} steps a period at γ = {gamma}) before the motion settled; --max-steps \
                 raises it",
                opts.max_steps,
                run.periods,
                run.steps / run.periods.max(1)
            ));
            break;
        }
        if steps_this_period > opts.max_steps_per_period {
            run.stopped = Some(format!(
                "a period needed more than {} integrator steps (the equations are stiff at \
                 γ = {gamma}: the oil's relaxation rate n/ω is {}, the friction contact far \
                 stiffer than the excitation), so the simulation gave up",
                opts.max_steps_per_period,
                crate::format::approx(d.n / omega)
            ));
            break;
        }
        // samples inside the step see the branch it was taken on
        while next_sample as f64 * dtau <= s.t1() {
            let ts = next_sample as f64 * dtau;
            let ys = s.at(if s.h > 0.0 { (ts - s.t0) / s.h } else { 1.0 });
            current.push(Sample {
                tau: ts,
                y: ys,
                m: st.torque(ys[0]),
            });
            next_sample += 1;
            if current.len() == ns {
                run.periods += 1;
                steps_this_period = 0;
                let full = std::mem::replace(&mut current, Vec::with_capacity(ns));
                let (x1, y1) = analysis::harmonic(&full, 1.0, 0);
                let (x2, y2) = analysis::harmonic(&full, 1.0, 2);
                periods.push_back(full);
                if periods.len() > keep {
                    periods.pop_front();
                }
                if converged_at.is_none()
                    && monitor.settled((x1.hypot(y1), x2.hypot(y2)), run.periods)
                {
                    converged_at = Some(run.periods);
                }
                if control.cancelled() {
                    return Err(ModelError::NoSolution("cancelled".into()));
                }
            }
        }
        if event.is_some() {
            run.events += 1;
        }
        st.commit(&s, event);
        if converged_at.is_some_and(|c| run.periods >= c + opts.average_periods) {
            break;
        }
    }
    run.converged = converged_at.is_some() && run.stopped.is_none();
    if periods.is_empty() {
        return Err(ModelError::NoSolution(run.stopped.unwrap_or_else(|| {
            format!("the simulation at γ = {gamma} did not complete one period")
        })));
    }
    Ok(analysis::finish(
        params, &d, gamma, omega, &periods, opts, run,
    ))
}

/// Simulates every γ in parallel, each counted by `control`, which stops them.
pub fn sweep(
    params: &DamperParams,
    gammas: &[f64],
    opts: &SimOptions,
    control: &Control,
) -> Result<Vec<SimResult>, ModelError> {
    control.begin(gammas.len());
    gammas
        .par_iter()
        .map(|&g| {
            let r = simulate(params, g, opts, control);
            control.count(1);
            r
        })
        .collect()
}
