//! Maps across machines as a cluster user runs them: shards stopped and resumed, `merge
//! --check`, parts of other maps and versions, the scripts `cluster-script` prints (run as
//! printed with GNU parallel), and what a batch log shows.

mod common;

use common::cli::{BIN, dir, run, stderr};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A first-harmonic map of 8 400 cells: some seconds a shard.
const SLOW: [&str; 11] = [
    "map",
    "--x",
    "p=1e4:1e6:120",
    "--y",
    "c=0.1:10:70",
    "--log-x",
    "--log-y",
    "--objective",
    "peak-a1",
    "--solver",
    "hb",
];

/// A closed-form map of 35 cells.
const SMALL: [&str; 11] = [
    "map",
    "--x",
    "p=1e4:1e6:7",
    "--y",
    "c=0.1:10:5",
    "--log-x",
    "--log-y",
    "--objective",
    "peak-heat-oil",
    "--solver",
    "closed-form",
];

fn with<'a>(base: &[&'a str], more: &[&'a str]) -> Vec<&'a str> {
    base.iter().chain(more).copied().collect()
}

fn part(d: &Path, base: &[&str], k: usize, n: usize) -> PathBuf {
    let out = d.join(format!("part-{k}.json"));
    let shard = format!("{k}/{n}");
    let o = run(&with(
        base,
        &["--shard", &shard, "--out", out.to_str().unwrap()],
    ));
    assert!(o.status.success(), "{}", stderr(&o));
    out
}

#[test]
fn a_shard_killed_at_a_checkpoint_resumes_to_the_same_part() {
    let d = dir("shards-resume");
    let straight = part(&d, &SLOW, 2, 3);
    let straight_bytes = std::fs::read(&straight).unwrap();
    let cut = d.join("cut.json");
    let args = with(
        &SLOW,
        &[
            "--shard",
            "2/3",
            "--checkpoint-every",
            "0.2",
            "--out",
            cut.to_str().unwrap(),
        ],
    );
    let started = Instant::now();
    let mut child = Command::new(BIN)
        .args(&args)
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // killed (as a node failure would) once a checkpoint is there
    while !cut.exists() && started.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(50));
    }
    std::thread::sleep(Duration::from_millis(300));
    child.kill().unwrap();
    child.wait().unwrap();
    let check = run(&["merge", "--check", cut.to_str().unwrap()]);
    assert_eq!(check.status.code(), Some(2), "{}", stdout(&check));
    assert!(
        stdout(&check).contains("unfinished: shard 2"),
        "{}",
        stdout(&check)
    );
    // merge refuses it, naming what to do
    let o = run(&["merge", cut.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--resume"), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&std::fs::read(&cut).unwrap()).unwrap();
    let kept = v["cells"].as_array().unwrap().len();
    let resumed = run(&with(
        &SLOW,
        &["--shard", "2/3", "--resume", "--out", cut.to_str().unwrap()],
    ));
    assert!(resumed.status.success(), "{}", stderr(&resumed));
    assert_eq!(std::fs::read(&cut).unwrap(), straight_bytes);
    assert!(kept > 0 && kept < 2800, "{kept} cells at the kill");
    // resuming a finished part computes nothing and leaves it as it was
    let again = run(&with(
        &SLOW,
        &["--shard", "2/3", "--resume", "--out", cut.to_str().unwrap()],
    ));
    assert!(again.status.success(), "{}", stderr(&again));
    assert_eq!(std::fs::read(&cut).unwrap(), straight_bytes);
    // another shard's part is not resumed into
    let o = run(&with(
        &SLOW,
        &["--shard", "1/3", "--resume", "--out", cut.to_str().unwrap()],
    ));
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("shard 2/3"), "{}", stderr(&o));
    // nor another map's, naming what differs
    let o = run(&with(
        &with(&SLOW, &["--set", "m0=5"]),
        &["--shard", "2/3", "--resume", "--out", cut.to_str().unwrap()],
    ));
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("params.m0"), "{}", stderr(&o));
    // nor one written by another version of the program, though its digest holds
    let mut v: Value = serde_json::from_slice(&std::fs::read(&cut).unwrap()).unwrap();
    v["version"] = "0.0.1".into();
    redigest(&mut v);
    std::fs::write(&cut, v.to_string()).unwrap();
    let o = run(&with(
        &SLOW,
        &["--shard", "2/3", "--resume", "--out", cut.to_str().unwrap()],
    ));
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("written by damper-explorer 0.0.1")
            && stderr(&o).contains("without --resume"),
        "{}",
        stderr(&o)
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// FNV-1a (64 bits, hex) of `v` without its digest: the part format's check, computed again.
fn redigest(v: &mut Value) {
    let m = v.as_object_mut().unwrap();
    m.remove("digest");
    let h = Value::Object(m.clone())
        .to_string()
        .bytes()
        .fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
        });
    m.insert("digest".into(), format!("{h:016x}").into());
}

#[test]
fn merge_check_says_what_is_there_and_how_to_make_the_rest() {
    let d = dir("shards-check");
    let parts: Vec<PathBuf> = (1..=4).map(|k| part(&d, &SMALL, k, 4)).collect();
    let names: Vec<&str> = parts.iter().map(|p| p.to_str().unwrap()).collect();
    let o = run(&with(&["merge", "--check"], &names));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("complete: 4 of 4: 1-4"),
        "{}",
        stdout(&o)
    );
    assert!(stdout(&o).contains("the set is complete"));
    // two missing: a ready array list and a GNU parallel line that makes them
    let cwd = dir("shards-check-rerun");
    std::fs::copy(&parts[0], cwd.join("part-1.json")).unwrap();
    std::fs::copy(&parts[2], cwd.join("part-3.json")).unwrap();
    let o = Command::new(BIN)
        .args(["merge", "--check", "part-1.json", "part-3.json"])
        .current_dir(&cwd)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let text = stdout(&o);
    assert!(text.contains("missing: 2, 4"), "{text}");
    assert!(text.contains("sbatch --array=2,4 map.sh"), "{text}");
    let line = text
        .lines()
        .find(|l| l.contains("GNU parallel:"))
        .expect("a parallel line");
    assert!(line.contains(" ::: 2 4"), "{line}");
    assert!(line.contains("--out part-{}.json"), "{line}");
    // the line as printed makes the missing parts (the program by its path here)
    let line = line
        .split_once("GNU parallel: ")
        .unwrap()
        .1
        .replace("damper-explorer", BIN);
    let o = Command::new("sh")
        .args(["-c", &line])
        .current_dir(&cwd)
        .output()
        .unwrap();
    assert!(o.status.success(), "{line}: {}", stderr(&o));
    for k in [2, 4] {
        assert_eq!(
            std::fs::read(cwd.join(format!("part-{k}.json"))).unwrap(),
            std::fs::read(&parts[k - 1]).unwrap()
        );
    }
    // a shard twice
    let o = run(&["merge", "--check", names[0], names[1], names[1]]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("both shard 2/4"), "{}", stderr(&o));
    // another map's shard: the field that differs is named
    let other = d.join("other");
    std::fs::create_dir_all(&other).unwrap();
    let tol = part(&other, &with(&SMALL, &["--band", "0.05:4"]), 2, 4);
    let o = run(&["merge", "--check", names[0], tol.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("band.max: 5.0 and 4.0") || stderr(&o).contains("band.max: 5 and 4"),
        "{}",
        stderr(&o)
    );
    // another version: refused unless allowed
    let mut v: Value = serde_json::from_slice(&std::fs::read(&parts[3]).unwrap()).unwrap();
    v["version"] = "0.0.1".into();
    redigest(&mut v);
    let older = d.join("older.json");
    std::fs::write(&older, v.to_string()).unwrap();
    let set = [names[0], names[1], names[2], older.to_str().unwrap()];
    let o = run(&with(&["merge"], &set));
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("0.0.1"), "{}", stderr(&o));
    assert!(stderr(&o).contains("--allow-versions"), "{}", stderr(&o));
    let o = run(&with(&["merge", "--allow-versions"], &set));
    assert!(o.status.success(), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&d);
    let _ = std::fs::remove_dir_all(&cwd);
}

#[test]
fn the_gnu_parallel_script_runs_as_printed_and_merges_to_the_unsharded_map() {
    if Command::new("parallel").arg("--version").output().is_err() {
        panic!("GNU parallel is needed for this test: apt-get install parallel");
    }
    let d = dir("shards-parallel");
    let whole = run(&SMALL);
    assert!(whole.status.success(), "{}", stderr(&whole));
    let args = with(
        &["cluster-script", "--scheduler", "parallel", "--shards", "5"],
        &["--binary", BIN],
    );
    let o = run(&with(&args, &SMALL[1..]));
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::write(d.join("run.sh"), &o.stdout).unwrap();
    let ran = Command::new("sh")
        .arg("run.sh")
        .current_dir(&d)
        .output()
        .unwrap();
    assert!(ran.status.success(), "{}", stderr(&ran));
    assert_eq!(std::fs::read(d.join("map.json")).unwrap(), whole.stdout);
    // run again (as after a failure): nothing to do, the same map
    let again = Command::new("sh")
        .arg("run.sh")
        .current_dir(&d)
        .output()
        .unwrap();
    assert!(again.status.success(), "{}", stderr(&again));
    assert_eq!(std::fs::read(d.join("map.json")).unwrap(), whole.stdout);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn the_slurm_script_is_sound_shell_and_says_what_a_cluster_needs() {
    let o = run(&with(
        &[
            "cluster-script",
            "--scheduler",
            "slurm",
            "--shards",
            "4",
            "--threads",
            "2",
            "--time",
            "01:30:00",
        ],
        &with(&SMALL[1..], &["--subject-to", "peak-a1<=2"]),
    ));
    assert!(o.status.success(), "{}", stderr(&o));
    let script = stdout(&o);
    let syntax = Command::new("sh")
        .args(["-n", "-c", &script])
        .output()
        .unwrap();
    assert!(syntax.status.success(), "{}", stderr(&syntax));
    for needed in [
        "#SBATCH --array=1-4",
        "#SBATCH --cpus-per-task=2",
        "#SBATCH --time=01:30:00",
        "RAYON_NUM_THREADS=\"${SLURM_CPUS_PER_TASK:-2}\"",
        "--shard \"$SLURM_ARRAY_TASK_ID/4\" --resume",
        "sbatch --parsable map.sh",
        "--dependency=afterok:",
        "--kill-on-invalid-dep=yes",
        "merge --check",
        // a limit's < reaches the program quoted
        "'peak-a1<=2'",
    ] {
        assert!(script.contains(needed), "{needed} in\n{script}");
    }
    // run against a stand-in sbatch (a cluster's answers "JOBID;CLUSTER"): the map job is
    // submitted, then the merge job waiting on its id
    let d = dir("shards-slurm");
    let log = d.join("sbatch.log");
    let fake = d.join("sbatch");
    std::fs::write(
        &fake,
        format!(
            "#!/bin/sh\necho \"$*\" >> '{}'\nn=$(wc -l < '{}')\necho \"$((41 + n));local\"\n",
            log.display(),
            log.display()
        ),
    )
    .unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    let path = format!(
        "{}:{}",
        d.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let ran = Command::new("sh")
        .args(["-c", &script])
        .current_dir(&d)
        .env("PATH", path)
        .output()
        .unwrap();
    assert!(ran.status.success(), "{}", stderr(&ran));
    let calls = std::fs::read_to_string(&log).unwrap();
    let calls: Vec<&str> = calls.lines().collect();
    assert_eq!(
        calls,
        [
            "--parsable map.sh",
            "--parsable --dependency=afterok:42 --kill-on-invalid-dep=yes merge.sh"
        ]
    );
    assert!(
        stdout(&ran).contains("map: job 42 (tasks 1-4); merge: job 43, once all succeed"),
        "{}",
        stdout(&ran)
    );
    let task = std::fs::read_to_string(d.join("map.sh")).unwrap();
    assert!(
        task.starts_with("#!/bin/sh\n#SBATCH --job-name=damper-map\n"),
        "{task}"
    );
    // refused: the flags the script sets itself, and more shards than tiles
    let o = run(&with(
        &["cluster-script", "--scheduler", "slurm", "--shards", "4"],
        &with(&SMALL[1..], &["--shard", "1/4"]),
    ));
    assert_eq!(o.status.code(), Some(2));
    let o = run(&with(
        &[
            "cluster-script",
            "--scheduler",
            "parallel",
            "--shards",
            "36",
        ],
        &SMALL[1..],
    ));
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("35 tiles"), "{}", stderr(&o));
}

#[test]
fn the_documented_recipes_are_what_cluster_script_prints() {
    let source = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/src/cli/cluster_script.rs"
    ))
    .unwrap();
    // the module docs' text, as rustdoc shows it
    let docs: String = source
        .lines()
        .filter_map(|l| l.strip_prefix("//!"))
        .map(|l| format!("{}\n", l.strip_prefix(' ').unwrap_or(l)))
        .collect();
    // the docs' example, as their recipes were made
    let example = [
        "--x",
        "p=2e4:2e5:512",
        "--log-x",
        "--y",
        "c=0.3:3:512",
        "--log-y",
        "--objective",
        "peak-a1",
        "--backbone",
        "capped",
    ];
    for (scheduler, extra) in [
        ("parallel", vec![]),
        ("slurm", vec!["--threads", "4", "--time", "00:30:00"]),
    ] {
        let mut args = vec!["cluster-script", "--scheduler", scheduler, "--shards", "64"];
        args.extend(extra);
        args.extend(example);
        let o = run(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(
            docs.contains(&stdout(&o)),
            "the documented {scheduler} recipe is not what `{}` prints:\n{}",
            args.join(" "),
            stdout(&o)
        );
    }
}

#[test]
fn a_batch_log_gets_progress_lines_and_no_stray_ones() {
    // stderr a pipe, as a batch job's log file: lines at each tenth once 3 s have passed
    let o = run(&SLOW);
    assert!(o.status.success(), "{}", stderr(&o));
    let log = stderr(&o);
    let lines: Vec<&str> = log.lines().collect();
    assert!(!lines.is_empty(), "no progress in the log");
    for l in &lines {
        assert!(
            l.starts_with("map: ") && l.contains("/s, ") && l.contains('%'),
            "a stray line in the log: {l}"
        );
    }
    assert!(lines.last().unwrap().contains("100% (8400/8400)"), "{log}");
}

#[test]
fn a_headless_png_merge_prints_nothing_without_a_desktop_session() {
    // a batch node: no XDG_RUNTIME_DIR, no display. Where Mesa's Vulkan device-selection layer
    // is installed (mesa-vulkan-drivers) it printed libwayland's error twice on every run.
    let d = dir("shards-png");
    let parts: Vec<PathBuf> = (1..=2).map(|k| part(&d, &SMALL, k, 2)).collect();
    let out = d.join("map.png");
    let o = Command::new(BIN)
        .arg("merge")
        .args(&parts)
        .args(["--format", "png", "--out", out.to_str().unwrap()])
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("DISPLAY")
        .env_remove("NODEVICE_SELECT")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stderr(&o), "", "stray lines on a headless merge");
    let png = std::fs::read(&out).unwrap();
    assert!(png.starts_with(b"\x89PNG"), "not a PNG");
}

/// More shards than a map of followed peaks has tiles is refused before any work, in its terms.
#[test]
fn more_shards_than_tiles_are_refused_naming_the_tiles() {
    let map = [
        "map",
        "--x",
        "p=2e4:2e5:32",
        "--y",
        "c=0.3:3:64",
        "--objective",
        "peak-a1",
        "--backbone",
        "capped",
    ];
    let t0 = Instant::now();
    let o = run(&with(&map, &["--shard", "1/257"]));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("256 tiles (columns of 64 cells in tiles of up to 8)"),
        "{}",
        stderr(&o)
    );
    assert!(t0.elapsed() < Duration::from_secs(5));
}

/// A part of a map with the default solver resumes: the part names its solver (`mhb`), the
/// command line leaves it unnamed, and both mean the same map (the Slurm trial's rerun of a
/// cancelled task was refused as "shard 2/4, not this shard 2/4").
#[test]
fn a_part_of_the_default_solver_resumes() {
    let d = dir("shards-default-solver");
    let map = [
        "map",
        "--x",
        "p=2e4:2e5:3",
        "--y",
        "c=0.3:3:2",
        "--objective",
        "peak-a1",
    ];
    let out = d.join("part-1.json");
    let out = out.to_str().unwrap();
    let o = run(&with(&map, &["--shard", "1/2", "--out", out]));
    assert!(o.status.success(), "{}", stderr(&o));
    let first = std::fs::read(out).unwrap();
    let o = run(&with(&map, &["--shard", "1/2", "--resume", "--out", out]));
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read(out).unwrap(), first);
    // another shard's part is still refused, naming it
    let o = run(&with(&map, &["--shard", "2/2", "--resume", "--out", out]));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("holds shard 1/2"), "{}", stderr(&o));
}
