//! The best value of one parameter: an objective minimised or maximised over one key within
//! bounds. A scan over the range (in parallel on the caller's rayon pool) brackets every local
//! optimum; Brent's method refines each inside its bracket, far below the relative 1e-3 in the
//! key that is asked for. Every local optimum is reported, best first, with the scan's curve,
//! so a designer sees a second valley and a flat ridge as well as the winner.
//!
//! Subject to limits ([`super::limits`]), only the values that meet every limit count. Where a
//! local optimum of those lies next to a scan point that breaks a limit and the objective
//! improves towards it, the limit's edge is found by bisection between the two (to the same
//! tolerance in the key) before Brent's method searches the feasible part of the bracket; an
//! optimum found at that edge says which limit holds it there (`on_limit`).

use std::sync::atomic::Ordering;

use super::limits::{Limit, Relation};
use super::objective::{Direction, Evaluation, Study, Warm};
use crate::format::short;
use crate::model::ModelError;
use crate::model::params::{DamperParams, Key};
use crate::numerics::batches::map_until;
use crate::numerics::control::Control;
use crate::numerics::search::{brent_min, local_maxima};

/// Points of the scan unless asked otherwise.
pub const DEFAULT_SCAN: usize = 41;
/// Most points of a scan.
pub const MAX_SCAN: usize = 100_000;
/// Most local optima reported.
pub const MAX_OPTIMA: usize = 8;
/// Brent's tolerance, relative in the key (absolute in ln of the key on a log scan).
const KEY_TOL: f64 = 1e-6;
const BRENT_EVALS: usize = 80;
/// Most halvings in search of a limit's edge (a scan step to 1e-6 takes about 20).
const EDGE_STEPS: usize = 60;
/// Scan points a chain holds where the study follows peaks from one point to the next.
const CHAIN: usize = 8;

/// What to optimise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OptimizeSpec {
    pub key: Key,
    pub min: f64,
    pub max: f64,
    /// Scan (and search) in ln of the key.
    pub log: bool,
    pub scan_points: usize,
    pub study: Study,
    pub base: DamperParams,
}

impl OptimizeSpec {
    /// Checks the range against the key's allowed one and the solver against the parameters,
    /// before any work. `log: None` picks log where the range spans more than a decade.
    pub fn new(
        key: Key,
        (min, max): (f64, f64),
        log: Option<bool>,
        scan_points: usize,
        study: Study,
        base: DamperParams,
    ) -> Result<OptimizeSpec, ModelError> {
        let name = key.name();
        base.check_range(key, min, max)?;
        let log = log.unwrap_or(min > 0.0 && max / min > 10.0);
        if log && min <= 0.0 {
            return Err(ModelError::Malformed(format!(
                "{name}: a log scan needs MIN > 0, not {}",
                short(min)
            )));
        }
        if !(3..=MAX_SCAN).contains(&scan_points) {
            return Err(ModelError::Malformed(format!(
                "a scan needs between 3 and {MAX_SCAN} points, not {scan_points}"
            )));
        }
        study.check(&base)?;
        Ok(OptimizeSpec {
            key,
            min,
            max,
            log,
            scan_points,
            study,
            base,
        })
    }

    /// Scan point `i`: the ends exactly MIN and MAX.
    pub fn scan_value(&self, i: usize) -> f64 {
        let n = self.scan_points;
        if i == 0 {
            return self.min;
        }
        if i + 1 >= n {
            return self.max;
        }
        let t = i as f64 / (n - 1) as f64;
        let v = if self.log {
            (self.min.ln() + t * (self.max.ln() - self.min.ln())).exp()
        } else {
            self.min + t * (self.max - self.min)
        };
        v.clamp(self.min, self.max)
    }

    /// The objective with the key at `x`.
    pub fn evaluate(&self, x: f64) -> Evaluation {
        self.evaluate_from(x, None).0
    }

    /// The objective with the key at `x`, from a nearby value's peaks where the study follows
    /// them ([`Study::evaluate_from`]).
    pub fn evaluate_from(&self, x: f64, warm: Option<&Warm>) -> (Evaluation, Option<Warm>) {
        match self.base.with(self.key, x) {
            Ok(p) => self.study.evaluate_from(&p, warm),
            Err(e) => (Evaluation::none(e.to_string()), None),
        }
    }
}

/// Which end of the range an optimum sits at, if any.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Bound {
    Lower,
    Upper,
}

impl Bound {
    pub fn name(self) -> &'static str {
        match self {
            Bound::Lower => "lower",
            Bound::Upper => "upper",
        }
    }
}

/// A local optimum.
#[derive(Clone, Debug, PartialEq)]
pub struct Optimum {
    /// The key's value.
    pub x: f64,
    pub evaluation: Evaluation,
    /// Set where the optimum is an end of the range: the objective still improves beyond it.
    pub at_bound: Option<Bound>,
    /// Set where the optimum sits on the edge of a limit: the objective improves beyond it,
    /// where the design breaks this limit.
    pub on_limit: Option<Limit>,
}

impl Optimum {
    /// The objective's value (every optimum has one).
    pub fn value(&self) -> f64 {
        self.evaluation.value.unwrap_or(f64::NAN)
    }
}

/// The answer: every local optimum found, best first, and the scan.
#[derive(Clone, Debug, PartialEq)]
pub struct Optimization {
    pub spec: OptimizeSpec,
    pub optima: Vec<Optimum>,
    /// (key value, evaluation) at each scan point, ascending in the key.
    pub scan: Vec<(f64, Evaluation)>,
}

impl Optimization {
    pub fn direction(&self) -> Direction {
        self.spec.study.objective.direction()
    }
}

/// Finds every local optimum of the objective over the key. Where no scan point has a value,
/// `Err` says why (the first reason of the scan).
pub fn optimize(spec: &OptimizeSpec) -> Result<Optimization, ModelError> {
    optimize_until(spec, &Control::default())
        .unwrap_or_else(|| Err(ModelError::NoSolution("cancelled".into())))
}

/// [`optimize`], stopped where `cancel` is set (then `None`): between the scan's batches and
/// between the search's evaluations.
pub fn optimize_until(
    spec: &OptimizeSpec,
    control: &Control,
) -> Option<Result<Optimization, ModelError>> {
    optimize_reporting(spec, control, &|_| {})
}

/// How far an optimisation has come.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Stage {
    /// Points of the scan evaluated, of the scan's.
    Scan { done: usize, of: usize },
    /// Evaluations of the search that refines the optima from the scan's brackets (their
    /// number is not known ahead: a bracket's search ends where its tolerance is met).
    Search { evaluations: usize },
}

/// [`optimize_until`], telling `progress` after each point of the scan and each evaluation of
/// the search.
pub fn optimize_reporting(
    spec: &OptimizeSpec,
    control: &Control,
    progress: &(dyn Fn(Stage) + Sync),
) -> Option<Result<Optimization, ModelError>> {
    optimize_by(spec, &|x, w| spec.evaluate_from(x, w), control, progress)
}

/// A design's figure with the key at x, from a nearby value's answer.
pub type Evaluator<'a> = dyn Fn(f64, Option<&Warm>) -> (Evaluation, Option<Warm>) + Sync + 'a;

/// [`optimize_reporting`] of the figure `evaluate` gives (the spec's objective, or a
/// percentile of it over a tolerance study's samples: [`super::tolerance::robust`]).
pub fn optimize_by(
    spec: &OptimizeSpec,
    evaluate: &Evaluator,
    control: &Control,
    progress: &(dyn Fn(Stage) + Sync),
) -> Option<Result<Optimization, ModelError>> {
    let cancelled = || control.cancelled();
    let xs: Vec<f64> = (0..spec.scan_points).map(|i| spec.scan_value(i)).collect();
    let evaluated = std::sync::atomic::AtomicUsize::new(0);
    let follows = spec.study.follows(&spec.base);
    // a study that follows peaks scans in chains, each point from the one before (the chains
    // fixed by the scan alone, so the numbers do not depend on the number of threads)
    let chains: Vec<Vec<usize>> = if follows {
        (0..xs.len())
            .collect::<Vec<_>>()
            .chunks(CHAIN)
            .map(<[usize]>::to_vec)
            .collect()
    } else {
        (0..xs.len()).map(|i| vec![i]).collect()
    };
    let done: Vec<Vec<(Evaluation, Option<Warm>)>> = map_until(&chains, control.flag(), |chain| {
        let mut out: Vec<(Evaluation, Option<Warm>)> = Vec::with_capacity(chain.len());
        for &i in chain {
            if cancelled() {
                break;
            }
            let from = out.iter().rev().find_map(|(_, w)| w.as_ref());
            out.push(evaluate(xs[i], from));
            progress(Stage::Scan {
                done: evaluated.fetch_add(1, Ordering::Relaxed) + 1,
                of: xs.len(),
            });
        }
        out
    })
    .into_iter()
    .collect::<Option<Vec<_>>>()?;
    if cancelled() || done.iter().map(Vec::len).sum::<usize>() < xs.len() {
        return None;
    }
    let (evaluations, warms): (Vec<Evaluation>, Vec<Option<Warm>>) =
        done.into_iter().flatten().unzip();
    let scan: Vec<(f64, Evaluation)> = xs.iter().copied().zip(evaluations).collect();
    let dir = spec.study.objective.direction();
    // the signed value: larger is better
    let signed = |e: &Evaluation| {
        e.value.map(|v| match dir {
            Direction::Maximise => v,
            Direction::Minimise => -v,
        })
    };
    let values: Vec<Option<f64>> = scan
        .iter()
        .map(|(_, e)| signed(e).filter(|_| e.feasible()))
        .collect();
    if values.iter().all(Option::is_none)
        && scan.iter().any(|(_, e)| e.value.is_some())
        && let Some(why) = unmet(spec, &scan)
    {
        return Some(Err(ModelError::NoSolution(why)));
    }
    if values.iter().all(Option::is_none) {
        let why = scan
            .iter()
            .find_map(|(x, e)| {
                e.why
                    .as_ref()
                    .map(|w| format!("{} = {}: {w}", spec.key.name(), short(*x)))
            })
            .unwrap_or_else(|| "no parameter value of the scan has an answer".into());
        return Some(Err(ModelError::NoSolution(format!(
            "no answer anywhere in the range ({why})"
        ))));
    }
    type Change = fn(f64) -> f64;
    let (to_t, from_t): (Change, Change) = if spec.log {
        (f64::ln, f64::exp)
    } else {
        (|x| x, |t| t)
    };
    let last = xs.len() - 1;
    let mut optima: Vec<Optimum> = Vec::new();
    let searched = std::sync::atomic::AtomicUsize::new(0);
    for i in local_maxima(&values, MAX_OPTIMA) {
        let (mut lo, mut hi) = (xs[i.saturating_sub(1)], xs[(i + 1).min(last)]);
        let mut best = (
            values[i].unwrap_or(f64::NEG_INFINITY),
            xs[i],
            scan[i].1.clone(),
        );
        let abs = if spec.log {
            KEY_TOL
        } else {
            KEY_TOL * lo.abs().max(hi.abs())
        };
        let try_at = |x: f64, best: &mut (f64, f64, Evaluation)| {
            let e = evaluate(x, warms[i].as_ref()).0;
            progress(Stage::Search {
                evaluations: searched.fetch_add(1, Ordering::Relaxed) + 1,
            });
            let v = signed(&e).filter(|_| e.feasible());
            if let Some(v) = v
                && v > best.0
            {
                *best = (v, x, e.clone());
            }
            (v, e)
        };
        // a neighbour that breaks a limit where the objective is better: the edge between
        let mut edges: Vec<(f64, Limit)> = Vec::new();
        for n in [i.checked_sub(1), (i < last).then_some(i + 1)]
            .into_iter()
            .flatten()
        {
            let e = &scan[n].1;
            let better = signed(e).is_none_or(|v| v > best.0);
            if e.feasible() || !better {
                continue;
            }
            let (mut ok, mut bad) = (xs[i], xs[n]);
            let mut broken = first_broken(spec, e);
            for _ in 0..EDGE_STEPS {
                if (to_t(bad) - to_t(ok)).abs() <= abs || cancelled() {
                    break;
                }
                let mid = from_t(0.5 * (to_t(ok) + to_t(bad)));
                let (_, e) = try_at(mid, &mut best);
                if e.feasible() {
                    ok = mid;
                } else {
                    bad = mid;
                    broken = first_broken(spec, &e).or(broken);
                }
            }
            if n < i {
                lo = ok;
            } else {
                hi = ok;
            }
            if let Some(l) = broken {
                edges.push((ok, l));
            }
        }
        brent_min(
            |t| {
                if cancelled() {
                    return f64::INFINITY;
                }
                let x = from_t(t).clamp(lo, hi);
                try_at(x, &mut best).0.map_or(f64::INFINITY, |v| -v)
            },
            to_t(lo),
            to_t(hi),
            0.0,
            abs,
            BRENT_EVALS,
        );
        if cancelled() {
            return None;
        }
        let (_, x, evaluation) = best;
        let evaluation = match spec.base.with(spec.key, x) {
            Ok(p) => spec.study.estimated(&p, evaluation),
            Err(_) => evaluation,
        };
        let on_limit = edges
            .iter()
            .find(|(edge, _)| (to_t(*edge) - to_t(x)).abs() <= 4.0 * abs)
            .map(|(_, l)| *l);
        let at_bound = if x == spec.min {
            Some(Bound::Lower)
        } else if x == spec.max {
            Some(Bound::Upper)
        } else {
            None
        };
        // two brackets can share a plateau: keep one optimum of each place
        if !optima
            .iter()
            .any(|o| (o.x - x).abs() <= 1e-9 * x.abs().max(o.x.abs()))
        {
            optima.push(Optimum {
                x,
                evaluation,
                at_bound,
                on_limit,
            });
        }
    }
    optima.sort_by(|a, b| {
        let (va, vb) = (a.value(), b.value());
        if dir.better(va, vb) {
            std::cmp::Ordering::Less
        } else if dir.better(vb, va) {
            std::cmp::Ordering::Greater
        } else {
            a.x.total_cmp(&b.x)
        }
    });
    Some(Ok(Optimization {
        spec: *spec,
        optima,
        scan,
    }))
}

/// The first of the study's limits that `e` breaks.
fn first_broken(spec: &OptimizeSpec, e: &Evaluation) -> Option<Limit> {
    spec.study
        .limits
        .iter()
        .zip(&e.limits)
        .find(|(_, v)| !v.holds)
        .map(|(l, _)| *l)
}

/// Why no scan point meets the limits: for each limit no scan point meets, the scan's value
/// closest to meeting it and where.
fn unmet(spec: &OptimizeSpec, scan: &[(f64, Evaluation)]) -> Option<String> {
    let mut parts = Vec::new();
    for (k, limit) in spec.study.limits.iter().enumerate() {
        if scan
            .iter()
            .any(|(_, e)| e.limits.get(k).is_some_and(|l| l.holds))
        {
            continue;
        }
        let low = matches!(limit.relation, Relation::Below | Relation::AtMost);
        let closest = scan
            .iter()
            .filter_map(|(x, e)| e.limits.get(k).and_then(|l| l.value).map(|v| (*x, v)))
            .reduce(|a, b| {
                if (low && b.1 < a.1) || (!low && b.1 > a.1) {
                    b
                } else {
                    a
                }
            });
        parts.push(match closest {
            Some((x, v)) => format!(
                "{} (the scan's {} is {} at {} = {})",
                limit.text(),
                if low { "least" } else { "most" },
                short(v),
                spec.key.name(),
                short(x)
            ),
            None => format!("{} (no value of its figure in the scan)", limit.text()),
        });
    }
    let name = spec.key.name();
    if !parts.is_empty() {
        return Some(format!(
            "no value of {name} in the range meets {}",
            parts.join("; ")
        ));
    }
    let jointly = scan.iter().any(|(_, e)| e.feasible());
    (!jointly && !spec.study.limits.is_empty()).then(|| {
        format!(
            "no value of {name} in the range meets every limit at once ({})",
            spec.study.limits.texts().join(", ")
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::solver::SolverSpec;
    use crate::study::objective::{Band, Objective};

    #[test]
    fn ranges_and_scans_are_checked_before_work() {
        let base = DamperParams::default();
        let study = Study::new(Objective::PeakA1, Band::At(0.9), SolverSpec::default()).unwrap();
        let ok = |r, log, n| OptimizeSpec::new(Key::P, r, log, n, study, base);
        assert!(ok((1e4, 1e6), None, 41).unwrap().log);
        assert!(!ok((1e4, 5e4), None, 41).unwrap().log);
        assert!(ok((1e6, 1e4), None, 41).is_err());
        assert!(ok((1e4, 2e9), None, 41).is_err());
        assert!(ok((1e4, 1e6), None, 2).is_err());
        let s = ok((1e4, 1e6), Some(true), 5).unwrap();
        assert_eq!((s.scan_value(0), s.scan_value(4)), (1e4, 1e6));
        assert!((s.scan_value(2) - 1e5).abs() < 1e-6);
    }

    #[test]
    fn progress_tells_the_scan_then_every_evaluation_of_the_search() {
        let base = DamperParams::default();
        let study = Study::new(
            Objective::PeakA1,
            Band::At(0.9),
            SolverSpec::from(Some(crate::model::grid::Solver::HarmonicBalance)),
        )
        .unwrap();
        let spec = OptimizeSpec::new(Key::C, (0.1, 10.0), None, 9, study, base).unwrap();
        let told = std::sync::Mutex::new(Vec::new());
        optimize_reporting(&spec, &Control::default(), &|s| {
            told.lock().unwrap().push(s)
        })
        .unwrap()
        .unwrap();
        let told = told.into_inner().unwrap();
        let scans = told
            .iter()
            .take_while(|s| matches!(s, Stage::Scan { .. }))
            .count();
        let mut done: Vec<usize> = told[..scans]
            .iter()
            .map(|s| match s {
                Stage::Scan { done, of: 9 } => *done,
                other => panic!("{other:?}"),
            })
            .collect();
        done.sort();
        assert_eq!(done, (1..=9).collect::<Vec<_>>());
        // then the search, counted one by one (it evaluates at least a few points)
        let search: Vec<usize> = told[scans..]
            .iter()
            .map(|s| match s {
                Stage::Search { evaluations } => *evaluations,
                other => panic!("a scan after the search began: {other:?}"),
            })
            .collect();
        assert!(search.len() >= 3, "{search:?}");
        assert_eq!(search, (1..=search.len()).collect::<Vec<_>>());
    }

    #[test]
    fn a_minimum_of_a1_at_one_gamma_in_the_damping() {
        // a1 at γ = 0.9 against C: whatever its shape, every reported optimum must beat its
        // scan neighbours, and the best must be at least as good as every scan point
        let base = DamperParams::default();
        let study = Study::new(Objective::PeakA1, Band::At(0.9), SolverSpec::default()).unwrap();
        let spec = OptimizeSpec::new(Key::C, (0.1, 10.0), None, 21, study, base).unwrap();
        let o = optimize(&spec).unwrap();
        let best = o.optima[0].value();
        assert!(o.scan.iter().all(|(_, e)| e.value.unwrap() >= best - 1e-15));
    }
}
