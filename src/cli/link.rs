//! `link`: the link of a state given by the parameter flags, for scripts and slides; the window
//! opens it (`--open LINK`, or pasted), and `render --state LINK` draws what `render` draws with
//! the same flags.

use clap::Args;

use super::{CliError, ParamArgs, emit};

#[derive(Args, Debug)]
pub struct LinkArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    #[command(flatten)]
    pub solver: super::render::ViewSolverArgs,
    /// The selected γ (the one the loop and the damper show).
    #[arg(long, allow_hyphen_values = true)]
    pub gamma: Option<f64>,
    /// A parameter's scatter for the explorer's Tolerance section, as `tolerance --spread`
    /// (repeatable).
    #[arg(long = "spread", value_name = "KEY=SHAPE:WIDTH")]
    pub spreads: Vec<String>,
}

pub fn run(args: &LinkArgs) -> Result<(), CliError> {
    let mut state = super::render::state(&args.params, &args.solver, args.gamma)?;
    for s in crate::study::tolerance::Spread::parse_all(&args.spreads)? {
        let text = s.text();
        let (key, spread) = text.split_once('=').unwrap_or_default();
        state.spread.insert(key.to_string(), spread.to_string());
    }
    let state = state.validated().map_err(CliError::Input)?;
    emit(None, &format!("{}\n", crate::app::link::encode(&state)))
}
