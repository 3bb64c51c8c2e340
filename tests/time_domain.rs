//! The digital simulation against harmonic balance, the energy balance and its own settings.

mod common;
use common::*;

use damper_explorer::model::closed_form::ClosedForm;
use damper_explorer::model::grid::{CurveSpec, GammaGrid, Solver};
use damper_explorer::model::solver::{SolverSpec, solve_curve};
use damper_explorer::model::time_domain::{SimOptions, SimResult, Start, simulate};
use damper_explorer::model::{Backbone, DamperParams};
use damper_explorer::numerics::control::Control;

fn sim(p: &DamperParams, gamma: f64, opts: &SimOptions) -> SimResult {
    let r = simulate(p, gamma, opts, &Control::default()).unwrap();
    assert!(
        r.converged,
        "γ = {gamma}: not converged in {} periods",
        r.periods
    );
    r
}

/// a1 and a2 of two simulations agree to `tol` (relative).
fn assert_same_amplitudes(a: &SimResult, b: &SimResult, tol: f64, gamma: f64) {
    assert_rel!(a.a1, b.a1, tol, "γ = {gamma}");
    assert_rel!(a.a2, b.a2, tol, "γ = {gamma}");
}

#[test]
fn simulation_agrees_with_the_closed_form_within_the_one_harmonic_error() {
    // Measured gaps (time domain vs closed form, relative; dead band and tolerance do not move
    // them in the 4th digit): a1 at γ = 0.5 is 33.6 % off (φ1 carries an 11 % third harmonic
    // there), 3.7 % at 0.8, 4.2 % at 0.9, 3.0 % at 1.0, 1.7 % at 1.2, 0.5 % at 2.0; a2 is
    // within 2.6 %, 0.2 %, 2.9 %, 2.1 %, 1.3 %, 0.6 %. Each bound sits just above its gap.
    let p = DamperParams::default();
    let cf = ClosedForm::new(&p).unwrap();
    let cases = [
        (0.5, 0.35, 0.030),
        (0.8, 0.040, 0.004),
        (0.9, 0.045, 0.032),
        (1.0, 0.033, 0.024),
        (1.2, 0.019, 0.015),
        (2.0, 0.007, 0.007),
    ];
    for (g, tol1, tol2) in cases {
        let r = sim(&p, g, &SimOptions::default());
        let e = cf.solve(g)[0].clone();
        assert_rel!(r.a1, e.a1, tol1, "γ = {g}: a1 {} vs {}", r.a1, e.a1);
        assert_rel!(r.a2, e.a2, tol2, "γ = {g}: a2 {} vs {}", r.a2, e.a2);
        // the phases too, to within the same order
        assert!(
            (r.phase1 - e.phase1).abs() < 0.35,
            "γ = {g}: ϕ1 {} vs {}",
            r.phase1,
            e.phase1
        );
    }
}

#[test]
fn the_dead_band_does_not_change_the_result() {
    let p = DamperParams::default();
    for g in [0.5, 0.9, 2.0] {
        let a = sim(
            &p,
            g,
            &SimOptions {
                dead_band: 1e-9,
                tol: 1e-9,
                ..Default::default()
            },
        );
        let b = sim(
            &p,
            g,
            &SimOptions {
                dead_band: 1e-6,
                tol: 1e-9,
                ..Default::default()
            },
        );
        assert_same_amplitudes(&a, &b, 1e-6, g);
    }
}

#[test]
fn a_mean_torque_leaves_the_microslip_amplitudes_unchanged() {
    // Masing loops are shift-invariant: a preload moves the loop, not its size
    let p = DamperParams::default();
    let loaded = DamperParams { mm: 30.0, ..p };
    for g in [0.9, 2.0] {
        let a = sim(&p, g, &SimOptions::default());
        let b = sim(&loaded, g, &SimOptions::default());
        assert!(b.events > 0);
        assert_same_amplitudes(&a, &b, 1e-4, g);
    }
}

#[test]
fn energy_balance_over_a_steady_period() {
    for p in variants() {
        let (coupling, backbone) = (p.coupling, p.backbone);
        for g in [0.6, 1.0, 2.5] {
            let r = sim(&p, g, &SimOptions::default());
            let e = r.energy;
            let out = e.discs + e.oil + e.kinetic_change;
            assert_rel!(
                out,
                e.input,
                1e-3,
                "{coupling}+{backbone} γ = {g}: in {} out {out}",
                e.input
            );
            assert!(e.discs > 0.0);
        }
    }
}

#[test]
fn capped_simulation_never_exceeds_ms() {
    let p = DamperParams {
        backbone: Backbone::Capped,
        ..Default::default()
    };
    let ms = p.derived().unwrap().ms;
    let r = sim(&p, 0.9, &SimOptions::default());
    assert!(r.trace.iter().all(|s| s[3].abs() <= ms * (1.0 + 1e-12)));
    assert!(
        r.trace.iter().any(|s| (s[3].abs() - ms).abs() < 1e-9 * ms),
        "never in gross slip"
    );
}

#[test]
fn a_period_cap_is_reported() {
    let p = DamperParams::default();
    let r = simulate(
        &p,
        0.9,
        &SimOptions {
            periods_max: 3,
            ..Default::default()
        },
        &Control::default(),
    )
    .unwrap();
    assert!(!r.converged);
    assert_eq!(r.periods, 3);
}

/// The run's step budget stops a simulation whose friction chatters (p = 10⁸ N/m², μ = 2: the
/// discs stick but for micro-slips, some 10⁴ steps a period) with the reason, after exactly the
/// budget's steps, and leaves a run that settles within it as it was.
#[test]
fn the_step_budget_stops_a_run_and_says_so() {
    let chatter = DamperParams {
        p: 1e8,
        mu: 2.0,
        ..Default::default()
    };
    let budget = SimOptions {
        max_steps: 200_000,
        ..Default::default()
    };
    let r = simulate(&chatter, 0.3, &budget, &Control::default()).unwrap();
    assert!(!r.converged);
    assert_eq!(r.steps, 200_000);
    let why = r.stopped.as_deref().unwrap_or_default();
    assert!(
        why.contains("budget of 200000") && why.contains("--max-steps"),
        "{why}"
    );
    let p = DamperParams::default();
    let free = sim(&p, 0.9, &SimOptions::default());
    assert!(
        free.converged && free.steps < 200_000,
        "{} steps",
        free.steps
    );
    let within = sim(&p, 0.9, &budget);
    assert_eq!(
        (within.a1, within.a2, within.steps),
        (free.a1, free.a2, free.steps)
    );
}

#[test]
fn cancel_stops_a_simulation() {
    let p = DamperParams::default();
    let cancelled = Control::default();
    cancelled.stop();
    let r = simulate(&p, 0.9, &SimOptions::default(), &cancelled);
    assert!(r.is_err());
}

/// A jump region (I3 = 1 kg m², C = 1000 N m s: three steady states for γ ≈ 0.39–0.82). The
/// slow flow of harmonic balance calls the upper branch stable down to γ ≈ 0.62 and unstable
/// below (a Hopf point). Started on that branch, the simulation must stay on it where harmonic
/// balance says stable, and leave it, for the lower branch, deep inside the unstable range.
#[test]
fn the_upper_branch_of_a_jump_region_in_the_time_domain() {
    let params = common::heavy_ring();
    for (gamma, stable) in [(0.68, true), (0.76, true), (0.48, false)] {
        let grid = GammaGrid::new(gamma, gamma, 1, false).unwrap();
        let spec = CurveSpec {
            label: "jump".into(),
            params,
        };
        let c = solve_curve(&spec, &grid, &SolverSpec::from(Some(Solver::ClosedForm))).unwrap();
        let sols = &c.points[0].solutions;
        assert_eq!(sols.len(), 3, "γ = {gamma}");
        let by_a1 =
            |a: &&damper_explorer::model::steady::SteadyState,
             b: &&damper_explorer::model::steady::SteadyState| a.a1.total_cmp(&b.a1);
        let (upper, lower) = (
            sols.iter().max_by(by_a1).unwrap(),
            sols.iter().min_by(by_a1).unwrap(),
        );
        assert_eq!(
            upper.stable,
            Some(stable),
            "γ = {gamma}: harmonic balance's verdict"
        );
        // from rest the motion settles on the lower branch: only the start reaches the upper
        let rest = sim(&params, gamma, &SimOptions::default());
        assert!(
            rest.a1 < 2.0 * lower.a1,
            "γ = {gamma}: from rest a1 = {}",
            rest.a1
        );
        let start = Start::Harmonic {
            a1: upper.a1,
            phase1: upper.phase1,
            a2: upper.a2,
            phase2: upper.phase2,
        };
        let r = sim(
            &params,
            gamma,
            &SimOptions {
                start,
                ..Default::default()
            },
        );
        if stable {
            let context = || {
                format!(
                    "γ = {gamma}: left the upper branch ({} vs {})",
                    r.a1, upper.a1
                )
            };
            assert_rel!(r.a1, upper.a1, 0.05, "{}", context());
            assert_rel!(r.a2, upper.a2, 0.05, "{}", context());
        } else {
            assert!(
                r.a1 < 2.0 * lower.a1,
                "γ = {gamma}: a1 = {} is not on the lower branch ({}; upper {})",
                r.a1,
                lower.a1,
                upper.a1
            );
        }
    }
}

/// A start on a steady state is already that steady state: within three periods the motion has
/// the amplitudes and both phases it was started with (a wrong phase convention, or a start
/// ignored, leaves a transient far from them). Where there is one steady state, a perturbed
/// start ends where rest does.
#[test]
fn a_harmonic_start_starts_on_the_motion_given() {
    let p = DamperParams::default();
    for g in [0.9, 2.0] {
        let rest = sim(&p, g, &SimOptions::default());
        let on = |a1: f64, phase1: f64, a2: f64, phase2: f64, periods_max| SimOptions {
            start: Start::Harmonic {
                a1,
                phase1,
                a2,
                phase2,
            },
            periods_max,
            ..Default::default()
        };
        let early = simulate(
            &p,
            g,
            &on(rest.a1, rest.phase1, rest.a2, rest.phase2, 3),
            &Control::default(),
        )
        .unwrap();
        let from_rest = simulate(
            &p,
            g,
            &SimOptions {
                periods_max: 3,
                ..Default::default()
            },
            &Control::default(),
        )
        .unwrap();
        let off = |r: &SimResult| {
            rel(r.a1, rest.a1)
                .max(rel(r.a2, rest.a2))
                .max((r.phase1 - rest.phase1).abs())
                .max((r.phase2 - rest.phase2).abs())
        };
        // measured: 1.3e-3 and 3.8e-4 on the start, 0.22 and 0.07 three periods from rest
        assert!(off(&early) < 0.01, "γ = {g}: {early:?} against {rest:?}");
        assert!(
            off(&from_rest) > 0.05,
            "γ = {g}: three periods from rest settle already"
        );
        let perturbed = sim(
            &p,
            g,
            &on(
                rest.a1 * 1.2,
                rest.phase1 + 0.3,
                rest.a2 * 0.8,
                rest.phase2,
                5000,
            ),
        );
        assert_same_amplitudes(&rest, &perturbed, 1e-5, g);
    }
}

#[test]
fn a_start_off_any_motion_is_refused() {
    let ok = (1.0, 0.0, 1.0, 0.0);
    let bad = [
        (0.0, ok.1, ok.2, ok.3),
        (ok.0, ok.1, -1.0, ok.3),
        (f64::INFINITY, ok.1, ok.2, ok.3),
        (ok.0, f64::NAN, ok.2, ok.3),
        (ok.0, ok.1, ok.2, f64::NAN),
    ];
    for (a1, phase1, a2, phase2) in bad {
        let r = simulate(
            &DamperParams::default(),
            1.0,
            &SimOptions {
                start: Start::Harmonic {
                    a1,
                    phase1,
                    a2,
                    phase2,
                },
                ..Default::default()
            },
            &Control::default(),
        );
        assert!(r.is_err(), "{a1} {phase1} {a2} {phase2}");
    }
}
