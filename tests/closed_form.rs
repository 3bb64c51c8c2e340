//! model docs §8 checks of the friction element and the paper's closed form, each against an
//! independent computation.

mod common;
use common::*;

use damper_explorer::model::closed_form::{
    ClosedForm, PaperRouteFailure, Roots, positive_roots, route_on,
};
use damper_explorer::model::friction::Friction;
use damper_explorer::model::grid::{CurveSpec, GammaGrid, Solver};
use damper_explorer::model::solver::{SolverSpec, solve_curve};
use damper_explorer::model::{Backbone, DamperParams};
use std::f64::consts::PI;

/// `n` values from `lo` to `hi`, evenly spaced in log.
fn log_spaced(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| (lo.ln() + (hi / lo).ln() * i as f64 / (n - 1) as f64).exp())
        .collect()
}

#[test]
fn derived_quantities_of_the_paper_by_hand() {
    let d = DamperParams::default().derived().unwrap();
    // k1 = G h1 = 8e10 · 0.003, k2 = 8e10 · 0.006
    assert_rel!(d.k1, 2.4e8, 1e-14);
    assert_rel!(d.k2, 4.8e8, 1e-14);
    // β = μ p R / 6 = 0.2 · 0.6e5 · 0.08 / 6 = 160
    assert_rel!(d.beta, 160.0, 1e-14);
    // κ1 = 2β(k1 + k2)/(k1 k2) = 320 · 7.2e8 / 1.152e17 = 2e-6
    assert_rel!(d.kappa1, 2.0e-6, 1e-14);
    // ν = 3/(2π μ p R³) = 3/(2π · 12000 · 5.12e-4) = 3/(12.288 π)
    let nu = 3.0 / (12.288 * PI);
    assert_rel!(d.nu, nu, 1e-14);
    assert_rel!(d.ms, 12.288 * PI / 3.0, 1e-14); // ≈ 12.868 N m
    // η3 = κ1 ν²/6
    assert_rel!(d.eta3, 2.0e-6 * nu * nu / 6.0, 1e-14);
    assert_rel!(d.phi_s, 2.0e-6 / 3.0, 1e-14);
    // κ = 2√2/(3π√η3)
    assert_rel!(
        d.kappa,
        2.0 * 2f64.sqrt() / (3.0 * PI * (2.0e-6 * nu * nu / 6.0).sqrt()),
        1e-14
    );
    // Iz = 0.35 · 0.09 / 0.44, p1 = C/I1, n = C/I3, z = M0/I1
    assert_rel!(d.iz, 0.0315 / 0.44, 1e-14);
    assert_rel!(d.p1, 1.0 / 0.35, 1e-14);
    assert_rel!(d.n, 1.0 / 0.002, 1e-14);
    assert_rel!(d.z, 100.0 / 0.35, 1e-14);
    // k = π G d⁴/(32 l) = π · 8e10 · 9.150625e-6 / 0.48
    let k = PI * 8e10 * 9.150625e-6 / 0.48;
    assert_rel!(d.k, k, 1e-13);
    assert_rel!(d.omega0, (k * 0.44 / 0.0315).sqrt(), 1e-13);
    assert_rel!(d.phi_st, 100.0 / k, 1e-13);
}

/// (1/π)∮ M (cos θ, sin θ) dθ by composite Simpson on each branch, through the public Masing
/// branch torque: independent of the element's own quadrature and of the closed form.
fn simpson_describing(f: &Friction, a1: f64, breaks: &[f64]) -> (f64, f64) {
    let mut edges = vec![0.0];
    edges.extend(breaks.iter().copied().filter(|&b| b > 0.0 && b < PI));
    edges.push(PI);
    let (mut c, mut s) = (0.0, 0.0);
    for half in 0..2 {
        for w in edges.windows(2) {
            let (lo, hi) = (w[0] + half as f64 * PI, w[1] + half as f64 * PI);
            let n = 2000;
            let h = (hi - lo) / n as f64;
            for i in 0..=n {
                let t = lo + i as f64 * h;
                let weight = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                // θ in (0, π): φ1 falls (descending); in (π, 2π): it rises
                let m = f.loop_torque(a1, a1 * t.cos(), half == 1);
                c += weight * h / 3.0 * m * t.cos();
                s += weight * h / 3.0 * m * t.sin();
            }
        }
    }
    (c / PI, s / PI)
}

#[test]
fn describing_function_quadrature_equals_closed_form() {
    let d = DamperParams::default().derived().unwrap();
    let f = Friction::new(&d, Backbone::Microslip);
    let kappa = 2.0 * 2f64.sqrt() / (3.0 * PI * d.eta3.sqrt());
    for a1 in log_spaced(1e-9, 1e-3, 25) {
        let (cq, sq) = f.describing_quadrature(a1);
        let (cs, ss) = simpson_describing(&f, a1, &[]);
        let (c_exact, s_exact) = (2.0 * kappa * a1.sqrt(), -kappa * a1.sqrt());
        assert_rel!(cq, c_exact, 1e-9, "Cm at A1 = {a1:e}: {cq} vs {c_exact}");
        assert_rel!(sq, s_exact, 1e-9, "Sm at A1 = {a1:e}: {sq} vs {s_exact}");
        assert_rel!(
            cs,
            c_exact,
            1e-9,
            "Simpson Cm at A1 = {a1:e}: {cs} vs {c_exact}"
        );
        assert_rel!(
            ss,
            s_exact,
            1e-9,
            "Simpson Sm at A1 = {a1:e}: {ss} vs {s_exact}"
        );
    }
}

#[test]
fn capped_describing_function_closed_form_equals_quadrature() {
    let d = DamperParams::default().derived().unwrap();
    let f = Friction::new(&d, Backbone::Capped);
    for a1 in log_spaced(1e-9, 1e-3, 25) {
        let (c, s) = f.describing(a1);
        let (cq, sq) = f.describing_quadrature(a1);
        // the kink where the Masing increment reaches 2Ms: A1 sin²(θ/2) = φs
        let kink = if a1 > d.phi_s {
            2.0 * (d.phi_s / a1).sqrt().asin()
        } else {
            PI
        };
        let (cs, ss) = simpson_describing(&f, a1, &[kink]);
        for (got, want, what) in [
            (c, cq, "Cm"),
            (s, sq, "Sm"),
            (cs, c, "Simpson Cm"),
            (ss, s, "Simpson Sm"),
        ] {
            assert_rel!(got, want, 1e-9, "{what} at A1 = {a1:e}: {got} vs {want}");
        }
        let (dc, ds) = f.describing_derivative(a1);
        let (dcq, dsq) = f.describing_derivative_quadrature(a1);
        assert_rel!(dc, dcq, 1e-9, "derivative at {a1:e}");
        assert_rel!(ds, dsq, 1e-9, "derivative at {a1:e}");
        // and against a central difference of the closed form
        let h = 1e-6 * a1;
        let (cp, sp) = f.describing(a1 + h);
        let (cm, sm) = f.describing(a1 - h);
        assert_rel!(dc, (cp - cm) / (2.0 * h), 1e-6, "dCm/dA1 at {a1:e}");
        assert_rel!(ds, (sp - sm) / (2.0 * h), 1e-6, "dSm/dA1 at {a1:e}");
        // gross slip: never beyond Ms
        assert!(f.torque_amplitude(a1) <= d.ms * (1.0 + 1e-15));
    }
}

#[test]
fn capped_tends_to_microslip_as_ms_grows() {
    let d = DamperParams::default().derived().unwrap();
    let micro = Friction::new(&d, Backbone::Microslip);
    let a1 = 1e-4; // 150 φs: deep in gross slip for the paper's Ms
    let mut last_gap = f64::INFINITY;
    for scale in [1.0, 10.0, 100.0, 1e4] {
        let mut capped = Friction::new(&d, Backbone::Capped);
        capped.ms *= scale;
        capped.phi_s *= scale * scale; // φs = 2η3 Ms²
        let gap = rel(capped.describing(a1).0, micro.describing(a1).0);
        assert!(
            gap < last_gap || gap == 0.0,
            "gap {gap} did not shrink at ×{scale}"
        );
        last_gap = gap;
    }
    assert!(last_gap < 1e-12, "{last_gap}");
}

#[test]
fn loop_area_equals_pi_s_a1() {
    let d = DamperParams::default().derived().unwrap();
    for backbone in [Backbone::Microslip, Backbone::Capped] {
        let f = Friction::new(&d, backbone);
        for a1 in [1e-7, 2e-6, 5e-5] {
            let pts = f.loop_points(a1, 20_000);
            // shoelace: the loop runs clockwise in (φ, M), so the area is minus the signed one
            let area: f64 = -0.5
                * pts
                    .iter()
                    .zip(pts.iter().cycle().skip(1))
                    .map(|(p, q)| p[0] * q[1] - q[0] * p[1])
                    .sum::<f64>();
            let want = PI * f.describing_quadrature(a1).1.abs() * a1;
            assert_rel!(area, want, 1e-6, "{backbone} A1 = {a1:e}: {area} vs {want}");
            assert_rel!(f.energy_per_cycle(a1), want, 1e-9);
        }
    }
}

/// The four steady-state equations of model docs §4 as printed there (ϕ1, ϕ2 form), each divided
/// by the sum of its terms' magnitudes.
fn model_residuals(
    p: &DamperParams,
    gamma: f64,
    s: &damper_explorer::model::steady::SteadyState,
) -> [f64; 4] {
    let d = p.derived().unwrap();
    let kappa = 2.0 * 2f64.sqrt() / (3.0 * PI * d.eta3.sqrt());
    let (cm, sm) = (2.0 * kappa * s.amp1.sqrt(), -kappa * s.amp1.sqrt());
    let w = gamma * d.omega0;
    let (p1, n, iz, z) = (
        p.c / p.i1,
        p.c / p.i3,
        p.i1 * p.i2 / (p.i1 + p.i2),
        p.m0 / p.i1,
    );
    let (a1, a2, f1, f2) = (s.amp1, s.amp2, s.phase1, s.phase2);
    let eqs = [
        [p1 * w * a2 * f2.cos(), -sm / iz, -z * f1.sin()],
        [-a1 * w * w, p1 * w * a2 * f2.sin() + cm / iz, -z * f1.cos()],
        [n * w * a2, sm * f2.cos() / p.i2, -cm * f2.sin() / p.i2],
        [w * w * a2, cm * f2.cos() / p.i2, sm * f2.sin() / p.i2],
    ];
    eqs.map(|t| (t[0] + t[1] + t[2]).abs() / (t[0].abs() + t[1].abs() + t[2].abs()))
}

#[test]
fn every_closed_form_root_satisfies_the_four_equations() {
    let mut worst = 0.0f64;
    for spec in family_curves() {
        let cf = ClosedForm::new(&spec.params).unwrap();
        for g in log_spaced(1e-3, 1e3, 121) {
            let states = cf.solve(g);
            assert!(!states.is_empty(), "{}: no root at γ = {g}", spec.label);
            for s in &states {
                for r in model_residuals(&spec.params, g, s) {
                    worst = worst.max(r);
                    assert!(r < 1e-12, "{} γ = {g}: residual {r:e}", spec.label);
                }
            }
        }
    }
    eprintln!("worst relative residual of the four equations: {worst:e}");
}

#[test]
fn the_papers_route_against_the_robust_solver() {
    // Findings: (1) eq. 3.25 as printed is a root of the second factor of 3.24, which has no real
    // root for any of the paper's data sets; the first factor, as the text says, holds the
    // physical root. (2) Past γ ≈ 300 the shifted coefficients of 3.21–3.23 cancel: the route
    // either loses λ − p0 or returns a wrong root, where the scaled solver does not.
    let (mut broken_high, mut checked) = (0, 0);
    for spec in family_curves() {
        let cf = ClosedForm::new(&spec.params).unwrap();
        let d = *cf.derived();
        for g in log_spaced(1e-3, 1e3, 121) {
            let q = cf.quartic(d.omega(g));
            let robust: Vec<f64> = cf
                .roots(q.omega)
                .as_slice()
                .iter()
                .map(|x| x / q.w.sqrt() / d.phi_st)
                .collect();
            let route = cf.paper_route(g);
            let agrees = route.is_ok_and(|root| robust.iter().any(|&r| rel(root.a2, r) < 1e-9));
            if g <= 100.0 {
                let root =
                    route.unwrap_or_else(|e| panic!("{} γ = {g}: route failed: {e:?}", spec.label));
                assert_eq!(
                    root.factor, 1,
                    "{} γ = {g}: printed 3.25 gave a real root",
                    spec.label
                );
                assert!(
                    agrees,
                    "{} γ = {g}: paper {} vs robust {robust:?}",
                    spec.label, root.a2
                );
                checked += 1;
            } else if !agrees {
                broken_high += 1;
            }
        }
    }
    assert!(
        broken_high > 0,
        "the route was expected to break down at high γ"
    );
    eprintln!(
        "paper's route: agrees at all {checked} points with γ ≤ 100; fails or disagrees at {broken_high} points above"
    );
}

/// The zeros of `p` on (0, hi], by sign changes on a grid of n intervals and bisection:
/// independent of the solvers' algebra.
fn zeros_by_sign_changes(p: impl Fn(f64) -> f64, hi: f64, n: usize) -> Vec<f64> {
    let at = |i: usize| hi * i as f64 / n as f64;
    let mut out = Vec::new();
    for i in 1..n {
        let (mut lo, mut up) = (at(i), at(i + 1));
        if p(lo).signum() == p(up).signum() {
            continue;
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + up);
            if p(mid).signum() == p(lo).signum() {
                lo = mid;
            } else {
                up = mid;
            }
        }
        out.push(0.5 * (lo + up));
    }
    out
}

/// The positive roots of a⁴ + t1 a³ + u a² + m on (0, 100].
fn positive_quartic_roots(t1: f64, u: f64, m: f64) -> Vec<f64> {
    zeros_by_sign_changes(|a| ((a + t1) * a + u) * a * a + m, 100.0, 200_000)
}

#[test]
fn the_roots_of_the_scaled_quartic_for_either_sign_of_a() {
    // P(Y) = Y²[(Y − a)² + c²] − 1: a < 0 (one root) is not reached by the data sets above; every
    // positive root against sign changes on a fine grid, with and without a hint
    let mut checked = 0;
    for &a in &[-8.0, -1.0, -0.05, 0.0, 0.5, 2.0, 3.0, 6.0] {
        for &c in &[0.05, 0.3, 1.0, 4.0] {
            let want =
                zeros_by_sign_changes(|y| y * y * ((y - a) * (y - a) + c * c) - 1.0, 20.0, 400_000);
            let cold = positive_roots(a, c, &Roots::default());
            let warm = positive_roots(a, c, &cold);
            for got in [cold, warm] {
                assert_eq!(got.len, want.len(), "a = {a}, c = {c}: {got:?} vs {want:?}");
                for (g, w) in got.as_slice().iter().zip(&want) {
                    assert_rel!(*g, *w, 1e-9, "a = {a}, c = {c}: {got:?} vs {want:?}");
                }
            }
            checked += want.len();
        }
    }
    assert!(checked >= 32, "{checked}");
}

#[test]
fn the_papers_route_on_quartics_that_reach_each_of_its_branches() {
    // No data set reaches eq. 3.25 as printed (see the test above); these quartics do. Each
    // root the route gives must be a positive root of the quartic, and it must hold it in the
    // factor it names.
    for (t1, u, m, factor) in [
        (1.0, 1.0, -1.0, 2),
        (1.0, 5.0, -1.0, 2),
        (1.0, -2.0, -1.0, 1),
    ] {
        let root = route_on(t1, u, m).unwrap_or_else(|e| panic!("({t1}, {u}, {m}): {e:?}"));
        let roots = positive_quartic_roots(t1, u, m);
        assert!(
            roots.iter().any(|&r| rel(root.a2, r) < 1e-10),
            "({t1}, {u}, {m}): {} is not among {roots:?}",
            root.a2
        );
        assert_eq!(root.factor, factor, "({t1}, {u}, {m})");
    }
    // q0 = 0 (t1 = 0): λ = p0 and eq. 3.24's square root vanishes
    assert_eq!(
        route_on(0.0, 1.0, -1.0),
        Err(PaperRouteFailure::NegativeLambdaMinusP0)
    );
    // a positive-definite quartic: the resolvent cubic's three real roots
    assert_eq!(
        route_on(1.0, 1.0, 0.5),
        Err(PaperRouteFailure::ThreeRealResolventRoots)
    );
    // two negative roots and a complex pair: 3.25 lands below zero
    assert_eq!(
        route_on(1.0, -2.0, 0.5),
        Err(PaperRouteFailure::NonPositiveRoot)
    );
}

#[test]
fn the_papers_route_never_returns_a_number_that_is_not_a_root() {
    // Over a grid of quartics, cancelling ones included (t1 → 0 makes q0 vanish and 3.25 divide
    // by a square root of round-off), every root the route returns is a positive root, and a
    // quartic with a positive root (m < 0 always has one) that the route misses says why.
    let mut reached = std::collections::BTreeSet::new();
    let mut roots_checked = 0;
    for &t1 in &[-8.0, -1.0, -1e-3, 0.0, 1e-9, 1e-3, 1.0, 8.0] {
        for &u in &[-20.0, -2.0, 0.0, 0.5, 2.0, 20.0] {
            for &m in &[-100.0, -1.0, -1e-3, 1e-3, 1.0, 100.0] {
                match route_on(t1, u, m) {
                    Ok(root) => {
                        let roots = positive_quartic_roots(t1, u, m);
                        assert!(
                            roots.iter().any(|&r| rel(root.a2, r) < 1e-8),
                            "({t1}, {u}, {m}): {} is not among {roots:?}",
                            root.a2
                        );
                        roots_checked += 1;
                        reached.insert(format!("factor {}", root.factor));
                    }
                    Err(e) => {
                        reached.insert(format!("{e:?}"));
                    }
                }
            }
        }
    }
    assert!(roots_checked > 50, "{roots_checked}");
    // every branch but ComplexRoot: with one real resolvent root the quartic has exactly two real
    // roots, so one factor of 3.24 is real (only round-off could reach it)
    for want in [
        "factor 1",
        "factor 2",
        "ThreeRealResolventRoots",
        "NegativeLambdaMinusP0",
        "NonPositiveRoot",
        "NewtonDiverged",
    ] {
        assert!(reached.contains(want), "{want} not reached: {reached:?}");
    }
}

#[test]
fn mu_and_p_enter_only_through_their_product() {
    let a = DamperParams {
        mu: 0.2,
        p: 0.6e5,
        ..Default::default()
    };
    let b = DamperParams {
        mu: 0.4,
        p: 0.3e5,
        ..Default::default()
    };
    let grid = GammaGrid::new(0.05, 5.0, 300, false).unwrap();
    for solver in [Solver::ClosedForm, Solver::HarmonicBalance] {
        let ca = solve_curve(
            &CurveSpec {
                label: "a".into(),
                params: a,
            },
            &grid,
            &SolverSpec::from(Some(solver)),
        )
        .unwrap();
        let cb = solve_curve(
            &CurveSpec {
                label: "b".into(),
                params: b,
            },
            &grid,
            &SolverSpec::from(Some(solver)),
        )
        .unwrap();
        assert_eq!((ca.points.len(), cb.points.len()), (grid.n, grid.n));
        for (pa, pb) in ca.points.iter().zip(&cb.points) {
            assert_eq!(pa.solutions.len(), pb.solutions.len());
            for (sa, sb) in pa.solutions.iter().zip(&pb.solutions) {
                let context = || format!("γ = {}", pa.gamma);
                assert_rel!(sa.a1, sb.a1, 1e-10, "{}", context());
                assert_rel!(sa.a2, sb.a2, 1e-10, "{}", context());
            }
        }
    }
}

#[test]
fn three_roots_are_found_when_they_exist() {
    // A heavy ring in very viscous oil (I3 = 1, C = 1000) gives a jump region.
    let p = common::heavy_ring();
    let cf = ClosedForm::new(&p).unwrap();
    let counts: Vec<usize> = log_spaced(0.05, 5.0, 200)
        .iter()
        .map(|&g| cf.solve(g).len())
        .collect();
    assert!(counts.contains(&3), "{counts:?}");
    assert!(counts.iter().all(|&c| c == 1 || c == 3), "{counts:?}");
    // With three positive roots the quartic's four roots are all real (P(0) = −1 and P → ∞ as
    // Y → −∞ add a negative one), so Ferrari's resolvent cubic has three real roots: the
    // paper's Cardano step (3.31) cannot apply, and its route must say so.
    for (&g, _) in log_spaced(0.05, 5.0, 200)
        .iter()
        .zip(&counts)
        .filter(|&(_, &c)| c == 3)
    {
        assert_eq!(
            cf.paper_route(g),
            Err(PaperRouteFailure::ThreeRealResolventRoots),
            "γ = {g}"
        );
    }
}

#[test]
fn warm_started_sweeps_find_the_same_roots_as_cold_solves() {
    // Newton starts from the previous γ's roots along a sweep; it must land on the same roots
    let grid = GammaGrid::new(0.05, 5.0, 700, true).unwrap();
    let heavy = common::heavy_ring();
    for params in [DamperParams::default(), heavy] {
        let spec = CurveSpec {
            label: "w".into(),
            params,
        };
        let curve = solve_curve(&spec, &grid, &SolverSpec::from(Some(Solver::ClosedForm))).unwrap();
        assert_eq!(curve.points.len(), grid.n);
        let cf = ClosedForm::new(&params).unwrap();
        for p in &curve.points {
            let cold = cf.solve(p.gamma);
            assert_eq!(p.solutions.len(), cold.len(), "γ = {}", p.gamma);
            for (w, c) in p.solutions.iter().zip(&cold) {
                let context = || format!("γ = {}", p.gamma);
                assert_rel!(w.a1, c.a1, 1e-13, "{}", context());
                assert_rel!(w.a2, c.a2, 1e-13, "{}", context());
            }
        }
    }
}

#[test]
#[should_panic(expected = "d.ms = 1.5 against 1.0 = 1: relative gap 5.000e-1, allowed 1e-1. at M0")]
fn assert_rel_says_both_values_their_gap_and_the_context() {
    struct D {
        ms: f64,
    }
    let d = D { ms: 1.5 };
    assert_rel!(d.ms, 1.0, 0.2 * 3.0);
    assert_rel!(d.ms, 1.0, 0.1, "at M{}", 0);
}
