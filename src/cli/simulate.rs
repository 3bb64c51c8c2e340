//! `simulate`: the equations of motion integrated to steady state.

use clap::Args;
use std::path::PathBuf;

use super::{CliError, Format, ParamArgs, emit};
use crate::model::DamperParams;
use crate::model::grid::GammaGrid;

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

pub fn run(args: &SimulateArgs) -> Result<(), CliError> {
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
