//! How an objective's peak over a band is found (see [`super::objective`]): a coarse log-spaced
//! scan, Brent's method on its best local maxima, and, for the closed form, jump regions found
//! from the quartic's turning points even where they are narrower than the scan's spacing.
//!
//! A scan proposes candidates (γ and value); the caller confirms them with the solver's own
//! `solve_at`, best first, until no unconfirmed candidate can beat the best confirmed one.

use std::f64::consts::PI;

use super::figures::Objective;
use crate::format::short;
use crate::model::closed_form::{
    ClosedForm, Quartic, Roots, largest_positive_root, turning_points,
};
use crate::model::friction::Friction;
use crate::model::grid::{Point, scan_grid};
use crate::model::params::DamperParams;
use crate::model::solver::SteadySolver;
use crate::model::steady::oil_work;
use crate::numerics::search::{brent_min, local_maxima};

/// Local maxima of the scan refined by Brent's method.
const REFINED_MAXIMA: usize = 3;
/// Brent's tolerance in ln γ: far below what moves a smooth peak's value (≈ tol²).
pub const LN_GAMMA_TOL: f64 = 1e-7;
const BRENT_EVALS: usize = 60;
/// The search for a jump region between scan points: regions narrower than this in ln γ are
/// not looked for.
const MARGIN_LN_TOL: f64 = 1e-6;
const MARGIN_EVALS: usize = 30;

/// A proposed answer: a γ, the objective's value there, and the steady states where the scan
/// already has them from the solver.
#[derive(Clone, Debug)]
pub struct Candidate {
    pub gamma: f64,
    pub value: f64,
    pub point: Option<Point>,
}

/// What a scan of the band found.
#[derive(Clone, Debug, Default)]
pub struct Scan {
    /// Best first (empty for `solutions`).
    pub candidates: Vec<Candidate>,
    pub most_states: usize,
    pub most_states_at: Option<f64>,
    /// Every point of the scan with its value, for when the candidates are all refused.
    pub reserve: Vec<(f64, f64)>,
    /// Some γ of the scan had no steady state.
    pub partial: bool,
    pub why: Option<String>,
}

impl Scan {
    fn sort(&mut self) {
        self.candidates.sort_by(|a, b| {
            b.value
                .total_cmp(&a.value)
                .then(a.gamma.total_cmp(&b.gamma))
        });
    }
}

/// The scan's γ values: log-spaced, so a resonance is sampled alike wherever it sits; the ends
/// exactly as given.
fn scan_gammas(min: f64, max: f64) -> Vec<f64> {
    let mut g = scan_grid(min, max).values();
    let n = g.len();
    (g[0], g[n - 1]) = (min, max);
    g
}

/// The bracket of scan point `i`: its neighbours (itself at an end).
fn bracket(gammas: &[f64], i: usize) -> (f64, f64) {
    (
        gammas[i.saturating_sub(1)],
        gammas[(i + 1).min(gammas.len() - 1)],
    )
}

/// Brent's maximum of `f` on (lo, hi), searched in ln γ; `None` where `f` had no value.
fn maximise(lo: f64, hi: f64, mut f: impl FnMut(f64) -> Option<f64>) -> Option<(f64, f64)> {
    if hi <= lo {
        return None;
    }
    let found = brent_min(
        |t| f(t.exp()).map_or(f64::INFINITY, |v| -v),
        lo.ln(),
        hi.ln(),
        0.0,
        LN_GAMMA_TOL,
        BRENT_EVALS,
    );
    found
        .value
        .is_finite()
        .then(|| (found.x.exp(), -found.value))
}

/// The largest finite figure over a point's states.
pub fn point_value(objective: Objective, p: &Point) -> Option<f64> {
    p.solutions
        .iter()
        .map(|s| objective.of_state(s))
        .filter(|v| v.is_finite())
        .reduce(f64::max)
}

/// The scan by any solver: its sweep (which follows every branch), refined by `solve_at`.
pub fn generic(solver: &dyn SteadySolver, objective: Objective, min: f64, max: f64) -> Scan {
    let gammas = scan_gammas(min, max);
    let grid = scan_grid(min, max);
    let mut points = solver.sweep(&grid);
    // the sweep's grid ends may differ from the band's by an ulp: solve those exactly
    for (p, &g) in points.iter_mut().zip(&gammas) {
        if p.gamma != g {
            *p = solver.solve_at(g);
        }
    }
    let values: Vec<Option<f64>> = points.iter().map(|p| point_value(objective, p)).collect();
    let mut scan = Scan {
        partial: points.iter().any(|p| p.solutions.is_empty()),
        why: points.iter().find_map(|p| {
            p.why
                .as_ref()
                .map(|w| format!("at γ = {}: {w}", short(p.gamma)))
        }),
        ..Scan::default()
    };
    for p in &points {
        if p.solutions.len() > scan.most_states {
            (scan.most_states, scan.most_states_at) = (p.solutions.len(), Some(p.gamma));
        }
    }
    if objective == Objective::Solutions {
        return scan;
    }
    scan.candidates = maxima(
        &gammas,
        &values,
        |i| Some(points[i].clone()),
        |_, lo, hi| {
            let mut tried: Option<Candidate> = None;
            maximise(lo, hi, |g| {
                let p = solver.solve_at(g);
                let v = point_value(objective, &p);
                if let Some(v) = v
                    && tried.as_ref().is_none_or(|t| v > t.value)
                {
                    tried = Some(Candidate {
                        gamma: g,
                        value: v,
                        point: Some(p),
                    });
                }
                v
            });
            tried
        },
    );
    scan.sort();
    scan
}

/// The candidates of a scan's values: each local maximum (the best `REFINED_MAXIMA`), and what
/// `refine(i, lo, hi)` finds between the scan point `i`'s neighbours, in that order. `point(i)`
/// is the scan point's state where the scan kept one.
fn maxima(
    gammas: &[f64],
    values: &[Option<f64>],
    point: impl Fn(usize) -> Option<Point>,
    mut refine: impl FnMut(usize, f64, f64) -> Option<Candidate>,
) -> Vec<Candidate> {
    let mut out = Vec::new();
    for i in local_maxima(values, REFINED_MAXIMA) {
        if let Some(value) = values[i] {
            out.push(Candidate {
                gamma: gammas[i],
                value,
                point: point(i),
            });
        }
        let (lo, hi) = bracket(gammas, i);
        out.extend(refine(i, lo, hi));
    }
    out
}

/// The closed form's scan: the quartic's roots along the band, each root's figure read off the
/// quartic's coefficients (no state is built), and jump regions found by the sign of the
/// quartic at its turning points.
pub struct FastScan {
    cf: ClosedForm,
    friction: Friction,
    params: DamperParams,
    objective: Objective,
}

impl FastScan {
    pub fn new(cf: ClosedForm, params: &DamperParams, objective: Objective) -> FastScan {
        let friction = Friction::of(params, cf.derived());
        FastScan {
            cf,
            friction,
            params: *params,
            objective,
        }
    }

    /// The objective's figure of root `x` = √A1 of quartic `q`: the same numbers
    /// `ClosedForm::states` gives its steady state.
    pub fn of_root(&self, q: &Quartic, x: f64) -> f64 {
        let d = self.cf.derived();
        let amp1 = x * x;
        let amp2 = x / q.w.sqrt();
        let to_power = q.omega / (2.0 * PI);
        match self.objective {
            Objective::PeakA1 | Objective::GammaPeakA1 => amp1 / d.phi_st,
            Objective::PeakA2 => amp2 / d.phi_st,
            Objective::PeakTorqueRatio => self.friction.torque_amplitude(amp1) / d.ms,
            Objective::WorkDiscs => self.friction.energy_per_cycle(amp1),
            Objective::PeakHeatDiscs => self.friction.energy_per_cycle(amp1) * to_power,
            Objective::PeakHeatOil => {
                let phase2 = q.h.atan2(q.g);
                let c = self.params.c;
                oil_work(self.params.coupling, c, q.omega, amp1, amp2, phase2) * to_power
            }
            Objective::Solutions => 1.0,
        }
    }

    /// Whether the figure grows with A1 at fixed γ (every one but the oil's heat): then the
    /// largest root alone decides it.
    fn by_largest_root(&self) -> bool {
        !matches!(
            self.objective,
            Objective::PeakHeatOil | Objective::Solutions
        )
    }

    /// The roots the objective needs at `q` (as √A1), Newton starting from `hint`.
    fn roots_of(&self, q: &Quartic, hint: &Roots) -> Roots {
        if !self.by_largest_root() {
            return self.cf.roots_near(q, hint);
        }
        let start = hint.as_slice().last().map(|x| x / q.scale);
        Roots {
            sqrt_a1: [largest_positive_root(q.a, q.c, start) * q.scale, 0.0, 0.0],
            len: 1,
        }
    }

    fn value(&self, q: &Quartic, roots: &Roots) -> Option<f64> {
        roots
            .as_slice()
            .iter()
            .map(|&x| self.of_root(q, x))
            .filter(|v| v.is_finite())
            .reduce(f64::max)
    }

    /// The objective's figure at γ, from cold (what a refinement evaluates).
    pub fn value_at(&self, gamma: f64) -> Option<f64> {
        self.value_near(gamma, &mut Roots::default())
    }

    /// The figure at γ, Newton starting from `roots` (the roots at a nearby γ, updated).
    pub fn value_near(&self, gamma: f64, roots: &mut Roots) -> Option<f64> {
        let q = self.quartic_at(gamma);
        *roots = self.roots_of(&q, roots);
        self.value(&q, roots)
    }

    pub fn quartic_at(&self, gamma: f64) -> Quartic {
        self.cf.quartic(self.cf.derived().omega(gamma))
    }

    /// Bisects for the edge of a jump region between `outside` (margin ≤ 0) and `inside` (> 0).
    fn edge(&self, outside: f64, inside: f64) -> f64 {
        let (mut out, mut inn) = (outside, inside);
        for _ in 0..60 {
            let mid = 0.5 * (out + inn);
            if mid == out || mid == inn {
                break;
            }
            if jump_margin(&self.quartic_at(mid)) > 0.0 {
                inn = mid;
            } else {
                out = mid;
            }
        }
        inn
    }

    pub fn run(&self, min: f64, max: f64) -> Scan {
        let gammas = scan_gammas(min, max);
        let n = gammas.len();
        let mut values = Vec::with_capacity(n);
        let mut roots_at = Vec::with_capacity(n);
        let mut margins = Vec::with_capacity(n);
        let mut scan = Scan::default();
        let (mut prev, mut last) = (Roots::default(), Roots::default());
        for &gamma in &gammas {
            let q = self.quartic_at(gamma);
            let roots = self.roots_of(&q, &Roots::extrapolate(&prev, &last));
            (prev, last) = (last, roots);
            let margin = jump_margin(&q);
            values.push(self.value(&q, &roots));
            roots_at.push(roots);
            margins.push(Some(margin));
            // three positive roots exactly where the margin is positive
            let count = if self.by_largest_root() {
                if margin > 0.0 { 3 } else { 1 }
            } else {
                roots.len
            };
            if count > scan.most_states {
                (scan.most_states, scan.most_states_at) = (count, Some(gamma));
            }
        }
        // a jump region (or an isola) narrower than the scan's spacing: the quartic's turning
        // points straddle zero near a local maximum of the margin
        let mut regions = Vec::new();
        // jump regions the scan has seen: each run of scan points with three roots, its edges
        // found between the run's ends and their outer neighbours
        let inside = |i: usize| margins[i].is_some_and(|m| m > 0.0);
        let mut i = 0;
        while i < n {
            if !inside(i) {
                i += 1;
                continue;
            }
            let mut j = i;
            while j + 1 < n && inside(j + 1) {
                j += 1;
            }
            let lo = if i == 0 {
                gammas[0]
            } else {
                self.edge(gammas[i - 1], gammas[i])
            };
            let hi = if j + 1 == n {
                gammas[n - 1]
            } else {
                self.edge(gammas[j + 1], gammas[j])
            };
            regions.push((lo, hi));
            i = j + 1;
        }
        for i in local_maxima(&margins, REFINED_MAXIMA) {
            if margins[i].is_some_and(|m| m > 0.0) {
                continue;
            }
            let (lo, hi) = bracket(&gammas, i);
            // only the sign matters: a loose search, stopped at the first positive margin
            let mut inside = None;
            brent_min(
                |t| {
                    if inside.is_some() {
                        return f64::NEG_INFINITY;
                    }
                    let m = jump_margin(&self.quartic_at(t.exp()));
                    if m > 0.0 {
                        inside = Some(t.exp());
                    }
                    -m
                },
                lo.ln(),
                hi.ln(),
                0.0,
                MARGIN_LN_TOL,
                MARGIN_EVALS,
            );
            if let Some(g) = inside {
                let roots = self.cf.roots(self.cf.derived().omega(g));
                if roots.len > scan.most_states {
                    (scan.most_states, scan.most_states_at) = (roots.len, Some(g));
                }
                regions.push((self.edge(lo, g), self.edge(hi, g)));
            }
        }
        if self.objective == Objective::Solutions {
            return scan;
        }
        scan.candidates = maxima(
            &gammas,
            &values,
            |_| None,
            |i, lo, hi| {
                let hint = roots_at[i];
                let refined = maximise(lo, hi, |g| {
                    let q = self.quartic_at(g);
                    self.value(&q, &self.roots_of(&q, &hint))
                });
                refined.map(|(gamma, value)| Candidate {
                    gamma,
                    value,
                    point: None,
                })
            },
        );
        for (lo, hi) in regions {
            // inside the region the upper roots are smooth in γ; outside they do not exist
            let refined = maximise(lo, hi, |g| {
                let q = self.quartic_at(g);
                self.value(&q, &self.roots_of(&q, &Roots::default()))
            });
            scan.candidates
                .extend(refined.map(|(gamma, value)| Candidate {
                    gamma,
                    value,
                    point: None,
                }));
        }
        scan.sort();
        // the closed form's own check may refuse a root the scan counted: then the scan's
        // other points are the next candidates
        scan.reserve = gammas
            .iter()
            .zip(&values)
            .filter_map(|(&gamma, v)| v.map(|value| (gamma, value)))
            .collect();
        scan
    }
}

/// For the scaled quartic P(Y) = Y²[(Y − a)² + c²] − 1: min(P(Y1), −P(Y2)) at the turning points
/// Y1 < Y2 of P, positive exactly where P has three positive roots. Where P has no turning
/// point on Y > 0 it is continued below zero, continuously in (a, c), so that a search can
/// climb towards a jump region from outside it.
fn jump_margin(q: &Quartic) -> f64 {
    let (a, c) = (q.a, q.c);
    let p = |y: f64| {
        let t = y - a;
        y * y * (t * t + c * c) - 1.0
    };
    if a <= 0.0 {
        return -9.0 + a;
    }
    let Some((y1, y2)) = turning_points(a, c) else {
        // at a² = 8c² both turning points meet at 3a/4; as a → 0 this tends to −9
        let disc = a * a - 8.0 * c * c;
        return -p(0.75 * a).abs() + disc / (a * a + c * c);
    };
    p(y1).min(-p(y2))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::objective::OBJECTIVES;

    #[test]
    fn fast_readouts_equal_the_states_of_the_closed_form() {
        let params = DamperParams::default();
        let cf = ClosedForm::new(&params).unwrap();
        for info in &OBJECTIVES {
            if info.objective == Objective::Solutions {
                continue;
            }
            let fast = FastScan::new(cf, &params, info.objective);
            for gamma in [0.1, 0.9, 1.3, 4.0] {
                let q = fast.quartic_at(gamma);
                let roots = cf.roots(q.omega);
                let states = cf.states(&q, &roots);
                for (&x, s) in roots.as_slice().iter().zip(&states) {
                    let (a, b) = (fast.of_root(&q, x), info.objective.of_state(s));
                    assert!(
                        (a - b).abs() <= 1e-13 * b.abs(),
                        "{} at γ = {gamma}: {a} vs {b}",
                        info.name
                    );
                }
            }
        }
    }

    #[test]
    fn the_margin_is_positive_exactly_with_three_roots() {
        // a heavy ring in very viscous oil: the README's jump region γ ≈ 0.39–0.82
        let params = DamperParams {
            i3: 1.0,
            c: 1000.0,
            ..Default::default()
        };
        let cf = ClosedForm::new(&params).unwrap();
        let fast = FastScan::new(cf, &params, Objective::PeakA1);
        let mut seen = [false; 2];
        for k in 0..400 {
            let gamma = 0.2 + 0.8 * f64::from(k) / 400.0;
            let q = fast.quartic_at(gamma);
            let three = cf.roots(q.omega).len == 3;
            seen[usize::from(three)] = true;
            assert_eq!(jump_margin(&q) > 0.0, three, "γ = {gamma}");
        }
        assert_eq!(seen, [true, true]);
    }

    #[test]
    fn the_largest_root_is_the_closed_forms_largest() {
        use crate::model::closed_form::positive_roots;
        let mut seen_three = false;
        for i in 0..60 {
            for j in 0..60 {
                let a = -5.0 + 0.35 * f64::from(i);
                let c = -3.0 + 0.1 * f64::from(j);
                let all = positive_roots(a, c, &Roots::default());
                seen_three |= all.len == 3;
                let want = *all.as_slice().last().unwrap();
                for start in [None, Some(0.5 * want), Some(3.0 * want)] {
                    let got = largest_positive_root(a, c, start);
                    assert!(
                        (got - want).abs() <= 1e-13 * want,
                        "a = {a}, c = {c}: {got} vs {want}"
                    );
                }
            }
        }
        assert!(seen_three);
    }

    #[test]
    fn scan_ends_are_the_band_ends() {
        let g = scan_gammas(0.05, 5.0);
        assert_eq!((g[0], g[g.len() - 1]), (0.05, 5.0));
        assert!(g.windows(2).all(|w| w[0] < w[1]));
    }
}
