//! `sweep --engine FILE`: the steady state under every order of an engine at once, against
//! engine speed, each order's amplitude beside the same order alone, and the linear estimate
//! (the single-order answers added) beside the total.

use serde_json::json;
use std::io::Write;
use std::ops::ControlFlow;

use super::sweep_cmd::SweepArgs;
use super::{CliError, Format, Output};
use crate::format::short;
use crate::model::engine_steady::{EngineSpeed, EngineSteady, Speeds};
use crate::model::grid::Solver;

/// The speeds of `--speed MIN:MAX:N` (rpm), or one speed.
fn speeds(text: &str) -> Result<Speeds, CliError> {
    let bad = || {
        CliError::Input(format!(
            "--speed {text}: give MIN:MAX:N in rpm (e.g. 800:6000:500) or one speed"
        ))
    };
    let parts: Vec<&str> = text.split(':').collect();
    let num = |s: &str| s.trim().parse::<f64>().map_err(|_| bad());
    let s = match parts.as_slice() {
        [one] => {
            let v = num(one)?;
            Speeds::new(v, v, 1)
        }
        [a, b, n] => Speeds::new(
            num(a)?,
            num(b)?,
            n.trim().parse::<usize>().map_err(|_| bad())?,
        ),
        _ => return Err(bad()),
    };
    s.map_err(|e| CliError::Input(format!("--speed: {e}")))
}

/// The CSV's columns: the speed, the totals and their linear estimates, then six an order.
fn csv_header(orders: &[f64]) -> String {
    let mut h = String::from(
        "speed_rpm,a1_half_peak_to_peak,linear_a1_half_peak_to_peak,a2_half_peak_to_peak,\
         linear_a2_half_peak_to_peak,heat_discs_w,linear_heat_discs_w,heat_oil_w,\
         linear_heat_oil_w,linear_gap,drift_per_revolution,harmonics,error_estimate",
    );
    for n in orders {
        let n = short(*n);
        for twist in ["a1", "a2"] {
            h += &format!(",order_{n}_{twist},order_{n}_{twist}_alone,order_{n}_linear_{twist}");
        }
    }
    h
}

fn csv_row(s: &EngineSpeed, orders: usize) -> String {
    let opt = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
    let Some(st) = &s.state else {
        // a speed with no answer: its columns empty (the JSON says why)
        return format!("{}{}", s.rpm, ",".repeat(COLUMNS - 1 + 6 * orders));
    };
    let mut row = format!(
        "{},{},{},{},{},{},{},{},{},{},{},{},{}",
        s.rpm,
        st.a1_half_peak_to_peak,
        opt(st.linear_a1_half_peak_to_peak),
        st.a2_half_peak_to_peak,
        opt(st.linear_a2_half_peak_to_peak),
        st.heat_discs,
        opt(st.linear_heat_discs),
        st.heat_oil,
        opt(st.linear_heat_oil),
        opt(st.linear_gap),
        st.drift_per_revolution,
        st.harmonics,
        opt(st.error_estimate)
    );
    for o in &st.orders {
        row += &format!(
            ",{},{},{},{},{},{}",
            o.a1,
            opt(o.a1_alone),
            opt(o.linear_a1),
            o.a2,
            opt(o.a2_alone),
            opt(o.linear_a2)
        );
    }
    row
}

/// The CSV's columns before the orders'.
const COLUMNS: usize = 13;

pub fn run(args: &SweepArgs, engine: &std::path::Path) -> Result<(), CliError> {
    let picture = args.format == "png";
    let format = if picture {
        if args.out.is_none() {
            return Err(CliError::Input("--format png needs --out FILE.png".into()));
        }
        Format::Json
    } else {
        Format::parse(&args.format)?
    };
    if let Some(s) = args.solver.as_deref()
        && Solver::parse(s)? != Solver::MultiHarmonic
    {
        return Err(CliError::Input(format!(
            "--engine is solved by multi-harmonic balance: --solver {s} carries one harmonic \
             of one order"
        )));
    }
    for (flag, given) in [
        ("--gamma", args.gamma.is_some()),
        ("--log-gamma", args.log_gamma),
        ("--x-unit", args.x_unit.is_some()),
    ] {
        if given {
            return Err(CliError::Input(format!(
                "{flag} applies to a sweep in γ; --engine sweeps engine speed (--speed)"
            )));
        }
    }
    let speeds = speeds(args.speed.as_deref().unwrap_or(DEFAULT_SPEED))?;
    let settings = args.mhb.settings_for(None)?;
    let file = super::runup::read_engine(engine)?;
    let reference = match args.order {
        Some(n) => n,
        None => file.order.first().map_or(0.0, |o| o.order),
    };
    let (orders, m0) = file
        .orders(reference)
        .map_err(|e| CliError::Input(format!("--engine: {e}")))?;
    let params = args.params.single()?.with(crate::model::Key::M0, m0)?;
    if args.with_loop && args.format != "json" {
        return Err(CliError::Input("--loop applies to --format json".into()));
    }
    let mut solver = EngineSteady::new(&params, &orders, settings)?;
    solver.keep_loop = args.with_loop;
    solver.check(&speeds)?;
    let list = orders.as_slice();
    if picture {
        let gpu = super::map_png::prepare_picture(
            (args.width, args.height),
            "an engine sweep",
            "the engine sweep",
        )?;
        let all = solver.sweep(&speeds)?;
        let ns: Vec<f64> = list.iter().map(|o| o.order).collect();
        let s = super::engine_png::Sweep {
            speeds: &all,
            orders: &ns,
            title: format!(
                "{} on {}: each order's a1 and the total twist against speed",
                file.title,
                args.params.label()
            ),
        };
        let out = args.out.as_deref().expect("checked above");
        return super::engine_png::write(&gpu, &s, (args.width, args.height), args.dark, out);
    }
    let mut out = Output::open(args.out.as_deref())?;
    let mut written: Result<(), CliError> = Ok(());
    let mut missing = 0usize;
    let mut first = true;
    match format {
        Format::Json => {
            let d = params.derived()?;
            let head = json!({
                "params": params,
                "omega0": d.omega0,
                "solver": Solver::MultiHarmonic.name(),
                "engine": {
                    "title": file.title,
                    "origin": file.origin,
                    "reference_order": reference,
                    "base_order": solver.base,
                    "orders": list.iter().zip(solver.mhb.drives()).map(|(o, dr)| json!({
                        "order": o.order, "torque_nm": o.amplitude * m0,
                        "amplitude_over_m0": o.amplitude, "phase": o.phase,
                        "harmonic": dr.k,
                        // against speed, where it changes: [rpm, N m] (torque_nm its largest)
                        "torque_table": o.table.map(|t| t.points().iter()
                            .map(|&(n, a)| [n, a * m0]).collect::<Vec<_>>()),
                    })).collect::<Vec<_>>(),
                },
            });
            let head = serde_json::to_string(&head).map_err(|e| CliError::Run(e.to_string()))?;
            // the head's closing brace opens the speeds instead
            write!(out, "{},\"speeds\":[", &head[..head.len() - 1])
                .map_err(CliError::from_write)?;
        }
        Format::Csv => {
            let ns: Vec<f64> = list.iter().map(|o| o.order).collect();
            writeln!(out, "{}", csv_header(&ns)).map_err(CliError::from_write)?;
        }
    }
    let progress = super::study_args::Progress::new("sweep");
    let mut done = 0usize;
    solver.sweep_into(&speeds, |s| {
        missing += s.state.is_none() as usize;
        let line = match format {
            Format::Json => match serde_json::to_string(&s) {
                Ok(j) => format!("{}\n{j}", if first { "" } else { "," }),
                Err(e) => {
                    written = Err(CliError::Run(e.to_string()));
                    return ControlFlow::Break(());
                }
            },
            Format::Csv => csv_row(&s, list.len()) + "\n",
        };
        first = false;
        done += 1;
        progress.update(done, speeds.n);
        out.stream(&line, &mut written)
    })?;
    progress.finish();
    written?;
    if format == Format::Json {
        writeln!(out, "]}}").map_err(CliError::from_write)?;
    }
    out.finish()?;
    if missing > 0 {
        eprintln!(
            "note: no steady state at {missing} of {} speeds (the JSON says why at each)",
            speeds.n
        );
    }
    Ok(())
}

/// The speeds an engine sweep takes where `--speed` is not given [rpm].
pub const DEFAULT_SPEED: &str = "800:6000:500";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speeds_parse_and_refuse_by_name() {
        assert_eq!(
            speeds("800:6000:5").unwrap(),
            Speeds::new(800.0, 6000.0, 5).unwrap()
        );
        assert_eq!(speeds("3000").unwrap().n, 1);
        for bad in [
            "",
            "1:2",
            "6000:800:5",
            "0:100:3",
            "1:2:0",
            "a:2:3",
            "1:1:4",
            "1:2:1",
        ] {
            assert!(speeds(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn a_csv_row_has_the_headers_columns_with_or_without_an_answer() {
        let header = csv_header(&[2.0, 4.0]);
        assert_eq!(header.split(',').count(), COLUMNS + 12);
        let none = EngineSpeed {
            rpm: 1000.0,
            state: None,
            why: Some("x".into()),
        };
        assert_eq!(
            csv_row(&none, 2).split(',').count(),
            header.split(',').count()
        );
    }
}
