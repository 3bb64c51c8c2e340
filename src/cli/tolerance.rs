//! `tolerance`: the spread of design figures under the parameters' scatter (moments,
//! percentiles, histograms, the probability of breaking limits, Sobol' indices, the envelope of
//! the resonance curves); `--shard K/N` computes one share of the designs for `merge`.

use clap::Args;
use std::path::PathBuf;

use super::resume::resume;
use super::study_args::{Progress, StudyArgs, check_writable};
use super::{CliError, emit};
use crate::io::tolerance_report;
use crate::numerics::control::Control;
use crate::study::limits::Limit;
use crate::study::map::Shard;
use crate::study::tolerance::{self, Sampling, Spread, ToleranceSpec};

#[derive(Args, Debug)]
pub struct ToleranceArgs {
    #[command(flatten)]
    pub study: StudyArgs,
    /// A parameter's scatter: KEY=normal:σ, KEY=uniform:±, KEY=lognormal:σ of ln; a width with
    /// % is relative to the nominal value (mu=uniform:25%, p=normal:5%, h1=uniform:0.05e-3).
    /// Repeatable, each key once.
    #[arg(long = "spread", value_name = "KEY=SHAPE:WIDTH", required = true)]
    pub spreads: Vec<String>,
    /// Designs sampled (2 to 65536; a power of two balances the Sobol' points best).
    #[arg(long, default_value_t = tolerance::DEFAULT_SAMPLES, allow_negative_numbers = true,
          value_parser = clap::builder::RangedI64ValueParser::<usize>::new().range(2..=65536))]
    pub samples: usize,
    /// sobol (scrambled, the default) or lhs (Latin hypercube).
    #[arg(long, default_value = "sobol")]
    pub sampling: String,
    /// The sequence's seed: the same seed, the same study.
    #[arg(long, default_value_t = tolerance::DEFAULT_SEED)]
    pub seed: u32,
    /// Also the Sobol' sensitivity indices of each spread key (first-order and total, with 95 %
    /// bootstrap intervals): samples × (keys + 2) designs in all.
    #[arg(long)]
    pub indices: bool,
    /// The probability that a figure breaks a limit: NAME<=VALUE, NAME>=VALUE (or < >), or
    /// no-gross-slip. Repeatable (at most 4).
    #[arg(long = "limit", value_name = "NAME<=VALUE")]
    pub limits: Vec<String>,
    /// Also the 5–50–95 % envelope of a1(γ) and a2(γ) over the first N samples' resonance
    /// curves (a sweep each), over the band.
    #[arg(long, value_name = "N",
          value_parser = clap::builder::RangedI64ValueParser::<usize>::new().range(1..=65536))]
    pub envelope: Option<usize>,
    /// json (the summary), csv (every design: its keys' values and figures) or png (the
    /// histogram beside the envelope or the indices; needs --out and a GPU adapter).
    #[arg(long, default_value = "json")]
    pub format: String,
    /// PNG width in pixels.
    #[arg(long, default_value_t = 1200, allow_negative_numbers = true,
          value_parser = clap::builder::RangedI64ValueParser::<u32>::new().range(1..=8192))]
    pub width: u32,
    /// PNG height in pixels.
    #[arg(long, default_value_t = 500, allow_negative_numbers = true,
          value_parser = clap::builder::RangedI64ValueParser::<u32>::new().range(1..=8192))]
    pub height: u32,
    /// PNG on a dark background.
    #[arg(long)]
    pub dark: bool,
    /// Write here (atomically) instead of to standard output.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Compute only shard K of N into a partial JSON file for `merge` (rows go round the
    /// shards); with --out its solved rows are written there as it goes (each batch, at most
    /// every --checkpoint-every seconds).
    #[arg(long, value_name = "K/N", allow_hyphen_values = true)]
    pub shard: Option<String>,
    /// With --shard and --out: keep the rows the part at --out already holds (a shard stopped
    /// by a time limit or a failure) and solve the rest; a new part where none is.
    #[arg(long)]
    pub resume: bool,
    /// With --shard and --out: the least seconds between the part's rewrites.
    #[arg(long, value_name = "SECONDS", default_value_t = 5.0)]
    pub checkpoint_every: f64,
}

/// The study the flags describe, checked before any work.
pub fn spec(args: &ToleranceArgs) -> Result<ToleranceSpec, CliError> {
    if !args.study.subject_to.is_empty() {
        return Err(CliError::Input(
            "tolerance reports how often each design breaks a limit: give it as --limit, not \
             --subject-to"
                .into(),
        ));
    }
    let (studies, base) = args.study.studies()?;
    let spreads = Spread::parse_all(&args.spreads)?;
    if args.limits.len() > 4 {
        return Err(CliError::Input("at most 4 --limit".into()));
    }
    let limits = args
        .limits
        .iter()
        .map(|t| Limit::parse(t))
        .collect::<Result<Vec<_>, _>>()?;
    for l in &limits {
        crate::study::objective::Study::new(l.objective, studies[0].band, studies[0].solver)?;
    }
    Ok(ToleranceSpec::new(
        base,
        spreads,
        studies,
        limits,
        args.samples,
        Sampling::parse(&args.sampling)?,
        args.seed,
        args.indices,
    )?)
}

/// What `tolerance` writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Output {
    Json,
    Csv,
    Png,
}

pub fn run(args: &ToleranceArgs) -> Result<(), CliError> {
    let format = match args.format.as_str() {
        "json" => Output::Json,
        "csv" => Output::Csv,
        "png" => Output::Png,
        f => {
            return Err(CliError::Input(format!(
                "unknown format '{f}' (allowed: json, csv, png)"
            )));
        }
    };
    let csv = format == Output::Csv;
    let spec = spec(args)?;
    let shard = args.shard.as_deref().map(Shard::parse).transpose()?;
    if let Some(s) = shard {
        if args.out.is_none() {
            return Err(CliError::Input(
                "--shard needs --out: its part is a file".into(),
            ));
        }
        if format != Output::Json || args.envelope.is_some() {
            return Err(CliError::Input(
                "a shard writes its part as JSON for `merge`, without --envelope: drop --format \
                 and --envelope (merge writes json or csv)"
                    .into(),
            ));
        }
        if s.n > spec.rows() {
            return Err(CliError::Input(format!(
                "shard {}/{}: the study has only {} designs",
                s.k,
                s.n,
                spec.rows()
            )));
        }
    }
    let gpu = match format {
        Output::Png => {
            if args.out.is_none() {
                return Err(CliError::Input("--format png needs --out FILE".into()));
            }
            Some(super::tolerance_png::prepare(args.width, args.height)?)
        }
        _ => None,
    };
    if args.resume && (shard.is_none() || args.out.is_none()) {
        return Err(CliError::Input(
            "--resume goes with --shard K/N and --out PART.json: the part it resumes".into(),
        ));
    }
    let every = super::map::checkpoint_interval(args.checkpoint_every)?;
    let from = match (args.resume, shard, &args.out) {
        (true, Some(s), Some(out)) => resumed(out, &spec, s)?,
        _ => None,
    };
    check_writable(args.out.as_ref())?;
    let command =
        super::map::command_words(&["--shard", "--out", "--checkpoint-every"], &["--resume"]);
    let never = Control::default();
    let progress = Progress::new("tolerance");
    // a shard's part rewritten as it goes: one stopped at any moment loses its last batch
    let mut last = std::time::Instant::now();
    let mut checkpoint_error: Option<CliError> = None;
    let mut checkpoint = |r: &tolerance::ToleranceResult| {
        if let (Some(_), Some(out)) = (shard, &args.out)
            && last.elapsed() >= every
            && checkpoint_error.is_none()
        {
            last = std::time::Instant::now();
            if let Err(e) = emit(Some(out), &tolerance_report::part_json(r, &command)) {
                checkpoint_error = Some(e);
            }
        }
    };
    let result = tolerance::compute_from(
        &spec,
        shard.unwrap_or(Shard::WHOLE),
        from.as_ref(),
        &Control::reporting(|done, of| progress.update(done, of)),
        &mut checkpoint,
    )
    .ok_or_else(|| CliError::Run("cancelled".into()))?;
    progress.finish();
    if let Some(e) = checkpoint_error {
        return Err(e);
    }
    // said on stderr too: a summary without a single answer is easy to misread
    for f in 0..spec.figures().len() {
        let fig = result.figure(f);
        if fig.solved > 0 && fig.summary.is_none() {
            let why = result
                .reasons(1)
                .first()
                .map_or(String::new(), |(_, w)| format!(" (the first: {w})"));
            eprintln!(
                "note: no design of the study has an answer for {}{why}",
                fig.study.objective.name()
            );
        }
    }
    let envelope = match args.envelope {
        None => None,
        Some(n) => {
            let curves = Progress::new("tolerance, the envelope");
            curves.update(0, 1);
            let grid = tolerance::band_grid(spec.objectives[0].band);
            let e = tolerance::envelope(&spec, n, &grid, &never)
                .ok_or_else(|| CliError::Run("cancelled".into()))??;
            curves.finish();
            Some(e)
        }
    };
    if let (Some(gpu), Some(out)) = (&gpu, &args.out) {
        return super::tolerance_png::write(
            gpu,
            &result,
            envelope.as_ref(),
            (args.width, args.height),
            args.dark,
            out,
        );
    }
    let text = match (shard, csv) {
        (Some(_), _) => tolerance_report::part_json(&result, &command),
        (None, true) => tolerance_report::tolerance_csv(&result),
        (None, false) => tolerance_report::tolerance_json(&result, envelope.as_ref()),
    };
    emit(args.out.as_ref(), &text)
}

/// The part at `out` to resume from: none where there is no file; refused where it holds
/// another study, another shard, or was written by another version.
fn resumed(
    out: &std::path::Path,
    spec: &ToleranceSpec,
    shard: Shard,
) -> Result<Option<tolerance::ToleranceResult>, CliError> {
    let ours = || {
        let mut mine = tolerance::ToleranceResult::empty(spec.clone(), shard);
        mine.nominal = vec![None; spec.figures().len()];
        tolerance_report::read_part(&tolerance_report::part_json(&mine, &[])).map_err(CliError::Run)
    };
    resume(
        out,
        tolerance_report::read_part,
        ours,
        |r| r.shard,
        shard,
        "study",
    )
}
