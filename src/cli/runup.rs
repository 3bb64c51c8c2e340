//! `runup`: the engine run up (or coasted down) through a speed range at a constant rate, the
//! response order-tracked, beside the steady state of the same range; `--format png` draws an
//! `--engine` run's order map (`runup_png`).

use clap::Args;
use serde_json::json;
use std::io::Write;
use std::ops::ControlFlow;

use super::{CliError, Format, Output, ParamArgs};
use crate::format::short;
use crate::model::DamperParams;
use crate::model::grid::GammaGrid;
use crate::model::solver::{SolverSpec, solver_for};
use crate::model::time_domain::runup::{self, RunStart, RunUpSpec, RunUpSummary, Tracked};
use crate::numerics::control::Control;

#[derive(Args, Debug)]
pub struct RunUpArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    /// The speed the run starts at [rpm].
    #[arg(long, allow_hyphen_values = true, required_unless_present = "profile")]
    pub from: Option<f64>,
    /// The speed it ends at [rpm]; below --from for a coast-down.
    #[arg(long, allow_hyphen_values = true, required_unless_present = "profile")]
    pub to: Option<f64>,
    /// The ramp's rate [rpm/s].
    #[arg(long, allow_hyphen_values = true, required_unless_present = "profile")]
    pub rate: Option<f64>,
    /// A piecewise-linear speed profile instead of --from, --to and --rate: T:RPM points
    /// (seconds from 0, rpm), the speed ramping at a constant rate between each two, e.g.
    /// 0:1000,20:3000,30:3000,50:6000 (a dwell at 3 000 rpm).
    #[arg(long, value_name = "T:RPM,…", conflicts_with_all = ["from", "to", "rate", "coast_down"])]
    pub profile: Option<String>,
    /// The engine order that drives the damper (excitations a revolution; 0.5 to 48); with
    /// --engine, the order the rows report and M0 is the torque of (default: the file's first).
    #[arg(long, allow_hyphen_values = true, required_unless_present = "engine")]
    pub order: Option<f64>,
    /// The engine's torque orders from a file (`assets/engine-4cyl.toml` is one): every order
    /// drives at once, each tracked; M0 becomes the reported order's torque.
    #[arg(long, value_name = "FILE.toml")]
    pub engine: Option<std::path::PathBuf>,
    /// With --engine: also run the reported order alone, as a single-order analysis would,
    /// and compare the two peaks in the summary (`alone`).
    #[arg(long, requires = "engine")]
    pub alone: bool,
    /// Run the same range downwards: from --to to --from.
    #[arg(long)]
    pub coast_down: bool,
    /// settled (the steady state at the first speed, held there until it settles) or rest.
    #[arg(long, default_value = "settled", value_name = "settled|rest")]
    pub start: String,
    /// Revolutions an order-tracking window holds (1 to 256; default: as many as keep the speed
    /// within 2 % at the lowest speed, 1 to 8).
    #[arg(long, allow_negative_numbers = true,
          value_parser = clap::builder::RangedI64ValueParser::<usize>::new().range(1..=256))]
    pub window: Option<usize>,
    /// Rows a revolution, each over the whole window before it (1 to 64).
    #[arg(long, default_value_t = 1, allow_negative_numbers = true,
          value_parser = clap::builder::RangedI64ValueParser::<usize>::new().range(1..=64))]
    pub rows_per_rev: usize,
    /// Samples a revolution (8 to 4096; default 64 an excitation period, at least 32).
    #[arg(long, allow_negative_numbers = true,
          value_parser = clap::builder::RangedI64ValueParser::<usize>::new().range(8..=4096))]
    pub samples_per_rev: Option<usize>,
    /// The whole run's step budget (about 3 s at the default here).
    #[arg(long, default_value_t = crate::model::time_domain::MAX_STEPS, allow_negative_numbers = true,
          value_parser = clap::builder::RangedI64ValueParser::<usize>::new().range(1_000..=10_000_000_000))]
    pub max_steps: usize,
    /// json (the run, its rows and a summary against the steady state), csv (the rows; the
    /// summary on stderr) or png (the order map of an --engine run: speed across, the orders
    /// down, colour each order's a1; needs --out and a GPU adapter).
    #[arg(long, default_value = "json")]
    pub format: String,
    /// PNG width in pixels.
    #[arg(long, default_value_t = 1000, allow_negative_numbers = true,
          value_parser = clap::builder::RangedI64ValueParser::<u32>::new().range(1..=8192))]
    pub width: u32,
    /// PNG height in pixels.
    #[arg(long, default_value_t = 420, allow_negative_numbers = true,
          value_parser = clap::builder::RangedI64ValueParser::<u32>::new().range(1..=8192))]
    pub height: u32,
    /// PNG on a dark background.
    #[arg(long)]
    pub dark: bool,
    /// Write here (atomically) instead of to standard output.
    #[arg(long)]
    pub out: Option<std::path::PathBuf>,
    /// Also write the time signal along the ramp to this CSV (atomically): every sample at
    /// constant crank angle, `time_s,rpm,phi1_over_phist,phi2_over_phist` (at most 10⁷
    /// samples: revolutions × --samples-per-rev).
    #[arg(long, value_name = "FILE.csv")]
    pub trace: Option<std::path::PathBuf>,
}

/// The most samples `--trace` writes (about 600 MB of CSV).
pub const TRACE_LIMIT: f64 = 1e7;

/// The engine file `--engine` names, read through the guarded reader, or why not.
pub(super) fn read_engine(path: &std::path::Path) -> Result<runup::EngineFile, CliError> {
    let refused = |e: String| CliError::Input(format!("--engine {}: {e}", path.display()));
    let text = crate::io::files::read_limited(path, runup::ENGINE_FILE_LIMIT).map_err(refused)?;
    runup::EngineFile::parse(&text).map_err(|e| refused(e.to_string()))
}

/// Points of the steady-state curve the run is compared with.
const STEADY_POINTS: usize = 400;

/// The steady state's largest a1 over the run's speed range (every branch not known to be
/// unstable, by the default solver) and where, between grid points by the parabola through
/// the best one and its neighbours: (a1, rpm, the solver's name).
fn steady_peak(
    params: &DamperParams,
    spec: &RunUpSpec,
) -> Result<Option<(f64, f64, String)>, CliError> {
    let d = params.derived()?;
    let rpm_per_gamma = crate::format::units::XUnit::Rpm.factor(d.omega0, spec.order);
    let to_gamma = |rpm: f64| rpm / rpm_per_gamma;
    let (lo, hi) = {
        let (a, b) = spec.speed_range();
        (to_gamma(a), to_gamma(b))
    };
    let grid = GammaGrid::new(lo, hi, STEADY_POINTS, false)?;
    let solver = solver_for(params, &SolverSpec::default())?;
    let values: Vec<f64> = solver
        .sweep(&grid)
        .iter()
        .map(|p| {
            p.solutions
                .iter()
                .filter(|s| s.stable != Some(false) && s.a1.is_finite())
                .map(|s| s.a1)
                .fold(f64::NAN, f64::max)
        })
        .collect();
    let Some(i) = (0..values.len())
        .filter(|&i| !values[i].is_nan())
        .max_by(|&i, &j| values[i].total_cmp(&values[j]))
    else {
        return Ok(None);
    };
    let (mut g, mut a1) = (grid.value(i), values[i]);
    if i > 0 && i + 1 < values.len() {
        let (l, m, r) = (values[i - 1], values[i], values[i + 1]);
        let curv = l - 2.0 * m + r;
        if curv < 0.0 {
            // the vertex, within half a grid step of the best point
            let t = (0.5 * (l - r) / curv).clamp(-0.5, 0.5);
            g += t * (grid.value(i + 1) - grid.value(i - 1)) / 2.0;
            a1 = m - 0.25 * (l - r) * t;
        }
    }
    Ok(Some((
        a1,
        g * rpm_per_gamma,
        solver.kind().name().to_string(),
    )))
}

fn row_json(r: &Tracked, spec: &RunUpSpec) -> serde_json::Value {
    let orders: Vec<serde_json::Value> = spec
        .excitation
        .as_slice()
        .iter()
        .zip(&r.orders)
        .map(|(o, [a1, a2])| json!({"order": o.order, "a1": a1, "a2": a2}))
        .collect();
    json!({
        "time_s": r.time, "rpm": r.rpm, "gamma": r.gamma, "a1": r.a1, "a2": r.a2,
        "a1_half_peak_to_peak": r.a1_half_peak_to_peak,
        "a2_half_peak_to_peak": r.a2_half_peak_to_peak,
        "orders": orders,
    })
}

const CSV_HEADER: &str = "time_s,rpm,gamma,a1,a2,a1_half_peak_to_peak,a2_half_peak_to_peak";

fn summary_json(s: &RunUpSummary, steady: &Option<(f64, f64, String)>) -> serde_json::Value {
    let peak = s
        .peak
        .map(|p| json!({"a1": p.a1, "rpm": p.rpm, "time_s": p.time}));
    let steady_v = steady
        .as_ref()
        .map(|(a1, rpm, solver)| json!({"a1": a1, "rpm": rpm, "solver": solver}));
    let (ratio, delay) = match (s.peak, steady) {
        (Some(p), Some((a1, rpm, _))) => (Some(p.a1 / a1), Some(p.rpm - rpm)),
        _ => (None, None),
    };
    json!({
        "rows": s.rows, "peak": peak, "steady_peak": steady_v,
        "peak_over_steady": ratio, "peak_shift_rpm": delay,
        "settle_revolutions": s.settle_revs, "settled": s.settled,
        "steps": s.steps, "events": s.events, "why": s.stopped,
    })
}

pub fn run(args: &RunUpArgs) -> Result<(), CliError> {
    let picture = args.format == "png";
    if picture && args.out.is_none() {
        return Err(CliError::Input("--format png needs --out FILE".into()));
    }
    let format = match picture {
        true => Format::Json,
        false => Format::parse(&args.format)?,
    };
    let start = match args.start.as_str() {
        "settled" => RunStart::Settled,
        "rest" => RunStart::Rest,
        s => {
            return Err(CliError::Input(format!(
                "--start {s}: allowed are settled and rest"
            )));
        }
    };
    let mut params = args.params.single()?;
    let profile = args
        .profile
        .as_deref()
        .map(runup::SpeedProfile::parse)
        .transpose()?;
    let engine = args.engine.as_deref().map(read_engine).transpose()?;
    let order = match (&engine, args.order) {
        (_, Some(n)) => n,
        (Some(file), None) => file.order.first().map_or(0.0, |o| o.order),
        (None, None) => return Err(CliError::Input("--order N is needed".into())),
    };
    let mut spec = match (profile, args.from, args.to, args.rate) {
        (Some(p), ..) => RunUpSpec::along(p, order),
        (None, Some(from), Some(to), Some(rate)) if args.coast_down => {
            RunUpSpec::new(to, from, rate, order)
        }
        (None, Some(from), Some(to), Some(rate)) => RunUpSpec::new(from, to, rate, order),
        _ => {
            return Err(CliError::Input(
                "give --from, --to and --rate, or --profile".into(),
            ));
        }
    };
    if let Some(file) = &engine {
        let (orders, m0) = file
            .orders(order)
            .map_err(|e| CliError::Input(format!("--engine: {e}")))?;
        params = params.with(crate::model::Key::M0, m0)?;
        spec = spec.with_excitation(orders);
    }
    spec.start = start;
    if let Some(w) = args.window {
        spec.window_revs = w;
    }
    spec.rows_per_rev = args.rows_per_rev;
    if let Some(n) = args.samples_per_rev {
        spec.samples_per_rev = n;
    }
    spec.max_steps = args.max_steps;
    spec.validate()?;
    let trace = match &args.trace {
        Some(_) if picture => {
            return Err(CliError::Input(
                "--trace writes the time signal beside the rows (json or csv), not with --format png"
                    .into(),
            ));
        }
        Some(path) => Some(Trace::open(path, &spec)?),
        None => None,
    };
    let trace = std::cell::RefCell::new(trace);
    if picture {
        return order_map(args, &params, &spec);
    }
    // the steady state first: it refuses what the model refuses, before the run's work
    let steady = steady_peak(&params, &spec)?;
    let mut out = Output::open(args.out.as_deref())?;
    let mut written: Result<(), CliError> = Ok(());
    match format {
        Format::Json => {
            let head = json!({
                "params": params,
                "run": {"from_rpm": spec.from_rpm, "to_rpm": spec.to_rpm,
                        "rate_rpm_per_s": spec.rate, "order": spec.order,
                        "start": args.start, "window_revolutions": spec.window_revs,
                        "samples_per_revolution": spec.samples_per_rev,
                        "rows_per_revolution": spec.rows_per_rev,
                        "profile": spec.profile.map(|p| p.points().iter()
                            .map(|&(t, n)| json!({"time_s": t, "rpm": n}))
                            .collect::<Vec<_>>()),
                        "engine": engine.as_ref().map(|f| json!({
                            "title": f.title, "origin": f.origin,
                            "orders": spec.excitation.as_slice().iter().map(|o| json!({
                                "order": o.order, "amplitude_over_m0": o.amplitude,
                                "phase": o.phase})).collect::<Vec<_>>()})),
                        "seconds": spec.seconds(), "revolutions": spec.revolutions()},
            });
            let head = serde_json::to_string(&head).map_err(|e| CliError::Run(e.to_string()))?;
            // the head's closing brace opens the rows instead
            write!(out, "{},\"rows\":[", &head[..head.len() - 1]).map_err(CliError::from_write)?;
        }
        Format::Csv => {
            // several orders: a column pair each after the documented ones
            let mut header = CSV_HEADER.to_string();
            if spec.excitation.as_slice().len() > 1 {
                for o in spec.excitation.as_slice() {
                    let n = short(o.order);
                    header += &format!(",order_{n}_a1,order_{n}_a2");
                }
            }
            writeln!(out, "{header}").map_err(CliError::from_write)?
        }
    }
    let several = spec.excitation.as_slice().len() > 1;
    let mut rows = 0usize;
    // a long run (a large --max-steps, a slow ramp) shows how far it is, as map does
    let progress = super::study_args::Progress::new("runup");
    let expected = expected_rows(&spec);
    let cancel = Control::default();
    let summary = runup::run_up_traced(
        &params,
        &spec,
        &cancel,
        |r| {
            let line = match format {
                Format::Json => format!(
                    "{}\n{}",
                    if rows > 0 { "," } else { "" },
                    row_json(r, &spec)
                ),
                Format::Csv => {
                    let mut line = format!(
                        "{},{},{},{},{},{},{}",
                        r.time,
                        r.rpm,
                        r.gamma,
                        r.a1,
                        r.a2,
                        r.a1_half_peak_to_peak,
                        r.a2_half_peak_to_peak
                    );
                    if several {
                        for [a1, a2] in &r.orders[..spec.excitation.as_slice().len()] {
                            line += &format!(",{a1},{a2}");
                        }
                    }
                    line + "\n"
                }
            };
            rows += 1;
            progress.update(rows.min(expected), expected);
            // a trace that cannot be written stops the run
            if trace.borrow().as_ref().is_some_and(|t| t.failed.is_some()) {
                return ControlFlow::Break(());
            }
            out.stream(&line, &mut written)
        },
        |s| {
            if let Some(t) = trace.borrow_mut().as_mut() {
                t.write(s);
            }
        },
    )?;
    progress.finish();
    written?;
    if let Some(t) = trace.into_inner() {
        t.commit()?;
    }
    let mut s = summary_json(&summary, &steady);
    if args.alone {
        // the same run, samples and windows, the reported order alone: only its peak is kept
        let single = RunUpSpec {
            excitation: runup::Orders::single(spec.order),
            ..spec
        };
        let alone = runup::run_up(&params, &single, &cancel, |_| ControlFlow::Continue(()))?;
        let ratio = match (summary.peak, alone.peak) {
            (Some(a), Some(b)) => Some(a.a1 / b.a1),
            _ => None,
        };
        s["alone"] = json!({
            "peak": alone.peak.map(|p| json!({"a1": p.a1, "rpm": p.rpm, "time_s": p.time})),
            "peak_over_alone": ratio,
            "why": alone.stopped,
        });
    }
    match format {
        Format::Json => writeln!(out, "],\"summary\":{s}}}").map_err(CliError::from_write)?,
        Format::Csv => eprintln!("runup: {s}"),
    }
    out.finish()
}

/// `--trace`: the time signal's CSV, written as the run goes and committed at its end (a run
/// that fails leaves no file).
struct Trace {
    file: std::io::BufWriter<crate::io::files::AtomicFile>,
    path: std::path::PathBuf,
    failed: Option<std::io::Error>,
}

impl Trace {
    fn open(path: &std::path::Path, spec: &RunUpSpec) -> Result<Trace, CliError> {
        let samples = spec.revolutions() * spec.samples_per_rev as f64;
        if samples > TRACE_LIMIT {
            return Err(CliError::Input(format!(
                "--trace: the run takes about {} samples ({} revolutions × {} a revolution), \
                 more than {}: lower --samples-per-rev or shorten the run",
                crate::format::approx(samples),
                crate::format::approx(spec.revolutions()),
                spec.samples_per_rev,
                crate::format::approx(TRACE_LIMIT)
            )));
        }
        let refused = |e: String| CliError::Input(format!("--trace {}: {e}", path.display()));
        let file =
            crate::io::files::AtomicFile::create(path).map_err(|e| refused(e.to_string()))?;
        let mut t = Trace {
            file: std::io::BufWriter::new(file),
            path: path.to_path_buf(),
            failed: None,
        };
        t.line(format_args!("time_s,rpm,phi1_over_phist,phi2_over_phist"));
        Ok(t)
    }

    fn line(&mut self, args: std::fmt::Arguments) {
        if self.failed.is_none()
            && let Err(e) = writeln!(self.file, "{args}")
        {
            self.failed = Some(e);
        }
    }

    fn write(&mut self, s: &runup::TraceSample) {
        self.line(format_args!("{},{},{},{}", s.time, s.rpm, s.phi1, s.phi2));
    }

    fn commit(self) -> Result<(), CliError> {
        let refused = |e: String| CliError::Run(format!("--trace {}: {e}", self.path.display()));
        if let Some(e) = self.failed {
            return Err(refused(e.to_string()));
        }
        let file = self.file.into_inner().map_err(|e| refused(e.to_string()))?;
        file.commit().map_err(|e| refused(e.to_string()))
    }
}

/// About how many rows a run tracks, for its progress.
fn expected_rows(spec: &RunUpSpec) -> usize {
    ((spec.revolutions() - spec.window_revs as f64) * spec.rows_per_rev as f64).max(1.0) as usize
}

/// Rows an order map keeps at most: every k-th of a longer run (and the last), many times the
/// picture's columns, so a run of 10⁶ revolutions at 64 rows each stays a few MB.
const MAP_ROWS: usize = 20_000;

/// `--format png`: the run's order map.
fn order_map(args: &RunUpArgs, params: &DamperParams, spec: &RunUpSpec) -> Result<(), CliError> {
    let orders: Vec<f64> = spec.excitation.as_slice().iter().map(|o| o.order).collect();
    if orders.len() < 2 {
        return Err(CliError::Input(
            "--format png draws the order map: it needs --engine FILE with two or more orders"
                .into(),
        ));
    }
    let gpu = super::map_png::prepare_picture(
        (args.width, args.height),
        "an order map",
        "the order map",
    )?;
    let progress = super::study_args::Progress::new("runup");
    let expected = expected_rows(spec);
    let stride = expected.div_ceil(MAP_ROWS).max(1);
    let mut rows: Vec<(f64, Vec<f64>)> = Vec::new();
    let (mut seen, mut last) = (0usize, None);
    let cancel = Control::default();
    let summary = runup::run_up(params, spec, &cancel, |r| {
        let row = (
            r.rpm,
            r.orders[..orders.len()].iter().map(|o| o[0]).collect(),
        );
        if seen % stride == 0 {
            rows.push(row);
        } else {
            last = Some(row);
        }
        seen += 1;
        progress.update(seen.min(expected), expected);
        ControlFlow::Continue(())
    })?;
    rows.extend(last.filter(|_| (seen - 1) % stride != 0));
    progress.finish();
    if rows.len() < 2 {
        return Err(CliError::Run(format!(
            "the run tracked {} rows: nothing to draw{}",
            rows.len(),
            summary.stopped.map_or(String::new(), |w| format!(" ({w})"))
        )));
    }
    let title = format!(
        "Order map: {} {} to {} rpm at {} rpm/s",
        if spec.from_rpm < spec.to_rpm {
            "run-up"
        } else {
            "coast-down"
        },
        short(spec.from_rpm),
        short(spec.to_rpm),
        short(spec.rate),
    );
    let m = super::runup_png::OrderMap {
        rows: &rows,
        orders: &orders,
        title,
    };
    let out = args.out.as_deref().expect("checked above");
    super::runup_png::write(&gpu, &m, (args.width, args.height), args.dark, out)
}
