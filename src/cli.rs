//! The headless command line: a stable interface for scripts, tests and CI.

use clap::{Args, Parser, Subcommand};
use std::io::Write;
use std::path::PathBuf;

use crate::bench;
use crate::model::sweep::{self, CurveSpec, GammaGrid, Solver};
use crate::model::{Backbone, Coupling, DamperParams, ModelError};
use crate::report;

#[derive(Parser, Debug)]
#[command(
    name = "damper-explorer",
    version,
    about = "Z. Skup's frictional torsion damper: resonance curves, hysteresis, simulation"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Steady-state resonance curves over a γ grid, as JSON or CSV.
    Sweep(SweepArgs),
    /// Integrate the equations of motion from rest to steady state at one γ or a sweep.
    Simulate(SimulateArgs),
    /// Render the whole explorer (or its resonance plot) offscreen to a PNG, with the window's code.
    Render(RenderArgs),
    /// List the built-in presets.
    Presets,
    /// Run the standard workloads and print each median time.
    Bench(BenchArgs),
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

#[derive(Args, Debug)]
pub struct SweepArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    /// closed-form (printed + microslip only) or hb; default: closed form where it applies.
    #[arg(long)]
    pub solver: Option<String>,
    /// γ grid as MIN:MAX:N.
    #[arg(long, default_value = "0.05:5:500")]
    pub gamma: String,
    /// Space the γ grid logarithmically.
    #[arg(long)]
    pub log_gamma: bool,
    /// json or csv.
    #[arg(long, default_value = "json")]
    pub format: String,
    /// Write here (atomically) instead of to standard output.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Only the workloads whose name contains this.
    #[arg(long)]
    pub only: Option<String>,
}

/// A failure of a command: bad input (exit 2) or a failure while running (exit 1).
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    #[error("{0}")]
    Input(String),
    #[error("{0}")]
    Run(String),
}

impl CliError {
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::Input(_) => 2,
            CliError::Run(_) => 1,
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

/// Writes `text` to `out` atomically, or to standard output.
pub fn emit(out: Option<&PathBuf>, text: &str) -> Result<(), CliError> {
    match out {
        Some(path) => report::write_atomic(path, text.as_bytes())
            .map_err(|e| CliError::Input(format!("cannot write {}: {e}", path.display()))),
        None => {
            let mut stdout = std::io::stdout().lock();
            stdout
                .write_all(text.as_bytes())
                .and_then(|_| stdout.flush())
                .map_err(|e| CliError::Run(format!("cannot write to standard output: {e}")))
        }
    }
}

pub fn sweep(args: &SweepArgs) -> Result<(), CliError> {
    let format = Format::parse(&args.format)?;
    let grid = GammaGrid::parse(&args.gamma, args.log_gamma)?;
    let solver = args.solver.as_deref().map(Solver::parse).transpose()?;
    let specs = args.params.curves()?;
    let curves = sweep::solve_family(&specs, &grid, solver)?;
    let text = match format {
        Format::Json => report::curves_json(&curves),
        Format::Csv => report::curves_csv(&curves),
    };
    emit(args.out.as_ref(), &text)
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
        Command::Sweep(a) => sweep(a),
        Command::Simulate(a) => simulate(a),
        Command::Render(a) => render(a),
        Command::Presets => presets(),
        Command::Bench(a) => bench::run_cli(a.json, a.only.as_deref()),
    }
}

#[derive(Args, Debug)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    /// One γ, or a sweep as MIN:MAX:N.
    #[arg(long)]
    pub gamma: String,
    /// Space a γ sweep logarithmically.
    #[arg(long)]
    pub log_gamma: bool,
    /// Stop after this many periods (the output says it did not converge).
    #[arg(long, default_value_t = 5000)]
    pub periods_max: usize,
    /// json (one object per line, one line per γ) or csv.
    #[arg(long, default_value = "json")]
    pub format: String,
    /// Write the last period of each γ (t, φ1, φ2, M) here as CSV, atomically.
    #[arg(long, value_name = "FILE.csv")]
    pub trace: Option<PathBuf>,
    /// Write the results here (atomically) instead of to standard output.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// The harmonic-balance answer nearest to a simulated state: closed form where it applies.
pub fn hb_reference(params: &DamperParams, gamma: f64, a1: f64) -> Option<(f64, f64)> {
    use crate::model::closed_form::ClosedForm;
    use crate::model::harmonic::Hb;
    let states = match ClosedForm::new(params) {
        Ok(cf) => cf.solve(gamma),
        Err(_) => {
            let hb = Hb::new(params).ok()?;
            let omega = hb.derived.omega(gamma);
            hb.scan(omega).iter().map(|u| hb.state(u, omega)).collect()
        }
    };
    states
        .iter()
        .min_by(|a, b| (a.a1 - a1).abs().total_cmp(&(b.a1 - a1).abs()))
        .map(|s| (s.a1, s.a2))
}

pub fn simulate(args: &SimulateArgs) -> Result<(), CliError> {
    use crate::model::time_domain::{self, SimOptions};
    use std::io::IsTerminal;
    use std::sync::atomic::AtomicBool;
    let format = Format::parse(&args.format)?;
    let gammas = if args.gamma.contains(':') {
        GammaGrid::parse(&args.gamma, args.log_gamma)?.values()
    } else {
        let g: f64 = args.gamma.trim().parse().map_err(|_| {
            CliError::Input(format!(
                "γ '{}' is neither a number nor MIN:MAX:N",
                args.gamma
            ))
        })?;
        GammaGrid::new(g, g, 1, false)?.values()
    };
    if args.periods_max < 2 {
        return Err(CliError::Input("--periods-max must be at least 2".into()));
    }
    let params = args.params.single()?;
    let opts = SimOptions {
        periods_max: args.periods_max,
        ..SimOptions::default()
    };
    let show = std::io::stderr().is_terminal() && gammas.len() > 1;
    let progress = |done: usize, total: usize| {
        if show {
            eprint!("\rsimulating: {done}/{total}");
        }
    };
    let results = time_domain::sweep(&params, &gammas, &opts, &AtomicBool::new(false), &progress)?;
    if show {
        eprintln!();
    }
    let mut text = String::new();
    if format == Format::Csv {
        text.push_str("gamma,a1,a2,phase1,phase2,a1_half_peak_to_peak,a2_half_peak_to_peak,a1_h3,a1_h5,periods,converged,hb_a1,hb_a2\n");
    }
    let mut trace = String::from("gamma,t,phi1,phi2,torque\n");
    for r in &results {
        let hb = hb_reference(&params, r.gamma, r.a1);
        match format {
            Format::Json => {
                let v = serde_json::json!({
                    "gamma": r.gamma, "a1": r.a1, "a2": r.a2, "phase1": r.phase1, "phase2": r.phase2,
                    "a1_half_peak_to_peak": r.a1_half_peak_to_peak,
                    "a2_half_peak_to_peak": r.a2_half_peak_to_peak,
                    "harmonics": {"a1_h3": r.a1_h3, "a1_h5": r.a1_h5},
                    "periods": r.periods, "converged": r.converged,
                    "hb": hb.map(|(a1, a2)| serde_json::json!({"a1": a1, "a2": a2})),
                    "energy_j": {"input": r.energy.input, "discs": r.energy.discs,
                                 "oil": r.energy.oil, "kinetic_change": r.energy.kinetic_change},
                    "steps": r.steps, "events": r.events,
                });
                text.push_str(&v.to_string());
                text.push('\n');
            }
            Format::Csv => {
                let (h1, h2) = hb.map_or((String::new(), String::new()), |(a, b)| {
                    (a.to_string(), b.to_string())
                });
                text.push_str(&format!(
                    "{},{},{},{},{},{},{},{},{},{},{},{h1},{h2}\n",
                    r.gamma,
                    r.a1,
                    r.a2,
                    r.phase1,
                    r.phase2,
                    r.a1_half_peak_to_peak,
                    r.a2_half_peak_to_peak,
                    r.a1_h3,
                    r.a1_h5,
                    r.periods,
                    r.converged
                ));
            }
        }
        for p in &r.trace {
            trace.push_str(&format!(
                "{},{},{},{},{}\n",
                r.gamma, p[0], p[1], p[2], p[3]
            ));
        }
    }
    // the results first: a trace is of no use without them
    emit(args.out.as_ref(), &text)?;
    if let Some(path) = &args.trace {
        emit(Some(path), &trace)?;
    }
    Ok(())
}

#[derive(Args, Debug)]
pub struct RenderArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    /// The PNG to write (atomically).
    #[arg(long)]
    pub out: PathBuf,
    #[arg(long, default_value_t = 1600)]
    pub width: u32,
    #[arg(long, default_value_t = 1000)]
    pub height: u32,
    /// The γ the loop and the schematic show.
    #[arg(long)]
    pub gamma: Option<f64>,
    /// Light theme instead of dark.
    #[arg(long)]
    pub light: bool,
    /// Only the resonance plot (axes, labels, legend), not the whole explorer.
    #[arg(long)]
    pub plot_only: bool,
}

pub fn render(args: &RenderArgs) -> Result<(), CliError> {
    use crate::app::state::{AppState, Family};
    // 8192² RGBA is the most a WebGL2-level device reads back in one buffer (256 MiB)
    if !(1..=8192).contains(&args.width) || !(1..=8192).contains(&args.height) {
        return Err(CliError::Input(format!(
            "image size {}×{} must be between 1 and 8192 each way",
            args.width, args.height
        )));
    }
    let curves = args.params.curves()?;
    let preset = sweep::preset(args.params.preset.as_deref().unwrap_or("paper"))?;
    // the panel shows the base parameters; the family varies one of them
    let base = ParamArgs {
        preset: None,
        ..args.params.clone()
    }
    .single()?;
    let mut state = AppState {
        params: base,
        dark: !args.light,
        ..AppState::default()
    };
    if let Some(key) = preset.vary {
        // each curve's value of the varied key, after --set
        let k = crate::model::Key::parse(&key)?;
        state.family = Some(Family {
            key,
            values: curves.iter().map(|c| c.params.get(k)).collect(),
        });
    }
    if let Some(g) = args.gamma {
        if !(g.is_finite() && g >= state.gamma_min && g <= state.gamma_max) {
            return Err(CliError::Input(format!(
                "γ = {g} is outside the plotted range {}..{}",
                state.gamma_min, state.gamma_max
            )));
        }
        state.selected_gamma = g;
    }
    let picture = if args.plot_only {
        crate::app::headless::Picture::Plot
    } else {
        crate::app::headless::Picture::Explorer
    };
    crate::app::headless::render_png(&state, args.width, args.height, picture, &args.out)
        .map_err(CliError::Run)
}
