//! The command line as scripts use it: the JSON schema, CSV, and bad input.

use serde_json::Value;
use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_damper-explorer"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn sweep_json_has_the_documented_schema() {
    let o = run(&["sweep", "--preset", "fig3", "--gamma", "0.1:3:30"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let curves = v["curves"].as_array().unwrap();
    assert_eq!(curves.len(), 3);
    for c in curves {
        assert!(c["label"].is_string());
        assert_eq!(c["solver"], "closed-form");
        for k in [
            "p", "mu", "c", "m0", "mm", "r", "h1", "h2", "l", "d", "i1", "i2", "i3", "g",
        ] {
            assert!(c["params"][k].is_f64(), "params.{k}");
        }
        assert_eq!(c["params"]["coupling"], "printed");
        assert_eq!(c["params"]["backbone"], "microslip");
        for k in ["eta3", "kappa", "ms", "k", "omega0", "phi_st"] {
            assert!(c["derived"][k].as_f64().unwrap() > 0.0, "derived.{k}");
        }
        let points = c["points"].as_array().unwrap();
        assert_eq!(points.len(), 30);
        for p in points {
            assert!(p["gamma"].is_f64());
            let sols = p["solutions"].as_array().unwrap();
            assert!(!sols.is_empty());
            for s in sols {
                for k in ["a1", "a2", "phase1", "phase2", "torque_amplitude"] {
                    assert!(s[k].as_f64().unwrap().is_finite(), "{k}");
                }
                assert!(s["within_microslip"].is_boolean());
                // one steady state per γ here: the slow flow decides it
                assert_eq!(s["stable"], true);
            }
        }
    }
    let p: Vec<f64> = curves
        .iter()
        .map(|c| c["params"]["p"].as_f64().unwrap())
        .collect();
    assert_eq!(p, [0.8e5, 1.2e5, 1.5e5]);
}

#[test]
fn hb_solver_reports_stability_and_its_name() {
    let o = run(&[
        "sweep",
        "--coupling",
        "housing",
        "--backbone",
        "capped",
        "--gamma",
        "0.1:3:20",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let c = &v["curves"][0];
    assert_eq!(c["solver"], "hb");
    assert_eq!(c["params"]["coupling"], "housing");
    for p in c["points"].as_array().unwrap() {
        for s in p["solutions"].as_array().unwrap() {
            assert!(s["stable"].is_boolean());
        }
    }
}

#[test]
fn csv_has_one_row_per_solution() {
    let o = run(&[
        "sweep", "--preset", "fig6", "--gamma", "0.5:2:10", "--format", "csv",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "curve,gamma,branch,a1,a2,phase1,phase2,torque_amplitude,within_microslip,stable"
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 20);
    assert!(rows.iter().all(|r| r.len() == 10));
}

#[test]
fn set_overrides_every_curve_and_out_is_written() {
    let dir = std::env::temp_dir().join(format!("damper-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("curves.json");
    let o = run(&[
        "sweep",
        "--preset",
        "fig4",
        "--set",
        "m0=150",
        "--gamma",
        "0.5:1:3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(o.stdout.is_empty());
    let v: Value = serde_json::from_slice(&std::fs::read(&out).unwrap()).unwrap();
    for c in v["curves"].as_array().unwrap() {
        assert_eq!(c["params"]["m0"], 150.0);
    }
    let leftovers: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
    assert_eq!(leftovers.len(), 1, "temporary files left behind");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_input_exits_2_with_one_line() {
    let cases: &[(&[&str], &str)] = &[
        (&["sweep", "--set", "zz=1"], "unknown parameter 'zz'"),
        (&["sweep", "--set", "p=abc"], "not a number"),
        (&["sweep", "--set", "p"], "not KEY=VALUE"),
        (&["sweep", "--set", "p=NaN"], "p = NaN"),
        (&["sweep", "--set", "p=inf"], "p = inf"),
        (&["sweep", "--set", "i1=-0.3"], "i1 = -0.3"),
        (&["sweep", "--set", "d=0"], "d = 0"),
        (&["sweep", "--gamma", "2:1:10"], "empty"),
        (&["sweep", "--gamma", "1:2:0"], "points"),
        (&["sweep", "--gamma", "0:2:10"], "γ = 0 is outside"),
        (&["sweep", "--gamma", "1:2"], "MIN:MAX:N"),
        (&["sweep", "--preset", "fig9"], "unknown preset"),
        (&["sweep", "--coupling", "glued"], "unknown coupling"),
        (&["sweep", "--format", "xml"], "unknown format"),
        (
            &["sweep", "--solver", "closed-form", "--coupling", "housing"],
            "--solver hb",
        ),
        (
            &["sweep", "--solver", "closed-form", "--backbone", "capped"],
            "--solver hb",
        ),
        (
            &["sweep", "--out", "/nonexistent-dir/x.json"],
            "cannot write",
        ),
        (&["sweep", "--frobnicate"], "unexpected argument"),
        (&["sweep", "--preset", "fig3", "--set", "p=2e5"], "varies p"),
        (&["sweep", "--gamma", "1:1e9:10"], "γ = 1e9 is outside"),
    ];
    for (args, needle) in cases {
        let o = run(args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(o.stdout.is_empty(), "{args:?}");
    }
}

#[test]
fn harmonic_balance_on_a_one_point_grid() {
    for extra in [&[][..], &["--coupling", "housing"][..]] {
        let mut args = vec!["sweep", "--solver", "hb", "--gamma", "1:1:1"];
        args.extend_from_slice(extra);
        let o = run(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(
            v["curves"][0]["points"][0]["solutions"]
                .as_array()
                .unwrap()
                .len(),
            1,
            "{extra:?}"
        );
    }
}

#[test]
fn presets_lists_the_figures() {
    let o = run(&["presets"]);
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    for name in ["paper", "fig3", "fig4", "fig5", "fig6"] {
        assert!(text.lines().any(|l| l.starts_with(name)), "{name}");
    }
}

#[test]
fn bench_json_names_each_workload() {
    let o = run(&["bench", "--json", "--only", "closed_form"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let w = &v["closed_form_sweep_2000"];
    assert!(w["median_s"].as_f64().unwrap() > 0.0);
    assert!(w["runs"].as_u64().unwrap() >= 7);
}

#[test]
fn simulate_prints_one_object_per_gamma_with_the_hb_answer() {
    let dir = std::env::temp_dir().join(format!("damper-sim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let trace = dir.join("trace.csv");
    let o = run(&[
        "simulate",
        "--gamma",
        "0.8:1.2:3",
        "--trace",
        trace.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    let lines: Vec<Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 3);
    for v in &lines {
        for k in [
            "gamma",
            "a1",
            "a2",
            "phase1",
            "phase2",
            "a1_half_peak_to_peak",
            "a2_half_peak_to_peak",
        ] {
            assert!(v[k].as_f64().unwrap().is_finite(), "{k}");
        }
        assert!(v["harmonics"]["a1_h3"].is_f64() && v["harmonics"]["a1_h5"].is_f64());
        assert!(v["periods"].as_u64().unwrap() > 0);
        assert_eq!(v["converged"], true);
        let gap = (v["a2"].as_f64().unwrap() / v["hb"]["a2"].as_f64().unwrap() - 1.0).abs();
        assert!(gap < 0.05, "{v}");
    }
    let t = std::fs::read_to_string(&trace).unwrap();
    assert!(t.starts_with("gamma,t,phi1,phi2,torque\n"));
    assert!(t.lines().count() > 3 * 100);
    std::fs::remove_dir_all(&dir).unwrap();
    let bad = run(&["simulate", "--gamma", "-1"]);
    assert_eq!(bad.status.code(), Some(2), "{}", stderr(&bad));
}
