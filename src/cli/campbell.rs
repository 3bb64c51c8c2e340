//! `campbell`: where each engine order crosses the damper's resonance (the Campbell diagram's
//! numbers, `study::campbell`), against the engine's running range; `--format png` draws the
//! diagram (`campbell_png`).

use clap::Args;
use serde_json::json;

use super::sweep_cmd::MhbArgs;
use super::{CliError, ParamArgs};
use crate::model::grid::{GammaGrid, Solver};
use crate::model::solver::SolverSpec;
use crate::model::time_domain::runup;
use crate::study::campbell;
use crate::study::objective::Band;

#[derive(Args, Debug)]
pub struct CampbellArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    /// The orders, comma separated, each at the parameters' M0 (e.g. 1,2,4).
    #[arg(long, value_name = "N,N,…", conflicts_with = "engine")]
    pub orders: Option<String>,
    /// The orders with their own torques from an engine file (as `runup --engine`).
    #[arg(long, value_name = "FILE.toml")]
    pub engine: Option<std::path::PathBuf>,
    /// The engine's running range [rpm], MIN:MAX: each crossing says whether it lies inside.
    #[arg(long, value_name = "MIN:MAX")]
    pub running: Option<String>,
    /// The γ band the resonance is looked for in (default 0.05:5).
    #[arg(long, default_value = "0.05:5", value_name = "GA:GB")]
    pub band: String,
    /// mhb (the default), hb or closed-form, as for sweep.
    #[arg(long)]
    pub solver: Option<String>,
    #[command(flatten)]
    pub mhb: MhbArgs,
    /// The engine speeds the picture spans [rpm], MIN:MAX (default: from 0 to a quarter past
    /// the last crossing or the running range).
    #[arg(long, value_name = "MIN:MAX")]
    pub speed: Option<String>,
    /// json (the crossings) or png (the Campbell diagram; needs --out and a GPU adapter).
    #[arg(long, default_value = "json")]
    pub format: String,
    /// PNG width in pixels.
    #[arg(long, default_value_t = 1000, allow_negative_numbers = true,
          value_parser = clap::builder::RangedI64ValueParser::<u32>::new().range(1..=8192))]
    pub width: u32,
    /// PNG height in pixels.
    #[arg(long, default_value_t = 640, allow_negative_numbers = true,
          value_parser = clap::builder::RangedI64ValueParser::<u32>::new().range(1..=8192))]
    pub height: u32,
    /// PNG on a dark background.
    #[arg(long)]
    pub dark: bool,
    /// Write here (atomically) instead of to standard output.
    #[arg(long)]
    pub out: Option<std::path::PathBuf>,
}

/// Points of the band's curve a crossing is read off.
const BAND_POINTS: usize = 400;

/// MIN:MAX with `floor` ≤ MIN < MAX, both finite (`floor` 0 admitted where 0 is).
fn range_from(text: &str, what: &str, zero: bool) -> Result<(f64, f64), CliError> {
    let rule = if zero {
        "0 ≤ MIN < MAX"
    } else {
        "0 < MIN < MAX"
    };
    let bad = || CliError::Input(format!("{what} '{text}' is not MIN:MAX with {rule}"));
    let (a, b) = text.split_once(':').ok_or_else(bad)?;
    let (a, b): (f64, f64) = (
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    );
    if !(a.is_finite() && b.is_finite() && (a > 0.0 || (zero && a == 0.0)) && a < b) {
        return Err(bad());
    }
    Ok((a, b))
}

fn range(text: &str, what: &str) -> Result<(f64, f64), CliError> {
    range_from(text, what, false)
}

pub fn run(args: &CampbellArgs) -> Result<(), CliError> {
    let params = args.params.single()?;
    let (lo, hi) = match Band::parse_range(&args.band)? {
        Band::Range { min, max } => (min, max),
        Band::At(g) => (g, g),
    };
    let grid = GammaGrid::new(lo, hi, BAND_POINTS, true)?;
    let running = args
        .running
        .as_deref()
        .map(|r| range(r, "--running"))
        .transpose()?;
    let speed = args
        .speed
        .as_deref()
        .map(|r| range_from(r, "--speed", true))
        .transpose()?;
    // the picture's inputs and a GPU before any work
    let gpu = match args.format.as_str() {
        "json" => None,
        "png" => {
            if args.out.is_none() {
                return Err(CliError::Input("--format png needs --out FILE".into()));
            }
            Some(super::map_png::prepare_picture(
                (args.width, args.height),
                "a Campbell diagram",
                "the Campbell diagram",
            )?)
        }
        f => {
            return Err(CliError::Input(format!(
                "unknown format '{f}' (allowed: json, png)"
            )));
        }
    };
    let solver = SolverSpec {
        kind: args.solver.as_deref().map(Solver::parse).transpose()?,
        mhb: args.mhb.settings_for(args.solver.as_deref())?,
        ..SolverSpec::default()
    };
    let orders: Vec<(f64, f64)> = match (&args.orders, &args.engine) {
        (Some(list), _) => list
            .split(',')
            .map(|n| {
                n.trim()
                    .parse::<f64>()
                    .map(|n| (n, params.m0))
                    .map_err(|_| CliError::Input(format!("--orders: '{n}' is not a number")))
            })
            .collect::<Result<_, _>>()?,
        (None, Some(path)) => {
            let file = super::runup::read_engine(path)?;
            // the file's own rules (orders, torques) before any work
            let first = file.order.first().map_or(0.0, |o| o.order);
            file.orders(first)
                .map_err(|e| CliError::Input(format!("--engine: {e}")))?;
            file.order
                .iter()
                .map(|o| match o.torque {
                    crate::model::engine::FileTorque::Constant(v) => Ok((o.order, v)),
                    crate::model::engine::FileTorque::Table(_) => Err(CliError::Input(format!(
                        "--engine: order {} has a torque table; campbell takes each order's \
                         torque as one value",
                        o.order
                    ))),
                })
                .collect::<Result<_, _>>()?
        }
        (None, None) => {
            return Err(CliError::Input(
                "campbell needs --orders N,N,… or --engine FILE".into(),
            ));
        }
    };
    if orders.is_empty() || orders.len() > runup::MAX_ORDERS {
        return Err(CliError::Input(format!(
            "--orders: 1 to {} orders, not {}",
            runup::MAX_ORDERS,
            orders.len()
        )));
    }
    let found = campbell::crossings(&params, &orders, &grid, &solver)?;
    if let (Some(gpu), Some(out)) = (&gpu, &args.out) {
        let pairs: Vec<(f64, Result<campbell::Crossing, String>)> = orders
            .iter()
            .map(|o| o.0)
            .zip(found.iter().cloned())
            .collect();
        let d = super::campbell_png::Diagram {
            orders: &pairs,
            speed: speed.unwrap_or_else(|| super::campbell_png::default_speed(&pairs, running)),
            running,
            label: &args.params.label(),
            solver: solver.resolve(&params).name(),
        };
        return super::campbell_png::write(gpu, &d, (args.width, args.height), args.dark, out);
    }
    let rows: Vec<serde_json::Value> = found
        .iter()
        .zip(&orders)
        .map(|(c, &(order, torque))| match c {
            Ok(c) => json!({
                "order": c.order, "torque_nm": c.torque, "resonance_gamma": c.gamma,
                "resonance_hz": c.hz, "peak_a1": c.a1, "crossing_rpm": c.rpm,
                "in_running_range": running.map(|(a, b)| (a..=b).contains(&c.rpm)),
                "solver": c.solver.name(),
            }),
            Err(why) => json!({"order": order, "torque_nm": torque, "why": why}),
        })
        .collect();
    let hz: Vec<f64> = found.iter().flatten().map(|c| c.hz).collect();
    let band = (!hz.is_empty()).then(|| {
        [
            hz.iter().copied().fold(f64::INFINITY, f64::min),
            hz.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        ]
    });
    let v = json!({
        "params": params,
        "band": [lo, hi],
        "running_rpm": running.map(|(a, b)| [a, b]),
        "resonance_hz_band": band,
        "orders": rows,
    });
    let text = serde_json::to_string_pretty(&v).map_err(|e| CliError::Run(e.to_string()))?;
    super::emit(args.out.as_ref(), &(text + "\n"))
}
