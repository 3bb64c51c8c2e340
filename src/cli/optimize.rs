//! `optimize`: the best value of one parameter for an objective, every local optimum, and the
//! objective's curve against the parameter.

use clap::Args;
use std::path::PathBuf;

use super::study_args::{StudyArgs, check_writable};
use super::{CliError, Format, emit};
use crate::io::study_report;
use crate::model::Key;
use crate::numerics::control::Control;
use crate::study::objective::Direction;
use crate::study::optimize::{self, DEFAULT_SCAN, OptimizeSpec};
use crate::study::tolerance::robust::{self, Robust};
use crate::study::tolerance::{Sampling, Spread, ToleranceSpec};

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
    /// The robust optimum: a parameter's scatter, as `tolerance --spread` (repeatable); the
    /// value best at --percentile of the objective over --samples designs about it.
    #[arg(long = "spread", value_name = "KEY=SHAPE:WIDTH")]
    pub spreads: Vec<String>,
    /// The percentile the robust optimum is best at (default: 95 for an objective to
    /// minimise, 5 for one to maximise: the worst twentieth).
    #[arg(long, requires = "spreads")]
    pub percentile: Option<f64>,
    /// Samples of the robust optimum's percentile, the same at every value (2 to 65536).
    #[arg(long, default_value_t = 64, requires = "spreads",
          value_parser = clap::builder::RangedI64ValueParser::<usize>::new().range(2..=65536))]
    pub samples: usize,
    /// sobol or lhs, as for tolerance.
    #[arg(long, default_value = "sobol", requires = "spreads")]
    pub sampling: String,
    /// The samples' seed.
    #[arg(long, default_value_t = crate::study::tolerance::DEFAULT_SEED, requires = "spreads")]
    pub seed: u32,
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
    let robust = robust_of(args, &spec)?;
    check_writable(args.out.as_ref())?;
    let scan = super::study_args::Progress::new("optimize, the scan");
    // from the search's start, for its own rate
    let search = std::sync::OnceLock::new();
    let never = Control::default();
    let report = |stage| match stage {
        optimize::Stage::Scan { done, of } => scan.update(done, of),
        optimize::Stage::Search { evaluations } => {
            scan.finish();
            search
                .get_or_init(|| super::study_args::Progress::new("optimize, refining the optima"))
                .count(evaluations, "evaluated");
        }
    };
    let cancelled = || Err(crate::model::ModelError::NoSolution("cancelled".into()));
    let o = match &robust {
        None => optimize::optimize_reporting(&spec, &never, &report),
        Some(r) => robust::optimize_robust(&spec, r, &never, &report),
    }
    .unwrap_or_else(cancelled);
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
                crate::format::short(best.x)
            );
        }
        if let Some(limit) = best.on_limit {
            eprintln!(
                "note: the best {name} ({}) sits on the edge of the limit {}: the objective \
                 improves beyond it, where the design breaks the limit",
                crate::format::short(best.x),
                limit.text()
            );
        }
    }
    let text = match (format, &robust) {
        (Format::Json, None) => study_report::optimization_json(&o),
        (Format::Json, Some(r)) => {
            let nominal = optimize::optimize_until(&spec, &never).unwrap_or_else(cancelled)?;
            robust_json(&spec, r, &o, &nominal)
        }
        (Format::Csv, _) => study_report::optimization_csv(&o),
    };
    emit(args.out.as_ref(), &text)
}

/// The percentile study of `--spread`, or `None` for the nominal optimum.
fn robust_of(args: &OptimizeArgs, spec: &OptimizeSpec) -> Result<Option<Robust>, CliError> {
    if args.spreads.is_empty() {
        return Ok(None);
    }
    let q = args
        .percentile
        .unwrap_or(match spec.study.objective.direction() {
            Direction::Minimise => 95.0,
            Direction::Maximise => 5.0,
        });
    let tolerance = ToleranceSpec::new(
        spec.base,
        Spread::parse_all(&args.spreads)?,
        vec![spec.study],
        Vec::new(),
        args.samples,
        Sampling::parse(&args.sampling)?,
        args.seed,
        false,
    )?;
    // every value of the range must take the spreads (a relative one of a key that is 0 at
    // one end, a lognormal of a negative value)
    for x in [spec.min, spec.max] {
        tolerance.about(spec.base.with(spec.key, x)?)?;
    }
    Ok(Some(Robust::new(tolerance, q)?))
}

/// The robust optimum's JSON: `optimize`'s, its values the percentile, with `robust` beside:
/// the nominal optimum and the robust one, each at both criteria.
fn robust_json(
    spec: &OptimizeSpec,
    r: &Robust,
    o: &optimize::Optimization,
    nominal: &optimize::Optimization,
) -> String {
    let at = |x: f64| {
        let design = spec.evaluate(x).value;
        let pct = r.evaluate_from(spec, x, None).0.value;
        serde_json::json!({"value": x, "objective": design, "percentile": pct})
    };
    let mut v: serde_json::Value =
        serde_json::from_str(&study_report::optimization_json(o)).unwrap_or_default();
    v["robust"] = serde_json::json!({
        "percentile": r.percentile,
        "samples": r.tolerance.samples,
        "sampling": r.tolerance.sampling.name(),
        "seed": r.tolerance.seed,
        "spreads": r.tolerance.spreads.iter().map(Spread::text).collect::<Vec<_>>(),
        "nominal_optimum": nominal.optima.first().map(|b| at(b.x)),
        "robust_optimum": o.optima.first().map(|b| at(b.x)),
    });
    let mut text = serde_json::to_string_pretty(&v).unwrap_or_else(|_| "{}".into());
    text.push('\n');
    text
}
