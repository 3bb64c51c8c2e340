//! The files of design studies: a map's JSON and CSV, a shard's partial file and reading it back
//! for `merge`, and the optimum's JSON and CSV. The JSON shapes are a contract for scripts:
//! extend, never break.
//!
//! A map: `{"x": {"key", "symbol", "unit", "min", "max", "n", "log", "values"}, "y": {…},
//! "objective": {"name", "unit", "direction", "meaning"}, "band": {"min", "max"} | {"at"},
//! "subject_to": ["peak-heat-discs<=40", …], "solver", "params", "values": [[…]], "gamma": [[…]], "flags": [[…]], "flag_bits",
//! "best", "best_clean", "reasons"}` with `values[j][i]` the cell at x\[i\], y\[j\] (`null` where
//! there is no answer). A shard's file has the same header, `"shard": {"k", "n"}`, `"version"`
//! (the program's), `"definition"` (a digest of the header: equal for the parts of one map),
//! `"command"` (the `map` arguments that make it, less `--shard`, `--out` and `--resume`) and
//! `"cells": [[index, value, gamma, flags], …]` (its cells only, all of them or a
//! checkpoint's; multi-harmonic maps add each cell's error estimate as a fifth element) instead
//! of the grids, and `"digest"`: FNV-1a (64 bits, hex) of the file's JSON without it, which
//! `merge` checks, so that a part edited by hand or damaged is refused by name (a check against
//! accidents, not a signature).
//!
//! A map's JSON also carries `"error_estimate": [[…]]` (multi-harmonic maps only), and `best`
//! is `{"x", "y", "value", "gamma", "flags", "i", "j"}`. CSV: one row per cell,
//! `X,Y,OBJECTIVE,gamma,flags`. PNG: the map drawn offscreen by our wgpu pipeline
//! (`shaders/map.wgsl`: colour map viridis, log where the values span more than a factor 20,
//! contours, colour bar, ticks, the best cell ringed), labels by egui; it hatches flagged cells.
//!
//! The optimum: `{"key", "unit", "range", "objective", "band", "subject_to", "solver", "params",
//! "best": [{"value", "objective", "gamma", "flags", "at_bound", "on_limit", "limits", "why"}],
//! "scan": [[key, objective], …], "scan_flags"}`, every local optimum best first. `at_bound`
//! says the optimum is an end of the range (the objective still improves beyond it), `on_limit`
//! the limit whose edge holds it (`null` for neither); `limits` is each limit's `{"limit",
//! "value", "gamma", "holds"}` there; each optimum also has `error_estimate` (the solver's,
//! model docs §13). A file from before limits has no `subject_to`: it had none.
//!
//! # Design studies
//!
//! Which pressure (friction torque, oil, ring) should the damper get? `objectives`, `map` and
//! `optimize` answer with numbers (`src/study/objective.rs`, `map.rs`, `optimize.rs`; the same
//! code drives the explorer's Design view).
//!
//! - Objectives (`damper-explorer objectives` lists them with unit, direction and meaning):
//!   `peak-a1`, `peak-a2` (largest amplitude in the band), `peak-torque-ratio` (largest loop
//!   torque over Ms), `peak-heat-discs`, `peak-heat-oil` (W), `work-discs` (largest friction work
//!   per cycle, J), `gamma-peak-a1` (where a1 peaks), `solutions` (the most coexisting steady
//!   states: a jump region). Each is the largest over every coexisting steady state, over a band
//!   `--band GA:GB` (default: the sweep's 0.05:5) or at one `--at G`, by the solver chosen.
//! - How a peak is found: a log-spaced scan of the band (48 points, both ends), Brent's method on
//!   its three best local maxima, and, with the closed form, jump regions and isolas located from
//!   the quartic's turning points even where they are narrower than the scan's spacing. The best
//!   point is confirmed by the solver's own `solve_at` (for the closed form: its roots checked in
//!   the four steady-state equations, with the slow flow's stability). On the bench's 256 × 256
//!   map every cell's peak is at least the maximum of a dense 2000-point scan of the band and
//!   within 1.6·10⁻⁴ of it; where it is above by more than 10⁻⁴ (801 cells, sharp peaks at low p)
//!   the dense scan's spacing misses the top, and a second dense scan around its best point
//!   agrees with ours to 10⁻⁸ (`tests/design.rs`; the whole map is an `--ignored` test).
//! - With multi-harmonic balance the band is traced once and each peak is followed along its
//!   branch, and a map cell or `optimize` point starts from its neighbour's peaks
//!   (`src/model/mhb/extremum.rs` says how); every tested cell is within 0.5 % of a dense
//!   multi-harmonic sweep of its band (`tests/design_mhb.rs`).
//! - Flags: a cell is never hidden; its `flags` (bits, named in `flag_bits`) say why it may not
//!   be what it seems: `no-answer` (no steady state, the first reasons are in `reasons`),
//!   `partial` (some γ of the band has none), `gross-slip` (the microslip law past its validity:
//!   the loop torque exceeds Ms at the answer), `jump` (coexisting steady states in the band),
//!   `unstable` (the answer's state is unstable), `stability-unknown` (whether it is cannot be
//!   told), `infeasible` (it breaks a limit), `simulated` (bit 128: where the band's best lies
//!   the cap's stick–slip needs more harmonics than allowed, and the value is the simulation's
//!   there; `model::mhb::extremum`). `best` is the best cell in the objective's direction among
//!   the feasible ones, `best_clean` the best without a doubtful flag (any but `infeasible` and
//!   `simulated`).
//! - Limits (`--subject-to NAME<=VALUE`, also `<`, `>=`, `>`, repeatable up to 4, and
//!   `no-gross-slip` for `peak-torque-ratio<1`): other figures over the same band by the same
//!   solver that a design must keep within bounds, e.g. the lowest peak a1 with
//!   `peak-heat-discs<=40`. Each limit costs one more figure per cell (its own band search);
//!   cells that break one are flagged `infeasible` and shaded in the PNG, never chosen as best;
//!   `optimize` finds an optimum on a limit's edge by bisection to 10⁻⁶ in the key and says so
//!   (`on_limit`), and where no scan point meets the limits it says which and how close the
//!   scan came (exit 1, as for a range without any answer). `--gpu` refuses limits.
//! - Maps over any two keys (linear or log axes, up to 512 × 512) run on every core, a coarse
//!   16 × 16 pass first, then halving the stride (every cell computed once), cancellable, with a
//!   progress line on a terminal. Each cell equals the objective computed alone for its parameter
//!   set, bit for bit, except with multi-harmonic balance over a band, where cells start from
//!   their neighbours' peaks and agree with the cell computed alone to within its error estimate.
//!   Keys that enter the model only as a product are refused with the reason: μ and p (the model
//!   sees μp only), so a map over both would repeat one curve along every line μp = const.
//! - `map --gpu` runs the closed form's band scan as a compute shader (`src/study/gpu_map.rs`,
//!   `shaders/map_closed_form.wgsl`, f32): the same log-spaced scan, the quartic's largest root,
//!   golden section on the three best maxima and the search for jump regions. The CPU polishes
//!   each answer by Brent's method in f64 within 3·10⁻³ of the GPU's γ, checks the GPU's figure
//!   against its own (cells that disagree beyond 10⁻⁴ are recomputed on the CPU) and confirms it
//!   with the solver, as above; cells with a jump region, two maxima too close to tell apart in
//!   f32, a non-finite figure or a refused root are computed on the CPU from scratch. It covers
//!   `peak-a1`, `peak-a2`, `peak-torque-ratio`, `peak-heat-discs`, `work-discs` and
//!   `gamma-peak-a1` over a band; anything else is refused before any work. Its cells agree with
//!   the CPU map to about 10⁻¹³ (the γ of a peak to 10⁻⁷: a top is flat), not bit for bit, so the
//!   CPU map stays the default and the reference. On the project's 2-core machine (llvmpipe, on
//!   the same two cores) it is about 1.4 times faster.
//! - Optimize scans the range (41 points, log where it spans more than a decade), refines every
//!   local optimum by Brent's method to 10⁻⁶ relative in the key, and reports them all, best
//!   first (the JSON above).
//!
//! # What the paper's model can and cannot say
//!
//! - With the microslip law the answer is nearly self-similar in p: over p ∈ [10⁴, 2·10⁶] (band
//!   0.05:10, the first harmonic) peak a1 × p varies by 0.24 % and γ_peak/√p by 0.04 %. So that
//!   law has no optimal pressure: more pressure always means less slip, and `optimize --over
//!   p=1e4:2e6 --objective peak-a1 --band 0.05:10` ends at the upper bound (`at_bound:
//!   "upper"`). Only the oil term breaks the scaling. Most of such a map is also flagged
//!   `gross-slip`: with the paper's data the loop torque exceeds Ms near resonance, where the law
//!   does not hold.
//! - With the gross-slip cap the friction work per cycle has a maximum in p: at γ = 0.3 (paper's
//!   data, `optimize --over p=1e4:1e6 --objective work-discs --at 0.3 --backbone capped`) it
//!   rises to 1.4724·10⁻³ J at p = 5.021·10⁴ N/m² (error estimate 1.6 %) and collapses once the
//!   discs leave gross slip. The simulation (a dense p scan refined by golden section) peaks at
//!   p ≈ 5.01·10⁴ with 1.472·10⁻³ J, and at p = 5.021·10⁴ gives a1 = 1.6414 against the
//!   balance's 1.6424. The first harmonic (`--solver hb`) puts the optimum at p = 5.888·10⁴ with
//!   1.746·10⁻³ J, where the simulation gives 1.357·10⁻³ J: 17 % too much pressure, 29 % too
//!   much work promised.
//! - With the jump-region data of model docs §12 (I3 = 1 kg m², C = 1000 N m s) the closed form
//!   also has a narrow isola near γ = 0.11, with a1 ≈ 2·10⁴ (far past gross slip): `solutions`
//!   counts it and every figure over a band containing it is flagged `jump`.
//!
//! # Shards
//!
//! A map is computed in tiles (`src/study/map.rs`): one cell each for the closed form and the
//! first harmonic, a segment of up to 8 cells of a column where multi-harmonic peaks are
//! followed from cell to cell (shorter where the map would have fewer than 256 tiles).
//! `map … --shard K/N` (N ≤ 4096 and at most the map's tiles) computes the tiles (i, s),
//! segment s of column i, with (i + s·q) mod N = K − 1, q prime to N: a row of tiles goes round
//! the shards and so do a column's, so a cost concentrated in a few columns (the pressure where
//! the discs stop slipping) is shared evenly while N is at most a column's tiles. It writes the
//! partial file above, and with `--out` rewrites it atomically every 5 s (`--checkpoint-every`)
//! with the tiles done;
//! `--resume` keeps those and computes the rest, so a task stopped by a time limit loses seconds.
//! Tiles start afresh, so `merge` joins the parts in any order into exactly the file the
//! unsharded `map` writes, bit for bit with every solver, or any of its formats. It refuses with
//! exit 2 a missing shard, a shard given twice, an unfinished part, parts of different maps
//! (naming the field that differs) and of different program versions (unless
//! `--allow-versions`). `merge --check` writes nothing: it says what is there and what is
//! missing, as an `sbatch --array=` list and a GNU parallel line. `cluster-script` prints the
//! Slurm and GNU parallel scripts. Each task uses the cores it is given (rayon's pool;
//! `RAYON_NUM_THREADS` caps it).
//!
//! A 512 × 512 harmonic-balance map over the band takes about 2 ms a cell on one core: some 9 CPU
//! minutes. A multi-harmonic one (the default) takes about 0.15 s a cell on the bench's 32 × 32
//! map; the README gives the cost of a cluster run and how to choose N and the time limit.

use serde_json::{Map, Value, json};

use crate::io::part::{Part, check_digest, digest, seal};
use crate::io::report::csv_field;
use crate::model::grid::Solver;
use crate::model::mhb::MhbSettings;
use crate::model::solver::SolverSpec;
use crate::model::{DamperParams, Key};
use crate::study::limits::Limits;
use crate::study::map::{Cell, MapAxis, MapResult, MapSpec, Shard};
use crate::study::objective::{Band, Evaluation, Flags, Objective, Study};
use crate::study::optimize::Optimization;

fn axis_json(a: &MapAxis) -> Value {
    let info = a.key.info();
    json!({
        "key": info.name, "symbol": info.symbol, "unit": info.unit,
        "min": a.min, "max": a.max, "n": a.n, "log": a.log, "values": a.values(),
    })
}

pub(crate) fn objective_json(o: Objective) -> Value {
    let i = o.info();
    json!({"name": i.name, "unit": i.unit, "direction": i.direction.name(), "meaning": i.meaning})
}

pub(crate) fn band_json(b: &Band) -> Value {
    match *b {
        Band::Range { min, max } => json!({"min": min, "max": max}),
        Band::At(g) => json!({"at": g}),
    }
}

/// The solver a study uses for `base` (the default resolved, so a file says what ran).
pub(crate) fn solver_name(study: &Study, base: &DamperParams) -> &'static str {
    study.solver.resolve(base).name()
}

/// The multi-harmonic solver's settings, so that shards of other settings do not merge.
pub(crate) fn mhb_json(s: &MhbSettings) -> Value {
    json!({"harmonics": s.harmonics, "tol": s.tol, "max_harmonics": s.max_harmonics})
}

pub(crate) fn flag_bits() -> Value {
    let mut m = Map::new();
    for (f, name, _) in Flags::ALL {
        m.insert(name.into(), json!(f.0));
    }
    Value::Object(m)
}

fn header(spec: &MapSpec) -> Map<String, Value> {
    let mut m = Map::new();
    m.insert("x".into(), axis_json(&spec.x));
    m.insert("y".into(), axis_json(&spec.y));
    m.insert("objective".into(), objective_json(spec.study.objective));
    m.insert("band".into(), band_json(&spec.study.band));
    m.insert("subject_to".into(), json!(spec.study.limits.texts()));
    m.insert("solver".into(), json!(solver_name(&spec.study, &spec.base)));
    if spec.study.solver.resolve(&spec.base) == Solver::MultiHarmonic {
        m.insert("mhb".into(), mhb_json(&spec.study.solver.mhb));
    }
    m.insert("params".into(), json!(spec.base));
    m.insert("flag_bits".into(), flag_bits());
    m
}

/// Whether a map's cells carry an error estimate: multi-harmonic balance's.
fn estimates(spec: &MapSpec) -> bool {
    spec.study.solver.resolve(&spec.base) == Solver::MultiHarmonic
}

fn best_json(r: &MapResult, clean: bool) -> Value {
    match r.best(clean) {
        Some((k, c)) => {
            let (i, j) = r.spec.position(k);
            let mut b = json!({
                "x": r.spec.x.value(i), "y": r.spec.y.value(j), "value": c.value,
                "gamma": c.gamma, "flags": c.flags.names(), "i": i, "j": j,
            });
            if estimates(&r.spec) {
                b["error_estimate"] = json!(c.error_estimate);
            }
            b
        }
        None => Value::Null,
    }
}

/// The largest part file read: a shard of the largest map (512 × 512 cells of about 80 bytes
/// each) fits several times over.
pub const PART_LIMIT: u64 = 64 << 20;

/// A map as JSON: the whole map, or a shard's partial file.
pub fn map_json(r: &MapResult) -> String {
    part_json(r, &[])
}

/// [`map_json`]; a shard's part also names the `map` command that makes it (its arguments
/// but the shard, the output and `--resume`), so that `merge --check` can say how to make
/// the missing ones.
pub fn part_json(r: &MapResult, command: &[String]) -> String {
    let spec = &r.spec;
    let mut m = header(spec);
    if r.shard.is_whole() {
        let (nx, ny) = (spec.x.n, spec.y.n);
        let grid = |f: &dyn Fn(&Cell) -> Value| -> Value {
            (0..ny)
                .map(|j| {
                    (0..nx)
                        .map(|i| r.cell(i, j).map_or(Value::Null, f))
                        .collect::<Vec<_>>()
                })
                .collect::<Vec<_>>()
                .into()
        };
        m.insert("values".into(), grid(&|c| json!(c.value)));
        m.insert("gamma".into(), grid(&|c| json!(c.gamma)));
        m.insert("flags".into(), grid(&|c| json!(c.flags.0)));
        if estimates(spec) {
            m.insert("error_estimate".into(), grid(&|c| json!(c.error_estimate)));
        }
        m.insert("best".into(), best_json(r, false));
        m.insert("best_clean".into(), best_json(r, true));
    } else {
        m.insert("shard".into(), json!({"k": r.shard.k, "n": r.shard.n}));
        m.insert("version".into(), json!(env!("CARGO_PKG_VERSION")));
        m.insert(
            "definition".into(),
            json!(digest(&Value::Object(header(spec)))),
        );
        m.insert("command".into(), json!(command));
        let cells: Vec<Value> = r
            .cells
            .iter()
            .enumerate()
            .filter_map(|(k, c)| {
                c.map(|c| match estimates(spec) {
                    true => json!([k, c.value, c.gamma, c.flags.0, c.error_estimate]),
                    false => json!([k, c.value, c.gamma, c.flags.0]),
                })
            })
            .collect();
        m.insert("cells".into(), cells.into());
    }
    let reasons: Vec<Value> = r
        .reasons
        .iter()
        .map(|(k, why)| {
            let (i, j) = spec.position(*k);
            json!({"i": i, "j": j, "x": spec.x.value(i), "y": spec.y.value(j), "why": why})
        })
        .collect();
    m.insert("reasons".into(), reasons.into());
    if !r.shard.is_whole() {
        seal(&mut m);
    }
    let mut s = Value::Object(m).to_string();
    s.push('\n');
    s
}

/// A whole map as CSV: one row per cell, `x`, `y`, the value, γ and the flags' names.
pub fn map_csv(r: &MapResult) -> String {
    let spec = &r.spec;
    let mut out = format!(
        "{},{},{},gamma,flags\n",
        spec.x.key.name(),
        spec.y.key.name(),
        spec.study.objective.name()
    );
    let opt = |v: Option<f64>| v.map(|v| v.to_string()).unwrap_or_default();
    for j in 0..spec.y.n {
        for i in 0..spec.x.n {
            let Some(c) = r.cell(i, j) else { continue };
            out.push_str(&format!(
                "{},{},{},{},{}\n",
                spec.x.value(i),
                spec.y.value(j),
                opt(c.value),
                opt(c.gamma),
                csv_field(&c.flags.names().join("|"))
            ));
        }
    }
    out
}

/// A map's part as read back.
pub type MapPart = Part<MapResult>;

/// Reads a shard's part written by [`part_json`]: refuses a whole map, a part without a
/// version (from before parts were cut into tiles) and one whose digest does not match.
pub fn read_part(text: &str) -> Result<MapPart, String> {
    let mut v: Value = serde_json::from_str(text).map_err(|e| format!("not JSON: {e}"))?;
    if v.get("shard").is_none() {
        return Err("it is a whole map, not a shard of one".into());
    }
    let version = v["version"]
        .as_str()
        .ok_or(
            "it was written by damper-explorer before 0.2.0, whose shards hold other cells: \
             compute it again",
        )?
        .to_string();
    let map = read_map(&v.to_string())?;
    let keys: Vec<String> = header(&map.spec).keys().cloned().collect();
    Part::take(map, version, &mut v, keys)
}

/// Reads a map file written by [`map_json`] (whole, or a shard's).
pub fn read_map(text: &str) -> Result<MapResult, String> {
    let mut v: Value = serde_json::from_str(text).map_err(|e| format!("not JSON: {e}"))?;
    // the shard's count first: it is capped before anything is allocated from it
    let shard = match v.get("shard") {
        None => Shard::WHOLE,
        Some(s) => Shard::new(uint(&s["k"], "shard.k")?, uint(&s["n"], "shard.n")?)
            .map_err(|e| e.to_string())?,
    };
    if v.get("shard").is_some() {
        check_digest(
            &mut v,
            "a shard's part has no digest (written by an older damper-explorer?): compute it again",
        )?;
    }
    let spec = spec_of(&v)?;
    let mut r = MapResult::empty(spec, shard);
    let n = spec.cells();
    if shard.is_whole() {
        for name in ["values", "gamma", "flags"] {
            let rows = v[name]
                .as_array()
                .filter(|rows| rows.len() == spec.y.n)
                .ok_or(format!("'{name}' is not {} rows", spec.y.n))?;
            if rows
                .iter()
                .any(|row| row.as_array().is_none_or(|r| r.len() != spec.x.n))
            {
                return Err(format!("a row of '{name}' has not {} cells", spec.x.n));
            }
        }
        for k in 0..n {
            let (i, j) = spec.position(k);
            let flags = &v["flags"][j][i];
            if flags.is_null() {
                continue;
            }
            r.cells[k] = Some(Cell {
                value: opt_f64(&v["values"][j][i], "values")?,
                gamma: opt_f64(&v["gamma"][j][i], "gamma")?,
                flags: Flags(u8::try_from(uint(flags, "flags")?).map_err(|_| "bad flags")?),
                error_estimate: opt_f64(&v["error_estimate"][j][i], "error_estimate")?,
            });
        }
    } else {
        let cells = v["cells"].as_array().ok_or("'cells' is missing")?;
        for c in cells {
            let a = c
                .as_array()
                .filter(|a| a.len() == 4 || a.len() == 5)
                .ok_or("a cell is not [index, value, gamma, flags] or [index, value, gamma, flags, error estimate]")?;
            let k = uint(&a[0], "cell index")?;
            if k >= n {
                return Err(format!(
                    "cell index {k} is outside the {n} cells of the map"
                ));
            }
            if r.cells[k].is_some() {
                return Err(format!("cell {k} appears twice"));
            }
            r.cells[k] = Some(Cell {
                value: opt_f64(&a[1], "value")?,
                gamma: opt_f64(&a[2], "gamma")?,
                flags: Flags(u8::try_from(uint(&a[3], "flags")?).map_err(|_| "bad flags")?),
                error_estimate: match a.get(4) {
                    Some(e) => opt_f64(e, "error estimate")?,
                    None => None,
                },
            });
        }
    }
    if let Some(reasons) = v["reasons"].as_array() {
        for why in reasons {
            let (i, j) = (uint(&why["i"], "reason i")?, uint(&why["j"], "reason j")?);
            let text = why["why"].as_str().ok_or("a reason has no text")?;
            if i >= spec.x.n || j >= spec.y.n {
                return Err(format!("reason for cell ({i}, {j}) outside the map"));
            }
            r.reasons.push((j * spec.x.n + i, text.to_string()));
        }
    }
    Ok(r)
}

pub(crate) fn uint(v: &Value, what: &str) -> Result<usize, String> {
    v.as_u64()
        .and_then(|u| usize::try_from(u).ok())
        .ok_or(format!("{what} is not a whole number"))
}

pub(crate) fn opt_f64(v: &Value, what: &str) -> Result<Option<f64>, String> {
    match v {
        Value::Null => Ok(None),
        _ => v
            .as_f64()
            .map(Some)
            .ok_or(format!("{what} holds a non-number")),
    }
}

fn axis_of(v: &Value, name: &str, base: &DamperParams) -> Result<MapAxis, String> {
    let a = &v[name];
    let key = a["key"].as_str().ok_or(format!("{name}.key is missing"))?;
    let num = |f: &str| a[f].as_f64().ok_or(format!("{name}.{f} is not a number"));
    let log = a["log"].as_bool().ok_or(format!("{name}.log is missing"))?;
    let key = Key::parse(key).map_err(|e| e.to_string())?;
    MapAxis::new(
        key,
        num("min")?,
        num("max")?,
        uint(&a["n"], &format!("{name}.n"))?,
        log,
        base,
    )
    .map_err(|e| e.to_string())
}

/// The study and base parameters a file's header names (a map's, a tolerance study's).
pub(crate) fn study_of(v: &Value) -> Result<(Study, DamperParams), String> {
    let base: DamperParams =
        serde_json::from_value(v["params"].clone()).map_err(|e| format!("params: {e}"))?;
    let objective = v["objective"]["name"]
        .as_str()
        .ok_or("objective.name is missing")?;
    let objective = Objective::parse(objective).map_err(|e| e.to_string())?;
    let band = &v["band"];
    let band = match (
        band["at"].as_f64(),
        band["min"].as_f64(),
        band["max"].as_f64(),
    ) {
        (Some(g), None, None) => Band::At(g),
        (None, Some(min), Some(max)) => Band::Range { min, max },
        _ => return Err("band is neither {min, max} nor {at}".into()),
    };
    let solver = v["solver"].as_str().ok_or("solver is missing")?;
    let mut mhb = MhbSettings::default();
    if let Some(m) = v.get("mhb") {
        mhb.harmonics = m["harmonics"].as_u64().map(|h| h as usize);
        mhb.tol = m["tol"].as_f64().ok_or("mhb.tol is missing")?;
        mhb.max_harmonics = m["max_harmonics"]
            .as_u64()
            .ok_or("mhb.max_harmonics is missing")? as usize;
        mhb.validate().map_err(|e| e.to_string())?;
    }
    let solver = SolverSpec {
        kind: Some(Solver::parse(solver).map_err(|e| e.to_string())?),
        mhb,
        ..SolverSpec::default()
    };
    // a file from before limits has none
    let limits = match v.get("subject_to") {
        None => Limits::NONE,
        Some(l) => {
            let texts = l
                .as_array()
                .and_then(|a| a.iter().map(Value::as_str).collect::<Option<Vec<_>>>())
                .ok_or("subject_to is not a list of limits")?;
            Limits::parse(&texts).map_err(|e| e.to_string())?
        }
    };
    let study = Study::new(objective, band, solver)
        .and_then(|s| s.with_limits(limits))
        .map_err(|e| e.to_string())?;
    Ok((study, base))
}

fn spec_of(v: &Value) -> Result<MapSpec, String> {
    let (study, base) = study_of(v)?;
    let x = axis_of(v, "x", &base)?;
    let y = axis_of(v, "y", &base)?;
    MapSpec::new(x, y, study, base).map_err(|e| e.to_string())
}

/// The optimum as JSON: `{"key", "unit", "range": {"min", "max", "log"}, "objective", "band",
/// "solver", "params", "best": [{"value", "objective", "gamma", "flags", "at_bound"}],
/// "scan": [[key, objective], …], "scan_flags": […]}`; `best` is every local optimum, best
/// first.
pub fn optimization_json(o: &Optimization) -> String {
    let s = &o.spec;
    let info = s.key.info();
    let best: Vec<Value> = o
        .optima
        .iter()
        .map(|op| {
            let limits: Vec<Value> = s
                .study
                .limits
                .iter()
                .zip(&op.evaluation.limits)
                .map(|(l, v)| {
                    json!({"limit": l.text(), "value": v.value, "gamma": v.gamma,
                           "holds": v.holds})
                })
                .collect();
            json!({
                "value": op.x, "objective": op.evaluation.value, "gamma": op.evaluation.gamma,
                "flags": op.evaluation.flags.names(), "at_bound": op.at_bound.map(|b| b.name()),
                "on_limit": op.on_limit.map(|l| l.text()), "limits": limits,
                "why": op.evaluation.why, "error_estimate": op.evaluation.error_estimate,
            })
        })
        .collect();
    let scan: Vec<Value> = o.scan.iter().map(|(x, e)| json!([x, e.value])).collect();
    let flags: Vec<u8> = o.scan.iter().map(|(_, e)| e.flags.0).collect();
    let v = json!({
        "key": info.name, "symbol": info.symbol, "unit": info.unit,
        "range": {"min": s.min, "max": s.max, "log": s.log},
        "objective": objective_json(s.study.objective),
        "band": band_json(&s.study.band),
        "subject_to": s.study.limits.texts(),
        "solver": solver_name(&s.study, &s.base),
        "params": s.base,
        "best": best,
        "scan": scan,
        "scan_flags": flags,
        "flag_bits": flag_bits(),
    });
    let mut text = serde_json::to_string_pretty(&v).unwrap_or_else(|_| "{}".into());
    text.push('\n');
    text
}

/// The optimum's scan as CSV: `KEY,OBJECTIVE,gamma,flags,optimum` (the optimum's rank, 1 the
/// best, on the rows of the local optima, which follow the scan), then one column per limit,
/// named as the limit is written, with its figure's value.
pub fn optimization_csv(o: &Optimization) -> String {
    let s = &o.spec;
    let limits = s.study.limits.texts();
    let mut out = format!(
        "{},{},gamma,flags,optimum",
        s.key.name(),
        s.study.objective.name()
    );
    for l in &limits {
        out.push(',');
        out.push_str(&csv_field(l));
    }
    out.push('\n');
    let opt = |v: Option<f64>| v.map(|v| v.to_string()).unwrap_or_default();
    let row = |out: &mut String, x: f64, e: &Evaluation, rank: Option<usize>| {
        out.push_str(&format!(
            "{x},{},{},{},{}",
            opt(e.value),
            opt(e.gamma),
            csv_field(&e.flags.names().join("|")),
            rank.map(|r| r.to_string()).unwrap_or_default()
        ));
        for k in 0..limits.len() {
            out.push(',');
            out.push_str(&opt(e.limits.get(k).and_then(|l| l.value)));
        }
        out.push('\n');
    };
    for (x, e) in &o.scan {
        row(&mut out, *x, e, None);
    }
    for (rank, op) in o.optima.iter().enumerate() {
        row(&mut out, op.x, &op.evaluation, Some(rank + 1));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::control::Control;
    use crate::study::map::compute;

    fn spec() -> MapSpec {
        let base = DamperParams::default();
        let x = MapAxis::new(Key::P, 1e4, 1e6, 4, true, &base).unwrap();
        let y = MapAxis::new(Key::C, 0.5, 2.0, 3, false, &base).unwrap();
        let study = Study::new(Objective::PeakA2, Band::default(), SolverSpec::default()).unwrap();
        MapSpec::new(x, y, study, base).unwrap()
    }

    #[test]
    fn maps_and_shards_read_back_as_written() {
        let s = spec();
        for shard in [Shard::WHOLE, Shard::new(2, 5).unwrap()] {
            let r = compute(&s, shard, &Control::default(), &mut |_| {}).0;
            let back = read_map(&map_json(&r)).unwrap();
            // the default solver is written as the one it resolves to
            assert_eq!(back.spec.study.solver.kind, Some(Solver::MultiHarmonic));
            assert_eq!(back.cells, r.cells);
            assert_eq!(back.shard, shard);
        }
    }

    #[test]
    fn broken_partial_files_are_refused() {
        let s = spec();
        let r = compute(
            &s,
            Shard::new(1, 2).unwrap(),
            &Control::default(),
            &mut |_| {},
        )
        .0;
        let text = map_json(&r);
        let v: Value = serde_json::from_str(&text).unwrap();
        // each with its digest made again, so that the check under test is the one that refuses
        let signed = |mut v: Value| {
            v.as_object_mut().unwrap().remove("digest");
            let d = digest(&v);
            v["digest"] = d.into();
            v.to_string()
        };
        let with_cells = |cells: Value| {
            let mut v = v.clone();
            v["cells"] = cells;
            signed(v)
        };
        let refused = |text: &str, why: &str| {
            let e = read_map(text).unwrap_err();
            assert!(e.contains(why), "{e}");
        };
        refused(
            &with_cells(json!([[0, 1.0, 0.5, 0], [0, 1.0, 0.5, 0]])),
            "twice",
        );
        refused(&with_cells(json!([[12, 1.0, 0.5, 0]])), "outside");
        refused(&with_cells(json!([[0, "x", 0.5, 0]])), "value");
        assert!(read_map("{").is_err());
        let mut other = v.clone();
        other["objective"]["name"] = json!("peak-a9");
        refused(&signed(other), "peak-a9");
        // a value edited by hand, or the digest dropped: refused, saying why
        let mut forged = v.clone();
        forged["cells"][0][1] = json!(1e-9);
        refused(&forged.to_string(), "digest");
        let mut unsigned = v.clone();
        unsigned.as_object_mut().unwrap().remove("digest");
        refused(&unsigned.to_string(), "no digest");
        assert!(read_map(&text).is_ok());
    }
}
