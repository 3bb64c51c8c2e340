//! Issue 11's property tests: random parameter sets across the whole accepted range (the one
//! table, `KEYS`, and the γ range of `GammaGrid`), every solver × coupling × backbone, and the
//! time-domain simulation; random bytes and random TOML-ish text for the state-file, preset and
//! link parsers.
//!
//! Every case count is fixed and every seed too, so a run is reproducible and CI cannot flake;
//! `DAMPER_FUZZ_CASES=N` multiplies the counts by N and `DAMPER_FUZZ_SEED=S` changes the seed,
//! for a longer hunt by hand. The wall-time bounds are tripwires against a hang (an unbounded
//! loop shows up as minutes), not benchmarks: they hold with a wide margin on a loaded 2-core
//! machine.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestCaseError, TestRunner};

use std::time::{Duration, Instant};

use damper_explorer::model::grid::{GammaGrid, Point, Solver};
use damper_explorer::model::mhb::MhbSettings;
use damper_explorer::model::params::KeyInfo;
use damper_explorer::model::solver::{SolverSpec, solver_for};
use damper_explorer::model::steady::SteadyState;
use damper_explorer::model::time_domain::{self, SimOptions};
use damper_explorer::model::{Backbone, Coupling, DamperParams, KEYS, Key};
use damper_explorer::numerics::control::Control;

/// Longest one solve (one γ, or one short sweep) may take before the test calls it a hang.
const SOLVE_BOUND: Duration = Duration::from_secs(2);

fn runner(cases: u32, salt: u64) -> TestRunner {
    let scale = std::env::var("DAMPER_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse::<u32>().ok())
        .unwrap_or(1)
        .max(1);
    let seed = std::env::var("DAMPER_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse::<u64>().ok())
        .unwrap_or(0x11_d4_3e);
    TestRunner::new(Config {
        cases: cases * scale,
        rng_seed: RngSeed::Fixed(seed ^ salt),
        failure_persistence: None,
        // a failing case is worth a few shrinking steps, not minutes of them
        max_shrink_iters: 64,
        ..Config::default()
    })
}

/// Log-uniform in [min, max] (both > 0).
fn log_uniform(min: f64, max: f64) -> impl Strategy<Value = f64> {
    (0.0..=1.0f64).prop_map(move |t| (min.ln() + t * (max.ln() - min.ln())).exp().clamp(min, max))
}

/// A value of one key anywhere in its accepted range: log-uniform where the lower bound is
/// positive; C also exactly 0; Mm of either sign (and 0).
fn value_of(info: &'static KeyInfo) -> BoxedStrategy<f64> {
    match info.key {
        Key::C => prop_oneof![1 => Just(0.0), 7 => log_uniform(1e-6, info.max)].boxed(),
        Key::Mm => prop_oneof![
            1 => Just(0.0),
            7 => (log_uniform(1e-3, info.max), any::<bool>())
                .prop_map(|(v, neg)| if neg { -v } else { v }),
        ]
        .boxed(),
        _ => {
            assert!(
                info.min > 0.0,
                "{}: a new key with a zero minimum",
                info.name
            );
            log_uniform(info.min, info.max).boxed()
        }
    }
}

/// Every key drawn on its own over its whole range.
fn any_params() -> impl Strategy<Value = DamperParams> {
    let values: Vec<BoxedStrategy<f64>> = KEYS.iter().map(value_of).collect();
    values.prop_map(|v| {
        let mut p = DamperParams::default();
        for (info, x) in KEYS.iter().zip(v) {
            *p.field_mut(info.key) = x;
        }
        p
    })
}

/// Mostly accepted sets: M0 drawn through φst = M0/k, log-uniform up to the model's limit, then
/// clamped into M0's own range (which may still push φst past the limit: a refusal case).
fn accepted_params() -> impl Strategy<Value = DamperParams> {
    (any_params(), log_uniform(1e-9, 1e-2)).prop_map(|(mut p, phi_st)| {
        let k = std::f64::consts::PI * p.g * p.d.powi(4) / (32.0 * p.l);
        let m0 = Key::M0.info();
        p.m0 = (phi_st * k).clamp(m0.min, m0.max);
        p
    })
}

/// γ log-uniform over the accepted range.
fn any_gamma() -> impl Strategy<Value = f64> {
    log_uniform(GammaGrid::MIN_GAMMA, GammaGrid::MAX_GAMMA)
}

/// A short grid anywhere in the accepted range: up to three decades wide, 2 to 12 points.
fn any_grid() -> impl Strategy<Value = GammaGrid> {
    (
        any_gamma(),
        log_uniform(1.0001, 1000.0),
        2usize..=12,
        any::<bool>(),
    )
        .prop_map(|(lo, ratio, n, log)| {
            let hi = (lo * ratio).min(GammaGrid::MAX_GAMMA);
            let lo = lo.min(hi / 1.0001);
            GammaGrid::new(lo, hi, n, log).expect("a grid inside the accepted range")
        })
}

/// Names a user can act on: a key, or a derived quantity (with its value).
fn names_something(msg: &str) -> bool {
    let quantities = ["k1", "k2", "κ1", "η3", "Ms", "κ", "k", "ω0", "φst", "γ"];
    KEYS.iter()
        .map(|i| i.name)
        .chain(quantities)
        .any(|n| msg.contains(&format!("{n} =")) || msg.contains(&format!("{n} ")))
}

/// One line, not empty, and short enough to read: no number echoed with hundreds of digits.
fn is_message(msg: &str) -> bool {
    is_line(msg) && short_numbers(msg)
}

fn is_line(msg: &str) -> bool {
    !msg.trim().is_empty() && !msg.contains('\n') && msg.chars().count() < 600
}

/// No run of 30 digits or more: a number as a user can read it.
fn short_numbers(msg: &str) -> bool {
    msg.split(|c: char| !c.is_ascii_digit())
        .all(|run| run.len() < 30)
}

fn every_number_finite(s: &SteadyState) -> Result<(), String> {
    let scalars = [
        ("gamma", s.gamma),
        ("omega", s.omega),
        ("amp1", s.amp1),
        ("amp2", s.amp2),
        ("phase1", s.phase1),
        ("phase2", s.phase2),
        ("a1", s.a1),
        ("a2", s.a2),
        ("torque_amplitude", s.torque_amplitude),
        ("ms", s.ms),
        ("gross_slip_share", s.gross_slip_share),
        ("energy_discs", s.energy_discs),
        ("energy_oil", s.energy_oil),
        ("heat_discs", s.heat_discs),
        ("heat_oil", s.heat_oil),
        ("residual", s.residual),
    ];
    for (name, v) in scalars {
        if !v.is_finite() {
            return Err(format!("{name} = {v}"));
        }
    }
    if let Some(m) = &s.motion {
        let series = m.phi1.iter().chain(&m.phi2).flatten();
        let loops = m
            .loop_points
            .iter()
            .flat_map(|p| [&p.tau, &p.phi1, &p.torque]);
        if !series
            .chain(loops)
            .chain([&m.drift1, &m.drift2])
            .all(|v| v.is_finite())
        {
            return Err("a non-finite number in the multi-harmonic motion".into());
        }
    }
    Ok(())
}

/// What every reported point must be: solutions finite and verified by their residual, or a
/// reason where there is none.
fn check_point(p: &Point, gamma: f64, what: &str) -> Result<(), TestCaseError> {
    prop_assert_eq!(p.gamma, gamma, "{}: the point is at another γ", what);
    if p.solutions.is_empty() {
        let why = p.why.as_deref().unwrap_or("");
        prop_assert!(
            is_message(why),
            "{}: no solution and no reason: {:?}",
            what,
            p.why
        );
    }
    for s in &p.solutions {
        if let Err(e) = every_number_finite(s) {
            return Err(TestCaseError::fail(format!("{what}: {e} in {s:?}")));
        }
        prop_assert!(
            s.residual <= 1e-8,
            "{}: residual {:e} reported as a solution",
            what,
            s.residual
        );
        prop_assert!(s.amp1 > 0.0 && s.amp2 >= 0.0, "{}: amplitudes {s:?}", what);
    }
    Ok(())
}

/// Every solver that applies to `params`' coupling and backbone; multi-harmonic balance with
/// a fixed, modest H (its H chosen per point has tests of its own, below).
fn solvers(params: &DamperParams) -> Vec<(&'static str, SolverSpec)> {
    let mut out = Vec::new();
    if params.coupling == Coupling::Printed && params.backbone == Backbone::Microslip {
        out.push(("closed-form", SolverSpec::from(Some(Solver::ClosedForm))));
    }
    out.push(("hb", SolverSpec::from(Some(Solver::HarmonicBalance))));
    out.push(("mhb H=3", mhb(Some(3))));
    out
}

fn mhb(harmonics: Option<usize>) -> SolverSpec {
    SolverSpec {
        kind: Some(Solver::MultiHarmonic),
        mhb: MhbSettings {
            harmonics,
            ..MhbSettings::default()
        },
        ..SolverSpec::default()
    }
}

/// Counts of what one run saw, for the report at its end.
#[derive(Default, Debug)]
struct Seen {
    refused: usize,
    accepted: usize,
    solves: usize,
    solutions: usize,
    empty: usize,
    /// Per solver: total time, slowest call and what it was.
    time: std::collections::BTreeMap<&'static str, (Duration, Duration, String)>,
}

/// What a user may not be given: a parameter set the model refuses that is not refused by name,
/// or one that a solver takes anyway.
fn check_refusal(base: &DamperParams, seen: &mut Seen) -> Result<bool, TestCaseError> {
    let Err(e) = base.derived() else {
        seen.accepted += 1;
        return Ok(false);
    };
    let msg = e.to_string();
    prop_assert!(
        is_message(&msg) && names_something(&msg),
        "a refusal that names no key or quantity: {msg}"
    );
    seen.refused += 1;
    for coupling in Coupling::ALL {
        for backbone in Backbone::ALL {
            let p = DamperParams {
                coupling,
                backbone,
                ..*base
            };
            for (name, spec) in solvers(&p).into_iter().chain([("mhb", mhb(None))]) {
                prop_assert!(solver_for(&p, &spec).is_err(), "{} accepted {:?}", name, p);
            }
        }
    }
    Ok(true)
}

/// Every solver × coupling × backbone on `params` at `gamma` and, where `grid` is given, over
/// it: either a refusal in one line, or points that pass [`check_point`], each solve within
/// `bound`.
fn solve_everything(
    base: &DamperParams,
    gamma: f64,
    grid: Option<&GammaGrid>,
    solvers: fn(&DamperParams) -> Vec<(&'static str, SolverSpec)>,
    bound: Bound,
    seen: &mut Seen,
) -> Result<(), TestCaseError> {
    let Bound {
        point: bound,
        sweep_per_point: bound_each,
    } = bound;
    if check_refusal(base, seen)? {
        return Ok(());
    }
    for coupling in Coupling::ALL {
        for backbone in Backbone::ALL {
            let params = DamperParams {
                coupling,
                backbone,
                ..*base
            };
            for (name, spec) in solvers(&params) {
                let what = format!("{name}, {coupling} + {backbone}, γ = {gamma:e}, {params:?}");
                let t = Instant::now();
                let solver = match solver_for(&params, &spec) {
                    Ok(s) => s,
                    Err(e) => {
                        let msg = e.to_string();
                        prop_assert!(is_message(&msg), "{}: refused without a message", what);
                        continue;
                    }
                };
                let p = solver.solve_at(gamma);
                let dt = t.elapsed();
                check_point(&p, gamma, &what)?;
                prop_assert!(dt < bound, "{}: one point took {:?}", what, dt);
                let mut points = vec![p];
                let mut dt_sweep = Duration::ZERO;
                if let Some(grid) = grid {
                    let t = Instant::now();
                    let swept = solver.sweep(grid);
                    dt_sweep = t.elapsed();
                    prop_assert_eq!(swept.len(), grid.n);
                    for (i, q) in swept.iter().enumerate() {
                        check_point(q, grid.value(i), &format!("{what}, sweep {grid:?}"))?;
                    }
                    let sweep_bound = if bound_each {
                        bound * grid.n as u32
                    } else {
                        bound
                    };
                    prop_assert!(
                        dt_sweep < sweep_bound,
                        "{}: a {}-point sweep over {:?} took {:?}",
                        what,
                        grid.n,
                        grid,
                        dt_sweep
                    );
                    points.extend(swept);
                }
                seen.solves += points.len();
                for q in &points {
                    seen.solutions += q.solutions.len();
                    seen.empty += q.solutions.is_empty() as usize;
                }
                let t = seen.time.entry(name).or_default();
                t.0 += dt + dt_sweep;
                if dt.max(dt_sweep) > t.1 {
                    t.1 = dt.max(dt_sweep);
                    t.2 = what.clone();
                }
            }
        }
    }
    Ok(())
}

/// The time a solve may take: one point, and a sweep as a whole or per point.
#[derive(Clone, Copy)]
struct Bound {
    point: Duration,
    sweep_per_point: bool,
}

fn run_solvers(
    cases: u32,
    salt: u64,
    params: impl Strategy<Value = DamperParams>,
    solvers: fn(&DamperParams) -> Vec<(&'static str, SolverSpec)>,
    sweeps: bool,
    bound: Duration,
) -> Seen {
    run_solvers_within(
        cases,
        salt,
        params,
        solvers,
        sweeps,
        Bound {
            point: bound,
            sweep_per_point: false,
        },
    )
}

fn run_solvers_within(
    cases: u32,
    salt: u64,
    params: impl Strategy<Value = DamperParams>,
    solvers: fn(&DamperParams) -> Vec<(&'static str, SolverSpec)>,
    sweeps: bool,
    bound: Bound,
) -> Seen {
    let mut seen = Seen::default();
    let cell = std::cell::RefCell::new(&mut seen);
    let result = runner(cases, salt).run(&(params, any_gamma(), any_grid()), |(p, gamma, grid)| {
        let grid = sweeps.then_some(&grid);
        solve_everything(&p, gamma, grid, solvers, bound, &mut cell.borrow_mut())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    eprintln!("{seen:?}");
    seen
}

#[test]
fn every_solver_answers_or_says_why_across_the_accepted_range() {
    let seen = run_solvers(120, 1, accepted_params(), solvers, true, SOLVE_BOUND);
    // the strategy reaches what it is meant to: mostly accepted sets, solved
    assert!(seen.accepted >= 60, "{seen:?}");
    assert!(seen.solutions > 0 && seen.refused > 0, "{seen:?}");
}

#[test]
fn sets_drawn_key_by_key_over_the_whole_box_are_solved_or_refused_by_name() {
    let seen = run_solvers(120, 2, any_params(), solvers, true, SOLVE_BOUND);
    assert!(seen.refused > 0 && seen.accepted > 0, "{seen:?}");
}

fn mhb_auto(_: &DamperParams) -> Vec<(&'static str, SolverSpec)> {
    vec![("mhb", mhb(None))]
}

/// Multi-harmonic balance with H chosen per point (the default), one γ per set: the same
/// checks, but a looser tripwire, for the reason in the test below.
#[test]
fn multi_harmonic_balance_with_h_chosen_per_point_answers_or_says_why() {
    let seen = run_solvers(
        12,
        4,
        accepted_params(),
        mhb_auto,
        false,
        Duration::from_secs(20),
    );
    assert!(seen.accepted > 0, "{seen:?}");
}

/// The same over short sweeps with the 2 s tripwire of the other solvers, a point at a time: a
/// point that needs 81 harmonics takes up to about 0.35 s (an 11-point sweep of such points,
/// warm-started one from the next, about 1 s).
#[test]
fn multi_harmonic_balance_with_h_chosen_per_point_stays_within_the_tripwire() {
    run_solvers_within(
        40,
        5,
        accepted_params(),
        mhb_auto,
        true,
        Bound {
            point: SOLVE_BOUND,
            sweep_per_point: true,
        },
    );
}

/// The closed form's roots against the quartic's roots by another method (the eigenvalues of
/// its companion matrix): as many positive roots, at the same places; and each of them found
/// by first-harmonic balance too, which solves the four equations without the quartic.
#[test]
fn the_closed_form_finds_every_positive_root_and_harmonic_balance_agrees() {
    use damper_explorer::model::closed_form::ClosedForm;
    use nalgebra::Matrix4;
    let (mut compared, mut skipped) = (0usize, 0usize);
    let cell = std::cell::RefCell::new((&mut compared, &mut skipped));
    let result = runner(1000, 6).run(&(accepted_params(), any_gamma()), |(base, gamma)| {
        let params = DamperParams {
            coupling: Coupling::Printed,
            backbone: Backbone::Microslip,
            ..base
        };
        let Ok(cf) = ClosedForm::new(&params) else {
            return Ok(());
        };
        let q = cf.quartic(cf.derived().omega(gamma));
        let roots = cf.roots(q.omega);
        // Y⁴ − 2aY³ + (a² + c²)Y² − 1 = 0
        let (a, c) = (q.a, q.c);
        let companion = Matrix4::new(
            2.0 * a,
            -(a * a + c * c),
            0.0,
            1.0,
            1.0,
            0.0,
            0.0,
            0.0,
            0.0,
            1.0,
            0.0,
            0.0,
            0.0,
            0.0,
            1.0,
            0.0,
        );
        let eig = companion.complex_eigenvalues();
        let mut n = cell.borrow_mut();
        // near a double root (a fold of the curve) the count is a matter of round-off
        let tie = eig.iter().enumerate().any(|(i, x)| {
            eig.iter()
                .skip(i + 1)
                .any(|y| (x - y).norm() < 1e-5 * x.norm().max(1.0))
        });
        let vague = eig
            .iter()
            .any(|z| (1e-10..1e-4).contains(&(z.im.abs() / z.norm().max(1e-300))));
        if tie || vague || !(a.abs() < 1e6 && c.abs() < 1e6) {
            *n.1 += 1;
            return Ok(());
        }
        // the eigenvalues to round-off by a few Newton steps on P itself
        let polish = |mut y: f64| {
            for _ in 0..4 {
                let t = y - a;
                let (p, dp) = (
                    y * y * (t * t + c * c) - 1.0,
                    2.0 * y * (t * t + c * c + y * t),
                );
                if dp != 0.0 {
                    y -= p / dp;
                }
            }
            y
        };
        let mut positive: Vec<f64> = eig
            .iter()
            .filter(|z| z.im.abs() <= 1e-10 * z.norm() && z.re > 0.0)
            .map(|z| polish(z.re) * q.scale)
            .collect();
        positive.sort_by(f64::total_cmp);
        let got = roots.as_slice();
        prop_assert_eq!(
            got.len(),
            positive.len(),
            "γ = {:e}, a = {:e}, c = {:e}: closed form {:?}, eigenvalues {:?}, {:?}",
            gamma,
            a,
            c,
            got,
            positive,
            params
        );
        for (x, y) in got.iter().zip(&positive) {
            prop_assert!(
                (x - y).abs() <= 1e-9 * y,
                "roots {:?} vs {:?}",
                got,
                positive
            );
        }
        // first-harmonic balance finds the same states
        let hb = solver_for(&params, &SolverSpec::from(Some(Solver::HarmonicBalance)))
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        let cfs = solver_for(&params, &SolverSpec::from(Some(Solver::ClosedForm)))
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        let (h, k) = (hb.solve_at(gamma), cfs.solve_at(gamma));
        for s in &k.solutions {
            prop_assert!(
                h.solutions
                    .iter()
                    .any(|t| (t.a1 - s.a1).abs() <= 1e-6 * s.a1),
                "γ = {:e}: the closed form's a1 = {} is missing from harmonic balance's {:?}, {:?}",
                gamma,
                s.a1,
                h.solutions.iter().map(|t| t.a1).collect::<Vec<_>>(),
                params
            );
        }
        *n.0 += 1;
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    eprintln!("roots compared on {compared} sets, {skipped} skipped (near a fold)");
    assert!(compared >= 500, "{compared} compared, {skipped} skipped");
}

/// The simulation with a small period cap: it ends (the step budget), and a result it calls
/// converged has no NaN; one it does not says why or ran out of periods.
#[test]
fn the_simulation_ends_within_its_budget_on_random_sets() {
    let cancel = Control::default();
    let opts = SimOptions {
        periods_max: 6,
        ..SimOptions::default()
    };
    let strategy = (
        accepted_params(),
        any_gamma(),
        prop_oneof![Just(Coupling::Printed), Just(Coupling::Housing)],
        prop_oneof![Just(Backbone::Microslip), Just(Backbone::Capped)],
    );
    let (mut ran, mut converged, mut slowest) = (0, 0, Duration::ZERO);
    let cell = std::cell::RefCell::new((&mut ran, &mut converged, &mut slowest));
    let result = runner(60, 3).run(&strategy, |(base, gamma, coupling, backbone)| {
        let params = DamperParams {
            coupling,
            backbone,
            ..base
        };
        let t = Instant::now();
        let r = time_domain::simulate(&params, gamma, &opts, &cancel);
        let dt = t.elapsed();
        let what = format!("simulate γ = {gamma:e}, {params:?}");
        prop_assert!(dt < SOLVE_BOUND, "{}: took {:?}", what, dt);
        let mut c = cell.borrow_mut();
        *c.2 = (*c.2).max(dt);
        match r {
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(is_message(&msg), "{}: {}", what, msg);
            }
            Ok(r) => {
                *c.0 += 1;
                prop_assert!(
                    r.periods <= opts.periods_max,
                    "{}: {} periods",
                    what,
                    r.periods
                );
                if r.converged {
                    *c.1 += 1;
                    let numbers = [
                        r.a1,
                        r.a2,
                        r.phase1,
                        r.phase2,
                        r.a1_half_peak_to_peak,
                        r.a2_half_peak_to_peak,
                        r.a1_h3,
                        r.a1_h5,
                        r.drift_per_period,
                        r.energy.input,
                        r.energy.discs,
                        r.energy.oil,
                        r.energy.kinetic_change,
                    ];
                    let all = numbers
                        .iter()
                        .chain(&r.harmonics1)
                        .chain(&r.harmonics2)
                        .chain(r.trace.iter().flatten());
                    prop_assert!(
                        all.into_iter().all(|v| v.is_finite()),
                        "{}: converged with a non-finite number: {:?}",
                        what,
                        r
                    );
                } else {
                    prop_assert!(
                        r.periods == opts.periods_max || r.stopped.is_some(),
                        "{}: stopped after {} periods without a reason",
                        what,
                        r.periods
                    );
                }
            }
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    eprintln!("simulations: {ran} ran, {converged} converged, slowest {slowest:?}");
    assert!(ran > 0);
}

// ---------------------------------------------------------------------------------------------
// Parsers: the state file, the preset file and the link, on random bytes and on random text that
// looks like what they read.

use damper_explorer::app::link;
use damper_explorer::app::state::{AppState, STATE_FILE_LIMIT};
use damper_explorer::study::sweep;

/// Random text from a short alphabet of TOML's own characters and words, so the parser gets
/// past its first byte.
fn tomlish_noise() -> impl Strategy<Value = String> {
    proptest::collection::vec(
        prop_oneof![
            Just("["),
            Just("]"),
            Just("[["),
            Just("]]"),
            Just("="),
            Just("\""),
            Just("'"),
            Just("{"),
            Just("}"),
            Just(","),
            Just("."),
            Just("\n"),
            Just(" "),
            Just("#"),
            Just("params"),
            Just("family"),
            Just("preset"),
            Just("p"),
            Just("1e400"),
            Just("-0"),
            Just("nan"),
            Just("inf"),
            Just("true"),
            Just("0x7f"),
            Just("\"\"\""),
            Just("\\u{0}"),
            Just("1979-05-27"),
            Just("é"),
        ],
        0..80,
    )
    .prop_map(|v| v.concat())
}

/// A number as a file might hold it: ordinary, huge, tiny, negative, not finite, or an integer.
fn toml_number() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|v| format!("{v:?}")),
        (-400i32..400, any::<bool>())
            .prop_map(|(e, neg)| format!("{}1e{e}", if neg { "-" } else { "" })),
        any::<i64>().prop_map(|v| v.to_string()),
        Just("nan".to_string()),
        Just("-inf".to_string()),
        Just("0.0".to_string()),
        (0.0..10.0f64).prop_map(|v| format!("{v}")),
    ]
}

fn toml_value() -> impl Strategy<Value = String> {
    let word = prop_oneof![
        Just("printed"),
        Just("housing"),
        Just("microslip"),
        Just("capped"),
        Just("gamma"),
        Just("hz"),
        Just("rpm"),
        Just("a"),
        Just("urad"),
        Just("deg"),
        Just("section"),
        Just("front"),
        Just("p"),
        Just("c"),
        Just("zz"),
        Just(""),
    ]
    .prop_map(|w| format!("\"{w}\""));
    prop_oneof![
        4 => toml_number(),
        1 => any::<bool>().prop_map(|b| b.to_string()),
        2 => word,
        1 => proptest::collection::vec(toml_number(), 0..40)
            .prop_map(|v| format!("[{}]", v.join(", "))),
        // far more curves than the panel allows
        1 => (13usize..600).prop_map(|n| format!("[{}]", vec!["1.0"; n].join(","))),
        1 => Just("{ p = 1.0 }".to_string()),
    ]
}

/// Random state files: the real tables and keys (and some that are not) with random values.
fn state_text() -> impl Strategy<Value = String> {
    let key = prop_oneof![
        Just("gamma_min"),
        Just("gamma_max"),
        Just("gamma_points"),
        Just("log_gamma"),
        Just("log_amplitude"),
        Just("show_a1"),
        Just("show_a2"),
        Just("selected_gamma"),
        Just("dark"),
        Just("animate"),
        Just("x_unit"),
        Just("order"),
        Just("amp_unit"),
        Just("schematic"),
        Just("key"),
        Just("values"),
        Just("coupling"),
        Just("backbone"),
        Just("p"),
        Just("mu"),
        Just("c"),
        Just("m0"),
        Just("mm"),
        Just("r"),
        Just("h1"),
        Just("h2"),
        Just("l"),
        Just("d"),
        Just("i1"),
        Just("i2"),
        Just("i3"),
        Just("g"),
        Just("nosuch"),
    ];
    let line = prop_oneof![
        6 => (key, toml_value()).prop_map(|(k, v)| format!("{k} = {v}")),
        1 => prop_oneof![Just("[params]"), Just("[family]"), Just("[other]"), Just("[[params]]")]
            .prop_map(String::from),
        1 => tomlish_noise(),
    ];
    proptest::collection::vec(line, 0..30).prop_map(|v| v.join("\n"))
}

fn preset_text() -> impl Strategy<Value = String> {
    let key = prop_oneof![
        Just("name"),
        Just("title"),
        Just("vary"),
        Just("values"),
        Just("x")
    ];
    let line = prop_oneof![
        6 => (key, toml_value()).prop_map(|(k, v)| format!("{k} = {v}")),
        2 => Just("[[preset]]".to_string()),
        1 => tomlish_noise(),
    ];
    proptest::collection::vec(line, 0..30).prop_map(|v| v.join("\n"))
}

/// FNV-1a over the text, low 24 bits: the link's documented check (`src/app/link.rs`), written
/// again here so that random bodies get past it.
fn signed_link(body: &str) -> String {
    let h = body.bytes().fold(0x811c_9dc5u32, |h, b| {
        (h ^ u32::from(b)).wrapping_mul(0x0100_0193)
    });
    format!("{body}~{:06x}", h & 0xff_ffff)
}

fn link_text() -> impl Strategy<Value = String> {
    let key = prop_oneof![
        Just("p"),
        Just("mu"),
        Just("c"),
        Just("m0"),
        Just("mm"),
        Just("d"),
        Just("g"),
        Just("cp"),
        Just("bb"),
        Just("fam"),
        Just("gr"),
        Just("lg"),
        Just("sel"),
        Just("x"),
        Just("o"),
        Just("au"),
        Just("la"),
        Just("s1"),
        Just("s2"),
        Just("zz"),
        Just(""),
    ];
    let value = prop_oneof![
        toml_number(),
        Just("0".to_string()),
        Just("1".to_string()),
        Just("housing".to_string()),
        Just("capped".to_string()),
        Just("rpm".to_string()),
        Just("urad".to_string()),
        (toml_number(), toml_number(), 0usize..30_000).prop_map(|(a, b, n)| format!("{a},{b},{n}")),
        (
            prop_oneof![Just("p"), Just("c"), Just("zz")],
            proptest::collection::vec(toml_number(), 0..20)
        )
            .prop_map(|(k, v)| format!("{k}:{}", v.join(","))),
        "[;=~:,a-z0-9.]{0,12}",
    ];
    let field = (key, value).prop_map(|(k, v)| format!("{k}={v}"));
    (
        prop_oneof![
            Just("dx1:"),
            Just("dx2:"),
            Just("dx3:"),
            Just("dx0:"),
            Just("dx:")
        ],
        proptest::collection::vec(field, 0..8),
        any::<bool>(),
    )
        .prop_map(|(prefix, fields, sign)| {
            let body = format!("{prefix}{}", fields.join(";"));
            if sign { signed_link(&body) } else { body }
        })
}

/// The documented limits, checked one by one (not through the parser's own validation): every
/// parameter in its range of the one table, γ inside its range with MIN below MAX, at most the
/// panel's points and curves, the selected γ on the grid, an engine order the units allow.
fn showable(s: &AppState) -> Result<(), TestCaseError> {
    use damper_explorer::app::state::{MAX_CURVES, MAX_POINTS};
    let in_range = |key: Key, v: f64| {
        let i = key.info();
        v.is_finite() && v >= i.min && v <= i.max && !(i.min_exclusive && v == i.min)
    };
    for info in &KEYS {
        let v = s.params.get(info.key);
        prop_assert!(in_range(info.key, v), "{} = {} accepted", info.name, v);
    }
    let (lo, hi) = (GammaGrid::MIN_GAMMA, GammaGrid::MAX_GAMMA);
    prop_assert!(
        lo <= s.gamma_min && s.gamma_min < s.gamma_max && s.gamma_max <= hi
            || (s.gamma_points == 1
                && s.gamma_min == s.gamma_max
                && lo <= s.gamma_min
                && s.gamma_max <= hi),
        "γ {}..{} accepted",
        s.gamma_min,
        s.gamma_max
    );
    prop_assert!(
        (1..=MAX_POINTS).contains(&s.gamma_points),
        "{} points",
        s.gamma_points
    );
    prop_assert!(
        (s.gamma_min..=s.gamma_max).contains(&s.selected_gamma),
        "selected γ {} outside {}..{}",
        s.selected_gamma,
        s.gamma_min,
        s.gamma_max
    );
    prop_assert!((0.5..=48.0).contains(&s.order), "engine order {}", s.order);
    if let Some(f) = &s.family {
        let Ok(key) = Key::parse(&f.key) else {
            return Err(TestCaseError::fail(format!(
                "a family of '{}' accepted",
                f.key
            )));
        };
        prop_assert!(f.values.len() <= MAX_CURVES, "{} curves", f.values.len());
        for &v in &f.values {
            prop_assert!(in_range(key, v), "family value {} accepted", v);
        }
    }
    Ok(())
}

/// What every parser must do with anything: return, with a state that can be shown or a message.
fn parse_all(text: &str) -> Result<(), TestCaseError> {
    match AppState::from_toml(text) {
        Ok(state) => {
            // what was accepted is what the explorer can show, and it survives its own save
            showable(&state)?;
            let back = AppState::from_toml(&state.to_toml());
            prop_assert_eq!(back.as_ref(), Ok(&state), "{}", state.to_toml());
        }
        Err(e) => prop_assert!(is_message(&e), "not a one-line message: {}", e),
    }
    match sweep::parse_presets(text) {
        Ok(presets) => {
            for p in presets {
                prop_assert!(p.vary_key().is_ok(), "{:?}", p);
            }
        }
        Err(e) => prop_assert!(is_message(&e.to_string()), "{}", e),
    }
    match link::decode(text, &AppState::default()) {
        Ok(state) => showable(&state)?,
        Err(e) => prop_assert!(is_message(&e.to_string()), "{}", e),
    }
    Ok(())
}

#[test]
fn the_parsers_take_random_bytes_without_panicking() {
    let bytes = proptest::collection::vec(any::<u8>(), 0..2000);
    runner(1500, 7)
        .run(&bytes, |b| parse_all(&String::from_utf8_lossy(&b)))
        .unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn the_state_file_parser_takes_random_toml_without_panicking() {
    let mut accepted = 0usize;
    let cell = std::cell::RefCell::new(&mut accepted);
    runner(1500, 8)
        .run(&state_text(), |t| {
            **cell.borrow_mut() += AppState::from_toml(&t).is_ok() as usize;
            parse_all(&t)
        })
        .unwrap_or_else(|e| panic!("{e}"));
    eprintln!("state files: {accepted} of 1500 accepted");
    assert!(accepted > 0, "the generator never made a valid state file");
}

#[test]
fn the_preset_parser_takes_random_toml_without_panicking() {
    runner(1000, 9)
        .run(&preset_text(), |t| parse_all(&t))
        .unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn the_link_decoder_takes_random_links_without_panicking() {
    let mut accepted = 0usize;
    let cell = std::cell::RefCell::new(&mut accepted);
    runner(2000, 10)
        .run(&link_text(), |t| {
            **cell.borrow_mut() += link::decode(&t, &AppState::default()).is_ok() as usize;
            parse_all(&t)
        })
        .unwrap_or_else(|e| panic!("{e}"));
    eprintln!("links: {accepted} of 2000 accepted");
    assert!(accepted > 0, "the generator never made a valid link");
}

fn scratch(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("damper-robust-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Issue 11's state file that opened on an empty plot, with a legend over half the window, and
/// wrote its 500 curves back: refused now, with a message that names what is wrong.
#[test]
fn the_issues_untrustworthy_state_file_is_refused() {
    let values = vec!["100.0"; 500].join(", ");
    let text = format!(
        "gamma_min = 1e-90\ngamma_max = 1e-89\n[params]\nm0 = 1e-250\n\
         [family]\nkey = \"m0\"\nvalues = [{values}]\n"
    );
    let e = AppState::from_toml(&text).unwrap_err();
    assert!(e.contains("m0") || e.contains("γ"), "{e}");
    // each fault on its own is refused too, by name
    for (text, names) in [
        ("gamma_min = 1e-90\ngamma_max = 1e-89\n", "γ"),
        ("[params]\nm0 = 1e-250\n", "m0"),
        ("[params]\nm0 = 1e-300\n", "m0"),
        ("[params]\ni2 = 1e-300\n", "i2"),
        (
            &format!(
                "[family]\nkey = \"p\"\nvalues = [{}]\n",
                vec!["1e5"; 500].join(",")
            ),
            "500",
        ),
    ] {
        let e = AppState::from_toml(text).unwrap_err();
        assert!(e.contains(names) && is_message(&e), "{text}: {e}");
    }
}

/// Issue 11, item 3: a state file above 1 MiB is refused before it is parsed, one at the limit
/// is read; 50 MiB of `[` (which took the parser 2.5 GB) is refused at once.
#[test]
fn state_and_preset_files_above_a_mebibyte_are_refused_unparsed() {
    let d = scratch("limits");
    let valid = "[params]\nc = 1.5\n";
    // a valid file padded with a comment to exactly the limit, then one byte more
    let pad = |total: usize| {
        let mut t = String::from(valid);
        t.push('#');
        t.push_str(&"x".repeat(total - t.len() - 1));
        t.push('\n');
        assert_eq!(t.len(), total);
        t
    };
    let limit = STATE_FILE_LIMIT as usize;
    let at = d.join("at.toml");
    std::fs::write(&at, pad(limit)).unwrap();
    let s = AppState::load(&at).expect("a file of exactly 1 MiB is read");
    assert_eq!(s.params.c, 1.5);
    let over = d.join("over.toml");
    std::fs::write(&over, pad(limit + 1)).unwrap();
    let e = AppState::load(&over).unwrap_err();
    assert!(e.contains("over.toml") && e.contains("larger than"), "{e}");
    assert!(is_message(&e), "{e}");
    let huge = d.join("huge.toml");
    std::fs::write(&huge, vec![b'['; 50 << 20]).unwrap();
    let t = Instant::now();
    let e = AppState::load(&huge).unwrap_err();
    assert!(e.contains("larger than"), "{e}");
    assert!(t.elapsed() < Duration::from_secs(1), "{:?}", t.elapsed());
    let _ = std::fs::remove_dir_all(&d);
    // presets: the same limit on the text
    let presets = "[[preset]]\nname = \"x\"\ntitle = \"t\"\n";
    let mut big = String::from(presets);
    big.push('#');
    big.push_str(&"x".repeat(sweep::PRESET_FILE_LIMIT + 1 - big.len()));
    assert_eq!(big.len(), sweep::PRESET_FILE_LIMIT + 1);
    let e = sweep::parse_presets(&big).unwrap_err().to_string();
    assert!(e.contains("larger than"), "{e}");
    big.pop();
    assert_eq!(sweep::parse_presets(&big).unwrap().len(), 1);
}

/// Messages that echo a huge number echo it short, not as a 300-digit decimal: the state
/// file's TOML errors and the link's γ checks too.
#[test]
fn state_and_link_messages_echo_huge_numbers_short() {
    let e = AppState::from_toml("gamma_points = -1.041530639083137e107").unwrap_err();
    assert!(short_numbers(&e), "{e}");
    for body in [
        "dx2:sel=1e300",
        "dx2:gr=1e300,1e301,5",
        "dx2:o=1e300",
        "dx2:p=1e300",
    ] {
        let e = link::decode(&signed_link(body), &AppState::default()).unwrap_err();
        assert!(is_message(&e.to_string()), "{body}: {e}");
    }
}
