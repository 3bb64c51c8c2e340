//! `sweep`: steady-state resonance curves over a γ grid.

use clap::Args;
use std::path::PathBuf;

use super::{CliError, Format, ParamArgs, emit};
use crate::model::grid::{GammaGrid, Solver};
use crate::model::solver::SolverSpec;
use crate::model::sweep;
use crate::report;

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

pub fn run(args: &SweepArgs) -> Result<(), CliError> {
    let format = Format::parse(&args.format)?;
    let grid = GammaGrid::parse(&args.gamma, args.log_gamma)?;
    let solver = args.solver.as_deref().map(Solver::parse).transpose()?;
    let specs = args.params.curves()?;
    let curves = sweep::solve_family(&specs, &grid, &SolverSpec::from(solver))?;
    let text = match format {
        Format::Json => report::curves_json(&curves),
        Format::Csv => report::curves_csv(&curves),
    };
    emit(args.out.as_ref(), &text)
}
