//! Tolerance studies: how the design figures scatter when the parameters do (friction that
//! wears and warms, a spring preload's tolerance, disc thicknesses, the oil's viscosity).
//!
//! Each key with a [`Spread`] is a dimension of the unit cube; a point of the cube becomes a
//! design through each key's truncated inverse CDF ([`spread::Marginal`]). The points are a
//! scrambled Sobol' sequence (Owen scrambling by hash, `sobol_burley`: deterministic from the
//! seed, any prefix of 2^k points balanced) or, as an option, a Latin hypercube (permutations
//! from Xoshiro256++ of the seed). Every design is solved by the study's solver, by default the
//! multi-harmonic balance, for every objective and every limit's figure.
//!
//! **The design of the study** (Saltelli 2010). Rows 0..N are matrix A (the cube's first d
//! coordinates), whose designs give the moments, percentiles, histograms and the probability
//! of breaking each limit. With sensitivity indices, rows N..2N are matrix B (the next d
//! coordinates) and rows (2 + i)N.. are A with column i from B; first-order indices by
//! Saltelli's estimator, total ones by Jansen's, each with a 95 % bootstrap interval
//! ([`stats::sobol_indices`]). The statistics are the same with or without the indices.
//!
//! **Each design from the nominal one.** The nominal design is solved once from cold; each
//! sample starts from its answer (its peaks followed as a map's cell follows its neighbour's,
//! see [`super::objective`]; a sample far from the nominal starts Newton from a short
//! simulation's motion instead, see [`crate::model::mhb::extremum`]), so a sample's number depends on
//! the study and its row alone: the same in every shard, on any number of threads. A sample
//! whose parameters equal the nominal ones bit for bit (every spread of zero width) is the
//! nominal answer itself.
//!
//! **Crates.** The points are `sobol_burley`'s (Burley's hash-based Owen scrambling: no
//! direction tables to keep, any point from its index, so shards need no state), the inverse
//! CDFs `statrs`' (without its default features: no extra dependencies beyond what nalgebra
//! already brings), the Latin hypercube's permutations and the bootstrap's draws `rand`'s
//! Xoshiro256++, a named generator whose stream is fixed, so a seed gives the same study on
//! every machine.
//!
//! **Checks** (`tests/tolerance.rs`): Ishigami's function's indices against the analytic ones;
//! zero spread against the nominal answer, exactly; μ and p, which enter only as μp, equal
//! indices; C's index on a1's peak in Fig. 4's range near 0; each sample against the
//! simulation of its design; shards against the whole study, bit for bit; the robust optimum
//! against a dense scan of the percentile.
//!
//! **Bounds.** At most [`MAX_SAMPLES`] samples (the sequence's length), so at most
//! 2¹⁶(d + 2) designs; each design's solve is bounded as the solver's is.

pub mod robust;
pub mod spread;
pub mod stats;

pub use spread::{Marginal, Shape, Spread, Width};

use rand::SeedableRng;
use rand::rngs::Xoshiro256PlusPlus;
use rand::seq::SliceRandom;

use super::limits::Limit;
use super::map::Shard;
use super::objective::{Band, Evaluation, Study, Warm};
use crate::format::short;
use crate::model::ModelError;
use crate::model::grid::GammaGrid;
use crate::model::params::{DamperParams, Key};
use crate::model::solver::solver_for;
use crate::numerics::batches::map_until;
use crate::numerics::control::Control;
use stats::{Indices, Proportion, Summary};

/// Most samples: the Sobol' sequence's length.
pub const MAX_SAMPLES: usize = 1 << 16;
/// Samples unless asked otherwise.
pub const DEFAULT_SAMPLES: usize = 256;
/// The seed unless asked otherwise.
pub const DEFAULT_SEED: u32 = 1;

/// How the unit cube is sampled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sampling {
    Sobol,
    LatinHypercube,
}

impl Sampling {
    pub fn parse(text: &str) -> Result<Sampling, ModelError> {
        match text {
            "sobol" => Ok(Sampling::Sobol),
            "lhs" => Ok(Sampling::LatinHypercube),
            _ => Err(ModelError::Malformed(format!(
                "unknown sampling '{text}' (allowed: sobol, lhs)"
            ))),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Sampling::Sobol => "sobol",
            Sampling::LatinHypercube => "lhs",
        }
    }
}

/// `n` points of the unit cube in `dims` dimensions, row after row, strictly inside (0, 1).
pub fn unit_points(sampling: Sampling, seed: u32, n: usize, dims: usize) -> Vec<f64> {
    let mut u = vec![0.0; n * dims];
    match sampling {
        Sampling::Sobol => {
            // the sequence's f32 values are multiples of 2⁻²⁴: the middle of their cell
            let half = 0.5 / f64::from(1u32 << 24);
            for j in 0..n {
                for d in 0..dims {
                    u[j * dims + d] =
                        f64::from(sobol_burley::sample(j as u32, d as u32, seed)) + half;
                }
            }
        }
        Sampling::LatinHypercube => {
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(u64::from(seed));
            let mut order: Vec<usize> = (0..n).collect();
            for d in 0..dims {
                order.shuffle(&mut rng);
                for (j, &cell) in order.iter().enumerate() {
                    let jitter: f64 = rand::RngExt::random_range(&mut rng, 0.0..1.0);
                    u[j * dims + d] = ((cell as f64 + jitter) / n as f64).clamp(1e-12, 1.0 - 1e-12);
                }
            }
        }
    }
    u
}

/// Which block of the Saltelli design a row belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Block {
    A,
    B,
    /// A with column i from B.
    Ab(usize),
}

/// A tolerance study: the nominal design, the spreads, the figures and how they are sampled.
#[derive(Clone, Debug)]
pub struct ToleranceSpec {
    pub base: DamperParams,
    pub spreads: Vec<Spread>,
    /// One study per objective: the same band and solver.
    pub objectives: Vec<Study>,
    /// Limits whose probability of being broken is reported.
    pub limits: Vec<Limit>,
    pub samples: usize,
    pub sampling: Sampling,
    pub seed: u32,
    /// Whether the Saltelli design's B and AB rows are solved for sensitivity indices.
    pub indices: bool,
    marginals: Vec<Marginal>,
    /// `samples` rows of 2d coordinates (d with no indices).
    units: Vec<f64>,
}

impl ToleranceSpec {
    /// Checks everything before any work: the spreads against the base (a relative width of a
    /// zero value, a lognormal of a non-positive one), the objectives' band and solver, the
    /// sample count.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        base: DamperParams,
        spreads: Vec<Spread>,
        objectives: Vec<Study>,
        limits: Vec<Limit>,
        samples: usize,
        sampling: Sampling,
        seed: u32,
        indices: bool,
    ) -> Result<ToleranceSpec, ModelError> {
        base.validate()?;
        if spreads.is_empty() {
            return Err(ModelError::Malformed(
                "a tolerance study needs at least one spread (--spread KEY=SHAPE:WIDTH)".into(),
            ));
        }
        if objectives.is_empty() {
            return Err(ModelError::Malformed(
                "a tolerance study needs at least one objective".into(),
            ));
        }
        if !(2..=MAX_SAMPLES).contains(&samples) {
            return Err(ModelError::Malformed(format!(
                "a tolerance study takes between 2 and {MAX_SAMPLES} samples, not {samples}"
            )));
        }
        for s in &objectives {
            s.check(&base)?;
        }
        let marginals = spreads
            .iter()
            .map(|s| s.marginal(&base))
            .collect::<Result<Vec<_>, _>>()?;
        let dims = spreads.len() * if indices { 2 } else { 1 };
        let units = unit_points(sampling, seed, samples, dims);
        Ok(ToleranceSpec {
            base,
            spreads,
            objectives,
            limits,
            samples,
            sampling,
            seed,
            indices,
            marginals,
            units,
        })
    }

    /// The same study about another nominal design (relative widths follow it).
    pub fn about(&self, base: DamperParams) -> Result<ToleranceSpec, ModelError> {
        let marginals = self
            .spreads
            .iter()
            .map(|s| s.marginal(&base))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(ToleranceSpec {
            base,
            marginals,
            ..self.clone()
        })
    }

    pub fn dims(&self) -> usize {
        self.spreads.len()
    }

    /// Designs the study solves: N, or N(d + 2) with indices.
    pub fn rows(&self) -> usize {
        match self.indices {
            true => self.samples * (self.dims() + 2),
            false => self.samples,
        }
    }

    /// The block of row `r` and its sample j.
    pub fn block(&self, r: usize) -> (Block, usize) {
        let (b, j) = (r / self.samples, r % self.samples);
        let block = match b {
            0 => Block::A,
            1 => Block::B,
            i => Block::Ab(i - 2),
        };
        (block, j)
    }

    /// The figures each design is solved for: the objectives, then each limit's figure that is
    /// not among them.
    pub fn figures(&self) -> Vec<Study> {
        let mut out = self.objectives.clone();
        let first = self.objectives[0];
        for l in &self.limits {
            if !out.iter().any(|s| s.objective == l.objective) {
                out.push(Study {
                    objective: l.objective,
                    ..first
                });
            }
        }
        out
    }

    /// The unit coordinate of key q in row r.
    fn unit(&self, r: usize, q: usize) -> f64 {
        let d = self.dims();
        let width = if self.indices { 2 * d } else { d };
        let (block, j) = self.block(r);
        let from_b = match block {
            Block::A => false,
            Block::B => true,
            Block::Ab(i) => i == q,
        };
        self.units[j * width + q + if from_b { d } else { 0 }]
    }

    /// The design of row r.
    pub fn params(&self, r: usize) -> Result<DamperParams, ModelError> {
        let mut p = self.base;
        for (q, (s, m)) in self.spreads.iter().zip(&self.marginals).enumerate() {
            if !m.is_fixed() {
                p.set(s.key, m.quantile(self.unit(r, q)))?;
            }
        }
        p.validate()?;
        Ok(p)
    }

    /// The nominal design solved from cold, for every figure.
    pub fn nominal(&self) -> Nominal {
        let (evals, warms) = self
            .figures()
            .iter()
            .map(|s| s.evaluate_from(&self.base, None))
            .unzip();
        Nominal { evals, warms }
    }

    /// Row r's figures, each from the nominal answer.
    pub fn evaluate(&self, r: usize, nominal: &Nominal) -> Row {
        let figures = self.figures();
        let params = match self.params(r) {
            Ok(p) => p,
            Err(e) => return Row::none(figures.len(), e.to_string()),
        };
        let evals: Vec<Evaluation> = figures
            .iter()
            .zip(&nominal.evals)
            .zip(&nominal.warms)
            .map(|((s, e), w)| match params == self.base {
                true => e.clone(),
                false => s.evaluate_from(&params, w.as_ref()).0,
            })
            .collect();
        let why = evals.iter().find_map(|e| e.why.clone());
        Row {
            values: evals.iter().map(|e| e.value).collect(),
            flags: evals.iter().map(|e| e.flags.0).collect(),
            why,
        }
    }
}

/// The nominal design's answers and what the samples start from.
#[derive(Clone, Debug)]
pub struct Nominal {
    pub evals: Vec<Evaluation>,
    warms: Vec<Option<Warm>>,
}

/// One design's figures, in [`ToleranceSpec::figures`]' order.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub values: Vec<Option<f64>>,
    pub flags: Vec<u8>,
    /// What a figure's solve said: why it has no answer, or where its band has none (the
    /// first figure's that said anything).
    pub why: Option<String>,
}

impl Row {
    fn none(figures: usize, why: String) -> Row {
        Row {
            values: vec![None; figures],
            flags: vec![super::objective::Flags::NO_ANSWER.0; figures],
            why: Some(why),
        }
    }
}

/// Whether row r is this shard's: rows go round the shards, so each gets every block.
pub fn holds(shard: Shard, r: usize) -> bool {
    r % shard.n == shard.k - 1
}

/// A study's designs, complete or partial (one shard, or cut short).
#[derive(Clone, Debug)]
pub struct ToleranceResult {
    pub spec: ToleranceSpec,
    pub shard: Shard,
    pub rows: Vec<Option<Row>>,
    /// The nominal design's values, per figure.
    pub nominal: Vec<Option<f64>>,
}

impl ToleranceResult {
    pub fn empty(spec: ToleranceSpec, shard: Shard) -> ToleranceResult {
        let n = spec.rows();
        ToleranceResult {
            spec,
            shard,
            rows: vec![None; n],
            nominal: Vec::new(),
        }
    }

    pub fn computed(&self) -> usize {
        self.rows.iter().filter(|r| r.is_some()).count()
    }

    pub fn is_complete(&self) -> bool {
        self.rows.iter().all(Option::is_some)
    }

    /// How many of A's solved samples carry each flag of figure f, by the flag's name.
    pub fn flag_counts(&self, f: usize) -> Vec<(&'static str, usize)> {
        super::objective::Flags::ALL
            .iter()
            .filter_map(|&(flag, name, _)| {
                let n = (0..self.spec.samples)
                    .filter_map(|j| self.rows[j].as_ref())
                    .filter(|row| super::objective::Flags(row.flags[f]).contains(flag))
                    .count();
                (n > 0).then_some((name, n))
            })
            .collect()
    }

    /// Figure f of the rows of a block, by sample.
    fn column(&self, block: Block, f: usize) -> Vec<Option<f64>> {
        let n = self.spec.samples;
        let offset = match block {
            Block::A => 0,
            Block::B => n,
            Block::Ab(i) => (2 + i) * n,
        };
        (0..n)
            .map(|j| self.rows.get(offset + j)?.as_ref()?.values[f])
            .collect()
    }

    /// What the samples so far say about figure f.
    pub fn figure(&self, f: usize) -> FigureSummary {
        let a = self.column(Block::A, f);
        let values: Vec<f64> = a.iter().filter_map(|v| *v).collect();
        let solved = (0..self.spec.samples)
            .filter(|&j| self.rows[j].is_some())
            .count();
        let indices = match self.spec.indices {
            false => Vec::new(),
            true => {
                let b = self.column(Block::B, f);
                let ab: Vec<Vec<Option<f64>>> = (0..self.spec.dims())
                    .map(|i| self.column(Block::Ab(i), f))
                    .collect();
                let seed = u64::from(self.spec.seed) << 8 | f as u64;
                stats::sobol_indices(&a, &b, &ab, seed)
            }
        };
        FigureSummary {
            study: self.spec.figures()[f],
            solved,
            summary: Summary::of(&values, &[]),
            no_answer: solved - values.len(),
            nominal: self.nominal.get(f).copied().flatten(),
            indices,
        }
    }

    /// The probability of breaking each limit among the samples with an answer.
    pub fn limits(&self) -> Vec<(Limit, Proportion)> {
        let figures = self.spec.figures();
        self.spec
            .limits
            .iter()
            .map(|l| {
                let f = figures
                    .iter()
                    .position(|s| s.objective == l.objective)
                    .expect("figures() holds every limit's figure");
                let values: Vec<f64> = self.column(Block::A, f).into_iter().flatten().collect();
                let broken = values.iter().filter(|v| !l.holds(Some(**v))).count();
                (*l, Proportion::new(broken, values.len()))
            })
            .collect()
    }

    /// The first reasons for designs without an answer, by row (at most `most`).
    pub fn reasons(&self, most: usize) -> Vec<(usize, String)> {
        self.rows
            .iter()
            .enumerate()
            .filter_map(|(r, row)| Some((r, row.as_ref()?.why.clone()?)))
            .take(most)
            .collect()
    }
}

/// A figure's sample summarised, with the nominal design's value and, with indices, each
/// spread key's Sobol' indices (in the spreads' order).
#[derive(Clone, Debug)]
pub struct FigureSummary {
    pub study: Study,
    /// Samples of A solved so far.
    pub solved: usize,
    pub summary: Option<Summary>,
    pub no_answer: usize,
    pub nominal: Option<f64>,
    pub indices: Vec<Option<Indices>>,
}

/// Most rows between two looks at the result (and a shard's checkpoints).
pub const MAX_BATCH: usize = 512;

/// Rows solved between two looks at the result: doubling from 64 (the Sobol' prefixes of 2^k
/// points are the balanced ones) up to [`MAX_BATCH`].
fn batches(rows: &[usize]) -> Vec<&[usize]> {
    let mut out = Vec::new();
    let (mut start, mut size) = (0, 64);
    while start < rows.len() {
        let end = (start + size).min(rows.len());
        out.push(&rows[start..end]);
        start = end;
        if start >= size {
            size = (size * 2).min(MAX_BATCH);
        }
    }
    out
}

/// Solves the rows of `shard` on the caller's rayon pool, the nominal design first; `control`
/// counts each design (its total the rows solved here), `on_batch` is called with the result so
/// far after each batch (on the calling thread). `None` where `control` stopped it.
pub fn compute(
    spec: &ToleranceSpec,
    shard: Shard,
    control: &Control,
    on_batch: &mut dyn FnMut(&ToleranceResult),
) -> Option<ToleranceResult> {
    compute_from(spec, shard, None, control, on_batch)
}

/// [`compute`], keeping the rows of this shard that `from` holds (a part stopped part-way):
/// only the others are solved, and since a row's number depends on the study and the row alone
/// the result is the one computed at once.
pub fn compute_from(
    spec: &ToleranceSpec,
    shard: Shard,
    from: Option<&ToleranceResult>,
    control: &Control,
    on_batch: &mut dyn FnMut(&ToleranceResult),
) -> Option<ToleranceResult> {
    let mut result = ToleranceResult::empty(spec.clone(), shard);
    let nominal = spec.nominal();
    result.nominal = nominal.evals.iter().map(|e| e.value).collect();
    let kept = |r: usize| from.and_then(|f| f.rows.get(r)).and_then(Option::as_ref);
    let mut mine = Vec::new();
    for r in (0..spec.rows()).filter(|&r| holds(shard, r)) {
        match kept(r) {
            Some(row) => result.rows[r] = Some(row.clone()),
            None => mine.push(r),
        }
    }
    control.begin(mine.len());
    for batch in batches(&mine) {
        let rows = map_until(batch, control.flag(), |&r| {
            let row = spec.evaluate(r, &nominal);
            control.count(1);
            row
        });
        for (&r, row) in batch.iter().zip(rows) {
            result.rows[r] = row;
        }
        on_batch(&result);
        if control.cancelled() {
            return None;
        }
    }
    Some(result)
}

/// The 5–50–95 % envelope of the resonance curves over the first `curves` samples of A.
#[derive(Clone, Debug, PartialEq)]
pub struct Envelope {
    pub gamma: Vec<f64>,
    /// Per percentile of [`stats::PERCENTILES`], per γ: a1's and a2's values (the largest
    /// amplitude where a design has several states at a γ), `None` where no design has one.
    pub a1: Vec<Vec<Option<f64>>>,
    pub a2: Vec<Vec<Option<f64>>>,
    pub curves: usize,
}

/// Points of the envelope's γ grid.
pub const ENVELOPE_POINTS: usize = 200;

/// The envelope's γ grid for a band: [`ENVELOPE_POINTS`] over it (over the sweep's default
/// range for one γ).
pub fn band_grid(band: Band) -> GammaGrid {
    match band {
        Band::Range { min, max } => GammaGrid {
            min,
            max,
            n: ENVELOPE_POINTS,
            log: false,
        },
        Band::At(_) => GammaGrid {
            n: ENVELOPE_POINTS,
            ..GammaGrid::default()
        },
    }
}

/// Solves the first `curves` samples' resonance curves over `grid` by the first objective's
/// solver.
pub fn envelope(
    spec: &ToleranceSpec,
    curves: usize,
    grid: &GammaGrid,
    control: &Control,
) -> Option<Result<Envelope, ModelError>> {
    let study = spec.objectives[0];
    let grid = *grid;
    let curves = curves.clamp(1, spec.samples);
    let rows: Vec<usize> = (0..curves).collect();
    let swept = map_until(&rows, control.flag(), |&r| {
        let params = spec.params(r).ok()?;
        let solver = solver_for(&params, &study.solver).ok()?;
        Some(solver.sweep(&grid))
    });
    if control.cancelled() {
        return None;
    }
    let swept: Vec<Vec<crate::model::grid::Point>> =
        swept.into_iter().flatten().flatten().collect();
    if swept.is_empty() {
        return Some(Err(ModelError::NoSolution(format!(
            "no sample's resonance curve could be solved (the first: {})",
            spec.params(0)
                .err()
                .map_or("no answer".into(), |e| e.to_string())
        ))));
    }
    let grid_gamma = grid.values();
    let band = |pick: fn(&crate::model::steady::SteadyState) -> f64| -> Vec<Vec<Option<f64>>> {
        let at: Vec<Vec<f64>> = (0..grid.n)
            .map(|k| {
                let mut v: Vec<f64> = swept
                    .iter()
                    .filter_map(|points| {
                        points[k]
                            .solutions
                            .iter()
                            .filter(|s| s.stable != Some(false))
                            .map(pick)
                            .filter(|x| x.is_finite())
                            .reduce(f64::max)
                    })
                    .collect();
                v.sort_by(f64::total_cmp);
                v
            })
            .collect();
        stats::PERCENTILES
            .iter()
            .map(|&q| at.iter().map(|v| stats::percentile(v, q)).collect())
            .collect()
    };
    Some(Ok(Envelope {
        gamma: grid_gamma,
        a1: band(|s| s.a1),
        a2: band(|s| s.a2),
        curves: swept.len(),
    }))
}

/// A design's value of `key` in a message.
pub fn describe(key: Key, p: &DamperParams) -> String {
    format!("{} = {}", key.name(), short(p.get(key)))
}
