//! What `map` and `optimize` share: the objective, its band and solver, the parameters, a
//! check that the output can be written, and a progress line.

use clap::Args;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

use super::{CliError, ParamArgs};
use crate::model::DamperParams;
use crate::model::grid::Solver;
use crate::model::solver::SolverSpec;
use crate::study::limits::Limits;
use crate::study::objective::{Band, Objective, Study};

#[derive(Args, Debug, Clone)]
pub struct StudyArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    /// The objective (`damper-explorer objectives` lists them).
    #[arg(long)]
    pub objective: String,
    /// The frequency band GA:GB the objective looks over (default: the sweep's 0.05:5).
    #[arg(long, value_name = "GA:GB", conflicts_with = "at")]
    pub band: Option<String>,
    /// One frequency ratio γ instead of a band.
    #[arg(long, value_name = "G")]
    pub at: Option<String>,
    /// mhb (the default), hb or closed-form (printed + microslip only), as for sweep.
    #[arg(long)]
    pub solver: Option<String>,
    /// A limit on another figure over the same band: NAME<=VALUE, NAME>=VALUE (or < >), or
    /// no-gross-slip (peak-torque-ratio<1). Repeatable (at most 4); designs that break one are
    /// flagged infeasible and never chosen.
    #[arg(long = "subject-to", value_name = "NAME<=VALUE")]
    pub subject_to: Vec<String>,
    #[command(flatten)]
    pub mhb: super::sweep_cmd::MhbArgs,
}

impl StudyArgs {
    /// The study and the base parameters, checked.
    pub fn study(&self) -> Result<(Study, DamperParams), CliError> {
        let (mut studies, base) = self.studies_of(&[self.objective.as_str()])?;
        Ok((studies.remove(0), base))
    }

    /// One study for each of the comma-separated objectives, the same band, solver and limits.
    pub fn studies(&self) -> Result<(Vec<Study>, DamperParams), CliError> {
        let names: Vec<&str> = self.objective.split(',').map(str::trim).collect();
        for (i, n) in names.iter().enumerate() {
            if names[..i].contains(n) {
                return Err(CliError::Input(format!("--objective names {n} twice")));
            }
        }
        self.studies_of(&names)
    }

    fn studies_of(&self, names: &[&str]) -> Result<(Vec<Study>, DamperParams), CliError> {
        let band = match (&self.band, &self.at) {
            (_, Some(g)) => Band::parse_at(g)?,
            (Some(b), None) => Band::parse_range(b)?,
            (None, None) => Band::default(),
        };
        let solver = SolverSpec {
            kind: self.solver.as_deref().map(Solver::parse).transpose()?,
            mhb: self.mhb.settings_for(self.solver.as_deref())?,
            ..SolverSpec::default()
        };
        let limits = Limits::parse(&self.subject_to)?;
        let studies = names
            .iter()
            .map(|n| Study::new(Objective::parse(n)?, band, solver)?.with_limits(limits))
            .collect::<Result<Vec<_>, _>>()?;
        let base = self.params.single()?;
        self.mhb.note_narrowed([&base]);
        for s in &studies {
            s.check(&base)?;
        }
        Ok((studies, base))
    }
}

/// Fails unless `out` can be written, before any work: its folder exists and takes a new file.
pub fn check_writable(out: Option<&PathBuf>) -> Result<(), CliError> {
    // the writer's own checks (regular file or new, folder there, writable); its temporary
    // file goes as it is dropped
    if let Some(path) = out {
        drop(
            crate::io::files::AtomicFile::create(path)
                .map_err(|e| CliError::Input(e.to_string()))?,
        );
    }
    Ok(())
}

/// Progress on standard error: on a terminal one line `label: 42% (n/total)`, redrawn at each
/// new percent (`finish` ends it); elsewhere (a batch job's log) a line at each tenth and at
/// least every [`LOG_EVERY`], from [`QUIET_FOR`] on, with the rate and the time left.
pub struct Progress {
    label: &'static str,
    show: bool,
    shown: AtomicUsize,
    start: std::time::Instant,
    logged: std::sync::Mutex<std::time::Instant>,
}

/// A batch log's longest silence while work goes on.
const LOG_EVERY: std::time::Duration = std::time::Duration::from_secs(60);

/// Whether a log gets a line on reaching `tenth` where it had `before` (`usize::MAX`: none):
/// at each new tenth, the first from 10 % on.
fn log_line(before: usize, tenth: usize) -> bool {
    before != tenth && (before != usize::MAX || tenth > 0)
}

/// A batch log's longest silence for work whose size is not known ahead.
const COUNT_EVERY: std::time::Duration = std::time::Duration::from_secs(10);

/// Away from a terminal, progress is written only after this long.
const QUIET_FOR: std::time::Duration = std::time::Duration::from_secs(3);

impl Progress {
    pub fn new(label: &'static str) -> Progress {
        Progress {
            label,
            show: std::io::stderr().is_terminal(),
            shown: AtomicUsize::new(usize::MAX),
            start: std::time::Instant::now(),
            logged: std::sync::Mutex::new(std::time::Instant::now()),
        }
    }

    pub fn update(&self, done: usize, total: usize) {
        if total == 0 {
            return;
        }
        let percent = done * 100 / total;
        if self.show {
            if self.shown.swap(percent, Ordering::Relaxed) != percent {
                eprint!("\r{}: {percent:>3}% ({done}/{total})", self.label);
            }
            return;
        }
        // a batch log (a file, a pipe) gets a whole line at every tenth, once the run has
        // lasted long enough for a reader to wonder
        if self.start.elapsed() < QUIET_FOR {
            return;
        }
        let tenth = percent / 10;
        let Ok(mut logged) = self.logged.lock() else {
            return;
        };
        let new_tenth = log_line(self.shown.swap(tenth, Ordering::Relaxed), tenth);
        if !new_tenth && logged.elapsed() < LOG_EVERY {
            return;
        }
        *logged = std::time::Instant::now();
        let seconds = self.start.elapsed().as_secs_f64();
        let rate = done as f64 / seconds;
        let left = total.saturating_sub(done) as f64 / rate.max(1e-9);
        eprintln!(
            "{}: {percent}% ({done}/{total}), {rate:.3}/s, {}",
            self.label,
            match done < total {
                true => format!("about {} left", duration(left)),
                false => "done".into(),
            }
        );
    }

    /// Progress of work whose size is not known ahead: `done` of `what` so far, on a terminal
    /// in place, in a batch log a line at most every [`COUNT_EVERY`] (after [`QUIET_FOR`]).
    pub fn count(&self, done: usize, what: &str) {
        if self.show {
            self.shown.store(done, Ordering::Relaxed);
            eprint!("\r{}: {done} {what}", self.label);
            return;
        }
        if self.start.elapsed() < QUIET_FOR {
            return;
        }
        let Ok(mut logged) = self.logged.lock() else {
            return;
        };
        if self.shown.load(Ordering::Relaxed) != usize::MAX && logged.elapsed() < COUNT_EVERY {
            return;
        }
        self.shown.store(done, Ordering::Relaxed);
        *logged = std::time::Instant::now();
        let rate = done as f64 / self.start.elapsed().as_secs_f64();
        eprintln!("{}: {done} {what}, {rate:.3}/s", self.label);
    }

    /// Ends a terminal's line, once.
    pub fn finish(&self) {
        if self.show && self.shown.swap(usize::MAX, Ordering::Relaxed) != usize::MAX {
            eprintln!();
        }
    }
}

/// `45 s`, `12 min`, `3.2 h`.
fn duration(s: f64) -> String {
    match s {
        s if s < 90.0 => format!("{s:.0} s"),
        s if s < 5400.0 => format!("{:.0} min", s / 60.0),
        s => format!("{:.1} h", s / 3600.0),
    }
}

#[cfg(test)]
mod tests {
    use super::log_line;

    #[test]
    fn a_log_gets_one_line_a_tenth() {
        // percent by percent from 0 to 100: lines at 10, 20, …, 100
        let mut before = usize::MAX;
        let mut lines = Vec::new();
        for percent in 0..=100usize {
            let tenth = percent / 10;
            if log_line(before, tenth) {
                lines.push(percent);
            }
            before = tenth;
        }
        assert_eq!(lines, (1..=10).map(|t| 10 * t).collect::<Vec<_>>());
    }
}
