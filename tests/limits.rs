//! Design studies subject to limits (`--subject-to`): a constrained optimum against a dense scan
//! of the solver's own point solves, a constrained map against two unconstrained maps combined,
//! the limits through shards and `merge`, and "no solution, because …" where nothing is feasible.

use damper_explorer::model::grid::Solver;
use damper_explorer::model::solver::{SolverSpec, solver_for};
use damper_explorer::model::{Backbone, DamperParams, Key, ModelError};
use damper_explorer::numerics::control::Control;
use damper_explorer::study::limits::Limits;
use damper_explorer::study::map::{self, MapAxis, MapSpec, Shard};
use damper_explorer::study::objective::{Band, Flags, Objective, Study};
use damper_explorer::study::optimize::{OptimizeSpec, optimize};
use serde_json::Value;
use std::process::{Command, Output};

fn capped() -> DamperParams {
    DamperParams {
        backbone: Backbone::Capped,
        ..Default::default()
    }
}

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_damper-explorer"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// The friction work at γ = 0.3 by multi-harmonic balance, subject to `limits`.
fn work_at_0_3(limits: &[&str]) -> Study {
    Study::new(
        Objective::WorkDiscs,
        Band::At(0.3),
        SolverSpec::from(Some(Solver::MultiHarmonic)),
    )
    .unwrap()
    .with_limits(Limits::parse(limits).unwrap())
    .unwrap()
}

#[test]
fn a_constrained_optimum_is_the_edge_a_dense_scan_of_point_solves_finds() {
    // the friction work at γ = 0.3 peaks near p = 5.0e4 (capped backbone); a1 there is about
    // 1.64 and falls with p, so a1 ≤ 1.5 pushes the optimum up to where a1 = 1.5
    let base = capped();
    let study = work_at_0_3(&["peak-a1<=1.5"]);
    let spec = OptimizeSpec::new(Key::P, (1e4, 1e6), None, 41, study, base).unwrap();
    let o = optimize(&spec).unwrap();
    let best = &o.optima[0];

    // the dense scan: every p of a fine log grid solved at γ = 0.3 by the solver itself, the
    // best friction work among the states with a1 ≤ 1.5
    let n = 801;
    let (lo, hi) = (4e4f64, 8e4f64);
    let mut dense: Option<(f64, f64)> = None;
    for i in 0..n {
        let p = (lo.ln() + (hi.ln() - lo.ln()) * i as f64 / (n - 1) as f64).exp();
        let params = base.with(Key::P, p).unwrap();
        let solver = solver_for(&params, &study.solver).unwrap();
        for s in &solver.solve_at(0.3).solutions {
            if s.a1 <= 1.5 && dense.is_none_or(|(_, w)| s.energy_discs > w) {
                dense = Some((p, s.energy_discs));
            }
        }
    }
    let (p_dense, w_dense) = dense.unwrap();
    let step = (hi / lo).ln() / (n - 1) as f64;
    assert!(
        (best.x / p_dense).ln().abs() <= step,
        "optimum p {} against the dense scan's {p_dense}",
        best.x
    );
    let w = best.evaluation.value.unwrap();
    assert!(
        w >= w_dense && (w - w_dense) / w_dense < 2e-3,
        "work {w} against the dense scan's {w_dense}"
    );
    // on the limit's edge, and it says so; the unconstrained optimum lies below it
    let a1 = best.evaluation.limits[0].value.unwrap();
    assert!(a1 <= 1.5 && a1 > 1.5 - 1e-5, "a1 {a1}");
    assert!(best.evaluation.limits[0].holds && best.evaluation.feasible());
    assert_eq!(
        best.on_limit.map(|l| l.text()).as_deref(),
        Some("peak-a1<=1.5")
    );
    let free = OptimizeSpec {
        study: Study {
            limits: Limits::NONE,
            ..study
        },
        ..spec
    };
    let f = optimize(&free).unwrap();
    assert!(f.optima[0].x < best.x && f.optima[0].on_limit.is_none());
    assert!(f.optima[0].value() > w);
}

#[test]
fn a_constrained_map_flags_exactly_the_cells_whose_limit_figure_breaks_it() {
    // two unconstrained maps (the objective, the limit's figure) combined by hand against the
    // constrained map
    let base = DamperParams::default();
    let x = MapAxis::new(Key::P, 1e4, 1e6, 7, true, &base).unwrap();
    let y = MapAxis::new(Key::C, 0.1, 10.0, 5, true, &base).unwrap();
    let hb = SolverSpec::first_harmonic();
    let plain = |objective| {
        let s = Study::new(objective, Band::default(), hb).unwrap();
        let spec = MapSpec::new(x, y, s, base).unwrap();
        map::compute(&spec, Shard::WHOLE, &Control::default(), &mut |_| {}).0
    };
    let a1 = plain(Objective::PeakA1);
    let heat = plain(Objective::PeakHeatDiscs);
    let mut heats: Vec<f64> = heat
        .cells
        .iter()
        .map(|c| c.unwrap().value.unwrap())
        .collect();
    heats.sort_by(f64::total_cmp);
    let bound = heats[heats.len() / 2];
    let limit = format!("peak-heat-discs<={bound}");
    let study = Study::new(Objective::PeakA1, Band::default(), hb)
        .unwrap()
        .with_limits(Limits::parse(&[limit.as_str()]).unwrap())
        .unwrap();
    let spec = MapSpec::new(x, y, study, base).unwrap();
    let (r, _) = map::compute(&spec, Shard::WHOLE, &Control::default(), &mut |_| {});
    let mut expected_best: Option<(usize, f64)> = None;
    for k in 0..spec.cells() {
        let c = r.cells[k].unwrap();
        let h = heat.cells[k].unwrap().value.unwrap();
        let v = a1.cells[k].unwrap().value.unwrap();
        assert_eq!(
            c.value,
            Some(v),
            "cell {k}: the objective is unchanged by the limit"
        );
        assert_eq!(c.flags.contains(Flags::INFEASIBLE), h > bound, "cell {k}");
        if h <= bound && expected_best.is_none_or(|(_, b)| v < b) {
            expected_best = Some((k, v));
        }
    }
    assert_eq!(r.best(false).map(|(k, _)| k), expected_best.map(|(k, _)| k));
    assert!(!r.best(false).unwrap().1.flags.contains(Flags::INFEASIBLE));
}

#[test]
fn limits_travel_through_shards_and_merge_and_differing_limits_do_not_merge() {
    let d = std::env::temp_dir().join(format!("damper-limits-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let path = |n: &str| d.join(n).to_str().unwrap().to_string();
    let map = |extra: &[&str], out: &str| {
        let mut a = vec![
            "map",
            "--x",
            "p=1e4:1e6:5",
            "--y",
            "c=0.1:10:3",
            "--log-x",
            "--log-y",
            "--objective",
            "peak-a1",
            "--solver",
            "hb",
            "--subject-to",
            "peak-heat-discs<=2",
            "--subject-to",
            "no-gross-slip",
            "--out",
            out,
        ];
        a.extend(extra);
        let o = run(&a);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    map(&[], &path("whole.json"));
    map(&["--shard", "1/2"], &path("a.json"));
    map(&["--shard", "2/2"], &path("b.json"));
    let o = run(&[
        "merge",
        &path("a.json"),
        &path("b.json"),
        "--out",
        &path("m.json"),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let whole = std::fs::read(path("whole.json")).unwrap();
    assert_eq!(std::fs::read(path("m.json")).unwrap(), whole);
    let v: Value = serde_json::from_slice(&whole).unwrap();
    assert_eq!(
        v["subject_to"],
        serde_json::json!(["peak-heat-discs<=2", "no-gross-slip"])
    );
    assert_eq!(v["flag_bits"]["infeasible"], 64);
    // a part of the same map under another limit is another map
    let mut other = vec!["--shard", "2/2"];
    other.extend(["--subject-to", "peak-a2<=1"]);
    map(&other, &path("c.json"));
    let o = run(&["merge", &path("a.json"), &path("c.json")]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn where_nothing_meets_the_limits_the_answer_says_which_and_how_close() {
    let base = capped();
    let study = work_at_0_3(&["peak-a1<=1e-4"]);
    let spec = OptimizeSpec::new(Key::P, (1e4, 1e6), None, 11, study, base).unwrap();
    match optimize(&spec) {
        Err(ModelError::NoSolution(why)) => {
            assert!(why.contains("peak-a1<=0.0001"), "{why}");
            assert!(why.contains("least"), "{why}");
        }
        other => panic!("expected no solution, got {other:?}"),
    }
    let o = run(&[
        "optimize",
        "--over",
        "p=1e4:1e6",
        "--scan",
        "5",
        "--objective",
        "work-discs",
        "--at",
        "0.3",
        "--backbone",
        "capped",
        "--subject-to",
        "peak-a1<=1e-4",
    ]);
    // found by the work, as "no answer anywhere in the range" is: exit 1
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("meets peak-a1<=0.0001"), "{err}");
    // limits a study cannot take are refused before any work
    for (bad, says) in [
        (
            vec!["--at", "0.9", "--subject-to", "peak-a1=2"],
            "not NAME<=VALUE",
        ),
        (
            vec!["--at", "0.9", "--subject-to", "gamma-peak-a1>1"],
            "needs a band",
        ),
        (
            vec!["--gpu", "--subject-to", "peak-a1<=2"],
            "without limits",
        ),
        ([["--subject-to", "peak-a1<=2"]; 5].concat(), "at most 4"),
    ] {
        let mut a = vec![
            "map",
            "--x",
            "p=1e4:1e6:3",
            "--y",
            "c=0.1:10:3",
            "--objective",
            "peak-a1",
        ];
        a.extend(bad.iter().copied());
        let o = run(&a);
        assert_eq!(o.status.code(), Some(2), "{bad:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(says), "{bad:?}: {err}");
    }
}
