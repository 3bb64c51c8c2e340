//! Pseudo-arclength continuation of the harmonic-balance solutions in γ.
//!
//! The path lives in x = (a, b, c, d, γ). Each step predicts along the unit tangent (the null
//! vector of [J_u | J_γ], oriented like the last one) and corrects with Newton on the four
//! equations plus the arclength condition. The tangent's γ part changes sign at a fold, so jump
//! regions come out as one path that passes the same γ several times; `sample` reads every such
//! pass off at the grid's γ values.

use nalgebra::{Matrix5, Vector4, Vector5};

use super::ModelError;
use super::harmonic::Hb;
use super::steady::SteadyState;
use super::sweep::{GammaGrid, Point};

/// One continuous branch: points (u, γ) in order of arclength.
#[derive(Clone, Debug, Default)]
pub struct Branch {
    pub points: Vec<(Vector4<f64>, f64)>,
}

/// Everything continuation found between two γ.
#[derive(Clone, Debug, Default)]
pub struct Trace {
    pub branches: Vec<Branch>,
    /// γ of each fold (turning point) met on the way.
    pub folds: Vec<f64>,
}

const MAX_STEPS: usize = 100_000;

fn pack(u: &Vector4<f64>, gamma: f64) -> Vector5<f64> {
    Vector5::new(u[0], u[1], u[2], u[3], gamma)
}

fn unpack(x: &Vector5<f64>) -> (Vector4<f64>, f64) {
    (Vector4::new(x[0], x[1], x[2], x[3]), x[4])
}

/// The 5×5 matrix [J_u J_γ; tᵀ] and the residual [F; tᵀ(x − x_pred)].
fn bordered(
    hb: &Hb,
    x: &Vector5<f64>,
    t: &Vector5<f64>,
    x_pred: &Vector5<f64>,
) -> (Matrix5<f64>, Vector5<f64>) {
    let (u, gamma) = unpack(x);
    let omega0 = hb.derived.omega0;
    let lin = hb.linearise(&u, gamma * omega0);
    let mut m = Matrix5::zeros();
    m.fixed_view_mut::<4, 4>(0, 0).copy_from(&lin.j);
    m.fixed_view_mut::<4, 1>(0, 4)
        .copy_from(&(lin.df_domega * omega0));
    m.fixed_view_mut::<1, 5>(4, 0).copy_from(&t.transpose());
    let mut r = Vector5::zeros();
    r.fixed_rows_mut::<4>(0).copy_from(&lin.f);
    r[4] = t.dot(&(x - x_pred));
    (m, r)
}

fn tangent(hb: &Hb, x: &Vector5<f64>, prev: &Vector5<f64>) -> Option<Vector5<f64>> {
    let (mut m, _) = bordered(hb, x, prev, x);
    m.fixed_view_mut::<1, 5>(4, 0).copy_from(&prev.transpose());
    let t = m.lu().solve(&Vector5::new(0.0, 0.0, 0.0, 0.0, 1.0))?;
    let n = t.norm();
    (n.is_finite() && n > 0.0).then(|| t / n)
}

/// Traces every branch that leaves γ = `g_min` to `g_max` (or back below `g_min`).
pub fn trace(hb: &Hb, g_min: f64, g_max: f64) -> Result<Trace, ModelError> {
    let omega0 = hb.derived.omega0;
    let starts = hb.scan(g_min * omega0);
    if starts.is_empty() {
        return Err(ModelError::NoSolution(format!(
            "harmonic balance found no steady state at γ = {g_min}"
        )));
    }
    let mut used = vec![false; starts.len()];
    let mut out = Trace::default();
    let span = (g_max - g_min).max(1e-12);
    let (h_max, h_min) = (span / 40.0, span * 1e-9);
    let mut steps = 0;
    for k in 0..starts.len() {
        if used[k] {
            continue;
        }
        used[k] = true;
        let mut x = pack(&starts[k], g_min);
        let mut t = tangent(hb, &x, &Vector5::new(0.0, 0.0, 0.0, 0.0, 1.0)).ok_or_else(|| {
            ModelError::NoSolution(format!("singular start of continuation at γ = {g_min}"))
        })?;
        if t[4] < 0.0 {
            t = -t;
        }
        let mut h = h_max / 8.0;
        let mut branch = Branch {
            points: vec![(starts[k], g_min)],
        };
        if g_max <= g_min {
            out.branches.push(branch);
            continue;
        }
        loop {
            steps += 1;
            if steps > MAX_STEPS {
                return Err(ModelError::NoSolution(format!(
                    "continuation did not reach γ = {g_max} within {MAX_STEPS} steps"
                )));
            }
            let x_pred = x + t * h;
            let mut y = x_pred;
            let mut converged = None;
            for it in 0..8 {
                let (m, r) = bordered(hb, &y, &t, &x_pred);
                let Some(dx) = m.lu().solve(&(-r)) else { break };
                y += dx;
                if !y.iter().all(|v| v.is_finite()) {
                    break;
                }
                if dx.norm() <= 1e-11 * (1.0 + y.norm()) {
                    converged = Some(it + 1);
                    break;
                }
            }
            let new_t = converged.and_then(|_| tangent(hb, &y, &t));
            match (converged, new_t) {
                (Some(iters), Some(nt)) if nt.dot(&t) > 0.9 => {
                    if (nt[4] > 0.0) != (t[4] > 0.0) {
                        out.folds.push(y[4]);
                    }
                    x = y;
                    t = nt;
                    let (u, g) = unpack(&x);
                    branch.points.push((u, g));
                    if iters <= 3 {
                        h = (h * 1.5).min(h_max);
                    }
                    if g > g_max {
                        break;
                    }
                    if g < g_min {
                        // back at the start: the root it reached needs no trace of its own
                        if let Some(j) = starts
                            .iter()
                            .position(|s| (s - u).norm() < 1e-3 * (1.0 + s.norm()))
                        {
                            used[j] = true;
                        }
                        break;
                    }
                }
                _ => {
                    h *= 0.5;
                    if h < h_min {
                        return Err(ModelError::NoSolution(format!(
                            "continuation stalled near γ = {:.6} (step below {h_min:e})",
                            x[4]
                        )));
                    }
                }
            }
        }
        out.branches.push(branch);
    }
    Ok(out)
}

/// Every solution the trace passes at each grid γ, polished by Newton at that γ, sorted by A1.
pub fn sample(hb: &Hb, trace: &Trace, grid: &GammaGrid) -> Vec<Point> {
    let gammas = grid.values();
    let omega0 = hb.derived.omega0;
    let mut found: Vec<Vec<Vector4<f64>>> = vec![Vec::new(); gammas.len()];
    for branch in &trace.branches {
        // a branch of one point (a one-point grid) is a pair with itself
        let pts = &branch.points;
        let pairs: Vec<[(Vector4<f64>, f64); 2]> = if pts.len() == 1 {
            vec![[pts[0], pts[0]]]
        } else {
            pts.windows(2).map(|w| [w[0], w[1]]).collect()
        };
        for pair in &pairs {
            let ((u0, g0), (u1, g1)) = (pair[0], pair[1]);
            let (lo, hi) = if g0 <= g1 { (g0, g1) } else { (g1, g0) };
            let first = gammas.partition_point(|&g| g < lo);
            let last = gammas.partition_point(|&g| g <= hi);
            for i in first..last {
                let g = gammas[i];
                let s = if g1 != g0 { (g - g0) / (g1 - g0) } else { 0.0 };
                let guess = u0 + (u1 - u0) * s;
                if let Some(u) = hb.newton(guess, g * omega0) {
                    let dup = found[i]
                        .iter()
                        .any(|v| (v - u).norm() <= 1e-7 * (1.0 + u.norm()));
                    if !dup {
                        found[i].push(u);
                    }
                }
            }
        }
    }
    gammas
        .iter()
        .zip(found)
        .map(|(&gamma, us)| {
            let mut solutions: Vec<SteadyState> =
                us.iter().map(|u| hb.state(u, gamma * omega0)).collect();
            solutions.sort_by(|a, b| a.amp1.total_cmp(&b.amp1));
            Point { gamma, solutions }
        })
        .collect()
}
