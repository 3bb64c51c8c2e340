//! One steady state of the reduced system and the readouts every solver reports for it.

use serde::Serialize;
use std::f64::consts::PI;
use std::sync::Arc;

use super::friction::Friction;
use super::params::{Coupling, DamperParams, Derived};
use crate::numerics::fourier::trig;

/// A steady state, by its first harmonics: φ1 = A1 cos θ1 + …, φ2 = A2 cos(θ1 − ϕ2) + …,
/// θ1 = ωt − ϕ1. A multi-harmonic solution carries the whole motion in `motion`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SteadyState {
    pub gamma: f64,
    /// Angular frequency ω [rad/s].
    pub omega: f64,
    /// Amplitude of the disc twist A1 \[rad\].
    pub amp1: f64,
    /// Amplitude of the oil-gap twist A2 \[rad\].
    pub amp2: f64,
    /// Lag of φ1 behind the excitation ϕ1 \[rad\], in (−π, π].
    pub phase1: f64,
    /// Lag of φ2 behind φ1, ϕ2 \[rad\], in (−π, π].
    pub phase2: f64,
    /// a1 = A1/φst.
    pub a1: f64,
    /// a2 = A2/φst.
    pub a2: f64,
    /// Peak torque of the friction loop [N m].
    pub torque_amplitude: f64,
    /// Full-slip torque Ms [N m], for comparison.
    pub ms: f64,
    pub within_microslip: bool,
    /// Share of the period the discs spend in gross slip (Masing increment past 2Ms).
    pub gross_slip_share: f64,
    /// Work dissipated per period in the friction discs \[J\].
    pub energy_discs: f64,
    /// Work done per period on the oil \[J\]; negative where the coupling feeds energy in.
    pub energy_oil: f64,
    /// Mean power dissipated in the discs \[W\].
    pub heat_discs: f64,
    /// Mean power taken by the oil \[W\].
    pub heat_oil: f64,
    /// From the slow flow (first harmonic) or Hill's method (multi-harmonic); `None` where it
    /// cannot be decided.
    pub stable: Option<bool>,
    /// ‖F‖ of the solver's equations at this state, scaled so that the excitation is 1: the
    /// evidence that it is a solution.
    pub residual: f64,
    /// Relative error of the first harmonics (a1 and a2, the larger) that the solver estimates
    /// (multi-harmonic balance: from the change in H; the first harmonic: from the motion solved
    /// again with a few harmonics; see `mhb::solve`); `None` where it makes no estimate (a
    /// state inside a band scan, or where the check does not close).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error_estimate: Option<f64>,
    /// The whole periodic motion, where the solver computed more than the first harmonic.
    #[serde(skip)]
    pub motion: Option<Arc<Motion>>,
}

/// A multi-harmonic steady state: the Fourier series of both twists, with drift.
#[derive(Clone, Debug, PartialEq)]
pub struct Motion {
    /// Highest harmonic kept.
    pub harmonics: usize,
    /// (cos, sin) parts of harmonic k of φ1/φst and φ2/φst at index k (k = 0 the mean), in the
    /// frame of the excitation cos ωt.
    pub phi1: Vec<[f64; 2]>,
    pub phi2: Vec<[f64; 2]>,
    /// Mean rates of φ1 and φ2 over φst per radian of ωt (the discs ratchet where the first is
    /// not zero; the ring lags in its oil where the second is not).
    pub drift1: f64,
    pub drift2: f64,
    /// The friction loop along one period, in order of ωt, for the loop view.
    pub loop_points: Vec<LoopPoint>,
}

/// A point of the friction loop of a multi-harmonic motion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoopPoint {
    /// ωt, in [0, 2π).
    pub tau: f64,
    /// φ1 \[rad\], its drift taken out.
    pub phi1: f64,
    /// The friction torque M [N m].
    pub torque: f64,
    /// Past 2Ms from the last reversal (the discs in gross slip).
    pub gross_slip: bool,
}

/// Both twists over φst and their rates per radian of ωt, the drift taken out.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Twists {
    pub phi1: f64,
    pub phi2: f64,
    pub v1: f64,
    pub v2: f64,
}

impl Motion {
    /// Amplitude of harmonic k of a twist over φst, at index k.
    pub fn amplitudes(series: &[[f64; 2]]) -> Vec<f64> {
        series.iter().map(|[c, s]| c.hypot(*s)).collect()
    }

    /// Net slip of φ1 per period over φst.
    pub fn drift_per_period(&self) -> f64 {
        2.0 * PI * self.drift1
    }

    /// Largest |φ1|/φst over the period, the drift taken out.
    pub fn a1_max(&self) -> f64 {
        peak(&self.phi1)
    }

    /// Largest |φ2|/φst over the period, the drift taken out.
    pub fn a2_max(&self) -> f64 {
        peak(&self.phi2)
    }

    /// Both twists at ωt = `tau`, their means and drifts left out (the views' oscillation).
    pub fn twists_at(&self, tau: f64) -> Twists {
        let at = |series: &[[f64; 2]]| {
            let (mut x, mut v) = (0.0, 0.0);
            for (k, [c, s]) in series.iter().enumerate().skip(1) {
                let (sn, cs) = (k as f64 * tau).sin_cos();
                x += c * cs + s * sn;
                v += k as f64 * (s * cs - c * sn);
            }
            (x, v)
        };
        let ((phi1, v1), (phi2, v2)) = (at(&self.phi1), at(&self.phi2));
        Twists { phi1, phi2, v1, v2 }
    }

    /// The loop at ωt = `tau`, between its two nearest points (the period wraps round).
    pub fn loop_at(&self, tau: f64) -> Option<LoopPoint> {
        let pts = &self.loop_points;
        let (first, last) = (pts.first()?, pts.last()?);
        let t = tau.rem_euclid(2.0 * PI);
        let i = pts.partition_point(|p| p.tau <= t);
        let (a, b, span) = match i {
            0 => (last, first, first.tau + 2.0 * PI - last.tau),
            i if i == pts.len() => (last, first, first.tau + 2.0 * PI - last.tau),
            i => (&pts[i - 1], &pts[i], pts[i].tau - pts[i - 1].tau),
        };
        let from = if i == 0 { a.tau - 2.0 * PI } else { a.tau };
        let w = if span > 0.0 {
            ((t - from) / span).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let near = if w < 0.5 { a } else { b };
        Some(LoopPoint {
            tau: t,
            phi1: a.phi1 + w * (b.phi1 - a.phi1),
            torque: a.torque + w * (b.torque - a.torque),
            gross_slip: near.gross_slip,
        })
    }
}

/// Largest |x(θ) − x̄| of a Fourier series (index k: harmonic k, the mean left out): the best of
/// 16 samples per harmonic, refined by Newton on x′ = 0.
fn peak(series: &[[f64; 2]]) -> f64 {
    let h = series.len().saturating_sub(1).max(1);
    // x and its first two derivatives at θ, kθ by rotation (16 H² sines and cosines otherwise)
    let (mut cos, mut sin) = (Vec::with_capacity(h + 1), Vec::with_capacity(h + 1));
    let mut eval = |t: f64| {
        trig(t, h, &mut cos, &mut sin);
        let mut d = [0.0; 3];
        for (k, [c, s]) in series.iter().enumerate().skip(1) {
            let (cs, sn, k) = (cos[k], sin[k], k as f64);
            d[0] += c * cs + s * sn;
            d[1] += k * (s * cs - c * sn);
            d[2] -= k * k * (c * cs + s * sn);
        }
        d
    };
    let n = 16 * h;
    let (mut best, mut at) = (0.0f64, 0.0);
    for j in 0..n {
        let t = 2.0 * PI * j as f64 / n as f64;
        let v = eval(t)[0].abs();
        if v > best {
            (best, at) = (v, t);
        }
    }
    let mut t = at;
    for _ in 0..8 {
        let d = eval(t);
        if d[2] == 0.0 {
            break;
        }
        let step = d[1] / d[2];
        if step.abs() > PI / n as f64 {
            break;
        }
        t -= step;
    }
    best.max(eval(t)[0].abs())
}

impl SteadyState {
    /// Builds the readouts of a state given by its amplitudes and phases.
    pub fn new(
        params: &DamperParams,
        derived: &Derived,
        friction: &Friction,
        omega: f64,
        [amp1, amp2]: [f64; 2],
        [phase1, phase2]: [f64; 2],
    ) -> SteadyState {
        let energy_discs = friction.energy_per_cycle(amp1);
        let energy_oil = oil_work(params.coupling, params.c, omega, amp1, amp2, phase2);
        let to_power = omega / (2.0 * PI);
        SteadyState {
            gamma: omega / derived.omega0,
            omega,
            amp1,
            amp2,
            phase1,
            phase2,
            a1: amp1 / derived.phi_st,
            a2: amp2 / derived.phi_st,
            torque_amplitude: friction.torque_amplitude(amp1),
            ms: derived.ms,
            within_microslip: friction.within_microslip(amp1),
            gross_slip_share: friction.gross_slip_share(amp1),
            energy_discs,
            energy_oil,
            heat_discs: energy_discs * to_power,
            heat_oil: energy_oil * to_power,
            stable: None,
            residual: 0.0,
            error_estimate: None,
            motion: None,
        }
    }

    /// Harmonic amplitudes of φ1 and φ2 over φst (index k: harmonic k), as far as solved.
    pub fn harmonics(&self) -> (Vec<f64>, Vec<f64>) {
        match &self.motion {
            Some(m) => (Motion::amplitudes(&m.phi1), Motion::amplitudes(&m.phi2)),
            None => (vec![0.0, self.a1], vec![0.0, self.a2]),
        }
    }

    /// Every number finite: what may be shown or written.
    pub fn is_finite(&self) -> bool {
        [
            self.amp1,
            self.amp2,
            self.phase1,
            self.phase2,
            self.torque_amplitude,
            self.energy_discs,
            self.energy_oil,
        ]
        .iter()
        .all(|v| v.is_finite())
    }
}

/// First-harmonic work done on the oil in one period (model docs §4a) \[J\].
pub fn oil_work(coupling: Coupling, c: f64, omega: f64, a1: f64, a2: f64, phase2: f64) -> f64 {
    let cross = a1 * a2 * phase2.cos();
    match coupling {
        Coupling::Printed => PI * c * omega * (a2 * a2 + cross),
        Coupling::Housing => PI * c * omega * (a1 * a1 + a2 * a2 + 2.0 * cross),
    }
}

/// Work of the engine torque M0 cos ωt over one period of the first-harmonic state \[J\].
///
/// The engine drives body 1, so its work needs the absolute φ11 = φ22 + φ1, whose first harmonic
/// follows from I2 φ22'' = M. A check of the energy readouts: it must equal their sum.
pub fn engine_work(state: &SteadyState, params: &DamperParams, friction: &Friction) -> f64 {
    let w = state.omega;
    let (c1, s1) = (state.phase1.cos(), state.phase1.sin());
    let (cm, sm) = friction.describing(state.amp1);
    // sin ωt parts of φ1 and of M in the frame of the excitation
    let phi1_s = state.amp1 * s1;
    let m_s = cm * s1 + sm * c1;
    let phi11_s = phi1_s - m_s / (params.i2 * w * w);
    // ∮ M0 cos ωt dφ11 = π M0 × (sin ωt part of φ11)
    PI * params.m0 * phi11_s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The peak against a dense scan of the same series summed term by term (2·10⁵ samples, so
    /// within ½ Σ k²|x_k| (π/2·10⁵)², 10⁻⁸ here, below the true peak), for series whose highest
    /// harmonics matter.
    #[test]
    fn the_peak_of_a_series_equals_a_dense_scan() {
        for h in [1usize, 3, 9, 41, 81] {
            // coefficients that fall off slowly, with a phase that turns, and no mean
            let series: Vec<[f64; 2]> = (0..=h)
                .map(|k| {
                    if k == 0 {
                        return [7.0, 0.0];
                    }
                    let a = 1.0 / (k * k) as f64;
                    [a * (0.7 * k as f64).cos(), a * (1.3 * k as f64).sin()]
                })
                .collect();
            let n = 200_000;
            let scan = (0..n)
                .map(|j| {
                    let t = 2.0 * PI * j as f64 / n as f64;
                    series
                        .iter()
                        .enumerate()
                        .skip(1)
                        .map(|(k, [c, s])| c * (k as f64 * t).cos() + s * (k as f64 * t).sin())
                        .sum::<f64>()
                        .abs()
                })
                .fold(0.0f64, f64::max);
            let p = peak(&series);
            assert!(p >= scan - 1e-12, "H = {h}: {p} below the scan's {scan}");
            assert!(p - scan <= 2e-8 * scan, "H = {h}: {p} vs {scan}");
        }
    }
}
