//! Limits on design figures (`--subject-to`): a study minimises or maximises its objective
//! among the designs whose other figures stay within bounds, e.g. the lowest peak a1 with the
//! discs' heat at most 40 W, or without gross slip.
//!
//! A limit is a figure of [`super::figures`] over the study's own band, by the study's own
//! solver, compared with a number: `peak-heat-discs<=40`. `no-gross-slip` stands for
//! `peak-torque-ratio<1`: no state in the band reaches the slip torque Ms (under the capped
//! backbone a slipping loop's torque is Ms exactly, so the strict bound is the one that means
//! "never slips"). A design whose limit figure has no answer is not known to meet it and counts
//! as breaking it. Where a design breaks a limit its answer is flagged `infeasible`; maps never
//! choose such a cell as the best, and `optimize` looks for optima among feasible values only,
//! locating an optimum that sits on a limit's edge by bisection between the scan's last
//! feasible point and its first infeasible one.

use super::figures::Objective;
use crate::model::ModelError;

/// How a figure is compared with its bound.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Relation {
    Below,
    AtMost,
    AtLeast,
    Above,
}

impl Relation {
    pub const ALL: [Relation; 4] = [
        Relation::Below,
        Relation::AtMost,
        Relation::AtLeast,
        Relation::Above,
    ];

    /// The sign as a reader writes it: <, ≤, ≥, >.
    pub fn sign(self) -> &'static str {
        match self {
            Relation::Below => "<",
            Relation::AtMost => "≤",
            Relation::AtLeast => "≥",
            Relation::Above => ">",
        }
    }

    /// The sign as the command line takes it: <, <=, >=, >.
    pub fn symbol(self) -> &'static str {
        match self {
            Relation::Below => "<",
            Relation::AtMost => "<=",
            Relation::AtLeast => ">=",
            Relation::Above => ">",
        }
    }

    fn holds(self, v: f64, bound: f64) -> bool {
        match self {
            Relation::Below => v < bound,
            Relation::AtMost => v <= bound,
            Relation::AtLeast => v >= bound,
            Relation::Above => v > bound,
        }
    }
}

/// One limit: a figure, a relation and a bound (in the figure's unit).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limit {
    pub objective: Objective,
    pub relation: Relation,
    pub bound: f64,
}

impl Limit {
    /// The shorthand for "no state of the band reaches gross slip".
    pub const NO_GROSS_SLIP: Limit = Limit {
        objective: Objective::PeakTorqueRatio,
        relation: Relation::Below,
        bound: 1.0,
    };

    /// Parses `NAME<=VALUE` (or `<`, `>=`, `>`, `≤`, `≥`) or `no-gross-slip`.
    pub fn parse(text: &str) -> Result<Limit, ModelError> {
        let t = text.trim();
        if t == "no-gross-slip" {
            return Ok(Limit::NO_GROSS_SLIP);
        }
        let bad = || {
            ModelError::Malformed(format!(
                "limit '{t}' is not NAME<=VALUE, NAME>=VALUE (or < >) or no-gross-slip"
            ))
        };
        // the two-character operators first, so '<=' is not read as '<' and '=VALUE'
        let ops = [
            ("<=", Relation::AtMost),
            (">=", Relation::AtLeast),
            ("≤", Relation::AtMost),
            ("≥", Relation::AtLeast),
            ("<", Relation::Below),
            (">", Relation::Above),
        ];
        let (at, op, relation) = ops
            .iter()
            .filter_map(|&(op, r)| t.find(op).map(|at| (at, op, r)))
            .min_by_key(|&(at, op, _)| (at, std::cmp::Reverse(op.len())))
            .ok_or_else(bad)?;
        let (name, value) = (t[..at].trim(), t[at + op.len()..].trim());
        let objective = Objective::parse(name)?;
        let bound: f64 = value.parse().map_err(|_| {
            ModelError::Malformed(format!("limit '{t}': '{value}' is not a number"))
        })?;
        if !bound.is_finite() {
            return Err(ModelError::Malformed(format!(
                "limit '{t}': the bound must be a finite number"
            )));
        }
        Ok(Limit {
            objective,
            relation,
            bound,
        })
    }

    /// Whether a design whose figure is `value` meets the limit; no value does not.
    pub fn holds(&self, value: Option<f64>) -> bool {
        value.is_some_and(|v| self.relation.holds(v, self.bound))
    }

    /// The limit as it is written on the command line (and read back from files).
    pub fn text(&self) -> String {
        if *self == Limit::NO_GROSS_SLIP {
            return "no-gross-slip".into();
        }
        format!(
            "{}{}{}",
            self.objective.name(),
            self.relation.symbol(),
            crate::format::short(self.bound)
        )
    }
}

/// A study's limits, at most [`Limits::MAX`] (a study stays a small value that maps and
/// optimisations copy).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Limits {
    list: [Option<Limit>; Limits::MAX],
}

impl Limits {
    pub const MAX: usize = 4;
    pub const NONE: Limits = Limits {
        list: [None; Limits::MAX],
    };

    pub fn new(limits: &[Limit]) -> Result<Limits, ModelError> {
        if limits.len() > Limits::MAX {
            return Err(ModelError::Malformed(format!(
                "at most {} limits (--subject-to), not {}",
                Limits::MAX,
                limits.len()
            )));
        }
        let mut out = Limits::NONE;
        for (slot, l) in out.list.iter_mut().zip(limits) {
            *slot = Some(*l);
        }
        Ok(out)
    }

    /// Parses each text with [`Limit::parse`].
    pub fn parse<S: AsRef<str>>(texts: &[S]) -> Result<Limits, ModelError> {
        let list = texts
            .iter()
            .map(|t| Limit::parse(t.as_ref()))
            .collect::<Result<Vec<_>, _>>()?;
        Limits::new(&list)
    }

    pub fn iter(&self) -> impl Iterator<Item = &Limit> {
        self.list.iter().flatten()
    }

    pub fn len(&self) -> usize {
        self.iter().count()
    }

    pub fn is_empty(&self) -> bool {
        self.list[0].is_none()
    }

    /// Each limit's [`Limit::text`].
    pub fn texts(&self) -> Vec<String> {
        self.iter().map(Limit::text).collect()
    }
}

/// A limit's figure for one design.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LimitValue {
    pub value: Option<f64>,
    pub gamma: Option<f64>,
    pub holds: bool,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_parse_and_print_back() {
        for text in [
            "peak-heat-discs<=40",
            "peak-a2>=0.001",
            "solutions<2",
            "gamma-peak-a1>1.5",
            "no-gross-slip",
        ] {
            assert_eq!(Limit::parse(text).unwrap().text(), text);
        }
        let l = Limit::parse(" peak-a1 ≤ 2.5e-1 ").unwrap();
        assert_eq!(
            (l.objective, l.relation, l.bound),
            (Objective::PeakA1, Relation::AtMost, 0.25)
        );
        for bad in [
            "peak-a1",
            "peak-a1=3",
            "peak-a9<=1",
            "peak-a1<=x",
            "peak-a1<=inf",
            "peak-a1<=NaN",
            "<=3",
        ] {
            assert!(Limit::parse(bad).is_err(), "{bad}");
        }
        assert!(Limits::parse(&["no-gross-slip"; 5]).is_err());
        assert_eq!(Limits::parse(&["no-gross-slip"; 4]).unwrap().len(), 4);
    }

    #[test]
    fn a_limit_holds_only_with_a_value_on_its_side() {
        let at_most = Limit::parse("peak-a1<=1").unwrap();
        assert!(at_most.holds(Some(1.0)) && !at_most.holds(Some(1.0 + 1e-12)));
        assert!(!at_most.holds(None) && !at_most.holds(Some(f64::NAN)));
        let slip = Limit::NO_GROSS_SLIP;
        assert!(slip.holds(Some(0.999)) && !slip.holds(Some(1.0)));
        let above = Limit::parse("work-discs>0.5").unwrap();
        assert!(above.holds(Some(0.6)) && !above.holds(Some(0.5)));
    }
}
