//! Multi-harmonic balance against independent computations: first-harmonic balance at H = 1,
//! finite differences of its residual, and the time-domain simulation (model docs §8, §9).

mod common;
use common::*;

use damper_explorer::model::grid::{CurveSpec, GammaGrid, Solver};
use damper_explorer::model::harmonic::Hb;
use damper_explorer::model::mhb::{Layout, Mhb, MhbSettings, Want};
use damper_explorer::model::solver::{SolverSpec, solve_curve, solver_for};
use damper_explorer::model::steady::SteadyState;
use damper_explorer::model::time_domain::{SimOptions, SimResult, Start, simulate};
use damper_explorer::model::{Backbone, DamperParams};
use damper_explorer::numerics::control::Control;
use nalgebra::DVector;

fn mhb_spec(harmonics: Option<usize>) -> SolverSpec {
    SolverSpec {
        kind: Some(Solver::MultiHarmonic),
        mhb: MhbSettings {
            harmonics,
            ..MhbSettings::default()
        },
        ..SolverSpec::default()
    }
}

fn sim(p: &DamperParams, gamma: f64) -> SimResult {
    simulate(p, gamma, &SimOptions::default(), &Control::default()).unwrap()
}

/// The simulation started on a balance's motion, for at most `periods` periods.
fn started_on(p: &DamperParams, gamma: f64, s: &SteadyState, periods: usize) -> SimResult {
    let opts = SimOptions {
        periods_max: periods,
        start: Start::Harmonic {
            a1: s.a1,
            phase1: s.phase1,
            a2: s.a2,
            phase2: s.phase2,
        },
        ..Default::default()
    };
    simulate(p, gamma, &opts, &Control::default()).unwrap()
}

/// The solution nearest the simulated one in a1.
fn nearest<'a>(sols: &'a [SteadyState], r: &SimResult) -> &'a SteadyState {
    sols.iter()
        .min_by(|a, b| (a.a1 - r.a1).abs().total_cmp(&(b.a1 - r.a1).abs()))
        .expect("a solution")
}

#[test]
fn one_harmonic_is_first_harmonic_balance() {
    // with H = 1 the Galerkin equations are the four steady-state equations; the torque's
    // first harmonic by AFT is the closed-form describing function, so the two solutions agree
    // to round-off, for every coupling and backbone, in and past gross slip
    for p in variants() {
        let hb = solver_for(&p, &SolverSpec::from(Some(Solver::HarmonicBalance))).unwrap();
        let mhb = solver_for(&p, &mhb_spec(Some(1))).unwrap();
        for g in [0.2, 0.7, 0.95, 1.3, 3.0] {
            let (a, b) = (hb.solve_at(g), mhb.solve_at(g));
            assert_eq!(a.solutions.len(), b.solutions.len(), "{p:?} γ = {g}");
            for (x, y) in a.solutions.iter().zip(&b.solutions) {
                let context = || format!("{:?}+{:?} γ = {g}", p.coupling, p.backbone);
                assert_rel!(y.a1, x.a1, 1e-9, "{}", context());
                assert_rel!(y.a2, x.a2, 1e-9, "{}", context());
                assert!((y.phase1 - x.phase1).abs() < 1e-9 && (y.phase2 - x.phase2).abs() < 1e-9);
            }
        }
    }
}

/// The balance's Jacobian against central differences of its residual, at a solution and off
/// it (where the torque's dependence is a different mix of branches).
fn check_jacobian(m: &Mhb, lay: &Layout, u: &DVector<f64>, omega: f64, what: &str) {
    let e = m.evaluate(lay, u, omega, Want::Jacobian);
    let j = e.j.unwrap();
    let scale = j.norm();
    for col in 0..lay.dim() {
        let h = 1e-6 * u.norm() / (lay.dim() as f64).sqrt();
        let mut up = u.clone();
        up[col] += h;
        let mut dn = u.clone();
        dn[col] -= h;
        let fd = (m.evaluate(lay, &up, omega, Want::Residual).f
            - m.evaluate(lay, &dn, omega, Want::Residual).f)
            / (2.0 * h);
        let err = (fd - j.column(col)).norm();
        assert!(
            err < 1e-5 * scale,
            "{what}: column {col} off by {err:e} (‖J‖ = {scale:e})"
        );
    }
}

#[test]
fn the_balance_jacobian_equals_central_differences() {
    let cases = [
        ("microslip", DamperParams::default(), 0.5),
        (
            "capped past gross slip",
            DamperParams {
                backbone: Backbone::Capped,
                ..Default::default()
            },
            0.3,
        ),
        (
            "capped ratcheting",
            DamperParams {
                backbone: Backbone::Capped,
                mm: 25.0,
                ..Default::default()
            },
            0.6,
        ),
        (
            "housing, a mean torque, microslip",
            DamperParams {
                mm: 20.0,
                coupling: damper_explorer::model::Coupling::Housing,
                ..Default::default()
            },
            0.8,
        ),
    ];
    for (what, p, g) in cases {
        let m = Mhb::new(&p, MhbSettings::default()).unwrap();
        let omega = g * m.derived.omega0;
        let (_, found) = m.solve_at(g);
        let s = &found[0];
        check_jacobian(&m, &s.lay, &s.u, omega, what);
        // and off the solution: every coefficient moved a little
        let off = DVector::from_fn(s.u.len(), |i, _| {
            s.u[i] * (1.0 + 0.03 * ((i * 7919) % 13) as f64 / 13.0)
        });
        check_jacobian(&m, &s.lay, &off, omega, what);
    }
}

#[test]
fn multi_harmonic_curves_follow_the_simulation() {
    // measured worst relative gap of a1 and a2 over 40 log-spaced γ in 0.05–5, default
    // tolerance: 0.27 % (paper's data, both couplings), 0.25 % (capped); here a few γ of each
    // family and variant, each to 1 %
    let gammas = [0.07, 0.25, 0.5, 0.9, 1.6];
    let mut worst = 0.0f64;
    let mut specs = family_curves();
    specs.extend(variants().into_iter().map(|params| CurveSpec {
        label: "variant".into(),
        params,
    }));
    for spec in specs {
        let solver = solver_for(&spec.params, &mhb_spec(None)).unwrap();
        for &g in &gammas {
            let r = sim(&spec.params, g);
            assert!(
                r.converged,
                "{} γ = {g}: the simulation did not settle",
                spec.label
            );
            let p = solver.solve_at(g);
            let s = nearest(&p.solutions, &r);
            let e = rel(s.a1, r.a1).max(rel(s.a2, r.a2));
            worst = worst.max(e);
            assert!(
                e < 0.01,
                "{} {:?}+{:?} γ = {g}: mhb {} {} sim {} {}",
                spec.label,
                spec.params.coupling,
                spec.params.backbone,
                s.a1,
                s.a2,
                r.a1,
                r.a2
            );
            // the harmonics it reports are the simulation's too
            let (h1, _) = s.harmonics();
            if h1.len() > 3 && r.harmonics1[3] > 0.05 * r.a1 {
                assert_rel!(
                    h1[3],
                    r.harmonics1[3],
                    0.05,
                    "{} γ = {g}: third harmonic {} vs {}",
                    spec.label,
                    h1[3],
                    r.harmonics1[3]
                );
            }
        }
    }
    eprintln!("worst gap to the simulation: {:.3} %", 100.0 * worst);
}

#[test]
fn ratcheting_discs_drift_as_the_simulation_does() {
    // capped, Mm = 25 and 45 N m (mean friction torque 5.1 and 9.2 N m against Ms = 12.9 N m):
    // the discs slip once a period; a1, a2 (from the velocities) and the slip per period
    for mm in [25.0, 45.0] {
        let p = DamperParams {
            backbone: Backbone::Capped,
            mm,
            ..Default::default()
        };
        let solver = solver_for(&p, &SolverSpec::default()).unwrap();
        assert_eq!(solver.kind(), Solver::MultiHarmonic);
        let grid = GammaGrid::new(0.3, 1.5, 7, false).unwrap();
        for pt in solver.sweep(&grid) {
            let r = sim(&p, pt.gamma);
            assert!(r.converged);
            let s = nearest(&pt.solutions, &r);
            let drift = s.motion.as_ref().unwrap().drift_per_period();
            assert!(
                r.drift_per_period > 0.1,
                "Mm = {mm} γ = {}: no ratchet",
                pt.gamma
            );
            let ctx = || {
                format!(
                    "Mm = {mm} γ = {}: mhb {} {} {drift} sim {} {} {}",
                    pt.gamma, s.a1, s.a2, r.a1, r.a2, r.drift_per_period
                )
            };
            assert_rel!(s.a1, r.a1, 0.01, "{}", ctx());
            assert_rel!(s.a2, r.a2, 0.01, "{}", ctx());
            assert_rel!(drift, r.drift_per_period, 0.01, "{}", ctx());
        }
    }
}

#[test]
fn a_mean_torque_the_discs_cannot_carry_has_no_steady_state() {
    let p = DamperParams {
        backbone: Backbone::Capped,
        mm: 70.0, // M̄ = 14.3 N m > Ms = 12.9 N m
        ..Default::default()
    };
    let e = solver_for(&p, &mhb_spec(None)).err().expect("refused");
    assert!(e.to_string().contains("no steady state"), "{e}");
}

/// The jump region of a heavy ring in viscous oil: three steady states for γ ≈ 0.39–0.82.
/// Hill's method must agree with the simulation started on each branch: the lower one stable,
/// the middle one a saddle, the upper one stable where the simulation stays on it and unstable
/// where it leaves it (measured: stays within 2.5 % down to γ = 0.56, leaves it at 0.53 and
/// below; Hill puts the loss of stability between 0.50 and 0.53).
#[test]
fn hill_agrees_with_the_simulation_in_the_jump_region() {
    let p = common::heavy_ring();
    let solver = solver_for(&p, &mhb_spec(None)).unwrap();
    for (g, upper_stable) in [
        (0.45, false),
        (0.48, false),
        (0.6, true),
        (0.68, true),
        (0.76, true),
    ] {
        let pt = solver.solve_at(g);
        assert_eq!(pt.solutions.len(), 3, "γ = {g}: {:?}", pt.why);
        let (lower, middle, upper) = (&pt.solutions[0], &pt.solutions[1], &pt.solutions[2]);
        assert_eq!(lower.stable, Some(true), "γ = {g}: lower");
        assert_eq!(middle.stable, Some(false), "γ = {g}: middle");
        assert_eq!(upper.stable, Some(upper_stable), "γ = {g}: upper");
        // the simulation started on the upper branch
        let r = started_on(&p, g, upper, SimOptions::default().periods_max);
        let stayed = rel(r.a1, upper.a1) < 0.05 && rel(r.a2, upper.a2) < 0.05;
        assert_eq!(
            stayed, upper_stable,
            "γ = {g}: Hill says {upper_stable}, the simulation ends at a1 = {} (upper {})",
            r.a1, upper.a1
        );
    }
}

/// Cases whose stability the simulation tells: from rest it settles, within a few hundred
/// periods, on the one motion the balance finds, so that motion is stable and Hill's verdict
/// must say so (not `None`, not "unstable"): the paper's data through the resonance in both
/// couplings, a stiff short shaft (its own resonance far above, the discs in microslip), a
/// light ring, a heavy ring in viscous oil below its jump region, the cap with and without a
/// mean torque. The unstable side of the set is the
/// jump region's middle branch and the upper branch below 0.53 (tests above).
#[test]
fn hill_calls_the_motions_the_simulation_settles_on_stable() {
    use damper_explorer::model::Coupling;
    let paper = DamperParams::default();
    let cases = [
        ("the paper's data", paper, vec![0.36, 0.89, 1.15, 2.0]),
        (
            "the housing coupling",
            DamperParams {
                coupling: Coupling::Housing,
                ..paper
            },
            vec![0.89, 1.15],
        ),
        (
            "a stiff short shaft (g = 10¹² N/m², l = 1 mm, d = 0.1 m)",
            DamperParams {
                g: 1e12,
                l: 1e-3,
                d: 0.1,
                ..paper
            },
            vec![0.36, 1.15],
        ),
        (
            "a light ring (I3 = 10⁻⁶ kg m²)",
            DamperParams { i3: 1e-6, ..paper },
            vec![0.89, 1.15],
        ),
        (
            "the cap",
            DamperParams {
                backbone: Backbone::Capped,
                ..paper
            },
            vec![0.36, 0.89],
        ),
        // Hill's method alone called these unstable (a pair of exponents near
        // (+0.60 ± 0.92i)ω once its basis passes the resonant harmonic); the simulation from
        // rest settles onto them in a dozen periods
        (
            "a heavy ring in viscous oil below its jump region",
            heavy_ring(),
            vec![0.095, 0.15, 0.2],
        ),
        (
            "the cap with Mm = 20 N m",
            DamperParams {
                backbone: Backbone::Capped,
                mm: 20.0,
                ..paper
            },
            vec![0.36, 0.89],
        ),
    ];
    for (name, p, gammas) in cases {
        let solver = solver_for(&p, &mhb_spec(None)).unwrap();
        for g in gammas {
            let pt = solver.solve_at(g);
            assert_eq!(pt.solutions.len(), 1, "{name}, γ = {g}: {:?}", pt.why);
            let s = &pt.solutions[0];
            let r = sim(&p, g);
            assert!(
                r.converged,
                "{name}, γ = {g}: the simulation did not settle"
            );
            let context = || {
                format!(
                    "{name}, γ = {g}: balance {} {}, simulation {} {}",
                    s.a1, s.a2, r.a1, r.a2
                )
            };
            assert_rel!(s.a1, r.a1, 0.02, "{}", context());
            assert_rel!(s.a2, r.a2, 0.02, "{}", context());
            assert_eq!(s.stable, Some(true), "{name}, γ = {g}");
        }
    }
}

/// A family solved with its progress reported gives the same curves as without, and the
/// reports count every point once, the last one all of them.
#[test]
fn a_reported_family_solve_counts_its_points_and_changes_nothing() {
    use damper_explorer::study::sweep::{for_each_point, solve_family_reporting};
    use std::sync::Mutex;
    let specs: Vec<CurveSpec> = family_curves().into_iter().take(3).collect();
    let grid = GammaGrid::new(0.05, 5.0, 1500, false).unwrap();
    let spec = mhb_spec(None);
    let reports = Mutex::new(Vec::new());
    let control = Control::reporting(|done, total| reports.lock().unwrap().push((done, total)));
    let reported = solve_family_reporting(&specs, &grid, &spec, &control).unwrap();
    // against the streamed sweep (`sweep`'s path), not the reporting function again
    for (curve, s) in reported.iter().zip(&specs) {
        let solver = solver_for(&s.params, &spec).unwrap();
        let mut streamed = Vec::new();
        for_each_point(
            solver.as_ref(),
            &grid,
            |p| {
                streamed.push(p.clone());
                Ok::<(), ()>(())
            },
            || Ok(()),
        )
        .unwrap();
        assert_eq!(curve.points, streamed, "{}", s.label);
    }
    drop(control);
    let mut reports = reports.into_inner().unwrap();
    let all = specs.len() * grid.n;
    assert!(reports.len() > specs.len(), "{} reports", reports.len());
    assert!(reports.iter().all(|&(_, total)| total == all));
    reports.sort();
    reports.dedup();
    assert!(reports.len() > specs.len(), "each count once: {reports:?}");
    assert_eq!(reports.last().map(|r| r.0), Some(all));
}

#[test]
fn sweeps_find_every_branch_of_the_jump_region() {
    let p = common::heavy_ring();
    let grid = GammaGrid::new(0.3, 1.0, 36, false).unwrap();
    let curve = solve_curve(
        &CurveSpec {
            label: "jump".into(),
            params: p,
        },
        &grid,
        &mhb_spec(None),
    )
    .unwrap();
    // the closed form counts the first-harmonic roots; the multi-harmonic solutions must count
    // the same away from the folds
    let hb = Hb::new(&p).unwrap();
    assert_eq!(curve.points.len(), grid.n);
    for pt in &curve.points {
        let n1 = hb.scan(pt.gamma * hb.derived.omega0).len();
        if (0.42..0.78).contains(&pt.gamma) {
            assert_eq!(pt.solutions.len(), 3, "γ = {}", pt.gamma);
            assert_eq!(n1, 3);
        }
        assert!(!pt.solutions.is_empty(), "γ = {}: {:?}", pt.gamma, pt.why);
        for s in &pt.solutions {
            assert!(s.residual < 1e-8);
        }
    }
}

#[test]
fn the_loop_drawn_is_the_simulated_loop() {
    // γ = 0.5, the superharmonic resonance: the loop has inner wiggles the first harmonic lacks
    let p = DamperParams::default();
    let solver = solver_for(&p, &mhb_spec(None)).unwrap();
    let pt = solver.solve_at(0.5);
    let s = &pt.solutions[0];
    let m = s.motion.as_ref().expect("the whole motion");
    let r = sim(&p, 0.5);
    let span = |v: &mut dyn Iterator<Item = f64>| {
        let (lo, hi) = v.fold((f64::MAX, f64::MIN), |(l, h), x| (l.min(x), h.max(x)));
        hi - lo
    };
    let loop_phi = span(&mut m.loop_points.iter().map(|q| q.phi1));
    let sim_phi = span(&mut r.trace.iter().map(|q| q[1]));
    let loop_m = span(&mut m.loop_points.iter().map(|q| q.torque));
    let sim_m = span(&mut r.trace.iter().map(|q| q[3]));
    assert!(
        (loop_phi / sim_phi - 1.0).abs() < 0.01,
        "{loop_phi} vs {sim_phi}"
    );
    assert!((loop_m / sim_m - 1.0).abs() < 0.01, "{loop_m} vs {sim_m}");
    // the views' series and the loop's points are the same motion; between points, the loop
    // is interpolated and wraps round the period
    let phi_st = s.amp1 / s.a1;
    for q in m.loop_points.iter().step_by(7) {
        let from_series = phi_st * (m.phi1[0][0] + m.twists_at(q.tau).phi1);
        assert!(
            (from_series - q.phi1).abs() < 1e-9 * s.amp1,
            "τ = {}",
            q.tau
        );
        let at = m.loop_at(q.tau).unwrap();
        assert!((at.torque - q.torque).abs() < 1e-12 * s.ms);
    }
    let (a, b) = (m.loop_points.last().unwrap(), m.loop_points[0]);
    let mid = 0.5 * (a.tau + b.tau + 2.0 * std::f64::consts::PI);
    let w = m.loop_at(mid).unwrap();
    assert!(w.torque >= a.torque.min(b.torque) && w.torque <= a.torque.max(b.torque));
}

/// Where the discs slip almost all period (a friction torque of 5 mN m against 10 mN m of
/// excitation) far below the resonance, Newton cannot close at any H the tolerance asks for:
/// the point says so, naming the H and how Newton failed, after a bounded number of tries
/// (more harmonics are tried only while Newton keeps converging). Found by the property tests;
/// it used to take seconds a point.
#[test]
fn a_point_balance_cannot_close_says_why() {
    let p = DamperParams {
        backbone: Backbone::Capped,
        p: 1606.3,
        mu: 0.0017266,
        c: 623.37,
        m0: 0.01,
        mm: -0.0026204,
        r: 0.092590,
        h1: 0.0013091,
        h2: 1.6893e-5,
        l: 0.096374,
        d: 0.0055734,
        i1: 0.25188,
        i2: 145.87,
        i3: 0.82653,
        g: 2.2131e10,
        ..Default::default()
    };
    let solver = solver_for(&p, &mhb_spec(None)).unwrap();
    let grid = GammaGrid::new(1.4942e-3, 1.4942e-3, 1, false).unwrap();
    let points = solver.sweep(&grid);
    let why = points[0].why.as_deref().unwrap_or("");
    assert!(points[0].solutions.is_empty(), "{:?}", points[0]);
    assert!(
        why.contains("harmonics") && why.contains("Newton"),
        "the reason names H and Newton: {why}"
    );
}

/// Fig. 3's last curve with the cap (p = 8·10⁴ N/m²): the discs stick and slip each half period
/// well below the resonance.
fn stick_slip() -> DamperParams {
    DamperParams {
        backbone: Backbone::Capped,
        p: 8e4,
        ..Default::default()
    }
}

/// The balance at one γ, H chosen per point, within 1 % of the simulation in a1 and a2.
fn within_one_percent_of_the_simulation(p: &DamperParams, g: f64) {
    let r = sim(p, g);
    assert!(r.converged);
    let solver = solver_for(p, &mhb_spec(None)).unwrap();
    let pts = solver.sweep(&GammaGrid::new(g, g, 1, false).unwrap());
    assert!(!pts[0].solutions.is_empty(), "γ = {g}: {:?}", pts[0].why);
    let s = nearest(&pts[0].solutions, &r);
    let e = rel(s.a1, r.a1).max(rel(s.a2, r.a2));
    assert!(
        e < 0.01,
        "γ = {g}: mhb {} {} (H = {}) sim {} {}",
        s.a1,
        s.a2,
        s.motion.as_ref().unwrap().harmonics,
        r.a1,
        r.a2
    );
}

/// With the cap and more pressure (p = 8·10⁴ N/m², Fig. 3's last curve) the discs stick and
/// slip each half period well below the resonance: the first harmonic converges in H far more
/// slowly than the highest harmonics shrink (at γ = 0.163, 23 harmonics whose highest carry
/// 10⁻³ of the first left a1 2.7 % below the simulation). H is raised until the first harmonic
/// settles too.
#[test]
fn where_the_discs_stick_and_slip_h_grows_until_the_first_harmonic_settles() {
    let p = stick_slip();
    for g in [0.0902, 0.1629, 0.2939] {
        within_one_percent_of_the_simulation(&p, g);
    }
}

/// With the cap the first harmonic's error is not monotone in H where the discs stick and slip
/// (Fig. 5's μ = 0.24 at γ = 0.294: +0.84 % at H = 9, +1.26 % at 13, +0.73 % at 15, +0.02 % at
/// 41), so its change from two thirds as many can fall where the error crosses zero; the change
/// from half as many must agree. These points are from a 40-point log grid of Figs. 3 and 5,
/// where the check from two thirds alone left them 1.02–1.26 % off.
#[test]
fn where_the_first_harmonic_s_error_changes_sign_in_h_the_answer_still_meets_the_goal() {
    let fig3 = stick_slip();
    let fig5 = DamperParams {
        backbone: Backbone::Capped,
        mu: 0.24,
        ..Default::default()
    };
    within_one_percent_of_the_simulation(&fig5, 0.293_94);
    within_one_percent_of_the_simulation(&fig3, 0.183_33);
    within_one_percent_of_the_simulation(&fig3, 0.080_19);
}

/// Deep in stick-slip (p = 8·10⁴ N/m², γ = 0.056) Newton closes every step of four harmonics
/// from 41 to 121 but not the step the harmonic choice takes from 45 to 67: a step up that
/// fails is halved, from the last solution that converged. Without that the point had no answer
/// at 81 harmonics.
#[test]
fn a_step_up_in_h_that_newton_cannot_close_is_halved() {
    let p = stick_slip();
    within_one_percent_of_the_simulation(&p, 0.056_267);
}

/// The error estimates against the simulation at every family point: each curve of every
/// preset, 40 log-spaced γ over 0.05–5, both couplings and both backbones. Multi-harmonic
/// balance's estimate and the first harmonic's (its multi-harmonic check) must each bound their
/// gap (a1 and a2, the larger) at 95 % of the points in each of the four variants, a point
/// without an estimate counting as not bounded; the first harmonic's must not be vacuous
/// (its median within 4 times the median gap). (The factor was chosen on these points: this
/// checks that it still holds, not that it was derived.)
#[test]
fn the_error_estimates_bound_the_gap_to_the_simulation_at_95_percent_of_the_family_points() {
    use damper_explorer::model::Coupling;
    use rayon::prelude::*;
    let grid = GammaGrid::new(0.05, 5.0, 40, true).unwrap();
    let hb_spec = SolverSpec::from(Some(Solver::HarmonicBalance));
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let mut failures = Vec::new();
    for coupling in Coupling::ALL {
        for backbone in Backbone::ALL {
            // (gap, estimate) of multi-harmonic balance, then of the first harmonic
            let rows: Vec<[(f64, f64); 2]> = family_curves()
                .par_iter()
                .flat_map(|c| {
                    let p = DamperParams {
                        coupling,
                        backbone,
                        ..c.params
                    };
                    let spec = CurveSpec {
                        label: c.label.clone(),
                        params: p,
                    };
                    let curve = solve_curve(&spec, &grid, &mhb_spec(None)).unwrap();
                    let first = solve_curve(&spec, &grid, &hb_spec).unwrap();
                    curve
                        .points
                        .par_iter()
                        .zip(&first.points)
                        .filter_map(|(pt, fh)| {
                            let r = sim(&p, pt.gamma);
                            if !r.converged || pt.solutions.is_empty() || fh.solutions.is_empty() {
                                return None;
                            }
                            let row = |sols: &[SteadyState]| {
                                let s = nearest(sols, &r);
                                let gap = rel(s.a1, r.a1).max(rel(s.a2, r.a2));
                                (gap, s.error_estimate.unwrap_or(0.0))
                            };
                            Some([row(&pt.solutions), row(&fh.solutions)])
                        })
                        .collect::<Vec<_>>()
                })
                .collect();
            for (which, solver) in ["multi-harmonic", "first harmonic"].iter().enumerate() {
                let bounded = rows.iter().filter(|r| r[which].0 <= r[which].1).count();
                let share = bounded as f64 / rows.len() as f64;
                let worst = rows.iter().map(|r| r[which].0).fold(0.0, f64::max);
                let gap = median(rows.iter().map(|r| r[which].0).collect());
                let est = median(rows.iter().map(|r| r[which].1).collect());
                println!(
                    "{solver}, {coupling:?} + {backbone:?}: {bounded} of {} points bounded \
                     ({:.1} %), worst gap {:.3} %, median gap {:.3} %, median estimate {:.3} %",
                    rows.len(),
                    100.0 * share,
                    100.0 * worst,
                    100.0 * gap,
                    100.0 * est
                );
                failures.push((*solver, coupling, backbone, rows.len(), share, est / gap));
            }
        }
    }
    for (solver, coupling, backbone, n, share, ratio) in failures {
        let what = format!("{solver}, {coupling:?} + {backbone:?}");
        assert!(n >= 400, "{what}: {n} points");
        assert!(share >= 0.95, "{what}: {:.1} %", 100.0 * share);
        if solver == "first harmonic" {
            assert!(
                ratio <= 4.0,
                "{what}: median estimate {ratio:.1} times the gap"
            );
        }
    }
}

/// A ring that decays too slowly for the bounded check (a thin, short oil gap: l = 10⁻⁴ m,
/// d = 2 m): the simulation settles on this motion only after thousands of periods, so neither
/// Hill's method nor the check can tell, and the verdict is `None`, not "unstable"; a design
/// figure at such a state says so in its flags.
#[test]
fn a_verdict_that_cannot_be_told_is_none_and_flagged() {
    let p = DamperParams {
        l: 1e-4,
        d: 2.0,
        ..Default::default()
    };
    let solver = solver_for(&p, &mhb_spec(None)).unwrap();
    for g in [0.05, 0.275] {
        let pt = solver.solve_at(g);
        assert_eq!(pt.solutions.len(), 1, "γ = {g}");
        assert_eq!(pt.solutions[0].stable, None, "γ = {g}");
    }
    let study = damper_explorer::study::objective::Study::new(
        damper_explorer::study::objective::Objective::PeakA1,
        damper_explorer::study::objective::Band::At(0.05),
        mhb_spec(None),
    )
    .unwrap();
    let e = study.evaluate(&p);
    assert!(
        e.flags
            .contains(damper_explorer::study::objective::Flags::STABILITY_UNKNOWN),
        "{e:?}"
    );
}

/// Far above the resonance (γ = 10³, 10⁴) the simulation started on the motion stays on it:
/// a1 within 10⁻³ over 1 000 periods while a lightly damped slow mode beats in a2 without
/// growing. Hill's method reads an exponent of +0.008 ω there that no motion shows, and the
/// bounded check cannot settle the beat, so the verdict must not be "unstable", in every
/// coupling × backbone variant.
#[test]
fn far_above_the_resonance_the_motion_is_not_called_unstable() {
    use damper_explorer::model::params::Coupling;
    for coupling in [Coupling::Printed, Coupling::Housing] {
        for backbone in [Backbone::Microslip, Backbone::Capped] {
            let p = DamperParams {
                coupling,
                backbone,
                ..Default::default()
            };
            let solver = solver_for(&p, &mhb_spec(None)).unwrap();
            for g in [1e3, 1e4] {
                let pt = solver.solve_at(g);
                let s = &pt.solutions[0];
                let r = started_on(&p, g, s, 1000);
                let case = format!("{coupling:?} + {backbone:?} at γ = {g}");
                assert_rel!(r.a1, s.a1, 1e-3, "{case}: {} vs {}", r.a1, s.a1);
                assert_ne!(s.stable, Some(false), "{case}");
            }
        }
    }
}

/// The answer is continuous in the mean torque: with the cap and |Mm| from 10⁻³⁰⁰ to 10⁻⁷ N m
/// every point of a sweep through gross slip is answered (Newton stalled at 7 of 12 below
/// 10⁻¹¹), by multi-harmonic balance and by first-harmonic balance alike, within 10⁻³ of the
/// answer with Mm = 10⁻⁶ N m (above the negligible share, solved with its mean unknowns), and
/// within 1 % of the simulation with Mm = 10⁻¹² N m.
#[test]
fn a_negligible_mean_torque_gives_the_answer_of_a_small_one() {
    let at = |mm: f64| DamperParams {
        backbone: Backbone::Capped,
        mm,
        ..Default::default()
    };
    let grid = GammaGrid::new(0.05, 5.0, 12, false).unwrap();
    let small = solver_for(&at(1e-6), &mhb_spec(None)).unwrap().sweep(&grid);
    for mm in [1e-300, -1e-15, 1e-12, 1e-9] {
        let pts = solver_for(&at(mm), &mhb_spec(None)).unwrap().sweep(&grid);
        for (pt, s) in pts.iter().zip(&small) {
            let (a, b) = (&pt.solutions[0], &s.solutions[0]);
            assert_rel!(a.a1, b.a1, 1e-3, "Mm = {mm} γ = {}", pt.gamma);
        }
        let hb = SolverSpec {
            kind: Some(Solver::HarmonicBalance),
            ..SolverSpec::default()
        };
        let first = solver_for(&at(mm), &hb).unwrap().sweep(&grid);
        assert!(first.iter().all(|pt| !pt.solutions.is_empty()), "Mm = {mm}");
    }
    let p = at(1e-12);
    let solver = solver_for(&p, &mhb_spec(None)).unwrap();
    for g in [0.5, 1.4, 2.3] {
        let r = sim(&p, g);
        assert!(r.converged, "γ = {g}");
        let s = nearest(&solver.solve_at(g).solutions, &r).clone();
        let context = || format!("γ = {g}: mhb {} {} sim {} {}", s.a1, s.a2, r.a1, r.a2);
        assert_rel!(s.a1, r.a1, 0.01, "{}", context());
        assert_rel!(s.a2, r.a2, 0.01, "{}", context());
    }
}
