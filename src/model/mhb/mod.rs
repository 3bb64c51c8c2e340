//! Multi-harmonic balance (model docs §10): the steady periodic motion of the reduced equations
//! with every harmonic up to H, the friction torque by alternating frequency–time ([`aft`]),
//! and, with a mean engine torque, the drift of the ring and of ratcheting discs.
//!
//! Unknowns, in units of φst, per twist and per harmonic k kept: the (cos kτ, sin kτ) parts,
//! τ = ωt. With Mm = 0 the motion is half-wave symmetric and odd harmonics suffice; with Mm ≠ 0
//! every harmonic is kept, plus two mean unknowns: the ring's drift rate, and σ, which says where
//! the friction loop sits. The loop has room r = Ms − h above and below (h its half height):
//! for |σ| ≤ r it is closed and centred at the torque σ; past ±r the discs ratchet, forward or
//! backward, at a drift rate growing with |σ| − r. (The √ law has no cap: σ is its loop's
//! centre.) The means of φ1 and φ2 themselves enter nothing and are left out. A mean torque on
//! the discs below 10⁻⁹ of Ms counts as none ([`NEGLIGIBLE_MEAN_TORQUE`]): the mean equations
//! grow singular as it vanishes, and what it changes lies far below the tolerance.
//!
//! [`NEGLIGIBLE_MEAN_TORQUE`]: super::params::NEGLIGIBLE_MEAN_TORQUE
//!
//! The equations are the Galerkin projections of the reduced equations of motion (model docs
//! §2) on each harmonic kept, and their means where the mean unknowns are, divided by the
//! excitation z, so that with H = 1 they are the four steady-state equations of first-harmonic
//! balance and ‖F‖ reads the same.

pub mod aft;
pub mod extremum;
pub mod hill;
pub mod series;
pub mod solve;

use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;
use std::sync::Arc;

use super::ModelError;
use super::friction::Friction;
use super::params::{Backbone, Coupling, DamperParams, Derived};
use super::steady::{LoopPoint, Motion, SteadyState};
use aft::{Basis, Regime};
use series::Series;

/// How many harmonics: fixed, or chosen per point to a tolerance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MhbSettings {
    /// Keep exactly the harmonics up to this one; `None`: choose per point.
    pub harmonics: Option<usize>,
    /// The tolerance the choice meets (see [`solve`]).
    pub tol: f64,
    /// The most harmonics a point may use.
    pub max_harmonics: usize,
}

impl Default for MhbSettings {
    fn default() -> Self {
        MhbSettings {
            harmonics: None,
            tol: solve::DEFAULT_TOL,
            max_harmonics: 81,
        }
    }
}

impl MhbSettings {
    pub fn validate(&self) -> Result<(), ModelError> {
        if let Some(h) = self.harmonics
            && !(1..=self.max_harmonics.max(1)).contains(&h)
        {
            return Err(ModelError::Malformed(format!(
                "--harmonics {h} is outside 1..={}",
                self.max_harmonics
            )));
        }
        if !(self.tol.is_finite() && (1e-8..=0.1).contains(&self.tol)) {
            return Err(ModelError::Malformed(format!(
                "--mhb-tol {} is outside [1e-8, 0.1]",
                crate::format::short(self.tol)
            )));
        }
        Ok(())
    }
}

/// The unknowns at one harmonic order: which harmonics, and whether the mean unknowns are in.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    pub ks: Vec<usize>,
    pub mean: bool,
}

impl Layout {
    /// Harmonics up to `h`: odd ones only for a symmetric motion.
    pub fn new(h: usize, symmetric: bool) -> Layout {
        let ks = if symmetric {
            (1..=h.max(1)).step_by(2).collect()
        } else {
            (1..=h.max(1)).collect()
        };
        Layout {
            ks,
            mean: !symmetric,
        }
    }

    pub fn highest(&self) -> usize {
        self.ks.last().copied().unwrap_or(1)
    }

    pub fn dim(&self) -> usize {
        self.mean_at() + if self.mean { 2 } else { 0 }
    }

    /// Index of the (cos, sin) pair of harmonic position `i` of twist `twist` (0 or 1).
    pub fn at(&self, twist: usize, i: usize) -> usize {
        2 * (twist * self.ks.len() + i)
    }

    /// Index of the mean pair (σ, the ring's drift rate), after both twists' harmonics, where
    /// the layout has one.
    pub fn mean_at(&self) -> usize {
        4 * self.ks.len()
    }

    /// The same motion in another layout: shared harmonics copied, new ones zero.
    pub fn convert(&self, u: &DVector<f64>, to: &Layout) -> DVector<f64> {
        let mut v = DVector::zeros(to.dim());
        for (j, k) in to.ks.iter().enumerate() {
            if let Some(i) = self.ks.iter().position(|q| q == k) {
                for twist in 0..2 {
                    let (a, b) = (self.at(twist, i), to.at(twist, j));
                    v[b] = u[a];
                    v[b + 1] = u[a + 1];
                }
            }
        }
        if self.mean && to.mean {
            let (a, b) = (self.mean_at(), to.mean_at());
            v[b] = u[a];
            v[b + 1] = u[a + 1];
        }
        v
    }
}

/// The multi-harmonic system of one parameter set.
#[derive(Clone, Debug)]
pub struct Mhb {
    pub params: DamperParams,
    pub derived: Derived,
    pub friction: Friction,
    pub settings: MhbSettings,
    /// 1 for `housing`, 0 for `printed`.
    housing: f64,
    /// Mean friction torque Mm·I2/(I1 + I2 + I3) [N m].
    pub mean_torque: f64,
    /// Odd harmonics only: Mm = 0.
    pub symmetric: bool,
    /// Torque unit of σ [N m].
    sigma_unit: f64,
    /// The harmonic choice's own rules beside the tolerance (a band's trace, which only places
    /// the peaks, relaxes them: `extremum`).
    pub(super) choice: solve::HarmonicChoice,
    /// The harmonics the engine torque drives: the paper's cos ωt alone, or an engine's orders
    /// on their common base ([`Mhb::with_orders`]).
    drives: Vec<Drive>,
}

/// An order weaker than this share of the strongest is solved to the tolerance of that share of
/// the strongest, not of itself: on the engine preset under the illustrative engine's orders,
/// 500 speeds took 0.41 s against 1.14 s where each order was solved to its own tolerance, with
/// the same largest gap to the simulation at 20 speeds (0.44 %, order 6 at 1 000 rpm).
pub const WEAK_ORDER: f64 = 0.03;

/// One driven harmonic k: the excitation's part z (c cos kτ + s sin kτ).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drive {
    pub k: usize,
    pub c: f64,
    pub s: f64,
}

/// What an evaluation of the balance computes beside F.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Want {
    /// F alone.
    Residual,
    /// F and its Jacobian ∂F/∂u.
    Jacobian,
    /// F and the friction loop's points, which the state reports.
    Loop,
}

/// What the mean unknown σ means at a point: the regime and, ratcheting, the drift of φ1.
#[derive(Clone, Copy, Debug)]
struct Level {
    regime: Regime,
    drift: f64,
    /// ∂drift/∂σ, and the factor on ∂h/∂u in ∂drift/∂u (ratcheting only).
    d_sigma: f64,
    d_h: f64,
}

/// Residual F, its Jacobian, and the torque computed on the way.
#[derive(Debug)]
pub struct Evaluation {
    pub f: DVector<f64>,
    pub j: Option<DMatrix<f64>>,
    pub torque: aft::Torque,
    pub drift1: f64,
}

/// The balance's linear terms (the inertias and the oil) at one ω, written once for the
/// residual, its Jacobian, ∂F/∂ω and Hill's matrices. Each row's term is the numerator before
/// the torque and the drive are added and the whole divided by z, so that every caller sums in
/// the same order.
#[derive(Clone, Copy, Debug)]
pub(super) struct LinearTerms {
    /// ω²φst and ωφst; for ∂F/∂ω their derivatives 2ωφst and φst.
    w: f64,
    v: f64,
    housing: f64,
    /// The oil's damping on twist 1's rows and twist 2's.
    damping: [f64; 2],
    z: f64,
}

impl LinearTerms {
    /// The terms at ω [1/s].
    pub(super) fn at(mhb: &Mhb, omega: f64) -> LinearTerms {
        let s = mhb.derived.phi_st;
        mhb.linear_terms(omega * omega * s, omega * s)
    }

    /// Their derivatives in ω (ω² and ω are all they depend on).
    pub(super) fn d_omega(mhb: &Mhb, omega: f64) -> LinearTerms {
        let s = mhb.derived.phi_st;
        mhb.linear_terms(2.0 * omega * s, s)
    }

    /// The numerators of harmonic k's four rows (twist 1's cos and sin, twist 2's) at its
    /// coefficients (c1, s1, c2, s2): the inertia's −k²ω²φst and the oil's damping of the
    /// velocity v_c = k(s2 + h s1), v_s = −k(c2 + h c1).
    pub(super) fn rows(&self, k: f64, [c1, s1, c2, s2]: [f64; 4]) -> [f64; 4] {
        let (w, v, hh) = (self.w, self.v, self.housing);
        let [p1, n] = self.damping;
        let vc = k * (s2 + hh * s1);
        let vs = -k * (c2 + hh * c1);
        [
            -w * k * k * c1 + p1 * v * vc,
            -w * k * k * s1 + p1 * v * vs,
            -w * k * k * c2 + n * v * vc,
            -w * k * k * s2 + n * v * vs,
        ]
    }

    /// The numerators of the two mean rows at the mean velocity `vm` of the oil's shear.
    pub(super) fn mean_rows(&self, vm: f64) -> [f64; 2] {
        let [p1, n] = self.damping;
        [p1 * self.v * vm, n * self.v * vm]
    }

    /// Adds harmonic k's linear terms, divided by z, to the Jacobian `j`, whose rows and
    /// columns of twist 1's cos part sit at `a` and twist 2's at `b` (each sin one past).
    pub(super) fn add_to(&self, j: &mut DMatrix<f64>, k: f64, a: usize, b: usize) {
        let (w, v, hh, z) = (self.w, self.v, self.housing, self.z);
        for (r, damp) in [(a, self.damping[0]), (b, self.damping[1])] {
            j[(r, r)] -= w * k * k / z;
            j[(r + 1, r + 1)] -= w * k * k / z;
            j[(r, b + 1)] += damp * v * k / z;
            j[(r + 1, b)] -= damp * v * k / z;
            j[(r, a + 1)] += damp * v * k * hh / z;
            j[(r + 1, a)] -= damp * v * k * hh / z;
        }
    }
}

impl Mhb {
    pub fn new(params: &DamperParams, settings: MhbSettings) -> Result<Mhb, ModelError> {
        settings.validate()?;
        let derived = params.derived()?;
        let friction = Friction::of(params, &derived);
        let mean_torque = params.mean_disc_torque(derived.ms);
        Ok(Mhb {
            params: *params,
            derived,
            friction,
            settings,
            housing: if params.coupling == Coupling::Housing {
                1.0
            } else {
                0.0
            },
            mean_torque,
            symmetric: mean_torque == 0.0,
            sigma_unit: match params.backbone {
                Backbone::Capped => derived.ms,
                Backbone::Microslip => params.m0,
            },
            choice: solve::HarmonicChoice::ANSWER,
            drives: vec![Drive {
                k: 1,
                c: 1.0,
                s: 0.0,
            }],
        })
    }

    /// The system under an engine's orders, its ω the orders' base ν times the crank's angular
    /// speed: order N_j, of amplitude r_j M0 and phase ψ_j, drives harmonic N_j/ν with
    /// r_j cos(kτ + ψ_j). Where every driven harmonic is odd and there is no mean torque the
    /// motion is half-wave symmetric; otherwise every harmonic and the mean unknowns are kept.
    /// Layouts always reach the highest driven harmonic.
    pub fn with_orders(
        params: &DamperParams,
        settings: MhbSettings,
        orders: &crate::model::engine::Orders,
    ) -> Result<(Mhb, f64), ModelError> {
        let (base, ks) = orders.base()?;
        let mut mhb = Mhb::new(params, settings)?;
        mhb.drives = ks
            .into_iter()
            .map(|k| Drive { k, c: 0.0, s: 0.0 })
            .collect();
        mhb.set_amplitudes(orders);
        mhb.symmetric &= mhb.drives.iter().all(|d| d.k % 2 == 1);
        if mhb.highest_drive() > mhb.settings.max_harmonics {
            return Err(ModelError::Malformed(format!(
                "the orders drive harmonic {} of their base order {}, beyond the {} harmonics \
                 allowed",
                mhb.highest_drive(),
                crate::format::short(base),
                mhb.settings.max_harmonics
            )));
        }
        Ok((mhb, base))
    }

    /// Drives each harmonic with its order's amplitude and phase, `orders` being those the
    /// system was made with ([`Mhb::with_orders`]), in their order: their amplitudes (a table's
    /// largest where an amplitude changes with speed; [`Orders::at_speed`] gives them at one
    /// speed) may differ, the harmonics and the symmetry stay.
    ///
    /// [`Orders::at_speed`]: crate::model::engine::Orders::at_speed
    pub fn set_amplitudes(&mut self, orders: &crate::model::engine::Orders) {
        for (d, o) in self.drives.iter_mut().zip(orders.as_slice()) {
            d.c = o.amplitude * o.phase.cos();
            d.s = -o.amplitude * o.phase.sin();
        }
    }

    pub fn drives(&self) -> &[Drive] {
        &self.drives
    }

    /// The most strongly driven harmonic (the first of them where several drive alike).
    pub fn dominant_drive(&self) -> usize {
        self.drives
            .iter()
            .fold((1, -1.0), |(k, r), d| {
                let a = d.c.hypot(d.s);
                if a > r { (d.k, a) } else { (k, r) }
            })
            .0
    }

    /// The highest driven harmonic: the fewest harmonics a layout holds.
    pub fn highest_drive(&self) -> usize {
        self.drives.iter().map(|d| d.k).max().unwrap_or(1)
    }

    /// The amplitude of `twist` (0: φ1, 1: φ2, over φst) every relative tolerance of the harmonic
    /// choice is taken against: the first harmonic's under the paper's excitation; under several
    /// orders the weakest driven harmonic's, so that each order is solved to the tolerance of
    /// itself, but at least [`WEAK_ORDER`] of the strongest's.
    pub fn driven_amplitude(&self, s: &solve::Solution, twist: usize) -> f64 {
        let (lo, hi) = self
            .drives
            .iter()
            .filter(|d| d.c != 0.0 || d.s != 0.0)
            .filter_map(|d| s.lay.ks.iter().position(|&k| k == d.k))
            .map(|i| {
                let a = s.lay.at(twist, i);
                s.u[a].hypot(s.u[a + 1])
            })
            .fold((f64::INFINITY, 0.0f64), |(lo, hi), a| {
                (lo.min(a), hi.max(a))
            });
        lo.max(WEAK_ORDER * hi).min(f64::MAX)
    }

    pub fn layout(&self, h: usize) -> Layout {
        Layout::new(h.max(self.highest_drive()), self.symmetric)
    }

    /// φ1/φst as a series (no drift).
    fn x1(&self, lay: &Layout, u: &DVector<f64>) -> Series {
        let n = lay.ks.len();
        Series {
            ks: lay.ks.clone(),
            c: (0..n).map(|i| u[lay.at(0, i)]).collect(),
            s: (0..n).map(|i| u[lay.at(0, i) + 1]).collect(),
            drift: 0.0,
        }
    }

    /// The regime and the drift of φ1 that σ stands for, given the loop's half height h.
    fn level(&self, sigma: f64, h: f64) -> Level {
        let t = self.sigma_unit;
        let torque = sigma * t;
        let closed = Level {
            regime: Regime::Closed { level: torque },
            drift: 0.0,
            d_sigma: 0.0,
            d_h: 0.0,
        };
        if self.friction.backbone != Backbone::Capped {
            return closed;
        }
        let room = (self.friction.ms - h) / t;
        if sigma > room {
            Level {
                regime: Regime::Ratchet { dir: 1.0 },
                drift: sigma - room,
                d_sigma: 1.0,
                d_h: 1.0 / t,
            }
        } else if sigma < -room {
            Level {
                regime: Regime::Ratchet { dir: -1.0 },
                drift: sigma + room,
                d_sigma: 1.0,
                d_h: -1.0 / t,
            }
        } else {
            closed
        }
    }

    /// F, with what `want` asks for beside it, at ω for unknowns `u` in layout `lay`.
    pub fn evaluate(&self, lay: &Layout, u: &DVector<f64>, omega: f64, want: Want) -> Evaluation {
        let (jacobian, points) = (want == Want::Jacobian, want == Want::Loop);
        let d = &self.derived;
        let nk = lay.ks.len();
        let dim = lay.dim();
        let (s, z, hh) = (d.phi_st, d.z, self.housing);
        let v = omega * s;
        let mut x1 = self.x1(lay, u);
        let (sigma, d2) = if lay.mean {
            (u[lay.mean_at()], u[lay.mean_at() + 1])
        } else {
            (0.0, 0.0)
        };
        let mut basis: Vec<Basis> = lay
            .ks
            .iter()
            .flat_map(|&k| [Basis::Cos(k), Basis::Sin(k)])
            .collect();
        let level = if lay.mean {
            let (h, ..) = aft::half_height(&self.friction, s, &x1, &[]);
            self.level(sigma, h)
        } else {
            self.level(0.0, 0.0)
        };
        x1.drift = level.drift;
        if lay.mean {
            basis.push(match level.regime {
                Regime::Closed { .. } => Basis::Level,
                Regime::Ratchet { .. } => Basis::Drift,
            });
        }
        let t = aft::torque(
            &self.friction,
            s,
            &x1,
            level.regime,
            &lay.ks,
            if jacobian { &basis } else { &[] },
            points,
        );
        let d1 = level.drift;
        let lin = LinearTerms::at(self, omega);
        let mut f = DVector::zeros(dim);
        for (i, &k) in lay.ks.iter().enumerate() {
            let (a1, b1) = (lay.at(0, i), lay.at(1, i));
            let [r1, r2, r3, r4] = lin.rows(k as f64, [u[a1], u[a1 + 1], u[b1], u[b1 + 1]]);
            let (mc, ms) = (t.cos[i], t.sin[i]);
            let (fc, fs) = self
                .drives
                .iter()
                .find(|d| d.k == k)
                .map_or((0.0, 0.0), |d| (d.c * z, d.s * z));
            f[a1] = (r1 + mc / d.iz - fc) / z;
            f[a1 + 1] = (r2 + ms / d.iz - fs) / z;
            f[b1] = (r3 - mc / self.params.i2) / z;
            f[b1 + 1] = (r4 - ms / self.params.i2) / z;
        }
        if lay.mean {
            let [r1, r2] = lin.mean_rows(d2 + hh * d1);
            let m = lay.mean_at();
            f[m] = (r1 + t.mean / d.iz - d.b) / z;
            f[m + 1] = (r2 - t.mean / self.params.i2) / z;
        }
        let j = jacobian.then(|| {
            let mut j = DMatrix::zeros(dim, dim);
            for (i, &k) in lay.ks.iter().enumerate() {
                lin.add_to(&mut j, k as f64, lay.at(0, i), lay.at(1, i));
            }
            // the torque's parts: through x1's coefficients and σ
            let nb = basis.len();
            let nx = 2 * nk;
            for (i, _) in lay.ks.iter().enumerate() {
                let (a1, b1) = (lay.at(0, i), lay.at(1, i));
                for col in 0..nb {
                    let (dc, ds) = (t.d_cos[i][col], t.d_sin[i][col]);
                    let target = if col < nx { col } else { lay.mean_at() };
                    let scale = if col < nx {
                        1.0
                    } else if level.d_sigma != 0.0 {
                        level.d_sigma
                    } else {
                        self.sigma_unit
                    };
                    j[(a1, target)] += scale * dc / (d.iz * z);
                    j[(a1 + 1, target)] += scale * ds / (d.iz * z);
                    j[(b1, target)] -= scale * dc / (self.params.i2 * z);
                    j[(b1 + 1, target)] -= scale * ds / (self.params.i2 * z);
                }
            }
            if lay.mean {
                let (r1, r2) = (lay.mean_at(), lay.mean_at() + 1);
                for col in 0..nb {
                    let target = if col < nx { col } else { r1 };
                    let scale = if col < nx {
                        1.0
                    } else if level.d_sigma != 0.0 {
                        level.d_sigma
                    } else {
                        self.sigma_unit
                    };
                    j[(r1, target)] += scale * t.d_mean[col] / (d.iz * z);
                    j[(r2, target)] -= scale * t.d_mean[col] / (self.params.i2 * z);
                }
                j[(r1, r2)] += d.p1 * v / z;
                j[(r2, r2)] += d.n * v / z;
                if level.d_sigma != 0.0 {
                    // ratcheting: the drift moves with σ and with the loop's height
                    j[(r1, r1)] += d.p1 * v * hh * level.d_sigma / z;
                    j[(r2, r1)] += d.n * v * hh * level.d_sigma / z;
                    let (_, dh, ..) = aft::half_height(&self.friction, s, &x1, &basis[..nx]);
                    let drift_col = nx; // Basis::Drift
                    for (col, &dhc) in dh.iter().enumerate() {
                        let dd = level.d_h * dhc;
                        if dd == 0.0 {
                            continue;
                        }
                        // through the torque
                        for (i, _) in lay.ks.iter().enumerate() {
                            let (a1, b1) = (lay.at(0, i), lay.at(1, i));
                            let (dc, ds) = (t.d_cos[i][drift_col], t.d_sin[i][drift_col]);
                            j[(a1, col)] += dd * dc / (d.iz * z);
                            j[(a1 + 1, col)] += dd * ds / (d.iz * z);
                            j[(b1, col)] -= dd * dc / (self.params.i2 * z);
                            j[(b1 + 1, col)] -= dd * ds / (self.params.i2 * z);
                        }
                        j[(r1, col)] += dd * (t.d_mean[drift_col] / d.iz + d.p1 * v * hh) / z;
                        j[(r2, col)] +=
                            dd * (-t.d_mean[drift_col] / self.params.i2 + d.n * v * hh) / z;
                    }
                }
            }
            j
        });
        Evaluation {
            f,
            j,
            torque: t,
            drift1: d1,
        }
    }

    fn linear_terms(&self, w: f64, v: f64) -> LinearTerms {
        LinearTerms {
            w,
            v,
            housing: self.housing,
            damping: [self.derived.p1, self.derived.n],
            z: self.derived.z,
        }
    }

    /// ∂F/∂ω at `u`: only the linear parts depend on ω (the torque is a function of τ).
    pub fn d_omega(&self, lay: &Layout, u: &DVector<f64>, omega: f64) -> DVector<f64> {
        let z = self.derived.z;
        let lin = LinearTerms::d_omega(self, omega);
        let mut f = DVector::zeros(lay.dim());
        for (i, &k) in lay.ks.iter().enumerate() {
            let (a1, b1) = (lay.at(0, i), lay.at(1, i));
            let rows = lin.rows(k as f64, [u[a1], u[a1 + 1], u[b1], u[b1 + 1]]);
            for (r, row) in [a1, a1 + 1, b1, b1 + 1].into_iter().zip(rows) {
                f[r] = row / z;
            }
        }
        if lay.mean {
            let m = lay.mean_at();
            let drift1 = self.evaluate(lay, u, omega, Want::Residual).drift1;
            let [r1, r2] = lin.mean_rows(u[m + 1] + self.housing * drift1);
            f[m] = r1 / z;
            f[m + 1] = r2 / z;
        }
        f
    }

    /// The regime and drift of φ1 at a solution, and its φ1 series: what Hill's method
    /// linearises about.
    pub fn motion_of(&self, lay: &Layout, u: &DVector<f64>) -> (Series, Regime) {
        let mut x1 = self.x1(lay, u);
        if !lay.mean {
            return (x1, Regime::Closed { level: 0.0 });
        }
        let (h, ..) = aft::half_height(&self.friction, self.derived.phi_st, &x1, &[]);
        let level = self.level(u[lay.mean_at()], h);
        x1.drift = level.drift;
        (x1, level.regime)
    }

    pub fn housing(&self) -> f64 {
        self.housing
    }

    /// A first-harmonic solution (of [`super::harmonic::Hb`]'s unknowns, the same scaling) in
    /// layout `lay`, with the mean unknowns set where the loop would sit closed.
    pub fn from_first_harmonic(&self, u4: &[f64; 4], lay: &Layout, omega: f64) -> DVector<f64> {
        let mut u = DVector::zeros(lay.dim());
        // Hb: φ1 = φst (a cos ωt + b sin ωt), φ2 = φst (c cos ωt + d sin ωt)
        u[lay.at(0, 0)] = u4[0];
        u[lay.at(0, 0) + 1] = u4[1];
        u[lay.at(1, 0)] = u4[2];
        u[lay.at(1, 0) + 1] = u4[3];
        self.set_mean(lay, &mut u, omega, u4[0].hypot(u4[1]));
        u
    }

    /// Sets the mean unknowns of `u` (where `lay` has them) to where the loop of its motion
    /// would sit closed, or, where it cannot, ratchet at a drift a tenth of `amplitude`.
    pub fn set_mean(&self, lay: &Layout, u: &mut DVector<f64>, omega: f64, amplitude: f64) {
        if !lay.mean {
            return;
        }
        let closed = self.mean_torque / self.sigma_unit;
        let (h, ..) = aft::half_height(&self.friction, self.derived.phi_st, &self.x1(lay, u), &[]);
        let room = (self.friction.ms - h) / self.sigma_unit;
        let sigma = if self.friction.backbone == Backbone::Capped && closed.abs() > room {
            // a loop that cannot sit closed ratchets: start at a drift a tenth of the
            // oscillation's velocity, so that the motion still turns (at a drift past it the
            // torque would be Ms all period, and its derivatives nothing)
            closed.signum() * (room + 0.1 * amplitude)
        } else {
            closed
        };
        u[lay.mean_at()] = sigma;
        let d1 = self.level(sigma, h).drift;
        u[lay.mean_at() + 1] = self.ring_drift(d1, omega);
    }

    /// The ring's drift rate (φ2/φst per radian of ωt) at which the oil carries the mean
    /// friction torque, for a drift `d1` of φ1: n ω φst (d2 + h d1) = M̄/I2.
    fn ring_drift(&self, d1: f64, omega: f64) -> f64 {
        let d = &self.derived;
        self.mean_torque / (self.params.i2 * d.n.max(f64::MIN_POSITIVE) * omega * d.phi_st)
            - self.housing * d1
    }

    /// The steady state of a converged solution, with its readouts and the whole motion.
    pub fn state(&self, lay: &Layout, u: &DVector<f64>, omega: f64, residual: f64) -> SteadyState {
        let e = self.evaluate(lay, u, omega, Want::Loop);
        self.state_with(lay, u, omega, residual, &e)
    }

    /// `state` from an evaluation at `u` that carries the loop's points.
    pub fn state_with(
        &self,
        lay: &Layout,
        u: &DVector<f64>,
        omega: f64,
        residual: f64,
        e: &Evaluation,
    ) -> SteadyState {
        let d = &self.derived;
        let s = d.phi_st;
        let kmax = lay.highest();
        let mut phi1 = vec![[0.0; 2]; kmax + 1];
        let mut phi2 = vec![[0.0; 2]; kmax + 1];
        for (i, &k) in lay.ks.iter().enumerate() {
            let (a, b) = (lay.at(0, i), lay.at(1, i));
            phi1[k] = [u[a], u[a + 1]];
            phi2[k] = [u[b], u[b + 1]];
        }
        let drift2 = if lay.mean { u[lay.mean_at() + 1] } else { 0.0 };
        let (c1, s1) = (phi1[1][0], phi1[1][1]);
        let (c2, s2) = (phi2[1][0], phi2[1][1]);
        let phase1 = s1.atan2(c1);
        let wrap = |a: f64| {
            let r = (a + PI).rem_euclid(2.0 * PI) - PI;
            if r <= -PI { r + 2.0 * PI } else { r }
        };
        let phase2 = wrap(s2.atan2(c2) - phase1);
        let (amp1, amp2) = (s * c1.hypot(s1), s * c2.hypot(s2));
        let mut st = SteadyState::new(
            &self.params,
            d,
            &self.friction,
            omega,
            [amp1, amp2],
            [phase1, phase2],
        );
        let t = &e.torque;
        st.torque_amplitude = t.peak;
        st.within_microslip = t.peak < d.ms;
        st.gross_slip_share = t.slip_share;
        st.energy_discs = t.work;
        st.energy_oil = self.oil_work(&phi1, &phi2, e.drift1, drift2, omega);
        let to_power = omega / (2.0 * PI);
        st.heat_discs = st.energy_discs * to_power;
        st.heat_oil = st.energy_oil * to_power;
        st.residual = residual;
        st.motion = Some(Arc::new(Motion {
            harmonics: kmax,
            phi1,
            phi2,
            drift1: e.drift1,
            drift2,
            loop_points: {
                let mut pts: Vec<_> = t
                    .points
                    .iter()
                    .map(|p| LoopPoint {
                        tau: p.tau.rem_euclid(2.0 * PI),
                        ..*p
                    })
                    .collect();
                pts.sort_by(|a, b| a.tau.total_cmp(&b.tau));
                pts
            },
        }));
        st
    }

    /// Work done on the oil over a period [J], by Parseval on the velocities (model docs §4a).
    fn oil_work(&self, p1: &[[f64; 2]], p2: &[[f64; 2]], d1: f64, d2: f64, omega: f64) -> f64 {
        let s = self.derived.phi_st;
        let c = self.params.c;
        // ∫ φa′ φb′ dt over a period = ω φst² [π Σ k² (ca cb + sa sb) + 2π da db]
        let dot =
            |a: &dyn Fn(usize) -> [f64; 2], b: &dyn Fn(usize) -> [f64; 2], da: f64, db: f64| {
                let mut sum = 0.0;
                for k in 1..p1.len() {
                    let (x, y) = (a(k), b(k));
                    sum += (k * k) as f64 * (x[0] * y[0] + x[1] * y[1]);
                }
                omega * s * s * (PI * sum + 2.0 * PI * da * db)
            };
        let v2 = |k: usize| p2[k];
        let both = |k: usize| [p1[k][0] + p2[k][0], p1[k][1] + p2[k][1]];
        match self.params.coupling {
            Coupling::Printed => c * dot(&v2, &both, d2, d1 + d2),
            Coupling::Housing => c * dot(&both, &both, d1 + d2, d1 + d2),
        }
    }
}
