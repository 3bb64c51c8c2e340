//! Digital simulation of the reduced equations (2.5, or the `housing` form) from rest, with the
//! hysteretic element's branch switches as located events (model docs §2, §3, §8).
//!
//! Variables are scaled so that one tolerance serves every γ: τ = ωt, x = φ/φst, u = φ'/(ωφst).
//! A reversal counts once the velocity against the branch exceeds a dead band; the new branch
//! starts at the extreme twist reached. Below the dead band the element follows its branch back
//! elastically: without it, the √ law's unbounded stiffness at a turning point makes the motion
//! chatter through ever smaller reversals. The first harmonics are projected from the velocity,
//! which stays periodic when a mean torque makes φ2 drift.

use rayon::prelude::*;
use std::collections::VecDeque;
use std::f64::consts::PI;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use super::ModelError;
use super::friction::Friction;
use super::hysteresis::Element;
use super::ode::{self, State};
use super::params::{Coupling, DamperParams, Derived};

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
        }
    }
}

/// Work per period in the last simulated period [J].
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
    /// Phases as in the steady state of harmonic balance [rad].
    pub phase1: f64,
    pub phase2: f64,
    pub a1_half_peak_to_peak: f64,
    pub a2_half_peak_to_peak: f64,
    /// 3rd and 5th harmonic of φ1 relative to its 1st.
    pub a1_h3: f64,
    pub a1_h5: f64,
    pub periods: usize,
    pub converged: bool,
    pub energy: EnergyBalance,
    /// (t [s], φ1 [rad], φ2 [rad], M [N m]) over the last period.
    pub trace: Vec<[f64; 4]>,
    /// Accepted steps and branch events (reversals, rejoins).
    pub steps: usize,
    pub events: usize,
}

#[derive(Clone, Copy)]
struct Sample {
    tau: f64,
    y: State,
    m: f64,
}

struct System<'a> {
    p: &'a DamperParams,
    d: &'a Derived,
    omega: f64,
    housing: f64,
}

impl System<'_> {
    fn rhs(&self, tau: f64, y: &State, m: f64) -> State {
        let (d, w) = (self.d, self.omega);
        let s = w * w * d.phi_st;
        let v_oil = w * d.phi_st * (y[3] + self.housing * y[1]);
        [
            y[1],
            (d.z * tau.cos() + d.b - d.p1 * v_oil - m / d.iz) / s,
            y[3],
            (-d.n * v_oil + m / self.p.i2) / s,
        ]
    }
}

/// First-harmonic (and k-th) parts (cos, sin) of a displacement from its velocity samples.
fn harmonic(samples: &[Sample], k: f64, var: usize) -> (f64, f64) {
    let n = samples.len() as f64;
    let (mut c, mut s) = (0.0, 0.0);
    for smp in samples {
        let (sn, cs) = (k * smp.tau).sin_cos();
        c += smp.y[var + 1] * cs;
        s += smp.y[var + 1] * sn;
    }
    // u = −k X sin kτ + k Y cos kτ for x = X cos kτ + Y sin kτ
    let (c, s) = (2.0 * c / n, 2.0 * s / n);
    (-s / k, c / k)
}

fn wrap(a: f64) -> f64 {
    let r = (a + PI).rem_euclid(2.0 * PI) - PI;
    if r <= -PI { r + 2.0 * PI } else { r }
}

/// Simulates from rest at frequency ratio γ until the first harmonics settle.
pub fn simulate(
    params: &DamperParams,
    gamma: f64,
    opts: &SimOptions,
    cancel: &AtomicBool,
) -> Result<SimResult, ModelError> {
    if !(gamma.is_finite() && gamma > 0.0) {
        return Err(ModelError::Malformed(format!(
            "γ = {gamma} must be positive and finite"
        )));
    }
    if opts.samples < 8 || opts.average_periods == 0 || opts.periods_max < 2 {
        return Err(ModelError::Malformed(
            "simulation needs ≥ 8 samples, ≥ 2 periods".into(),
        ));
    }
    let d = params.derived()?;
    let omega = d.omega(gamma);
    let sys = System {
        p: params,
        d: &d,
        omega,
        housing: if params.coupling == Coupling::Housing {
            1.0
        } else {
            0.0
        },
    };
    let mut elem = Element::new(Friction::of(params, &d));
    let torque = |e: &Element, x: f64| e.torque(x * d.phi_st);
    let ns = opts.samples;
    let dtau = 2.0 * PI / ns as f64;
    let eps = opts.dead_band;

    // samples stay on the grid k·dtau, so every block of `ns` of them is one whole period
    let (mut tau, mut y, mut next_sample) = match opts.start {
        Start::Rest => (0.0, [0.0; 4], 1usize),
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
            let y0 = [a1 * t1.cos(), -a1 * t1.sin(), a2 * t2.cos(), -a2 * t2.sin()];
            elem.start_moving(1.0);
            (t0, y0, k0 + 1)
        }
    };
    let mut f0 = sys.rhs(tau, &y, torque(&elem, y[0]));
    let mut h = dtau;
    let keep = opts.average_periods.max(1) + 1;
    let mut periods: VecDeque<Vec<Sample>> = VecDeque::with_capacity(keep + 1);
    let mut current: Vec<Sample> = Vec::with_capacity(ns);
    let mut last_amps: Option<(f64, f64)> = None;
    let (mut steps, mut events) = (0usize, 0usize);
    let mut converged_at: Option<usize> = None;
    let mut done_periods = 0usize;
    let mut quiet_run = 0usize;
    let mut last_change = f64::INFINITY;

    while done_periods < opts.periods_max {
        let s = ode::step(
            &|t, yy| sys.rhs(t, yy, torque(&elem, yy[0])),
            tau,
            &y,
            &f0,
            h,
            opts.rtol,
            opts.atol,
        );
        if s.err > 1.0 || !s.err.is_finite() {
            h = ode::next_h(h, if s.err.is_finite() { s.err } else { 1e10 });
            if h < 1e-14 {
                return Err(ModelError::NoSolution(format!(
                    "the simulation at γ = {gamma} needs a step below 1e-14 of a period"
                )));
            }
            continue;
        }
        // the earliest branch event inside the step, as a fraction θ of it
        let dir = elem.direction();
        let mut event: Option<(f64, bool)> = None;
        if dir != 0.0 {
            // the farthest point of the step along the branch: its end, or where it turned
            let mut th_far = 1.0;
            if s.y1[1] * dir < -eps {
                event = Some((bisect(|th| s.at(th)[1] * dir + eps, 1.0), true));
                th_far = bisect(|th| s.at(th)[1] * dir, 1.0);
            }
            // a target passed on the way there comes first, even if the motion turned back
            if let Some(target) = elem.target().map(|t| t / d.phi_st)
                && (s.at(th_far)[0] - target) * dir >= 0.0
            {
                let th = bisect(|th| -(s.at(th)[0] - target) * dir, th_far);
                if event.is_none_or(|(e, _)| th < e) {
                    event = Some((th, false));
                }
            }
        }
        let s = match event {
            Some((th, _)) if th * s.h > 1e-15 => ode::step(
                &|t, yy| sys.rhs(t, yy, torque(&elem, yy[0])),
                tau,
                &y,
                &f0,
                th * s.h,
                opts.rtol,
                opts.atol,
            ),
            Some(_) => ode::step(
                &|t, yy| sys.rhs(t, yy, torque(&elem, yy[0])),
                tau,
                &y,
                &f0,
                0.0,
                opts.rtol,
                opts.atol,
            ),
            None => s,
        };
        steps += 1;
        // samples inside the step see the branch it was taken on
        while next_sample as f64 * dtau <= s.t1() {
            let ts = next_sample as f64 * dtau;
            let ys = s.at(if s.h > 0.0 { (ts - s.t0) / s.h } else { 1.0 });
            current.push(Sample {
                tau: ts,
                y: ys,
                m: torque(&elem, ys[0]),
            });
            next_sample += 1;
            if current.len() == ns {
                done_periods += 1;
                let full = std::mem::replace(&mut current, Vec::with_capacity(ns));
                let (x1, y1) = harmonic(&full, 1.0, 0);
                let (x2, y2) = harmonic(&full, 1.0, 2);
                let amps = (x1.hypot(y1), x2.hypot(y2));
                periods.push_back(full);
                if periods.len() > keep {
                    periods.pop_front();
                }
                if converged_at.is_none() {
                    let change = last_amps.map_or(f64::INFINITY, |(p1, p2)| {
                        ((amps.0 - p1) / amps.0)
                            .abs()
                            .max(((amps.1 - p2) / amps.1).abs())
                    });
                    // A quiet period changes by less than tol and, where the changes shrink
                    // geometrically, so does all that is left of them (Δ r/(1 − r)); where they
                    // do not shrink, only a change at the noise floor counts.
                    let ratio = change / last_change;
                    let rest = if ratio < 0.9 {
                        change * ratio / (1.0 - ratio)
                    } else if change < 1e-3 * opts.tol {
                        0.0
                    } else {
                        f64::INFINITY
                    };
                    let quiet = change < opts.tol && rest < opts.tol;
                    quiet_run = if quiet { quiet_run + 1 } else { 0 };
                    // a slowly beating envelope pauses at its extremes: the longer the run so
                    // far, the longer the calm it takes
                    if quiet_run >= (done_periods / 10).max(3) {
                        converged_at = Some(done_periods);
                    }
                    last_amps = Some(amps);
                    last_change = change;
                }
                if cancel.load(Ordering::Relaxed) {
                    return Err(ModelError::NoSolution("cancelled".into()));
                }
            }
        }
        let y_old = y;
        tau = s.t1();
        y = s.y1;
        match event {
            Some((_, true)) => {
                // the turn: the extreme twist inside this last piece
                let th0 = bisect(|th| s.at(th)[1] * dir, 1.0);
                let x_ext = if s.h > 0.0 { s.at(th0)[0] } else { y_old[0] };
                elem.reverse(x_ext * d.phi_st);
                events += 1;
                f0 = sys.rhs(tau, &y, torque(&elem, y[0]));
            }
            Some((_, false)) => {
                elem.rejoin();
                events += 1;
                f0 = sys.rhs(tau, &y, torque(&elem, y[0]));
            }
            None => {
                if dir == 0.0 && y[1].abs() > eps {
                    elem.start_moving(y[1]);
                }
                f0 = s.f1;
                h = ode::next_h(s.h, s.err).min(dtau);
            }
        }
        if converged_at.is_some_and(|c| done_periods >= c + opts.average_periods) {
            break;
        }
    }
    Ok(finish(
        params,
        &d,
        gamma,
        omega,
        &periods,
        opts,
        converged_at.is_some(),
        done_periods,
        steps,
        events,
    ))
}

/// θ in [0, hi] where `g` crosses from ≥ 0 to < 0 (g(0) ≥ 0 > g(hi) assumed), to 1e-13.
fn bisect(g: impl Fn(f64) -> f64, hi: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, hi);
    if g(lo) < 0.0 {
        return 0.0;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if g(mid) >= 0.0 {
            lo = mid
        } else {
            hi = mid
        }
        if hi - lo < 1e-13 {
            break;
        }
    }
    hi
}

#[allow(clippy::too_many_arguments)]
fn finish(
    p: &DamperParams,
    d: &Derived,
    gamma: f64,
    omega: f64,
    periods: &VecDeque<Vec<Sample>>,
    opts: &SimOptions,
    converged: bool,
    done: usize,
    steps: usize,
    events: usize,
) -> SimResult {
    let k = opts
        .average_periods
        .min(periods.len().saturating_sub(1))
        .max(1);
    let tail: Vec<Sample> = periods
        .iter()
        .rev()
        .take(k)
        .rev()
        .flatten()
        .copied()
        .collect();
    let (x1, y1) = harmonic(&tail, 1.0, 0);
    let (x2, y2) = harmonic(&tail, 1.0, 2);
    let a1 = x1.hypot(y1);
    let phase1 = y1.atan2(x1);
    let phase2 = wrap(y2.atan2(x2) - phase1);
    let h = |kk: f64| {
        let (a, b) = harmonic(&tail, kk, 0);
        a.hypot(b) / a1
    };
    let last = periods.back().map(|v| v.as_slice()).unwrap_or(&[]);
    let prev_end = periods
        .len()
        .checked_sub(2)
        .and_then(|i| periods[i].last().copied());
    let half_pp = |var: usize, detrend: bool| {
        let mean_u = last.iter().map(|s| s.y[var + 1]).sum::<f64>() / last.len().max(1) as f64;
        let vals = last
            .iter()
            .map(|s| s.y[var] - if detrend { mean_u * s.tau } else { 0.0 });
        let (lo, hi) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(v), h.max(v))
        });
        0.5 * (hi - lo)
    };
    let energy = prev_end
        .map(|first| energy(p, d, omega, first, last))
        .unwrap_or_default();
    let trace = last
        .iter()
        .map(|s| [s.tau / omega, s.y[0] * d.phi_st, s.y[2] * d.phi_st, s.m])
        .collect();
    SimResult {
        gamma,
        a1,
        a2: x2.hypot(y2),
        phase1,
        phase2,
        a1_half_peak_to_peak: half_pp(0, false),
        a2_half_peak_to_peak: half_pp(2, true),
        a1_h3: h(3.0),
        a1_h5: h(5.0),
        periods: done,
        converged,
        energy,
        trace,
        steps,
        events,
    }
}

/// Work of the engine, of the discs and of the oil over one period, by the trapezoid rule on the
/// samples, and the change of kinetic energy. Absolute velocities come from the total angular
/// momentum, which the engine alone changes: Σ Iᵢ φᵢᵢ' = (M0/ω) sin ωt + Mm t from rest.
fn energy(
    p: &DamperParams,
    d: &Derived,
    omega: f64,
    first: Sample,
    last: &[Sample],
) -> EnergyBalance {
    let vs = omega * d.phi_st;
    let itot = p.i1 + p.i2 + p.i3;
    let housing = p.coupling == Coupling::Housing;
    let eval = |s: &Sample| {
        let t = s.tau / omega;
        let (v1, v2) = (s.y[1] * vs, s.y[3] * vs);
        let l = p.m0 / omega * s.tau.sin() + p.mm * t;
        let w11 = (l + (p.i2 + p.i3) * v1 + p.i3 * v2) / itot;
        let (w22, w33) = (w11 - v1, w11 - v1 - v2);
        let v_oil = if housing { v1 + v2 } else { v2 };
        let p_in = (p.m0 * s.tau.cos() + p.mm) * w11;
        let p_discs = s.m * v1;
        let p_oil = p.c * v_oil * (w11 - w33);
        let ke = 0.5 * (p.i1 * w11 * w11 + p.i2 * w22 * w22 + p.i3 * w33 * w33);
        (p_in, p_discs, p_oil, ke)
    };
    let mut pts = vec![first];
    pts.extend_from_slice(last);
    let mut e = EnergyBalance::default();
    for w in pts.windows(2) {
        let dt = (w[1].tau - w[0].tau) / omega;
        let (a, b) = (eval(&w[0]), eval(&w[1]));
        e.input += 0.5 * dt * (a.0 + b.0);
        e.discs += 0.5 * dt * (a.1 + b.1);
        e.oil += 0.5 * dt * (a.2 + b.2);
    }
    e.kinetic_change = eval(&pts[pts.len() - 1]).3 - eval(&pts[0]).3;
    e
}

/// Simulates every γ in parallel; `progress(done, total)` after each, `cancel` stops them.
pub fn sweep(
    params: &DamperParams,
    gammas: &[f64],
    opts: &SimOptions,
    cancel: &AtomicBool,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<SimResult>, ModelError> {
    let done = AtomicUsize::new(0);
    gammas
        .par_iter()
        .map(|&g| {
            let r = simulate(params, g, opts, cancel);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1, gammas.len());
            r
        })
        .collect()
}
