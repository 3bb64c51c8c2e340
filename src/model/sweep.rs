//! Frequency sweeps and parameter families (the paper's Figs. 3–6).

use rayon::prelude::*;
use serde::Deserialize;

use super::ModelError;
use super::closed_form::ClosedForm;
use super::harmonic;
use super::params::{Backbone, Coupling, DamperParams, Derived, Key};
use super::steady::SteadyState;

/// A grid of frequency ratios γ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GammaGrid {
    pub min: f64,
    pub max: f64,
    pub n: usize,
    pub log: bool,
}

impl Default for GammaGrid {
    fn default() -> Self {
        GammaGrid {
            min: 0.05,
            max: 5.0,
            n: 500,
            log: false,
        }
    }
}

impl GammaGrid {
    pub const MAX_POINTS: usize = 1_000_000;
    pub const MAX_GAMMA: f64 = 1e6;

    pub fn new(min: f64, max: f64, n: usize, log: bool) -> Result<GammaGrid, ModelError> {
        let g = GammaGrid { min, max, n, log };
        g.validate()?;
        Ok(g)
    }

    /// Parses `MIN:MAX:N`.
    pub fn parse(text: &str, log: bool) -> Result<GammaGrid, ModelError> {
        let bad = || ModelError::Malformed(format!("γ range '{text}' is not MIN:MAX:N"));
        let mut it = text.split(':');
        let (Some(a), Some(b), Some(c), None) = (it.next(), it.next(), it.next(), it.next()) else {
            return Err(bad());
        };
        let min: f64 = a.trim().parse().map_err(|_| bad())?;
        let max: f64 = b.trim().parse().map_err(|_| bad())?;
        let n: usize = c.trim().parse().map_err(|_| bad())?;
        GammaGrid::new(min, max, n, log)
    }

    pub fn validate(&self) -> Result<(), ModelError> {
        if !(self.min.is_finite() && self.max.is_finite() && self.min > 0.0) {
            return Err(ModelError::Malformed(format!(
                "γ range {}:{} must be finite and positive",
                self.min, self.max
            )));
        }
        if self.max < self.min || (self.n > 1 && self.max == self.min) {
            return Err(ModelError::Malformed(format!(
                "γ range {}:{} is empty (MIN must be below MAX)",
                self.min, self.max
            )));
        }
        if self.max > Self::MAX_GAMMA {
            return Err(ModelError::Malformed(format!(
                "γ range {}:{} goes past γ = {:e}, beyond any damper",
                self.min,
                self.max,
                Self::MAX_GAMMA
            )));
        }
        if self.n == 0 || self.n > Self::MAX_POINTS {
            return Err(ModelError::Malformed(format!(
                "γ range needs between 1 and {} points, not {}",
                Self::MAX_POINTS,
                self.n
            )));
        }
        Ok(())
    }

    pub fn value(&self, i: usize) -> f64 {
        if self.n == 1 {
            return self.min;
        }
        let t = i as f64 / (self.n - 1) as f64;
        if self.log {
            (self.min.ln() + t * (self.max.ln() - self.min.ln())).exp()
        } else {
            self.min + t * (self.max - self.min)
        }
    }

    pub fn values(&self) -> Vec<f64> {
        (0..self.n).map(|i| self.value(i)).collect()
    }
}

/// Which steady-state solver produced a curve.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Solver {
    ClosedForm,
    HarmonicBalance,
}

impl Solver {
    pub fn name(self) -> &'static str {
        match self {
            Solver::ClosedForm => "closed-form",
            Solver::HarmonicBalance => "hb",
        }
    }

    pub fn parse(text: &str) -> Result<Solver, ModelError> {
        match text {
            "closed-form" => Ok(Solver::ClosedForm),
            "hb" => Ok(Solver::HarmonicBalance),
            _ => Err(ModelError::UnknownVariant {
                what: "solver",
                value: text.to_string(),
                allowed: "closed-form, hb",
            }),
        }
    }

    /// The closed form where it applies, harmonic balance elsewhere.
    pub fn default_for(params: &DamperParams) -> Solver {
        if params.coupling == Coupling::Printed && params.backbone == Backbone::Microslip {
            Solver::ClosedForm
        } else {
            Solver::HarmonicBalance
        }
    }
}

/// One curve to compute: a label and its parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct CurveSpec {
    pub label: String,
    pub params: DamperParams,
}

/// Every steady state found at one γ.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    pub gamma: f64,
    pub solutions: Vec<SteadyState>,
}

/// A computed resonance curve.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    pub label: String,
    pub params: DamperParams,
    pub derived: Derived,
    pub solver: Solver,
    pub points: Vec<Point>,
}

/// Solves one curve on a grid with the chosen solver (`None`: the default for its parameters).
pub fn solve_curve(
    spec: &CurveSpec,
    grid: &GammaGrid,
    solver: Option<Solver>,
) -> Result<Curve, ModelError> {
    grid.validate()?;
    let derived = spec.params.derived()?;
    let solver = solver.unwrap_or_else(|| Solver::default_for(&spec.params));
    let points = match solver {
        Solver::ClosedForm => {
            let cf = ClosedForm::new(&spec.params)?;
            // stability comes from the same slow flow as for harmonic balance
            let hb = harmonic::Hb::new(&spec.params)?;
            cf.roots_along((0..grid.n).map(|i| grid.value(i)))
                .map(|(gamma, q, roots)| {
                    let mut solutions = cf.states(&q, &roots);
                    for s in &mut solutions {
                        s.stable = hb.stability(&hb.vector_of(s), s.omega);
                    }
                    Point { gamma, solutions }
                })
                .collect()
        }
        Solver::HarmonicBalance => harmonic::sweep(&spec.params, grid)?,
    };
    let curve = Curve {
        label: spec.label.clone(),
        params: spec.params,
        derived,
        solver,
        points,
    };
    if let Some(p) = curve
        .points
        .iter()
        .find(|p| p.solutions.iter().any(|s| !s.is_finite()))
    {
        return Err(ModelError::NoSolution(format!(
            "the solver lost accuracy at γ = {} (a non-finite amplitude); narrow the γ range or \
             change the parameters",
            p.gamma
        )));
    }
    Ok(curve)
}

/// Solves every curve of a family, the curves in parallel.
pub fn solve_family(
    specs: &[CurveSpec],
    grid: &GammaGrid,
    solver: Option<Solver>,
) -> Result<Vec<Curve>, ModelError> {
    specs
        .par_iter()
        .map(|s| solve_curve(s, grid, solver))
        .collect()
}

/// A named family of curves kept in `assets/presets.toml`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Preset {
    pub name: String,
    pub title: String,
    /// The parameter the family varies; none for a single curve.
    #[serde(default)]
    pub vary: Option<String>,
    #[serde(default)]
    pub values: Vec<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PresetFile {
    preset: Vec<Preset>,
}

const PRESETS_TOML: &str = include_str!("../../assets/presets.toml");

/// The presets shipped with the program.
pub fn presets() -> Result<Vec<Preset>, ModelError> {
    parse_presets(PRESETS_TOML)
}

pub fn parse_presets(text: &str) -> Result<Vec<Preset>, ModelError> {
    let file: PresetFile = toml::from_str(text)
        .map_err(|e| ModelError::Malformed(format!("broken preset file: {}", e.message())))?;
    for p in &file.preset {
        p.vary_key()?;
    }
    Ok(file.preset)
}

pub fn preset(name: &str) -> Result<Preset, ModelError> {
    let all = presets()?;
    let names: Vec<_> = all.iter().map(|p| p.name.clone()).collect();
    all.into_iter().find(|p| p.name == name).ok_or_else(|| {
        ModelError::Malformed(format!(
            "unknown preset '{name}' (known: {})",
            names.join(", ")
        ))
    })
}

impl Preset {
    pub fn vary_key(&self) -> Result<Option<Key>, ModelError> {
        match &self.vary {
            None => Ok(None),
            Some(k) => {
                if self.values.is_empty() {
                    return Err(ModelError::Malformed(format!(
                        "preset '{}' varies {k} but gives no values",
                        self.name
                    )));
                }
                Key::parse(k).map(Some)
            }
        }
    }

    /// The curves of this preset, starting from `base` and then applying `overrides`
    /// (`KEY=VALUE` each) to every curve.
    pub fn curves(
        &self,
        base: &DamperParams,
        overrides: &[String],
    ) -> Result<Vec<CurveSpec>, ModelError> {
        let finish = |mut params: DamperParams, label: String| {
            for o in overrides {
                params.apply_assignment(o)?;
            }
            params.validate()?;
            Ok(CurveSpec { label, params })
        };
        let vary = self.vary_key()?;
        if let Some(k) = vary {
            // overriding the varied key would give identical curves under the family's labels
            for o in overrides {
                if o.split_once('=')
                    .is_some_and(|(name, _)| name.trim() == k.name())
                {
                    return Err(ModelError::Malformed(format!(
                        "--set {} conflicts with preset '{}', which varies {}",
                        o,
                        self.name,
                        k.name()
                    )));
                }
            }
        }
        match vary {
            None => Ok(vec![finish(*base, self.title.clone())?]),
            Some(key) => family(base, key, &self.values)?
                .into_iter()
                .map(|s| finish(s.params, s.label))
                .collect(),
        }
    }
}

/// One curve per value of `key`, other parameters as in `base`.
pub fn family(base: &DamperParams, key: Key, values: &[f64]) -> Result<Vec<CurveSpec>, ModelError> {
    let info = key.info();
    values
        .iter()
        .map(|&v| {
            Ok(CurveSpec {
                label: format!("{} = {} {}", info.symbol, v, info.unit),
                params: base.with(key, v)?,
            })
        })
        .collect()
}
