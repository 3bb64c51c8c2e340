//! `render`: the explorer, or its resonance plot, drawn offscreen to a PNG, or the plot as SVG.

use clap::Args;
use std::path::PathBuf;
use std::sync::Arc;

use super::study_args::Progress;
use super::sweep_cmd::MhbArgs;
use super::{CliError, ParamArgs};
use crate::app::state::{AppState, Family, SolverChoice};
use crate::format::short;
use crate::model::grid::Solver;
use crate::study::sweep;

#[derive(Args, Debug)]
pub struct RenderArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    #[command(flatten)]
    pub solver: ViewSolverArgs,
    /// The PNG to write (atomically).
    #[arg(long)]
    pub out: PathBuf,
    #[arg(long, default_value_t = 1600, allow_negative_numbers = true,
          value_parser = clap::builder::RangedI64ValueParser::<u32>::new().range(1..=8192))]
    pub width: u32,
    #[arg(long, default_value_t = 1000, allow_negative_numbers = true,
          value_parser = clap::builder::RangedI64ValueParser::<u32>::new().range(1..=8192))]
    pub height: u32,
    /// The γ the loop and the schematic show.
    #[arg(long, allow_hyphen_values = true)]
    pub gamma: Option<f64>,
    /// Light theme instead of dark.
    #[arg(long)]
    pub light: bool,
    /// Only the resonance plot (axes, labels, legend), not the whole explorer.
    #[arg(long)]
    pub plot_only: bool,
    /// png, or svg (the resonance plot as a vector picture).
    #[arg(long, default_value = "png", value_name = "png|svg")]
    pub format: String,
    /// One view of the Engine tab alone: runup (a run-up through the plot's speeds at the
    /// explorer's default rate, its time signal), campbell (the Campbell diagram) or orders
    /// (the order map), under the engine orders of `assets/engine-4cyl.toml`.
    #[arg(
        long,
        value_name = "runup|campbell|orders",
        conflicts_with = "plot_only"
    )]
    pub view: Option<String>,
    /// The state of a link (see `damper-explorer link`), instead of the parameter flags.
    #[arg(long, value_name = "LINK", conflicts_with_all = ["preset", "set", "coupling", "backbone", "gamma", "solver", "harmonics", "mhb_tol"])]
    pub state: Option<String>,
}

pub fn run(args: &RenderArgs) -> Result<(), CliError> {
    // 8192² RGBA is the most a WebGL2-level device reads back in one buffer (256 MiB)
    if !(1..=8192).contains(&args.width) || !(1..=8192).contains(&args.height) {
        return Err(CliError::Input(format!(
            "image size {}×{} must be between 1 and 8192 each way",
            args.width, args.height
        )));
    }
    let svg = match args.format.as_str() {
        "png" => false,
        "svg" if args.view.is_some() => {
            return Err(CliError::Input(
                "--view draws a PNG: the SVG is of the resonance plot".into(),
            ));
        }
        "svg" => true,
        f => {
            return Err(CliError::Input(format!(
                "unknown format '{f}' (allowed: png, svg)"
            )));
        }
    };
    // a path that cannot be written is refused before anything is drawn (the probe's temporary
    // file goes as it is dropped)
    drop(
        crate::io::files::AtomicFile::create(&args.out)
            .map_err(|e| CliError::Input(e.to_string()))?,
    );
    let mut state = match &args.state {
        Some(link) => {
            let s = crate::app::link::decode(link, &crate::app::state::AppState::default())
                .map_err(|e| CliError::Input(e.to_string()))?;
            s.check_solvable()
                .map_err(|e| CliError::Input(format!("--state: {e}")))?;
            s
        }
        None => state(&args.params, &args.solver, args.gamma)?,
    };
    state.dark = !args.light;
    // a long solve is said before it starts, and its progress shown as it goes: the picture
    // comes only at its end
    if let Ok(inputs) = state.solve_inputs() {
        let t = inputs.expected_seconds();
        if t > LONG_SOLVE_SECONDS {
            eprintln!(
                "render: solving {} curve(s) of {} points first, of the order of {} s (the \
                 picture comes at the end; fewer points in the state's γ grid are faster)",
                inputs.specs.len(),
                inputs.grid.n,
                t.round()
            );
        }
    }
    let progress = Arc::new(Progress::new("render: solving"));
    let report = {
        let progress = progress.clone();
        Arc::new(move |done, total| progress.update(done, total))
    };
    if svg {
        let explorer = crate::app::Explorer::offscreen_reporting(state, report.as_ref());
        progress.finish();
        if let Some(e) = explorer.solve_error() {
            return Err(CliError::Run(format!("cannot solve: {e}")));
        }
        let text = explorer.svg([args.width, args.height]);
        return crate::io::report::write_atomic(&args.out, text.as_bytes())
            .map_err(|e| CliError::Input(format!("cannot write {}: {e}", args.out.display())));
    }
    let picture = match (&args.view, args.plot_only) {
        (Some(v), _) => crate::app::headless::Picture::Engine(
            crate::app::engine_view::Pane::parse(v).ok_or_else(|| {
                CliError::Input(format!(
                    "--view {v}: allowed are runup, campbell and orders"
                ))
            })?,
        ),
        (None, true) => crate::app::headless::Picture::Plot,
        (None, false) => crate::app::headless::Picture::Explorer,
    };
    let scene = crate::app::headless::Scene {
        progress: Some(report),
        ..Default::default()
    };
    let done = crate::app::headless::render_png_with(
        &state,
        scene,
        args.width,
        args.height,
        picture,
        &args.out,
    )
    .map_err(CliError::Run);
    progress.finish();
    done
}

/// A solve expected to take longer than this is announced on stderr [s].
const LONG_SOLVE_SECONDS: f64 = 5.0;

/// The explorer's solver, as its panel chooses it.
#[derive(Args, Debug, Clone)]
pub struct ViewSolverArgs {
    /// mhb (multi-harmonic balance, the default), or hb or closed-form (the first harmonic, the
    /// paper's approximation: the closed form where it applies, and mhb anyway for the capped
    /// backbone with a mean torque).
    #[arg(long)]
    pub solver: Option<String>,
    #[command(flatten)]
    pub mhb: MhbArgs,
}

impl ViewSolverArgs {
    fn choice(&self) -> Result<SolverChoice, CliError> {
        let multi = match self.solver.as_deref().map(Solver::parse).transpose()? {
            Some(Solver::MultiHarmonic) | None => true,
            Some(_) => false,
        };
        let mhb = self.mhb.settings_for(self.solver.as_deref())?;
        Ok(SolverChoice {
            multi,
            harmonics: mhb.harmonics,
            tol: mhb.tol,
        })
    }
}

/// The explorer's state for the parameter flags and the selected γ, as `render` draws it and
/// `link` writes it.
pub fn state(
    params: &ParamArgs,
    solver: &ViewSolverArgs,
    gamma: Option<f64>,
) -> Result<AppState, CliError> {
    let args = params;
    let curves = args.curves()?;
    solver.mhb.note_narrowed(curves.iter().map(|c| &c.params));
    let preset = sweep::preset(args.preset.as_deref().unwrap_or("paper"))?;
    // the panel shows the base parameters; the family varies one of them
    let base = args.base()?;
    let mut state = AppState {
        params: base,
        solver: solver.choice()?,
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
    if let Some(g) = gamma {
        if !(g.is_finite() && g >= state.gamma_min && g <= state.gamma_max) {
            return Err(CliError::Input(format!(
                "γ = {} is outside the plotted range {}..{}",
                short(g),
                short(state.gamma_min),
                short(state.gamma_max)
            )));
        }
        state.selected_gamma = g;
    }
    state.check_solvable()?;
    Ok(state)
}
