//! The command line as scripts use it: the JSON schema, CSV, and bad input.

mod common;

use common::cli::{png_of, run, stderr};
use serde_json::Value;

#[test]
fn sweep_json_has_the_documented_schema() {
    let o = run(&["sweep", "--preset", "fig3", "--gamma", "0.1:3:30"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let curves = v["curves"].as_array().unwrap();
    assert_eq!(curves.len(), 3);
    for c in curves {
        assert!(c["label"].is_string());
        // the default solver, named
        assert_eq!(c["solver"], "mhb");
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
        "--solver",
        "hb",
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
        (&["sweep", "--set", "p=-1e999"], "p = -1e999 is beyond"),
    ];
    // a value too large for a double is said as written (it was "p = inf"), cut short
    let long = format!("p=1{}", "0".repeat(400));
    let o = run(&["sweep", "--set", &long]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("p = 1000") && err.contains("(401 characters)"),
        "{err}"
    );
    assert!(!err.contains("inf") && err.len() < 200, "{err}");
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

/// A temporary folder for one test, removed by the caller.
fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("damper-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn new_flags_refuse_bad_input_with_one_line() {
    let cases: &[(&[&str], &str)] = &[
        (
            &["sweep", "--format", "csv", "--x-unit", "rad"],
            "unknown x unit",
        ),
        (
            &["sweep", "--format", "csv", "--x-unit", "rpm"],
            "needs --order",
        ),
        (
            &[
                "sweep", "--format", "csv", "--x-unit", "rpm", "--order", "0",
            ],
            "engine order 0",
        ),
        (
            &[
                "sweep", "--format", "csv", "--x-unit", "rpm", "--order", "x",
            ],
            "invalid value",
        ),
        (&["sweep", "--x-unit", "hz"], "applies to --format csv"),
        (
            &["sweep", "--format", "csv", "--order", "2"],
            "applies to --x-unit rpm",
        ),
        (&["link", "--set", "zz=1"], "unknown parameter 'zz'"),
        (&["link", "--gamma", "99"], "outside the plotted range"),
        (
            &["render", "--state", "nonsense", "--out", "x.png"],
            "not a damper-explorer link",
        ),
        (
            &["render", "--state", "dx2:~000000", "--out", "x.png"],
            "damaged",
        ),
        (
            &[
                "render",
                "--state",
                "dx2:~4ee0d9",
                "--preset",
                "fig3",
                "--out",
                "x.png",
            ],
            "cannot be used with",
        ),
        (
            &["render", "--format", "gif", "--out", "x.gif"],
            "unknown format 'gif'",
        ),
        (&["--open", "garbage"], "not a damper-explorer link"),
        (&["--open", "dx7:~000000"], "newer damper-explorer"),
        (&["--present", "presets"], "for the window"),
    ];
    for (args, needle) in cases {
        let o = run(args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(o.stdout.is_empty(), "{args:?}");
    }
}

#[test]
fn csv_in_rpm_of_an_engine_order_follows_each_curves_omega0() {
    // fig 3 keeps ω0; a family of shaft diameters changes it, curve by curve
    let o = run(&[
        "sweep", "--format", "csv", "--x-unit", "rpm", "--order", "2", "--gamma", "0.5:2:4",
        "--preset", "fig3",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some(
            "curve,speed_rpm,gamma,branch,a1,a2,phase1,phase2,torque_amplitude,within_microslip,stable"
        )
    );
    let omega0 = damper_explorer::model::DamperParams::default()
        .derived()
        .unwrap()
        .omega0;
    let mut rows = 0;
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        let (rpm, gamma): (f64, f64) = (f[1].parse().unwrap(), f[2].parse().unwrap());
        let want = 60.0 * gamma * omega0 / (2.0 * std::f64::consts::PI * 2.0);
        assert!((rpm / want - 1.0).abs() < 1e-12, "{line}");
        rows += 1;
    }
    assert_eq!(rows, 12);
    let o = run(&[
        "sweep", "--format", "csv", "--x-unit", "hz", "--gamma", "1:1:1", "--set", "d=0.04",
    ]);
    let text = String::from_utf8(o.stdout).unwrap();
    let row: Vec<&str> = text.lines().nth(1).unwrap().split(',').collect();
    let thin = damper_explorer::model::DamperParams {
        d: 0.04,
        ..Default::default()
    };
    let f = thin.derived().unwrap().omega0 / (2.0 * std::f64::consts::PI);
    assert!(
        (row[1].parse::<f64>().unwrap() / f - 1.0).abs() < 1e-12,
        "{text}"
    );
    // without --x-unit the CSV is as before
    let plain = run(&["sweep", "--format", "csv", "--gamma", "1:1:1"]);
    assert!(
        String::from_utf8(plain.stdout)
            .unwrap()
            .starts_with("curve,gamma,branch,")
    );
}

#[test]
fn sweep_json_says_its_units() {
    let o = run(&["sweep", "--gamma", "1:1:1"]);
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    for k in [
        "gamma",
        "a1",
        "phase1",
        "torque_amplitude",
        "energy_discs_j",
        "heat_oil_w",
        "params",
    ] {
        assert!(v["units"][k].is_string(), "units.{k}");
    }
    assert_eq!(v["units"]["phase1"], "rad");
}

/// The link `link FLAGS` prints, after checking that `render --state LINK` draws the very
/// picture `render FLAGS` draws.
fn link_rendering_as_flags(dir: &std::path::Path, flags: &[&str]) -> String {
    let o = run(&[&["link"][..], flags].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let link = String::from_utf8(o.stdout).unwrap().trim().to_string();
    let size = ["--width", "480", "--height", "300", "--plot-only"];
    let (a, b) = (dir.join("flags.png"), dir.join("link.png"));
    let by_flags = run(&[
        &["render"][..],
        flags,
        &size[..],
        &["--out", a.to_str().unwrap()][..],
    ]
    .concat());
    assert!(by_flags.status.success(), "{}", stderr(&by_flags));
    let by_link = run(&[
        &["render", "--state", &link][..],
        &size[..],
        &["--out", b.to_str().unwrap()][..],
    ]
    .concat());
    assert!(by_link.status.success(), "{}", stderr(&by_link));
    let (a, b) = (
        damper_explorer::render::read_png(&a).unwrap(),
        damper_explorer::render::read_png(&b).unwrap(),
    );
    assert_eq!(
        a, b,
        "the picture of {link} differs from the flags' {flags:?}"
    );
    link
}

#[test]
fn a_link_from_flags_renders_what_the_flags_render() {
    let dir = scratch("link");
    let flags = ["--preset", "fig3", "--set", "c=2", "--gamma", "1.2"];
    let link = link_rendering_as_flags(&dir, &flags);
    // the default solver is written: a link without one means the first harmonic
    assert!(
        link.starts_with("dx3:") && link.contains("sv=m") && link.len() < 80,
        "{link}"
    );
    // the link is the state render builds from the flags
    let state = damper_explorer::app::link::decode(&link, &Default::default()).unwrap();
    assert_eq!(state.family.as_ref().unwrap().values, [0.8e5, 1.2e5, 1.5e5]);
    assert_eq!(state.params.c, 2.0);
    assert_eq!(state.selected_gamma, 1.2);
    // the solver travels too
    let flags = ["--solver", "mhb", "--harmonics", "5", "--gamma", "0.5"];
    let link = link_rendering_as_flags(&dir, &flags);
    assert!(
        link.starts_with("dx3:") && link.contains("sv=m,h5"),
        "{link}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Text content, element names and attributes of an SVG, parsed as XML (an error if it is not).
struct Svg {
    elements: Vec<(String, Vec<(String, String)>)>,
    texts: Vec<String>,
}

fn parse_svg(text: &str) -> Svg {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(text);
    let mut open: Vec<String> = Vec::new();
    let mut svg = Svg {
        elements: Vec::new(),
        texts: Vec::new(),
    };
    let mut in_text: Option<String> = None;
    loop {
        let ev = reader.read_event().expect("well-formed XML");
        let mut element = |e: &quick_xml::events::BytesStart| {
            let name = String::from_utf8(e.name().as_ref().to_vec()).unwrap();
            let attrs = e
                .attributes()
                .map(|a| {
                    let a = a.expect("a well-formed attribute");
                    (
                        String::from_utf8(a.key.as_ref().to_vec()).unwrap(),
                        a.normalized_value(quick_xml::XmlVersion::Implicit1_0)
                            .unwrap()
                            .into_owned(),
                    )
                })
                .collect();
            svg.elements.push((name.clone(), attrs));
            name
        };
        match ev {
            Event::Start(e) => {
                let name = element(&e);
                if name == "text" {
                    in_text = Some(String::new());
                }
                open.push(name);
            }
            Event::Empty(e) => {
                element(&e);
            }
            Event::End(e) => {
                let name = String::from_utf8(e.name().as_ref().to_vec()).unwrap();
                assert_eq!(
                    open.pop().as_deref(),
                    Some(name.as_str()),
                    "unbalanced </{name}>"
                );
                if name == "text" {
                    svg.texts.push(in_text.take().unwrap_or_default());
                }
            }
            Event::Text(t) => {
                if let Some(s) = &mut in_text {
                    s.push_str(&t.decode().unwrap());
                }
            }
            Event::GeneralRef(r) => {
                if let Some(s) = &mut in_text {
                    let name = r.decode().unwrap().into_owned();
                    s.push_str(match name.as_str() {
                        "amp" => "&",
                        "lt" => "<",
                        "gt" => ">",
                        "quot" => "\"",
                        "apos" => "'",
                        other => panic!("unknown entity {other}"),
                    });
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    assert!(open.is_empty(), "unclosed elements {open:?}");
    svg
}

fn attr<'a>(e: &'a (String, Vec<(String, String)>), name: &str) -> Option<&'a str> {
    e.1.iter().find(|(k, _)| k == name).map(|(_, v)| v.as_str())
}

#[test]
fn render_writes_an_svg_of_the_resonance_plot() {
    let dir = scratch("svg");
    let out = dir.join("fig3.svg");
    let o = run(&[
        "render",
        "--preset",
        "fig3",
        "--format",
        "svg",
        "--width",
        "900",
        "--height",
        "520",
        "--light",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    let svg = parse_svg(&text);
    let root = &svg.elements[0];
    assert_eq!(root.0, "svg");
    assert_eq!(attr(root, "width"), Some("900"));
    assert_eq!(attr(root, "height"), Some("520"));
    // the axis titles, tick labels, end labels and the legend, as in the window
    for t in [
        "γ = ω/ω0",
        "a = A/φst",
        "a1",
        "a2",
        "p = 0.80 × 10⁵ N/m² · multi-harmonic",
        "0.1",
        "1",
    ] {
        assert!(
            svg.texts.iter().any(|s| s == t),
            "no text '{t}' in {:?}",
            svg.texts
        );
    }
    // one path per curve and amplitude: three curves, a1 and a2 each
    let series: Vec<_> = svg
        .elements
        .iter()
        .filter(|e| e.0 == "path" && attr(e, "class") == Some("series"))
        .collect();
    assert_eq!(series.len(), 6);
    let colours: std::collections::HashSet<_> = series.iter().map(|e| attr(e, "stroke")).collect();
    assert_eq!(
        colours.len(),
        6,
        "a1 and a2 of each curve have their own tone"
    );
    // the range outside microslip is shaded
    assert!(
        svg.elements
            .iter()
            .any(|e| attr(e, "class") == Some("band"))
    );
    // a jump region's unstable branch is dashed, and the units are the ones asked for
    let jump = dir.join("jump.svg");
    let link = run(&["link", "--set", "i3=1", "--set", "c=1000"]);
    let mut state = String::from_utf8(link.stdout).unwrap().trim().to_string();
    // the same state in µrad, written by hand with its check
    let body = state.split('~').next().unwrap().to_string() + ";au=urad";
    let mut h: u32 = 0x811c_9dc5;
    for b in body.bytes() {
        h = (h ^ u32::from(b)).wrapping_mul(16_777_619);
    }
    state = format!("{body}~{:06x}", h & 0xff_ffff);
    let o = run(&[
        "render",
        "--state",
        &state,
        "--format",
        "svg",
        "--out",
        jump.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let svg = parse_svg(&std::fs::read_to_string(&jump).unwrap());
    assert!(
        svg.elements
            .iter()
            .any(|e| e.0 == "path" && attr(e, "stroke-dasharray").is_some())
    );
    assert!(svg.texts.iter().any(|s| s == "A [µrad]"), "{:?}", svg.texts);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn runup_writes_its_rows_and_a_summary_against_the_steady_state() {
    let o = run(&[
        "runup", "--from", "30000", "--to", "48000", "--rate", "10000", "--order", "2",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["run"]["order"], 2.0);
    assert_eq!(v["run"]["start"], "settled");
    assert_eq!(v["params"]["p"], 6e4);
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len() as u64, v["summary"]["rows"].as_u64().unwrap());
    // a row each revolution after the first window: 18 000 rpm at 10 000 rpm/s, 1.8 s
    let revs = v["run"]["revolutions"].as_f64().unwrap();
    assert!(
        (rows.len() as f64 - (revs - 8.0)).abs() <= 2.0,
        "{} rows",
        rows.len()
    );
    let rpm: Vec<f64> = rows.iter().map(|r| r["rpm"].as_f64().unwrap()).collect();
    assert!(rpm.windows(2).all(|w| w[1] > w[0]), "speeds rise");
    for k in [
        "time_s",
        "gamma",
        "a1",
        "a2",
        "a1_half_peak_to_peak",
        "a2_half_peak_to_peak",
    ] {
        assert!(rows[0][k].is_f64(), "rows[0].{k}");
    }
    let s = &v["summary"];
    assert_eq!(s["steady_peak"]["solver"], "mhb");
    let ratio = s["peak_over_steady"].as_f64().unwrap();
    assert!(ratio > 0.99 && ratio <= 1.001, "{ratio}");
    assert!(s["why"].is_null());
    // the peak is a row's
    let peak = s["peak"]["a1"].as_f64().unwrap();
    assert!(rows.iter().any(|r| r["a1"].as_f64() == Some(peak)));
    // the coast-down runs the range the other way; CSV rows with the summary on stderr
    let o = run(&[
        "runup",
        "--from",
        "30000",
        "--to",
        "48000",
        "--rate",
        "10000",
        "--order",
        "2",
        "--coast-down",
        "--format",
        "csv",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout.clone()).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("time_s,rpm,gamma,a1,a2,a1_half_peak_to_peak,a2_half_peak_to_peak")
    );
    let first: Vec<f64> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    assert!(first[1] < 48_000.0 && first[1] > 47_000.0, "{first:?}");
    assert!(stderr(&o).starts_with("runup: {"), "{}", stderr(&o));
}

#[test]
fn runup_s_trace_is_the_time_signal_its_rows_were_tracked_from() {
    let d = common::cli::dir("runup-trace");
    let trace = d.join("trace.csv");
    let args = [
        "runup",
        "--preset",
        "engine",
        "--from",
        "2800",
        "--to",
        "3100",
        "--rate",
        "100",
        "--order",
        "2",
        "--window",
        "4",
        "--trace",
        trace.to_str().unwrap(),
    ];
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let text = std::fs::read_to_string(&trace).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("time_s,rpm,phi1_over_phist,phi2_over_phist")
    );
    let samples: Vec<[f64; 4]> = lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3]]
        })
        .collect();
    let per_rev = v["run"]["samples_per_revolution"].as_u64().unwrap() as usize;
    let revs = v["run"]["revolutions"].as_f64().unwrap();
    assert!(
        (samples.len() as f64 / per_rev as f64 - revs).abs() < 1.0,
        "{} samples, {revs} revolutions",
        samples.len()
    );
    assert!(
        samples
            .windows(2)
            .all(|w| w[1][0] > w[0][0] && w[1][1] > w[0][1])
    );
    // order 2's amplitude of φ1 over a row's four revolutions, by a plain Fourier sum over the
    // trace at constant crank angle, against the row's (tracked from the twist's rate)
    let rows = v["rows"].as_array().unwrap();
    for row in [
        &rows[rows.len() / 4],
        &rows[rows.len() / 2],
        &rows[3 * rows.len() / 4],
    ] {
        let t = row["time_s"].as_f64().unwrap();
        let c = samples.partition_point(|s| s[0] < t);
        let win = &samples[c - 2 * per_rev..c + 2 * per_rev];
        let (mut re, mut im) = (0.0, 0.0);
        for (k, s) in win.iter().enumerate() {
            let a = 2.0 * std::f64::consts::TAU * k as f64 / per_rev as f64;
            re += s[2] * a.cos();
            im += s[2] * a.sin();
        }
        let amp = 2.0 * re.hypot(im) / win.len() as f64;
        let a1 = row["a1"].as_f64().unwrap();
        assert!(
            (amp / a1 - 1.0).abs() < 0.01,
            "at {t} s: {amp} from the trace, {a1} tracked"
        );
    }
    // a run of more samples than the trace takes is refused before any work, as is a picture
    let long = run(&[
        "runup",
        "--preset",
        "engine",
        "--from",
        "1000",
        "--to",
        "6000",
        "--rate",
        "1",
        "--order",
        "2",
        "--trace",
        trace.to_str().unwrap(),
    ]);
    assert!(!long.status.success());
    assert!(
        stderr(&long).contains("--samples-per-rev"),
        "{}",
        stderr(&long)
    );
    let png = run(&[
        "runup", "--preset", "engine", "--from", "1000", "--to", "6000", "--rate", "100",
        "--order", "2", "--format", "png", "--out", "x.png", "--trace", "t.csv",
    ]);
    assert!(stderr(&png).contains("--trace"), "{}", stderr(&png));
    // the trace written before is still whole
    assert_eq!(std::fs::read_to_string(&trace).unwrap(), text);
}

/// Pixels of `img` within 40 of `c` in each channel.
fn pixels_near(img: &damper_explorer::render::RgbaImage, c: [u8; 3]) -> usize {
    (0..img.height)
        .flat_map(|y| (0..img.width).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let p = img.pixel(x, y).unwrap();
            (0..3).all(|i| p[i].abs_diff(c[i]) <= 40)
        })
        .count()
}

#[test]
fn render_draws_each_engine_view_alone() {
    let d = common::cli::dir("render-views");
    let (w, h) = (900u32, 520u32);
    let mut seen = Vec::new();
    for view in ["runup", "campbell", "orders"] {
        let out = d.join(format!("{view}.png"));
        let (ws, hs) = (w.to_string(), h.to_string());
        let args = [
            "render",
            "--preset",
            "engine",
            "--view",
            view,
            "--width",
            &ws,
            "--height",
            &hs,
            "--out",
            out.to_str().unwrap(),
        ];
        let o = run(&args);
        assert!(o.status.success(), "{view}: {}", stderr(&o));
        let img = damper_explorer::render::read_png(&out).unwrap();
        assert_eq!((img.width, img.height), (w, h));
        seen.push(img);
    }
    let area = (w * h) as usize;
    // the run-up's signal in the first curve's colour fills a good part of its picture; the
    // Campbell diagram marks its crossings in red; the order map's colour scale reaches yellow
    let blue = pixels_near(&seen[0], [31, 119, 180]);
    assert!(blue > area / 20, "{blue} signal pixels");
    let red = pixels_near(&seen[1], [217, 26, 26]);
    assert!(red > 50, "{red} crossing pixels");
    let yellow = pixels_near(&seen[2], [253, 231, 37]);
    assert!(yellow > 200, "{yellow} yellow pixels");
    assert!(pixels_near(&seen[1], [31, 119, 180]) < blue / 10);
    // a view that is not one, or as SVG, is refused naming it
    let o = run(&[
        "render",
        "--view",
        "loop",
        "--out",
        d.join("x.png").to_str().unwrap(),
    ]);
    assert!(!o.status.success() && stderr(&o).contains("runup, campbell and orders"));
    let o = run(&[
        "render",
        "--view",
        "runup",
        "--format",
        "svg",
        "--out",
        d.join("x.svg").to_str().unwrap(),
    ]);
    assert!(
        !o.status.success() && stderr(&o).contains("--view"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn runup_refuses_bad_input_naming_it() {
    for (args, word) in [
        (vec!["--rate", "0"], "rate"),
        (vec!["--rate", "-5"], "rate"),
        (vec!["--rate", "nan"], "rate"),
        (vec!["--order", "100"], "order"),
        (vec!["--to", "30000"], "two different speeds"),
        (vec!["--from", "-1"], "from"),
        (vec!["--rate", "1e-6"], "revolutions"),
        (vec!["--window", "0"], "--window"),
        (vec!["--window", "-3"], "--window"),
        (vec!["--start", "moving"], "--start"),
        (vec!["--samples-per-rev", "4"], "--samples-per-rev"),
    ] {
        let mut all = vec![
            "runup", "--from", "30000", "--to", "48000", "--rate", "1000", "--order", "2",
        ];
        // later flags override: clap takes the last of a repeated flag only where allowed, so
        // each case replaces its own flag's value
        for pair in args.chunks(2) {
            if let Some(i) = all.iter().position(|a| *a == pair[0]) {
                all[i + 1] = pair[1];
            } else {
                all.extend_from_slice(pair);
            }
        }
        let o = run(&all);
        assert_eq!(o.status.code(), Some(2), "{all:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(word), "{all:?}: {}", stderr(&o));
        assert!(o.stdout.is_empty(), "{all:?}");
    }
}

/// A preset that sets parameters of its own (engine) carries them into its link, as the
/// explorer's preset menu sets them.
#[test]
fn a_presets_own_parameters_are_in_its_link() {
    let o = run(&["link", "--preset", "engine"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let link = String::from_utf8(o.stdout).unwrap();
    assert!(
        link.contains("g=5e8") && link.contains("c=0.0790569"),
        "{link}"
    );
    // --set still overrides them
    let o = run(&["link", "--preset", "engine", "--set", "c=0.1"]);
    let link = String::from_utf8(o.stdout).unwrap();
    assert!(link.contains("c=0.1;") && link.contains("g=5e8"), "{link}");
}

#[test]
fn runup_with_an_engine_file_tracks_each_order() {
    let engine = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/engine-4cyl.toml");
    let o = run(&[
        "runup", "--preset", "engine", "--from", "1000", "--to", "3000", "--rate", "500",
        "--engine", engine,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["run"]["order"], 2.0, "the file's first order reports");
    assert_eq!(v["params"]["m0"], 100.0, "M0 is order 2's torque");
    let listed = v["run"]["engine"]["orders"].as_array().unwrap();
    assert_eq!(listed.len(), 3);
    assert!((listed[1]["amplitude_over_m0"].as_f64().unwrap() - 0.35).abs() < 1e-12);
    for r in v["rows"].as_array().unwrap() {
        let orders = r["orders"].as_array().unwrap();
        assert_eq!(orders.len(), 3);
        assert_eq!(orders[0]["a1"], r["a1"]);
        assert!(orders[2]["a1"].as_f64().unwrap() > 0.0);
    }
    // --alone: the reported order's peak with the others driving too against its run alone
    let o = run(&[
        "runup", "--preset", "engine", "--from", "1000", "--to", "6000", "--rate", "100",
        "--engine", engine, "--alone", "--format", "csv",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let said = stderr(&o);
    let summary: Value =
        serde_json::from_str(said.trim().strip_prefix("runup: ").unwrap()).unwrap();
    let ratio = summary["alone"]["peak_over_alone"].as_f64().unwrap();
    let (with, alone) = (
        summary["peak"]["a1"].as_f64().unwrap(),
        summary["alone"]["peak"]["a1"].as_f64().unwrap(),
    );
    assert!((ratio - with / alone).abs() < 1e-12);
    assert!(
        ratio > 1.01,
        "orders 4 and 6 beside it raise order 2's peak: {ratio}"
    );
    // without an engine file there is nothing to compare
    let o = run(&[
        "runup", "--from", "1000", "--to", "3000", "--rate", "500", "--order", "2", "--alone",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    // a broken file is refused, naming it
    let dir = scratch("engine-file");
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "title = \"x\"\n").unwrap();
    let o = run(&[
        "runup",
        "--from",
        "1000",
        "--to",
        "3000",
        "--rate",
        "500",
        "--engine",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("bad.toml"), "{}", stderr(&o));
}

#[test]
fn campbell_gives_each_orders_crossing_or_why_it_has_none() {
    let engine = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/engine-4cyl.toml");
    let o = run(&[
        "campbell",
        "--preset",
        "engine",
        "--engine",
        engine,
        "--running",
        "800:2800",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let orders = v["orders"].as_array().unwrap();
    assert_eq!(orders.len(), 3);
    for c in orders {
        let (n, hz, rpm) = (
            c["order"].as_f64().unwrap(),
            c["resonance_hz"].as_f64().unwrap(),
            c["crossing_rpm"].as_f64().unwrap(),
        );
        assert!((rpm - 60.0 * hz / n).abs() < 1e-9 * rpm, "{c}");
        assert_eq!(c["in_running_range"], rpm <= 2800.0, "{c}");
        assert_eq!(c["solver"], "mhb");
    }
    let band = v["resonance_hz_band"].as_array().unwrap();
    assert!(band[0].as_f64().unwrap() < band[1].as_f64().unwrap());
    // with the cap the curve only falls from the band's low end: no crossing, and why
    let o = run(&["campbell", "--orders", "2", "--backbone", "capped"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(
        v["orders"][0]["why"]
            .as_str()
            .unwrap()
            .contains("no resonance peak")
    );
    for bad in [
        vec!["campbell"],
        vec!["campbell", "--orders", "2,x"],
        vec!["campbell", "--orders", "100"],
        vec!["campbell", "--orders", "2", "--running", "6000:800"],
        vec!["campbell", "--orders", "2", "--band", "0:5"],
    ] {
        let o = run(&bad);
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {}", stderr(&o));
        assert!(o.stdout.is_empty(), "{bad:?}");
    }
}

/// The Campbell diagram's picture puts each crossing where the JSON says it is: the markers in
/// the order of the crossings' speeds across and of their frequencies up, spaced as the speeds
/// are; a bad picture request is refused before any work.
#[test]
fn campbell_draws_each_crossing_where_its_numbers_put_it() {
    let engine = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/engine-4cyl.toml");
    let args = [
        "campbell",
        "--preset",
        "engine",
        "--engine",
        engine,
        "--running",
        "800:6000",
    ];
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let mut crossings: Vec<(f64, f64)> = v["orders"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            (
                c["crossing_rpm"].as_f64().unwrap(),
                c["resonance_hz"].as_f64().unwrap(),
            )
        })
        .collect();
    let dir = scratch("campbell");
    let img = png_of(&args, &dir.join("campbell.png"), (900, 600));
    // the markers: red blobs, told apart by where they lie across
    let mut blobs: Vec<(f64, f64, usize)> = Vec::new();
    for x in 0..img.width {
        for y in 0..img.height {
            let p = img.pixel(x, y).unwrap();
            if !(p[0] > 180 && p[1] < 70 && p[2] < 70) {
                continue;
            }
            let (xf, yf) = (f64::from(x), f64::from(y));
            match blobs.iter_mut().find(|b| {
                (b.0 / b.2 as f64 - xf).abs() < 8.0 && (b.1 / b.2 as f64 - yf).abs() < 8.0
            }) {
                Some(b) => *b = (b.0 + xf, b.1 + yf, b.2 + 1),
                None => blobs.push((xf, yf, 1)),
            }
        }
    }
    let mut marks: Vec<(f64, f64)> = blobs
        .iter()
        .map(|b| (b.0 / b.2 as f64, b.1 / b.2 as f64))
        .collect();
    assert_eq!(marks.len(), 3, "{marks:?}");
    crossings.sort_by(|a, b| a.0.total_cmp(&b.0));
    marks.sort_by(|a, b| a.0.total_cmp(&b.0));
    // across: as the speeds, and spaced as they are
    let share =
        |v: &[(f64, f64)], f: fn(&(f64, f64)) -> f64| (f(&v[1]) - f(&v[0])) / (f(&v[2]) - f(&v[0]));
    let (want, got) = (share(&crossings, |c| c.0), share(&marks, |m| m.0));
    assert!(
        (want - got).abs() < 0.03,
        "speeds {crossings:?}, marks {marks:?}"
    );
    // up: the higher frequency higher in the picture (smaller y), spaced as the frequencies
    for (c, m) in crossings.iter().zip(&marks) {
        for (d, n) in crossings.iter().zip(&marks) {
            assert_eq!(c.1 > d.1, m.1 < n.1, "{crossings:?} {marks:?}");
        }
    }
    let hz = |v: &[(f64, f64)]| (v[1].1 - v[0].1) / (v[2].1 - v[0].1);
    assert!(
        (hz(&crossings) - hz(&marks)).abs() < 0.03,
        "{crossings:?} {marks:?}"
    );
    for (extra, says) in [
        (vec!["--format", "png"], "--out"),
        (vec!["--format", "svg"], "unknown format"),
        (vec!["--speed", "5:1"], "--speed"),
    ] {
        let mut bad = args.to_vec();
        bad.extend(extra);
        let o = run(&bad);
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{bad:?}: {}", stderr(&o));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The order map of a run-up puts order 2's resonance where the run's rows have it: across
/// the order 2 band the brightest colour lies at the speed of the largest tracked a1, at the
/// same share of the speed range as in the JSON; a run of one order is refused, as is a PNG
/// without --out.
#[test]
fn the_order_map_draws_order_2_s_resonance_at_its_speed() {
    let engine = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/engine-4cyl.toml");
    let args = [
        "runup", "--preset", "engine", "--from", "1000", "--to", "6000", "--rate", "300",
        "--engine", engine,
    ];
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let rows = v["rows"].as_array().unwrap();
    let rpm = |r: &Value| r["rpm"].as_f64().unwrap();
    let (lo, hi) = (rpm(&rows[0]), rpm(&rows[rows.len() - 1]));
    let top = rows
        .iter()
        .max_by(|a, b| {
            a["a1"]
                .as_f64()
                .unwrap()
                .total_cmp(&b["a1"].as_f64().unwrap())
        })
        .unwrap();
    let want = (rpm(top) - lo) / (hi - lo);
    let dir = scratch("order-map");
    let out = dir.join("orders.png");
    let img = png_of(&args, &out, (800, 360));
    // a row through the bottom band (order 2, the first): the frame's edges are the ink's grey,
    // the brightest viridis colour (yellow: red and green high, blue low) is the peak
    let y = (0.8 * f64::from(img.height)) as u32;
    let px = |x: u32| img.pixel(x, y).unwrap();
    let grey = |p: [u8; 4]| p[0] < 90 && p[0].abs_diff(p[1]) < 12 && p[1].abs_diff(p[2]) < 12;
    let edges: Vec<u32> = (0..img.width).filter(|&x| grey(px(x))).collect();
    let (left, right) = (f64::from(edges[0]), f64::from(*edges.last().unwrap()));
    let bright = |p: [u8; 4]| f64::from(p[0]) + f64::from(p[1]) - f64::from(p[2]);
    let peak = (edges[0] + 1..*edges.last().unwrap())
        .max_by(|&a, &b| bright(px(a)).total_cmp(&bright(px(b))))
        .unwrap();
    let got = (f64::from(peak) - left) / (right - left);
    assert!(
        (got - want).abs() < 0.03,
        "the peak at {got:.3} of the range in the picture, {want:.3} in the rows"
    );
    let single = [
        "runup",
        "--preset",
        "engine",
        "--from",
        "1000",
        "--to",
        "2000",
        "--rate",
        "500",
        "--order",
        "2",
        "--format",
        "png",
        "--out",
        out.to_str().unwrap(),
    ];
    let o = run(&single);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("two or more orders"), "{}", stderr(&o));
    let mut no_out = args.to_vec();
    no_out.extend(["--format", "png"]);
    let o = run(&no_out);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--out"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&dir);
}
