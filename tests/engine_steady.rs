//! The steady state under several engine orders at once (multi-harmonic balance on the orders'
//! base) against the simulation driven by the same torque, and against the single-order balance
//! where one order drives.

mod common;
use common::rel;

use damper_explorer::model::engine::{EngineFile, EngineOrder, Orders};
use damper_explorer::model::engine_steady::{EngineSteady, Speeds};
use damper_explorer::model::mhb::{Mhb, MhbSettings, solve::Verdict};
use damper_explorer::model::time_domain::runup::held;
use damper_explorer::model::{Backbone, DamperParams, Key};
use damper_explorer::numerics::control::Control;

fn engine_preset(backbone: Backbone) -> DamperParams {
    let p = damper_explorer::study::sweep::preset("engine")
        .unwrap()
        .base(&DamperParams::default())
        .unwrap();
    DamperParams { backbone, ..p }
}

/// The illustrative four-cylinder's orders (2, 4 and 6, with phases) and M0 = order 2's torque.
fn four_cylinder(backbone: Backbone) -> (DamperParams, Orders) {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/engine-4cyl.toml"
    ))
    .unwrap();
    let (orders, m0) = EngineFile::parse(&text).unwrap().orders(2.0).unwrap();
    (engine_preset(backbone).with(Key::M0, m0).unwrap(), orders)
}

fn order(order: f64, amplitude: f64, phase: f64) -> EngineOrder {
    EngineOrder::constant(order, amplitude, phase)
}

/// One order as an engine's list is today's single-order balance: with H fixed the same
/// equations, so the same answer to 10⁻⁹, at speeds below, at and above the resonance.
#[test]
fn one_order_alone_is_the_single_order_balance() {
    let p = engine_preset(Backbone::Microslip);
    let settings = MhbSettings {
        harmonics: Some(15),
        ..MhbSettings::default()
    };
    let e = EngineSteady::new(&p, &Orders::single(2.0), settings).unwrap();
    assert_eq!(e.base, 2.0);
    let single = Mhb::new(&p, settings).unwrap();
    let omega0 = p.derived().unwrap().omega0;
    for s in e
        .sweep(&Speeds::new(1_500.0, 6_000.0, 10).unwrap())
        .unwrap()
    {
        let st = s.state.as_ref().expect("an answer at every speed");
        let gamma = 2.0 * (2.0 * std::f64::consts::PI * s.rpm / 60.0) / omega0;
        let (point, _) = single.solve_at_with(gamma, Verdict::Skip);
        let want = point
            .solutions
            .iter()
            .min_by(|a, b| rel(a.a1, st.orders[0].a1).total_cmp(&rel(b.a1, st.orders[0].a1)))
            .expect("the single-order balance answers");
        let o = &st.orders[0];
        let context = || format!("{} rpm", s.rpm);
        assert_rel!(o.a1, want.a1, 1e-9, "{}", context());
        assert_rel!(o.a2, want.a2, 1e-9, "{}", context());
        // and the order alone beside it, by the single-order sweep, is the same answer
        assert_rel!(o.a1_alone.unwrap(), o.a1, 1e-9, "{o:?}");
        assert_rel!(
            st.linear_a1_half_peak_to_peak.unwrap(),
            st.a1_half_peak_to_peak,
            1e-9
        );
    }
}

/// Every order's amplitudes and the total twist at 20 speeds against the simulation run at a
/// constant speed under the same orders (order-tracked over whole periods of their base), both
/// backbones, and each order alone against the simulation of that order alone. With the cap
/// the discs ratchet under these orders though there is no mean torque; the drift is taken out
/// of the twist. Measured: the largest gap 0.44 % (order 6 at 1 000 rpm, √ law), 0.10 % capped.
#[test]
fn several_orders_agree_with_the_simulation_driven_by_the_same_torque() {
    for backbone in [Backbone::Microslip, Backbone::Capped] {
        let (p, orders) = four_cylinder(backbone);
        let e = EngineSteady::new(&p, &orders, MhbSettings::default()).unwrap();
        let speeds = Speeds::new(1_000.0, 6_000.0, 20).unwrap();
        for s in e.sweep(&speeds).unwrap() {
            let st = s.state.as_ref().expect("an answer at every speed");
            let sim = held(&p, &orders, s.rpm, 50_000_000).unwrap();
            assert!(sim.settled, "{} rpm", s.rpm);
            for (o, [a1, a2]) in st.orders.iter().zip(&sim.orders) {
                let context = || {
                    format!(
                        "{backbone:?} {} rpm order {}: a1 {} a2 {} against the simulation's {a1} {a2}",
                        s.rpm, o.order, o.a1, o.a2
                    )
                };
                assert_rel!(o.a1, *a1, 0.01, "{}", context());
                assert_rel!(o.a2, *a2, 0.01, "{}", context());
            }
            let [pp1, pp2] = sim.half_peak_to_peak;
            let context = || {
                format!(
                    "{backbone:?} {} rpm: half peak-to-peak {} {} against {pp1} {pp2}",
                    s.rpm, st.a1_half_peak_to_peak, st.a2_half_peak_to_peak
                )
            };
            assert_rel!(st.a1_half_peak_to_peak, pp1, 0.01, "{}", context());
            assert_rel!(st.a2_half_peak_to_peak, pp2, 0.01, "{}", context());
            // the order alone, as a single-order analysis has it
            let o = &st.orders[1];
            let alone = Orders::new(&[order(4.0, 1.0, 0.0)]).unwrap();
            let p4 = p
                .with(Key::M0, orders.as_slice()[1].amplitude * p.m0)
                .unwrap();
            let sim4 = held(&p4, &alone, s.rpm, 50_000_000).unwrap();
            let want = orders.as_slice()[1].amplitude * sim4.orders[0][0];
            assert_rel!(
                o.a1_alone.unwrap(),
                want,
                0.01,
                "{backbone:?} {} rpm: order 4 alone {} against {want}",
                s.rpm,
                o.a1_alone.unwrap()
            );
        }
    }
}

/// Half orders: a base of 0.5 (a period of two revolutions) with odd and even harmonics of it
/// driven, and an order whose torque is nothing, against the simulation.
#[test]
fn half_orders_share_a_base_of_two_revolutions() {
    let p = engine_preset(Backbone::Microslip);
    let orders = Orders::new(&[
        order(2.0, 1.0, 0.0),
        order(0.5, 0.3, 0.4),
        order(1.5, 0.2, -1.0),
        order(3.0, 0.0, 0.0),
    ])
    .unwrap();
    let e = EngineSteady::new(&p, &orders, MhbSettings::default()).unwrap();
    assert_eq!(e.base, 0.5);
    for rpm in [2_000.0, 3_000.0, 5_000.0] {
        let s = &e.sweep(&Speeds::new(rpm, rpm, 1).unwrap()).unwrap()[0];
        let st = s.state.as_ref().expect("an answer");
        let sim = held(&p, &orders, rpm, 50_000_000).unwrap();
        for (o, [a1, _]) in st.orders.iter().zip(&sim.orders).take(3) {
            assert_eq!(o.harmonic, (o.order / 0.5) as usize);
            assert_rel!(
                o.a1,
                *a1,
                0.01,
                "{rpm} rpm order {}: {} against {a1}",
                o.order,
                o.a1
            );
        }
        // an order of no torque has no single-order answer, and leaves the estimate whole
        assert_eq!(st.orders[3].a1_alone, None);
        assert!(st.linear_a1_half_peak_to_peak.is_some());
    }
}

#[test]
fn orders_without_a_common_period_or_oil_are_refused_with_the_reason() {
    let p = engine_preset(Backbone::Microslip);
    let odd = Orders::new(&[order(2.0, 1.0, 0.0), order(2.3, 0.2, 0.0)]).unwrap();
    let e = EngineSteady::new(&p, &odd, MhbSettings::default())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("2.3") && e.contains("0.5"), "{e}");
    let dry = DamperParams { c: 0.0, ..p };
    let two = Orders::new(&[order(2.0, 1.0, 0.0), order(4.0, 0.3, 0.0)]).unwrap();
    let e = EngineSteady::new(&dry, &two, MhbSettings::default())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("c = 0"), "{e}");
    let e = Speeds::new(6_000.0, 800.0, 10).unwrap_err().to_string();
    assert!(e.contains("MIN < MAX"), "{e}");
}

const ENGINE_FILE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/engine-4cyl.toml");

/// `sweep --preset engine --engine <the four-cylinder> --speed SPEED`, and its JSON.
fn sweep_engine(speed: &str) -> ([&str; 7], serde_json::Value) {
    sweep_engine_file(ENGINE_FILE, speed)
}

/// `sweep --preset engine --engine FILE --speed SPEED`, and its JSON.
fn sweep_engine_file<'a>(file: &'a str, speed: &'a str) -> ([&'a str; 7], serde_json::Value) {
    let args = [
        "sweep", "--preset", "engine", "--engine", file, "--speed", speed,
    ];
    let o = common::cli::run(&args);
    assert!(o.status.success(), "{}", common::cli::stderr(&o));
    (args, serde_json::from_slice(&o.stdout).unwrap())
}

/// `sweep --engine`: the JSON names the solver, the orders and their harmonics, and gives every
/// speed each order's amplitude beside the order alone and the linear estimate; the CSV has
/// its header's columns; what does not apply to a speed sweep is refused by name.
#[test]
fn sweep_engine_on_the_command_line() {
    use common::cli::{run, stderr};
    let (args, v) = sweep_engine("1000:6000:3");
    assert_eq!(v["solver"], "mhb");
    assert_eq!(v["engine"]["base_order"], 2.0);
    let harmonics: Vec<u64> = v["engine"]["orders"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| o["harmonic"].as_u64().unwrap())
        .collect();
    assert_eq!(harmonics, [1, 2, 3]);
    let speeds = v["speeds"].as_array().unwrap();
    assert_eq!(speeds.len(), 3);
    for s in speeds {
        for key in [
            "a1_half_peak_to_peak",
            "linear_a1_half_peak_to_peak",
            "heat_discs",
        ] {
            assert!(s[key].as_f64().is_some_and(f64::is_finite), "{key}: {s}");
        }
        let orders = s["orders"].as_array().unwrap();
        assert_eq!(orders.len(), 3);
        for o in orders {
            for key in ["a1", "a2", "a1_alone", "linear_a1"] {
                assert!(o[key].as_f64().is_some_and(|x| x > 0.0), "{key}: {o}");
            }
        }
    }
    // M0 is order 2's torque: the library's answer at 1 000 rpm
    let (p, orders) = four_cylinder(Backbone::Microslip);
    let e = EngineSteady::new(&p, &orders, MhbSettings::default()).unwrap();
    let lib = &e.sweep(&Speeds::new(1000.0, 1000.0, 1).unwrap()).unwrap()[0];
    assert_eq!(
        speeds[0]["orders"][0]["a1"].as_f64().unwrap(),
        lib.state.as_ref().unwrap().orders[0].a1
    );
    let csv = run(&[&args[..], &["--format", "csv"]].concat());
    assert!(csv.status.success(), "{}", stderr(&csv));
    let text = String::from_utf8(csv.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 4);
    let columns = lines[0].split(',').count();
    assert!(lines.iter().all(|l| l.split(',').count() == columns));
    assert!(lines[0].contains("order_6_linear_a1"));
    for (extra, says) in [
        (&["--solver", "hb"][..], "multi-harmonic balance"),
        (&["--gamma", "1"][..], "--gamma"),
        (&["--x-unit", "rpm"][..], "--x-unit"),
    ] {
        let o = run(&[&args[..], extra].concat());
        assert!(
            !o.status.success() && stderr(&o).contains(says),
            "{extra:?}: {}",
            stderr(&o)
        );
    }
    // speeds whose orders fall outside the model's γ range: refused before any output
    let o = run(&[
        "sweep",
        "--engine",
        ENGINE_FILE,
        "--speed",
        "0.001:1:3",
        "--format",
        "csv",
    ]);
    assert!(!o.status.success() && o.stdout.is_empty(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("order 2 at 0.001 rpm"),
        "{}",
        stderr(&o)
    );
    let dir = common::cli::dir("engine-broken");
    let broken = dir.join("broken.toml");
    std::fs::write(
        &broken,
        "title = \"x\"\norigin = \"y\"\n[[order]]\norder = 2.0\ntorque = \"a\"\n",
    )
    .unwrap();
    let o = run(&["sweep", "--engine", broken.to_str().unwrap()]);
    assert!(
        stderr(&o).contains("a number [N m] or a table"),
        "{}",
        stderr(&o)
    );
    let o = run(&["sweep", "--engine", ENGINE_FILE, "--speed", "6000:800:4"]);
    assert!(
        !o.status.success() && stderr(&o).contains("--speed"),
        "{}",
        stderr(&o)
    );
    // --loop: each speed's friction loop, a closed path through its turns
    let o = run(&[&args[..], &["--loop"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let looped: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let pts = looped["speeds"][0]["loop"].as_array().unwrap();
    assert!(pts.len() > 50, "{} points", pts.len());
    let phi: Vec<f64> = pts.iter().map(|p| p[0].as_f64().unwrap()).collect();
    let (lo, hi) = phi
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    // its twist spans the half peak-to-peak (over φst) times φst = M0/k, k = π G d⁴/(32 l)
    let par = |k: &str| looped["params"][k].as_f64().unwrap();
    let k = std::f64::consts::PI * par("g") * par("d").powi(4) / (32.0 * par("l"));
    let phi_st = par("m0") / k;
    let want = looped["speeds"][0]["a1_half_peak_to_peak"]
        .as_f64()
        .unwrap()
        * phi_st;
    assert_rel!(
        0.5 * (hi - lo),
        want,
        0.01,
        "{} against {want}",
        0.5 * (hi - lo)
    );
    assert!(speeds[0].get("loop").is_none());
    let o = run(&[&args[..], &["--loop", "--format", "csv"]].concat());
    assert!(
        !o.status.success() && stderr(&o).contains("--loop"),
        "{}",
        stderr(&o)
    );
    let o = run(&["sweep", "--speed", "800:6000:4"]);
    assert!(
        !o.status.success() && stderr(&o).contains("--engine"),
        "{}",
        stderr(&o)
    );
}

/// `sweep --engine --format png`: the total twist's curve (solid ink) is highest where the JSON
/// says the total peaks, within 3 % of the speed range; without --out it is refused.
#[test]
fn the_engine_sweeps_picture_peaks_where_its_numbers_do() {
    use common::cli::{dir, png_of, run, stderr};
    let (args, v) = sweep_engine("1000:6000:60");
    let (peak_rpm, _) = v["speeds"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            (
                s["rpm"].as_f64().unwrap(),
                s["a1_half_peak_to_peak"].as_f64().unwrap(),
            )
        })
        .fold((0.0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    let out = dir("engine-png").join("sweep.png");
    let (w, h) = (1000u32, 480u32);
    let img = png_of(&args, &out, (w, h));
    // the plot's inside (margins 70 left and right, 64 above, 52 below), off its frame
    let (x0, x1, y0, y1) = (73, w - 73, 67, h - 55);
    let ink = |x: u32, y: u32| {
        let i = 4 * (y * w + x) as usize;
        img.pixels[i..i + 3].iter().all(|&c| c < 60)
    };
    let top = (y0..y1)
        .find_map(|y| (x0..x1).find(|&x| ink(x, y)).map(|x| (x, y)))
        .expect("the total is drawn");
    let share = f64::from(top.0 - 70) / f64::from(w - 140);
    let want = (peak_rpm - 1000.0) / 5000.0;
    assert!(
        (share - want).abs() < 0.03,
        "the highest ink at {share:.3} of the range, the JSON's peak at {want:.3} ({peak_rpm} rpm)"
    );
    let o = run(&[&args[..], &["--format", "png"]].concat());
    assert!(
        !o.status.success() && stderr(&o).contains("--out"),
        "{}",
        stderr(&o)
    );
}

/// An engine file whose order 2 rises with speed (a table of [rpm, N m]) and whose order 4 is
/// constant.
const TABLED: &str = r#"
title = "tabled"
origin = "a test"
[[order]]
order = 2.0
torque = [[1000.0, 60.0], [3000.0, 100.0], [6000.0, 80.0]]
[[order]]
order = 4.0
torque = 30.0
phase = 0.6
"#;

/// Torques against speed: a flat table is the constant torque (the orders together bit for
/// bit); a rising one agrees with the simulation held at each speed under the torques there,
/// each order alone with the simulation of it alone at its torque there, and a slow run-up
/// under the same table tracks the steady answers.
#[test]
fn torques_that_change_with_speed() {
    let engine = engine_preset(Backbone::Microslip);
    let file = EngineFile::parse(TABLED).unwrap();
    let (orders, m0) = file.orders(2.0).unwrap();
    assert_eq!(m0, 100.0);
    assert!(orders.tabled());
    let p = engine.with(Key::M0, m0).unwrap();
    // flat: the same as constant
    let flat = EngineFile::parse(&TABLED.replace(
        "[[1000.0, 60.0], [3000.0, 100.0], [6000.0, 80.0]]",
        "[[1000.0, 100.0], [6000.0, 100.0]]",
    ))
    .unwrap()
    .orders(2.0)
    .unwrap()
    .0;
    let constant = EngineFile::parse(
        &TABLED.replace("[[1000.0, 60.0], [3000.0, 100.0], [6000.0, 80.0]]", "100.0"),
    )
    .unwrap()
    .orders(2.0)
    .unwrap()
    .0;
    let speeds = Speeds::new(1_500.0, 5_000.0, 8).unwrap();
    let run = |o: &Orders| {
        EngineSteady::new(&p, o, MhbSettings::default())
            .unwrap()
            .sweep(&speeds)
            .unwrap()
    };
    let (a, b) = (run(&flat), run(&constant));
    for (x, y) in a.iter().zip(&b) {
        let (x, y) = (x.state.as_ref().unwrap(), y.state.as_ref().unwrap());
        assert_eq!(x.orders[0].a1, y.orders[0].a1);
        assert_rel!(
            x.orders[0].a1_alone.unwrap(),
            y.orders[0].a1_alone.unwrap(),
            2e-3
        );
    }
    // rising: against the simulation at the torques of each speed
    let e = EngineSteady::new(&p, &orders, MhbSettings::default()).unwrap();
    let swept = e.sweep(&Speeds::new(1_500.0, 5_000.0, 6).unwrap()).unwrap();
    for s in &swept {
        let st = s.state.as_ref().unwrap();
        let torque2 = orders.as_slice()[0].at(s.rpm);
        assert_rel!(st.orders[0].amplitude_over_m0, torque2, 1e-12);
        let sim = held(&p, &orders, s.rpm, 50_000_000).unwrap();
        for (o, [a1, _]) in st.orders.iter().zip(&sim.orders) {
            assert_rel!(
                o.a1,
                *a1,
                0.01,
                "{} rpm order {}: {} against the simulation's {a1}",
                s.rpm,
                o.order,
                o.a1
            );
        }
        let p2 = p.with(Key::M0, torque2 * m0).unwrap();
        let alone = held(&p2, &Orders::single(2.0), s.rpm, 50_000_000).unwrap();
        let want = torque2 * alone.orders[0][0];
        let got = st.orders[0].a1_alone.unwrap();
        assert_rel!(got, want, 0.01, "{} rpm: alone {got} against {want}", s.rpm);
    }
    // the Campbell diagram takes each order's torque as one value, and says so
    let dir = common::cli::dir("tabled");
    let path = dir.join("tabled.toml");
    std::fs::write(&path, TABLED).unwrap();
    let o = common::cli::run(&[
        "campbell",
        "--preset",
        "engine",
        "--engine",
        path.to_str().unwrap(),
    ]);
    let said = common::cli::stderr(&o);
    assert!(
        !o.status.success() && said.contains("torque table"),
        "{said}"
    );
    let (_, v) = sweep_engine_file(path.to_str().unwrap(), "2000:3000:2");
    assert_eq!(v["engine"]["orders"][0]["torque_table"][1][1], 100.0);
    assert_eq!(v["speeds"][1]["orders"][0]["amplitude_over_m0"], 1.0);
    // a slow run-up under the same table passes through the same steady answers
    use damper_explorer::model::time_domain::runup::{RunUpSpec, run_up};
    let spec = RunUpSpec::new(1_500.0, 5_000.0, 100.0, 2.0).with_excitation(orders);
    let mut rows = Vec::new();
    run_up(&p, &spec, &Control::default(), |r| {
        rows.push(*r);
        std::ops::ControlFlow::Continue(())
    })
    .unwrap();
    for s in &swept[1..5] {
        let r = rows
            .iter()
            .min_by(|a, b| (a.rpm - s.rpm).abs().total_cmp(&(b.rpm - s.rpm).abs()))
            .unwrap();
        let want = s.state.as_ref().unwrap().orders[0].a1;
        assert_rel!(
            r.orders[0][0],
            want,
            0.01,
            "run-up at {} rpm: {} against the steady {want} at {}",
            r.rpm,
            r.orders[0][0],
            s.rpm
        );
    }
}

/// A sweep whose cancel flag is set hands over no speed and says it was cancelled; one whose
/// flag stays down hands over every speed.
#[test]
fn a_cancelled_sweep_stops_before_its_speeds_and_says_so() {
    use std::ops::ControlFlow;
    let p = damper_explorer::study::sweep::preset("engine")
        .and_then(|e| e.base(&DamperParams::default()))
        .unwrap();
    let orders = Orders::new(&[
        EngineOrder::constant(2.0, 1.0, 0.0),
        EngineOrder::constant(4.0, 0.3, 0.0),
    ])
    .unwrap();
    let e = EngineSteady::new(&p, &orders, MhbSettings::default()).unwrap();
    let mut seen = 0;
    let speeds = Speeds::new(1000.0, 6000.0, 400).unwrap();
    let cancelled = Control::default();
    cancelled.stop();
    let r = e.sweep_until(&speeds, &cancelled, |_| {
        seen += 1;
        ControlFlow::Continue(())
    });
    let why = r.expect_err("a cancelled sweep is an error").to_string();
    assert_eq!((why.as_str(), seen), ("cancelled", 0));
    let speeds = Speeds::new(1000.0, 2000.0, 5).unwrap();
    let r = e.sweep_until(&speeds, &Control::default(), |_| {
        seen += 1;
        ControlFlow::Continue(())
    });
    assert!(r.is_ok() && seen == 5, "{r:?}, {seen}");
}
