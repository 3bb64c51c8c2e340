//! Issue 11's inputs, as a hostile or careless user types them: what used to hang, answer wrongly
//! with exit 0, or damage files. Every run has a deadline; past it the test kills the process and
//! fails (a hang is a failure, not a stuck CI job).

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_damper-explorer");

/// Runs the binary with a deadline; the output and how long it took.
fn run_within(args: &[&str], deadline: Duration) -> (Output, Duration) {
    let t = Instant::now();
    let mut child = Command::new(BIN)
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    // drain both pipes on threads, so a large output cannot block the child
    let mut out = child.stdout.take().unwrap();
    let mut err = child.stderr.take().unwrap();
    let read_out = std::thread::spawn(move || {
        let mut v = Vec::new();
        std::io::Read::read_to_end(&mut out, &mut v).map(|_| v)
    });
    let read_err = std::thread::spawn(move || {
        let mut v = Vec::new();
        std::io::Read::read_to_end(&mut err, &mut v).map(|_| v)
    });
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if t.elapsed() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{args:?} was still running after {deadline:?}: a hang");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let o = Output {
        status,
        stdout: read_out.join().unwrap().unwrap(),
        stderr: read_err.join().unwrap().unwrap(),
    };
    (o, t.elapsed())
}

fn run(args: &[&str]) -> Output {
    run_within(args, Duration::from_secs(60)).0
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// One line on stderr, no number echoed with hundreds of digits.
fn one_line(o: &Output) -> String {
    let e = stderr(o);
    assert_eq!(e.trim_end().lines().count(), 1, "not one line: {e}");
    let digits = e
        .split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0);
    assert!(digits < 30, "a number echoed with {digits} digits: {e}");
    e
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("damper-hostile-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn leftovers(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp-"))
        .collect()
}

/// The hangs, silent wrong answers and unbounded runs, each refused at once by name.
#[test]
fn what_used_to_hang_or_fool_it_is_refused_at_once_with_one_line() {
    let cases: &[(&[&str], &str)] = &[
        // hung at 100 % CPU
        (&["sweep", "--set", "m0=1e-300"], "m0 = 1e-300"),
        (&["sweep", "--set", "i2=1e-300"], "i2 = 1e-300"),
        (&["sweep", "--gamma", "1e-100:1e-100:1"], "γ = 1e-100"),
        // silently wrong with exit 0
        (&["sweep", "--gamma", "1e-16:1e-16:1"], "γ = 1e-16"),
        (&["sweep", "--set", "i1=1e-300"], "i1 = 1e-300"),
        (
            &["sweep", "--backbone", "capped", "--set", "mm=1e7"],
            "mm = 1e7",
        ),
        (
            &[
                "sweep",
                "--coupling",
                "housing",
                "--set",
                "c=1e6",
                "--gamma",
                "1e-3:1e3:40",
            ],
            "c = 1000000",
        ),
        // no time bound
        (
            &["simulate", "--gamma", "1e-6", "--periods-max", "2"],
            "γ = 1e-6",
        ),
        // messages
        (&["simulate"], "--gamma"),
        (&["sweep", "--gamma", "-1:5:10"], "γ = -1"),
        (&["bench", "--only", "nosuch"], "nosuch"),
        (&["sweep", "--set", "p=1e300"], "p = 1e300"),
        (
            &["render", "--gamma", "1e300", "--out", "x.png"],
            "γ = 1e300",
        ),
        (&["link", "--gamma", "1e300"], "γ = 1e300"),
        (
            &[
                "sweep", "--format", "csv", "--x-unit", "rpm", "--order", "1e300",
            ],
            "engine order 1e300",
        ),
        (&["sweep", "--gamma", "1:2:1e300"], "whole number"),
    ];
    for (args, names) in cases {
        let (o, dt) = run_within(args, Duration::from_secs(10));
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let e = one_line(&o);
        assert!(e.contains(names), "{args:?}: {e}");
        assert!(o.stdout.is_empty(), "{args:?} wrote results");
        assert!(
            dt < Duration::from_secs(2),
            "{args:?} took {dt:?} to refuse"
        );
    }
}

/// The extremes of what is accepted: answered within seconds, every point with solutions or a
/// reason, never a NaN (which JSON would write as null).
#[test]
fn the_ends_of_the_accepted_ranges_are_answered_in_bounded_time() {
    let variants: &[&[&str]] = &[
        &[],
        &["--coupling", "housing"],
        &["--backbone", "capped"],
        &["--coupling", "housing", "--backbone", "capped"],
    ];
    let extremes: &[&[&str]] = &[
        &["--gamma", "1e-4:1e4:60", "--log-gamma"],
        &[
            "--gamma",
            "1e-4:1e4:60",
            "--log-gamma",
            "--set",
            "m0=0.01",
            "--set",
            "i1=1e-6",
        ],
        &[
            "--gamma",
            "1e-4:1e4:60",
            "--log-gamma",
            "--set",
            "i2=1e4",
            "--set",
            "c=1e5",
        ],
        &[
            "--gamma",
            "1e-4:1e4:60",
            "--log-gamma",
            "--set",
            "p=1e8",
            "--set",
            "mu=2",
        ],
        &[
            "--gamma",
            "1e-4:1e4:60",
            "--log-gamma",
            "--set",
            "p=100",
            "--set",
            "mu=1e-3",
        ],
    ];
    for v in variants {
        for x in extremes {
            let args: Vec<&str> = ["sweep"]
                .iter()
                .chain(v.iter())
                .chain(x.iter())
                .copied()
                .collect();
            let (o, dt) = run_within(&args, Duration::from_secs(30));
            assert!(
                o.status.code() == Some(0) || o.status.code() == Some(1),
                "{args:?}: {}",
                stderr(&o)
            );
            assert!(dt < Duration::from_secs(10), "{args:?}: {dt:?}");
            if !o.status.success() {
                one_line(&o);
                continue;
            }
            let j: Value = serde_json::from_slice(&o.stdout).unwrap();
            for p in j["curves"][0]["points"].as_array().unwrap() {
                let sols = p["solutions"].as_array().unwrap();
                assert!(
                    !sols.is_empty() || p["why"].as_str().is_some_and(|w| !w.is_empty()),
                    "{args:?}: {p}"
                );
                for s in sols {
                    for k in [
                        "a1",
                        "a2",
                        "phase1",
                        "phase2",
                        "torque_amplitude",
                        "residual",
                    ] {
                        assert!(
                            s[k].as_f64().is_some_and(f64::is_finite),
                            "{args:?}: {k} in {s}"
                        );
                    }
                }
            }
        }
    }
}

/// The housing case at a large C had no solution at any γ while the simulation
/// converged; at the largest accepted C harmonic balance answers everywhere and agrees with the
/// simulation at γ = 0.9 within the one-harmonic error.
#[test]
fn harmonic_balance_finds_the_housing_solutions_at_large_c() {
    let common = ["--coupling", "housing", "--set", "c=1e5"];
    let sweep: Vec<&str> = ["sweep", "--gamma", "1e-3:1e3:40", "--log-gamma"]
        .iter()
        .chain(&common)
        .copied()
        .collect();
    let o = run(&sweep);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: Value = serde_json::from_slice(&o.stdout).unwrap();
    let points = j["curves"][0]["points"].as_array().unwrap();
    assert!(
        points
            .iter()
            .all(|p| !p["solutions"].as_array().unwrap().is_empty())
    );
    let at = |args: &[&str]| {
        let a: Vec<&str> = args.iter().chain(&common).copied().collect();
        let o = run(&a);
        assert!(o.status.success(), "{}", stderr(&o));
        o.stdout
    };
    let hb: Value = serde_json::from_slice(&at(&["sweep", "--gamma", "0.9"])).unwrap();
    let hb_a1 = hb["curves"][0]["points"][0]["solutions"][0]["a1"]
        .as_f64()
        .unwrap();
    let sim: Value = serde_json::from_slice(&at(&["simulate", "--gamma", "0.9"])).unwrap();
    assert_eq!(sim["converged"], true, "{sim}");
    let sim_a1 = sim["a1"].as_f64().unwrap();
    assert!(
        (hb_a1 - sim_a1).abs() < 0.1 * sim_a1,
        "harmonic balance {hb_a1} vs the simulation {sim_a1}"
    );
}

/// With the cap, a mean torque is not given the answer without it: beyond Ms there is no
/// steady state (exit 1, one line), below it first-harmonic balance refuses the ratcheting
/// points and names the solvers that can.
#[test]
fn the_capped_backbone_with_a_mean_torque_is_not_answered_as_without_it() {
    let o = run(&[
        "sweep",
        "--backbone",
        "capped",
        "--set",
        "mm=1e6",
        "--gamma",
        "1",
    ]);
    // told from the input before any work: bad input, as the README's exit codes say
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(one_line(&o).contains("no steady state"));
    let o = run(&[
        "sweep",
        "--backbone",
        "capped",
        "--set",
        "mm=30",
        "--solver",
        "hb",
        "--gamma",
        "0.3:3:10",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: Value = serde_json::from_slice(&o.stdout).unwrap();
    let refused: Vec<&Value> = j["curves"][0]["points"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p["solutions"].as_array().unwrap().is_empty())
        .collect();
    assert!(!refused.is_empty(), "no point refused: {j}");
    for p in refused {
        let why = p["why"].as_str().unwrap();
        assert!(why.contains("mhb") && why.contains("simulate"), "{why}");
    }
}

/// The slowest accepted inputs found: the simulation at the lowest γ is stiff, and its step
/// budget a period ends it (not converged, with the reason) in well under a second; friction
/// that chatters is ended by the run's budget (about 3 s here).
#[test]
fn the_simulation_at_the_lowest_gamma_is_ended_by_its_step_budget() {
    let (o, dt) = run_within(
        &["simulate", "--gamma", "1e-4", "--periods-max", "5000"],
        Duration::from_secs(60),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let j: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["converged"], false, "{j}");
    assert!(j["why"].as_str().unwrap().contains("steps"), "{j}");
    assert!(dt < Duration::from_secs(10), "{dt:?}");
    // friction that chatters (10⁴ steps a period, never settling): the run's budget ends it
    let (o, dt) = run_within(
        &[
            "simulate", "--gamma", "0.3", "--set", "p=1e8", "--set", "mu=2",
        ],
        Duration::from_secs(60),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let j: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["converged"], false, "{j}");
    assert_eq!(j["steps"], 10_000_000, "{j}");
    assert!(j["why"].as_str().unwrap().contains("--max-steps"), "{j}");
    assert!(dt < Duration::from_secs(30), "{dt:?}");
}

/// A long multi-harmonic sweep whose first points are dear (capped, Mm = 30 N m from γ = 0.05,
/// where a point can cost half a second and the first has no steady state) streams its first
/// rows after their own work, not after a whole batch of chunks (8.8 s before).
#[test]
fn a_long_sweep_streams_its_first_rows_as_they_come() {
    use std::io::{BufRead, BufReader};
    let t = Instant::now();
    let mut child = Command::new(BIN)
        .args([
            "sweep",
            "--backbone",
            "capped",
            "--set",
            "mm=30",
            "--gamma",
            "0.05:5:1000000",
            "--format",
            "csv",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    let header = lines.next().unwrap().unwrap();
    assert!(header.starts_with("curve,gamma"), "{header}");
    let row = lines.next().unwrap().unwrap();
    let dt = t.elapsed();
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(row.contains(",0.05"), "{row}");
    assert!(dt < Duration::from_secs(6), "the first row after {dt:?}");
}

/// The simulation's CSV holds the values of its JSON, read by the columns' names.
#[test]
fn simulate_csv_carries_the_json_values() {
    let args = ["simulate", "--gamma", "0.5:1.5:3", "--set", "p=8e4"];
    let json = run(&args);
    let csv = run(&[&args[..], &["--format", "csv"]].concat());
    assert!(json.status.success() && csv.status.success());
    let text = String::from_utf8(csv.stdout).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let objects: Vec<Value> = String::from_utf8(json.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(rows.len(), 3);
    assert_eq!(objects.len(), 3);
    for (row, j) in rows.iter().zip(&objects) {
        let same = |name: &str, v: &Value| {
            let a: f64 = row[col(name)].parse().unwrap();
            let b = v.as_f64().unwrap();
            assert!(
                (a - b).abs() <= 4.0 * f64::EPSILON * b.abs(),
                "{name}: {a} vs {b}"
            );
        };
        for k in ["gamma", "a1", "a2", "phase1", "phase2"] {
            same(k, &j[k]);
        }
        same("a1_half_peak_to_peak", &j["a1_half_peak_to_peak"]);
        same("a1_h3", &j["harmonics"]["a1_h3"]);
        same("hb_a1", &j["hb"]["a1"]);
        same("hb_a2", &j["hb"]["a2"]);
        assert_eq!(row[col("periods")], j["periods"].to_string());
        assert_eq!(row[col("converged")], j["converged"].to_string());
        assert_ne!(j["a1"], j["a2"]);
    }
}

/// `--out` writes only regular files: a device, a FIFO, a folder or a missing folder is refused
/// with exit 2 before any work; a symbolic link is followed and its target replaced.
#[cfg(unix)]
#[test]
fn outputs_are_regular_files_and_links_are_followed() {
    let dir = scratch("out");
    let fast = Duration::from_secs(2);
    let refused = |out: &Path, what: &str, args: &[&str]| {
        let out = out.to_str().unwrap();
        let all: Vec<&str> = args.iter().copied().chain(["--out", out]).collect();
        let (o, dt) = run_within(&all, Duration::from_secs(20));
        assert_eq!(o.status.code(), Some(2), "{all:?}: {}", stderr(&o));
        assert!(one_line(&o).contains(what), "{all:?}: {}", stderr(&o));
        // refused before any work: the render would take far longer than this
        assert!(dt < fast, "{all:?} took {dt:?} to refuse");
    };
    let render = ["render", "--width", "1600", "--height", "1000"];
    refused(Path::new("/dev/null"), "not a regular file", &["sweep"]);
    refused(Path::new("/dev/null"), "not a regular file", &render);
    refused(&dir, "folder", &["sweep"]);
    refused(&dir.join("missing/x.png"), "does not exist", &render);
    let fifo = dir.join("fifo");
    let made = Command::new("mkfifo").arg(&fifo).status();
    if made.is_ok_and(|s| s.success()) {
        refused(&fifo, "not a regular file", &["sweep"]);
        refused(&fifo, "not a regular file", &["simulate", "--gamma", "1"]);
        use std::os::unix::fs::FileTypeExt;
        assert!(
            std::fs::symlink_metadata(&fifo)
                .unwrap()
                .file_type()
                .is_fifo()
        );
    }
    // a link is followed: the target gets the results, the link stays a link
    let target = dir.join("target.csv");
    std::fs::write(&target, "old").unwrap();
    let link = dir.join("link.csv");
    std::os::unix::fs::symlink("target.csv", &link).unwrap();
    let o = run(&[
        "sweep",
        "--gamma",
        "1",
        "--format",
        "csv",
        "--out",
        link.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(
        std::fs::read_to_string(&target)
            .unwrap()
            .starts_with("curve,gamma")
    );
    // a dangling link names the file it creates
    let dangling = dir.join("dangling.csv");
    std::os::unix::fs::symlink("created.csv", &dangling).unwrap();
    let o = run(&["sweep", "--gamma", "1", "--out", dangling.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.join("created.csv").is_file());
    // two outputs that are one file, through a link, are refused
    let o = run(&[
        "simulate",
        "--gamma",
        "1",
        "--out",
        target.to_str().unwrap(),
        "--trace",
        link.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(one_line(&o).contains("its own file"));
    assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A terminating signal in the middle of a long write: exit 128 + the signal, the old file
/// intact, no temporary left.
#[cfg(unix)]
#[test]
fn a_signal_during_a_write_leaves_the_old_file_and_no_temporary() {
    let dir = scratch("signal");
    // a closed terminal or a dropped ssh session (HUP), a quit key (QUIT), a batch system's
    // warning (USR1) and CPU limit (XCPU) as well as TERM and INT
    for (sig, name) in [
        (15, "TERM"),
        (2, "INT"),
        (1, "HUP"),
        (3, "QUIT"),
        (10, "USR1"),
        (24, "XCPU"),
    ] {
        let out = dir.join("big.json");
        std::fs::write(&out, "old").unwrap();
        let mut child = Command::new(BIN)
            .args([
                "sweep",
                "--gamma",
                "0.05:5:1000000",
                "--preset",
                "fig3",
                "--solver",
                "closed-form",
                "--out",
            ])
            .arg(&out)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        // wait until the temporary holds something: the write is under way
        let t = Instant::now();
        loop {
            let busy = std::fs::read_dir(&dir)
                .unwrap()
                .filter_map(|e| e.ok())
                .any(|e| {
                    e.file_name().to_string_lossy().contains(".tmp-")
                        && e.metadata().is_ok_and(|m| m.len() > 1 << 20)
                });
            if busy {
                break;
            }
            assert!(
                t.elapsed() < Duration::from_secs(20),
                "the write never started"
            );
            std::thread::sleep(Duration::from_millis(10));
        }
        let killed = Command::new("kill")
            .arg(format!("-{name}"))
            .arg(child.id().to_string())
            .status()
            .unwrap();
        assert!(killed.success());
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(128 + sig), "SIG{name}: {status:?}");
        assert_eq!(std::fs::read_to_string(&out).unwrap(), "old", "SIG{name}");
        assert!(
            leftovers(&dir).is_empty(),
            "SIG{name}: {:?}",
            leftovers(&dir)
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The issue: "the no-display message carries a build path".
#[test]
fn without_a_display_the_message_names_no_build_path() {
    let dir = scratch("nodisplay");
    let o = Command::new(BIN)
        // not the user's own state file
        .env("DAMPER_EXPLORER_STATE", dir.join("state.toml"))
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("WAYLAND_SOCKET")
        .stdin(Stdio::null())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let e = one_line(&o);
    assert!(!e.contains(".rs:") && !e.contains("/.cargo/"), "{e}");
    // what is missing, and what works without it
    assert!(
        e.contains("no display") && e.contains("DISPLAY is set"),
        "{e}"
    );
    assert!(e.contains("damper-explorer sweep"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `merge` reads its parts as the state files are read: a FIFO is refused at once (it would
/// block the open), and so is a part past the size cap (`/dev/zero` never ends).
#[cfg(unix)]
#[test]
fn merge_refuses_a_fifo_and_a_device_as_parts_at_once() {
    let dir = scratch("merge-parts");
    let fifo = dir.join("fifo");
    let made = Command::new("mkfifo").arg(&fifo).status();
    let mut parts = vec!["/dev/zero".to_string()];
    if made.is_ok_and(|s| s.success()) {
        parts.push(fifo.to_str().unwrap().to_string());
    }
    for part in &parts {
        let (o, dt) = run_within(&["merge", part, part], Duration::from_secs(20));
        assert_eq!(o.status.code(), Some(2), "{part}: {}", stderr(&o));
        assert!(
            one_line(&o).contains("not a regular file"),
            "{part}: {}",
            stderr(&o)
        );
        assert!(dt < Duration::from_secs(2), "{part} took {dt:?}");
    }
}

/// A write past `ulimit -f` (SIGXFSZ, which would kill the process and leave its temporary):
/// an error naming the file, the old file intact, no temporary left.
#[cfg(unix)]
#[test]
fn a_write_past_the_file_size_limit_fails_cleanly() {
    let dir = scratch("xfsz");
    let out = dir.join("big.json");
    std::fs::write(&out, "old").unwrap();
    let o = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -f 64 && exec {BIN} sweep --solver closed-form --gamma 0.05:5:100000 --out {}",
            out.display()
        ))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{:?} {}", o.status, stderr(&o));
    assert!(one_line(&o).contains("big.json"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "old");
    assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A replaced file keeps its permissions (through a link too); a read-only one is refused.
#[cfg(unix)]
#[test]
fn outputs_keep_their_permissions_and_read_only_ones_are_refused() {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch("mode");
    let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
    let set = |p: &Path, m: u32| {
        std::fs::set_permissions(p, std::fs::Permissions::from_mode(m)).unwrap();
    };
    let secret = dir.join("secret.json");
    std::fs::write(&secret, "old").unwrap();
    set(&secret, 0o600);
    let o = run(&["sweep", "--gamma", "0.5", "--out", secret.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(mode(&secret), 0o600);
    assert!(std::fs::read_to_string(&secret).unwrap().contains("curves"));
    let shared = dir.join("shared.csv");
    std::fs::write(&shared, "old").unwrap();
    set(&shared, 0o664);
    let link = dir.join("link.csv");
    std::os::unix::fs::symlink(&shared, &link).unwrap();
    let o = run(&[
        "sweep",
        "--gamma",
        "0.5",
        "--format",
        "csv",
        "--out",
        link.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(mode(&shared), 0o664);
    // read-only: refused at once, kept as it was (root may write anyway, the program may not)
    let kept = dir.join("kept.json");
    std::fs::write(&kept, "old").unwrap();
    set(&kept, 0o444);
    let (o, dt) = run_within(
        &["sweep", "--gamma", "0.5", "--out", kept.to_str().unwrap()],
        Duration::from_secs(20),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(one_line(&o).contains("read-only"), "{}", stderr(&o));
    assert!(dt < Duration::from_secs(2), "{dt:?}");
    assert_eq!(std::fs::read_to_string(&kept).unwrap(), "old");
    assert_eq!(mode(&kept), 0o444);
    assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
    set(&kept, 0o644);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A 7 × 5 map of peak a1, quick to compute.
const SMALL_MAP: [&str; 8] = [
    "map",
    "--x",
    "p=1e4:1e6:7",
    "--y",
    "c=0.1:10:5",
    "--objective",
    "peak-a1",
    "--log-x",
];

/// Shard counts are capped where they are parsed, in `map` and in a part read by `merge`, so no
/// count allocates without bound.
#[test]
fn shard_counts_are_capped_where_they_are_parsed() {
    let dir = scratch("shards");
    let map = SMALL_MAP;
    for (shard, what) in [
        ("1/18446744073709551615", "between 1 and 4096"),
        ("1/1000000000", "between 1 and 4096"),
        ("1/99999999999999999999999", "K/N"),
        ("1/36", "35 cells"),
    ] {
        let mut a = map.to_vec();
        a.extend(["--shard", shard]);
        let (o, dt) = run_within(&a, Duration::from_secs(20));
        assert_eq!(o.status.code(), Some(2), "{shard}: {}", stderr(&o));
        assert!(one_line(&o).contains(what), "{shard}: {}", stderr(&o));
        assert!(dt < Duration::from_secs(2), "{shard}: {dt:?}");
    }
    // a part whose count was edited by hand
    let part = dir.join("part.json");
    let mut a = map.to_vec();
    a.extend(["--solver", "closed-form", "--shard", "1/2", "--out"]);
    a.push(part.to_str().unwrap());
    let o = run(&a);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(&part).unwrap()).unwrap();
    v["shard"]["n"] = Value::from(100_000_000u64);
    std::fs::write(&part, v.to_string()).unwrap();
    let p = part.to_str().unwrap();
    let (o, dt) = run_within(&["merge", p, p], Duration::from_secs(20));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(one_line(&o).contains("4096"), "{}", stderr(&o));
    assert!(dt < Duration::from_secs(2), "{dt:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A negative number to a numeric flag is that flag's value, refused by its own range; options
/// of another solver are refused with the reason; a narrowed input is said on stderr.
#[test]
fn negative_numbers_and_options_that_do_not_apply_are_refused_by_name() {
    let map = [
        "map",
        "--x",
        "p=1e4:2e4:2",
        "--y",
        "c=1:2:2",
        "--objective",
        "peak-a1",
    ];
    let refused: Vec<(Vec<&str>, &str)> = vec![
        (vec!["sweep", "--harmonics", "-1"], "--harmonics"),
        (vec!["sweep", "--mhb-tol", "-1e-3"], "--mhb-tol"),
        (
            vec![
                "optimize",
                "--over",
                "p=1e4:1e5",
                "--objective",
                "peak-a1",
                "--scan",
                "-5",
            ],
            "--scan",
        ),
        ([&map[..], &["--contours", "-1"]].concat(), "--contours"),
        ([&map[..], &["--shard", "-1/3"]].concat(), "shard"),
        (vec!["render", "--gamma", "-1", "--out", "x.png"], "γ = -1"),
        (vec!["render", "--width", "-3", "--out", "x.png"], "--width"),
        (
            vec!["simulate", "--gamma", "1", "--periods-max", "-1"],
            "--periods-max",
        ),
        (
            vec!["simulate", "--gamma", "1", "--max-steps", "-1"],
            "--max-steps",
        ),
        (
            vec!["sweep", "--harmonics", "5", "--solver", "hb"],
            "--harmonics applies to",
        ),
        (
            vec!["link", "--solver", "closed-form", "--mhb-tol", "1e-4"],
            "--mhb-tol applies to",
        ),
        (vec!["sweep", "--gamma", "0.05:5:1"], "one point"),
    ];
    for (args, what) in refused {
        let (o, dt) = run_within(&args, Duration::from_secs(20));
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let e = one_line(&o);
        assert!(e.contains(what), "{args:?}: {e}");
        assert!(!e.contains("unexpected argument"), "{args:?}: {e}");
        assert!(dt < Duration::from_secs(2), "{args:?}: {dt:?}");
    }
    // ranges are named where a number parses but is out of them
    let o = run(&["sweep", "--harmonics", "-1"]);
    assert!(stderr(&o).contains("1..=81"), "{}", stderr(&o));
    for (args, note) in [
        (
            vec![
                "sweep", "--gamma", "0.5", "--set", "p=1e5", "--set", "p=2e5",
            ],
            "--set p is given more than once",
        ),
        (
            vec!["simulate", "--preset", "fig3", "--gamma", "0.9"],
            "the preset's first curve",
        ),
        (
            vec!["sweep", "--gamma", "0.5", "--harmonics", "4"],
            "odd harmonics only, so those up to 3 are solved",
        ),
        (
            vec!["link", "--harmonics", "2"],
            "odd harmonics only, so those up to 1 are solved",
        ),
        (
            vec![
                "map",
                "--objective",
                "peak-a1",
                "--x",
                "p=2e4:2e5:2",
                "--y",
                "c=0.3:3:2",
                "--set",
                "m0=1e6",
                "--solver",
                "hb",
            ],
            "no cell of the map has an answer",
        ),
    ] {
        let o = run(&args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(note), "{args:?}: {}", stderr(&o));
    }
    // with a mean torque every harmonic is solved, and nothing is said
    let o = run(&[
        "sweep",
        "--gamma",
        "0.5",
        "--harmonics",
        "4",
        "--set",
        "mm=5",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("odd harmonics"), "{}", stderr(&o));
}

/// A part whose cells were edited by hand (a forged value would move the best cell) is refused
/// by `merge`, which names it; the untouched parts merge.
#[test]
fn merge_refuses_a_part_edited_by_hand_naming_it() {
    let dir = scratch("forged");
    let map = [&SMALL_MAP[..], &["--solver", "closed-form"]].concat();
    let parts: Vec<PathBuf> = (1..=2)
        .map(|k| dir.join(format!("part-{k}.json")))
        .collect();
    for (k, p) in parts.iter().enumerate() {
        let shard = format!("{}/2", k + 1);
        let mut a = map.to_vec();
        a.extend(["--shard", &shard, "--out", p.to_str().unwrap()]);
        let o = run(&a);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let names: Vec<&str> = parts.iter().map(|p| p.to_str().unwrap()).collect();
    assert!(run(&["merge", names[0], names[1]]).status.success());
    let text = std::fs::read_to_string(&parts[1]).unwrap();
    let mut v: Value = serde_json::from_str(&text).unwrap();
    v["cells"][0][1] = Value::from(1e-9);
    std::fs::write(&parts[1], v.to_string()).unwrap();
    let o = run(&["merge", names[0], names[1]]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = one_line(&o);
    assert!(e.contains("part-2.json") && e.contains("digest"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A state every solver refuses is refused where it is made or opened: `link`, `render --state`
/// (PNG and SVG alike) and `--open`, each with exit 2 and the reason, before any work.
#[test]
fn a_state_no_solver_can_answer_is_refused_where_it_is_made_or_opened() {
    let dir = scratch("unsolvable");
    let o = run(&["link", "--set", "m0=1e6"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(one_line(&o).contains("φst"), "{}", stderr(&o));
    // the same state's link, as an older build wrote it
    let link = "dx3:m0=1e6;sv=m~87a156";
    for format in ["png", "svg"] {
        let out = dir.join(format!("x.{format}"));
        let (o, dt) = run_within(
            &[
                "render",
                "--state",
                link,
                "--format",
                format,
                "--out",
                out.to_str().unwrap(),
            ],
            Duration::from_secs(20),
        );
        assert_eq!(o.status.code(), Some(2), "{format}: {}", stderr(&o));
        assert!(one_line(&o).contains("--state"), "{}", stderr(&o));
        assert!(dt < Duration::from_secs(2), "{dt:?}");
        assert!(!out.exists());
    }
    let o = Command::new(BIN)
        .args(["--open", link])
        .env("DAMPER_EXPLORER_STATE", dir.join("state.toml"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(one_line(&o).contains("--open"), "{}", stderr(&o));
    std::fs::remove_dir_all(&dir).unwrap();
}
