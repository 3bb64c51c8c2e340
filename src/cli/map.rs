//! `map`: an objective over a grid of two parameters, as JSON, CSV or a PNG; `--shard K/N`
//! computes one deterministic share of the cells into a partial file for `merge`.

use clap::Args;
use std::path::{Path, PathBuf};

use super::map_png::{Painter, PictureArgs};
use super::resume::resume;
use super::study_args::{Progress, StudyArgs, check_writable};
use super::{CliError, emit};
use crate::io::study_report;
use crate::numerics::control::Control;
use crate::study::map::{self, MapAxis, MapResult, MapSpec, Outcome, Resume, Shard};
use crate::study::objective::Evaluation;
use std::sync::Mutex;
use std::time::{Duration, Instant};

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
    /// Compute only shard K of N (1 ≤ K ≤ N ≤ 4096, N at most the map's tiles) into a partial
    /// JSON file for `merge`; with --out its finished cells are written there every few seconds.
    #[arg(long, value_name = "K/N", allow_hyphen_values = true)]
    pub shard: Option<String>,
    /// With --shard and --out: keep the cells that the part at --out already holds (a shard
    /// stopped by a time limit or a failure) and compute the rest; a new part where none is.
    #[arg(long)]
    pub resume: bool,
    /// With --shard and --out: seconds between the part's rewrites with the tiles done.
    #[arg(long, value_name = "SECONDS", default_value_t = 5.0)]
    pub checkpoint_every: f64,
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

/// The map the flags define, checked.
pub fn spec_of(args: &MapArgs) -> Result<MapSpec, CliError> {
    let (mut study, base) = args.study.study()?;
    if args.gpu && study.solver.kind.is_none() {
        // the GPU scans the closed form only: asking for it names that solver
        study.solver.kind = Some(crate::model::grid::Solver::ClosedForm);
        study.check(&base)?;
    }
    let x = MapAxis::parse(&args.x, args.log_x, &base)?;
    let y = MapAxis::parse(&args.y, args.log_y, &base)?;
    Ok(MapSpec::new(x, y, study, base)?)
}

/// `--checkpoint-every`'s seconds as an interval: 0 to a day (a part rewritten at least daily).
pub(super) fn checkpoint_interval(seconds: f64) -> Result<Duration, CliError> {
    if !(0.0..=86_400.0).contains(&seconds) {
        return Err(CliError::Input(format!(
            "--checkpoint-every {}: give seconds between 0 and 86400",
            crate::format::short(seconds)
        )));
    }
    Ok(Duration::from_secs_f64(seconds))
}

pub fn run(args: &MapArgs) -> Result<(), CliError> {
    let format = MapFormat::parse(&args.format)?;
    let spec = spec_of(args)?;
    let shard = match &args.shard {
        Some(s) => Shard::parse(s)?,
        None => Shard::WHOLE,
    };
    if shard.n > spec.tiles() {
        let tiles = match spec.tile_length() {
            1 => format!("{} cells", spec.cells()),
            len => format!(
                "{} tiles (columns of {} cells in tiles of up to {len})",
                spec.tiles(),
                spec.y.n
            ),
        };
        return Err(CliError::Input(format!(
            "--shard {}/{}: N must not exceed the map's {tiles}: some shards would hold none",
            shard.k, shard.n
        )));
    }
    let every = checkpoint_interval(args.checkpoint_every)?;
    if args.resume && (shard.is_whole() || args.out.is_none()) {
        return Err(CliError::Input(
            "--resume goes with --shard K/N and --out PART.json: the part it resumes".into(),
        ));
    }
    if !shard.is_whole() && format != MapFormat::Json {
        return Err(CliError::Input(
            "a shard is written as a partial JSON file (--format json); merge the shards, \
             then choose the format"
                .into(),
        ));
    }
    if args.gpu {
        crate::study::gpu_map::kind_of(&spec)
            .map_err(|e| CliError::Input(format!("--gpu: {e}")))?;
    }
    let mut painter = prepare_output(format, args.out.as_ref(), &args.picture)?;
    let gpu = if args.gpu {
        let g = crate::study::gpu_map::GpuMaps::new()
            .map_err(|e| CliError::Run(format!("--gpu: {e}")))?;
        Some(g)
    } else {
        None
    };
    let from = match (args.resume, &args.out) {
        (true, Some(out)) => resumed(out, &spec, shard)?,
        _ => None,
    };
    let command = command_words(&["--shard", "--out"], &["--resume"]);
    let checkpoint = (!shard.is_whole())
        .then_some(args.out.as_ref())
        .flatten()
        .map(|out| Checkpoint::new(out, every, &spec, shard, from.as_ref(), &command));
    let progress = Progress::new("map");
    let control = Control::reporting(|done, total| progress.update(done, total));
    let (result, outcome) = match &gpu {
        Some(g) => {
            let (r, outcome, _) = g
                .compute(&spec, shard, &control, &mut |_| {})
                .map_err(|e| CliError::Run(format!("--gpu: {e}")))?;
            (r, outcome)
        }
        None => {
            let on_tile = |cells: &[(usize, Evaluation)]| {
                if let Some(c) = &checkpoint {
                    c.add(cells);
                }
            };
            let resume = Resume {
                from: from.as_ref(),
                on_tile: &on_tile,
            };
            map::compute_resuming(&spec, shard, &control, &mut |_| {}, &resume)
        }
    };
    progress.finish();
    if let Some(c) = checkpoint {
        c.failed()?;
    }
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
    if shard.is_whole() {
        return write(&result, format, args.out.as_ref(), painter.as_mut());
    }
    emit(
        args.out.as_ref(),
        &study_report::part_json(&result, &command),
    )
}

/// The part at `out` to resume from: none where there is no file; refused where it holds
/// another map's or another shard's part.
fn resumed(out: &Path, spec: &MapSpec, shard: Shard) -> Result<Option<MapResult>, CliError> {
    let ours = || {
        let mine = MapResult::empty(*spec, shard);
        study_report::read_part(&study_report::part_json(&mine, &[])).map_err(CliError::Run)
    };
    let found = resume(
        out,
        study_report::read_part,
        ours,
        |m| m.shard,
        shard,
        "map",
    )?;
    // the spec as given here, its solver named as the command line named it
    Ok(found.map(|mut map| {
        map.spec = *spec;
        map
    }))
}

/// This command's arguments (after the program's name) but the options `valued` with their
/// values and the switches `plain`: a part records its `map` command less `--shard`, `--out`
/// and `--resume`, so that a missing shard can be made again.
pub fn command_words(valued: &[&str], plain: &[&str]) -> Vec<String> {
    let mut out = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let name = a.split('=').next().unwrap_or_default();
        if valued.contains(&a.as_str()) {
            args.next();
        } else if !(plain.contains(&a.as_str()) || a.contains('=') && valued.contains(&name)) {
            out.push(a);
        }
    }
    out
}

/// A shard's part, rewritten (atomically) with its finished tiles at most every few seconds,
/// so that a shard stopped at any moment loses only its last seconds.
struct Checkpoint<'a> {
    out: &'a PathBuf,
    every: Duration,
    command: &'a [String],
    state: Mutex<(MapResult, Instant)>,
    error: Mutex<Option<String>>,
}

impl<'a> Checkpoint<'a> {
    fn new(
        out: &'a PathBuf,
        every: Duration,
        spec: &MapSpec,
        shard: Shard,
        from: Option<&MapResult>,
        command: &'a [String],
    ) -> Checkpoint<'a> {
        // a resume keeps only whole tiles: so does the checkpoint
        let kept = from.map_or_else(
            || MapResult::empty(*spec, shard),
            |f| MapResult::kept(spec, shard, f),
        );
        Checkpoint {
            out,
            every,
            command,
            state: Mutex::new((kept, Instant::now())),
            error: Mutex::new(None),
        }
    }

    fn add(&self, cells: &[(usize, Evaluation)]) {
        let Ok(mut state) = self.state.lock() else {
            return;
        };
        for (k, e) in cells {
            state.0.record(*k, e);
        }
        if state.1.elapsed() < self.every {
            return;
        }
        state.1 = Instant::now();
        let text = study_report::part_json(&state.0, self.command);
        if let Err(e) = crate::io::files::write_atomic(self.out, text.as_bytes())
            && let Ok(mut error) = self.error.lock()
        {
            error.get_or_insert(format!("checkpoint of {}: {e}", self.out.display()));
        }
    }

    /// The first checkpoint that could not be written, if any.
    fn failed(&self) -> Result<(), CliError> {
        match self.error.lock().ok().and_then(|e| e.clone()) {
            Some(e) => Err(CliError::Run(e)),
            None => Ok(()),
        }
    }
}
