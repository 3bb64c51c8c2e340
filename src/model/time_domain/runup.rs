//! Run-up and coast-down: the engine's speed n ramps at a constant rate from n_a to n_b (or
//! along a piecewise-linear profile, [`SpeedProfile`]: dwells, a run-up and a coast-down in one
//! run) while
//! its order N drives the damper, M(t) = M0 cos(N α(t)) + Mm with the crank angle
//! α = 2π/60 ∫ n dt, or several orders at once, M0 Σ_j r_j cos(N_j α + ψ_j) + Mm
//! ([`Orders`], from an engine file: [`EngineFile`]), each tracked. The friction loop keeps its memory through the ramp, so the response is
//! not the steady-state curve: at a finite rate the peak is lower and comes later, and in a
//! jump region the run-up and the coast-down follow different branches.
//!
//! The equations are those of the steady simulation ([`super::simulate`]) in τ = ω0 t, the
//! excitation's phase following the ramp. The motion is sampled at constant crank angle
//! (`samples_per_rev` a revolution) and **order-tracked**: over a sliding window of
//! `window_revs` whole revolutions, `rows_per_rev` rows a revolution, order N's amplitude of
//! each twist is read off its rate dx/dα (periodic even where a mean torque makes the twist
//! drift) by a
//! Hann-weighted Fourier sum at N, divided by N. With N·window_revs a whole number, a steady
//! motion's other orders (its harmonics, multiples of N) and the drift leak nothing into it;
//! along a ramp the window averages the amplitude over its revolutions, so by default it holds
//! as many as keep the speed within 2 % over it at the lowest speed, 1 to 8 ([`window_for`]).
//! Each row also gives half the peak-to-peak twist over the window's last revolution;
//! [`run_up_traced`] also hands over every sample of the time signal itself.
//!
//! Bounded as the steady simulation is: a step budget for the whole run (`max_steps`), and at
//! most [`MAX_REVOLUTIONS`] revolutions, checked before any work.
//!
//! What a run-up shows (the `engine` preset, order 2 through 1 000–6 000 rpm, the default
//! windows of 1 to 3 revolutions; the run's peak against the steady peak of multi-harmonic
//! balance, 0.4325 at 2 966 rpm; 2026-12-24):
//!
//! | rate (rpm/s) | run-up: peak / steady, shift | coast-down: peak / steady, shift |
//! |---|---|---|
//! | 100 | 0.9992, +2 rpm | 1.0001, −3 rpm |
//! | 1 000 | 0.995, +11 rpm | 1.004, −16 rpm |
//! | 3 000 | 0.984, +51 rpm | 1.011, −58 rpm |
//! | 10 000 | 0.932, +198 rpm | 1.028, −175 rpm |
//!
//! The softening loop carries a falling sweep up its bent peak, so a coast-down peaks above the
//! steady state; windows of 8 revolutions smooth fast ramps further (10 000 rpm/s: 0.81, 0.90).

use std::f64::consts::PI;
use std::ops::ControlFlow;

use super::{Element, Profile, SimOptions, Stepper, System, convergence};
use crate::format::approx;
use crate::model::ModelError;
use crate::model::friction::Friction;
use crate::model::params::DamperParams;
use crate::numerics::control::Control;

use crate::model::engine::Polyline;
pub use crate::model::engine::{
    ENGINE_FILE_LIMIT, EngineFile, EngineFileOrder, EngineOrder, MAX_ORDERS, Orders,
};

/// The most revolutions one run may take (at 6 000 rpm, 2.8 h of engine time).
pub const MAX_REVOLUTIONS: f64 = 1e6;

/// How a run-up starts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RunStart {
    /// At rest, untwisted, the ramp starting at once (the response first builds up).
    Rest,
    /// From the steady state at n_a: the speed is held there until the tracked amplitudes
    /// settle (as [`super::simulate`] settles), then the ramp starts.
    #[default]
    Settled,
}

/// A piecewise-linear speed profile: (time \[s\], speed \[rpm\]) points from time 0 on, the speed
/// ramping at a constant rate between each two (held where they are equal): a test bench's
/// run-up with dwells, or a run-up and coast-down in one run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedProfile {
    line: Polyline,
}

impl SpeedProfile {
    /// The profile through `points`, refused (naming what is wrong) unless 2 to
    /// [`crate::model::engine::MAX_POINTS`] of them, the first at time 0, times increasing,
    /// every speed above 0 and at most 10⁷ rpm.
    pub fn new(points: &[(f64, f64)]) -> Result<SpeedProfile, ModelError> {
        let bad = |what: String| Err(ModelError::Malformed(format!("--profile: {what}")));
        if let Some(&(t, _)) = points.first().filter(|p| p.0 != 0.0) {
            return bad(format!("the first point is at time 0, not {t} s"));
        }
        if let Some(&(t, n)) = points.iter().find(|p| !(p.1 > 0.0 && p.1 <= 1e7)) {
            return bad(format!(
                "the speed {n} rpm at {t} s must be above 0 and at most 1e7"
            ));
        }
        match Polyline::new(points, "the times", "s") {
            Ok(line) => Ok(SpeedProfile { line }),
            Err(e) => bad(e),
        }
    }

    /// `T:RPM,T:RPM,…` (seconds, rpm).
    pub fn parse(text: &str) -> Result<SpeedProfile, ModelError> {
        let points = text
            .split(',')
            .map(|p| {
                let (t, n) = p.split_once(':')?;
                Some((t.trim().parse().ok()?, n.trim().parse().ok()?))
            })
            .collect::<Option<Vec<(f64, f64)>>>()
            .ok_or_else(|| {
                ModelError::Malformed(format!(
                    "--profile {text}: give T:RPM points, seconds and rpm, e.g. \
                     0:1000,20:3000,30:3000,50:6000"
                ))
            })?;
        SpeedProfile::new(&points)
    }

    pub fn points(&self) -> &[(f64, f64)] {
        self.line.points()
    }

    /// The lowest and highest speed \[rpm\].
    pub fn range(&self) -> (f64, f64) {
        self.points()
            .iter()
            .fold((f64::INFINITY, 0.0), |(lo, hi), p| {
                (lo.min(p.1), hi.max(p.1))
            })
    }

    /// The largest rate of a piece [rpm/s].
    pub fn fastest(&self) -> f64 {
        self.points()
            .windows(2)
            .map(|w| ((w[1].1 - w[0].1) / (w[1].0 - w[0].0)).abs())
            .fold(0.0, f64::max)
    }

    /// Revolutions the profile takes: ∫ n dt / 60, a piece at a time.
    pub fn revolutions(&self) -> f64 {
        self.points()
            .windows(2)
            .map(|w| 0.5 * (w[0].1 + w[1].1) * (w[1].0 - w[0].0) / 60.0)
            .sum()
    }
}

/// One run-up or coast-down.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunUpSpec {
    /// Speed at the start and at the end \[rpm\]; a coast-down where `to_rpm < from_rpm`.
    pub from_rpm: f64,
    pub to_rpm: f64,
    /// The ramp's rate, its magnitude [rpm/s].
    pub rate: f64,
    /// The engine order the rows report (a1, a2, γ) and the steady state is compared in
    /// (excitations a revolution).
    pub order: f64,
    /// The orders that drive: by default `order` alone, of amplitude M0.
    pub excitation: Orders,
    pub start: RunStart,
    /// Revolutions an order-tracking window holds.
    pub window_revs: usize,
    /// Samples a revolution (the default: 64 an excitation period, see [`RunUpSpec::new`]).
    pub samples_per_rev: usize,
    /// Rows a revolution (each over the whole window before it).
    pub rows_per_rev: usize,
    /// The whole run's step budget (as `SimOptions::max_steps`).
    pub max_steps: usize,
    /// A piecewise-linear speed profile instead of the one ramp (`from_rpm` and `to_rpm` are
    /// then its first and last speed, `rate` its fastest piece's).
    pub profile: Option<SpeedProfile>,
}

impl RunUpSpec {
    /// A run from `from_rpm` to `to_rpm` at `rate` rpm/s driven by `order`, with the defaults:
    /// from the steady state, a row a revolution, 64 samples an excitation period, and windows
    /// of [`window_for`] revolutions.
    pub fn new(from_rpm: f64, to_rpm: f64, rate: f64, order: f64) -> RunUpSpec {
        RunUpSpec {
            from_rpm,
            to_rpm,
            rate,
            order,
            excitation: Orders::single(order),
            start: RunStart::Settled,
            window_revs: window_for(from_rpm.min(to_rpm), rate),
            samples_per_rev: samples_for(order),
            rows_per_rev: 1,
            max_steps: super::MAX_STEPS,
            profile: None,
        }
    }

    /// A run along `profile` driven by `order`, with the defaults of [`RunUpSpec::new`] (the
    /// window for the profile's lowest speed and fastest piece).
    pub fn along(profile: SpeedProfile, order: f64) -> RunUpSpec {
        let points = profile.points();
        let (first, last) = (points[0].1, points[points.len() - 1].1);
        let rate = profile.fastest();
        RunUpSpec {
            window_revs: window_for(profile.range().0, rate),
            profile: Some(profile),
            ..RunUpSpec::new(first, last, rate, order)
        }
    }

    /// The lowest and highest speed the run passes \[rpm\].
    pub fn speed_range(&self) -> (f64, f64) {
        match &self.profile {
            Some(p) => p.range(),
            None => (
                self.from_rpm.min(self.to_rpm),
                self.from_rpm.max(self.to_rpm),
            ),
        }
    }

    /// The same run driven by `orders` (the samples resolving the highest).
    pub fn with_excitation(self, orders: Orders) -> RunUpSpec {
        RunUpSpec {
            excitation: orders,
            samples_per_rev: samples_for(orders.highest().max(self.order)),
            ..self
        }
    }

    /// Revolutions the ramp takes: ∫ n dt / 60 = (n_b² − n_a²) / (120 rate).
    pub fn revolutions(&self) -> f64 {
        if let Some(p) = &self.profile {
            return p.revolutions();
        }
        (self.to_rpm * self.to_rpm - self.from_rpm * self.from_rpm).abs() / (120.0 * self.rate)
    }

    /// Seconds the ramp takes.
    pub fn seconds(&self) -> f64 {
        if let Some(p) = &self.profile {
            return p.points()[p.points().len() - 1].0;
        }
        (self.to_rpm - self.from_rpm).abs() / self.rate
    }

    /// Refuses a spec outside its ranges, naming what is wrong.
    pub fn validate(&self) -> Result<(), ModelError> {
        let bad = |what: String| Err(ModelError::Malformed(what));
        for (name, v) in [("from", self.from_rpm), ("to", self.to_rpm)] {
            if !(v.is_finite() && v > 0.0 && v <= 1e7) {
                return bad(format!(
                    "the speed --{name} {v} rpm must be above 0 and at most 1e7"
                ));
            }
        }
        if self.profile.is_none() && self.from_rpm == self.to_rpm {
            return bad("a run-up needs two different speeds (--from, --to)".into());
        }
        if self.profile.is_some_and(|p| p.fastest() == 0.0) {
            return bad(
                "--profile: the speed never changes; `simulate` gives a steady speed".into(),
            );
        }
        if !(self.rate.is_finite() && self.rate > 0.0) {
            return bad(format!(
                "the ramp's rate --rate {} rpm/s must be above 0 (a coast-down is --to below \
                 --from)",
                self.rate
            ));
        }
        if !(0.5..=48.0).contains(&self.order) {
            return bad(format!(
                "the engine order --order {} must be from 0.5 to 48",
                self.order
            ));
        }
        Orders::new(self.excitation.as_slice())?;
        if !self
            .excitation
            .as_slice()
            .iter()
            .any(|o| o.order == self.order)
        {
            return bad(format!(
                "the order --order {} reported is not one of the torque's",
                self.order
            ));
        }
        if !(1..=256).contains(&self.window_revs) {
            return bad(format!(
                "a window (--window) of {} revolutions: from 1 to 256",
                self.window_revs
            ));
        }
        if !(1..=64).contains(&self.rows_per_rev) || self.rows_per_rev > self.samples_per_rev {
            return bad(format!(
                "{} rows a revolution (--rows-per-rev): from 1 to 64, at most the samples",
                self.rows_per_rev
            ));
        }
        if !(8..=4096).contains(&self.samples_per_rev) {
            return bad(format!(
                "{} samples a revolution (--samples-per-rev): from 8 to 4096",
                self.samples_per_rev
            ));
        }
        let revs = self.revolutions();
        if revs > MAX_REVOLUTIONS {
            return bad(format!(
                "the ramp takes {} revolutions, more than the {} a run may take: a higher rate \
                 or a narrower speed range",
                approx(revs),
                approx(MAX_REVOLUTIONS)
            ));
        }
        if revs < (self.window_revs + 1) as f64 {
            return bad(format!(
                "the ramp takes {} revolutions, fewer than one order-tracking window of {} and \
                 one more: a lower rate or a wider speed range",
                approx(revs),
                self.window_revs
            ));
        }
        Ok(())
    }
}

/// The speed's largest change over a default window, relative to the lowest speed.
const WINDOW_SPEED_CHANGE: f64 = 0.02;

/// The default window: the whole revolutions over which the speed changes by at most
/// `WINDOW_SPEED_CHANGE` at the lowest speed `rpm` (revolutions over Δn: n Δn / (60 rate)),
/// from 1 to 8: a slow ramp gets 8, a fast one fewer (at 1 000 rpm and 1 000 rpm/s, 1).
pub fn window_for(rpm: f64, rate: f64) -> usize {
    let revs = WINDOW_SPEED_CHANGE * rpm * rpm / (60.0 * rate);
    if revs.is_finite() {
        revs.floor().clamp(1.0, 8.0) as usize
    } else {
        8
    }
}

/// Samples a revolution for order N: 64 an excitation period, at least 32.
pub fn samples_for(order: f64) -> usize {
    ((64.0 * order).ceil() as usize).max(32)
}

/// One order-tracked row: the window's centre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tracked {
    /// Time since the ramp started \[s\].
    pub time: f64,
    pub rpm: f64,
    /// The excitation's frequency over ω0 there.
    pub gamma: f64,
    /// Order N's amplitude of φ1 and φ2 over φst.
    pub a1: f64,
    pub a2: f64,
    /// Each driving order's (a1, a2), in the excitation's order (the rest zero).
    pub orders: [[f64; 2]; MAX_ORDERS],
    /// Half the peak-to-peak twist over the window's last revolution, over φst.
    pub a1_half_peak_to_peak: f64,
    pub a2_half_peak_to_peak: f64,
}

/// What a run did.
#[derive(Clone, Debug, PartialEq)]
pub struct RunUpSummary {
    pub rows: usize,
    /// The row of the largest a1.
    pub peak: Option<Tracked>,
    /// Revolutions held at n_a before the ramp (a settled start), and whether they settled.
    pub settle_revs: usize,
    pub settled: bool,
    pub steps: usize,
    pub events: usize,
    /// Why the run ended before n_b, where it did.
    pub stopped: Option<String>,
}

/// A sample at constant crank angle: the angle, dα/dτ there, the scaled state.
#[derive(Clone, Copy)]
struct AngleSample {
    alpha: f64,
    alpha_rate: f64,
    tau: f64,
    y: crate::numerics::ode::State,
}

/// Order `order`'s amplitudes of both twists (φ1, φ2 over φst) over whole revolutions of
/// samples, from their rates dx/dα, Hann-weighted.
fn order_amplitudes(samples: &[AngleSample], order: f64) -> [f64; 2] {
    let m = samples.len() as f64;
    let (mut c, mut s, mut wsum) = ([0.0; 2], [0.0; 2], 0.0);
    for (j, smp) in samples.iter().enumerate() {
        let w = (PI * (j as f64 + 0.5) / m).sin().powi(2);
        let (sn, cs) = (order * smp.alpha).sin_cos();
        for (k, var) in [0, 2].into_iter().enumerate() {
            let rate = smp.y[var + 1] / smp.alpha_rate;
            c[k] += w * rate * cs;
            s[k] += w * rate * sn;
        }
        wsum += w;
    }
    [0, 1].map(|k| 2.0 * c[k].hypot(s[k]) / wsum / order)
}

fn half_peak_to_peak(samples: &[AngleSample], var: usize) -> f64 {
    let (lo, hi) = samples
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| {
            (lo.min(s.y[var]), hi.max(s.y[var]))
        });
    0.5 * (hi - lo)
}

/// One sample of the time signal at constant crank angle (`samples_per_rev` a revolution),
/// along the ramp.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TraceSample {
    /// Time since the ramp started \[s\].
    pub time: f64,
    pub rpm: f64,
    /// The twists φ1 and φ2 over φst (with a mean torque, their drift included).
    pub phi1: f64,
    pub phi2: f64,
}

/// Runs `spec` on `params`, handing each order-tracked row to `sink` as it comes (a `Break`
/// ends the run there); `cancel` stops it.
pub fn run_up(
    params: &DamperParams,
    spec: &RunUpSpec,
    control: &Control,
    sink: impl FnMut(&Tracked) -> ControlFlow<()>,
) -> Result<RunUpSummary, ModelError> {
    run_up_traced(params, spec, control, sink, |_| {})
}

/// As [`run_up`], also handing `trace` every sample of the ramp's time signal (the settling
/// before a settled start is not traced).
pub fn run_up_traced(
    params: &DamperParams,
    spec: &RunUpSpec,
    control: &Control,
    mut sink: impl FnMut(&Tracked) -> ControlFlow<()>,
    mut trace: impl FnMut(&TraceSample),
) -> Result<RunUpSummary, ModelError> {
    spec.validate()?;
    let d = params.derived()?;
    let omega0 = d.omega0;
    // dα/dτ at a speed, and the ramp's change of it a unit of τ (τ = ω0 t)
    let rate_at = |rpm: f64| 2.0 * PI * rpm / 60.0 / omega0;
    let sign = (spec.to_rpm - spec.from_rpm).signum();
    let accel = sign * 2.0 * PI * spec.rate / 60.0 / (omega0 * omega0);
    let (b_from, b_to) = (rate_at(spec.from_rpm), rate_at(spec.to_rpm));
    // the ramp's pieces: each its length in τ and its change of dα/dτ a unit of τ
    let pieces: Vec<(f64, f64)> = match &spec.profile {
        None => vec![((b_to - b_from) / accel, accel)],
        Some(pr) => pr
            .points()
            .windows(2)
            .map(|w| {
                let length = (w[1].0 - w[0].0) * omega0;
                (length, (rate_at(w[1].1) - rate_at(w[0].1)) / length)
            })
            .collect(),
    };
    let (lowest, highest) = spec.speed_range();
    // the excitation's γ = N dα/dτ must be one the model accepts
    for b in [rate_at(lowest), rate_at(highest)] {
        for o in spec.excitation.as_slice() {
            crate::model::grid::GammaGrid::single(o.order * b)?;
        }
    }
    let per_rev = spec.samples_per_rev;
    let dalpha = 2.0 * PI / per_rev as f64;
    let h_max = dalpha / rate_at(highest);
    let opts = SimOptions::default();
    let mut sys = System::new(params, &d, omega0);
    sys.profile = Profile {
        steady: false,
        orders: &spec.excitation,
        tau0: 0.0,
        alpha0: 0.0,
        rate: b_from,
        accel: if spec.start == RunStart::Rest {
            pieces[0].1
        } else {
            0.0
        },
        rpm_per_rate: 60.0 * omega0 / (2.0 * PI),
    };
    let elem = Element::new(Friction::of(params, &d));
    let mut st = Stepper::new(sys, elem, &opts, h_max, 0.0, [0.0; 4]);
    let window = spec.window_revs * per_rev;
    let hop = (per_rev / spec.rows_per_rev).max(1);
    let mut buf: std::collections::VecDeque<AngleSample> =
        std::collections::VecDeque::with_capacity(window + per_rev);
    let mut next_sample = 1usize;
    let mut ramping = spec.start == RunStart::Rest;
    let mut summary = RunUpSummary {
        rows: 0,
        peak: None,
        settle_revs: 0,
        settled: spec.start == RunStart::Rest,
        steps: 0,
        events: 0,
        stopped: None,
    };
    let mut monitor = convergence::Monitor::new(opts.tol);
    // a settled start holds n_a for at most as many excitation periods as a steady simulation
    let settle_max = (opts.periods_max as f64 / spec.order).ceil() as usize;
    // the piece under way, its end, and where the ramp began
    let mut piece = 0usize;
    let mut ramp_tau0 = 0.0;
    let mut revs_done = 0usize;
    loop {
        let Some((s, event)) = st.next() else {
            return Err(ModelError::NoSolution(format!(
                "the run-up at {} rpm needs a step below 1e-14",
                approx(60.0 * omega0 * st.sys.profile.alpha_rate(st.tau) / (2.0 * PI))
            )));
        };
        summary.steps += 1;
        if summary.steps >= spec.max_steps {
            summary.stopped = Some(format!(
                "the run's budget of {} integrator steps ran out after {revs_done} revolutions; \
                 --max-steps raises it",
                spec.max_steps
            ));
            break;
        }
        let mut finished = false;
        loop {
            let p = st.sys.profile;
            let target = next_sample as f64 * dalpha - p.alpha0;
            // τ where α reaches the sample's angle: ½ a s² + b s = c, without cancellation
            let ts = p.tau0
                + 2.0 * target / (p.rate + (p.rate * p.rate + 2.0 * p.accel * target).sqrt());
            let end = p.tau0 + pieces[piece].0;
            if ramping && ts > end {
                if piece + 1 < pieces.len() {
                    // the next piece, from the angle and speed reached
                    piece += 1;
                    st.sys.profile = Profile {
                        tau0: end,
                        alpha0: p.alpha(end),
                        rate: p.alpha_rate(end),
                        accel: pieces[piece].1,
                        ..p
                    };
                    continue;
                }
                finished = true;
                break;
            }
            if ts > s.t1() {
                break;
            }
            let y = s.at(if s.h > 0.0 { (ts - s.t0) / s.h } else { 1.0 });
            if ramping {
                trace(&TraceSample {
                    time: (ts - ramp_tau0) / omega0,
                    rpm: 60.0 * omega0 * p.alpha_rate(ts) / (2.0 * PI),
                    phi1: y[0],
                    phi2: y[2],
                });
            }
            buf.push_back(AngleSample {
                alpha: next_sample as f64 * dalpha,
                alpha_rate: p.alpha_rate(ts),
                tau: ts,
                y,
            });
            next_sample += 1;
            if buf.len() > window {
                buf.pop_front();
            }
            let taken = next_sample - 1;
            let whole_rev = taken.is_multiple_of(per_rev);
            if whole_rev {
                revs_done += 1;
                if control.cancelled() {
                    return Err(ModelError::NoSolution("cancelled".into()));
                }
                // steps as long as the samples at the speed a revolution ahead are apart (those
                // at the run's highest speed from the start made a ramp from 1 000 to 10⁷ rpm
                // spend its whole budget in 7 revolutions)
                let now = p.alpha_rate(ts);
                let ahead = now + p.accel.abs() * 2.0 * (2.0 * PI) / now;
                st.h_max = dalpha / ahead.min(rate_at(highest));
            }
            // a row each hop once a window is full; the settling is judged a revolution apart
            if !taken.is_multiple_of(hop) || buf.len() < window || (!ramping && !whole_rev) {
                continue;
            }
            let samples: &[AngleSample] = buf.make_contiguous();
            let [a1, a2] = order_amplitudes(samples, spec.order);
            if !ramping {
                summary.settle_revs += 1;
                let settled = monitor.settled((a1, a2), summary.settle_revs);
                if settled || summary.settle_revs >= settle_max {
                    summary.settled = settled;
                    // the ramp starts here, from the angle and speed reached
                    st.sys.profile = Profile {
                        tau0: ts,
                        alpha0: p.alpha(ts),
                        accel: pieces[0].1,
                        ..p
                    };
                    ramp_tau0 = ts;
                    ramping = true;
                    buf.clear();
                }
                continue;
            }
            let mut orders = [[0.0; 2]; MAX_ORDERS];
            for (slot, o) in orders.iter_mut().zip(spec.excitation.as_slice()) {
                *slot = if o.order == spec.order {
                    [a1, a2]
                } else {
                    order_amplitudes(samples, o.order)
                };
            }
            let centre = &samples[samples.len() / 2];
            let rate = st.sys.profile.alpha_rate(centre.tau);
            let last = &samples[samples.len() - per_rev..];
            let row = Tracked {
                time: (centre.tau - ramp_tau0) / omega0,
                rpm: 60.0 * omega0 * rate / (2.0 * PI),
                gamma: spec.order * rate,
                a1,
                a2,
                orders,
                a1_half_peak_to_peak: half_peak_to_peak(last, 0),
                a2_half_peak_to_peak: half_peak_to_peak(last, 2),
            };
            summary.rows += 1;
            if summary.peak.is_none_or(|p| row.a1 > p.a1) {
                summary.peak = Some(row);
            }
            if sink(&row).is_break() {
                summary.stopped = Some("stopped by its reader".into());
                return Ok(summary);
            }
        }
        if event.is_some() {
            summary.events += 1;
        }
        st.commit(&s, event);
        if finished {
            break;
        }
    }
    Ok(summary)
}

/// The steady motion at one constant speed under several orders, by the simulation.
#[derive(Clone, Debug, PartialEq)]
pub struct Held {
    /// Each order's amplitudes of φ1 and φ2 over φst, in the excitation's order.
    pub orders: Vec<[f64; 2]>,
    /// Half the peak-to-peak twist of φ1 and φ2 over the last window, over φst.
    pub half_peak_to_peak: [f64; 2],
    /// Revolutions run, and whether the amplitudes settled within the bound.
    pub revolutions: usize,
    pub settled: bool,
}

/// Half the peak-to-peak of a twist over samples of whole periods, its drift (the mean rate
/// over them) taken out: ratcheting discs drift even with no mean torque where the orders make
/// the motion lopsided.
fn detrended_half_peak_to_peak(samples: &[AngleSample], var: usize) -> f64 {
    let n = samples.len() as f64;
    let drift = samples
        .iter()
        .map(|s| s.y[var + 1] / s.alpha_rate)
        .sum::<f64>()
        / n;
    let a0 = samples.first().map_or(0.0, |s| s.alpha);
    let (lo, hi) = samples
        .iter()
        .map(|s| s.y[var] - drift * (s.alpha - a0))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    0.5 * (hi - lo)
}

/// The revolutions of a window over whole periods of the orders' base ν, at least two of them
/// (so that the Hann weights leak nothing from one harmonic of the base into the next): the
/// fewest whole revolutions W with ν W a whole number of at least 2.
fn base_window(base: f64) -> usize {
    (1..=8)
        .find(|&w| {
            let periods = base * w as f64;
            periods >= 2.0 - 1e-9 && (periods - periods.round()).abs() < 1e-9
        })
        .unwrap_or(8)
}

/// Holds the engine at `rpm` under `orders` from rest until the orders' amplitudes settle (as
/// a steady simulation settles, window by window of whole periods of their base), then reads
/// every order's amplitudes over the last window, as a run-up tracks them. Bounded by the
/// steady simulation's period limit and `max_steps`.
pub fn held(
    params: &DamperParams,
    orders: &Orders,
    rpm: f64,
    max_steps: usize,
) -> Result<Held, ModelError> {
    let d = params.derived()?;
    let (base, _) = orders.base()?;
    let rate = 2.0 * PI * rpm / 60.0 / d.omega0;
    for o in orders.as_slice() {
        crate::model::grid::GammaGrid::single(o.order * rate)?;
    }
    let per_rev = samples_for(orders.highest());
    let revs = base_window(base);
    let window = revs * per_rev;
    let dalpha = 2.0 * PI / per_rev as f64;
    let opts = SimOptions::default();
    let mut sys = System::new(params, &d, d.omega0);
    let at_speed = orders.at_speed(rpm);
    sys.profile = Profile {
        steady: false,
        orders: &at_speed,
        tau0: 0.0,
        alpha0: 0.0,
        rate,
        accel: 0.0,
        rpm_per_rate: 0.0,
    };
    let elem = Element::new(Friction::of(params, &d));
    let mut st = Stepper::new(sys, elem, &opts, dalpha / rate, 0.0, [0.0; 4]);
    let lead = orders
        .as_slice()
        .iter()
        .enumerate()
        .fold((0, -1.0), |(j, r), (i, o)| {
            if o.amplitude > r {
                (i, o.amplitude)
            } else {
                (j, r)
            }
        })
        .0;
    let lead_order = orders.as_slice()[lead].order;
    let mut monitor = convergence::Monitor::new(opts.tol);
    // as many base periods as a steady simulation may take
    let windows_max = (opts.periods_max as f64 / (base * revs as f64)).ceil() as usize;
    let mut buf: Vec<AngleSample> = Vec::with_capacity(window);
    let (mut next_sample, mut steps, mut windows) = (1usize, 0usize, 0usize);
    loop {
        let Some((s, event)) = st.next() else {
            return Err(ModelError::NoSolution(format!(
                "the run at {} rpm needs a step below 1e-14",
                approx(rpm)
            )));
        };
        steps += 1;
        if steps >= max_steps {
            return Err(ModelError::NoSolution(format!(
                "the budget of {max_steps} integrator steps ran out after {} revolutions at {} \
                 rpm",
                windows * revs,
                approx(rpm)
            )));
        }
        loop {
            let p = st.sys.profile;
            let ts = p.tau0 + (next_sample as f64 * dalpha - p.alpha0) / p.rate;
            if ts > s.t1() {
                break;
            }
            let y = s.at(if s.h > 0.0 { (ts - s.t0) / s.h } else { 1.0 });
            buf.push(AngleSample {
                alpha: next_sample as f64 * dalpha,
                alpha_rate: p.rate,
                tau: ts,
                y,
            });
            next_sample += 1;
            if buf.len() < window {
                continue;
            }
            windows += 1;
            let [a1, a2] = order_amplitudes(&buf, lead_order);
            let settled = monitor.settled((a1, a2), windows);
            if settled || windows >= windows_max {
                return Ok(Held {
                    orders: orders
                        .as_slice()
                        .iter()
                        .map(|o| order_amplitudes(&buf, o.order))
                        .collect(),
                    half_peak_to_peak: [0, 2].map(|var| detrended_half_peak_to_peak(&buf, var)),
                    revolutions: windows * revs,
                    settled,
                });
            }
            buf.clear();
        }
        st.commit(&s, event);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Samples of a motion given by its rate dx/dα at constant crank angle along a ramp.
    fn synthetic(
        revs: usize,
        per_rev: usize,
        rate: impl Fn(f64) -> f64,
        dxda: impl Fn(f64) -> f64,
    ) -> Vec<AngleSample> {
        (0..revs * per_rev)
            .map(|j| {
                let alpha = (j + 1) as f64 * 2.0 * PI / per_rev as f64;
                let r = rate(alpha);
                let mut y = [0.0; 4];
                // u = dx/dτ = dx/dα · dα/dτ
                y[1] = dxda(alpha) * r;
                y[3] = 0.5 * dxda(alpha) * r;
                AngleSample {
                    alpha,
                    alpha_rate: r,
                    tau: 0.0,
                    y,
                }
            })
            .collect()
    }

    #[test]
    fn order_tracking_recovers_known_order_amplitudes_along_a_ramp() {
        // x = 0.7 cos(2α + 0.3) + 0.2 cos(4α) + 0.05 cos(1.5α) + a drift, the speed
        // ramping by a factor of three over the window: order 2 reads 0.7, order 4 0.2
        let dxda = |a: f64| {
            -1.4 * (2.0 * a + 0.3).sin() - 0.8 * (4.0 * a).sin() - 0.075 * (1.5 * a).sin() + 0.01
        };
        let s = synthetic(8, 128, |a| 0.1 + 0.2 * a / (16.0 * PI), dxda);
        for (order, want) in [(2.0, 0.7), (4.0, 0.2), (1.5, 0.05)] {
            let got = order_amplitudes(&s, order)[0];
            assert!((got - want).abs() < 1e-9, "order {order}: {got} for {want}");
            let half = order_amplitudes(&s, order)[1];
            assert!(
                (half - 0.5 * want).abs() < 1e-9,
                "order {order}, φ2: {half}"
            );
        }
        // an order that is not there reads nothing
        assert!(order_amplitudes(&s, 3.0)[0] < 1e-9);
    }

    #[test]
    fn a_slowly_growing_order_reads_its_amplitude_at_the_window_centre() {
        // amplitude rising linearly from 1 to 2 over the window: the Hann window, symmetric,
        // reads the centre's 1.5 up to the second order of the slope
        let m = 8.0 * 2.0 * PI;
        let s = synthetic(
            8,
            128,
            |_| 0.3,
            |a| -(1.0 + a / m) * 2.0 * (2.0 * a).sin() + (1.0 / m) * (2.0 * a).cos(),
        );
        let got = order_amplitudes(&s, 2.0)[0];
        assert!((got - 1.5).abs() < 2e-3, "{got}");
    }

    #[test]
    fn the_default_window_keeps_the_speed_within_two_per_cent() {
        // revolutions over 2 % of 1 000 rpm at 1 000 rpm/s: 1000·20/60000 = 0.33 → 1
        assert_eq!(window_for(1_000.0, 1_000.0), 1);
        assert_eq!(window_for(3_000.0, 1_000.0), 3);
        assert_eq!(window_for(30_000.0, 1_000.0), 8);
        assert_eq!(window_for(1e4, 0.0), 8);
    }

    #[test]
    fn a_spec_outside_its_ranges_is_refused_by_name() {
        let ok = RunUpSpec::new(30_000.0, 45_000.0, 1_000.0, 2.0);
        assert!(ok.validate().is_ok());
        for (spec, word) in [
            (RunUpSpec { rate: 0.0, ..ok }, "rate"),
            (
                RunUpSpec {
                    rate: f64::NAN,
                    ..ok
                },
                "rate",
            ),
            (
                RunUpSpec {
                    to_rpm: 30_000.0,
                    ..ok
                },
                "two different speeds",
            ),
            (
                RunUpSpec {
                    from_rpm: -1.0,
                    ..ok
                },
                "from",
            ),
            (RunUpSpec { order: 0.2, ..ok }, "order"),
            (RunUpSpec { rate: 1e-6, ..ok }, "revolutions"),
            (RunUpSpec { rate: 1e12, ..ok }, "fewer than one"),
            (
                RunUpSpec {
                    window_revs: 0,
                    ..ok
                },
                "window",
            ),
            (
                RunUpSpec {
                    rows_per_rev: 0,
                    ..ok
                },
                "rows",
            ),
            (
                RunUpSpec {
                    rows_per_rev: 65,
                    ..ok
                },
                "rows",
            ),
        ] {
            let e = spec.validate().unwrap_err().to_string();
            assert!(e.contains(word), "{spec:?}: {e}");
        }
    }
}
