//! `cluster-script`: the shell script that computes a map in shards on a cluster and merges
//! them: a Slurm job array with its merge job, or GNU parallel on this machine or over ssh.
//! The recipes below are this command's output for their example (`tests/cli_shards.rs` checks
//! that they are what it prints).
//!
//! `cluster-script --scheduler parallel|slurm --shards N [map flags]` prints the whole recipe for a
//! map. For a 512 × 512 capped multi-harmonic map, with GNU parallel, here or on many hosts
//! (`cluster-script --scheduler parallel --shards 64 --x p=2e4:2e5:512 --log-x --y c=0.3:3:512
//! --log-y --objective peak-a1 --backbone capped`):
//!
//! ```sh
//! #!/bin/sh
//! # A map in 64 shards with GNU parallel, one single-threaded task per core, then merged.
//! # Across machines add  --sshloginfile hosts --return part-{}.json --cleanup  after -j 100%
//! # (rsync on both ends; the program on each host's PATH, or give cluster-script --binary PATH).
//! # Run again after a failure: only the failed and unrun shards run (--resume-failed), each
//! # resuming from its part (--resume).
//! set -eu
//! seq 1 64 | parallel -q -j 100% --joblog map.joblog --resume-failed \
//!     env RAYON_NUM_THREADS=1 damper-explorer map --x p=2e4:2e5:512 --log-x \
//!     --y c=0.3:3:512 --log-y --objective peak-a1 --backbone capped \
//!     --shard {}/64 --resume --out part-{}.json
//! damper-explorer merge part-*.json --format json --out map.json
//! ```
//!
//! As a Slurm job array with its merge job (the same with `--scheduler slurm --threads 4 --time
//! 00:30:00`):
//!
//! ```sh
//! #!/bin/sh
//! # A map in 64 shards as a Slurm job array, merged by a job that waits for them all.
//! # Run this script on the login node, in the folder the parts go to. A task stopped by its
//! # time limit or a node resumes from its part when rerun (--resume): it loses seconds.
//! # A task's time: as given.
//! set -eu
//! cat > map.sh <<'EOF'
//! #!/bin/sh
//! #SBATCH --job-name=damper-map
//! #SBATCH --array=1-64
//! #SBATCH --cpus-per-task=4
//! #SBATCH --time=00:30:00
//! #SBATCH --output=map-%a.log
//! # the threads follow the cores given, also where Slurm does not bind tasks to them
//! export RAYON_NUM_THREADS="${SLURM_CPUS_PER_TASK:-4}"
//! exec damper-explorer map --x p=2e4:2e5:512 --log-x --y c=0.3:3:512 --log-y \
//!     --objective peak-a1 --backbone capped --shard "$SLURM_ARRAY_TASK_ID/64" \
//!     --resume --out "part-$SLURM_ARRAY_TASK_ID.json"
//! EOF
//! cat > merge.sh <<'EOF'
//! #!/bin/sh
//! #SBATCH --job-name=damper-merge
//! #SBATCH --time=00:10:00
//! #SBATCH --output=merge.log
//! exec damper-explorer merge part-*.json --format json --out map.json
//! EOF
//! job=$(sbatch --parsable map.sh)
//! job=${job%%;*}
//! merge=$(sbatch --parsable --dependency=afterok:"$job" --kill-on-invalid-dep=yes merge.sh)
//! merge=${merge%%;*}
//! echo "map: job $job (tasks 1-64); merge: job $merge, once all succeed"
//! # If a task fails, the merge job is cancelled. Then:
//! #   damper-explorer merge --check part-*.json     # says which shards, e.g. --array=5,8
//! #   job=$(sbatch --parsable --array=5,8 map.sh)
//! #   sbatch --dependency=afterok:"$job" --kill-on-invalid-dep=yes merge.sh
//! ```
//!
//! Cost, N and the time limit. On the map above a multi-harmonic cell costs about 0.018 CPU s
//! (one shard of 256, 128 tiles of 8: 18.1 CPU s, 42 MB, against 20.0 s for the build before
//! the day's last map changes, 2026-12-24; the whole map some 1.3 CPU hours); on a 16 × 16 one,
//! whose cells lie farther apart, 0.06 CPU s (15 s in all). Take N at most the tiles of a
//! column (512 / 8 = 64 here), so that every shard gets a share of the dear columns: the
//! slowest shard took 1.26 times the average in 8 shards of the 16 × 16 map (its columns hold
//! 8 tiles) and 2.3 times in 16. Without `--time`,
//! `cluster-script` times 12 tiles spread over the map and asks for 3 times their mean × a shard's
//! tiles / its cores, at least 10 min (0.14 s a tile for the map above; the shard took 0.18 s); the
//! first log lines' rate tells whether that holds.

use clap::Args;
use std::time::Instant;

use super::CliError;
use super::map::{MapArgs, command_words, spec_of};
use crate::numerics::control::Control;
use crate::study::map::{MapSpec, Shard};

#[derive(Args, Debug)]
pub struct ClusterArgs {
    /// slurm (a job array and a merge job, submitted by the script) or parallel (GNU parallel,
    /// here or over ssh).
    #[arg(long)]
    pub scheduler: String,
    /// How many shards (tasks) to cut the map into.
    #[arg(long)]
    pub shards: usize,
    /// Cores per task (Slurm's --cpus-per-task; each task's threads follow it).
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    /// A task's time limit for Slurm, HH:MM:SS; by default estimated from a probe of a few
    /// tiles of the map, times a safety factor.
    #[arg(long, value_name = "HH:MM:SS")]
    pub time: Option<String>,
    /// The program as the tasks find it (a path where it is not on their PATH).
    #[arg(long, default_value = "damper-explorer")]
    pub binary: String,
    /// The merged map's file.
    #[arg(long, default_value = "map.json")]
    pub merged: String,
    #[command(flatten)]
    pub map: MapArgs,
}

/// A task's estimated time is the probe's mean per tile × the shard's tiles × this (the
/// slowest shard against the average, and tiles dearer than those probed).
const SAFETY: f64 = 3.0;
/// The fewest minutes a task is given.
const MIN_MINUTES: u64 = 10;
/// Tiles timed for the estimate.
const PROBE_TILES: usize = 12;

pub fn run(args: &ClusterArgs) -> Result<(), CliError> {
    if args.map.shard.is_some() || args.map.out.is_some() || args.map.resume {
        return Err(CliError::Input(
            "cluster-script sets --shard, --out and --resume itself: leave them out".into(),
        ));
    }
    let spec = spec_of(&args.map)?;
    let n = args.shards;
    Shard::new(1, n.max(1))?;
    if n < 2 || n > spec.tiles() {
        return Err(CliError::Input(format!(
            "--shards {n}: give between 2 and the map's {} tiles",
            spec.tiles()
        )));
    }
    if n > spec.tiles_per_column() {
        eprintln!(
            "cluster-script: {n} shards, a column of the map has {} tiles: the shards that hold \
             the dearest column's tiles will take longer than the rest (fewer shards balance)",
            spec.tiles_per_column()
        );
    }
    if args.threads == 0 || args.threads > 1024 {
        return Err(CliError::Input("--threads: give between 1 and 1024".into()));
    }
    let mut map = vec!["map".to_string()];
    map.extend(command_words(
        &[
            "--scheduler",
            "--shards",
            "--threads",
            "--time",
            "--binary",
            "--merged",
        ],
        &[],
    ));
    if map.get(1).map(String::as_str) == Some("cluster-script") {
        map.remove(1);
    }
    let map = pieces(&map);
    let bin = super::shell_words(std::slice::from_ref(&args.binary));
    let merged = super::shell_words(std::slice::from_ref(&args.merged));
    let format = &args.map.format;
    let script = match args.scheduler.as_str() {
        "slurm" => {
            let (time, why) = match &args.time {
                Some(t) => (check_time(t)?, "as given".to_string()),
                None => probe(&spec, n, args.threads),
            };
            slurm(&bin, &map, n, args.threads, &time, &why, &merged, format)
        }
        "parallel" => parallel(&bin, &map, n, &merged, format),
        other => {
            return Err(CliError::Input(format!(
                "unknown scheduler '{other}' (allowed: slurm, parallel)"
            )));
        }
    };
    super::emit(None, &script)
}

#[allow(clippy::too_many_arguments)]
fn slurm(
    bin: &str,
    map: &[String],
    n: usize,
    threads: usize,
    time: &str,
    why: &str,
    merged: &str,
    format: &str,
) -> String {
    let mut task = vec!["exec".to_string(), bin.to_string()];
    task.extend_from_slice(map);
    task.extend([
        format!("--shard \"$SLURM_ARRAY_TASK_ID/{n}\""),
        "--resume".into(),
        "--out \"part-$SLURM_ARRAY_TASK_ID.json\"".into(),
    ]);
    let task = wrapped(&task);
    format!(
        r#"#!/bin/sh
# A map in {n} shards as a Slurm job array, merged by a job that waits for them all.
# Run this script on the login node, in the folder the parts go to. A task stopped by its
# time limit or a node resumes from its part when rerun (--resume): it loses seconds.
# A task's time: {why}.
set -eu
cat > map.sh <<'EOF'
#!/bin/sh
#SBATCH --job-name=damper-map
#SBATCH --array=1-{n}
#SBATCH --cpus-per-task={threads}
#SBATCH --time={time}
#SBATCH --output=map-%a.log
# the threads follow the cores given, also where Slurm does not bind tasks to them
export RAYON_NUM_THREADS="${{SLURM_CPUS_PER_TASK:-{threads}}}"
{task}
EOF
cat > merge.sh <<'EOF'
#!/bin/sh
#SBATCH --job-name=damper-merge
#SBATCH --time=00:10:00
#SBATCH --output=merge.log
exec {bin} merge part-*.json --format {format} --out {merged}
EOF
job=$(sbatch --parsable map.sh)
job=${{job%%;*}}
merge=$(sbatch --parsable --dependency=afterok:"$job" --kill-on-invalid-dep=yes merge.sh)
merge=${{merge%%;*}}
echo "map: job $job (tasks 1-{n}); merge: job $merge, once all succeed"
# If a task fails, the merge job is cancelled. Then:
#   {bin} merge --check part-*.json     # says which shards, e.g. --array=5,8
#   job=$(sbatch --parsable --array=5,8 map.sh)
#   sbatch --dependency=afterok:"$job" --kill-on-invalid-dep=yes merge.sh
"#
    )
}

fn parallel(bin: &str, map: &[String], n: usize, merged: &str, format: &str) -> String {
    let mut task = vec!["env RAYON_NUM_THREADS=1".to_string(), bin.to_string()];
    task.extend_from_slice(map);
    task.extend([
        format!("--shard {{}}/{n}"),
        "--resume".into(),
        "--out part-{}.json".into(),
    ]);
    let task = format!("    {}", wrapped(&task));
    format!(
        r#"#!/bin/sh
# A map in {n} shards with GNU parallel, one single-threaded task per core, then merged.
# Across machines add  --sshloginfile hosts --return part-{{}}.json --cleanup  after -j 100%
# (rsync on both ends; the program on each host's PATH, or give cluster-script --binary PATH).
# Run again after a failure: only the failed and unrun shards run (--resume-failed), each
# resuming from its part (--resume).
set -eu
seq 1 {n} | parallel -q -j 100% --joblog map.joblog --resume-failed \
{task}
{bin} merge part-*.json --format {format} --out {merged}
"#
    )
}

/// The words quoted for the shell, each option with its value in one piece.
fn pieces(words: &[String]) -> Vec<String> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < words.len() {
        let take = match words.get(i + 1) {
            Some(v) if words[i].starts_with("--") && !v.starts_with("--") => 2,
            _ => 1,
        };
        out.push(super::shell_words(&words[i..i + take]));
        i += take;
    }
    out
}

/// Pieces on lines of at most about 80 characters (with their indent), continued by `\`.
fn wrapped(pieces: &[String]) -> String {
    let mut lines: Vec<String> = vec![String::new()];
    for piece in pieces {
        let line = lines.last_mut().expect("a line");
        if !line.is_empty() && 4 + line.len() + 1 + piece.len() > 78 {
            lines.push(piece.clone());
        } else {
            if !line.is_empty() {
                line.push(' ');
            }
            line.push_str(piece);
        }
    }
    lines.join(" \\\n    ")
}

/// `HH:MM:SS` as Slurm takes it.
fn check_time(t: &str) -> Result<String, CliError> {
    let parts: Vec<&str> = t.split(':').collect();
    let ok = parts.len() == 3
        && parts
            .iter()
            .all(|p| !p.is_empty() && p.len() <= 3 && p.bytes().all(|b| b.is_ascii_digit()));
    match ok {
        true => Ok(t.to_string()),
        false => Err(CliError::Input(format!("--time '{t}' is not HH:MM:SS"))),
    }
}

/// A task's time limit from timing a few tiles spread over the map (rows and columns), and
/// what it rests on.
fn probe(spec: &MapSpec, n: usize, threads: usize) -> (String, String) {
    let tiles = spec.tiles();
    // spread over the columns (the cost lies in a few of them) and the rows alike
    let (nx, ts) = (spec.x.n, spec.tiles_per_column());
    let k = PROBE_TILES.min(tiles);
    let picked: Vec<usize> = (0..k)
        .map(|q| {
            let i = ((2 * q + 1) * nx / (2 * k)).min(nx - 1);
            let s = ((2 * (q * 5 % k) + 1) * ts / (2 * k)).min(ts - 1);
            s * nx + i
        })
        .collect();
    eprintln!(
        "cluster-script: timing {} tiles of the map for the time limit…",
        picked.len()
    );
    let start = Instant::now();
    let never = Control::default();
    let seconds: Vec<f64> = crate::numerics::batches::map_until(&picked, never.flag(), |&t| {
        let t0 = Instant::now();
        spec.compute_tile(t, &never);
        t0.elapsed().as_secs_f64()
    })
    .into_iter()
    .flatten()
    .collect();
    let per_tile = seconds.iter().sum::<f64>() / seconds.len().max(1) as f64;
    let shard_tiles = tiles.div_ceil(n);
    let task = per_tile * shard_tiles as f64 * SAFETY / threads as f64;
    let minutes = ((task / 60.0).ceil() as u64).max(MIN_MINUTES).div_ceil(5) * 5;
    let why = format!(
        "{per_tile:.2} s a tile ({} tiles timed in {:.0} s) × {shard_tiles} tiles\n# / \
         {threads} cores × {SAFETY} for the slowest shard and tiles dearer than those timed, \
         at least {MIN_MINUTES} min",
        seconds.len(),
        start.elapsed().as_secs_f64()
    );
    (format!("{:02}:{:02}:00", minutes / 60, minutes % 60), why)
}
