//! `simulate`: the equations of motion integrated to steady state.

use clap::Args;
use rayon::prelude::*;
use serde_json::{Value, json};
use std::io::{IsTerminal, Write};
use std::path::PathBuf;

use super::{CliError, Format, Output, ParamArgs};
use crate::io::files::AtomicFile;
use crate::model::grid::GammaGrid;
use crate::model::solver::{SolverSpec, solver_for};
use crate::model::time_domain::{self, SimOptions, SimResult};
use crate::model::{DamperParams, ModelError};
use crate::numerics::control::Control;

#[derive(Args, Debug)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    /// One γ, or a sweep as MIN:MAX:N.
    #[arg(long, allow_hyphen_values = true)]
    pub gamma: String,
    /// Space a γ sweep logarithmically.
    #[arg(long)]
    pub log_gamma: bool,
    /// Stop after this many periods (the output says it did not converge).
    #[arg(long, default_value_t = 5000, allow_negative_numbers = true,
          value_parser = clap::builder::RangedI64ValueParser::<usize>::new().range(2..=10_000_000))]
    pub periods_max: usize,
    /// Stop after this many integrator steps at one γ (the output says it did not converge, and
    /// why): the run's time budget, about 3 s at the default on the project's 2-core machine.
    #[arg(long, default_value_t = time_domain::MAX_STEPS, allow_negative_numbers = true,
          value_parser = clap::builder::RangedI64ValueParser::<usize>::new().range(1_000..=10_000_000_000))]
    pub max_steps: usize,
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

/// The steady state nearest to a simulated one by the first harmonic (the closed form where it
/// applies, first-harmonic balance elsewhere), the paper's approximation beside the simulation
/// (`hb_a1`, `hb_a2`); `None` where it has none.
pub fn hb_reference(params: &DamperParams, gamma: f64, a1: f64) -> Option<(f64, f64)> {
    let solver = solver_for(params, &SolverSpec::first_harmonic()).ok()?;
    solver
        .solve_at(gamma)
        .solutions
        .iter()
        .min_by(|a, b| (a.a1 - a1).abs().total_cmp(&(b.a1 - a1).abs()))
        .map(|s| (s.a1, s.a2))
}

const CSV_HEADER: &str = "gamma,a1,a2,phase1,phase2,a1_half_peak_to_peak,a2_half_peak_to_peak,a1_h3,a1_h5,periods,converged,hb_a1,hb_a2";

/// One γ's JSON line.
fn json_line(params: &DamperParams, gamma: f64, r: &Result<SimResult, ModelError>) -> Value {
    let r = match r {
        Ok(r) => r,
        Err(e) => return json!({"gamma": gamma, "converged": false, "why": e.to_string()}),
    };
    let hb = hb_reference(params, r.gamma, r.a1);
    let mut v = json!({
        "gamma": r.gamma, "a1": r.a1, "a2": r.a2, "phase1": r.phase1, "phase2": r.phase2,
        "a1_half_peak_to_peak": r.a1_half_peak_to_peak,
        "a2_half_peak_to_peak": r.a2_half_peak_to_peak,
        "harmonics": {"a1_h3": r.a1_h3, "a1_h5": r.a1_h5, "a1": r.harmonics1, "a2": r.harmonics2},
        "drift_per_period": r.drift_per_period,
        "periods": r.periods, "converged": r.converged,
        "hb": hb.map(|(a1, a2)| json!({"a1": a1, "a2": a2})),
        "energy_j": {"input": r.energy.input, "discs": r.energy.discs,
                     "oil": r.energy.oil, "kinetic_change": r.energy.kinetic_change},
        "steps": r.steps, "events": r.events,
    });
    if let (Some(why), Some(m)) = (&r.stopped, v.as_object_mut()) {
        m.insert("why".into(), json!(why));
    }
    v
}

/// One γ's CSV row (empty fields where the simulation gave no result).
fn csv_row(params: &DamperParams, gamma: f64, r: &Result<SimResult, ModelError>) -> String {
    let Ok(r) = r else {
        return format!("{gamma},,,,,,,,,0,false,,\n");
    };
    let (h1, h2) = hb_reference(params, r.gamma, r.a1)
        .map_or((String::new(), String::new()), |(a, b)| {
            (a.to_string(), b.to_string())
        });
    format!(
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
    )
}

pub fn run(args: &SimulateArgs) -> Result<(), CliError> {
    let format = Format::parse(&args.format)?;
    let grid = GammaGrid::parse(&args.gamma, args.log_gamma)?;
    if args.periods_max < 2 {
        return Err(CliError::Input("--periods-max must be at least 2".into()));
    }
    let params = args.params.single()?;
    params.derived()?;
    if let (Some(out), Some(trace)) = (&args.out, &args.trace)
        && crate::io::files::same_output(out, trace)
    {
        return Err(CliError::Input(format!(
            "--out and --trace both name {}: each needs its own file",
            out.display()
        )));
    }
    // both files exist (as temporaries) before any work
    let mut out = Output::open(args.out.as_deref())?;
    let mut trace = match &args.trace {
        Some(p) => Some(AtomicFile::create(p).map_err(|e| CliError::Input(e.to_string()))?),
        None => None,
    };
    let opts = SimOptions {
        periods_max: args.periods_max,
        max_steps: args.max_steps,
        ..SimOptions::default()
    };
    let show = std::io::stderr().is_terminal() && grid.n > 1;
    if format == Format::Csv {
        writeln!(out, "{CSV_HEADER}").map_err(CliError::from_write)?;
    }
    if let Some(t) = &mut trace {
        writeln!(t, "gamma,t,phi1,phi2,torque").map_err(CliError::from_write)?;
    }
    let cancel = Control::default();
    // a few γ at a time, in parallel, written in order
    let batch = 4 * rayon::current_num_threads().max(1);
    let mut done = 0;
    while done < grid.n {
        let end = (done + batch).min(grid.n);
        let results: Vec<(f64, Result<SimResult, ModelError>)> = (done..end)
            .into_par_iter()
            .map(|i| {
                let g = grid.value(i);
                (g, time_domain::simulate(&params, g, &opts, &cancel))
            })
            .collect();
        for (g, r) in &results {
            let line = match format {
                Format::Json => format!("{}\n", json_line(&params, *g, r)),
                Format::Csv => csv_row(&params, *g, r),
            };
            out.write_all(line.as_bytes())
                .map_err(CliError::from_write)?;
            if let (Some(t), Ok(r)) = (&mut trace, r) {
                for p in &r.trace {
                    writeln!(t, "{},{},{},{},{}", r.gamma, p[0], p[1], p[2], p[3])
                        .map_err(CliError::from_write)?;
                }
            }
        }
        // a reader of a long sweep sees each batch as it comes
        out.flush().map_err(CliError::from_write)?;
        done = end;
        if show {
            eprint!("\rsimulating: {done}/{}", grid.n);
        }
    }
    if show {
        eprintln!();
    }
    // the results first: a trace is of no use without them
    out.finish()?;
    if let Some(t) = trace {
        t.commit().map_err(|e| CliError::Run(e.to_string()))?;
    }
    Ok(())
}
