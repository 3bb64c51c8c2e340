//! Run-up and coast-down against the steady state that multi-harmonic balance finds: slow
//! ramps track it, a jump region's two branches are followed one each way, fast ramps lower
//! and delay the peak.

mod common;
use common::rel;

use damper_explorer::model::grid::Solver;
use damper_explorer::model::solver::{SolverSpec, solver_for};
use damper_explorer::model::time_domain::runup::{RunStart, RunUpSpec, Tracked, run_up};
use damper_explorer::model::{Backbone, DamperParams};
use damper_explorer::numerics::control::Control;
use std::ops::ControlFlow;

fn rows(p: &DamperParams, spec: &RunUpSpec) -> Vec<Tracked> {
    let mut out = Vec::new();
    let s = run_up(p, spec, &Control::default(), |r| {
        out.push(*r);
        ControlFlow::Continue(())
    })
    .unwrap();
    assert!(s.stopped.is_none(), "{s:?}");
    assert_eq!(s.rows, out.len());
    out
}

/// The engine preset: the paper's damper at engine speeds.
fn engine() -> DamperParams {
    damper_explorer::study::sweep::preset("engine")
        .unwrap()
        .base(&DamperParams::default())
        .unwrap()
}

/// Every steady a1 at γ by multi-harmonic balance, lowest first.
fn steady(p: &DamperParams, gamma: f64) -> Vec<f64> {
    let spec = SolverSpec::from(Some(Solver::MultiHarmonic));
    let mut a1: Vec<f64> = solver_for(p, &spec)
        .unwrap()
        .solve_at(gamma)
        .solutions
        .iter()
        .map(|s| s.a1)
        .collect();
    a1.sort_by(f64::total_cmp);
    a1
}

/// The paper's data swept by order 2 through its resonance (γ 0.77–1.23) at 1 000 rpm/s up
/// and down, and with the cap through γ 0.4–1.0: every 40th row within 1 % of the steady state
/// at its γ (measured: 0.16 % at most).
#[test]
fn a_slow_run_up_and_coast_down_track_the_steady_state() {
    let paper = DamperParams::default();
    let capped = DamperParams {
        backbone: Backbone::Capped,
        ..paper
    };
    for (p, from, to) in [(paper, 30_000.0, 48_000.0), (capped, 15_600.0, 39_000.0)] {
        for (a, b) in [(from, to), (to, from)] {
            let spec = RunUpSpec::new(a, b, 1_000.0, 2.0);
            let all = rows(&p, &spec);
            assert!(all.len() > 1000, "{} rows", all.len());
            let mut worst: f64 = 0.0;
            for r in all.iter().step_by(40) {
                let s = steady(&p, r.gamma);
                assert_eq!(s.len(), 1, "{:?} at γ = {}", p.backbone, r.gamma);
                worst = worst.max(rel(r.a1, s[0]));
                assert_rel!(
                    r.a1,
                    s[0],
                    0.01,
                    "{:?} {a} → {b} rpm at γ = {}: run {} steady {}",
                    p.backbone,
                    r.gamma,
                    r.a1,
                    s[0]
                );
            }
            eprintln!("{:?} {a} → {b}: worst {worst:.2e}", p.backbone);
        }
    }
}

/// The jump region of a heavy ring in viscous oil (I3 = 1 kg m², C = 1000 N m s, three steady
/// states for γ ≈ 0.39–0.82): the run-up stays on the lower branch and jumps up past its end,
/// the coast-down stays on the upper one; each within 3 % of the branch balance finds.
#[test]
fn run_up_and_coast_down_follow_the_two_branches_of_a_jump_region() {
    let p = common::heavy_ring();
    // order 2: γ = 0.3 at 11 720 rpm, 1.0 at 39 066 rpm
    let up = rows(&p, &RunUpSpec::new(11_720.0, 39_066.0, 2_000.0, 2.0));
    let down = rows(&p, &RunUpSpec::new(39_066.0, 11_720.0, 2_000.0, 2.0));
    let at = |rs: &[Tracked], g: f64| {
        *rs.iter()
            .min_by(|a, b| (a.gamma - g).abs().total_cmp(&(b.gamma - g).abs()))
            .unwrap()
    };
    for g in [0.6, 0.7, 0.75] {
        let s = steady(&p, g);
        assert_eq!(s.len(), 3, "γ = {g}: {s:?}");
        let (u, d) = (at(&up, g), at(&down, g));
        let (lower, upper) = (steady(&p, u.gamma)[0], *steady(&p, d.gamma).last().unwrap());
        assert_rel!(u.a1, lower, 0.03, "γ = {g}: run-up {} lower {lower}", u.a1);
        assert_rel!(
            d.a1,
            upper,
            0.03,
            "γ = {g}: coast-down {} upper {upper}",
            d.a1
        );
    }
    // past the region's ends each has jumped onto the one branch left
    for g in [0.9, 0.35] {
        let s = steady(&p, g);
        assert_eq!(s.len(), 1, "γ = {g}");
        for (name, rs) in [("run-up", &up), ("coast-down", &down)] {
            let r = at(rs, g);
            assert_rel!(r.a1, s[0], 0.03, "{name} at γ = {g}: {} for {}", r.a1, s[0]);
        }
    }
}

/// A fast run-up lowers the peak and moves it to a higher speed, more the faster it is; a
/// fast coast-down meets its peak at a lower speed than the run-up (the paper's data, order 2,
/// windows of 8 revolutions, not the default's fewer at fast rates; measured at 3·10⁵ rpm/s: the run-up's peak 1.8 % lower and 900 rpm
/// later than the steady state's, the coast-down's 0.04 % lower and 45 rpm earlier: the
/// softening friction loop carries a falling sweep up its bent peak).
#[test]
fn a_fast_ramp_lowers_the_peak_and_moves_it_along_the_ramp() {
    let p = DamperParams::default();
    let peak = |a: f64, b: f64, rate: f64| {
        let spec = RunUpSpec {
            window_revs: 8,
            ..RunUpSpec::new(a, b, rate, 2.0)
        };
        let all = rows(&p, &spec);
        *all.iter().max_by(|x, y| x.a1.total_cmp(&y.a1)).unwrap()
    };
    let slow = peak(30_000.0, 48_000.0, 3_000.0);
    let faster = peak(30_000.0, 48_000.0, 1e5);
    let fast = peak(30_000.0, 48_000.0, 3e5);
    let fast_down = peak(48_000.0, 30_000.0, 3e5);
    assert!(
        fast.a1 < 0.99 * slow.a1,
        "fast {} slow {}",
        fast.a1,
        slow.a1
    );
    assert!(fast.a1 < faster.a1 && faster.a1 < slow.a1);
    assert!(
        fast.rpm > faster.rpm + 200.0,
        "fast at {} faster {}",
        fast.rpm,
        faster.rpm
    );
    assert!(faster.rpm > slow.rpm, "{} {}", faster.rpm, slow.rpm);
    assert!(
        fast_down.rpm < fast.rpm - 500.0,
        "down at {}",
        fast_down.rpm
    );
}

/// From rest the response builds up within the first windows (the paper's damping is heavy)
/// and then tracks the run settled at the first speed; the run stops with its reason when the
/// step budget runs out.
#[test]
fn a_run_from_rest_joins_the_settled_one_and_a_budget_stops_it_with_its_reason() {
    let p = DamperParams::default();
    let mut spec = RunUpSpec::new(30_000.0, 48_000.0, 10_000.0, 2.0);
    spec.start = RunStart::Rest;
    let rest = rows(&p, &spec);
    spec.start = RunStart::Settled;
    let settled = rows(&p, &spec);
    assert_eq!(rest.len(), settled.len());
    for (r, s) in rest.iter().zip(&settled).skip(16) {
        assert_rel!(r.rpm, s.rpm, 1e-9, "{} {}", r.rpm, s.rpm);
        assert_rel!(r.a1, s.a1, 1e-3, "at {} rpm: {} {}", r.rpm, r.a1, s.a1);
    }
    spec.max_steps = 5_000;
    let s = run_up(
        &p,
        &spec,
        &Control::default(),
        |_| ControlFlow::Continue(()),
    )
    .unwrap();
    assert!(
        s.stopped.as_deref().is_some_and(|w| w.contains("budget")),
        "{s:?}"
    );
    assert!(s.steps <= 5_000);
}

/// The engine preset is the paper's damper scaled to engine speeds: the same curves in γ (every
/// non-dimensional group kept), ω0 lower by √160, and the explorer's preset menu sets the same
/// parameters as the command line's `--preset engine`.
#[test]
fn the_engine_preset_has_the_papers_curves_at_engine_speeds() {
    use damper_explorer::model::grid::GammaGrid;
    let engine = damper_explorer::study::sweep::preset("engine")
        .unwrap()
        .base(&DamperParams::default())
        .unwrap();
    let paper = DamperParams::default();
    let (de, dp) = (engine.derived().unwrap(), paper.derived().unwrap());
    assert_rel!(dp.omega0 / de.omega0, 160f64.sqrt(), 1e-12);
    // order 2 at γ = 1 inside an engine's running range
    let rpm = 60.0 * de.omega0 / (2.0 * std::f64::consts::PI) / 2.0;
    assert!((800.0..6000.0).contains(&rpm), "{rpm}");
    let spec = SolverSpec::from(Some(Solver::MultiHarmonic));
    let grid = GammaGrid::new(0.05, 5.0, 40, false).unwrap();
    let a = solver_for(&engine, &spec).unwrap().sweep(&grid);
    let b = solver_for(&paper, &spec).unwrap().sweep(&grid);
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.solutions.len(), y.solutions.len(), "γ = {}", x.gamma);
        for (s, t) in x.solutions.iter().zip(&y.solutions) {
            let context = || format!("γ = {}", x.gamma);
            assert_rel!(s.a1, t.a1, 1e-5, "{}", context());
            assert_rel!(s.a2, t.a2, 1e-5, "{}", context());
        }
    }
    let mut state = damper_explorer::app::state::AppState::default();
    state.apply_preset("engine").unwrap();
    assert_eq!(state.params, engine);
}

/// More rows a revolution add rows between the whole revolutions and leave those unchanged.
#[test]
fn rows_between_revolutions_leave_the_whole_revolutions_rows_as_they_were() {
    let p = DamperParams::default();
    let one = RunUpSpec::new(30_000.0, 40_000.0, 20_000.0, 2.0);
    let four = RunUpSpec {
        rows_per_rev: 4,
        ..one
    };
    let (a, b) = (rows(&p, &one), rows(&p, &four));
    assert!(
        b.len() >= 4 * a.len() - 4 && b.len() <= 4 * a.len(),
        "{} {}",
        a.len(),
        b.len()
    );
    for (i, r) in a.iter().enumerate() {
        assert_eq!(*r, b[4 * i], "row {i}");
    }
    assert!(b.windows(2).all(|w| w[1].rpm > w[0].rpm));
}

mod orders {
    use super::*;
    use damper_explorer::model::time_domain::runup::{EngineFile, EngineOrder, Orders};

    /// One order given as an engine's list is the plain run, row for row.
    #[test]
    fn one_order_as_a_list_is_the_plain_run() {
        let p = engine();
        let plain = RunUpSpec::new(1_000.0, 4_000.0, 500.0, 2.0);
        let listed =
            plain.with_excitation(Orders::new(&[EngineOrder::constant(2.0, 1.0, 0.0)]).unwrap());
        assert_eq!(rows(&p, &plain), rows(&p, &listed));
    }

    /// A second order 10⁻⁶ as strong leaves the first within 10⁻⁵ and is itself tracked as
    /// the small thing it is; the whole illustrative engine (orders 2, 4 and 6) moves order 2's
    /// peak by more than 1 % from its run alone (measured: +2.8 % at 100 rpm/s): the friction
    /// loop is driven by the whole motion, so the orders do not superpose.
    #[test]
    fn orders_drive_together_continuously_and_do_not_superpose() {
        let p = engine();
        let alone = RunUpSpec::new(1_000.0, 6_000.0, 100.0, 2.0);
        // the plain run's samples (not the finer ones order 4 is given by default), so that
        // only the second order differs
        let small = RunUpSpec {
            samples_per_rev: alone.samples_per_rev,
            ..alone.with_excitation(
                Orders::new(&[
                    EngineOrder::constant(2.0, 1.0, 0.0),
                    EngineOrder::constant(4.0, 1e-6, 0.3),
                ])
                .unwrap(),
            )
        };
        let (a, b) = (rows(&p, &alone), rows(&p, &small));
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(&b) {
            assert_rel!(x.a1, y.a1, 1e-5, "at {} rpm: {} {}", x.rpm, x.a1, y.a1);
            assert_eq!(y.orders[0][0], y.a1);
            assert!(y.orders[1][0] > 0.0 && y.orders[1][0] < 1e-4 * y.a1);
        }
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/assets/engine-4cyl.toml"
        ))
        .unwrap();
        let (orders, m0) = EngineFile::parse(&text).unwrap().orders(2.0).unwrap();
        assert_eq!(orders.as_slice().len(), 3);
        let whole = rows(
            &p.with(damper_explorer::model::Key::M0, m0).unwrap(),
            &alone.with_excitation(orders),
        );
        let top = |rs: &[Tracked]| rs.iter().map(|r| r.a1).fold(0.0, f64::max);
        assert!(
            rel(top(&whole), top(&a)) > 0.01,
            "{} {}",
            top(&whole),
            top(&a)
        );
    }

    #[test]
    fn an_engine_file_outside_its_rules_is_refused_by_name() {
        let ok = "title = \"t\"\norigin = \"o\"\n[[order]]\norder = 2\ntorque = 100\n";
        assert!(EngineFile::parse(ok).unwrap().orders(2.0).is_ok());
        for (text, reference, word) in [
            (
                "origin = \"o\"\n[[order]]\norder = 2\ntorque = 1\n",
                2.0,
                "title",
            ),
            (&format!("{ok}speed = 3\n"), 2.0, "speed"),
            (
                &format!("{ok}[[order]]\norder = 2\ntorque = 5\n"),
                2.0,
                "twice",
            ),
            (
                &format!("{ok}[[order]]\norder = 100\ntorque = 5\n"),
                2.0,
                "0.5 to 48",
            ),
            (ok, 4.0, "no order 4"),
            (&ok.replace("torque = 100", "torque = 0"), 2.0, "above 0"),
            (&ok.replace("torque = 100", "torque = -5"), 2.0, "above 0"),
        ] {
            let e = EngineFile::parse(text)
                .and_then(|f| f.orders(reference))
                .map(|_| ())
                .unwrap_err()
                .to_string();
            assert!(e.contains(word), "{text}: {e}");
        }
        let many: String = (1..=9)
            .map(|k| format!("[[order]]\norder = {k}\ntorque = 1\n"))
            .collect();
        let e = EngineFile::parse(&format!("title = \"t\"\norigin = \"o\"\n{many}"))
            .unwrap()
            .orders(1.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("1 to 8 orders"), "{e}");
    }
}

/// The Campbell diagram's crossings (multi-harmonic balance at each order's own torque) are
/// where a slow run-up of that order alone peaks (the simulation): the engine preset's order 2
/// at 100 N m and order 4 at 35 N m, whose resonance lies higher (the microslip law stiffens as
/// the twist shrinks), within 1 %.
#[test]
fn each_orders_crossing_is_where_a_slow_run_up_of_it_peaks() {
    use damper_explorer::model::grid::GammaGrid;
    use damper_explorer::study::campbell::crossings;
    let engine = damper_explorer::study::sweep::preset("engine")
        .unwrap()
        .base(&DamperParams::default())
        .unwrap();
    let grid = GammaGrid::new(0.05, 5.0, 400, true).unwrap();
    let spec = SolverSpec::from(Some(Solver::MultiHarmonic));
    let found = crossings(&engine, &[(2.0, 100.0), (4.0, 35.0)], &grid, &spec).unwrap();
    let (two, four) = (found[0].clone().unwrap(), found[1].clone().unwrap());
    assert!(four.gamma > 1.2 * two.gamma, "{} {}", four.gamma, two.gamma);
    for c in [two, four] {
        let p = engine
            .with(damper_explorer::model::Key::M0, c.torque)
            .unwrap();
        let all = rows(&p, &RunUpSpec::new(1_000.0, 6_000.0, 100.0, c.order));
        let top = all.iter().max_by(|a, b| a.a1.total_cmp(&b.a1)).unwrap();
        assert_rel!(
            top.rpm,
            c.rpm,
            0.01,
            "order {}: run-up peak at {} rpm, crossing {}",
            c.order,
            top.rpm,
            c.rpm
        );
        assert_rel!(top.a1, c.a1, 0.01, "order {}: {} {}", c.order, top.a1, c.a1);
    }
}

mod profiles {
    use super::*;
    use damper_explorer::model::time_domain::runup::SpeedProfile;

    /// A profile of two points is the plain ramp, row for row (to round-off: the ramp's rate is
    /// computed another way).
    #[test]
    fn a_profile_of_one_piece_is_the_plain_ramp() {
        let p = engine();
        let plain = RunUpSpec::new(1_000.0, 4_000.0, 500.0, 2.0);
        let along = RunUpSpec::along(
            SpeedProfile::new(&[(0.0, 1_000.0), (6.0, 4_000.0)]).unwrap(),
            2.0,
        );
        assert_eq!(along.window_revs, plain.window_revs);
        let (a, b) = (rows(&p, &plain), rows(&p, &along));
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(&b) {
            assert_rel!(y.a1, x.a1, 1e-6, "{x:?} {y:?}");
            assert_rel!(y.rpm, x.rpm, 1e-9, "{x:?} {y:?}");
        }
    }

    /// Up to the resonance, held there, up again and back down: the speed of every row follows
    /// the profile at its time, the dwell settles onto the steady state at that speed (by
    /// multi-harmonic balance), and the run passes the resonance twice.
    #[test]
    fn a_dwell_at_the_resonance_settles_onto_the_steady_state() {
        let p = engine();
        let profile = SpeedProfile::parse("0:2000,4:2966,10:2966,12:4000,16:2000").unwrap();
        let spec = RunUpSpec::along(profile, 2.0);
        let out = rows(&p, &spec);
        let at = |t: f64| {
            let pts = profile.points();
            let w = pts
                .windows(2)
                .find(|w| t <= w[1].0)
                .unwrap_or(&pts[pts.len() - 2..]);
            w[0].1 + (w[1].1 - w[0].1) * (t - w[0].0) / (w[1].0 - w[0].0)
        };
        for r in &out {
            // a row stands at its window's centre: the speed there, within the window's spread
            assert_rel!(r.rpm, at(r.time), 0.01, "{r:?} against {}", at(r.time));
        }
        let gamma = 2.0 * 2.0 * std::f64::consts::PI * 2966.0 / 60.0 / p.derived().unwrap().omega0;
        let want = steady(&p, gamma);
        let end_of_dwell = out
            .iter()
            .rfind(|r| r.time < 9.9)
            .expect("rows in the dwell");
        assert!(
            want.iter().any(|w| rel(end_of_dwell.a1, *w) < 0.005),
            "a1 {} at the dwell's end against the steady {want:?}",
            end_of_dwell.a1
        );
        let turn = out.iter().map(|r| r.rpm).fold(0.0, f64::max);
        assert_rel!(turn, 4_000.0, 0.01, "{turn}");
        assert_rel!(out.last().unwrap().rpm, 2_000.0, 0.02);
    }

    #[test]
    fn profiles_outside_their_rules_are_refused_by_name() {
        for (text, says) in [
            ("0:1000", "2 to"),
            ("1:1000,5:2000", "time 0"),
            ("0:1000,5:2000,5:3000", "increase"),
            ("0:1000,5:-2", "above 0"),
            ("0:1000,x", "T:RPM"),
        ] {
            let e = SpeedProfile::parse(text).unwrap_err().to_string();
            assert!(e.contains(says), "{text}: {e}");
        }
        let flat = RunUpSpec::along(SpeedProfile::parse("0:1000,5:1000").unwrap(), 2.0);
        assert!(
            flat.validate()
                .unwrap_err()
                .to_string()
                .contains("never changes")
        );
    }
}
