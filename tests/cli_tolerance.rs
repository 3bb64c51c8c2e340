//! `tolerance` and the robust `optimize` as a script runs them: the summary and the designs,
//! shards merged back and checked, and bad input refused by name before any work.

mod common;

use common::cli::{dir, run, stderr};
use serde_json::Value;

/// A quick study: two objectives at one γ, two spreads, a limit, the indices.
const STUDY: [&str; 17] = [
    "tolerance",
    "--backbone",
    "capped",
    "--objective",
    "work-discs,peak-a1",
    "--at",
    "0.3",
    "--spread",
    "mu=uniform:25%",
    "--spread",
    "p=normal:5%",
    "--samples",
    "32",
    "--indices",
    "--limit",
    "peak-torque-ratio<1",
    "--seed=3",
];

#[test]
fn the_summary_and_the_designs_agree() {
    let o = run(&STUDY);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["kind"], "tolerance");
    assert_eq!(v["designs"], 32 * 4);
    assert_eq!(v["spreads"][0], "mu=uniform:25%");
    let work = &v["figures"][0];
    assert_eq!(work["name"], "work-discs");
    assert_eq!(work["answered"], 32);
    assert_eq!(work["indices"].as_array().unwrap().len(), 2);
    assert_eq!(v["figures"][2]["role"], "limit");
    // the CSV's A designs give the summary's mean and percentiles
    let mut args = STUDY.to_vec();
    args.extend(["--format", "csv"]);
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    assert_eq!(&header[..5], ["row", "block", "sample", "mu", "p"]);
    let col = header.iter().position(|h| *h == "work-discs").unwrap();
    let mut a: Vec<f64> = text
        .lines()
        .skip(1)
        .filter(|l| l.split(',').nth(1) == Some("A"))
        .map(|l| l.split(',').nth(col).unwrap().parse().unwrap())
        .collect();
    assert_eq!(a.len(), 32);
    a.sort_by(f64::total_cmp);
    let mean = a.iter().sum::<f64>() / 32.0;
    assert!((work["mean"].as_f64().unwrap() / mean - 1.0).abs() < 1e-12);
    assert_eq!(
        work["percentiles"]["50"].as_f64().unwrap(),
        (a[15] + a[16]) / 2.0
    );
    assert_eq!(work["min"].as_f64().unwrap(), a[0]);
    assert!(work["flagged"].is_object());
}

#[test]
fn the_flag_counts_are_the_designs_flags() {
    // the microslip law passes Ms near the resonance: samples flagged gross-slip
    let args = [
        "tolerance",
        "--objective",
        "peak-a1",
        "--spread",
        "mu=uniform:25%",
        "--spread",
        "p=uniform:50%",
        "--samples",
        "16",
    ];
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let mut csv = args.to_vec();
    csv.extend(["--format", "csv"]);
    let text = String::from_utf8(run(&csv).stdout).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "peak-a1_flags").unwrap();
    let mut counts = std::collections::BTreeMap::<String, u64>::new();
    for l in text.lines().skip(1) {
        for name in l
            .split(',')
            .nth(col)
            .unwrap()
            .split('|')
            .filter(|n| !n.is_empty())
        {
            *counts.entry(name.to_string()).or_default() += 1;
        }
    }
    let flagged: std::collections::BTreeMap<String, u64> = v["figures"][0]["flagged"]
        .as_object()
        .unwrap()
        .iter()
        .map(|(k, v)| (k.clone(), v.as_u64().unwrap()))
        .collect();
    assert_eq!(flagged, counts);
    assert!(flagged.contains_key("gross-slip"), "{flagged:?}");
}

#[test]
fn shards_merge_into_the_whole_study_and_check_says_what_is_missing() {
    let d = dir("tolerance-shards");
    let whole = d.join("whole.json");
    let mut args = STUDY.to_vec();
    let w = whole.to_str().unwrap();
    args.extend(["--out", w]);
    assert!(run(&args).status.success());
    let parts: Vec<String> = (1..=3)
        .map(|k| {
            d.join(format!("part-{k}.json"))
                .to_str()
                .unwrap()
                .to_string()
        })
        .collect();
    for (k, p) in parts.iter().enumerate() {
        let shard = format!("{}/3", k + 1);
        let mut args = STUDY.to_vec();
        args.extend(["--shard", &shard, "--out", p]);
        let o = run(&args);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let o = run(&["merge", &parts[0], &parts[2]]);
    assert_eq!(o.status.code(), Some(2));
    let o = run(&["merge", "--check", &parts[0], &parts[2]]);
    assert_eq!(o.status.code(), Some(2));
    let said = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(said.contains("missing: 2"), "{said}");
    assert!(said.contains("--shard {}/3 --resume"), "{said}");
    let merged = d.join("merged.json");
    let o = run(&[
        "merge",
        &parts[2],
        &parts[0],
        &parts[1],
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(&merged).unwrap(),
        std::fs::read(&whole).unwrap()
    );
    // a part of another study (another seed) is refused by the field that differs
    let other = d.join("other.json");
    let mut args = STUDY.to_vec();
    args.retain(|a| *a != "--seed=3");
    args.extend(["--shard", "2/3", "--out", other.to_str().unwrap()]);
    assert!(run(&args).status.success());
    let o = run(&["merge", &parts[0], other.to_str().unwrap(), &parts[2]]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("seed"), "{}", stderr(&o));
    // a whole study is not a part
    let o = run(&["merge", w, &parts[0]]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn bad_input_is_refused_by_name_before_any_work() {
    let base = ["tolerance", "--objective", "work-discs", "--at", "0.3"];
    for (extra, says) in [
        (vec!["--spread", "mu=gauss:5%"], "unknown shape"),
        (vec!["--spread", "mu=normal:-5%"], "width"),
        (vec!["--spread", "zz=normal:5%"], "zz"),
        (
            vec!["--spread", "mu=normal:5%", "--spread", "mu=uniform:1%"],
            "two spreads",
        ),
        (vec!["--spread", "mm=lognormal:5%"], "positive"),
        (
            vec!["--spread", "mu=normal:5%", "--samples", "1"],
            "samples",
        ),
        (
            vec!["--spread", "mu=normal:5%", "--samples", "70000"],
            "samples",
        ),
        (
            vec!["--spread", "mu=normal:5%", "--sampling", "grid"],
            "sampling",
        ),
        (vec!["--spread", "mu=normal:5%", "--shard", "1/2"], "--out"),
        (
            vec![
                "--spread",
                "mu=normal:5%",
                "--shard",
                "1/2",
                "--out",
                "/tmp/never-written.json",
                "--checkpoint-every",
                "1e30",
            ],
            "--checkpoint-every 1e30",
        ),
        (
            vec!["--spread", "mu=normal:5%", "--subject-to", "peak-a1<=2"],
            "--limit",
        ),
        (
            vec!["--spread", "mu=normal:5%", "--limit", "nothing<=2"],
            "nothing",
        ),
        (
            vec!["--spread", "mu=normal:5%", "--format", "svg"],
            "unknown format",
        ),
        (vec![], "--spread"),
    ] {
        let mut args = base.to_vec();
        args.extend(extra.iter());
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
        assert!(o.stdout.is_empty());
    }
    let o = run(&[
        "tolerance",
        "--objective",
        "work-discs,work-discs",
        "--at",
        "0.3",
        "--spread",
        "mu=normal:5%",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("twice"), "{}", stderr(&o));
}

#[test]
fn the_robust_optimum_is_reported_beside_the_nominal_one() {
    let o = run(&[
        "optimize",
        "--over",
        "p=1e4:1e6",
        "--objective",
        "work-discs",
        "--at",
        "0.3",
        "--backbone",
        "capped",
        "--solver",
        "hb",
        "--spread",
        "mu=uniform:25%",
        "--samples",
        "32",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let r = &v["robust"];
    assert_eq!(r["percentile"], 5.0);
    let (nom, rob) = (&r["nominal_optimum"], &r["robust_optimum"]);
    // each is the best at its own criterion
    assert!(rob["percentile"].as_f64() >= nom["percentile"].as_f64());
    assert!(nom["objective"].as_f64() >= rob["objective"].as_f64());
    assert_eq!(v["best"][0]["value"], rob["value"]);
    let o = run(&[
        "optimize",
        "--over",
        "p=1e4:1e6",
        "--objective",
        "work-discs",
        "--at",
        "0.3",
        "--percentile",
        "5",
    ]);
    assert_eq!(o.status.code(), Some(2), "--percentile without --spread");
    let o = run(&[
        "optimize",
        "--over",
        "p=1e4:1e6",
        "--objective",
        "work-discs",
        "--at",
        "0.3",
        "--spread",
        "mu=uniform:25%",
        "--percentile",
        "100",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("percentile"), "{}", stderr(&o));
}

#[test]
fn a_png_draws_the_histogram_beside_the_envelope() {
    let d = dir("tolerance-png");
    let out = d.join("study.png");
    let o = run(&[
        "tolerance",
        "--objective",
        "peak-a1",
        "--spread",
        "mu=uniform:25%",
        "--samples",
        "32",
        "--envelope",
        "4",
        "--format",
        "png",
        "--width",
        "900",
        "--height",
        "400",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = damper_explorer::render::read_png(&out).unwrap();
    assert_eq!((img.width, img.height), (900, 400));
    // the bars' blue fills much of the left half; the right half holds the curves
    let blueish = |x: u32, y: u32| {
        let p = img.pixel(x, y).unwrap();
        p[2] > 150 && p[0] < 150
    };
    let left = (0..450).flat_map(|x| (0..400).map(move |y| (x, y)));
    let right = (450..900).flat_map(|x| (0..400).map(move |y| (x, y)));
    assert!(left.filter(|&(x, y)| blueish(x, y)).count() > 10_000);
    assert!(right.filter(|&(x, y)| blueish(x, y)).count() > 1_000);
    for (extra, says) in [
        (vec!["--format", "png"], "--out"),
        (
            vec![
                "--format",
                "png",
                "--width",
                "100",
                "--out",
                out.to_str().unwrap(),
            ],
            "size",
        ),
    ] {
        let mut args = vec![
            "tolerance",
            "--objective",
            "peak-a1",
            "--spread",
            "mu=uniform:5%",
        ];
        args.extend(extra.iter());
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(says), "{}", stderr(&o));
    }
}

#[test]
fn a_link_carries_the_scatter_to_the_explorer() {
    let o = run(&[
        "link",
        "--spread",
        "mu=uniform:25%",
        "--spread",
        "c=normal:0.1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let link = String::from_utf8(o.stdout).unwrap();
    let state = damper_explorer::app::link::decode(
        link.trim(),
        &damper_explorer::app::state::AppState::default(),
    )
    .unwrap();
    assert_eq!(
        state.spread.get("mu").map(String::as_str),
        Some("uniform:25%")
    );
    assert_eq!(
        state.spread.get("c").map(String::as_str),
        Some("normal:0.1")
    );
    assert_eq!(state.spreads().unwrap().len(), 2);
    let o = run(&["link", "--spread", "mm=lognormal:5%"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn a_stopped_shard_resumes_from_its_part_into_the_part_computed_at_once() {
    use damper_explorer::io::tolerance_report::{part_json, read_part};
    let d = dir("tolerance-resume");
    let whole = d.join("part-1.json");
    let stopped = d.join("stopped.json");
    let with = |out: &std::path::Path, extra: &[&str]| {
        let mut args = STUDY.to_vec();
        args.extend(["--shard", "1/2", "--out", out.to_str().unwrap()]);
        args.extend(extra);
        run(&args)
    };
    let o = with(&whole, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    // a checkpoint that holds every other row of the shard, as a stop part-way leaves it
    let text = std::fs::read_to_string(&whole).unwrap();
    let mut part = read_part(&text).unwrap();
    let mut seen = 0;
    for row in part.body.rows.iter_mut().filter(|r| r.is_some()) {
        seen += 1;
        if seen % 2 == 0 {
            *row = None;
        }
    }
    assert!(seen > 10);
    std::fs::write(&stopped, part_json(&part.body, &part.command)).unwrap();
    let o = with(&stopped, &["--resume"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&stopped).unwrap(), text);
    // a complete part resumes to itself; a missing one is computed afresh
    let o = with(&stopped, &["--resume"]);
    assert!(o.status.success());
    assert_eq!(std::fs::read_to_string(&stopped).unwrap(), text);
    let fresh = d.join("fresh.json");
    assert!(with(&fresh, &["--resume"]).status.success());
    assert_eq!(std::fs::read_to_string(&fresh).unwrap(), text);
    // another shard's or another study's part is refused by what differs
    let mut args = STUDY.to_vec();
    args.extend([
        "--shard",
        "2/2",
        "--resume",
        "--out",
        whole.to_str().unwrap(),
    ]);
    let o = run(&args);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("shard 1/2"), "{}", stderr(&o));
    let mut args = STUDY.to_vec();
    args.retain(|a| *a != "--seed=3");
    args.extend([
        "--shard",
        "1/2",
        "--resume",
        "--out",
        whole.to_str().unwrap(),
    ]);
    let o = run(&args);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("another study's part (seed"),
        "{}",
        stderr(&o)
    );
    // --resume alone is refused
    let mut args = STUDY.to_vec();
    args.push("--resume");
    assert_eq!(run(&args).status.code(), Some(2));
}

#[test]
fn a_study_without_a_single_answer_says_so_and_why() {
    // a mean torque beyond every sample's slip torque: no steady state anywhere
    let o = run(&[
        "tolerance",
        "--backbone",
        "capped",
        "--set",
        "mm=100",
        "--objective",
        "work-discs",
        "--at",
        "0.3",
        "--spread",
        "mu=uniform:5%",
        "--samples",
        "8",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["figures"][0]["answered"], 0);
    assert!(v["figures"][0]["mean"].is_null());
    assert!(stderr(&o).contains("no design of the study has an answer for work-discs"));
    assert!(
        stderr(&o).contains("no steady state exists"),
        "{}",
        stderr(&o)
    );
}
