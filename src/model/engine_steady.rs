//! The steady state under several engine orders at once (model docs §14), against engine
//! speed, beside the linear estimate a single-order analysis gives.
//!
//! The orders N_j have a common base ν (half orders: ν = 0.5, a period of two revolutions), so
//! the steady motion is periodic in ν times the crank angle and multi-harmonic balance solves it
//! with ω = ν Ω (Ω the crank's angular speed), order N_j driving harmonic N_j/ν
//! ([`Mhb::with_orders`]), H chosen per point as for one order. With a friction loop the answer
//! is not the sum of the orders' answers: the loop is driven by the whole motion, and its inner
//! loops, its stiffness and its losses all depend on it. Beside each speed's answer the same
//! orders are solved one at a time (each with its own torque, the others off), as a
//! single-order analysis would; their motions added, each with its phase, give the **linear
//! estimate** of the total twist, and their heats added that of the heat.
//!
//! Along the speeds the solution is continued (each speed from the one before); where that
//! fails, from the orders' first-harmonic answers added. Where neither closes the speed says
//! why. A stability verdict is not made: the branch reported is the one continued from the
//! lowest speed upwards.
//!
//! # What it shows
//!
//! `sweep --preset engine --engine assets/engine-4cyl.toml` (orders 2, 4, 6 drive harmonics 1,
//! 2, 3 of order 2; half orders a base of 0.5), 500 speeds from 800 to 6 000 rpm: the friction
//! loop is driven by the whole motion, so the orders do not superpose. At 1 000 rpm orders 4
//! and 6 are 2.9 and 15 times their answers alone and the linear estimate (the single-order
//! motions added with their phases) puts the twist 30 % too low, at 2 500 rpm 15 %, at the peak
//! (about 2 950 rpm) 1 %. With the cap the discs ratchet under these orders though there is no
//! mean torque (the JSON's `drift_per_revolution`). An order's torque may be a table against
//! speed (the engine file says how); `--loop` adds each speed's friction loop.

use nalgebra::DVector;
use rayon::prelude::*;
use serde::Serialize;
use std::borrow::Cow;
use std::f64::consts::PI;
use std::ops::ControlFlow;

use super::ModelError;
use super::engine::Orders;
use super::grid::{GammaGrid, Point};
use super::harmonic::Hb;
use super::mhb::series::Series;
use super::mhb::solve::{MhbSolver, Solution};
use super::mhb::{Mhb, MhbSettings};
use super::params::{DamperParams, Key};
use super::steady::SteadyState;
use crate::numerics::control::Control;

/// One order's share of a steady state under several orders.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct OrderPart {
    pub order: f64,
    /// Its torque at this speed over M0.
    pub amplitude_over_m0: f64,
    /// The harmonic of the orders' base it drives.
    pub harmonic: usize,
    /// Its amplitudes of φ1 and φ2 over φst (φst of M0, the reference order's torque).
    pub a1: f64,
    pub a2: f64,
    /// The same order alone (its own torque, the others off), over the same φst: what a
    /// single-order analysis answers; `None` where that finds no steady state.
    pub a1_alone: Option<f64>,
    pub a2_alone: Option<f64>,
    /// The linear estimate at this order: every order's single-order motion added (each with
    /// its harmonics, so the strong orders' own harmonics at this one count too), over φst;
    /// `None` where an order alone has no answer.
    pub linear_a1: Option<f64>,
    pub linear_a2: Option<f64>,
}

/// The steady state at one speed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EngineState {
    pub orders: Vec<OrderPart>,
    /// Half the peak-to-peak twist over a period, of φ1 and φ2, over φst.
    pub a1_half_peak_to_peak: f64,
    pub a2_half_peak_to_peak: f64,
    /// The linear estimate of the same: the single-order motions added, each with its phase;
    /// `None` where an order alone has no answer.
    pub linear_a1_half_peak_to_peak: Option<f64>,
    pub linear_a2_half_peak_to_peak: Option<f64>,
    /// How far the linear estimate of φ1's half peak-to-peak is off the answer, relative to
    /// the answer (negative: the linear estimate is too low).
    pub linear_gap: Option<f64>,
    /// Mean power dissipated in the discs and taken by the oil \[W\].
    pub heat_discs: f64,
    pub heat_oil: f64,
    /// The single-order heats added.
    pub linear_heat_discs: Option<f64>,
    pub linear_heat_oil: Option<f64>,
    /// Share of the period the discs spend in gross slip.
    pub gross_slip_share: f64,
    /// How far φ1 moves on a revolution, over φst: with the cap the discs can ratchet under
    /// several orders even with no mean torque, where the orders make the motion lopsided.
    pub drift_per_revolution: f64,
    /// The highest harmonic of the base kept.
    pub harmonics: usize,
    pub residual: f64,
    /// Relative error of the driven harmonics' amplitudes, from the change in H (as
    /// `SteadyState::error_estimate`).
    pub error_estimate: Option<f64>,
    /// The friction loop along a period, [φ1 rad, M N m] points in order of time (inner loops
    /// included), where asked for ([`EngineSteady::keep_loop`]).
    #[serde(rename = "loop", skip_serializing_if = "Option::is_none")]
    pub friction_loop: Option<Vec<[f64; 2]>>,
}

/// One speed of an engine sweep.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EngineSpeed {
    pub rpm: f64,
    /// Set exactly when `why` is not.
    #[serde(flatten)]
    pub state: Option<EngineState>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub why: Option<String>,
}

/// The speeds of a sweep: `n` evenly spaced from `min` to `max` rpm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Speeds {
    pub min: f64,
    pub max: f64,
    pub n: usize,
}

impl Speeds {
    /// The most speeds one sweep takes.
    pub const MAX: usize = 100_000;

    pub fn new(min: f64, max: f64, n: usize) -> Result<Speeds, ModelError> {
        let ok = min.is_finite() && max.is_finite() && min > 0.0 && max >= min;
        if !ok || !(1..=Self::MAX).contains(&n) || ((n == 1) != (min == max)) {
            return Err(ModelError::Malformed(format!(
                "speeds {min}:{max}:{n} must be 0 < MIN < MAX rpm with 2 to {} of them, or one \
                 speed",
                Self::MAX
            )));
        }
        Ok(Speeds { min, max, n })
    }

    pub fn at(&self, i: usize) -> f64 {
        if self.n == 1 {
            self.min
        } else {
            self.min + (self.max - self.min) * i as f64 / (self.n - 1) as f64
        }
    }
}

/// Speeds solved at a time (see [`EngineSteady::sweep_into`]).
pub const BLOCK: usize = 250;

/// The crank's angular speed at `rpm` [rad/s].
fn crank(rpm: f64) -> f64 {
    2.0 * PI * rpm / 60.0
}

/// An engine's orders on one damper, ready to solve at any speed.
pub struct EngineSteady {
    pub mhb: Mhb,
    /// The orders' base ν (a multiple of 0.5).
    pub base: f64,
    orders: Orders,
    /// Each order alone, with its own torque (`None` for an order of no torque, and for every
    /// order where torques change with speed: those are solved speed by speed).
    alone: Vec<Option<MhbSolver>>,
    /// Whether each speed's state carries its friction loop.
    pub keep_loop: bool,
}

impl EngineSteady {
    /// `params` driven by `orders`, their amplitudes over `params.m0`.
    pub fn new(
        params: &DamperParams,
        orders: &Orders,
        settings: MhbSettings,
    ) -> Result<EngineSteady, ModelError> {
        let (mhb, base) = Mhb::with_orders(params, settings, orders)?;
        if !mhb.symmetric && params.c == 0.0 {
            return Err(ModelError::NoSolution(
                "with no oil (c = 0) the ring takes no part in the motion's mean, and with even \
                 orders of the base or a mean torque its mean equation is singular: give c > 0"
                    .into(),
            ));
        }
        let alone = orders
            .as_slice()
            .iter()
            .map(|o| {
                if o.amplitude == 0.0 || orders.tabled() {
                    return Ok(None);
                }
                let p = params.with(Key::M0, o.amplitude * params.m0)?;
                MhbSolver::new(Mhb::new(&p, settings)?).map(Some)
            })
            .collect::<Result<_, ModelError>>()?;
        Ok(EngineSteady {
            mhb,
            base,
            orders: *orders,
            alone,
            keep_loop: false,
        })
    }

    /// Refuses speeds at which an order's frequency is outside the model's γ range, before any
    /// work.
    pub fn check(&self, speeds: &Speeds) -> Result<(), ModelError> {
        let omega0 = self.mhb.derived.omega0;
        for rpm in [speeds.min, speeds.max] {
            for o in self.orders.as_slice() {
                GammaGrid::single(o.order * crank(rpm) / omega0).map_err(|e| {
                    ModelError::Malformed(format!(
                        "order {} at {} rpm: {e}",
                        crate::format::short(o.order),
                        crate::format::short(rpm)
                    ))
                })?;
            }
        }
        Ok(())
    }

    /// The base's angular frequency at `rpm` [rad/s].
    pub fn omega(&self, rpm: f64) -> f64 {
        self.base * crank(rpm)
    }

    /// Every speed of `speeds`, continued upwards, each with the linear estimate beside it.
    pub fn sweep(&self, speeds: &Speeds) -> Result<Vec<EngineSpeed>, ModelError> {
        let mut out = Vec::with_capacity(speeds.n);
        self.sweep_into(speeds, |s| {
            out.push(s);
            ControlFlow::Continue(())
        })?;
        Ok(out)
    }

    /// [`EngineSteady::sweep`], each speed handed to `sink` as it comes (a `Break` ends the
    /// sweep there). Speeds are solved in blocks of [`BLOCK`], so memory stays bounded however
    /// many: the orders together continued along the block from the block before, each order
    /// alone by its own sweep's continuation over the block, beside it, and the readouts of a
    /// block's speeds at once.
    pub fn sweep_into(
        &self,
        speeds: &Speeds,
        sink: impl FnMut(EngineSpeed) -> ControlFlow<()>,
    ) -> Result<(), ModelError> {
        self.sweep_until(speeds, &Control::default(), sink)
    }

    /// [`EngineSteady::sweep_into`] until `cancel` is set (looked at before each speed of the
    /// orders together); a cancelled sweep ends in an error saying so.
    pub fn sweep_until(
        &self,
        speeds: &Speeds,
        control: &Control,
        mut sink: impl FnMut(EngineSpeed) -> ControlFlow<()>,
    ) -> Result<(), ModelError> {
        self.check(speeds)?;
        let omega0 = self.mhb.derived.omega0;
        let mut last: Vec<(f64, Solution)> = Vec::new();
        let mut alone_last: Vec<Option<(f64, Solution)>> = vec![None; self.alone.len()];
        for first in (0..speeds.n).step_by(BLOCK) {
            let block: Vec<f64> = (first..speeds.n.min(first + BLOCK))
                .map(|i| speeds.at(i))
                .collect();
            let (chain, alone) = rayon::join(
                || self.chain(&block, &mut last, control),
                || {
                    if self.orders.tabled() {
                        // torques that change with speed: each order alone solved speed by
                        // speed, from the speed before
                        return alone_last
                            .par_iter_mut()
                            .enumerate()
                            .map(|(j, last)| Some(self.alone_chain(j, &block, last)))
                            .collect();
                    }
                    self.alone
                        .par_iter()
                        .zip(self.orders.as_slice())
                        .map(|(solver, o)| {
                            solver.as_ref().map(|s| {
                                let g = |rpm: f64| o.order * crank(rpm) / omega0;
                                let grid = GammaGrid {
                                    min: g(block[0]),
                                    max: g(block[block.len() - 1]),
                                    n: block.len(),
                                    log: false,
                                };
                                s.trace(&grid).into_iter().map(|(p, _)| Some(p)).collect()
                            })
                        })
                        .collect::<Vec<Option<Vec<Option<Point>>>>>()
                },
            );
            if control.cancelled() {
                return Err(ModelError::NoSolution("cancelled".into()));
            }
            // the readouts (the error estimate solves twice more) of the block's speeds at once
            let states: Vec<EngineSpeed> = chain
                .into_par_iter()
                .zip(&block)
                .enumerate()
                .map(|(i, (solved, &rpm))| match solved {
                    Ok(s) => {
                        let singles: Vec<Option<&Point>> = alone
                            .iter()
                            .map(|a| a.as_ref().and_then(|points| points[i].as_ref()))
                            .collect();
                        EngineSpeed {
                            rpm,
                            state: Some(self.state(&s, rpm, &singles)),
                            why: None,
                        }
                    }
                    Err(why) => EngineSpeed {
                        rpm,
                        state: None,
                        why: Some(format!("multi-harmonic balance: {why}")),
                    },
                })
                .collect();
            for s in states {
                if sink(s).is_break() {
                    return Ok(());
                }
            }
        }
        Ok(())
    }

    /// The solutions at `rpms`, in order, each continued from the two before it (`last`, kept
    /// from block to block; a secant predictor where they share a layout).
    fn chain(
        &self,
        rpms: &[f64],
        last: &mut Vec<(f64, Solution)>,
        control: &Control,
    ) -> Vec<Result<Solution, String>> {
        let mut out: Vec<Result<Solution, String>> = Vec::with_capacity(rpms.len());
        for &rpm in rpms {
            if control.cancelled() {
                break;
            }
            let omega = self.omega(rpm);
            let start = match last.as_slice() {
                [(w0, a), (w1, b)] if a.lay == b.lay && w1 != w0 => {
                    let f = (omega - w1) / (w1 - w0);
                    // the neighbour's residual kept: the harmonic choice may then step H down
                    Some(Solution {
                        residual: b.residual,
                        ..Solution::guess(b.lay.clone(), &b.u + (&b.u - &a.u) * f)
                    })
                }
                [.., (_, b)] => Some(b.clone()),
                [] => None,
            };
            let solved = self.solve_from(start.as_ref(), rpm);
            match &solved {
                Ok(s) => {
                    last.push((omega, s.clone()));
                    if last.len() > 2 {
                        last.remove(0);
                    }
                }
                Err(_) => last.clear(),
            }
            out.push(solved);
        }
        out
    }

    /// The system at `rpm`: the orders with their amplitudes there.
    fn at(&self, rpm: f64) -> AtSpeed<'_> {
        if !self.orders.tabled() {
            return AtSpeed {
                mhb: Cow::Borrowed(&self.mhb),
                orders: self.orders,
            };
        }
        let orders = self.orders.at_speed(rpm);
        let mut mhb = self.mhb.clone();
        mhb.set_amplitudes(&orders);
        AtSpeed {
            mhb: Cow::Owned(mhb),
            orders,
        }
    }

    /// The steady state at `rpm`, from `prev` (a neighbour's solution) and else from the
    /// orders' first-harmonic answers added.
    pub fn solve_from(&self, prev: Option<&Solution>, rpm: f64) -> Result<Solution, String> {
        let at = self.at(rpm);
        let omega = self.omega(rpm);
        let mut why = String::from("no start: first-harmonic balance has no answer here");
        if let Some(p) = prev {
            match at.mhb.solve(p, omega) {
                Ok(s) => return Ok(s),
                Err(e) => why = e,
            }
        }
        for start in superposed_starts(&at, omega) {
            match at.mhb.solve(&start, omega) {
                Ok(s) => return Ok(s),
                Err(e) => why = e,
            }
        }
        Err(why)
    }

    /// Order `j` alone at `rpms`, its torque at each speed, each from the speed before (`last`:
    /// its torque and solution, kept from block to block) and else from first-harmonic
    /// balance's starts; `None` where it has no torque.
    fn alone_chain(
        &self,
        j: usize,
        rpms: &[f64],
        last: &mut Option<(f64, Solution)>,
    ) -> Vec<Option<Point>> {
        let o = self.orders.as_slice()[j];
        let omega0 = self.mhb.derived.omega0;
        rpms.iter()
            .map(|&rpm| {
                let m0 = o.at(rpm) * self.mhb.params.m0;
                let gamma = o.order * crank(rpm) / omega0;
                let mhb = self
                    .mhb
                    .params
                    .with(Key::M0, m0)
                    .and_then(|p| Mhb::new(&p, self.mhb.settings))
                    .ok()?;
                let omega = gamma * omega0;
                // the motion before, over this torque's φst
                let warm = last.as_ref().and_then(|(m_prev, s)| {
                    let start = Solution::guess(s.lay.clone(), &s.u * (m_prev / m0));
                    mhb.solve(&start, omega).ok()
                });
                let (point, found) = match warm {
                    Some(s) => (Point::new(gamma, vec![mhb.plain_state(&s, omega)]), vec![s]),
                    None => mhb.solve_at_with(gamma, super::mhb::solve::Verdict::Skip),
                };
                *last = found.into_iter().next().map(|s| (m0, s));
                Some(point)
            })
            .collect()
    }

    /// The readouts of a solution at `rpm`, with the single-order answers at the same speed.
    pub fn state(&self, s: &Solution, rpm: f64, singles: &[Option<&Point>]) -> EngineState {
        let at = self.at(rpm);
        let omega = self.omega(rpm);
        state(&at, s, omega, self.base, singles, self.keep_loop)
    }
}

/// The system at one speed: the orders' amplitudes there (they change with speed where a
/// table gives them), and the balance driven by them.
struct AtSpeed<'a> {
    mhb: Cow<'a, Mhb>,
    orders: Orders,
}

/// Starts at ω: each order's first-harmonic answer alone, placed at its harmonic with its
/// phase, added; one start for each answer of the most strongly driven order (with the
/// others' largest).
fn superposed_starts(at: &AtSpeed, omega: f64) -> Vec<Solution> {
    let mhb = &*at.mhb;
    let lay = mhb.layout(1);
    let phi_st = mhb.derived.phi_st;
    let dominant = mhb.dominant_drive();
    // each order's first-harmonic answers, over this system's φst
    let answers: Vec<Vec<[f64; 4]>> = at
        .orders
        .as_slice()
        .iter()
        .zip(mhb.drives())
        .map(|(o, d)| {
            let Ok(p) = mhb.params.with(Key::M0, o.amplitude * mhb.params.m0) else {
                return Vec::new();
            };
            let (Ok(hb), Ok(dp)) = (Hb::new(&p), p.derived()) else {
                return Vec::new();
            };
            let scale = dp.phi_st / phi_st;
            let mut found: Vec<[f64; 4]> = hb
                .scan(d.k as f64 * omega)
                .iter()
                .map(|u| [u[0], u[1], u[2], u[3]].map(|v| v * scale))
                .collect();
            found.sort_by(|a, b| b[0].hypot(b[1]).total_cmp(&a[0].hypot(a[1])));
            found
        })
        .collect();
    let lead = mhb
        .drives()
        .iter()
        .position(|d| d.k == dominant)
        .unwrap_or(0);
    let picks: Vec<usize> = (0..answers[lead].len().max(1)).collect();
    picks
        .into_iter()
        .map(|pick| {
            let mut u = DVector::zeros(lay.dim());
            let mut amplitude = 0.0f64;
            for (j, (o, d)) in at.orders.as_slice().iter().zip(mhb.drives()).enumerate() {
                let which = if j == lead { pick } else { 0 };
                let Some(a) = answers[j].get(which) else {
                    continue;
                };
                let Some(i) = lay.ks.iter().position(|&k| k == d.k) else {
                    continue;
                };
                // the answer to cos kτ, shifted to cos(kτ + ψ)
                let (sn, cs) = o.phase.sin_cos();
                for twist in 0..2 {
                    let (c, s) = (a[2 * twist], a[2 * twist + 1]);
                    let at = lay.at(twist, i);
                    u[at] = c * cs + s * sn;
                    u[at + 1] = s * cs - c * sn;
                }
                amplitude = amplitude.max(a[0].hypot(a[1]));
            }
            mhb.set_mean(&lay, &mut u, omega, amplitude);
            Solution::guess(lay.clone(), u)
        })
        .collect()
}

/// The readouts of a solution at ω (the base `base`), with the single-order answers at the
/// same speed, and the friction loop where `keep_loop`.
fn state(
    at: &AtSpeed,
    s: &Solution,
    omega: f64,
    base: f64,
    singles: &[Option<&Point>],
    keep_loop: bool,
) -> EngineState {
    let mhb = &*at.mhb;
    let st = mhb.plain_state(s, omega);
    let motion = st
        .motion
        .as_ref()
        .expect("a multi-harmonic state carries its motion");
    let amp = |series: &[[f64; 2]], k: usize| series.get(k).map_or(0.0, |p| p[0].hypot(p[1]));
    let mut linear1: Vec<[f64; 2]> = Vec::new();
    let mut linear2: Vec<[f64; 2]> = Vec::new();
    let (mut heat_discs, mut heat_oil) = (Some(0.0), Some(0.0));
    let mut complete = true;
    let orders: Vec<OrderPart> = at
        .orders
        .as_slice()
        .iter()
        .zip(mhb.drives())
        .zip(singles)
        .map(|((o, d), single)| {
            let (a1, a2) = (amp(&motion.phi1, d.k), amp(&motion.phi2, d.k));
            // the single-order answer nearest this one (a jump region has several)
            let alone = single.and_then(|p| {
                p.solutions.iter().min_by(|x, y| {
                    let gap = |z: &SteadyState| (o.amplitude * z.a1 - a1).abs();
                    gap(x).total_cmp(&gap(y))
                })
            });
            match alone {
                Some(z) => {
                    if let Some(m) = &z.motion {
                        add_shifted(&mut linear1, &m.phi1, d.k, o.phase, o.amplitude);
                        add_shifted(&mut linear2, &m.phi2, d.k, o.phase, o.amplitude);
                    }
                    heat_discs = heat_discs.map(|h| h + z.heat_discs);
                    heat_oil = heat_oil.map(|h| h + z.heat_oil);
                }
                // an order of no torque adds nothing; one with no answer leaves no estimate
                None if o.amplitude > 0.0 => complete = false,
                None => {}
            }
            OrderPart {
                order: o.order,
                amplitude_over_m0: o.amplitude,
                harmonic: d.k,
                a1,
                a2,
                a1_alone: alone.map(|z| o.amplitude * z.a1),
                a2_alone: alone.map(|z| o.amplitude * z.a2),
                linear_a1: None,
                linear_a2: None,
            }
        })
        .collect();
    let keep = |v: Option<f64>| v.filter(|_| complete);
    let mut orders = orders;
    for part in &mut orders {
        part.linear_a1 = keep(Some(amp(&linear1, part.harmonic)));
        part.linear_a2 = keep(Some(amp(&linear2, part.harmonic)));
    }
    let total = half_peak_to_peak(&motion.phi1);
    let linear = complete.then(|| half_peak_to_peak(&linear1));
    EngineState {
        orders,
        a1_half_peak_to_peak: total,
        a2_half_peak_to_peak: half_peak_to_peak(&motion.phi2),
        linear_a1_half_peak_to_peak: linear,
        linear_gap: linear.map(|l| (l - total) / total),
        linear_a2_half_peak_to_peak: complete.then(|| half_peak_to_peak(&linear2)),
        heat_discs: st.heat_discs,
        heat_oil: st.heat_oil,
        linear_heat_discs: keep(heat_discs),
        linear_heat_oil: keep(heat_oil),
        gross_slip_share: st.gross_slip_share,
        drift_per_revolution: motion.drift1 * 2.0 * PI * base,
        harmonics: s.lay.highest(),
        residual: s.residual,
        error_estimate: mhb.error_estimate(s, omega),
        friction_loop: keep_loop.then(|| {
            motion
                .loop_points
                .iter()
                .map(|p| [p.phi1, p.torque])
                .collect()
        }),
    }
}

/// Adds to `sum` (harmonics of the base, index k) a single-order motion `series` (index q: its
/// own harmonic q, of the order's frequency) of an order driving harmonic `k` with phase `phase`,
/// scaled by `scale`: its harmonic q becomes the base's q k, shifted by q ψ.
fn add_shifted(sum: &mut Vec<[f64; 2]>, series: &[[f64; 2]], k: usize, phase: f64, scale: f64) {
    for (q, &[c, s]) in series.iter().enumerate().skip(1) {
        let at = q * k;
        if sum.len() <= at {
            sum.resize(at + 1, [0.0; 2]);
        }
        let (sn, cs) = (q as f64 * phase).sin_cos();
        sum[at][0] += scale * (c * cs + s * sn);
        sum[at][1] += scale * (s * cs - c * sn);
    }
}

/// Half the peak-to-peak of a periodic series (index k: harmonic k's (cos, sin); the mean
/// ignored), from its turns.
fn half_peak_to_peak(series: &[[f64; 2]]) -> f64 {
    let (ks, (c, s)): (Vec<usize>, (Vec<f64>, Vec<f64>)) = series
        .iter()
        .enumerate()
        .skip(1)
        .filter(|(_, p)| p[0] != 0.0 || p[1] != 0.0)
        .map(|(k, p)| (k, (p[0], p[1])))
        .unzip();
    if ks.is_empty() {
        return 0.0;
    }
    let x = Series {
        ks,
        c,
        s,
        drift: 0.0,
    };
    let (lo, hi) = x
        .stationary_points(0.0)
        .iter()
        .map(|&(t, _)| x.eval(t)[0])
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo.is_finite() && hi.is_finite() {
        0.5 * (hi - lo)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::mhb::Want;

    #[test]
    fn one_order_drives_the_same_equations_bit_for_bit() {
        let p = DamperParams::default();
        let settings = MhbSettings::default();
        let plain = Mhb::new(&p, settings).unwrap();
        let (listed, base) = Mhb::with_orders(&p, settings, &Orders::single(3.0)).unwrap();
        assert_eq!(base, 3.0);
        let lay = plain.layout(7);
        assert_eq!(lay, listed.layout(7));
        let u = DVector::from_fn(lay.dim(), |i, _| 0.3 * (i as f64 + 1.0).sin());
        let omega = 0.8 * plain.derived.omega0;
        let (a, b) = (
            plain.evaluate(&lay, &u, omega, Want::Jacobian),
            listed.evaluate(&lay, &u, omega, Want::Jacobian),
        );
        assert_eq!(a.f, b.f);
        assert_eq!(a.j, b.j);
    }

    #[test]
    fn half_peak_to_peak_of_known_series() {
        // x = cos τ + 0.5 cos 2τ: max 1.5 at 0, min −0.75 at cos τ = −0.5
        let s = [[0.0, 0.0], [1.0, 0.0], [0.5, 0.0]];
        assert!((half_peak_to_peak(&s) - 0.5 * (1.5 + 0.75)).abs() < 1e-12);
        // x = sin 3τ: 1
        let s = [[0.0; 2], [0.0; 2], [0.0; 2], [0.0, 1.0]];
        assert!((half_peak_to_peak(&s) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_shifted_motion_is_the_same_motion_later() {
        // order at harmonic 2 with phase ψ: x_q(τ) = c cos(2qτ + qψ) + s sin(2qτ + qψ)
        let series = [[0.0; 2], [0.3, -0.2], [0.05, 0.04]];
        let (k, psi) = (2, 0.7);
        let mut sum = Vec::new();
        add_shifted(&mut sum, &series, k, psi, 1.5);
        for tau in [0.0, 0.4, 2.1] {
            let want: f64 = (1..3)
                .map(|q| {
                    let a = (q * k) as f64 * tau + q as f64 * psi;
                    1.5 * (series[q][0] * a.cos() + series[q][1] * a.sin())
                })
                .sum();
            let got: f64 = sum
                .iter()
                .enumerate()
                .map(|(j, p)| p[0] * (j as f64 * tau).cos() + p[1] * (j as f64 * tau).sin())
                .sum();
            assert!((got - want).abs() < 1e-12, "{got} {want}");
        }
    }
}
