//! The headless command line: a stable interface for scripts, tests and CI. One file per
//! subcommand; this one holds what they share.

mod bench;
mod link;
mod map;
mod map_png;
mod merge;
mod objectives;
mod optimize;
mod render;
mod simulate;
mod study_args;
mod sweep_cmd;

pub use bench::BenchArgs;
pub use link::LinkArgs;
pub use map::{MapArgs, PictureArgs};
pub use merge::MergeArgs;
pub use objectives::ObjectivesArgs;
pub use optimize::OptimizeArgs;
pub use render::RenderArgs;
pub use simulate::{SimulateArgs, hb_reference};
pub use study_args::StudyArgs;
pub use sweep_cmd::SweepArgs;

use clap::{Args, Parser, Subcommand};
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::files::AtomicFile;
use crate::model::grid::CurveSpec;
use crate::model::sweep;
use crate::model::{Backbone, Coupling, DamperParams, ModelError};

#[derive(Parser, Debug)]
#[command(
    name = "damper-explorer",
    version,
    about = "Z. Skup's frictional torsion damper: resonance curves, hysteresis, simulation"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Open the window in presentation mode (full screen, large type, the guided tour).
    #[arg(long)]
    pub present: bool,
    /// Open the window on the state of a link (see `link`).
    #[arg(long, value_name = "LINK")]
    pub open: Option<String>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Steady-state resonance curves over a γ grid, as JSON or CSV.
    Sweep(SweepArgs),
    /// Integrate the equations of motion from rest to steady state at one γ or a sweep.
    Simulate(SimulateArgs),
    /// Render the whole explorer (or its resonance plot) offscreen to a PNG, with the window's code.
    Render(RenderArgs),
    /// Print the link of the state the parameter flags give (open it with --open LINK).
    Link(LinkArgs),
    /// List the built-in presets.
    Presets,
    /// Run the standard workloads and print each median time.
    Bench(BenchArgs),
    /// List the design objectives (name, unit, direction, meaning) and a map's flags.
    Objectives(ObjectivesArgs),
    /// An objective over a grid of two parameters (JSON, CSV or PNG); --shard K/N for one share.
    Map(MapArgs),
    /// Join the partial files of `map --shard K/N` into the whole map.
    Merge(MergeArgs),
    /// The best value of one parameter for an objective, every local optimum, and the scan.
    Optimize(OptimizeArgs),
}

/// Parameter flags shared by every command that solves.
#[derive(Args, Debug, Clone, Default)]
pub struct ParamArgs {
    /// A preset from assets/presets.toml (paper, fig3, fig4, fig5, fig6).
    #[arg(long)]
    pub preset: Option<String>,
    /// Override a parameter for every curve, SI units: p, mu, c, m0, mm, r, h1, h2, l, d, i1, i2, i3, g.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// printed (the paper's eq. 2.1) or housing (oil between housing and ring).
    #[arg(long)]
    pub coupling: Option<String>,
    /// microslip (the paper's) or capped (gross slip at Ms).
    #[arg(long)]
    pub backbone: Option<String>,
}

/// A failure of a command: bad input (exit 2), a failure while running (exit 1), or a reader
/// that closed our standard output (exit 141, as SIGPIPE would, and no message).
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    #[error("{0}")]
    Input(String),
    #[error("{0}")]
    Run(String),
    #[error("standard output was closed")]
    BrokenPipe,
}

impl CliError {
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::Input(_) => 2,
            CliError::Run(_) => 1,
            CliError::BrokenPipe => 141,
        }
    }

    /// A failed write of results.
    pub fn from_write(e: std::io::Error) -> CliError {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            CliError::BrokenPipe
        } else {
            CliError::Run(format!("cannot write the results: {e}"))
        }
    }
}

impl From<ModelError> for CliError {
    fn from(e: ModelError) -> Self {
        match e {
            ModelError::NoSolution(_) => CliError::Run(e.to_string()),
            _ => CliError::Input(e.to_string()),
        }
    }
}

/// The output format of a command that writes results.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Json,
    Csv,
}

impl Format {
    pub fn parse(s: &str) -> Result<Format, CliError> {
        match s {
            "json" => Ok(Format::Json),
            "csv" => Ok(Format::Csv),
            _ => Err(CliError::Input(format!(
                "unknown format '{s}' (allowed: json, csv)"
            ))),
        }
    }
}

impl ParamArgs {
    /// The paper's data, then the variant switches, then the preset's family, then `--set`.
    pub fn curves(&self) -> Result<Vec<CurveSpec>, CliError> {
        let mut base = DamperParams::default();
        if let Some(c) = &self.coupling {
            base.coupling = c.parse::<Coupling>()?;
        }
        if let Some(b) = &self.backbone {
            base.backbone = b.parse::<Backbone>()?;
        }
        let preset = sweep::preset(self.preset.as_deref().unwrap_or("paper"))?;
        Ok(preset.curves(&base, &self.set)?)
    }

    /// The single parameter set of a command that takes one (the first curve of a family).
    pub fn single(&self) -> Result<DamperParams, CliError> {
        let curves = self.curves()?;
        curves
            .first()
            .map(|c| c.params)
            .ok_or_else(|| CliError::Input("the preset has no curves".into()))
    }
}

/// Where a command's results go: standard output, or a file written atomically. Opened before
/// any work, so a path that cannot be written is refused first.
pub enum Output {
    Stdout(std::io::BufWriter<std::io::Stdout>),
    File(AtomicFile),
}

impl Output {
    pub fn open(path: Option<&Path>) -> Result<Output, CliError> {
        match path {
            None => Ok(Output::Stdout(std::io::BufWriter::new(std::io::stdout()))),
            Some(p) => AtomicFile::create(p)
                .map(Output::File)
                .map_err(|e| CliError::Input(e.to_string())),
        }
    }

    /// Flushes standard output, or renames the file into place.
    pub fn finish(self) -> Result<(), CliError> {
        match self {
            Output::Stdout(mut w) => w.flush().map_err(CliError::from_write),
            Output::File(f) => f.commit().map_err(|e| CliError::Run(e.to_string())),
        }
    }
}

impl Write for Output {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match self {
            Output::Stdout(w) => w.write(buf),
            Output::File(f) => f.write(buf),
        }
    }

    fn flush(&mut self) -> std::io::Result<()> {
        match self {
            Output::Stdout(w) => w.flush(),
            Output::File(f) => f.flush(),
        }
    }
}

/// Writes `text` to `out` atomically, or to standard output.
pub fn emit(out: Option<&PathBuf>, text: &str) -> Result<(), CliError> {
    let mut o = Output::open(out.map(PathBuf::as_path))?;
    o.write_all(text.as_bytes()).map_err(CliError::from_write)?;
    o.finish()
}

pub fn presets() -> Result<(), CliError> {
    let mut text = String::new();
    for p in sweep::presets()? {
        let family = match (&p.vary, p.values.is_empty()) {
            (Some(k), false) => format!(
                "{k} ∈ {{{}}}",
                p.values
                    .iter()
                    .map(|v| v.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            _ => "one curve".to_string(),
        };
        text.push_str(&format!("{:<6} {}  ({family})\n", p.name, p.title));
    }
    emit(None, &text)
}

/// Runs one parsed command line.
pub fn run(command: &Command) -> Result<(), CliError> {
    match command {
        Command::Sweep(a) => sweep_cmd::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Render(a) => render::run(a),
        Command::Link(a) => link::run(a),
        Command::Presets => presets(),
        Command::Bench(a) => bench::run(a),
        Command::Objectives(a) => objectives::run(a),
        Command::Map(a) => map::run(a),
        Command::Merge(a) => merge::run(a),
        Command::Optimize(a) => optimize::run(a),
    }
}
