//! The general harmonic balance, continuation and stability (model docs §4, §8) against the
//! closed form, finite differences and the energy balance.

mod common;
use common::*;

use damper_explorer::model::closed_form::ClosedForm;
use damper_explorer::model::grid::{CurveSpec, GammaGrid, Solver};
use damper_explorer::model::harmonic::{self, Hb};
use damper_explorer::model::solver::{SolverSpec, solve_curve};
use damper_explorer::model::steady::engine_work;
use damper_explorer::model::{Backbone, Coupling, DamperParams};
use damper_explorer::numerics::continuation;
use nalgebra::Vector4;

fn assert_matches_closed_form(hb: &Hb, cf: &ClosedForm, grid: &GammaGrid, tol: f64, what: &str) {
    let points = harmonic::sweep(hb, grid).unwrap();
    for p in &points {
        let exact = cf.solve(p.gamma);
        assert_eq!(p.solutions.len(), exact.len(), "{what}: γ = {}", p.gamma);
        for (s, e) in p.solutions.iter().zip(&exact) {
            assert_rel!(
                s.a1,
                e.a1,
                tol,
                "{what} γ = {}: a1 {} vs {}",
                p.gamma,
                s.a1,
                e.a1
            );
            assert_rel!(
                s.a2,
                e.a2,
                tol,
                "{what} γ = {}: a2 {} vs {}",
                p.gamma,
                s.a2,
                e.a2
            );
            assert!((s.phase1 - e.phase1).abs() < 1e-7 && (s.phase2 - e.phase2).abs() < 1e-7);
        }
    }
}

#[test]
fn hb_equals_the_closed_form_for_every_figure() {
    let grid = GammaGrid::new(0.05, 5.0, 200, false).unwrap();
    for spec in family_curves() {
        let hb = Hb::new(&spec.params).unwrap();
        let cf = ClosedForm::new(&spec.params).unwrap();
        assert_matches_closed_form(&hb, &cf, &grid, 1e-8, &spec.label);
    }
}

#[test]
fn capped_far_inside_microslip_equals_the_closed_form() {
    // M0 = 1 N m keeps every loop below Ms: the cap is never reached
    let p = DamperParams {
        m0: 1.0,
        ..Default::default()
    };
    let capped = DamperParams {
        backbone: Backbone::Capped,
        ..p
    };
    let grid = GammaGrid::new(0.05, 5.0, 100, false).unwrap();
    let curve = solve_curve(
        &CurveSpec {
            label: "c".into(),
            params: capped,
        },
        &grid,
        &SolverSpec::first_harmonic(),
    )
    .unwrap();
    assert_eq!(curve.solver, Solver::HarmonicBalance);
    let cf = ClosedForm::new(&p).unwrap();
    assert_eq!(curve.points.len(), grid.n);
    for pt in &curve.points {
        let exact = cf.solve(pt.gamma);
        assert_eq!(pt.solutions.len(), exact.len());
        for (s, e) in pt.solutions.iter().zip(&exact) {
            assert!(s.within_microslip, "γ = {} left microslip", pt.gamma);
            let context = || format!("γ = {}", pt.gamma);
            assert_rel!(s.a2, e.a2, 1e-8, "{}", context());
            assert_rel!(s.a1, e.a1, 1e-8, "{}", context());
        }
    }
}

#[test]
fn capped_tends_to_the_microslip_curve_as_ms_grows() {
    let p = DamperParams::default();
    let capped = DamperParams {
        backbone: Backbone::Capped,
        ..p
    };
    let cf = ClosedForm::new(&p).unwrap();
    let grid = GammaGrid::new(0.3, 3.0, 40, false).unwrap();
    let mut hb = Hb::new(&capped).unwrap();
    hb.friction.ms *= 1e4;
    hb.friction.phi_s *= 1e8; // φs = 2η3 Ms²
    assert_matches_closed_form(&hb, &cf, &grid, 1e-8, "Ms × 1e4");
}

#[test]
fn jacobian_equals_finite_differences() {
    for p in variants() {
        let (coupling, backbone) = (p.coupling, p.backbone);
        let hb = Hb::new(&p).unwrap();
        let omega = 0.9 * hb.derived.omega0;
        // a point off the solution, with A1 deep in gross slip and one inside microslip
        for u in [
            Vector4::new(3.0, -1.0, 0.5, 2.0),
            Vector4::new(0.01, 0.02, -0.3, 0.1),
        ] {
            let lin = hb.linearise(&u, omega);
            for k in 0..5 {
                let h = 1e-6;
                let (fp, fm) = if k < 4 {
                    let mut e = Vector4::zeros();
                    e[k] = h * (1.0 + u[k].abs());
                    let step = e[k];
                    let (a, b) = (
                        hb.linearise(&(u + e), omega).f,
                        hb.linearise(&(u - e), omega).f,
                    );
                    ((a - b) / (2.0 * step), lin.j.column(k).into_owned())
                } else {
                    let dw = h * omega;
                    let (a, b) = (
                        hb.linearise(&u, omega + dw).f,
                        hb.linearise(&u, omega - dw).f,
                    );
                    ((a - b) / (2.0 * dw), lin.df_domega)
                };
                let scale = fm.norm().max(lin.j.norm() * 1e-3);
                assert!(
                    (fp - fm).norm() < 1e-6 * scale,
                    "{coupling}+{backbone} column {k}: fd {fp} vs {fm}"
                );
            }
        }
    }
}

#[test]
fn energy_balance_of_every_hb_solution() {
    let grid = GammaGrid::new(0.05, 5.0, 60, false).unwrap();
    for p in variants() {
        let (coupling, backbone) = (p.coupling, p.backbone);
        let hb = Hb::new(&p).unwrap();
        let curve = solve_curve(
            &CurveSpec {
                label: "e".into(),
                params: p,
            },
            &grid,
            &SolverSpec::from(Some(Solver::HarmonicBalance)),
        )
        .unwrap();
        assert_eq!(curve.points.len(), grid.n);
        for pt in &curve.points {
            for s in &pt.solutions {
                let input = engine_work(s, &p, &hb.friction);
                let out = s.energy_discs + s.energy_oil;
                assert_rel!(
                    out,
                    input,
                    1e-9,
                    "{coupling}+{backbone} γ = {}: {out} vs {input}",
                    pt.gamma
                );
                if coupling == Coupling::Housing {
                    assert!(s.energy_oil >= 0.0);
                }
            }
        }
    }
}

#[test]
fn printed_coupling_feeds_energy_in_above_resonance() {
    // model docs §4a: with the printed equations the oil's work turns negative for γ above ≈ 1
    let cf = ClosedForm::new(&DamperParams::default()).unwrap();
    let low = cf.solve(0.5)[0].energy_oil;
    let high = cf.solve(2.0)[0].energy_oil;
    assert!(low > 0.0 && high < 0.0, "{low} {high}");
}

/// A parameter set with three steady states over the widest γ range: a small search over the
/// directions the model docs name (heavy ring, viscous oil, low μp).
fn three_root_params() -> (DamperParams, Vec<f64>) {
    let grid = GammaGrid::new(0.05, 2.0, 400, false).unwrap();
    let mut best: Option<(DamperParams, Vec<f64>)> = None;
    for i3 in [0.1, 1.0, 10.0] {
        for c in [100.0, 1000.0] {
            for p in [6e4, 6e3] {
                let params = DamperParams {
                    i3,
                    c,
                    p,
                    ..Default::default()
                };
                let cf = ClosedForm::new(&params).unwrap();
                let gs: Vec<f64> = grid
                    .values()
                    .into_iter()
                    .filter(|&g| cf.solve(g).len() == 3)
                    .collect();
                if best.as_ref().is_none_or(|(_, b)| gs.len() > b.len()) {
                    best = Some((params, gs));
                }
            }
        }
    }
    best.unwrap()
}

#[test]
fn continuation_through_folds_finds_all_three_solutions() {
    let (params, three) = three_root_params();
    assert!(three.len() > 10, "no jump region found: {three:?}");
    let hb = Hb::new(&params).unwrap();
    let cf = ClosedForm::new(&params).unwrap();
    let grid = GammaGrid::new(0.05, 2.0, 400, false).unwrap();
    let trace =
        continuation::trace(&hb, grid.min, grid.max, &continuation::Options::default()).unwrap();
    assert!(trace.folds.len() >= 2, "folds: {:?}", trace.folds);
    let points = harmonic::sweep(&hb, &grid).unwrap();
    let spec = CurveSpec {
        label: "cf".into(),
        params,
    };
    let closed = solve_curve(&spec, &grid, &SolverSpec::from(Some(Solver::ClosedForm))).unwrap();
    let (mut seen_three, mut upper_hopf) = (0, 0);
    for (p, c) in points.iter().zip(&closed.points) {
        let exact = cf.solve(p.gamma);
        assert_eq!(p.solutions.len(), exact.len(), "γ = {}", p.gamma);
        for (s, ce) in p.solutions.iter().zip(&c.solutions) {
            assert_eq!(
                s.stable, ce.stable,
                "γ = {}: the solvers disagree on stability",
                p.gamma
            );
        }
        for (s, e) in p.solutions.iter().zip(&exact) {
            assert_rel!(s.a2, e.a2, 1e-7, "γ = {}: {} vs {}", p.gamma, s.a2, e.a2);
        }
        if p.solutions.len() == 3 {
            seen_three += 1;
            let st: Vec<_> = p.solutions.iter().map(|s| s.stable).collect();
            let eig: Vec<_> = p
                .solutions
                .iter()
                .map(|s| hb.eigenvalues(&hb.vector_of(s), s.omega).unwrap())
                .collect();
            // the lower branch is stable, the middle one a saddle (a real eigenvalue > 0)
            assert_eq!(st[0], Some(true), "γ = {}: {st:?}", p.gamma);
            assert_eq!(st[1], Some(false), "γ = {}: middle branch {st:?}", p.gamma);
            assert!(
                eig[1].iter().any(|e| e.re > 0.0 && e.im == 0.0),
                "γ = {}: {:?}",
                p.gamma,
                eig[1]
            );
            // the upper branch loses stability near its fold through a complex pair (a Hopf
            // point of the slow flow: amplitude-modulated motion), never through a real one
            if st[2] == Some(false) {
                upper_hopf += 1;
                assert!(
                    eig[2].iter().all(|e| e.re <= 0.0 || e.im != 0.0),
                    "γ = {}: {:?}",
                    p.gamma,
                    eig[2]
                );
            }
        }
    }
    assert_eq!(seen_three, three.len());
    eprintln!("upper branch unstable (Hopf) at {upper_hopf} of {seen_three} γ with three states");
}

#[test]
fn hb_works_for_every_coupling_and_backbone() {
    let grid = GammaGrid::new(0.05, 5.0, 120, true).unwrap();
    for p in variants() {
        let (coupling, backbone) = (p.coupling, p.backbone);
        let c = solve_curve(
            &CurveSpec {
                label: "x".into(),
                params: p,
            },
            &grid,
            &SolverSpec::from(Some(Solver::HarmonicBalance)),
        )
        .unwrap();
        assert_eq!(c.points.len(), grid.n);
        for pt in &c.points {
            assert!(
                !pt.solutions.is_empty(),
                "{coupling}+{backbone}: none at γ = {}",
                pt.gamma
            );
            for s in &pt.solutions {
                assert!(s.is_finite() && s.a1 > 0.0 && s.a2 > 0.0);
                assert!(
                    s.stable.is_some(),
                    "{coupling}+{backbone} γ = {}: undecided",
                    pt.gamma
                );
            }
        }
    }
}
