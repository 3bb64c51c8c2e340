//! `sweep`: steady-state resonance curves over a γ grid.

use clap::Args;
use std::io::Write;
use std::path::PathBuf;

use super::{CliError, Format, Output, ParamArgs};
use crate::format::units::{self, XUnit};
use crate::io::report;
use crate::model::grid::{GammaGrid, Point, Solver};
use crate::model::mhb::MhbSettings;
use crate::model::solver::{SolverSpec, solver_for};
use crate::model::{DamperParams, ModelError};
use crate::study::sweep;

#[derive(Args, Debug)]
pub struct SweepArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    /// mhb (multi-harmonic balance, the default: within 1 % of the simulation), hb (first
    /// harmonic) or closed-form (the paper's quartic, printed + microslip only).
    #[arg(long)]
    pub solver: Option<String>,
    #[command(flatten)]
    pub mhb: MhbArgs,
    /// γ grid as MIN:MAX:N, or one γ [default: 0.05:5:500].
    #[arg(long, allow_hyphen_values = true)]
    pub gamma: Option<String>,
    /// Space the γ grid logarithmically.
    #[arg(long)]
    pub log_gamma: bool,
    /// json or csv; with --engine also png (each order's a1 and the total twist against speed,
    /// beside the linear estimate; needs --out and a GPU adapter).
    #[arg(long, default_value = "json")]
    pub format: String,
    /// PNG width in pixels (--engine --format png).
    #[arg(long, default_value_t = 1000, allow_negative_numbers = true,
          value_parser = clap::builder::RangedI64ValueParser::<u32>::new().range(1..=8192))]
    pub width: u32,
    /// PNG height in pixels (--engine --format png).
    #[arg(long, default_value_t = 480, allow_negative_numbers = true,
          value_parser = clap::builder::RangedI64ValueParser::<u32>::new().range(1..=8192))]
    pub height: u32,
    /// PNG on a dark background (--engine --format png).
    #[arg(long)]
    pub dark: bool,
    /// Write here (atomically) instead of to standard output.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// CSV only: add a frequency column after `curve`, f_hz (hz) or speed_rpm (rpm of the
    /// engine order given by --order), each curve with its own ω0.
    #[arg(long, value_name = "gamma|hz|rpm")]
    pub x_unit: Option<String>,
    /// The engine order for --x-unit rpm (excitations per revolution; 0.5 to 48); with
    /// --engine, the order M0 is the torque of (default: the file's first).
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub order: Option<f64>,
    /// Sweep engine speed under every order of this engine file at once
    /// (`assets/engine-4cyl.toml` is one), by multi-harmonic balance: each order's amplitude
    /// beside the same order alone, and the linear estimate (the single-order answers added)
    /// beside the total twist and heat.
    #[arg(long, value_name = "FILE.toml")]
    pub engine: Option<PathBuf>,
    /// With --engine (JSON): each speed's friction loop too, [φ1 rad, M N m] points along a
    /// period, inner loops included.
    #[arg(long = "loop", requires = "engine")]
    pub with_loop: bool,
    /// With --engine: the speeds \[rpm\], MIN:MAX:N or one speed [default: 800:6000:500].
    #[arg(
        long,
        value_name = "MIN:MAX:N",
        requires = "engine",
        allow_hyphen_values = true
    )]
    pub speed: Option<String>,
}

/// The multi-harmonic solver's settings.
#[derive(Args, Debug, Clone, Default)]
pub struct MhbArgs {
    /// mhb: keep exactly the harmonics up to H (default: H chosen per point to --mhb-tol).
    #[arg(long, value_name = "H", allow_negative_numbers = true,
          value_parser = clap::builder::RangedI64ValueParser::<usize>::new().range(1..=81))]
    pub harmonics: Option<usize>,
    /// mhb: the tolerance H is chosen to (the highest harmonics' share of the first).
    #[arg(long, value_name = "TOL", allow_hyphen_values = true)]
    pub mhb_tol: Option<f64>,
}

impl MhbArgs {
    /// The settings for `solver` (the default where `None`); `--harmonics` and `--mhb-tol` are
    /// refused with another solver, whose answer they would not change.
    pub fn settings_for(&self, solver: Option<&str>) -> Result<MhbSettings, CliError> {
        let given = [
            ("--harmonics", self.harmonics.is_some()),
            ("--mhb-tol", self.mhb_tol.is_some()),
        ];
        if let Some(s) = solver.filter(|s| *s != Solver::MultiHarmonic.name())
            && let Some((flag, _)) = given.iter().find(|(_, g)| *g)
        {
            return Err(CliError::Input(format!(
                "{flag} applies to multi-harmonic balance (--solver mhb, the default), not to \
                 --solver {s}"
            )));
        }
        self.settings()
    }

    /// Says on stderr where `--harmonics H` is narrowed: with no mean torque the motion is
    /// half-wave symmetric, so an even H solves the odd harmonics up to H − 1.
    pub fn note_narrowed<'a>(&self, params: impl IntoIterator<Item = &'a DamperParams>) {
        let Some(h) = self.harmonics.filter(|h| h % 2 == 0) else {
            return;
        };
        let symmetric =
            |p: &DamperParams| p.derived().is_ok_and(|d| p.mean_disc_torque(d.ms) == 0.0);
        if params.into_iter().any(symmetric) {
            eprintln!(
                "note: --harmonics {h}: with no mean torque the motion has odd harmonics only, \
                 so those up to {} are solved",
                h - 1
            );
        }
    }

    fn settings(&self) -> Result<MhbSettings, CliError> {
        if self.harmonics.is_some() && self.mhb_tol.is_some() {
            return Err(CliError::Input(
                "--harmonics fixes H and --mhb-tol chooses it: give one of them".into(),
            ));
        }
        let mut s = MhbSettings {
            harmonics: self.harmonics,
            ..MhbSettings::default()
        };
        if let Some(t) = self.mhb_tol {
            s.tol = t;
        }
        s.validate()?;
        Ok(s)
    }
}

pub fn run(args: &SweepArgs) -> Result<(), CliError> {
    let format = Format::parse(&args.format)?;
    let x_unit = x_unit(args, format)?;
    let grid = GammaGrid::parse(
        args.gamma.as_deref().unwrap_or("0.05:5:500"),
        args.log_gamma,
    )?;
    let spec = SolverSpec {
        kind: args.solver.as_deref().map(Solver::parse).transpose()?,
        mhb: args.mhb.settings_for(args.solver.as_deref())?,
        ..SolverSpec::default()
    };
    let curves = args.params.curves()?;
    args.mhb.note_narrowed(curves.iter().map(|c| &c.params));
    // every curve's solver before the first byte: a bad one is refused with nothing written
    let solvers = curves
        .iter()
        .map(|c| Ok((c, c.params.derived()?, solver_for(&c.params, &spec)?)))
        .collect::<Result<Vec<_>, ModelError>>()?;
    let mut out = Output::open(args.out.as_deref())?;
    let mut missing = 0usize;
    let mut count = |p: &Point| missing += p.solutions.is_empty() as usize;
    match format {
        Format::Json => {
            let mut w = report::JsonWriter::new(&mut out).map_err(CliError::from_write)?;
            for (c, derived, solver) in &solvers {
                w.begin_curve(&report::CurveHeader {
                    label: &c.label,
                    params: &c.params,
                    derived,
                    solver: solver.kind().name(),
                })
                .map_err(CliError::from_write)?;
                let cell = std::cell::RefCell::new(&mut w);
                sweep::for_each_point(
                    solver.as_ref(),
                    &grid,
                    |p| {
                        count(p);
                        cell.borrow_mut().point(p)
                    },
                    || cell.borrow_mut().flush(),
                )
                .map_err(CliError::from_write)?;
                w.end_curve().map_err(CliError::from_write)?;
            }
            w.finish().map_err(CliError::from_write)?;
        }
        Format::Csv => {
            let (unit, order) = x_unit;
            writeln!(out, "{}", report::csv_header(unit.csv_column()))
                .map_err(CliError::from_write)?;
            for (c, derived, solver) in &solvers {
                let factor = unit
                    .csv_column()
                    .map(|_| unit.factor(derived.omega0, order));
                let out = std::cell::RefCell::new(&mut out);
                sweep::for_each_point(
                    solver.as_ref(),
                    &grid,
                    |p| {
                        count(p);
                        report::csv_rows(*out.borrow_mut(), &c.label, factor, p)
                    },
                    || out.borrow_mut().flush(),
                )
                .map_err(CliError::from_write)?;
            }
        }
    }
    out.finish()?;
    if missing > 0 {
        eprintln!(
            "note: no steady state at {missing} of {} points (the JSON says why at each)",
            grid.n * solvers.len()
        );
    }
    Ok(())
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
