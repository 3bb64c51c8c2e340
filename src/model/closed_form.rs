//! The paper's closed-form steady state (model docs §4) for `printed` + `microslip`.
//!
//! Eliminating ϕ2 (eqs. 3.14–3.16) and ϕ1 (eq. 3.8) leaves the quartic 3.17 in A2. With
//! X = √A1 = √w A2 it reads X²[(ω²X − q)² + r²] = z², and with X = √(z/ω²) Y
//!
//! ```text
//!     P(Y) = Y² [(Y − a)² + c²] − 1 = 0,
//! ```
//!
//! a form whose coefficients stay O(1)-scaled from γ = 10⁻³ to 10³. P(0) = −1, P′ has at most two
//! positive zeros, known in closed form, so every positive root sits alone in a bracket where P
//! is monotone: safeguarded Newton finds each one to round-off.

use super::ModelError;
use super::friction::Friction;
use super::params::{Backbone, Coupling, DamperParams, Derived};
use super::steady::SteadyState;
use crate::numerics::search::bracketed_root;

/// Coefficients of the quartic at one ω, shared by the robust and the paper's route.
#[derive(Clone, Copy, Debug)]
pub struct Quartic {
    pub omega: f64,
    /// g, h of eq. 3.15 (corrected): cos ϕ2 = g/√w, sin ϕ2 = h/√w.
    pub g: f64,
    pub h: f64,
    pub w: f64,
    /// α = p1 ω, β1 = κ/Iz.
    pub alpha: f64,
    pub beta1: f64,
    /// Scaled form P(Y) = Y²[(Y − a)² + c²] − 1 and X = scale · Y.
    pub a: f64,
    pub c: f64,
    pub scale: f64,
}

/// The positive roots at one ω: √A1 of each, ascending, at most three.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Roots {
    pub sqrt_a1: [f64; 3],
    pub len: usize,
}

impl Roots {
    pub fn as_slice(&self) -> &[f64] {
        &self.sqrt_a1[..self.len]
    }
    /// A start for the next point of a uniform sweep: the line through the last two root sets
    /// where they have as many roots (Newton then needs one step less), else the last one.
    pub fn extrapolate(prev: &Roots, last: &Roots) -> Roots {
        if prev.len != last.len {
            return *last;
        }
        let mut out = *last;
        for (o, p) in out.sqrt_a1[..out.len].iter_mut().zip(&prev.sqrt_a1) {
            let next = 2.0 * *o - p;
            if next > 0.0 {
                *o = next;
            }
        }
        out
    }

    fn push(&mut self, v: f64) {
        self.sqrt_a1[self.len] = v;
        self.len += 1;
    }
}

/// The closed-form solver of one parameter set.
#[derive(Clone, Copy, Debug)]
pub struct ClosedForm {
    params: DamperParams,
    derived: Derived,
    friction: Friction,
    delta: f64,
}

impl ClosedForm {
    /// Fails, naming the solver that can, where the closed form does not apply.
    pub fn new(params: &DamperParams) -> Result<ClosedForm, ModelError> {
        let derived = params.derived()?;
        if params.coupling != Coupling::Printed || params.backbone != Backbone::Microslip {
            return Err(ModelError::Unsupported(format!(
                "the closed form holds for coupling 'printed' with backbone 'microslip' only \
                 (asked: {} + {}); use --solver hb",
                params.coupling, params.backbone
            )));
        }
        let friction = Friction::of(params, &derived);
        Ok(ClosedForm {
            params: *params,
            derived,
            friction,
            delta: derived.kappa / params.i2,
        })
    }

    pub fn derived(&self) -> &Derived {
        &self.derived
    }

    pub fn quartic(&self, omega: f64) -> Quartic {
        let d = &self.derived;
        let nw = d.n * omega;
        let w2 = omega * omega;
        let g = (nw - 2.0 * w2) / (5.0 * self.delta);
        let h = (w2 + 2.0 * nw) / (5.0 * self.delta);
        let w = g * g + h * h;
        let alpha = d.p1 * omega;
        let beta1 = d.kappa / d.iz;
        let q = alpha * h / w + 2.0 * beta1;
        let r = alpha * g / w + beta1;
        let scale = (d.z / w2).sqrt();
        Quartic {
            omega,
            g,
            h,
            w,
            alpha,
            beta1,
            a: q / w2 / scale,
            c: r / w2 / scale,
            scale,
        }
    }

    /// Every positive root at ω, as √A1.
    pub fn roots(&self, omega: f64) -> Roots {
        self.roots_near(&self.quartic(omega), &Roots::default())
    }

    /// Every positive root of `q`, as √A1; Newton starts from `hint` (the roots at a nearby ω)
    /// where it has as many roots, which saves most iterations along a sweep.
    pub fn roots_near(&self, q: &Quartic, hint: &Roots) -> Roots {
        let mut scaled = Roots::default();
        for &x in hint.as_slice() {
            scaled.push(x / q.scale);
        }
        let mut out = positive_roots(q.a, q.c, &scaled);
        for y in &mut out.sqrt_a1[..out.len] {
            *y *= q.scale;
        }
        out
    }

    /// The roots at each γ of a sweep, in order: Newton at each point starts from the line through
    /// the roots at the two before (see `Roots::extrapolate`). Yields (γ, quartic, roots).
    pub fn roots_along<'a>(
        &'a self,
        gammas: impl Iterator<Item = f64> + 'a,
    ) -> impl Iterator<Item = (f64, Quartic, Roots)> + 'a {
        gammas.scan(
            (Roots::default(), Roots::default()),
            move |(prev, last), gamma| {
                let q = self.quartic(self.derived.omega(gamma));
                let next = self.roots_near(&q, &Roots::extrapolate(prev, last));
                *prev = std::mem::replace(last, next);
                Some((gamma, q, next))
            },
        )
    }

    /// Every steady state at the frequency ratio γ, with phases and readouts.
    pub fn solve(&self, gamma: f64) -> Vec<SteadyState> {
        let q = self.quartic(self.derived.omega(gamma));
        self.states(&q, &self.roots_near(&q, &Roots::default()))
    }

    /// The steady states of the roots of `q`.
    pub fn states(&self, q: &Quartic, roots: &Roots) -> Vec<SteadyState> {
        let omega = q.omega;
        let d = &self.derived;
        let (cos2, sin2) = (q.g / q.w.sqrt(), q.h / q.w.sqrt());
        let phase2 = q.h.atan2(q.g);
        roots
            .as_slice()
            .iter()
            .map(|&x| {
                let amp1 = x * x;
                let amp2 = x / q.w.sqrt();
                let (cm, sm) = self.friction.describing_closed_form(amp1);
                let zs = q.alpha * amp2 * cos2 - sm / d.iz;
                let zc = -amp1 * omega * omega + q.alpha * amp2 * sin2 + cm / d.iz;
                let phase1 = zs.atan2(zc);
                SteadyState::new(
                    &self.params,
                    d,
                    &self.friction,
                    omega,
                    [amp1, amp2],
                    [phase1, phase2],
                )
            })
            .collect()
    }

    /// The paper's own route to one root, in a2 = A2/φst: shift 3.21, resolvent cubic 3.26 by
    /// Cardano 3.31, root 3.25, then Newton–Raphson on 3.19. `Err` says where the route breaks.
    pub fn paper_route(&self, gamma: f64) -> Result<PaperRoot, PaperRouteFailure> {
        let omega = self.derived.omega(gamma);
        let q = self.quartic(omega);
        let w2o4 = q.w * q.w * omega.powi(4);
        // eq. 3.18 as printed (with the corrected g, h, δ)
        let b =
            -2.0 * q.w.sqrt() * (q.alpha * q.h + 2.0 * q.beta1 * q.w) / (q.w * q.w * omega * omega);
        let e = (q.alpha * q.alpha
            + 5.0 * q.w * q.beta1 * q.beta1
            + 2.0 * q.alpha * q.beta1 * (q.g + 2.0 * q.h))
            / w2o4;
        let f = -self.derived.z.powi(2) / w2o4;
        // eq. 3.20
        let phi_st = self.derived.phi_st;
        route_on(b / phi_st, e / phi_st.powi(2), f / phi_st.powi(4))
    }
}

/// The paper's route (eqs. 3.21–3.31, then Newton–Raphson on 3.19) on the quartic
/// a⁴ + t1 a³ + u a² + m = 0 of eq. 3.20. A root it returns is verified on the quartic: where
/// Newton's eight steps do not close on one (a start far off, as the shifted coefficients
/// cancel), the route says so instead.
pub fn route_on(t1: f64, u: f64, m: f64) -> Result<PaperRoot, PaperRouteFailure> {
    // eq. 3.23
    let p0 = u - 3.0 / 8.0 * t1 * t1;
    let q0 = 0.5 * t1 * (0.25 * t1 * t1 - u);
    let r = m + u * t1 * t1 / 16.0 - 3.0 / 256.0 * t1.powi(4);
    // eq. 3.29–3.31
    let xi = -p0 * p0 / 3.0 - 4.0 * r;
    let eta = 2.0 * p0 / 3.0 * (4.0 * r - p0 * p0 / 9.0) - q0 * q0;
    let disc = eta * eta / 4.0 + xi.powi(3) / 27.0;
    if disc.is_nan() || disc <= 0.0 {
        return Err(PaperRouteFailure::ThreeRealResolventRoots);
    }
    let sd = disc.sqrt();
    let z1 = (-eta / 2.0 + sd).cbrt() + (-eta / 2.0 - sd).cbrt();
    let lambda = z1 + p0 / 3.0;
    let s2 = lambda - p0;
    if s2.is_nan() || s2 <= 0.0 {
        return Err(PaperRouteFailure::NegativeLambdaMinusP0);
    }
    let s = s2.sqrt();
    // eq. 3.25 as printed solves the second factor of 3.24; the text says the real roots are
    // those of the first, y² + s y + λ/2 − q0/(2s) = 0. Try the printed one first.
    let printed = -(lambda * lambda - p0 * p0) - 2.0 * q0 * s;
    let first = -(lambda * lambda - p0 * p0) + 2.0 * q0 * s;
    let (y, factor) = if printed >= 0.0 {
        ((s2 + printed.sqrt()) / (2.0 * s), 2)
    } else if first >= 0.0 {
        ((-s2 + first.sqrt()) / (2.0 * s), 1)
    } else {
        return Err(PaperRouteFailure::ComplexRoot);
    };
    let mut a2 = y - t1 / 4.0;
    if a2.is_nan() || a2 <= 0.0 {
        return Err(PaperRouteFailure::NonPositiveRoot);
    }
    for _ in 0..8 {
        let pv = ((a2 + t1) * a2 + u) * a2 * a2 + m;
        let dp = ((4.0 * a2 + 3.0 * t1) * a2 + 2.0 * u) * a2;
        if dp == 0.0 {
            break;
        }
        a2 -= pv / dp;
    }
    // a root to round-off of the quartic's largest term there
    let size = ((a2.abs() + t1.abs()) * a2.abs() + u.abs()) * a2 * a2 + m.abs();
    let residual = (((a2 + t1) * a2 + u) * a2 * a2 + m).abs();
    if a2.is_finite() && a2 > 0.0 && residual <= ROUTE_TOL * size {
        Ok(PaperRoot { a2, factor })
    } else {
        Err(PaperRouteFailure::NewtonDiverged)
    }
}

/// The paper's route accepts a root whose quartic vanishes to this share of its largest term.
const ROUTE_TOL: f64 = 1e-12;

/// The root the paper's route gives, and which factor of eq. 3.24 held it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperRoot {
    pub a2: f64,
    /// 2: eq. 3.25 as printed; 1: the first factor, which the text names.
    pub factor: u8,
}

/// Where the paper's route to a root breaks down.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PaperRouteFailure {
    /// Eq. 3.30 fails: the resolvent cubic has three real roots, Cardano's formula 3.31 does not apply.
    ThreeRealResolventRoots,
    /// λ ≤ p0: the square root in eq. 3.24 is imaginary.
    NegativeLambdaMinusP0,
    /// Neither factor of eq. 3.24 has a real root.
    ComplexRoot,
    /// Eq. 3.25 gives a2 ≤ 0 after the shift 3.21.
    NonPositiveRoot,
    /// Newton–Raphson on 3.19 does not close on a positive root from the start 3.25 gives.
    NewtonDiverged,
}

/// P(Y) = Y²[(Y − a)² + c²] − 1 and P′(Y).
fn quartic(a: f64, c: f64) -> impl Fn(f64) -> (f64, f64) + Copy {
    move |y: f64| {
        let t = y - a;
        let q = t * t + c * c;
        (y * y * q - 1.0, 2.0 * y * (q + y * t))
    }
}

/// Y(Y − a) = 1, which bounds every positive root of P and makes P ≥ 0 there; written to avoid
/// cancellation.
fn root_bound(a: f64) -> f64 {
    let s = (a * a + 4.0).sqrt();
    if a >= 0.0 {
        0.5 * (a + s)
    } else {
        2.0 / (s - a)
    }
}

/// P's turning points on Y > 0, Y1 < Y2, where it has two: the positive zeros of
/// P′ = 2Y(2Y² − 3aY + a² + c²), which bound its monotone pieces.
pub fn turning_points(a: f64, c: f64) -> Option<(f64, f64)> {
    let disc = a * a - 8.0 * c * c;
    if a <= 0.0 || disc <= 0.0 {
        return None;
    }
    let sd = disc.sqrt();
    Some((0.25 * (3.0 * a - sd), 0.25 * (3.0 * a + sd)))
}

/// The largest positive root of P: in [Y2, the bound] where P turns and its minimum P(Y2) is
/// not above zero, else below its first turning point Y1 (or anywhere up to the bound where it
/// does not turn); P rises in that bracket, so Newton safeguarded by bisection finds it from
/// `start` (the bracket's top by default) to round-off, as [`positive_roots`] does for every
/// root.
pub fn largest_positive_root(a: f64, c: f64, start: Option<f64>) -> f64 {
    let p = quartic(a, c);
    let ub = root_bound(a);
    let (lo, hi) = match turning_points(a, c) {
        None => (0.0, ub),
        Some((_, y2)) if p(y2).0 <= 0.0 => (y2, ub),
        Some((y1, _)) => (0.0, y1),
    };
    bracketed_root(p, lo, hi, start.unwrap_or(hi), true)
}

/// Positive roots of P(Y) = Y²[(Y − a)² + c²] − 1, ascending; `hint` as in `roots_near`.
pub fn positive_roots(a: f64, c: f64, hint: &Roots) -> Roots {
    let p = quartic(a, c);
    let mut out = Roots::default();
    let ub = root_bound(a);
    let start = |k: usize, count: usize, default: f64| {
        if hint.len == count {
            hint.sqrt_a1[k]
        } else {
            default
        }
    };
    let Some((y1, y2)) = turning_points(a, c) else {
        out.push(bracketed_root(p, 0.0, ub, start(0, 1, ub), true));
        return out;
    };
    let (p1, p2) = (p(y1).0, p(y2).0);
    let count = (p1 >= 0.0) as usize + (p1 > 0.0 && p2 < 0.0) as usize + (p2 <= 0.0) as usize;
    if p1 >= 0.0 {
        out.push(bracketed_root(p, 0.0, y1, start(0, count, y1), true));
    }
    if p1 > 0.0 && p2 < 0.0 {
        out.push(bracketed_root(
            p,
            y1,
            y2,
            start(1, count, 0.5 * (y1 + y2)),
            false,
        ));
    }
    if p2 <= 0.0 {
        let k = out.len;
        out.push(bracketed_root(p, y2, ub, start(k, count, ub), true));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn roots(v: &[f64]) -> Roots {
        let mut r = Roots::default();
        for &x in v {
            r.push(x);
        }
        r
    }

    /// Every positive root of P(Y) = Y²[(Y − a)² + c²] − 1, against sign changes of P on a fine
    /// grid refined by bisection; with a large a (two roots near a) and a negative one.
    #[test]
    fn positive_roots_are_the_sign_changes_of_p() {
        for (a, c) in [
            (10.0, 0.01),
            (30.0, 0.001),
            (3.0, 0.2),
            (0.5, 0.1),
            (-10.0, 1.0),
        ] {
            let p = |y: f64| y * y * ((y - a) * (y - a) + c * c) - 1.0;
            // every root lies below max(a, 0) + 1
            let (n, top) = (200_000, a.max(0.0) + 1.0);
            let mut want = Vec::new();
            for i in 0..n {
                let (mut lo, mut hi) = (top * i as f64 / n as f64, top * (i + 1) as f64 / n as f64);
                if (p(lo) < 0.0) == (p(hi) < 0.0) {
                    continue;
                }
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if (p(mid) < 0.0) == (p(lo) < 0.0) {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                want.push(0.5 * (lo + hi));
            }
            let got = positive_roots(a, c, &Roots::default());
            assert_eq!(got.len, want.len(), "a = {a}, c = {c}: {got:?} vs {want:?}");
            for (g, w) in got.as_slice().iter().zip(&want) {
                assert!((g - w).abs() <= 1e-9 * w, "a = {a}, c = {c}: {g} vs {w}");
            }
        }
    }

    /// A sweep's Newton start: the line through the last two root sets, 2·last − prev, where
    /// they have as many roots and the line stays positive (a start must lie in P's bracket
    /// (0, ub]); the last set as it is otherwise.
    #[test]
    fn the_start_extrapolates_the_last_two_root_sets() {
        let prev = roots(&[1.0, 2.0, 4.0]);
        let last = roots(&[1.5, 2.0, 3.0]);
        assert_eq!(
            Roots::extrapolate(&prev, &last).as_slice(),
            &[2.0, 2.0, 2.0]
        );
        // a line reaching 0 or below keeps the last root: 2·1 − 2 = 0, 2·1 − 3 < 0
        let last = roots(&[1.0, 1.0, 5.0]);
        let prev = roots(&[2.0, 3.0, 4.0]);
        assert_eq!(
            Roots::extrapolate(&prev, &last).as_slice(),
            &[1.0, 1.0, 6.0]
        );
        // a fold between them (another count of roots): the last set
        let prev = roots(&[0.5]);
        assert_eq!(Roots::extrapolate(&prev, &last), last);
    }
}
