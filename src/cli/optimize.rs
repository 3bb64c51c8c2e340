//! `optimize`: the best value of one parameter for an objective, every local optimum, and the
//! objective's curve against the parameter.

use clap::Args;
use std::path::PathBuf;

use super::study_args::{StudyArgs, check_writable};
use super::{CliError, Format, emit};
use crate::model::Key;
use crate::model::optimize::{self, DEFAULT_SCAN, OptimizeSpec};
use crate::study_report;

#[derive(Args, Debug)]
pub struct OptimizeArgs {
    #[command(flatten)]
    pub study: StudyArgs,
    /// The parameter to optimise (SI units) and its bounds.
    #[arg(long, value_name = "KEY=MIN:MAX")]
    pub over: String,
    /// Points of the scan that brackets the optima.
    #[arg(long, default_value_t = DEFAULT_SCAN, allow_negative_numbers = true,
          value_parser = clap::builder::RangedI64ValueParser::<usize>::new().range(3..=100_000))]
    pub scan: usize,
    /// auto (log where the range spans more than a decade), linear or log.
    #[arg(long, default_value = "auto")]
    pub scale: String,
    /// json or csv.
    #[arg(long, default_value = "json")]
    pub format: String,
    /// Write here (atomically) instead of to standard output.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

fn parse_over(text: &str) -> Result<(Key, f64, f64), CliError> {
    let bad = || CliError::Input(format!("--over '{text}' is not KEY=MIN:MAX"));
    let (key, range) = text.split_once('=').ok_or_else(bad)?;
    let key = Key::parse(key.trim())?;
    let (a, b) = range.split_once(':').ok_or_else(bad)?;
    let num = |s: &str| s.trim().parse::<f64>().map_err(|_| bad());
    Ok((key, num(a)?, num(b)?))
}

pub fn run(args: &OptimizeArgs) -> Result<(), CliError> {
    let format = Format::parse(&args.format)?;
    let (study, base) = args.study.study()?;
    let (key, min, max) = parse_over(&args.over)?;
    let log = match args.scale.as_str() {
        "auto" => None,
        "linear" => Some(false),
        "log" => Some(true),
        s => {
            return Err(CliError::Input(format!(
                "unknown scale '{s}' (allowed: auto, linear, log)"
            )));
        }
    };
    let spec = OptimizeSpec::new(key, (min, max), log, args.scan, study, base)?;
    check_writable(args.out.as_ref())?;
    let scan = super::study_args::Progress::new("optimize, the scan");
    // from the search's start, for its own rate
    let search = std::sync::OnceLock::new();
    let never = std::sync::atomic::AtomicBool::new(false);
    let o = optimize::optimize_reporting(&spec, &never, &|stage| match stage {
        optimize::Stage::Scan { done, of } => scan.update(done, of),
        optimize::Stage::Search { evaluations } => {
            scan.finish();
            search
                .get_or_init(|| super::study_args::Progress::new("optimize, refining the optima"))
                .count(evaluations, "evaluated");
        }
    })
    .unwrap_or_else(|| Err(crate::model::ModelError::NoSolution("cancelled".into())));
    scan.finish();
    if let Some(search) = search.get() {
        search.finish();
    }
    let o = o?;
    if let Some(best) = o.optima.first() {
        let name = spec.key.name();
        if let Some(end) = best.at_bound {
            eprintln!(
                "note: the best {name} is the {} end of the range ({}): the objective still \
                 improves beyond it",
                end.name(),
                crate::model::short(best.x)
            );
        }
        if let Some(limit) = best.on_limit {
            eprintln!(
                "note: the best {name} ({}) sits on the edge of the limit {}: the objective \
                 improves beyond it, where the design breaks the limit",
                crate::model::short(best.x),
                limit.text()
            );
        }
    }
    let text = match format {
        Format::Json => study_report::optimization_json(&o),
        Format::Csv => study_report::optimization_csv(&o),
    };
    emit(args.out.as_ref(), &text)
}
