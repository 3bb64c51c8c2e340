//! `map`: an objective over a grid of two parameters, as JSON, CSV or a PNG; `--shard K/N`
//! computes one deterministic share of the cells into a partial file for `merge`.

use clap::Args;
use std::path::PathBuf;

use super::map_png::{Painter, PictureArgs};
use super::study_args::{Progress, StudyArgs, check_writable};
use super::{CliError, emit};
use crate::model::map::{self, Control, MapAxis, MapResult, MapSpec, Outcome, Shard};
use crate::study_report;

#[derive(Args, Debug)]
pub struct MapArgs {
    #[command(flatten)]
    pub study: StudyArgs,
    /// The x axis: a parameter key (SI units) and MIN:MAX:N (N ≤ 512).
    #[arg(long, value_name = "KEY=MIN:MAX:N")]
    pub x: String,
    /// The y axis, as --x.
    #[arg(long, value_name = "KEY=MIN:MAX:N")]
    pub y: String,
    /// Space the x values logarithmically.
    #[arg(long)]
    pub log_x: bool,
    /// Space the y values logarithmically.
    #[arg(long)]
    pub log_y: bool,
    /// json, csv or png (png needs --out and a GPU adapter).
    #[arg(long, default_value = "json")]
    pub format: String,
    /// Write here (atomically) instead of to standard output.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Compute only shard K of N (1 ≤ K ≤ N ≤ 4096, N at most the cells) into a partial JSON
    /// file for `merge`.
    #[arg(long, value_name = "K/N", allow_hyphen_values = true)]
    pub shard: Option<String>,
    /// Scan the band on the GPU (the closed form, which --gpu chooses where --solver is not
    /// given; objectives of the amplitudes, torque and heat in
    /// the discs): faster, and equal to the CPU's map to round-off rather than bit for bit.
    #[arg(long)]
    pub gpu: bool,
    #[command(flatten)]
    pub picture: PictureArgs,
}

/// What a map command writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MapFormat {
    Json,
    Csv,
    Png,
}

impl MapFormat {
    pub fn parse(s: &str) -> Result<MapFormat, CliError> {
        match s {
            "json" => Ok(MapFormat::Json),
            "csv" => Ok(MapFormat::Csv),
            "png" => Ok(MapFormat::Png),
            _ => Err(CliError::Input(format!(
                "unknown format '{s}' (allowed: json, csv, png)"
            ))),
        }
    }
}

/// Checks what the output needs before any work; a PNG opens its GPU now (exit 1 without one).
pub fn prepare_output(
    format: MapFormat,
    out: Option<&PathBuf>,
    picture: &PictureArgs,
) -> Result<Option<Painter>, CliError> {
    check_writable(out)?;
    if format != MapFormat::Png {
        return Ok(None);
    }
    if out.is_none() {
        return Err(CliError::Input("--format png needs --out FILE.png".into()));
    }
    Painter::new(picture).map(Some)
}

/// Writes a whole map in `format`.
pub fn write(
    r: &MapResult,
    format: MapFormat,
    out: Option<&PathBuf>,
    painter: Option<&mut Painter>,
) -> Result<(), CliError> {
    match (format, painter, out) {
        (MapFormat::Json, _, _) => emit(out, &study_report::map_json(r)),
        (MapFormat::Csv, _, _) => emit(out, &study_report::map_csv(r)),
        (MapFormat::Png, Some(p), Some(path)) => p.write(r, path),
        (MapFormat::Png, _, _) => Err(CliError::Run("no GPU to draw the map with".into())),
    }
}

pub fn run(args: &MapArgs) -> Result<(), CliError> {
    let format = MapFormat::parse(&args.format)?;
    let (mut study, base) = args.study.study()?;
    if args.gpu && study.solver.kind.is_none() {
        // the GPU scans the closed form only: asking for it names that solver
        study.solver.kind = Some(crate::model::grid::Solver::ClosedForm);
        study.check(&base)?;
    }
    let x = MapAxis::parse(&args.x, args.log_x, &base)?;
    let y = MapAxis::parse(&args.y, args.log_y, &base)?;
    let spec = MapSpec::new(x, y, study, base)?;
    let shard = match &args.shard {
        Some(s) => Shard::parse(s)?,
        None => Shard::WHOLE,
    };
    if shard.n > spec.cells() {
        return Err(CliError::Input(format!(
            "--shard {}/{}: N must not exceed the map's {} cells (some shards would hold none)",
            shard.k,
            shard.n,
            spec.cells()
        )));
    }
    if !shard.is_whole() && format != MapFormat::Json {
        return Err(CliError::Input(
            "a shard is written as a partial JSON file (--format json); merge the shards, \
             then choose the format"
                .into(),
        ));
    }
    if args.gpu {
        crate::gpu_map::kind_of(&spec).map_err(|e| CliError::Input(format!("--gpu: {e}")))?;
    }
    let mut painter = prepare_output(format, args.out.as_ref(), &args.picture)?;
    let gpu = if args.gpu {
        let g = crate::gpu_map::GpuMaps::new().map_err(|e| CliError::Run(format!("--gpu: {e}")))?;
        Some(g)
    } else {
        None
    };
    let progress = Progress::new("map");
    let control = Control::default();
    let update = |done, total| progress.update(done, total);
    let (result, outcome) = match &gpu {
        Some(g) => {
            let (r, outcome, _) = g
                .compute(&spec, shard, &control, &update, &mut |_| {})
                .map_err(|e| CliError::Run(format!("--gpu: {e}")))?;
            (r, outcome)
        }
        None => map::compute(&spec, shard, &control, &update, &mut |_| {}),
    };
    progress.finish();
    if outcome != Outcome::Complete {
        return Err(CliError::Run("the map was cancelled".into()));
    }
    if result.best(false).is_none() {
        let whose = if shard == Shard::WHOLE {
            "of the map"
        } else {
            "of this shard"
        };
        if result.range().is_none() {
            eprintln!("note: no cell {whose} has an answer (the JSON says why at each)");
        } else {
            eprintln!("note: no cell {whose} meets the limits (--subject-to): best is null");
        }
    }
    write(&result, format, args.out.as_ref(), painter.as_mut())
}
