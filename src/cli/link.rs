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
}

pub fn run(args: &LinkArgs) -> Result<(), CliError> {
    let state = super::render::state(&args.params, &args.solver, args.gamma)?;
    emit(None, &format!("{}\n", crate::app::link::encode(&state)))
}
