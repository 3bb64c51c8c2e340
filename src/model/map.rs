//! Maps: an objective over a grid of two parameters, computed progressively and in parallel,
//! cancellable, one deterministic [`Shard`] of the cells at a time if asked (merged back by
//! [`super::shards`]).
//!
//! Every cell is the objective for its parameter set: the base parameters with the two keys set
//! to the cell's values. With the closed form and first-harmonic balance it is computed alone
//! ([`MapSpec::evaluate`], bit for bit); a multi-harmonic band figure starts from a nearby
//! cell's peaks ([`MapSpec::evaluate_from`], see `compute_following`), and agrees with the
//! cell computed alone to the harmonic choice's tolerance. The driver ([`compute`]) runs
//! on the caller's rayon pool (the model has no threads of its own: a caller that wants fewer
//! cores installs a smaller pool). Cells are computed in passes of halving stride, so a coarse
//! picture of the whole map comes first and every cell is still computed exactly once.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use super::objective::{Evaluation, Flags, Study, Warm};
use super::params::{DamperParams, Derived, Key};
use super::{ModelError, short};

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
        base.with(key, min)?;
        base.with(key, max)?;
        if min >= max {
            return Err(ModelError::Malformed(format!(
                "{name} range {}:{} is empty (MIN must be below MAX)",
                short(min),
                short(max)
            )));
        }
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
}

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
    /// Whether the answer may not be what it seems: any flag but breaking a limit (a picture
    /// hatches these).
    pub fn doubtful(&self) -> bool {
        self.flags.0 & !Flags::INFEASIBLE.0 != 0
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

/// A deterministic share of a map's cells: shard `k` of `n` (1 ≤ k ≤ n) holds the cells whose
/// index is k − 1 modulo n, so every shard gets cells from all over the map.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub k: usize,
    pub n: usize,
}

impl Shard {
    pub const WHOLE: Shard = Shard { k: 1, n: 1 };
    /// The most shards a map is cut into: 64 cells each of the largest map, and a merge's list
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

    pub fn contains(&self, index: usize) -> bool {
        index % self.n == self.k - 1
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
    /// Row-major: index j·nx + i is the cell at x[i], y[j]; `None` where not computed.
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
            .all(|(k, c)| c.is_some() == self.shard.contains(k))
    }

    /// Cells computed so far.
    pub fn computed(&self) -> usize {
        self.cells.iter().filter(|c| c.is_some()).count()
    }

    /// The best cell in the objective's direction (index, cell) among the cells that meet the
    /// study's limits; with `clean`, among cells without any flag. Ties go to the lowest index.
    pub fn best(&self, clean: bool) -> Option<(usize, Cell)> {
        let dir = self.spec.study.objective.direction();
        let mut best: Option<(usize, Cell, f64)> = None;
        for (k, c) in self.cells.iter().enumerate() {
            let Some(c) = c else { continue };
            let Some(v) = c.value else { continue };
            if c.flags.contains(Flags::INFEASIBLE) || (clean && !c.flags.is_empty()) {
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

    /// Cell `index` from its evaluation, and its reason where it has no value.
    fn store(&mut self, index: usize, e: &Evaluation) {
        self.cells[index] = Some(Cell::from(e));
        if let (None, Some(why)) = (e.value, &e.why) {
            self.add_reason(index, why);
        }
    }

    fn add_reason(&mut self, index: usize, why: &str) {
        if self.reasons.len() < MAX_REASONS {
            self.reasons.push((index, why.to_string()));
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

/// Shared by a map's computation and whoever watches it: set `cancel` to stop (cells under way
/// finish; no new one starts); `done` counts the cells computed.
#[derive(Debug, Default)]
pub struct Control {
    pub cancel: AtomicBool,
    pub done: AtomicUsize,
}

impl Control {
    pub fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }
}

/// How a computation ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    Complete,
    /// Stopped by [`Control::cancel`]: the result holds the cells done by then.
    Cancelled,
}

/// Computes the cells of `shard`, pass by pass, in parallel on the caller's rayon pool.
/// `progress(done, total)` is called after each cell (from worker threads), `on_pass` after
/// each pass with the result so far (on the calling thread).
pub fn compute(
    spec: &MapSpec,
    shard: Shard,
    control: &Control,
    progress: &(dyn Fn(usize, usize) + Sync),
    on_pass: &mut dyn FnMut(&MapResult),
) -> (MapResult, Outcome) {
    if spec.study.follows(&spec.base) {
        return compute_following(spec, shard, control, progress, on_pass);
    }
    let mut result = MapResult::empty(*spec, shard);
    let total = (0..spec.cells()).filter(|&k| shard.contains(k)).count();
    for pass in passes(spec.x.n, spec.y.n) {
        let mine: Vec<usize> = pass.into_iter().filter(|&k| shard.contains(k)).collect();
        let done = super::batches::map_until(&mine, &control.cancel, |&k| {
            let e = spec.evaluate(k);
            let n = control.done.fetch_add(1, Ordering::Relaxed) + 1;
            progress(n, total);
            e
        });
        for (&k, e) in mine.iter().zip(done) {
            if let Some(e) = e {
                result.store(k, &e);
            }
        }
        if pass_done(&mut result, control, on_pass) {
            return (result, Outcome::Cancelled);
        }
    }
    (result, Outcome::Complete)
}

/// After a pass: the reasons in cell order, the watcher told; whether the map was cancelled.
fn pass_done(
    result: &mut MapResult,
    control: &Control,
    on_pass: &mut dyn FnMut(&MapResult),
) -> bool {
    result.reasons.sort_by_key(|(k, _)| *k);
    on_pass(result);
    control.cancelled()
}

/// [`compute`] for a study that follows peaks from cell to cell: the first pass in chains, two
/// along the first row of its coarse grid (outwards from its middle cell, side by side) and then
/// one up each column from its cell there, each cell from the one before; every later cell from
/// the nearest cell of an earlier pass (of the same shard). Only the first cell traces its band
/// unless a peak cannot be followed. Which cell starts from which depends on the map and the
/// shard alone, so the numbers do not depend on the number of threads; a sharded
/// map's cells start from other neighbours than the whole map's, and agree with them to the
/// solver's tolerance rather than bit for bit.
fn compute_following(
    spec: &MapSpec,
    shard: Shard,
    control: &Control,
    progress: &(dyn Fn(usize, usize) + Sync),
    on_pass: &mut dyn FnMut(&MapResult),
) -> (MapResult, Outcome) {
    use std::sync::Arc;
    let mut result = MapResult::empty(*spec, shard);
    let total = (0..spec.cells()).filter(|&k| shard.contains(k)).count();
    let nx = spec.x.n;
    let mut warms: Vec<Option<Arc<Warm>>> = vec![None; spec.cells()];
    let count = || {
        let n = control.done.fetch_add(1, Ordering::Relaxed) + 1;
        progress(n, total);
    };
    let all = passes_from(nx, spec.y.n, first_stride(nx, spec.y.n, COARSE_FOLLOWING));
    let levels = all.len();
    for (level, pass) in all.into_iter().enumerate() {
        let mine: Vec<usize> = pass.into_iter().filter(|&k| shard.contains(k)).collect();
        let done: Vec<(usize, Evaluation, Option<Warm>)> = if level == 0 {
            // one chain along the first row, then a chain up each column from its cell there
            let first_row: Vec<usize> = mine
                .iter()
                .copied()
                .take_while(|&k| mine.first().is_some_and(|&f| k / nx == f / nx))
                .collect();
            let chain = |cells: &[usize], mut warm: Option<Warm>| {
                let mut out = Vec::with_capacity(cells.len());
                for &k in cells {
                    if control.cancelled() {
                        break;
                    }
                    let (e, w) = spec.evaluate_from(k, warm.as_ref());
                    count();
                    if w.is_some() {
                        warm = w.clone();
                    }
                    out.push((k, e, w));
                }
                out
            };
            // the first row from its middle cell outwards, the two halves side by side: one
            // chain through the row kept a core idle for a third of a 12 × 12 map
            let mid = first_row.len() / 2;
            let right = (mid + 1).min(first_row.len());
            let mut done = chain(&first_row[mid..right], None);
            let from_mid = done.first().and_then(|(_, _, w)| w.clone());
            let halves = [
                (first_row[right..].to_vec(), from_mid.clone()),
                (first_row[..mid].iter().rev().copied().collect(), from_mid),
            ];
            let sides = super::batches::map_until(&halves, &control.cancel, |(cells, w)| {
                chain(cells, w.clone())
            });
            done.extend(sides.into_iter().flatten().flatten());
            done.sort_by_key(|(k, _, _)| *k);
            // every other cell of the pass in its column's chain (a shard's columns need not
            // all meet the first row: those start afresh)
            let mut columns: Vec<(Vec<usize>, Option<Warm>)> = Vec::new();
            for &k in &mine {
                if first_row.contains(&k) {
                    continue;
                }
                match columns.iter_mut().find(|(up, _)| up[0] % nx == k % nx) {
                    Some((up, _)) => up.push(k),
                    None => {
                        let from = done.iter().find(|(k0, _, _)| k0 % nx == k % nx);
                        columns.push((vec![k], from.and_then(|(_, _, w)| w.clone())));
                    }
                }
            }
            let rest = super::batches::map_until(&columns, &control.cancel, |(up, w)| {
                chain(up, w.clone())
            });
            done.extend(rest.into_iter().flatten().flatten());
            done
        } else {
            let from: Vec<Option<Arc<Warm>>> = mine
                .iter()
                .map(|&k| nearest_warm(&warms, spec, k, level).cloned())
                .collect();
            let items: Vec<(usize, Option<Arc<Warm>>)> = mine.iter().copied().zip(from).collect();
            super::batches::map_until(&items, &control.cancel, |(k, w)| {
                let (e, w) = spec.evaluate_from(*k, w.as_deref());
                count();
                (*k, e, w)
            })
            .into_iter()
            .flatten()
            .collect()
        };
        for (k, e, w) in done {
            result.store(k, &e);
            // the last pass starts no cell: its peaks are not kept (a quarter of the cells
            // hold theirs, a few kB each at most)
            if level + 1 < levels {
                warms[k] = w.map(Arc::new);
            }
        }
        if pass_done(&mut result, control, on_pass) {
            return (result, Outcome::Cancelled);
        }
    }
    (result, Outcome::Complete)
}

/// About how many cells a side the first of [`passes`] has.
const COARSE: usize = 16;
/// The same where cells follow their neighbours' peaks: its chains run one after another, and
/// every later pass is parallel cell by cell, so a smaller first pass balances the cores better.
const COARSE_FOLLOWING: usize = 8;

/// The stride of a first pass of about `coarse` cells a side: a power of two.
fn first_stride(nx: usize, ny: usize, coarse: usize) -> usize {
    let mut stride = 1usize;
    while stride * 2 * coarse <= nx.max(ny) {
        stride *= 2;
    }
    stride
}

/// The warm start of the nearest cell that has one (in index steps), searched within twice the
/// stride of the passes before `level` (level ≥ 1): where the cells done so far lie.
fn nearest_warm<'a, T>(
    warms: &'a [Option<T>],
    spec: &MapSpec,
    k: usize,
    level: usize,
) -> Option<&'a T> {
    let (nx, ny) = (spec.x.n, spec.y.n);
    let (i, j) = spec.position(k);
    let reach = 2 * (first_stride(nx, ny, COARSE_FOLLOWING) >> (level.max(1) - 1).min(20)).max(1);
    let mut best: Option<(usize, usize)> = None;
    for jj in j.saturating_sub(reach)..(j + reach + 1).min(ny) {
        for ii in i.saturating_sub(reach)..(i + reach + 1).min(nx) {
            let kk = jj * nx + ii;
            if warms[kk].is_none() {
                continue;
            }
            let d = ii.abs_diff(i).pow(2) + jj.abs_diff(j).pow(2);
            // ties to the lower index, so the choice is the same on any machine
            if best.is_none_or(|(bd, bk)| d < bd || (d == bd && kk < bk)) {
                best = Some((d, kk));
            }
        }
    }
    best.and_then(|(_, kk)| warms[kk].as_ref())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::objective::{Band, Objective};
    use crate::model::solver::SolverSpec;

    fn spec(nx: usize, ny: usize) -> MapSpec {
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

    #[test]
    fn a_cancelled_map_stops_and_says_so() {
        let s = spec(40, 40);
        let control = Control::default();
        let mut passes_seen = 0;
        let (r, outcome) = compute(&s, Shard::WHOLE, &control, &|_, _| {}, &mut |_| {
            passes_seen += 1;
            control.cancel.store(true, Ordering::Relaxed);
        });
        assert_eq!(outcome, Outcome::Cancelled);
        assert_eq!(passes_seen, 1);
        assert_eq!(r.computed(), passes(40, 40)[0].len());
        assert!(!r.is_complete());
    }
}
