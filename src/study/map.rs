//! Maps: an objective over a grid of two parameters, computed progressively and in parallel,
//! cancellable, one deterministic [`Shard`] of the cells at a time if asked (merged back by
//! [`super::shards`]).
//!
//! Every cell is the objective for its parameter set: the base parameters with the two keys set
//! to the cell's values. With the closed form and first-harmonic balance it is computed alone
//! ([`MapSpec::evaluate`]). A multi-harmonic band figure is computed in tiles, segments of up
//! to [`TILE_LENGTH`] cells of a column ([`MapSpec::tile_cells`]): the middle cell traces its band,
//! each other cell starts from its neighbour's peaks ([`MapSpec::evaluate_from`]) and agrees
//! with the cell computed alone to the harmonic choice's tolerance. Tiles depend on the map
//! alone, so a cell's number is the same bit for bit in the whole map, in any shard, on any
//! number of threads and after a resume from a checkpoint ([`compute_resuming`]). The driver
//! ([`compute`]) runs on the caller's rayon pool (the model has no threads of its own: a caller
//! that wants fewer cores installs a smaller pool), coarse first: a picture of the whole map,
//! then the cells between.

use super::objective::{Evaluation, Flags, Study, Warm};
use crate::format::short;
use crate::model::ModelError;
use crate::model::params::{DamperParams, Derived, Key};
use crate::numerics::control::Control;

/// One axis of a map: a key and its values, linear or log-spaced, both ends exact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapAxis {
    pub key: Key,
    pub min: f64,
    pub max: f64,
    pub n: usize,
    pub log: bool,
}

impl MapAxis {
    /// Most points on one axis.
    pub const MAX_POINTS: usize = 512;

    /// Checks the range against the key's allowed one (on `base`) and the point count.
    pub fn new(
        key: Key,
        min: f64,
        max: f64,
        n: usize,
        log: bool,
        base: &DamperParams,
    ) -> Result<MapAxis, ModelError> {
        let name = key.name();
        if !(2..=Self::MAX_POINTS).contains(&n) {
            return Err(ModelError::Malformed(format!(
                "{name}: a map axis needs between 2 and {} points, not {n}",
                Self::MAX_POINTS
            )));
        }
        base.check_range(key, min, max)?;
        if log && min <= 0.0 {
            return Err(ModelError::Malformed(format!(
                "{name}: a log axis needs MIN > 0, not {}",
                short(min)
            )));
        }
        Ok(MapAxis {
            key,
            min,
            max,
            n,
            log,
        })
    }

    /// Parses `KEY=MIN:MAX:N`.
    pub fn parse(text: &str, log: bool, base: &DamperParams) -> Result<MapAxis, ModelError> {
        let bad = || ModelError::Malformed(format!("axis '{text}' is not KEY=MIN:MAX:N"));
        let (key, range) = text.split_once('=').ok_or_else(bad)?;
        let key = Key::parse(key.trim())?;
        let parts: Vec<&str> = range.split(':').collect();
        let [a, b, n] = parts.as_slice() else {
            return Err(bad());
        };
        let num = |s: &str| s.trim().parse::<f64>().map_err(|_| bad());
        let n: usize = n.trim().parse().map_err(|_| {
            ModelError::Malformed(format!(
                "axis '{text}': N = '{}' is not a whole number of points",
                n.trim()
            ))
        })?;
        MapAxis::new(key, num(a)?, num(b)?, n, log, base)
    }

    /// The value at index `i` (0 ≤ i < n): the ends exactly MIN and MAX.
    pub fn value(&self, i: usize) -> f64 {
        if i == 0 {
            return self.min;
        }
        if i + 1 >= self.n {
            return self.max;
        }
        let t = i as f64 / (self.n - 1) as f64;
        let v = if self.log {
            (self.min.ln() + t * (self.max.ln() - self.min.ln())).exp()
        } else {
            self.min + t * (self.max - self.min)
        };
        v.clamp(self.min, self.max)
    }

    /// The axis's ends in its key's engineering unit (the panel's), as the explorer and the
    /// pictures label it.
    pub fn ui_span(&self) -> (f64, f64) {
        let f = self.key.ui().factor;
        (self.min * f, self.max * f)
    }

    pub fn values(&self) -> Vec<f64> {
        (0..self.n).map(|i| self.value(i)).collect()
    }
}

/// Whether the model sees keys `a` and `b` only through their product on `base`: scaling one
/// up and the other down leaves every derived quantity the same, and no solver reads either key
/// but through them. With the paper's law this holds for μ and p (model docs §8).
pub fn product_pair(base: &DamperParams, a: Key, b: Key) -> bool {
    let (va, vb) = (base.get(a), base.get(b));
    if a == b || va == 0.0 || vb == 0.0 {
        return false;
    }
    let Ok(d0) = base.derived() else {
        return false;
    };
    [1.25, 0.8].iter().all(|&s| {
        let moved = base.with(a, va * s).and_then(|p| p.with(b, vb / s));
        moved
            .and_then(|p| p.derived())
            .is_ok_and(|d| same_derived(&d0, &d))
    })
}

fn same_derived(a: &Derived, b: &Derived) -> bool {
    let fields = |d: &Derived| {
        [
            d.k1, d.k2, d.beta, d.kappa1, d.nu, d.eta3, d.ms, d.phi_s, d.kappa, d.iz, d.p1, d.n,
            d.z, d.b, d.k, d.omega0, d.phi_st,
        ]
    };
    fields(a)
        .iter()
        .zip(fields(b))
        .all(|(x, y)| (x - y).abs() <= 1e-12 * x.abs().max(y.abs()))
}

/// What a map computes: an objective over two keys, the other parameters as in `base`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapSpec {
    pub x: MapAxis,
    pub y: MapAxis,
    pub study: Study,
    pub base: DamperParams,
}

impl MapSpec {
    /// Checks everything a map needs before any work: two different keys that do not enter
    /// only as a product, and a solver that can handle the parameters.
    pub fn new(
        x: MapAxis,
        y: MapAxis,
        study: Study,
        base: DamperParams,
    ) -> Result<MapSpec, ModelError> {
        if x.key == y.key {
            return Err(ModelError::Malformed(format!(
                "both map axes are {}: give two different keys",
                x.key.name()
            )));
        }
        if product_pair(&base, x.key, y.key) {
            let (a, b) = (x.key.info(), y.key.info());
            return Err(ModelError::Degenerate(format!(
                "the model sees {} and {} only through their product {}·{} (model docs §8): a \
                 map over both repeats one curve along every line {}·{} = const. Map one of \
                 them against another key, or optimise over one",
                a.symbol, b.symbol, a.symbol, b.symbol, a.symbol, b.symbol
            )));
        }
        study.check(&base)?;
        Ok(MapSpec { x, y, study, base })
    }

    pub fn cells(&self) -> usize {
        self.x.n * self.y.n
    }

    /// Cell `index` is at x[index % nx], y[index / nx].
    pub fn position(&self, index: usize) -> (usize, usize) {
        (index % self.x.n, index / self.x.n)
    }

    /// Grid point (i, j) in the keys' engineering units.
    pub fn point_ui(&self, i: usize, j: usize) -> [f64; 2] {
        [
            self.x.value(i) * self.x.key.ui().factor,
            self.y.value(j) * self.y.key.ui().factor,
        ]
    }

    /// The parameters of cell (i, j).
    pub fn params_at(&self, i: usize, j: usize) -> Result<DamperParams, ModelError> {
        self.base
            .with(self.x.key, self.x.value(i))?
            .with(self.y.key, self.y.value(j))
    }

    /// The objective at cell `index`, computed alone.
    pub fn evaluate(&self, index: usize) -> Evaluation {
        self.evaluate_from(index, None).0
    }

    /// The objective at cell `index`, starting from a nearby cell's peaks where the study
    /// follows them ([`Study::evaluate_from`]).
    pub fn evaluate_from(&self, index: usize, warm: Option<&Warm>) -> (Evaluation, Option<Warm>) {
        let (i, j) = self.position(index);
        match self.params_at(i, j) {
            Ok(p) => self.study.evaluate_from(&p, warm),
            Err(e) => (Evaluation::none(e.to_string()), None),
        }
    }

    /// How many neighbouring cells of a column make one tile: 1 where every cell is computed
    /// alone; where the study follows peaks from cell to cell the longest up to
    /// [`TILE_LENGTH`] that leaves the map [`MIN_TILES`] tiles (or 1).
    pub fn tile_length(&self) -> usize {
        if !self.study.follows(&self.base) {
            return 1;
        }
        (1..=TILE_LENGTH.min(self.y.n))
            .rev()
            .find(|&len| self.x.n * self.y.n.div_ceil(len) >= MIN_TILES)
            .unwrap_or(1)
    }

    /// Tiles a column is cut into.
    pub fn tiles_per_column(&self) -> usize {
        self.y.n.div_ceil(self.tile_length())
    }

    /// The tiles: every column cut into [`MapSpec::tiles_per_column`] segments of nearly equal
    /// length.
    pub fn tiles(&self) -> usize {
        self.tiles_per_column() * self.x.n
    }

    /// The rows [a, b) of segment `s` of a column.
    fn segment(&self, s: usize) -> (usize, usize) {
        let ts = self.tiles_per_column();
        (s * self.y.n / ts, (s + 1) * self.y.n / ts)
    }

    /// The tile that holds cell `index`: `s · nx + i` for segment s of column i (so with cells
    /// alone a tile is its cell's index).
    pub fn tile_of(&self, index: usize) -> usize {
        let (i, j) = self.position(index);
        let ts = self.tiles_per_column();
        let mut s = (j * ts / self.y.n).min(ts - 1);
        while self.segment(s).1 <= j {
            s += 1;
        }
        while self.segment(s).0 > j {
            s -= 1;
        }
        s * self.x.n + i
    }

    /// Tile `t`'s cells in the order they are computed: its middle cell afresh, then each cell
    /// above from the one before, then each below, starting from the middle one.
    pub fn tile_cells(&self, t: usize) -> Vec<usize> {
        let (i, s) = (t % self.x.n, t / self.x.n);
        let (a, b) = self.segment(s);
        let mid = a + (b - a) / 2;
        let nx = self.x.n;
        (mid..b).chain((a..mid).rev()).map(|j| j * nx + i).collect()
    }
}

impl MapSpec {
    /// Tile `t`'s cells in [`MapSpec::tile_cells`]' order, each started from the one before it
    /// (the first below the middle from the middle cell), each counted by `control`, stopping
    /// early where it is cancelled.
    pub fn compute_tile(&self, t: usize, control: &Control) -> Vec<(usize, Evaluation)> {
        let cells = self.tile_cells(t);
        let upper = cells.iter().take_while(|&&k| k >= cells[0]).count();
        let mut out = Vec::with_capacity(cells.len());
        let (mut warm, mut from_middle): (Option<Warm>, Option<Warm>) = (None, None);
        for (n, &k) in cells.iter().enumerate() {
            if control.cancelled() {
                break;
            }
            if n == upper {
                warm = from_middle.take();
            }
            let (e, w) = self.evaluate_from(k, warm.as_ref());
            control.count(1);
            if w.is_some() {
                warm = w;
            }
            if n == 0 && upper < cells.len() {
                from_middle.clone_from(&warm);
            }
            out.push((k, e));
        }
        out
    }
}

/// The most cells of a column whose peaks are followed one from the next: every tile's first
/// cell traces its band, so longer tiles cost less, and shorter ones share out more evenly.
/// Along a column because the dear cells lie where the discs pass from slip to stick, a line
/// at nearly one pressure: with p on x (the Design view's map, the README's) a peak followed
/// along that line costs half as much as one followed across it, which costs as much as one
/// traced afresh (32 × 32 p × C, capped: 141 against 271 CPU s, 335 with every cell alone).
pub const TILE_LENGTH: usize = 8;

/// The fewest tiles a map of followed peaks is cut into where it can be: enough for a cluster's
/// shards to share the dear ones out. Measured on the 16 × 16 capped p × C map (one thread a
/// shard, 2026-12-24): in tiles of 2 (128 tiles) 15 CPU s in all, the slowest of 8 shards 1.26
/// times the average and of 16 shards 2.3 times (2.1 s); as single cells (256 tiles) 34 CPU s,
/// 2.2 and 3.4 times (7.3 s: one cell's trace alone took 5.5 s). The 32 × 32 map in tiles of 8
/// instead of 4 costs 21 % less CPU.
pub const MIN_TILES: usize = 128;

/// One computed cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cell {
    pub value: Option<f64>,
    /// Where in γ the value is attained.
    pub gamma: Option<f64>,
    pub flags: Flags,
    /// The solver's relative error estimate (multi-harmonic balance).
    pub error_estimate: Option<f64>,
}

impl Cell {
    /// Whether the answer may not be what it seems ([`Flags::doubtful`]; a picture hatches
    /// these).
    pub fn doubtful(&self) -> bool {
        self.flags.doubtful()
    }

    /// Whether the design breaks a limit of the study (a picture dims these).
    pub fn infeasible(&self) -> bool {
        self.flags.contains(Flags::INFEASIBLE)
    }
}

impl From<&Evaluation> for Cell {
    fn from(e: &Evaluation) -> Cell {
        Cell {
            value: e.value,
            gamma: e.gamma,
            flags: e.flags,
            error_estimate: e.error_estimate,
        }
    }
}

/// A deterministic share of a map's tiles ([`MapSpec::tile_cells`]): shard `k` of `n`
/// (1 ≤ k ≤ n) holds tile (s, j), the s-th of row j, where (j + s·q) mod n = k − 1. The tiles
/// of one column go round the shards one by one, so a cost concentrated in a column (the
/// pressure where the discs stop slipping) is shared evenly. With q = ny mod n each column
/// starts where the one before ended, so every shard holds as many tiles as another, give or
/// take one; where n divides ny, q is a step near n/φ prime to n, which spreads a row's tiles.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub k: usize,
    pub n: usize,
}

impl Shard {
    pub const WHOLE: Shard = Shard { k: 1, n: 1 };
    /// The most shards a map is cut into: 64 tiles each of the largest map, and a merge's list
    /// of what is missing stays short.
    pub const MAX_N: usize = 4096;

    pub fn new(k: usize, n: usize) -> Result<Shard, ModelError> {
        if n == 0 || n > Shard::MAX_N {
            return Err(ModelError::Malformed(format!(
                "shard {k}/{n}: N must be between 1 and {}",
                Shard::MAX_N
            )));
        }
        if k == 0 || k > n {
            return Err(ModelError::Malformed(format!(
                "shard {k}/{n}: K must be between 1 and N"
            )));
        }
        Ok(Shard { k, n })
    }

    /// Parses `K/N`.
    pub fn parse(text: &str) -> Result<Shard, ModelError> {
        let bad = || ModelError::Malformed(format!("shard '{text}' is not K/N (e.g. 3/8)"));
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let k = k.trim().parse().map_err(|_| bad())?;
        let n = n.trim().parse().map_err(|_| bad())?;
        Shard::new(k, n)
    }

    /// Whether tile `t` of `spec` is this shard's: tile (i, s), segment s of column i, goes to
    /// (i + s·q) mod N, q prime to N (nx mod N where it is, when that is t mod N), so a row of
    /// tiles goes round the shards and so do a column's tiles.
    pub fn holds_tile(&self, spec: &MapSpec, t: usize) -> bool {
        let (i, s) = (t % spec.x.n, t / spec.x.n);
        let q = match spec.x.n % self.n {
            r if gcd(r, self.n) == 1 => r,
            _ => self.step(),
        };
        (i + s * q) % self.n == self.k - 1
    }

    /// Whether cell `index` of `spec` is this shard's.
    pub fn holds(&self, spec: &MapSpec, index: usize) -> bool {
        self.holds_tile(spec, spec.tile_of(index))
    }

    /// The shard's tiles, in index order.
    pub fn tiles(&self, spec: &MapSpec) -> Vec<usize> {
        (0..spec.tiles())
            .filter(|&t| self.holds_tile(spec, t))
            .collect()
    }

    /// A step prime to n, near n/φ: neighbouring tiles of a row go to shards far apart.
    fn step(&self) -> usize {
        let mut s = ((self.n as f64 * 0.618).round() as usize).max(1);
        while gcd(s, self.n) != 1 {
            s += 1;
        }
        s
    }

    pub fn is_whole(&self) -> bool {
        self.n == 1
    }
}

/// At most this many reasons for cells without an answer are kept (the first, in cell order).
pub const MAX_REASONS: usize = 100;

/// A map, complete or partial (one shard, or cut short by a cancel).
#[derive(Clone, Debug, PartialEq)]
pub struct MapResult {
    pub spec: MapSpec,
    pub shard: Shard,
    /// Row-major: index j·nx + i is the cell at x\[i\], y\[j\]; `None` where not computed.
    pub cells: Vec<Option<Cell>>,
    /// (cell index, why) of the first cells without an answer, ascending.
    pub reasons: Vec<(usize, String)>,
}

impl MapResult {
    pub fn empty(spec: MapSpec, shard: Shard) -> MapResult {
        MapResult {
            spec,
            shard,
            cells: vec![None; spec.cells()],
            reasons: Vec::new(),
        }
    }

    pub fn cell(&self, i: usize, j: usize) -> Option<&Cell> {
        self.cells.get(j * self.spec.x.n + i)?.as_ref()
    }

    /// Every cell of its shard computed, and no other.
    pub fn is_complete(&self) -> bool {
        self.cells
            .iter()
            .enumerate()
            .all(|(k, c)| c.is_some() == self.shard.holds(&self.spec, k))
    }

    /// Cells computed so far.
    pub fn computed(&self) -> usize {
        self.cells.iter().filter(|c| c.is_some()).count()
    }

    /// The best cell in the objective's direction (index, cell) among the cells that meet the
    /// study's limits; with `clean`, among cells without a doubtful flag. Ties go to the lowest
    /// index.
    pub fn best(&self, clean: bool) -> Option<(usize, Cell)> {
        let dir = self.spec.study.objective.direction();
        let mut best: Option<(usize, Cell, f64)> = None;
        for (k, c) in self.cells.iter().enumerate() {
            let Some(c) = c else { continue };
            let Some(v) = c.value else { continue };
            if c.flags.contains(Flags::INFEASIBLE) || (clean && c.flags.doubtful()) {
                continue;
            }
            if best.as_ref().is_none_or(|(_, _, b)| dir.better(v, *b)) {
                best = Some((k, *c, v));
            }
        }
        best.map(|(k, c, _)| (k, c))
    }

    /// The smallest and largest value (for a colour scale).
    pub fn range(&self) -> Option<(f64, f64)> {
        let mut out: Option<(f64, f64)> = None;
        for v in self.cells.iter().flatten().filter_map(|c| c.value) {
            out = Some(out.map_or((v, v), |(a, b)| (a.min(v), b.max(v))));
        }
        out
    }

    /// What a resume keeps of `from`: the whole tiles of `shard`, where `from` is a part of
    /// the same map and shard (else nothing).
    pub fn kept(spec: &MapSpec, shard: Shard, from: &MapResult) -> MapResult {
        let mut out = MapResult::empty(*spec, shard);
        if from.spec != *spec || from.shard != shard {
            return out;
        }
        let mut whole = vec![false; spec.tiles()];
        for t in shard.tiles(spec) {
            let cells = spec.tile_cells(t);
            if cells.iter().all(|&k| from.cells[k].is_some()) {
                whole[t] = true;
                for k in cells {
                    out.cells[k] = from.cells[k];
                }
            }
        }
        for (k, why) in &from.reasons {
            if whole[spec.tile_of(*k)] {
                out.add_reason(*k, why);
            }
        }
        out
    }

    /// Cell `index` from its evaluation, and its reason where it has no value.
    pub fn record(&mut self, index: usize, e: &Evaluation) {
        self.cells[index] = Some(Cell::from(e));
        if let (None, Some(why)) = (e.value, &e.why) {
            self.add_reason(index, why);
        }
    }

    /// Keeps the reasons of the [`MAX_REASONS`] lowest cells, whatever the order they come in
    /// (a resumed shard's part equals an uninterrupted one's).
    fn add_reason(&mut self, index: usize, why: &str) {
        let at = self.reasons.partition_point(|(k, _)| *k < index);
        if at < MAX_REASONS {
            self.reasons.insert(at, (index, why.to_string()));
            self.reasons.truncate(MAX_REASONS);
        }
    }
}

/// Passes of cell indices: the first on a coarse sub-grid of about 16 × 16 cells (its stride a
/// power of two), each next one the cells of the half-stride grid not yet done.
pub fn passes(nx: usize, ny: usize) -> Vec<Vec<usize>> {
    passes_from(nx, ny, first_stride(nx, ny, COARSE))
}

/// [`passes`] from a first pass of the given stride.
fn passes_from(nx: usize, ny: usize, first: usize) -> Vec<Vec<usize>> {
    let mut stride = first;
    let mut out = Vec::new();
    let mut coarser = None;
    while stride >= 1 {
        let mut pass = Vec::new();
        for j in (0..ny).step_by(stride) {
            for i in (0..nx).step_by(stride) {
                let done = coarser.is_some_and(|s: usize| i % s == 0 && j % s == 0);
                if !done {
                    pass.push(j * nx + i);
                }
            }
        }
        out.push(pass);
        coarser = Some(stride);
        stride /= 2;
    }
    out
}

/// How a computation ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    Complete,
    /// Stopped by the control's `cancel`: the result holds the cells done by then.
    Cancelled,
}

/// Computes the cells of `shard`, pass by pass, in parallel on the caller's rayon pool. The
/// control counts each cell (from worker threads; its total is the shard's cells), `on_pass`
/// is called after each pass with the result so far (on the calling thread).
pub fn compute(
    spec: &MapSpec,
    shard: Shard,
    control: &Control,
    on_pass: &mut dyn FnMut(&MapResult),
) -> (MapResult, Outcome) {
    let resume = Resume {
        from: None,
        on_tile: &|_| {},
    };
    compute_resuming(spec, shard, control, on_pass, &resume)
}

/// Told a finished tile's cells (index, evaluation), in the order computed.
pub type OnTile<'a> = dyn Fn(&[(usize, Evaluation)]) + Sync + 'a;

/// Where a computation starts from, and who hears of each tile it finishes.
pub struct Resume<'a> {
    /// What an interrupted computation of the same map and shard left (its checkpoint): its
    /// whole tiles are kept, the rest computed, so the result equals an uninterrupted one's.
    pub from: Option<&'a MapResult>,
    /// Called from worker threads with each finished tile's cells.
    pub on_tile: &'a OnTile<'a>,
}

/// [`compute`], resuming from a checkpoint and reporting tiles as they finish. Tiles
/// ([`MapSpec::tile_cells`]) depend on the map alone and start afresh, so every cell is the same
/// bit for bit whatever the shard, the order, the number of threads or a resume. The tiles come
/// in passes of rows, every few rows of the map first and the rows between them after, so a
/// coarse picture of the whole map comes first.
pub fn compute_resuming(
    spec: &MapSpec,
    shard: Shard,
    control: &Control,
    on_pass: &mut dyn FnMut(&MapResult),
    resume: &Resume,
) -> (MapResult, Outcome) {
    let mut result = match resume.from {
        Some(from) => MapResult::kept(spec, shard, from),
        None => MapResult::empty(*spec, shard),
    };
    let kept: Vec<bool> = (0..spec.tiles())
        .map(|t| result.cells[spec.tile_cells(t)[0]].is_some())
        .collect();
    // the control counts what this run computes, not what it kept
    let mine = shard.tiles(spec).into_iter().filter(|&t| !kept[t]);
    control.begin(mine.map(|t| spec.tile_cells(t).len()).sum());
    for pass in tile_passes(spec) {
        let todo: Vec<usize> = pass
            .into_iter()
            .filter(|&t| shard.holds_tile(spec, t) && !kept[t])
            .collect();
        let done = crate::numerics::batches::map_until(&todo, &control.cancel, |&t| {
            let out = spec.compute_tile(t, control);
            if out.len() == spec.tile_cells(t).len() {
                (resume.on_tile)(&out);
            }
            out
        });
        for (k, e) in done.into_iter().flatten().flatten() {
            result.record(k, &e);
        }
        on_pass(&result);
        if control.cancelled() {
            return (result, Outcome::Cancelled);
        }
    }
    (result, Outcome::Complete)
}

fn gcd(mut a: usize, mut b: usize) -> usize {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// The tiles in passes. Cells computed alone: the coarse-first [`passes`]. Tiles of columns:
/// every few columns first (a picture of the whole map), then the columns halfway between, and
/// so on.
fn tile_passes(spec: &MapSpec) -> Vec<Vec<usize>> {
    let (nx, ts) = (spec.x.n, spec.tiles_per_column());
    if ts == spec.y.n {
        return passes(nx, spec.y.n);
    }
    let columns = passes_from(1, nx, first_stride(1, nx, COARSE_COLUMNS));
    columns
        .into_iter()
        .map(|columns| {
            columns
                .into_iter()
                .flat_map(|i| (0..ts).map(move |s| s * nx + i))
                .collect()
        })
        .collect()
}

/// About how many cells a side the first of [`passes`] has.
const COARSE: usize = 16;
/// About how many columns the first pass of a map of tiles has: each of its tiles is a chain,
/// so the passes are few.
const COARSE_COLUMNS: usize = 4;

/// The stride of a first pass of about `coarse` cells a side: a power of two.
fn first_stride(nx: usize, ny: usize, coarse: usize) -> usize {
    let mut stride = 1usize;
    while stride * 2 * coarse <= nx.max(ny) {
        stride *= 2;
    }
    stride
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::model::solver::SolverSpec;
    use crate::study::objective::{Band, Objective};

    /// A first-harmonic map over p × C: its shards equal the whole map bit for bit.
    pub(in crate::study) fn spec(nx: usize, ny: usize) -> MapSpec {
        let base = DamperParams::default();
        let x = MapAxis::new(Key::P, 1e4, 1e6, nx, true, &base).unwrap();
        let y = MapAxis::new(Key::C, 0.1, 10.0, ny, true, &base).unwrap();
        // the first harmonic: these tests are of the map's mechanics, on maps of 1 600 cells
        let study = Study::new(
            Objective::PeakA1,
            Band::default(),
            SolverSpec::first_harmonic(),
        )
        .unwrap();
        MapSpec::new(x, y, study, base).unwrap()
    }

    #[test]
    fn passes_cover_every_cell_once_coarse_first() {
        for (nx, ny) in [(1, 1), (2, 3), (17, 5), (64, 64), (100, 37)] {
            let p = passes(nx, ny);
            let mut seen = vec![0; nx * ny];
            for k in p.iter().flatten() {
                seen[*k] += 1;
            }
            assert!(seen.iter().all(|&s| s == 1), "{nx}×{ny}");
            assert!(p[0].contains(&0));
        }
        let p = passes(64, 64);
        assert_eq!(p.len(), 3);
        assert_eq!(p[0].len(), 16 * 16);
    }

    #[test]
    fn axis_ends_are_exact_and_ranges_checked() {
        let base = DamperParams::default();
        let a = MapAxis::new(Key::Mu, 0.01, 2.0, 7, true, &base).unwrap();
        assert_eq!((a.value(0), a.value(6)), (0.01, 2.0));
        assert!(a.values().windows(2).all(|w| w[0] < w[1]));
        assert!(MapAxis::new(Key::Mu, 0.01, 2.5, 7, false, &base).is_err());
        assert!(MapAxis::new(Key::Mm, -1.0, 1.0, 7, true, &base).is_err());
        assert!(MapAxis::new(Key::P, 1.0, 1.0, 7, false, &base).is_err());
        assert!(MapAxis::new(Key::P, 1.0, 2.0, 513, false, &base).is_err());
        assert!(MapAxis::parse("p=1e4:1e6", false, &base).is_err());
        assert_eq!(
            MapAxis::parse("c=0.5:2:3", false, &base).unwrap().value(1),
            1.25
        );
    }

    #[test]
    fn mu_and_p_are_a_product_and_the_map_refuses_them() {
        let base = DamperParams::default();
        assert!(product_pair(&base, Key::Mu, Key::P));
        assert!(product_pair(&base, Key::P, Key::Mu));
        for (a, b) in [
            (Key::P, Key::C),
            (Key::P, Key::R),
            (Key::H1, Key::H2),
            (Key::D, Key::L),
        ] {
            assert!(!product_pair(&base, a, b), "{a:?} {b:?}");
        }
        let s = spec(4, 4);
        let x = MapAxis::new(Key::Mu, 0.1, 0.5, 4, false, &base).unwrap();
        let e = MapSpec::new(x, s.x, s.study, base).unwrap_err();
        assert!(e.to_string().contains("product μ·p"), "{e}");
    }

    /// A multi-harmonic band study, whose cells are computed in tiles (none is solved here).
    fn following(nx: usize, ny: usize) -> MapSpec {
        let mut s = spec(nx, ny);
        s.study = Study::new(Objective::PeakA1, Band::default(), SolverSpec::default()).unwrap();
        assert!(s.study.follows(&s.base));
        s
    }

    #[test]
    fn tiles_cover_each_column_once_middle_first() {
        for (nx, ny) in [
            (2, 2),
            (3, 7),
            (2, 8),
            (2, 9),
            (16, 16),
            (40, 40),
            (5, 37),
            (2, 512),
        ] {
            let s = following(nx, ny);
            let mut seen = vec![0; s.cells()];
            for t in 0..s.tiles() {
                let cells = s.tile_cells(t);
                assert!(!cells.is_empty() && cells.len() <= TILE_LENGTH, "{nx}×{ny}");
                // neighbours of one column: the middle first, then up, then down
                let (mut rows, column): (Vec<usize>, usize) =
                    (cells.iter().map(|&k| k / nx).collect(), cells[0] % nx);
                assert!(cells.iter().all(|&k| k % nx == column && s.tile_of(k) == t));
                let first = rows[0];
                rows.sort_unstable();
                assert!(rows.windows(2).all(|w| w[1] == w[0] + 1));
                assert_eq!(first, rows[rows.len() / 2]);
                for k in cells {
                    seen[k] += 1;
                }
            }
            assert!(seen.iter().all(|&c| c == 1), "{nx}×{ny}");
            let lengths: Vec<usize> = (0..s.tiles()).map(|t| s.tile_cells(t).len()).collect();
            assert!(lengths.iter().max().unwrap() - lengths.iter().min().unwrap() <= 1);
            // as long as they may be while the map keeps its tiles for the shards
            let len = s.tile_length();
            assert!(s.tiles() >= MIN_TILES.min(s.cells()), "{nx}×{ny}");
            assert!(len == TILE_LENGTH.min(ny) || nx * ny.div_ceil(len + 1) < MIN_TILES);
        }
        assert_eq!(following(16, 16).tile_length(), 2);
        assert_eq!(following(12, 8).tile_length(), 1);
        assert_eq!(following(40, 40).tile_length(), TILE_LENGTH);
        assert_eq!(following(512, 512).tile_length(), TILE_LENGTH);
        // a map of cells computed alone: each cell its own tile
        let s = spec(5, 3);
        assert_eq!((s.tile_length(), s.tiles()), (1, 15));
        assert!((0..15).all(|k| s.tile_of(k) == k && s.tile_cells(k) == vec![k]));
    }

    #[test]
    fn shards_share_a_cost_concentrated_in_one_column_evenly() {
        // a cell of the dear column costs 10, any other 1, and a tile's first cell 3 more
        // (it traces its band): every shard within 1.3 times the average, N dividing the
        // map's width or not, for the tiles of followed peaks and for cells alone, wherever a
        // column holds two dear tiles a shard or more (with fewer, one shard holds one and
        // another none, whatever the split); and the 16 × 16 map in 16 shards
        for (nx, ny) in [(16, 16), (24, 16), (37, 20), (48, 48), (100, 37)] {
            for s in [following(nx, ny), spec(nx, ny)] {
                let goal = [16].into_iter().filter(|_| (nx, ny) == (16, 16));
                for n in (2..=s.tiles() / 4)
                    .filter(|&n| 2 * n <= s.tiles_per_column())
                    .chain(goal)
                {
                    for dear in [0, nx / 3, nx - 1] {
                        let cost = |t: usize| {
                            let cells = s.tile_cells(t);
                            let dear = cells.iter().filter(|&&k| k % nx == dear).count();
                            3.0 + cells.len() as f64 + 9.0 * dear as f64
                        };
                        let per: Vec<f64> = (1..=n)
                            .map(|k| {
                                let shard = Shard::new(k, n).unwrap();
                                shard.tiles(&s).into_iter().map(cost).sum()
                            })
                            .collect();
                        let mean = per.iter().sum::<f64>() / n as f64;
                        let most = per.iter().cloned().fold(0.0, f64::max);
                        assert!(
                            most <= 1.3 * mean,
                            "{nx}×{ny} length {} in {n}: dear column {dear}: {most} against {mean}",
                            s.tile_length()
                        );
                    }
                }
            }
        }
        // as many tiles in every shard, give or take one where nx mod N is prime to N (then
        // tile t goes to t mod N) and a few where the golden step spreads a column's tiles
        for (nx, ny) in [(16, 16), (24, 16), (37, 20), (48, 48), (512, 512)] {
            let s = following(nx, ny);
            for n in [2, 3, 7, 8, 12, 16, 64, 4096.min(s.tiles())] {
                let counts: Vec<usize> = (1..=n)
                    .map(|k| Shard::new(k, n).unwrap().tiles(&s).len())
                    .collect();
                let (lo, hi) = (counts.iter().min().unwrap(), counts.iter().max().unwrap());
                assert!(hi - lo <= 3, "{nx}×{ny} in {n}: {lo} to {hi}");
            }
        }
    }

    #[test]
    fn a_resumed_shard_equals_an_uninterrupted_one() {
        // cells alone (the first harmonic); tests/design_mhb.rs resumes tiles of followed peaks
        let s = spec(30, 20);
        let shard = Shard::new(2, 3).unwrap();
        let none = Resume {
            from: None,
            on_tile: &|_| {},
        };
        let run = |from: &Resume| {
            let control = Control::default();
            let r = compute_resuming(&s, shard, &control, &mut |_| {}, from);
            (r.0, control.done())
        };
        let (whole, all) = run(&none);
        assert!(whole.is_complete());
        assert_eq!(all, whole.computed());
        // a part cut after some cells, as a kill leaves its last checkpoint
        let mut cut = whole.clone();
        let mine: Vec<usize> = (0..s.cells()).filter(|&k| shard.holds(&s, k)).collect();
        for &k in &mine[mine.len() / 3..] {
            cut.cells[k] = None;
        }
        cut.reasons.retain(|(k, _)| cut.cells[*k].is_some());
        let (resumed, redone) = run(&Resume {
            from: Some(&cut),
            on_tile: &|_| {},
        });
        assert_eq!(resumed, whole);
        assert_eq!(redone, mine.len() - mine.len() / 3);
        // another shard's part is not resumed from
        let other = Resume {
            from: Some(&whole),
            on_tile: &|_| {},
        };
        let s2 = Shard::new(1, 3).unwrap();
        let r = compute_resuming(&s, s2, &Control::default(), &mut |_| {}, &other);
        let fresh = compute(&s, s2, &Control::default(), &mut |_| {});
        assert_eq!(r.0, fresh.0);
    }

    #[test]
    fn a_cancelled_map_stops_and_says_so() {
        let s = spec(40, 40);
        let control = Control::default();
        let mut passes_seen = 0;
        let (r, outcome) = compute(&s, Shard::WHOLE, &control, &mut |_| {
            passes_seen += 1;
            control.stop();
        });
        assert_eq!(outcome, Outcome::Cancelled);
        assert_eq!(passes_seen, 1);
        assert_eq!(r.computed(), passes(40, 40)[0].len());
        assert!(!r.is_complete());
    }
}
