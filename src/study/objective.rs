//! Design figures: named scalar objectives of one parameter set, over a frequency band [γa, γb]
//! or at one γ, computed by the solver the user chose.
//!
//! A band figure is found by [`band_scan`]: a coarse log-spaced scan of the band (both ends
//! included), Brent's method on the best local maxima of the scan, and, for the closed form,
//! jump regions found from the quartic's turning points. The answer is the best point
//! evaluated, so it is never below a scan point, and a smooth peak is found to round-off. It is
//! confirmed by the solver's own `solve_at` (for the closed form: its roots checked in the four
//! equations, with the slow flow's stability), and says whether it can be trusted ([`Flags`]).
//!
//! With the closed form the scan and the refinement use the quartic's roots directly (the roots
//! `solve_at` returns, without its per-point check and stability), which makes a 256 × 256 map
//! a fraction of a second. First-harmonic balance scans with its `sweep` (which follows every
//! branch) and refines with `solve_at`.
//!
//! Multi-harmonic balance over a band does not solve points from cold
//! ([`crate::model::mhb::extremum`]): the band is traced once (a sweep's continuation, without
//! stability verdicts), each of its best local maxima is climbed along its branch by the secant
//! method on the objective's rate d/d ln γ (Newton on the balance plus that rate's root), and
//! Hill's verdict is taken at the answer alone. [`Study::evaluate_from`] then starts a nearby
//! parameter set (the next map cell, the next scan point of `optimize`) from these peaks: each
//! is solved from its neighbour's solution and climbed again, the band's two ends are solved
//! where no peak sits (the figure can rise to an end that neither the neighbour's peaks nor the
//! first harmonic's outline show), and the band is traced afresh
//! only where the first harmonic's outline of the band has a jump region or no answer, or a
//! peak cannot be solved ([`Search`] says which). A followed answer carries the `partial` flag
//! of the trace it descends from.

pub use super::figures::{Direction, OBJECTIVES, Objective, ObjectiveInfo};

use super::band_scan::{self, Candidate, FastScan, Scan};
use super::limits::{Limit, LimitValue, Limits};
use crate::format::short;
use crate::model::ModelError;
use crate::model::closed_form::ClosedForm;
use crate::model::grid::{GammaGrid, Point, Solver};
use crate::model::params::{Backbone, DamperParams};
use crate::model::solver::{SolverSpec, SteadySolver, solver_for};
use crate::model::steady::SteadyState;

/// Where in frequency an objective looks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Band {
    /// Every γ in [min, max].
    Range { min: f64, max: f64 },
    /// One frequency ratio.
    At(f64),
}

impl Default for Band {
    /// The sweep's default γ range.
    fn default() -> Self {
        let g = GammaGrid::default();
        Band::Range {
            min: g.min,
            max: g.max,
        }
    }
}

impl Band {
    /// Parses `GA:GB`.
    pub fn parse_range(text: &str) -> Result<Band, ModelError> {
        let bad = || ModelError::Malformed(format!("band '{text}' is not GA:GB (two γ values)"));
        let (a, b) = text.split_once(':').ok_or_else(bad)?;
        let num = |s: &str| s.trim().parse::<f64>().map_err(|_| bad());
        let band = Band::Range {
            min: num(a)?,
            max: num(b)?,
        };
        band.validate()?;
        Ok(band)
    }

    /// Parses one γ.
    pub fn parse_at(text: &str) -> Result<Band, ModelError> {
        let g = text
            .trim()
            .parse::<f64>()
            .map_err(|_| ModelError::Malformed(format!("γ '{text}' is not a number")))?;
        let band = Band::At(g);
        band.validate()?;
        Ok(band)
    }

    pub fn validate(&self) -> Result<(), ModelError> {
        match *self {
            Band::Range { min, max } => {
                GammaGrid::new(min, max, 2, false)?;
            }
            Band::At(g) => {
                GammaGrid::single(g)?;
            }
        }
        Ok(())
    }
}

/// Why a figure may not be what it seems; a bit set, stored per map cell.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Flags(pub u8);

impl Flags {
    /// No steady state at all: no value (the reason is in `Evaluation::why`).
    pub const NO_ANSWER: Flags = Flags(1);
    /// Some γ of the band has no steady state (the solver failed or refused there).
    pub const PARTIAL: Flags = Flags(2);
    /// The microslip law at a state whose torque exceeds Ms: outside the law's validity.
    pub const GROSS_SLIP: Flags = Flags(4);
    /// Several steady states coexist in the band: a jump region, the response depends on history.
    pub const JUMP: Flags = Flags(8);
    /// The state at the answer is unstable (slow flow): not what the damper settles to.
    pub const UNSTABLE: Flags = Flags(16);
    /// Neither Hill's method nor a bounded simulation can tell whether the state at the answer
    /// attracts (a slowly decaying ring): it may not be what the damper settles to.
    pub const STABILITY_UNKNOWN: Flags = Flags(32);
    /// The design breaks a limit of the study (`--subject-to`), or a limit's figure has no
    /// answer: never chosen as an optimum.
    pub const INFEASIBLE: Flags = Flags(64);
    /// Where the band's best lies, multi-harmonic balance has no answer (the cap's stick–slip
    /// needs more harmonics than allowed): the value is the simulation's there.
    pub const SIMULATED: Flags = Flags(128);

    /// Each flag: its bit, its name in files and its meaning.
    pub const ALL: [(Flags, &'static str, &'static str); 8] = [
        (Flags::NO_ANSWER, "no-answer", "no steady state was found"),
        (
            Flags::PARTIAL,
            "partial",
            "some γ of the band has no steady state",
        ),
        (
            Flags::GROSS_SLIP,
            "gross-slip",
            "the microslip law past its validity: the loop torque exceeds Ms",
        ),
        (
            Flags::JUMP,
            "jump",
            "coexisting steady states (a jump region) in the band",
        ),
        (
            Flags::UNSTABLE,
            "unstable",
            "the state at the answer is unstable",
        ),
        (
            Flags::STABILITY_UNKNOWN,
            "stability-unknown",
            "whether the state at the answer is stable cannot be told",
        ),
        (
            Flags::INFEASIBLE,
            "infeasible",
            "the design breaks a limit (--subject-to), or a limit cannot be told",
        ),
        (
            Flags::SIMULATED,
            "simulated",
            "the value by the simulation, where multi-harmonic balance has no answer",
        ),
    ];

    pub fn contains(self, other: Flags) -> bool {
        self.0 & other.0 == other.0
    }

    pub fn insert(&mut self, other: Flags) {
        self.0 |= other.0;
    }

    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The flags that say the value may not be what it seems: all but breaking a limit and
    /// being the simulation's (the reference's, so no doubt on the value).
    pub fn doubts(self) -> Flags {
        Flags(self.0 & !(Flags::INFEASIBLE.0 | Flags::SIMULATED.0))
    }

    /// Whether any flag says the value may not be what it seems ([`Flags::doubts`]).
    pub fn doubtful(self) -> bool {
        !self.doubts().is_empty()
    }

    /// The names of the flags set.
    pub fn names(self) -> Vec<&'static str> {
        Flags::ALL
            .iter()
            .filter(|(f, _, _)| self.contains(*f))
            .map(|(_, n, _)| *n)
            .collect()
    }
}

/// How a band figure was found.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Search {
    /// A scan of the band (or one γ solved).
    #[default]
    Scanned,
    /// The peaks of a neighbouring parameter set followed (multi-harmonic balance).
    Followed,
    /// A neighbour's peaks could not be followed (the band's shape changed, or Newton failed):
    /// the band scanned afresh.
    Retraced,
}

impl Search {
    pub fn name(self) -> &'static str {
        match self {
            Search::Scanned => "scanned",
            Search::Followed => "followed",
            Search::Retraced => "retraced",
        }
    }
}

/// An objective's answer for one parameter set.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// `None` exactly when [`Flags::NO_ANSWER`] is set.
    pub value: Option<f64>,
    /// The γ where the value is attained.
    pub gamma: Option<f64>,
    pub flags: Flags,
    /// Why there is no answer, or where the band has none.
    pub why: Option<String>,
    pub search: Search,
    /// The solver's relative error estimate at the answer's state (multi-harmonic balance;
    /// see `SteadyState::error_estimate`).
    pub error_estimate: Option<f64>,
    /// Each of the study's limits for this design, in the study's order.
    pub limits: Vec<LimitValue>,
}

impl Evaluation {
    pub fn none(why: impl Into<String>) -> Evaluation {
        Evaluation {
            value: None,
            gamma: None,
            flags: Flags::NO_ANSWER,
            why: Some(why.into()),
            search: Search::Scanned,
            error_estimate: None,
            limits: Vec::new(),
        }
    }

    /// Whether the design meets every limit of its study (true where there are none).
    pub fn feasible(&self) -> bool {
        !self.flags.contains(Flags::INFEASIBLE)
    }
}

/// What one parameter set's band figures leave for a nearby one to start from (multi-harmonic
/// balance: the peaks and the band's shape of the objective and of each limit; see
/// [`crate::model::mhb::extremum`]).
#[derive(Clone, Debug)]
pub struct Warm {
    objective: Option<FigureWarm>,
    limits: Vec<Option<FigureWarm>>,
}

type FigureWarm = crate::model::mhb::extremum::Warm;

/// An objective over a band, by a solver, among the designs that meet its limits: what a map
/// computes for each parameter set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Study {
    pub objective: Objective,
    pub band: Band,
    pub solver: SolverSpec,
    /// Figures that must stay within bounds (`--subject-to`), over the same band by the same
    /// solver ([`super::limits`]).
    pub limits: Limits,
}

impl Study {
    /// Checks the combination (γ of the peak needs a band) and the band.
    pub fn new(objective: Objective, band: Band, solver: SolverSpec) -> Result<Study, ModelError> {
        band.validate()?;
        if objective == Objective::GammaPeakA1 && matches!(band, Band::At(_)) {
            return Err(ModelError::Malformed(
                "gamma-peak-a1 is the γ where a1 peaks in a band: give --band GA:GB, not --at"
                    .into(),
            ));
        }
        Ok(Study {
            objective,
            band,
            solver,
            limits: Limits::NONE,
        })
    }

    /// The study subject to `limits`; a limit on the γ of a peak needs a band, as the
    /// objective does.
    pub fn with_limits(self, limits: Limits) -> Result<Study, ModelError> {
        if matches!(self.band, Band::At(_))
            && limits.iter().any(|l| l.objective == Objective::GammaPeakA1)
        {
            return Err(ModelError::Malformed(
                "a limit on gamma-peak-a1 needs a band (--band GA:GB), not --at".into(),
            ));
        }
        Ok(Study { limits, ..self })
    }

    /// The study of one limit's figure: the same band and solver, no limits of its own.
    fn of_limit(&self, limit: &Limit) -> Study {
        Study {
            objective: limit.objective,
            limits: Limits::NONE,
            ..*self
        }
    }

    /// Fails where the chosen solver cannot handle `params` at all (e.g. the closed form with
    /// the capped backbone): an input error to report before any work.
    pub fn check(&self, params: &DamperParams) -> Result<(), ModelError> {
        params.validate()?;
        match solver_for(params, &self.solver) {
            Err(e @ (ModelError::Unsupported(_) | ModelError::UnknownVariant { .. })) => Err(e),
            _ => Ok(()),
        }
    }

    /// The objective for one parameter set, with its limits. Never panics, finishes in bounded
    /// time; where the model has no answer the evaluation says why.
    pub fn evaluate(&self, params: &DamperParams) -> Evaluation {
        self.evaluate_from(params, None).0
    }

    /// `e` with the error estimate of the state it was read off, where the solver makes one
    /// only on demand (the first harmonic's check would make a closed-form map 4.5 times as
    /// slow, so maps and scans go without): the state at `e`'s γ solved again.
    pub fn estimated(&self, params: &DamperParams, mut e: Evaluation) -> Evaluation {
        let (Some(_), Some(g), None) = (e.value, e.gamma, e.error_estimate) else {
            return e;
        };
        let Ok(solver) = solver_for(params, &self.solver) else {
            return e;
        };
        let point = solver.estimated(solver.solve_at(g));
        let answer = self.answer(&point, params.backbone, Flags::default(), None);
        if answer.value == e.value {
            e.error_estimate = answer.error_estimate;
        }
        e
    }

    /// The objective alone, computed afresh.
    fn figure(&self, params: &DamperParams) -> Evaluation {
        let solver = match solver_for(params, &self.solver) {
            Ok(s) => s,
            Err(e) => return Evaluation::none(e.to_string()),
        };
        let backbone = params.backbone;
        match self.band {
            Band::At(g) => {
                let point = solver.solve_at(g);
                self.answer(&point, backbone, Flags::default(), None)
            }
            Band::Range { min, max } => {
                let scan = if solver.kind() == Solver::ClosedForm {
                    match ClosedForm::new(params) {
                        Ok(cf) => FastScan::new(cf, params, self.objective).run(min, max),
                        Err(e) => return Evaluation::none(e.to_string()),
                    }
                } else {
                    band_scan::generic(&*solver, self.objective, min, max)
                };
                self.confirm(&*solver, scan, backbone)
            }
        }
    }

    /// Whether [`Study::evaluate_from`] gains from a neighbour's [`Warm`]: a band figure by
    /// multi-harmonic balance.
    ///
    /// Not the torque ratio under the capped law: its largest value is a plateau at exactly 1
    /// wherever the discs slip, which has no peak to climb, and a slipping stretch that opens
    /// elsewhere in the band is missed by following the old one (0.956 at p = 10⁵ followed from
    /// p = 8.9·10⁴, against 1 from a fresh trace).
    pub fn follows(&self, params: &DamperParams) -> bool {
        matches!(self.band, Band::Range { .. })
            && self.objective != Objective::Solutions
            && !(self.objective == Objective::PeakTorqueRatio
                && params.backbone == Backbone::Capped)
            && self.solver.resolve(params) == Solver::MultiHarmonic
    }

    /// [`Study::evaluate`], starting where it can from a nearby parameter set's peaks (`warm`),
    /// and what this one leaves for the next. Where the study does not follow peaks
    /// ([`Study::follows`]) the warm start is `None` and the answer is computed afresh.
    pub fn evaluate_from(
        &self,
        params: &DamperParams,
        warm: Option<&Warm>,
    ) -> (Evaluation, Option<Warm>) {
        let (mut e, objective) = self.figure_from(params, warm.and_then(|w| w.objective.as_ref()));
        let mut limits = Vec::with_capacity(self.limits.len());
        for (k, limit) in self.limits.iter().enumerate() {
            let from = warm.and_then(|w| w.limits.get(k)).and_then(Option::as_ref);
            let (l, w) = self.of_limit(limit).figure_from(params, from);
            let holds = limit.holds(l.value);
            if !holds {
                e.flags.insert(Flags::INFEASIBLE);
            }
            e.limits.push(LimitValue {
                value: l.value,
                gamma: l.gamma,
                holds,
            });
            limits.push(w);
        }
        let warm = (objective.is_some() || limits.iter().any(Option::is_some))
            .then_some(Warm { objective, limits });
        (e, warm)
    }

    /// The objective alone, from a nearby parameter set's peaks where it follows them.
    fn figure_from(
        &self,
        params: &DamperParams,
        warm: Option<&FigureWarm>,
    ) -> (Evaluation, Option<FigureWarm>) {
        let Band::Range { min, max } = self.band else {
            return (self.figure(params), None);
        };
        if !self.follows(params) {
            return (self.figure(params), None);
        }
        let solver = match crate::model::solver::multi_harmonic(params, self.solver.mhb) {
            Ok(s) => s,
            Err(e) => return (Evaluation::none(e.to_string()), None),
        };
        use crate::model::mhb::extremum::{Figure, band_peaks};
        let of_state = |s: &SteadyState| self.objective.of_state(s);
        let figure = match self.objective {
            Objective::PeakA1 | Objective::GammaPeakA1 => Figure::Twist(0),
            Objective::PeakA2 => Figure::Twist(1),
            _ => Figure::State(&of_state),
        };
        let found = band_peaks(&solver, figure, (min, max), warm);
        let mut flags = Flags::default();
        if found.partial {
            flags.insert(Flags::PARTIAL);
        }
        if found.most_states > 1 {
            flags.insert(Flags::JUMP);
        }
        if found.simulated {
            flags.insert(Flags::SIMULATED);
        }
        let search = if found.retraced {
            Search::Retraced
        } else if warm.is_some() {
            Search::Followed
        } else {
            Search::Scanned
        };
        let mut e = match &found.point {
            Some(point) => self.answer(point, params.backbone, flags, found.why.clone()),
            None => Evaluation::none(
                found
                    .why
                    .clone()
                    .unwrap_or_else(|| "no steady state anywhere in the band".into()),
            ),
        };
        e.search = search;
        (e, found.warm)
    }

    /// The answer from candidates (γ, the objective's value there) found by another search
    /// of the band (the GPU's), confirmed as a scan's are. Where several steady states coexist
    /// in the band, that search must say so: this one assumes there is one.
    pub fn confirm_candidates(
        &self,
        params: &DamperParams,
        candidates: &[(f64, f64)],
    ) -> Evaluation {
        let solver = match solver_for(params, &self.solver) {
            Ok(s) => s,
            Err(e) => return Evaluation::none(e.to_string()),
        };
        let mut scan = Scan {
            candidates: candidates
                .iter()
                .map(|&(gamma, value)| Candidate {
                    gamma,
                    value,
                    point: None,
                })
                .collect(),
            most_states: 1,
            ..Scan::default()
        };
        scan.candidates.sort_by(|a, b| {
            b.value
                .total_cmp(&a.value)
                .then(a.gamma.total_cmp(&b.gamma))
        });
        self.confirm(&*solver, scan, params.backbone)
    }

    /// The answer from a scan's candidates, each confirmed by the solver's `solve_at` (best
    /// first, until no candidate left can beat the best confirmed value).
    fn confirm(&self, solver: &dyn SteadySolver, scan: Scan, backbone: Backbone) -> Evaluation {
        let mut flags = Flags::default();
        if scan.partial {
            flags.insert(Flags::PARTIAL);
        }
        if scan.most_states > 1 {
            flags.insert(Flags::JUMP);
        }
        let none = |why: Option<String>| {
            Evaluation::none(why.unwrap_or_else(|| "no steady state anywhere in the band".into()))
        };
        if self.objective == Objective::Solutions {
            return match scan.most_states_at {
                Some(g) if scan.most_states > 0 => Evaluation {
                    value: Some(scan.most_states as f64),
                    gamma: Some(g),
                    flags,
                    why: scan.why,
                    search: Search::Scanned,
                    error_estimate: None,
                    limits: Vec::new(),
                },
                _ => none(scan.why),
            };
        }
        let mut best: Option<(f64, Point)> = None;
        let mut refused = None;
        let mut candidates = scan.candidates;
        let mut reserve = scan.reserve;
        loop {
            let c = match candidates.first() {
                Some(_) => candidates.remove(0),
                None => {
                    // every candidate confirmed or refused: the scan's points that could still
                    // beat the best confirmed value, best first
                    let floor = best.as_ref().map_or(f64::NEG_INFINITY, |(v, _)| *v);
                    reserve.retain(|(_, v)| *v > floor);
                    let Some(k) =
                        (0..reserve.len()).max_by(|&i, &j| reserve[i].1.total_cmp(&reserve[j].1))
                    else {
                        break;
                    };
                    let (gamma, value) = reserve.swap_remove(k);
                    Candidate {
                        gamma,
                        value,
                        point: None,
                    }
                }
            };
            if best.as_ref().is_some_and(|(v, _)| *v >= c.value) {
                // the candidates are sorted: none left can win
                candidates.clear();
                continue;
            }
            let point = c.point.unwrap_or_else(|| solver.solve_at(c.gamma));
            let v = band_scan::point_value(self.objective, &point);
            if v.is_none_or(|v| v < c.value * (1.0 - 1e-9)) {
                refused = refused.or(Some(c.gamma));
            }
            if let Some(v) = v
                && best.as_ref().is_none_or(|(b, _)| v > *b)
            {
                best = Some((v, point));
            }
        }
        let why = match refused {
            Some(g) => {
                flags.insert(Flags::PARTIAL);
                Some(format!(
                    "at γ = {}: the solver refused a steady state its scan had found (it fails \
                     the steady-state equations)",
                    short(g)
                ))
            }
            None => scan.why,
        };
        match best {
            Some((_, point)) => self.answer(&point, backbone, flags, why),
            None => none(why),
        }
    }

    /// The answer read off the steady states at one γ.
    fn answer(
        &self,
        point: &Point,
        backbone: Backbone,
        mut flags: Flags,
        why: Option<String>,
    ) -> Evaluation {
        let Some(best) = point.solutions.iter().max_by(|a, b| {
            self.objective
                .of_state(a)
                .total_cmp(&self.objective.of_state(b))
        }) else {
            let why = point
                .why
                .clone()
                .unwrap_or_else(|| format!("no steady state at γ = {}", short(point.gamma)));
            return Evaluation::none(why);
        };
        if point.solutions.len() > 1 {
            flags.insert(Flags::JUMP);
        }
        let value = match self.objective {
            Objective::Solutions => point.solutions.len() as f64,
            Objective::GammaPeakA1 => point.gamma,
            o => o.of_state(best),
        };
        if self.objective != Objective::Solutions {
            if backbone == Backbone::Microslip && !best.within_microslip {
                flags.insert(Flags::GROSS_SLIP);
            }
            match best.stable {
                Some(false) => flags.insert(Flags::UNSTABLE),
                None => flags.insert(Flags::STABILITY_UNKNOWN),
                Some(true) => {}
            }
        }
        Evaluation {
            value: Some(value),
            gamma: Some(point.gamma),
            flags,
            why,
            search: Search::Scanned,
            error_estimate: best.error_estimate,
            limits: Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_and_are_unique() {
        for info in &OBJECTIVES {
            assert_eq!(Objective::parse(info.name).unwrap(), info.objective);
            assert_eq!(info.objective.info().name, info.name);
        }
        assert!(Objective::parse("peak-a3").is_err());
    }

    #[test]
    fn bad_combinations_are_refused() {
        let spec = SolverSpec::default();
        assert!(Study::new(Objective::GammaPeakA1, Band::At(0.5), spec).is_err());
        assert!(Band::parse_range("2:1").is_err());
        assert!(Band::parse_range("0.1").is_err());
        assert!(Band::parse_at("1e9").is_err());
        let closed = SolverSpec::from(Some(Solver::ClosedForm));
        let s = Study::new(Objective::PeakA1, Band::default(), closed).unwrap();
        let capped = DamperParams {
            backbone: Backbone::Capped,
            ..Default::default()
        };
        assert!(s.check(&capped).is_err());
        assert!(s.check(&DamperParams::default()).is_ok());
    }
}
