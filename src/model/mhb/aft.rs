//! The friction torque of a multi-harmonic motion: the Masing element with its memory played
//! over one period (model docs §3), and the Fourier coefficients of the torque with their
//! derivatives in the motion's unknowns — the "time" half of alternating frequency–time.
//!
//! How it works. The reversals of φ1 are located on the motion itself (zeros of its derivative,
//! a trigonometric polynomial), not on time samples, so a loop's corners fall exactly where
//! they are. The period is played from an anchor where the element's memory is known: for a
//! closed loop, the global maximum of φ1, on the outer loop between the period's extremes
//! centred at a torque level; for ratcheting discs, the record high of the periodic part, where
//! the discs are in forward gross slip at Ms (or the record low, backward). From there each
//! monotone piece follows Masing's rule from the last reversal, and Madelung's rules close inner
//! loops where the motion returns to an earlier reversal. A half-wave symmetric motion on a
//! loop centred at zero (no mean torque) is played only from its maximum to its minimum: the
//! other half period is the mirror image, its odd harmonics the same. Between these events,
//! and the onsets of gross slip, the torque is smooth — on each side of a reversal the √ law's
//! torque grows like |τ − τr| — so Gauss–Legendre on every piece converges fast. The
//! derivatives follow the same pieces: a reversal's position and torque carry their own
//! derivatives, and the √ law's unbounded stiffness at a reversal meets a twist increment that
//! vanishes as fast, so their product is evaluated as one bounded quotient without
//! cancellation. Where the motion moves a
//! reversal, φ1′ = 0 there: its time drops out to first order.

use nalgebra::{DMatrix, DMatrixView};
use std::f64::consts::PI;
use std::sync::OnceLock;

use super::series::Series;
use crate::model::friction::{Friction, gauss_legendre_rule};
use crate::model::params::Backbone;
use crate::model::steady::LoopPoint;
use crate::numerics::fourier::{trig, trig_into};

/// What the element's memory holds at the anchor of the period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Regime {
    /// A closed outer loop between the period's extremes, centred at `level` [N m].
    Closed { level: f64 },
    /// The discs ratchet: once a period in gross slip at `dir`·Ms, forward (+1) or backward (−1).
    Ratchet { dir: f64 },
}

/// An unknown the torque depends on, for the Jacobian: a coefficient of φ1/φst, its drift rate,
/// or the level of a closed loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Basis {
    Cos(usize),
    Sin(usize),
    Drift,
    Level,
}

/// The torque over one period: its mean and harmonics with their derivatives in the basis.
#[derive(Clone, Debug, Default)]
pub struct Torque {
    /// Mean [N m].
    pub mean: f64,
    /// (1/π)∫ M cos kτ dτ and (1/π)∫ M sin kτ dτ for each harmonic asked for [N m].
    pub cos: Vec<f64>,
    pub sin: Vec<f64>,
    pub d_mean: Vec<f64>,
    /// Row per harmonic, column per basis element.
    pub d_cos: Vec<Vec<f64>>,
    pub d_sin: Vec<Vec<f64>>,
    /// Half the torque range of the outer loop of the periodic part, min(f(Δφ/2), Ms) [N m], and
    /// its derivatives: what a closed loop's level has room for below Ms.
    pub half_height: f64,
    pub d_half_height: Vec<f64>,
    /// Largest |M| over the period [N m].
    pub peak: f64,
    /// Share of the period in gross slip (for the √ law: where the discs would be in it, the
    /// Masing increment past 2Ms).
    pub slip_share: f64,
    /// ∮ M dφ1 over the period \[J\].
    pub work: f64,
    /// The loop along the period, in order of τ, where asked for.
    pub points: Vec<LoopPoint>,
}

/// Gauss–Legendre rules of a few sizes, computed once.
fn rule(n: usize) -> &'static [(f64, f64)] {
    const MAX: usize = 256;
    static RULES: [OnceLock<Vec<(f64, f64)>>; MAX + 1] = [const { OnceLock::new() }; MAX + 1];
    let n = n.clamp(8, MAX);
    RULES[n].get_or_init(|| gauss_legendre_rule(n))
}

/// A reversal point (or the outer loop's extreme), with the derivatives of its torque.
#[derive(Clone, Debug)]
struct Rev {
    tau: f64,
    /// φ1/φst there.
    x: f64,
    m: f64,
    dm: Vec<f64>,
}

/// Where the current branch starts.
#[derive(Clone, Copy)]
enum Origin {
    Stack(usize),
    Top,
    Bottom,
    Slip(f64),
}

/// The element played over a period.
struct Player<'a> {
    f: &'a Friction,
    phi_st: f64,
    x: &'a Series,
    basis: &'a [Basis],
    out: &'a [usize],
    kq: usize,
    capped: bool,
    regime: Regime,
    stack: Vec<Rev>,
    outer: Option<(Rev, Rev)>,
    dir: f64,
    acc: Torque,
    want_points: bool,
    // scratch
    cos: Vec<f64>,
    sin: Vec<f64>,
    dm: Vec<f64>,
    hc: Vec<f64>,
    hs: Vec<f64>,
    mc: Vec<f64>,
    ms: Vec<f64>,
    qc: Vec<f64>,
    qs: Vec<f64>,
    rc: Vec<f64>,
    rs: Vec<f64>,
    /// The Jacobian's sums Σ w·(cos kτ, sin kτ)·∂M/∂u over the nodes, as one matrix product a
    /// block of nodes at a time (rows: the cos parts, then the sin parts; columns: the basis):
    /// a rank-one update a node cost about a third of a multi-harmonic solve at H ≈ 80.
    jac: DMatrix<f64>,
    /// The block's weighted (cos, sin) of each output harmonic, node after node...
    block_cs: Vec<f64>,
    /// ...and its ∂M/∂u, node after node.
    block_dm: Vec<f64>,
}

/// Nodes a Jacobian block holds before its product is taken.
const JACOBIAN_BLOCK: usize = 64;

/// b(τ) − b(τr) for a basis element, without cancellation (a Level has no twist).
fn basis_difference(b: Basis, tau: f64, tr: f64) -> f64 {
    match b {
        Basis::Cos(k) | Basis::Sin(k) => {
            let k = k as f64;
            let sh = (0.5 * k * (tau - tr)).sin();
            let (sm, cm) = (0.5 * k * (tau + tr)).sin_cos();
            if matches!(b, Basis::Cos(_)) {
                -2.0 * sm * sh
            } else {
                2.0 * cm * sh
            }
        }
        Basis::Drift => tau - tr,
        Basis::Level => 0.0,
    }
}

impl<'a> Player<'a> {
    /// The Masing increment 2 f(|Δ|/2) for a twist Δ [rad] from the branch's origin, and
    /// d(increment)/d|Δ| (zero once saturated).
    fn increment(&self, delta: f64) -> (f64, f64) {
        let a = delta.abs();
        let raw = (a / self.f.eta3).sqrt(); // 2 f(a/2) = √(a/η3)
        if self.capped && raw >= 2.0 * self.f.ms {
            (2.0 * self.f.ms, 0.0)
        } else if a > 0.0 {
            (raw, 0.5 / (self.f.eta3 * a).sqrt())
        } else {
            (0.0, 0.0)
        }
    }

    fn origin(&self) -> Origin {
        if !self.stack.is_empty() {
            return Origin::Stack(self.stack.len() - 1);
        }
        match (&self.outer, self.regime) {
            (Some(_), _) if self.dir < 0.0 => Origin::Top,
            (Some(_), _) => Origin::Bottom,
            (None, Regime::Ratchet { dir }) => Origin::Slip(dir),
            (None, Regime::Closed { .. }) => Origin::Slip(0.0),
        }
    }

    /// The reversal a branch starts at, or `None` in gross slip.
    fn rev(&self, o: Origin) -> Option<&Rev> {
        match (o, &self.outer) {
            (Origin::Stack(i), _) => self.stack.get(i),
            (Origin::Top, Some((top, _))) => Some(top),
            (Origin::Bottom, Some((_, bottom))) => Some(bottom),
            _ => None,
        }
    }

    /// Where the branch rejoins an earlier one (scaled twist), if it can.
    fn target(&self) -> Option<f64> {
        let n = self.stack.len();
        if n >= 2 {
            return Some(self.stack[n - 2].x);
        }
        match (&self.outer, n) {
            (Some((top, bottom)), 1) => Some(if self.dir > 0.0 { top.x } else { bottom.x }),
            _ => None,
        }
    }

    /// Torque at τ on the current branch, and whether the branch is past 2Ms of Masing
    /// increment there (gross slip, or where the √ law's discs would be in it); its derivatives
    /// in `self.dm`.
    fn torque(&mut self, tau: f64) -> (f64, bool) {
        let o = self.origin();
        if let Some(r) = self.rev(o) {
            // sin(kδ/2), sin and cos of kσ/2 (δ = τ − τr, σ = τ + τr) for every k: the
            // differences cos kτ − cos kτr = −2 sin(kσ/2) sin(kδ/2), sin kτ − sin kτr =
            // 2 cos(kσ/2) sin(kδ/2) stay accurate as τ nears τr
            let rtau = r.tau;
            trig(0.5 * (tau - rtau), self.kq, &mut self.hc, &mut self.hs);
            trig(0.5 * (tau + rtau), self.kq, &mut self.mc, &mut self.ms);
        }
        self.torque_prepared(tau, o)
    }

    /// `torque` with the half angles of the branch's origin already in the scratch vectors.
    fn torque_prepared(&mut self, tau: f64, o: Origin) -> (f64, bool) {
        let nb = self.basis.len();
        let Some(r) = self.rev(o) else {
            self.dm.clear();
            self.dm.resize(nb, 0.0);
            let dir = if let Origin::Slip(d) = o { d } else { 0.0 };
            return (dir * self.f.ms, true);
        };
        let (rtau, rm) = (r.tau, r.m);
        let mut twist = self.x.drift * (tau - rtau);
        for (i, &k) in self.x.ks.iter().enumerate() {
            twist += 2.0 * self.hs[k] * (self.x.s[i] * self.mc[k] - self.x.c[i] * self.ms[k]);
        }
        let delta = self.phi_st * twist;
        let beyond = delta.abs() >= 2.0 * self.f.phi_s;
        let (inc, slope) = self.increment(delta);
        let m = rm + self.dir * inc;
        // the reversal's derivatives, copied into the scratch vector (no allocation)
        self.dm.clear();
        match o {
            Origin::Stack(i) => self.dm.extend_from_slice(&self.stack[i].dm),
            Origin::Top => self
                .dm
                .extend_from_slice(self.outer.as_ref().map_or(&[][..], |o| &o.0.dm[..])),
            _ => self
                .dm
                .extend_from_slice(self.outer.as_ref().map_or(&[][..], |o| &o.1.dm[..])),
        }
        self.dm.resize(nb, 0.0);
        // d(dir·inc)/dΔ = slope: the branch runs in dir, so |Δ| = dir·Δ
        if slope > 0.0 {
            let g = slope * self.phi_st;
            for (j, &b) in self.basis.iter().enumerate() {
                self.dm[j] += g * match b {
                    Basis::Cos(k) => -2.0 * self.ms[k] * self.hs[k],
                    Basis::Sin(k) => 2.0 * self.mc[k] * self.hs[k],
                    Basis::Drift => tau - rtau,
                    Basis::Level => 0.0,
                };
            }
        }
        (m, beyond)
    }

    /// Adds the block's nodes to the Jacobian's sums and empties it.
    fn flush_jacobian(&mut self) {
        let nb = self.basis.len();
        if nb == 0 || self.block_dm.is_empty() {
            return;
        }
        let rows = 2 * self.out.len();
        let nodes = self.block_dm.len() / nb;
        // (rows × nodes) column-major, and the nodes' ∂M/∂u read as (nodes × nb) row-major
        let cs = DMatrixView::from_slice(&self.block_cs, rows, nodes);
        let dm = DMatrixView::from_slice_with_strides(&self.block_dm, nodes, nb, nb, 1);
        self.jac.gemm(1.0, &cs, &dm, 1.0);
        self.block_cs.clear();
        self.block_dm.clear();
    }

    /// Integrates the current branch over [a, b].
    fn integrate(&mut self, a: f64, b: f64) {
        if b <= a {
            return;
        }
        let len = b - a;
        // enough nodes for the highest harmonic asked for over the piece's length, and for the
        // √ law's smooth growth on each side of a reversal
        let n = (8.0 + 0.6 * self.kq as f64 * len).ceil() as usize;
        let (mid, half) = (0.5 * (a + b), 0.5 * len);
        let mut saturated_any = false;
        // one rotation a node, of τ/2: with the origin's e^{ikτr/2}, its products give kτ,
        // k(τ − τr)/2 and k(τ + τr)/2 without more sines and cosines
        let o = self.origin();
        let rtau = self.rev(o).map(|r| r.tau);
        if let Some(tr) = rtau {
            trig(0.5 * tr, self.kq, &mut self.rc, &mut self.rs);
        }
        let len_k = self.kq + 1;
        for v in [
            &mut self.qc,
            &mut self.qs,
            &mut self.cos,
            &mut self.sin,
            &mut self.hc,
            &mut self.hs,
            &mut self.mc,
            &mut self.ms,
        ] {
            v.resize(len_k, 0.0);
        }
        for &(xi, w) in rule(n) {
            let tau = mid + half * xi;
            trig_into(0.5 * tau, &mut self.qc, &mut self.qs);
            let half_angles = self.qc.iter().zip(&self.qs);
            for ((c2, s2), (&c, &s)) in self
                .cos
                .iter_mut()
                .zip(self.sin.iter_mut())
                .zip(half_angles)
            {
                *c2 = c * c - s * s;
                *s2 = 2.0 * c * s;
            }
            if rtau.is_some() {
                let sides = self.hc.iter_mut().zip(self.hs.iter_mut());
                let means = self.mc.iter_mut().zip(self.ms.iter_mut());
                let now = self.qc.iter().zip(&self.qs);
                let origin = self.rc.iter().zip(&self.rs);
                for (((hc, hs), (mc, ms)), ((&c, &s), (&rc, &rs))) in
                    sides.zip(means).zip(now.zip(origin))
                {
                    *hc = c * rc + s * rs;
                    *hs = s * rc - c * rs;
                    *mc = c * rc - s * rs;
                    *ms = s * rc + c * rs;
                }
            }
            let (m, saturated) = self.torque_prepared(tau, o);
            saturated_any |= saturated;
            let wt = w * half;
            let v = self.x.rate_with(&self.cos, &self.sin);
            let acc = &mut self.acc;
            acc.mean += wt * m;
            acc.work += wt * m * v * self.phi_st;
            acc.peak = acc.peak.max(m.abs());
            for (i, &k) in self.out.iter().enumerate() {
                acc.cos[i] += m * (self.cos[k] * wt);
                acc.sin[i] += m * (self.sin[k] * wt);
            }
            // no basis: no Jacobian asked for
            if !self.dm.is_empty() {
                let (cos, sin) = (&self.cos, &self.sin);
                self.block_cs.extend(self.out.iter().map(|&k| cos[k] * wt));
                self.block_cs.extend(self.out.iter().map(|&k| sin[k] * wt));
                self.block_dm.extend_from_slice(&self.dm);
                if self.block_dm.len() >= JACOBIAN_BLOCK * self.dm.len() {
                    self.flush_jacobian();
                }
            }
            let acc = &mut self.acc;
            for (dmean, &d) in acc.d_mean.iter_mut().zip(&self.dm) {
                *dmean += wt * d;
            }
            if self.want_points {
                let x = self.x.eval_with(tau, &self.cos, &self.sin)[0] - self.x.drift * tau;
                acc.points.push(LoopPoint {
                    tau,
                    phi1: self.phi_st * x,
                    torque: m,
                    gross_slip: saturated,
                });
            }
        }
        if saturated_any {
            self.acc.slip_share += len;
        }
    }

    /// The first τ in [a, b] where dir·(x(τ) − level) reaches 0, x monotone in dir there: Newton
    /// on the motion, kept inside the bracket (bisection where it would leave it).
    fn crossing(&self, a: f64, b: f64, level: f64, dir: f64) -> Option<f64> {
        let g = |t: f64| {
            let e = self.x.eval(t);
            (dir * (e[0] - level), dir * e[1])
        };
        let (gb, _) = g(b);
        if gb < 0.0 {
            return None;
        }
        let (ga, _) = g(a);
        if ga >= 0.0 {
            return Some(a);
        }
        let (mut lo, mut hi) = (a, b);
        let mut t = 0.5 * (a + b);
        for _ in 0..200 {
            let (v, dv) = g(t);
            if v >= 0.0 {
                hi = t;
            } else {
                lo = t;
            }
            if hi - lo <= 1e-15 * (1.0 + hi.abs()) {
                break;
            }
            let step = v / dv;
            // converged: the side where g ≥ 0. Tested before the bracket: where Newton lands on
            // the root itself (v = 0, so t is the bracket's end and so is the next point), the
            // bracket test alone sent it on bisecting some fifty times to the same point
            if dv > 0.0 && step.abs() < 1e-15 * (1.0 + t.abs()) {
                return Some(if v >= 0.0 { t } else { (t - step).min(hi) });
            }
            let next = t - step;
            let newton_ok = dv > 0.0 && next > lo && next < hi;
            t = if newton_ok { next } else { 0.5 * (lo + hi) };
        }
        Some(hi)
    }

    /// Plays the monotone piece (t, t_end] in the current direction, splitting it at rejoins
    /// and at the onset of gross slip.
    fn piece(&mut self, mut t: f64, t_end: f64) {
        // each pass either ends the piece, closes an inner loop (the stack holds at most one
        // entry per turn, 2 k_max) or passes the onset of gross slip: this bound is never met
        for _ in 0..(4 * self.kq + 8) {
            // the onset of gross slip on this branch, if it comes in this piece (for the √ law,
            // where it would begin: the share is reported, the torque goes on growing)
            let sat = match self.rev(self.origin()) {
                Some(r) => {
                    let span = 2.0 * self.f.phi_s / self.phi_st;
                    let (rx, rtau) = (r.x, r.tau);
                    let now = self.x.difference(rtau, t) * self.dir;
                    if now < span {
                        // only ahead of t: where round-off puts the onset at t itself, it has
                        // been passed
                        self.crossing(t, t_end, rx + self.dir * span, self.dir)
                            .filter(|&c| c > t)
                    } else {
                        None
                    }
                }
                _ => None,
            };
            let rejoin = self
                .target()
                .and_then(|x| self.crossing(t, t_end, x, self.dir));
            let next = [sat, rejoin].into_iter().flatten().fold(t_end, f64::min);
            self.integrate(t, next);
            t = next;
            if rejoin == Some(next) {
                let n = self.stack.len();
                self.stack.truncate(n.saturating_sub(2));
            }
            if t >= t_end {
                return;
            }
        }
        self.integrate(t, t_end);
    }

    fn reverse(&mut self, tau: f64) {
        let (m, _) = self.torque(tau);
        let x = self.x.eval(tau)[0];
        let dm = self.dm.clone();
        self.stack.push(Rev { tau, x, m, dm });
        self.dir = -self.dir;
    }
}

/// Half the torque range of the outer loop of the periodic part of `x`, with its derivatives,
/// and where the extremes are: (h, dh, τ_max, τ_min).
pub fn half_height(
    f: &Friction,
    phi_st: f64,
    x: &Series,
    basis: &[Basis],
) -> (f64, Vec<f64>, f64, f64) {
    let o = outer(f, phi_st, x, basis);
    (o.h, o.dh, o.tmax, o.tmin)
}

/// The outer loop of the periodic part of a motion: half height, its derivatives, where the
/// extremes are, and the turns of the periodic part in (0, 2π].
struct Outer {
    h: f64,
    dh: Vec<f64>,
    tmax: f64,
    tmin: f64,
    turns: Vec<(f64, f64)>,
}

fn outer(f: &Friction, phi_st: f64, x: &Series, basis: &[Basis]) -> Outer {
    let periodic = Series {
        drift: 0.0,
        ..x.clone()
    };
    let pts = periodic.stationary_points(0.0);
    let at = |t: f64| periodic.eval(t)[0];
    let tmax = pts
        .iter()
        .map(|p| p.0)
        .max_by(|a, b| at(*a).total_cmp(&at(*b)))
        .unwrap_or(0.0);
    let tmin = pts
        .iter()
        .map(|p| p.0)
        .min_by(|a, b| at(*a).total_cmp(&at(*b)))
        .unwrap_or(0.0);
    let span = phi_st * periodic.difference(tmin, tmax);
    let raw = (span.max(0.0) / (4.0 * f.eta3)).sqrt(); // f(span/2)
    let capped = f.backbone == Backbone::Capped;
    let mut dh = vec![0.0; basis.len()];
    let h = if capped && raw >= f.ms {
        f.ms
    } else {
        if span > 0.0 {
            // f′(span/2)·½ = 1/(4 √(η3 span))
            let slope = 0.25 / (f.eta3 * span).sqrt();
            for (j, &b) in basis.iter().enumerate() {
                if !matches!(b, Basis::Drift | Basis::Level) {
                    dh[j] = slope * phi_st * basis_difference(b, tmax, tmin);
                }
            }
        }
        raw
    };
    Outer {
        h,
        dh,
        tmax,
        tmin,
        turns: pts,
    }
}

/// Plays the element over one period of the motion `x` (φ1/φst) in `regime` and returns the
/// torque's mean and the harmonics `out` (each ≥ 1), with derivatives in `basis`. In the closed
/// regime the drift of `x` must be zero; in the ratchet regime it sets the slip direction.
pub fn torque(
    f: &Friction,
    phi_st: f64,
    x: &Series,
    regime: Regime,
    out: &[usize],
    basis: &[Basis],
    want_points: bool,
) -> Torque {
    let nb = basis.len();
    let kq = out
        .iter()
        .copied()
        .chain(basis.iter().filter_map(|b| match b {
            Basis::Cos(k) | Basis::Sin(k) => Some(*k),
            _ => None,
        }))
        .chain([x.kmax(), 1])
        .max()
        .unwrap_or(1);
    let o = outer(f, phi_st, x, basis);
    let (h, dh, tmax, tmin) = (o.h, o.dh.clone(), o.tmax, o.tmin);
    let mut p = Player {
        f,
        phi_st,
        x,
        basis,
        out,
        kq,
        capped: f.backbone == Backbone::Capped,
        regime,
        stack: Vec::new(),
        outer: None,
        dir: 1.0,
        acc: Torque {
            cos: vec![0.0; out.len()],
            sin: vec![0.0; out.len()],
            d_mean: vec![0.0; nb],
            d_cos: vec![vec![0.0; nb]; out.len()],
            d_sin: vec![vec![0.0; nb]; out.len()],
            half_height: h,
            d_half_height: dh.clone(),
            ..Torque::default()
        },
        want_points,
        cos: Vec::new(),
        sin: Vec::new(),
        dm: Vec::new(),
        hc: Vec::new(),
        hs: Vec::new(),
        mc: Vec::new(),
        ms: Vec::new(),
        qc: Vec::new(),
        qs: Vec::new(),
        rc: Vec::new(),
        rs: Vec::new(),
        jac: DMatrix::zeros(2 * out.len(), nb),
        block_cs: Vec::with_capacity(JACOBIAN_BLOCK * 2 * out.len()),
        block_dm: Vec::with_capacity(JACOBIAN_BLOCK * nb),
    };
    let (start, global_min) = match regime {
        Regime::Closed { level } => {
            let ext = |t: f64, sign: f64| {
                let mut dm = dh.iter().map(|d| sign * d).collect::<Vec<_>>();
                for (j, b) in basis.iter().enumerate() {
                    if *b == Basis::Level {
                        dm[j] += 1.0;
                    }
                }
                Rev {
                    tau: t,
                    x: x.eval(t)[0],
                    m: level + sign * h,
                    dm,
                }
            };
            // play from the maximum: the last reversal is the same point a period on
            let tmin = if tmin < tmax { tmin + 2.0 * PI } else { tmin };
            p.outer = Some((ext(tmax, 1.0), ext(tmin, -1.0)));
            p.dir = -1.0;
            (tmax, Some(tmin))
        }
        Regime::Ratchet { dir } => {
            // the record of the periodic part: beyond every earlier twist, in gross slip
            let periodic = Series {
                drift: 0.0,
                ..x.clone()
            };
            let at = |t: f64| periodic.eval(t)[0] * dir;
            let t0 = o
                .turns
                .iter()
                .map(|q| q.0)
                .max_by(|a, b| at(*a).total_cmp(&at(*b)))
                .unwrap_or(0.0);
            p.dir = dir;
            (t0, None)
        }
    };
    let end = start + 2.0 * PI;
    let turns = if global_min.is_some() {
        // the periodic part's turns, from the maximum on; its last turn is the maximum again,
        // where the period ends
        let mut t: Vec<(f64, f64)> = o
            .turns
            .iter()
            .map(|&(tr, d)| (if tr > start { tr } else { tr + 2.0 * PI }, d))
            .filter(|&(tr, _)| tr > start && tr < end - 1e-12)
            .collect();
        t.sort_by(|a, b| a.0.total_cmp(&b.0));
        t
    } else {
        x.stationary_points(start)
    };
    // A half-wave symmetric motion, x(τ + π) = −x(τ), on a loop centred at zero: the second
    // half of the period mirrors the first (the same memory, every sign turned), and with the
    // minimum half a period after the maximum it is not played but counted from the first (see
    // `mirrored`). Where the extremes are not half a period apart (two maxima within round-off
    // of each other) the whole period is played.
    let half_wave = matches!(regime, Regime::Closed { level } if level == 0.0)
        && x.half_wave()
        && basis
            .iter()
            .all(|b| matches!(b, Basis::Cos(_) | Basis::Sin(_)))
        && global_min.is_some_and(|m| (m - start - PI).abs() < 1e-9);
    let mut halved = false;
    let mut t = start;
    for &(tr, _) in &turns {
        if tr <= t {
            continue;
        }
        p.piece(t, tr);
        t = tr;
        let at_min = global_min.is_some_and(|m| (m - tr).abs() < 1e-9);
        if at_min && half_wave {
            halved = true;
            break;
        }
        if at_min {
            // every inner loop closed on the way down: the outer loop turns
            p.stack.clear();
            p.dir = 1.0;
        } else {
            p.reverse(tr);
        }
    }
    if !halved {
        p.piece(t, end);
    }
    p.flush_jacobian();
    let k = out.len();
    for i in 0..k {
        for j in 0..nb {
            p.acc.d_cos[i][j] += p.jac[(i, j)];
            p.acc.d_sin[i][j] += p.jac[(k + i, j)];
        }
    }
    let mut acc = if halved {
        mirrored(p.acc, out, basis)
    } else {
        p.acc
    };
    acc.mean /= 2.0 * PI;
    for v in acc.d_mean.iter_mut() {
        *v /= 2.0 * PI;
    }
    for i in 0..out.len() {
        acc.cos[i] /= PI;
        acc.sin[i] /= PI;
        for j in 0..nb {
            acc.d_cos[i][j] /= PI;
            acc.d_sin[i][j] /= PI;
        }
    }
    acc.slip_share /= 2.0 * PI;
    acc.points.sort_by(|a, b| a.tau.total_cmp(&b.tau));
    acc
}

/// The sums over half a period, from the maximum to the minimum, as sums over the whole period
/// of a half-wave symmetric motion. Half a period on, the torque is turned, M(τ + π) = −M(τ), and
/// so is its derivative in an odd harmonic of the motion, while its derivative in an even one
/// (which moves both halves alike) is the same; cos k(τ + π) = (−1)^k cos kτ. So a harmonic
/// k of the torque and its derivative in a harmonic j count twice where k and j are both odd
/// or both even (k = 0 the mean), and not at all otherwise; the work and the share in gross
/// slip count twice, and the loop's points are those of the first half and their mirror images.
fn mirrored(mut acc: Torque, out: &[usize], basis: &[Basis]) -> Torque {
    let even = |b: &Basis| matches!(*b, Basis::Cos(j) | Basis::Sin(j) if j % 2 == 0);
    let factor = |k_even: bool, b: &Basis| if even(b) == k_even { 2.0 } else { 0.0 };
    for (i, &k) in out.iter().enumerate() {
        let k_even = k % 2 == 0;
        let own = if k_even { 0.0 } else { 2.0 };
        acc.cos[i] *= own;
        acc.sin[i] *= own;
        for (j, b) in basis.iter().enumerate() {
            acc.d_cos[i][j] *= factor(k_even, b);
            acc.d_sin[i][j] *= factor(k_even, b);
        }
    }
    acc.mean = 0.0;
    for (d, b) in acc.d_mean.iter_mut().zip(basis) {
        *d *= factor(true, b);
    }
    acc.work *= 2.0;
    acc.slip_share *= 2.0;
    let second: Vec<LoopPoint> = acc
        .points
        .iter()
        .map(|q| LoopPoint {
            tau: q.tau + PI,
            phi1: -q.phi1,
            torque: -q.torque,
            gross_slip: q.gross_slip,
        })
        .collect();
    acc.points.extend(second);
    acc
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::DamperParams;
    use crate::model::hysteresis::Element;

    fn friction(backbone: Backbone) -> (Friction, f64) {
        let d = DamperParams::default().derived().unwrap();
        (Friction::new(&d, backbone), d.phi_st)
    }

    #[test]
    fn a_single_harmonic_gives_the_describing_function() {
        for backbone in [Backbone::Microslip, Backbone::Capped] {
            let (f, s) = friction(backbone);
            // amplitudes inside microslip and deep in gross slip
            for a1 in [0.01, 0.03, 0.5, 3.0] {
                let amp = a1 * s;
                let x = Series {
                    ks: vec![1],
                    c: vec![a1 * 0.6],
                    s: vec![a1 * 0.8],
                    drift: 0.0,
                };
                let t = torque(
                    &f,
                    s,
                    &x,
                    Regime::Closed { level: 0.0 },
                    &[1, 2, 3],
                    &[],
                    false,
                );
                let (cm, sm) = f.describing(amp);
                // in the frame of φ1 = A1 cos(τ − ϕ), ϕ = atan2(0.8, 0.6)
                let (c, sn) = (0.6, 0.8);
                let want_cos = cm * c - sm * sn;
                let want_sin = cm * sn + sm * c;
                let scale = cm.hypot(sm);
                assert!(
                    (t.cos[0] - want_cos).abs() < 1e-12 * scale
                        && (t.sin[0] - want_sin).abs() < 1e-12 * scale,
                    "{backbone:?} a1 = {a1}: {} {} vs {want_cos} {want_sin}",
                    t.cos[0],
                    t.sin[0]
                );
                // a symmetric loop has no even harmonics and no mean
                assert!(t.cos[1].abs() < 1e-12 * scale && t.mean.abs() < 1e-12 * scale);
                assert!((t.work - f.energy_per_cycle(amp)).abs() < 1e-10 * f.energy_per_cycle(amp));
                // odd harmonics only: half the period played and mirrored (its mean is then
                // exactly zero), the same describing function
                let h = torque(
                    &f,
                    s,
                    &x,
                    Regime::Closed { level: 0.0 },
                    &[1, 3],
                    &[],
                    false,
                );
                assert!(
                    (h.cos[0] - want_cos).abs() < 1e-12 * scale
                        && (h.sin[0] - want_sin).abs() < 1e-12 * scale
                        && h.mean == 0.0,
                    "{backbone:?} a1 = {a1}, half a period: {} {} vs {want_cos} {want_sin}",
                    h.cos[0],
                    h.sin[0]
                );
                assert!((h.work - f.energy_per_cycle(amp)).abs() < 1e-10 * f.energy_per_cycle(amp));
            }
        }
    }

    /// The motion with an inner loop: a large first harmonic and a third harmonic strong
    /// enough to turn φ1 back twice each half period.
    fn wobbly(a: f64) -> Series {
        Series {
            ks: vec![1, 2, 3],
            c: vec![a, 0.1 * a, 0.45 * a],
            s: vec![0.2 * a, 0.0, -0.1 * a],
            drift: 0.0,
        }
    }

    /// The time-domain element driven through the same motion at its exact turning points,
    /// from a history that leaves it on the outer loop at the maximum; its torque at each τ of
    /// `taus` (ascending, within a period after the maximum), plus `level`.
    fn element_along(f: &Friction, s: f64, x: &Series, level: f64, taus: &[f64]) -> Vec<f64> {
        let turns = x.stationary_points(0.0);
        let val = |t: f64| x.eval(t)[0] * s;
        let (tmax, _) = *turns
            .iter()
            .max_by(|a, b| val(a.0).total_cmp(&val(b.0)))
            .unwrap();
        let xmax = val(tmax);
        let xmin = turns.iter().map(|p| val(p.0)).fold(f64::MAX, f64::min);
        // virgin, up to A, down to −A, up to A: on the outer loop, which we centre on the motion
        let (shift, a) = (0.5 * (xmax + xmin), 0.5 * (xmax - xmin));
        let mut e = Element::new(*f);
        e.drive(0.0, &[a, -a, a], 4);
        let mut order: Vec<f64> = x.stationary_points(tmax).iter().map(|p| p.0).collect();
        order.retain(|&t| t < tmax + 2.0 * PI - 1e-12);
        let mut next_turn = 0;
        // the motion leaves the maximum going down
        e.reverse(xmax - shift);
        let mut dir = -1.0;
        taus.iter()
            .map(|&tau| {
                // pass every turn before τ, then every target on the way to φ(τ)
                while next_turn < order.len() && order[next_turn] < tau {
                    let turn = val(order[next_turn]) - shift;
                    while let Some(t) = e.target() {
                        if (turn - t) * dir >= 0.0 {
                            e.rejoin()
                        } else {
                            break;
                        }
                    }
                    e.reverse(turn);
                    dir = -dir;
                    next_turn += 1;
                }
                let now = val(tau) - shift;
                while let Some(t) = e.target() {
                    if (now - t) * dir >= 0.0 {
                        e.rejoin()
                    } else {
                        break;
                    }
                }
                e.torque(now) + level
            })
            .collect()
    }

    /// How far the loop's points of `t` are from the time-domain element driven along `x`.
    fn off_the_element(f: &Friction, s: f64, x: &Series, level: f64, t: &Torque) -> f64 {
        let taus: Vec<f64> = t.points.iter().map(|p| p.tau).collect();
        let want = element_along(f, s, x, level, &taus);
        t.points
            .iter()
            .zip(&want)
            .map(|(p, w)| (p.torque - w).abs())
            .fold(0.0, f64::max)
    }

    /// A half-wave symmetric motion with inner loops: odd harmonics only, the third strong
    /// enough to turn φ1 back twice each half period.
    fn symmetric_wobbly(a: f64) -> Series {
        Series {
            ks: vec![1, 3],
            c: vec![a, 0.45 * a],
            s: vec![0.2 * a, -0.1 * a],
            drift: 0.0,
        }
    }

    #[test]
    fn half_a_period_mirrored_equals_the_whole_period_played() {
        // odd and even harmonics, as Hill's method asks for
        let out = [1, 2, 3, 4, 5];
        let basis = [
            Basis::Cos(1),
            Basis::Sin(1),
            Basis::Cos(2),
            Basis::Sin(2),
            Basis::Cos(3),
            Basis::Sin(3),
        ];
        let centred = Regime::Closed { level: 0.0 };
        for backbone in [Backbone::Microslip, Backbone::Capped] {
            let (f, s) = friction(backbone);
            for a in [0.02, 0.4] {
                let x = symmetric_wobbly(a);
                assert!(x.stationary_points(0.0).len() >= 6, "no inner loop");
                // the same motion with an even harmonic of zero amplitude is played whole
                let whole = Series {
                    ks: vec![1, 2, 3],
                    c: vec![x.c[0], 0.0, x.c[1]],
                    s: vec![x.s[0], 0.0, x.s[1]],
                    drift: 0.0,
                };
                let half = torque(&f, s, &x, centred, &out, &basis, true);
                let full = torque(&f, s, &whole, centred, &out, &basis, true);
                // the mirrored sum's mean is zero exactly, the played one's only to round-off
                assert!(
                    half.mean == 0.0 && full.mean != 0.0,
                    "the paths were not taken"
                );
                let scale = full.peak;
                let near = |p: f64, q: f64, what: &str| {
                    assert!(
                        (p - q).abs() < 1e-10 * scale,
                        "{backbone:?} a = {a}, {what}: {p} vs {q}"
                    )
                };
                for j in 0..basis.len() {
                    near(half.d_mean[j], full.d_mean[j], "d mean");
                }
                for i in 0..out.len() {
                    near(half.cos[i], full.cos[i], "cos");
                    near(half.sin[i], full.sin[i], "sin");
                    for j in 0..basis.len() {
                        near(half.d_cos[i][j], full.d_cos[i][j], "d cos");
                        near(half.d_sin[i][j], full.d_sin[i][j], "d sin");
                    }
                }
                assert!((half.work - full.work).abs() < 1e-10 * full.work.abs());
                assert!((half.slip_share - full.slip_share).abs() < 1e-12);
                assert_eq!(half.peak, full.peak);
                assert_eq!(half.points.len(), full.points.len());
                // and the mirrored half's loop follows the time-domain element
                let worst = off_the_element(&f, s, &x, 0.0, &half);
                assert!(
                    worst < 1e-9 * scale,
                    "{backbone:?} a = {a}: off by {worst} of {scale}"
                );
            }
        }
    }

    #[test]
    fn an_inner_loop_follows_the_time_domain_element() {
        for backbone in [Backbone::Microslip, Backbone::Capped] {
            let (f, s) = friction(backbone);
            for a in [0.02, 0.4] {
                let x = wobbly(a);
                assert!(x.stationary_points(0.0).len() >= 4, "no inner loop");
                let level = 1.5;
                let t = torque(&f, s, &x, Regime::Closed { level }, &[1], &[], true);
                let scale = t.peak;
                let worst = off_the_element(&f, s, &x, level, &t);
                assert!(
                    worst < 1e-9 * scale,
                    "{backbone:?} a = {a}: off by {worst} of {scale}"
                );
            }
        }
    }

    /// The coefficients of `x` moved by `h` along basis element `b` (the level is separate).
    fn moved(x: &Series, level: f64, b: Basis, h: f64) -> (Series, f64) {
        let mut y = x.clone();
        let mut lv = level;
        match b {
            Basis::Cos(k) => y.c[x.ks.iter().position(|&j| j == k).unwrap()] += h,
            Basis::Sin(k) => y.s[x.ks.iter().position(|&j| j == k).unwrap()] += h,
            Basis::Drift => y.drift += h,
            Basis::Level => lv += h,
        }
        (y, lv)
    }

    #[test]
    fn the_jacobian_equals_central_differences() {
        let ks = [1, 2, 3];
        let mut basis: Vec<Basis> = ks
            .iter()
            .flat_map(|&k| [Basis::Cos(k), Basis::Sin(k)])
            .collect();
        let out = [1, 2, 3, 4, 5];
        for backbone in [Backbone::Microslip, Backbone::Capped] {
            let (f, s) = friction(backbone);
            // inside microslip, past gross slip, an inner loop, and ratcheting discs
            let cases: Vec<(Series, Regime)> = vec![
                (wobbly(0.02), Regime::Closed { level: 2.0 }),
                (wobbly(0.4), Regime::Closed { level: -1.0 }),
                (
                    Series {
                        drift: 0.05,
                        ..wobbly(0.3)
                    },
                    Regime::Ratchet { dir: 1.0 },
                ),
            ];
            for (x, regime) in cases {
                if backbone == Backbone::Microslip && matches!(regime, Regime::Ratchet { .. }) {
                    continue;
                }
                let mut b = basis.clone();
                b.push(match regime {
                    Regime::Closed { .. } => Basis::Level,
                    Regime::Ratchet { .. } => Basis::Drift,
                });
                let level = match regime {
                    Regime::Closed { level } => level,
                    _ => 0.0,
                };
                let t = torque(&f, s, &x, regime, &out, &b, false);
                let scale = t.peak;
                for (j, &bj) in b.iter().enumerate() {
                    let h = 1e-6 * x.c[0].abs();
                    let h = if bj == Basis::Level { 1e-6 * scale } else { h };
                    let eval = |sign: f64| {
                        let (y, lv) = moved(&x, level, bj, sign * h);
                        let r = match regime {
                            Regime::Closed { .. } => Regime::Closed { level: lv },
                            r => r,
                        };
                        torque(&f, s, &y, r, &out, &[], false)
                    };
                    let (p, m) = (eval(1.0), eval(-1.0));
                    let fd_mean = (p.mean - m.mean) / (2.0 * h);
                    let size = scale
                        / if bj == Basis::Level {
                            scale
                        } else {
                            x.c[0].abs()
                        };
                    assert!(
                        (fd_mean - t.d_mean[j]).abs() < 1e-5 * size,
                        "{backbone:?} {regime:?} mean/{bj:?}: {fd_mean} vs {}",
                        t.d_mean[j]
                    );
                    for (i, &k) in out.iter().enumerate() {
                        let fc = (p.cos[i] - m.cos[i]) / (2.0 * h);
                        let fs = (p.sin[i] - m.sin[i]) / (2.0 * h);
                        assert!(
                            (fc - t.d_cos[i][j]).abs() < 1e-5 * size
                                && (fs - t.d_sin[i][j]).abs() < 1e-5 * size,
                            "{backbone:?} {regime:?} k = {k} /{bj:?}: {fc} {fs} vs {} {}",
                            t.d_cos[i][j],
                            t.d_sin[i][j]
                        );
                    }
                }
                basis.truncate(ks.len() * 2);
            }
        }
    }

    #[test]
    fn ratcheting_follows_the_time_domain_element() {
        let (f, s) = friction(Backbone::Capped);
        for drift in [0.05, -0.08] {
            let x = Series {
                drift,
                ..wobbly(0.3)
            };
            let dir = drift.signum();
            let t = torque(&f, s, &x, Regime::Ratchet { dir }, &[1], &[], true);
            // the element from far beyond every earlier twist, in gross slip, two periods
            // before the compared one
            let t0 = t.points[0].tau - 4.0 * PI;
            let shift = x.eval(t0)[0] * s - dir * 100.0 * f.phi_s;
            let mut e = Element::new(f);
            e.drive(0.0, &[x.eval(t0)[0] * s - shift], 8);
            let turns = x.stationary_points(t0);
            let turns2: Vec<f64> = [0.0, 2.0 * PI, 4.0 * PI]
                .iter()
                .flat_map(|off| turns.iter().map(move |p| p.0 + off))
                .collect();
            let mut next = 0;
            let mut dir_now = dir;
            let mut worst = 0.0f64;
            for p in &t.points {
                while next < turns2.len() && turns2[next] < p.tau {
                    let phi = x.eval(turns2[next])[0] * s - shift;
                    while let Some(tg) = e.target() {
                        if (phi - tg) * dir_now >= 0.0 {
                            e.rejoin()
                        } else {
                            break;
                        }
                    }
                    e.reverse(phi);
                    dir_now = -dir_now;
                    next += 1;
                }
                let phi = x.eval(p.tau)[0] * s - shift;
                while let Some(tg) = e.target() {
                    if (phi - tg) * dir_now >= 0.0 {
                        e.rejoin()
                    } else {
                        break;
                    }
                }
                worst = worst.max((e.torque(phi) - p.torque).abs());
            }
            assert!(worst < 1e-9 * f.ms, "drift {drift}: off by {worst}");
            assert!(t.slip_share > 0.0 && t.peak <= f.ms * (1.0 + 1e-12));
        }
    }
}
