//! General first-harmonic balance for either coupling and backbone (model docs §4, §8).
//!
//! Unknowns are the Cartesian parts of both twists in the frame of the excitation, scaled by φst:
//! φ1 = φst (a cos ωt + b sin ωt), φ2 = φst (c cos ωt + d sin ωt). Averaging the reduced equations
//! (van der Pol form of the slow flow 3.6) gives
//!
//! ```text
//!     a' = −Q1s/2ω   b' = Q1c/2ω   c' = −Q2s/2ω   d' = Q2c/2ω,
//! ```
//!
//! with Qᵢ = φᵢ'' + ω²φᵢ from the equations of motion, split into cos ωt and sin ωt parts. Its
//! fixed points are the four steady-state equations and its Jacobian there decides stability,
//! so one function serves Newton, continuation and the stability test. The slow flow is the
//! paper's (A1, ϕ1, A2, ϕ2) system in other coordinates: the eigenvalues are the same.

use nalgebra::{Complex, DMatrix, DVector, Matrix4, Vector4};

use super::ModelError;
use super::friction::Friction;
use super::grid::{GammaGrid, Point};
use super::params::{Coupling, DamperParams, Derived};
use super::steady::SteadyState;
use crate::numerics::continuation::{self, Linear, Residual};

/// The harmonic-balance system of one parameter set.
#[derive(Clone, Copy, Debug)]
pub struct Hb {
    pub params: DamperParams,
    pub derived: Derived,
    pub friction: Friction,
    /// 1 for `housing` (the oil sees φ1' + φ2'), 0 for `printed` (φ2' only).
    housing: f64,
}

/// Residual, Jacobian in the unknowns and derivative in ω, at one point.
pub struct Linearisation {
    pub f: Vector4<f64>,
    pub j: Matrix4<f64>,
    pub df_domega: Vector4<f64>,
}

impl Hb {
    pub fn new(params: &DamperParams) -> Result<Hb, ModelError> {
        let derived = params.derived()?;
        Ok(Hb {
            params: *params,
            derived,
            friction: Friction::of(params, &derived),
            housing: match params.coupling {
                Coupling::Printed => 0.0,
                Coupling::Housing => 1.0,
            },
        })
    }

    /// The four steady-state equations (divided by z), their Jacobian and ω-derivative.
    pub fn linearise(&self, u: &Vector4<f64>, omega: f64) -> Linearisation {
        let d = &self.derived;
        let (a, b, c, dd) = (u[0], u[1], u[2], u[3]);
        let s = d.phi_st;
        let hh = self.housing;
        let (p1, n, iz, i2) = (d.p1, d.n, d.iz, self.params.i2);
        let rho = (a * a + b * b).sqrt().max(1e-300);
        let amp1 = s * rho;
        let ((cm, sm), (dcm, dsm)) = self.friction.describing_with_derivative(amp1);
        // M's first harmonic in the ωt frame: Mc = Gc a − Gs b, Ms = Gc b + Gs a
        let (gc, gs) = (cm / rho, sm / rho);
        let (gc_r, gs_r) = ((dcm * s - gc) / rho, (dsm * s - gs) / rho);
        let mc = gc * a - gs * b;
        let ms = gc * b + gs * a;
        let kc = gc_r * a - gs_r * b;
        let ks = gc_r * b + gs_r * a;
        let (ra, rb) = (a / rho, b / rho);
        let mc_a = gc + kc * ra;
        let mc_b = -gs + kc * rb;
        let ms_a = gs + ks * ra;
        let ms_b = gc + ks * rb;
        let w2 = omega * omega;
        let vc = omega * s * (dd + hh * b);
        let vs = -omega * s * (c + hh * a);
        let q1c = w2 * s * a + d.z - p1 * vc - mc / iz;
        let q1s = w2 * s * b - p1 * vs - ms / iz;
        let q2c = w2 * s * c - n * vc + mc / i2;
        let q2s = w2 * s * dd - n * vs + ms / i2;
        let ws = w2 * s;
        let (pw, nw) = (p1 * omega * s, n * omega * s);
        // rows: ∂Q/∂(a, b, c, d)
        let q1c_row = [ws - mc_a / iz, -pw * hh - mc_b / iz, 0.0, -pw];
        let q1s_row = [pw * hh - ms_a / iz, ws - ms_b / iz, pw, 0.0];
        let q2c_row = [mc_a / i2, -nw * hh + mc_b / i2, ws, -nw];
        let q2s_row = [nw * hh + ms_a / i2, ms_b / i2, nw, ws];
        let dq1c = 2.0 * omega * s * a - p1 * s * (dd + hh * b);
        let dq1s = 2.0 * omega * s * b + p1 * s * (c + hh * a);
        let dq2c = 2.0 * omega * s * c - n * s * (dd + hh * b);
        let dq2s = 2.0 * omega * s * dd + n * s * (c + hh * a);
        let inv_z = 1.0 / d.z;
        let row = |r: [f64; 4], sign: f64| r.map(|v| sign * v * inv_z);
        let rows = [
            row(q1s_row, -1.0),
            row(q1c_row, 1.0),
            row(q2s_row, -1.0),
            row(q2c_row, 1.0),
        ];
        Linearisation {
            f: Vector4::new(-q1s, q1c, -q2s, q2c) * inv_z,
            j: Matrix4::from_fn(|i, k| rows[i][k]),
            df_domega: Vector4::new(-dq1s, dq1c, -dq2s, dq2c) * inv_z,
        }
    }

    /// Newton at fixed ω from `u` (see [`continuation::newton`]).
    pub fn newton(&self, u: Vector4<f64>, omega: f64) -> Result<Solved4, String> {
        let s = continuation::newton(self, dvec(&u), omega / self.derived.omega0, 50)
            .map_err(|e| e.to_string())?;
        Ok(Solved4 {
            u: vec4(&s.u),
            residual: s.residual,
        })
    }

    /// Eigenvalues of the slow flow's Jacobian at `u` [1/s]: u' = z F/(2ω φst) there; `None`
    /// where the Jacobian is not finite or the QR iteration does not settle within its budget.
    pub fn eigenvalues(&self, u: &Vector4<f64>, omega: f64) -> Option<Vector4<Complex<f64>>> {
        let lin = self.linearise(u, omega);
        let scale = self.derived.z / (2.0 * omega * self.derived.phi_st);
        let m = lin.j * scale;
        if !m.iter().all(|v| v.is_finite()) {
            return None;
        }
        let e =
            crate::numerics::eigen::eigenvalues(&DMatrix::from_iterator(4, 4, m.iter().copied()))?;
        Some(Vector4::from_iterator(e))
    }

    /// Stability from the eigenvalues of the slow flow's Jacobian; `None` where
    /// the largest real part is indistinguishable from zero.
    pub fn stability(&self, u: &Vector4<f64>, omega: f64) -> Option<bool> {
        let eig = self.eigenvalues(u, omega)?;
        let scale = eig.iter().map(|e| e.norm()).fold(0.0, f64::max);
        let max_re = eig.iter().map(|e| e.re).fold(f64::NEG_INFINITY, f64::max);
        if !(scale.is_finite() && max_re.is_finite()) {
            return None;
        }
        if max_re < -1e-9 * scale {
            Some(true)
        } else if max_re > 1e-9 * scale {
            Some(false)
        } else {
            None
        }
    }

    /// The state of a converged solve, with its residual.
    pub fn state_solved(&self, s: &Solved4, omega: f64) -> SteadyState {
        let mut st = self.state(&s.u, omega);
        st.residual = s.residual;
        st
    }

    /// The amplitudes and phases of a solution vector, with readouts and stability.
    pub fn state(&self, u: &Vector4<f64>, omega: f64) -> SteadyState {
        let s = self.derived.phi_st;
        let (a, b, c, d) = (u[0] * s, u[1] * s, u[2] * s, u[3] * s);
        let amp1 = (a * a + b * b).sqrt();
        let phase1 = b.atan2(a);
        let (c1, s1) = (phase1.cos(), phase1.sin());
        let x = c * c1 + d * s1;
        let y = -c * s1 + d * c1;
        let mut st = SteadyState::new(
            &self.params,
            &self.derived,
            &self.friction,
            omega,
            [amp1, x.hypot(y)],
            [phase1, y.atan2(x)],
        );
        st.stable = self.stability(u, omega);
        st
    }

    /// The scaled unknowns of a steady state.
    pub fn vector_of(&self, s: &SteadyState) -> Vector4<f64> {
        let (x, y) = (s.amp2 * s.phase2.cos(), s.amp2 * s.phase2.sin());
        self.vector_from(s.amp1, s.phase1, x, y)
    }

    /// The scaled unknowns of a state given by A1, ϕ1 and φ2's parts (X, Y) in φ1's frame.
    fn vector_from(&self, amp1: f64, phase1: f64, x: f64, y: f64) -> Vector4<f64> {
        let (c1, s1) = (phase1.cos(), phase1.sin());
        Vector4::new(amp1 * c1, amp1 * s1, x * c1 - y * s1, x * s1 + y * c1) / self.derived.phi_st
    }

    /// With A1 given, the ring's equations are linear in φ2's parts (X, Y) and the disc's two
    /// give z cos ϕ1 = U, z sin ϕ1 = V, each the sum of a part linear in A1 (inertia and, for
    /// `housing`, the oil) and a part linear in the describing function (Cm, Sm): returns
    /// (U, V) and (X, Y).
    fn reduced_parts(&self, amp1: f64, (cm, sm): (f64, f64), omega: f64) -> ([f64; 2], [f64; 2]) {
        let d = &self.derived;
        let i2 = self.params.i2;
        let w2 = omega * omega;
        let nw = d.n * omega;
        let r1 = -cm / i2;
        let r2 = -sm / i2 - nw * self.housing * amp1;
        let det = w2 * w2 + nw * nw;
        let x = (w2 * r1 + nw * r2) / det;
        let y = (w2 * r2 - nw * r1) / det;
        let u = -w2 * amp1 + d.p1 * omega * y + cm / d.iz;
        let v = d.p1 * omega * (x + self.housing * amp1) - sm / d.iz;
        ([u, v], [x, y])
    }

    /// |(U, V)|/z − 1 (its sign says whether A1 is below or above a solution), ϕ1, X, Y.
    pub fn reduced(&self, amp1: f64, omega: f64) -> (f64, f64, f64, f64) {
        let ([u, v], [x, y]) = self.reduced_parts(amp1, self.friction.describing(amp1), omega);
        (u.hypot(v) / self.derived.z - 1.0, v.atan2(u), x, y)
    }

    /// The A1 range outside which the reduced equation has no root at ω. |(U, V)| lies within
    /// L·A1 ± G·b(A1), where L·A1 is the part linear in A1, G bounds the map from (Cm, Sm) to
    /// (U, V), and b bounds |(Cm, Sm)|: √5 κ√A1 for the √ law, and 2Ms past φs with the cap (a
    /// torque bounded by Ms has a first harmonic of at most 2Ms). A root needs |(U, V)| = z.
    pub fn bracket(&self, omega: f64) -> (f64, f64) {
        let part = |a: f64, cs: (f64, f64)| {
            let ([u, v], _) = self.reduced_parts(a, cs, omega);
            u.hypot(v)
        };
        let lin = part(1.0, (0.0, 0.0));
        let (gc, gs) = (part(0.0, (1.0, 0.0)), part(0.0, (0.0, 1.0)));
        let g = gc.hypot(gs);
        let z = self.derived.z;
        let c = g * 5f64.sqrt() * self.friction.kappa;
        let capped = self.friction.backbone == super::params::Backbone::Capped;
        let extra = if capped {
            2.0 * g * self.friction.ms
        } else {
            0.0
        };
        // L t² ± c t = z ∓ extra in t = √A1
        let t_lo = 2.0 * z / (c + (c * c + 4.0 * lin * z).sqrt());
        let zz = z + extra;
        let t_hi = (c + (c * c + 4.0 * lin * zz).sqrt()) / (2.0 * lin);
        let mut lo = t_lo * t_lo;
        if capped {
            // below φs the capped loop is the √ law's
            lo = lo.min(self.friction.phi_s);
        }
        (lo, t_hi * t_hi)
    }

    /// Every solution at ω found by scanning the reduced scalar equation in A1 (20 points a
    /// decade over the range where roots can lie, see `bracket`) and refining each sign change;
    /// the start of continuation.
    pub fn scan(&self, omega: f64) -> Vec<Vector4<f64>> {
        self.scan_solved(omega).into_iter().map(|s| s.u).collect()
    }

    /// [`Hb::scan`] with each solution's residual.
    pub fn scan_solved(&self, omega: f64) -> Vec<Solved4> {
        let (lo, hi) = self.bracket(omega);
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi >= lo) {
            return Vec::new();
        }
        // a little outside the bracket, so roots at its ends change sign inside the scan
        let (l0, l1) = ((lo / 2.0).ln(), (hi * 2.0).ln());
        let n = ((l1 - l0) / 10f64.ln() * 20.0).ceil().clamp(20.0, 20_000.0) as usize;
        let at = |i: usize| (l0 + (l1 - l0) * i as f64 / n as f64).exp();
        let mut out = Vec::new();
        let mut prev = (at(0), self.reduced(at(0), omega).0);
        for i in 1..=n {
            let x = at(i);
            let h = self.reduced(x, omega).0;
            if h.is_finite() && prev.1.is_finite() && (h > 0.0) != (prev.1 > 0.0) {
                let (mut lo, mut hi) = (prev.0, x);
                let rising = h > 0.0;
                for _ in 0..200 {
                    let mid = (lo * hi).sqrt();
                    if (self.reduced(mid, omega).0 > 0.0) == rising {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                    if hi / lo - 1.0 < 1e-14 {
                        break;
                    }
                }
                let amp1 = (lo * hi).sqrt();
                let (_, phase1, x2, y2) = self.reduced(amp1, omega);
                let guess = self.vector_from(amp1, phase1, x2, y2);
                if let Ok(s) = self.newton(guess, omega) {
                    out.push(s);
                }
            }
            prev = (x, h);
        }
        out
    }
}

/// A converged first-harmonic solution and its residual ‖F‖ (F scaled by z).
#[derive(Clone, Copy, Debug)]
pub struct Solved4 {
    pub u: Vector4<f64>,
    pub residual: f64,
}

fn dvec(u: &Vector4<f64>) -> DVector<f64> {
    DVector::from_column_slice(u.as_slice())
}

fn vec4(u: &DVector<f64>) -> Vector4<f64> {
    Vector4::new(u[0], u[1], u[2], u[3])
}

impl Residual for Hb {
    type Error = ModelError;
    fn dim(&self) -> usize {
        4
    }

    fn linearise(&self, u: &DVector<f64>, gamma: f64) -> Linear {
        let omega0 = self.derived.omega0;
        let l = Hb::linearise(self, &vec4(u), gamma * omega0);
        Linear {
            f: dvec(&l.f),
            j: DMatrix::from_column_slice(4, 4, l.j.as_slice()),
            df_dgamma: dvec(&(l.df_domega * omega0)),
        }
    }

    fn starts(&self, gamma: f64) -> Result<Vec<DVector<f64>>, ModelError> {
        Ok(self
            .scan(gamma * self.derived.omega0)
            .iter()
            .map(dvec)
            .collect())
    }
}

/// A harmonic-balance sweep: continuation in γ from the solutions at the low end, every branch
/// it meets read off at the grid's γ values and polished there by Newton.
pub fn sweep(hb: &Hb, grid: &GammaGrid) -> Result<Vec<Point>, ModelError> {
    let segments = hb.trace(grid.min, grid.max)?;
    Ok(grid
        .values()
        .iter()
        .map(|&g| hb.polish(g, segments.guesses(g)))
        .collect())
}

impl Hb {
    /// Continuation over [γa, γb], indexed for reading off.
    pub fn trace(&self, g_min: f64, g_max: f64) -> Result<continuation::Segments, ModelError> {
        let opts = continuation::Options::default();
        let trace =
            continuation::trace_past_stalls(self, g_min, g_max, &opts).ok_or_else(|| {
                ModelError::NoSolution(format!(
                    "no steady state was found at γ = {g_min} to start from"
                ))
            })?;
        Ok(continuation::Segments::new(trace))
    }

    /// Every distinct solution Newton reaches at γ from `guesses`, sorted by A1; where none,
    /// the point says why.
    pub fn polish(&self, gamma: f64, guesses: Vec<DVector<f64>>) -> Point {
        let omega = gamma * self.derived.omega0;
        let mut found: Vec<Solved4> = Vec::new();
        let mut failure = None;
        for g in guesses {
            match self.newton(vec4(&g), omega) {
                Ok(s) => {
                    if !found
                        .iter()
                        .any(|v| (v.u - s.u).norm() <= 1e-7 * (1.0 + s.u.norm()))
                    {
                        found.push(s);
                    }
                }
                Err(e) => failure = Some(e),
            }
        }
        let mut solutions: Vec<SteadyState> =
            found.iter().map(|s| self.state_solved(s, omega)).collect();
        solutions.sort_by(|a, b| a.amp1.total_cmp(&b.amp1));
        match (solutions.is_empty(), failure) {
            (true, Some(why)) => Point::none(gamma, format!("harmonic balance: {why}")),
            _ => Point::new(gamma, solutions),
        }
    }
}
