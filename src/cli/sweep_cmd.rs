//! `sweep`: steady-state resonance curves over a γ grid.

use clap::Args;
use std::path::PathBuf;

use super::{CliError, Format, ParamArgs, emit};
use crate::model::grid::{GammaGrid, Solver};
use crate::model::solver::SolverSpec;
use crate::model::sweep;
use crate::report;
use crate::units::{self, XUnit};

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
    /// CSV only: add a frequency column after `curve`, f_hz (hz) or speed_rpm (rpm of the
    /// engine order given by --order), each curve with its own ω0.
    #[arg(long, value_name = "gamma|hz|rpm")]
    pub x_unit: Option<String>,
    /// The engine order for --x-unit rpm (excitations per revolution; 0.5 to 48).
    #[arg(long, value_name = "N")]
    pub order: Option<f64>,
}

pub fn run(args: &SweepArgs) -> Result<(), CliError> {
    let format = Format::parse(&args.format)?;
    let x_unit = x_unit(args, format)?;
    let grid = GammaGrid::parse(&args.gamma, args.log_gamma)?;
    let solver = args.solver.as_deref().map(Solver::parse).transpose()?;
    let specs = args.params.curves()?;
    let curves = sweep::solve_family(&specs, &grid, &SolverSpec::from(solver))?;
    let text = match format {
        Format::Json => report::curves_json(&curves),
        Format::Csv => {
            let (unit, order) = x_unit;
            let factor = |c: &crate::model::grid::Curve| unit.factor(c.derived.omega0, order);
            let column = unit
                .csv_column()
                .map(|name| (name, &factor as &dyn Fn(&crate::model::grid::Curve) -> f64));
            report::curves_csv_with_x(&curves, column)
        }
    };
    emit(args.out.as_ref(), &text)
}

/// The CSV's frequency unit and engine order, checked before any work.
fn x_unit(args: &SweepArgs, format: Format) -> Result<(XUnit, f64), CliError> {
    let unit = args
        .x_unit
        .as_deref()
        .map(XUnit::parse)
        .transpose()
        .map_err(CliError::Input)?
        .unwrap_or(XUnit::Gamma);
    if unit != XUnit::Gamma && format != Format::Csv {
        return Err(CliError::Input(
            "--x-unit applies to --format csv (the JSON gives each curve's omega0)".into(),
        ));
    }
    match (unit, args.order) {
        (XUnit::Rpm, None) => Err(CliError::Input(
            "--x-unit rpm needs --order N (the engine order)".into(),
        )),
        (XUnit::Rpm, Some(n)) => Ok((unit, units::check_order(n).map_err(CliError::Input)?)),
        (_, Some(_)) => Err(CliError::Input("--order applies to --x-unit rpm".into())),
        (_, None) => Ok((unit, 1.0)),
    }
}
