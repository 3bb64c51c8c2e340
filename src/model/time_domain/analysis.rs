//! What a simulation reports: harmonics projected from the velocity samples (which stay periodic
//! where a mean torque makes the twists drift), the drift, peak-to-peak values and the energy
//! balance of the last period.

use std::collections::VecDeque;
use std::f64::consts::PI;

use super::{EnergyBalance, SimOptions, SimResult};
use crate::model::params::{Coupling, DamperParams, Derived};

/// One sample of the motion: τ = ωt, the scaled state and the friction torque [N m].
#[derive(Clone, Copy)]
pub struct Sample {
    pub tau: f64,
    pub y: crate::numerics::ode::State,
    pub m: f64,
}

/// Harmonic k's (cos, sin) parts of a twist (variable `var`, 0 or 2), from its velocity.
pub fn harmonic(samples: &[Sample], k: f64, var: usize) -> (f64, f64) {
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

/// Mean of a variable's velocity over the samples (scaled: per radian of ωt).
fn mean_velocity(samples: &[Sample], var: usize) -> f64 {
    samples.iter().map(|s| s.y[var + 1]).sum::<f64>() / samples.len().max(1) as f64
}

/// How a run ended, for [`finish`].
pub struct Run {
    pub converged: bool,
    pub periods: usize,
    pub steps: usize,
    pub events: usize,
    pub stopped: Option<String>,
}

/// Assembles the result from the last periods' samples.
pub fn finish(
    p: &DamperParams,
    d: &Derived,
    gamma: f64,
    omega: f64,
    periods: &VecDeque<Vec<Sample>>,
    opts: &SimOptions,
    run: Run,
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
    let amplitudes = |var: usize| -> Vec<f64> {
        (0..=opts.harmonics)
            .map(|kk| {
                if kk == 0 {
                    0.0
                } else {
                    let (a, b) = harmonic(&tail, kk as f64, var);
                    a.hypot(b)
                }
            })
            .collect()
    };
    let (harmonics1, harmonics2) = (amplitudes(0), amplitudes(2));
    let rel = |kk: usize| harmonics1.get(kk).map_or(0.0, |h| h / a1);
    let last = periods.back().map(|v| v.as_slice()).unwrap_or(&[]);
    let prev_end = periods
        .len()
        .checked_sub(2)
        .and_then(|i| periods[i].last().copied());
    let half_pp = |var: usize| {
        let mean_u = mean_velocity(last, var);
        let vals = last.iter().map(|s| s.y[var] - mean_u * s.tau);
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
        a1_half_peak_to_peak: half_pp(0),
        a2_half_peak_to_peak: half_pp(2),
        a1_h3: rel(3),
        a1_h5: rel(5),
        harmonics1,
        harmonics2,
        drift_per_period: 2.0 * PI * mean_velocity(&tail, 0),
        periods: run.periods,
        converged: run.converged,
        stopped: run.stopped,
        energy,
        trace,
        steps: run.steps,
        events: run.events,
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
