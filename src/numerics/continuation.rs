//! Pseudo-arclength continuation in γ over a [`Residual`], shared by first-harmonic and
//! multi-harmonic balance, and the first harmonic's Newton at fixed γ (on
//! [`numerics::newton`](super::newton)).
//!
//! The path lives in x = (u, γ). Each step predicts along the unit tangent (the null vector of
//! [J_u | J_γ], oriented like the last one) and corrects with Newton on the equations plus the
//! arclength condition. The tangent's γ part changes sign at a fold, so a jump region comes out
//! as one path that passes the same γ several times; [`Segments::guesses`] reads every such pass
//! off at any γ, for the solver to polish.
//!
//! The corrector is not [`newton::solve`]: it takes every full step (no halving: a step that
//! does not close in is a step too long, which the step control halves instead), stops on the
//! step's size relative to 1 + ‖x‖ rather than on ‖F‖, and its iteration count is the step
//! control's signal (at most 3 grows the step). Those are the properties of a corrector on a
//! bordered system, not options of a damped Newton at fixed γ.
//!
//! Every loop here has a budget: Newton's iterations, the corrector's, and the number of steps,
//! which the caller sizes to its problem.

use nalgebra::{DMatrix, DVector};

use super::NoSolution;
use super::newton::{self, NewtonFailure};

/// A residual F(u, γ) = 0 whose solutions are steady states, with its derivatives.
pub trait Residual {
    /// The caller's error, which takes this module's [`NoSolution`].
    type Error: From<NoSolution>;
    fn dim(&self) -> usize;
    /// F, ∂F/∂u and ∂F/∂γ at (u, γ).
    fn linearise(&self, u: &DVector<f64>, gamma: f64) -> Linear;
    /// Every solution at γ to start a branch from (the low end of a sweep).
    fn starts(&self, gamma: f64) -> Result<Vec<DVector<f64>>, Self::Error>;
}

/// Residual, Jacobian in the unknowns and derivative in γ.
pub struct Linear {
    pub f: DVector<f64>,
    pub j: DMatrix<f64>,
    pub df_dgamma: DVector<f64>,
}

/// An evaluation at fixed γ as Newton holds it: F, and J until a step takes it.
pub type AtPoint = (DVector<f64>, Option<DMatrix<f64>>);

/// Newton's stops for continuation's systems (the first harmonic's four equations): converged
/// at ‖F‖ ≤ 1e-15; a trial below 1e-14 taken as round-off's floor; ‖F‖ ≤ 1e-10 a solution
/// where Newton can go no further (a full step that does not lower it, a step below
/// `1e-13 ‖u‖`, the unknowns' own scale as amplitudes can be far from 1, or the budget), and a
/// failure above it.
const NEWTON: newton::Options = newton::Options {
    max_iter: 50,
    converged: 1e-15,
    accept: 1e-10,
    floor: 1e-14,
    step_tol: 1e-13,
    stall: None,
    last_step: 0.0,
    halvings: 30,
};

/// Most corrector iterations of one step: past them the step is halved.
const CORRECTOR_STEPS: usize = 8;

/// The residual at a fixed γ, as Newton sees it (F and J come together: they are cheap here).
struct AtGamma<'a, R: ?Sized> {
    r: &'a R,
    gamma: f64,
}

impl<R: Residual + ?Sized> newton::System for AtGamma<'_, R> {
    type Eval = AtPoint;
    fn eval(&self, u: &DVector<f64>, _: newton::Need) -> AtPoint {
        let l = self.r.linearise(u, self.gamma);
        (l.f, Some(l.j))
    }
    fn residual(e: &Self::Eval) -> &DVector<f64> {
        &e.0
    }
    fn take_jacobian(e: &mut Self::Eval) -> Option<DMatrix<f64>> {
        e.1.take()
    }
}

/// Damped Newton at fixed γ ([`newton::solve`] under the first harmonic's stops, `NEWTON`)
/// within `max_iter` iterations.
pub fn newton<R: Residual + ?Sized>(
    r: &R,
    u0: DVector<f64>,
    gamma: f64,
    max_iter: usize,
) -> Result<newton::Solved<AtPoint>, NewtonFailure> {
    let opts = newton::Options { max_iter, ..NEWTON };
    newton::solve(&AtGamma { r, gamma }, u0, &opts)
}

/// One continuous branch: points (u, γ) in order of arclength.
#[derive(Clone, Debug, Default)]
pub struct Branch {
    pub points: Vec<(DVector<f64>, f64)>,
}

/// Everything continuation found between two γ.
#[derive(Clone, Debug, Default)]
pub struct Trace {
    pub branches: Vec<Branch>,
    /// γ of each fold (turning point) met on the way.
    pub folds: Vec<f64>,
    /// γ where a branch stalled (the step fell below its least, where the residual is not
    /// smooth enough to follow): the branch ends there, and the caller may start again past it.
    pub stalls: Vec<f64>,
}

/// Step control and budget of a trace.
#[derive(Clone, Copy, Debug)]
pub struct Options {
    /// Most continuation steps over all branches.
    pub max_steps: usize,
    /// Largest step, as a fraction of the γ span.
    pub max_step_fraction: f64,
    /// Corrector tolerance on the step, relative to 1 + ‖x‖.
    pub tol: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            max_steps: 20_000,
            max_step_fraction: 1.0 / 40.0,
            tol: 1e-11,
        }
    }
}

/// The path in the coordinates continuation steps in: (u/σ, ln γ), with σ the size of u at
/// the last accepted point. Amplitudes can be far from 1 and γ spans decades; in these the
/// tangent weighs both alike.
struct Scaled<'a, R: ?Sized> {
    r: &'a R,
    sigma: f64,
}

impl<R: Residual + ?Sized> Scaled<'_, R> {
    fn point(&self, x: &DVector<f64>) -> (DVector<f64>, f64) {
        let n = x.len() - 1;
        (x.rows(0, n) * self.sigma, x[n].exp())
    }

    fn coords(&self, u: &DVector<f64>, gamma: f64) -> DVector<f64> {
        let n = u.len();
        DVector::from_fn(
            n + 1,
            |i, _| {
                if i < n { u[i] / self.sigma } else { gamma.ln() }
            },
        )
    }

    /// The bordered matrix [J_ũ J_λ; tᵀ] and the residual [F; tᵀ(x − x_pred)].
    fn bordered(
        &self,
        x: &DVector<f64>,
        t: &DVector<f64>,
        x_pred: &DVector<f64>,
    ) -> (DMatrix<f64>, DVector<f64>) {
        let (u, gamma) = self.point(x);
        let n = u.len();
        let lin = self.r.linearise(&u, gamma);
        let mut m = DMatrix::zeros(n + 1, n + 1);
        m.view_mut((0, 0), (n, n)).copy_from(&(lin.j * self.sigma));
        m.view_mut((0, n), (n, 1))
            .copy_from(&(lin.df_dgamma * gamma));
        m.view_mut((n, 0), (1, n + 1)).copy_from(&t.transpose());
        let mut res = DVector::zeros(n + 1);
        res.rows_mut(0, n).copy_from(&lin.f);
        res[n] = t.dot(&(x - x_pred));
        (m, res)
    }

    /// The unit tangent at x, oriented like `prev`.
    fn tangent(&self, x: &DVector<f64>, prev: &DVector<f64>) -> Option<DVector<f64>> {
        let n = x.len();
        let (m, _) = self.bordered(x, prev, x);
        let mut e = DVector::zeros(n);
        e[n - 1] = 1.0;
        let t = m.lu().solve(&e)?;
        let norm = t.norm();
        (norm.is_finite() && norm > 0.0).then(|| t / norm)
    }
}

/// The size of u for scaling; never zero.
fn size_of(u: &DVector<f64>) -> f64 {
    let s = u.norm() / (u.len().max(1) as f64).sqrt();
    if s.is_finite() && s > 0.0 { s } else { 1.0 }
}

/// Traces every branch that leaves γ = `g_min` to `g_max` (or back below `g_min`); a branch
/// that stalls ends where it stalled (see [`Trace::stalls`]).
pub fn trace<R: Residual + ?Sized>(
    r: &R,
    g_min: f64,
    g_max: f64,
    opts: &Options,
) -> Result<Trace, R::Error> {
    trace_from(r, g_min, (g_min, g_max), false, opts)
}

/// Traces every branch through the solutions at γ = `start`, leaving it downwards in γ where
/// `downward`, until it leaves [lo, hi].
pub fn trace_from<R: Residual + ?Sized>(
    r: &R,
    start: f64,
    (g_min, g_max): (f64, f64),
    downward: bool,
    opts: &Options,
) -> Result<Trace, R::Error> {
    let starts = r.starts(start)?;
    if starts.is_empty() {
        return Err(NoSolution(format!(
            "no steady state was found at γ = {start} to start from"
        ))
        .into());
    }
    let dim = r.dim();
    let mut used = vec![false; starts.len()];
    let mut out = Trace::default();
    // steps are measured in (u/σ, ln γ)
    let span = (g_max / g_min).ln().max(1e-9);
    let (h_max, h_min) = (span * opts.max_step_fraction, span * 1e-9);
    let mut steps = 0;
    let along_gamma = {
        let mut e = DVector::zeros(dim + 1);
        e[dim] = 1.0;
        e
    };
    for k in 0..starts.len() {
        if used[k] {
            continue;
        }
        used[k] = true;
        let mut branch = Branch {
            points: vec![(starts[k].clone(), start)],
        };
        if g_max <= g_min {
            out.branches.push(branch);
            continue;
        }
        // σ follows the size of u, but no lower than 1e-3 of its largest on the branch, so
        // that a component passing through zero does not blow the scaled path up
        let mut largest = size_of(&starts[k]);
        let mut sc = Scaled { r, sigma: largest };
        let mut x = sc.coords(&starts[k], start);
        let mut t = sc
            .tangent(&x, &along_gamma)
            .ok_or_else(|| NoSolution(format!("singular start of continuation at γ = {start}")))?;
        if (t[dim] < 0.0) != downward {
            t = -t;
        }
        let mut h = h_max / 8.0;
        loop {
            steps += 1;
            if steps > opts.max_steps {
                return Err(NoSolution(format!(
                    "continuation did not reach γ = {g_max} within its budget of {} steps \
                     (stopped at γ = {:.6})",
                    opts.max_steps,
                    x[dim].exp()
                ))
                .into());
            }
            let x_pred = &x + &t * h;
            let mut y = x_pred.clone();
            let mut converged = None;
            for it in 0..CORRECTOR_STEPS {
                let (m, res) = sc.bordered(&y, &t, &x_pred);
                let Some(dx) = m.lu().solve(&(-res)) else {
                    break;
                };
                y += &dx;
                if !y.iter().all(|v| v.is_finite()) {
                    break;
                }
                if dx.norm() <= opts.tol * (1.0 + y.norm()) {
                    converged = Some(it + 1);
                    break;
                }
            }
            let new_t = converged.and_then(|_| sc.tangent(&y, &t));
            match (converged, new_t) {
                (Some(iters), Some(nt)) if nt.dot(&t) > 0.9 => {
                    if (nt[dim] > 0.0) != (t[dim] > 0.0) {
                        out.folds.push(y[dim].exp());
                    }
                    let (u, g) = sc.point(&y);
                    // rescale to the new point's size: x and t keep their meaning
                    largest = largest.max(size_of(&u));
                    let sigma = size_of(&u).max(1e-3 * largest);
                    let ratio = sc.sigma / sigma;
                    sc.sigma = sigma;
                    x = y;
                    t = nt;
                    for i in 0..dim {
                        x[i] *= ratio;
                        t[i] *= ratio;
                    }
                    t /= t.norm();
                    if iters <= 3 {
                        h = (h * 1.5).min(h_max);
                    }
                    let back = g < g_min;
                    if back && start == g_min {
                        // back at the start: the root it reached needs no trace of its own
                        if let Some(j) = starts
                            .iter()
                            .position(|s| (s - &u).norm() < 1e-3 * s.norm().max(u.norm()))
                        {
                            used[j] = true;
                        }
                    }
                    branch.points.push((u, g));
                    if g > g_max || back {
                        break;
                    }
                }
                _ => {
                    h *= 0.5;
                    if h < h_min {
                        out.stalls.push(x[dim].exp());
                        break;
                    }
                }
            }
        }
        out.branches.push(branch);
    }
    Ok(out)
}

/// A trace over [γa, γb] that starts again just past each place where a branch stalled (where
/// the √ law's torque is continuous but not smooth, as where an inner loop is born), a few times
/// at most; `None` where not even the first start exists.
pub fn trace_past_stalls<R: Residual + ?Sized>(
    r: &R,
    g_min: f64,
    g_max: f64,
    opts: &Options,
) -> Option<Trace> {
    let mut all = trace(r, g_min, g_max, opts).ok()?;
    let mut from = all.stalls.clone();
    for _ in 0..4 {
        let Some(stall) = from
            .iter()
            .copied()
            .fold(None, |m: Option<f64>, s| Some(m.map_or(s, |m| m.min(s))))
        else {
            break;
        };
        let restart = stall * 1.002;
        if restart >= g_max {
            break;
        }
        // both ways from just past the stall: a branch born at a fold below it (and so never
        // reached from the low end) is traced down from here
        let Ok(up) = trace_from(r, restart, (g_min, g_max), false, opts) else {
            break;
        };
        from = up.stalls.iter().copied().filter(|&s| s > restart).collect();
        for t in [
            Some(up),
            trace_from(r, restart, (g_min, g_max), true, opts).ok(),
        ]
        .into_iter()
        .flatten()
        {
            all.branches.extend(t.branches);
            all.folds.extend(t.folds);
            all.stalls.extend(t.stalls);
        }
    }
    Some(all)
}

/// The segments of a trace, indexed by γ, so the passes through any γ are found in time that
/// does not grow with the trace: a path step never spans more than `max_extent` in γ.
pub struct Segments {
    /// (lower γ, upper γ, branch, index of the segment's first point), by lower γ.
    spans: Vec<(f64, f64, usize, usize)>,
    max_extent: f64,
    branches: Vec<Branch>,
}

impl Segments {
    pub fn new(trace: Trace) -> Segments {
        let mut spans = Vec::new();
        for (b, branch) in trace.branches.iter().enumerate() {
            let pts = &branch.points;
            if pts.len() == 1 {
                spans.push((pts[0].1, pts[0].1, b, 0));
            }
            for i in 1..pts.len() {
                let (g0, g1) = (pts[i - 1].1, pts[i].1);
                spans.push((g0.min(g1), g0.max(g1), b, i - 1));
            }
        }
        spans.sort_by(|a, b| a.0.total_cmp(&b.0));
        let max_extent = spans.iter().map(|s| s.1 - s.0).fold(0.0, f64::max);
        Segments {
            spans,
            max_extent,
            branches: trace.branches,
        }
    }

    /// A guess on every pass of the trace through γ: the point interpolated linearly between the
    /// two path points around it.
    pub fn guesses(&self, gamma: f64) -> Vec<DVector<f64>> {
        let end = self.spans.partition_point(|s| s.0 <= gamma);
        let mut out = Vec::new();
        for &(lo, hi, b, i) in self.spans[..end].iter().rev() {
            if lo < gamma - self.max_extent {
                break;
            }
            if hi < gamma {
                continue;
            }
            let pts = &self.branches[b].points;
            let (u0, g0) = &pts[i];
            let (u1, g1) = pts.get(i + 1).unwrap_or(&pts[i]);
            let s = if g1 != g0 {
                (gamma - g0) / (g1 - g0)
            } else {
                0.0
            };
            out.push(u0 + (u1 - u0) * s);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// u³ − u − (γ − 2) = 0 has three roots for |γ − 2| < 2/(3√3) and folds at
    /// γ = 2 ± 2/(3√3).
    struct Cubic;

    impl Residual for Cubic {
        type Error = NoSolution;
        fn dim(&self) -> usize {
            1
        }
        fn linearise(&self, u: &DVector<f64>, gamma: f64) -> Linear {
            let x = u[0];
            Linear {
                f: DVector::from_element(1, x * x * x - x - (gamma - 2.0)),
                j: DMatrix::from_element(1, 1, 3.0 * x * x - 1.0),
                df_dgamma: DVector::from_element(1, -1.0),
            }
        }
        fn starts(&self, gamma: f64) -> Result<Vec<DVector<f64>>, NoSolution> {
            let s = newton(self, DVector::from_element(1, -2.0), gamma, 50)
                .map_err(|e| NoSolution(e.to_string()))?;
            Ok(vec![s.u])
        }
    }

    #[test]
    fn the_trace_passes_both_folds_and_reads_off_three_roots() {
        let tr = trace(&Cubic, 1.0, 3.0, &Options::default()).unwrap();
        let f = 2.0 / (3.0 * 3f64.sqrt());
        assert_eq!(tr.folds.len(), 2, "{:?}", tr.folds);
        let mut folds = tr.folds.clone();
        folds.sort_by(f64::total_cmp);
        assert!((folds[0] - (2.0 - f)).abs() < 1e-2 && (folds[1] - (2.0 + f)).abs() < 1e-2);
        let segments = Segments::new(tr);
        let counts: Vec<usize> = [1.5, 2.0, 2.5]
            .iter()
            .map(|&g| segments.guesses(g).len())
            .collect();
        assert_eq!(counts, [1, 3, 1]);
        for g in &segments.guesses(2.0) {
            let s = newton(&Cubic, g.clone(), 2.0, 50).unwrap();
            assert!(s.residual < 1e-14);
        }
    }

    #[test]
    fn a_step_budget_ends_the_trace_with_a_reason() {
        let opts = Options {
            max_steps: 5,
            ..Options::default()
        };
        let e = trace(&Cubic, 1.0, 3.0, &opts).unwrap_err();
        assert!(e.to_string().contains("budget of 5 steps"), "{e}");
    }

    #[test]
    fn newton_reports_why_it_stopped() {
        // x³ − x at γ = 2 from x = 1/√3, where J = 0
        let e = newton(&Cubic, DVector::from_element(1, 1.0 / 3f64.sqrt()), 2.0, 50);
        assert!(e.is_err() || e.unwrap().residual < 1e-12);
        let e = newton(&Cubic, DVector::from_element(1, 3.0), 2.0, 1).unwrap_err();
        assert!(e.to_string().contains("1 iterations"), "{e}");
        // the residual written short, as the messages always were
        let singular = NewtonFailure::Singular {
            residual: 1.234e-5,
            iterations: 3,
        };
        assert_eq!(
            singular.to_string(),
            "the Jacobian is singular (residual 1.2e-5 after 3 iterations)"
        );
    }
}
