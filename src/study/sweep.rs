//! Frequency sweeps and parameter families (the paper's Figs. 3–6).

use rayon::prelude::*;
use serde::Deserialize;

use crate::model::ModelError;
use crate::model::grid::{Curve, CurveSpec, GammaGrid, Point};
use crate::model::params::{DamperParams, Key};
use crate::model::solver::{SolverSpec, SteadySolver, for_each_chunk, solve_curve_reporting};
use crate::numerics::control::Control;

/// Solves every curve of a family, the curves in parallel.
pub fn solve_family(
    specs: &[CurveSpec],
    grid: &GammaGrid,
    solver: &SolverSpec,
) -> Result<Vec<Curve>, ModelError> {
    solve_family_reporting(specs, grid, solver, &Control::default())
}

/// As [`solve_family`], counting the points by `control` as each chunk of any curve finishes:
/// from any thread, the count rising by a chunk at a time (its total: the points of every
/// curve).
pub fn solve_family_reporting(
    specs: &[CurveSpec],
    grid: &GammaGrid,
    solver: &SolverSpec,
    control: &Control,
) -> Result<Vec<Curve>, ModelError> {
    control.begin(specs.len().saturating_mul(grid.n));
    let points_done = |k: usize| control.count(k);
    specs
        .par_iter()
        .map(|s| solve_curve_reporting(s, grid, solver, &points_done))
        .collect()
}

/// Hands every point of a sweep to `sink` in order, computing chunks of the grid in parallel a
/// few at a time ([`for_each_chunk`]), so memory stays bounded whatever the grid's size, and
/// calls `chunk_done` after each chunk's points (a streamed output flushes there, so a reader
/// sees each chunk as it comes). Stops at the first error.
pub fn for_each_point<E>(
    solver: &dyn SteadySolver,
    grid: &GammaGrid,
    mut sink: impl FnMut(&Point) -> Result<(), E>,
    mut chunk_done: impl FnMut() -> Result<(), E>,
) -> Result<(), E> {
    for_each_chunk(solver.plan(grid).as_ref(), grid.n, |c| {
        c.iter().try_for_each(&mut sink)?;
        chunk_done()
    })
}

/// A named family of curves kept in `assets/presets.toml`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Preset {
    pub name: String,
    pub title: String,
    /// Parameters set on the paper's data first (`KEY=VALUE`, SI), as `--set` would.
    #[serde(default)]
    pub set: Vec<String>,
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

/// The largest preset file parsed (1 MiB): the shipped one is under 1 KiB.
pub const PRESET_FILE_LIMIT: usize = 1 << 20;

/// The presets of a preset file's text; a text above [`PRESET_FILE_LIMIT`] is refused unparsed.
pub fn parse_presets(text: &str) -> Result<Vec<Preset>, ModelError> {
    if text.len() > PRESET_FILE_LIMIT {
        return Err(ModelError::Malformed(format!(
            "a preset file of {} KiB is larger than the {} KiB one may have",
            text.len() / 1024,
            PRESET_FILE_LIMIT / 1024
        )));
    }
    let file: PresetFile = toml::from_str(text).map_err(|e| {
        let why = crate::format::tidy_numbers(e.message());
        ModelError::Malformed(format!("broken preset file: {}", why.trim()))
    })?;
    for p in &file.preset {
        p.vary_key()?;
        p.base(&DamperParams::default())?;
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

    /// `base` with the preset's own parameters set.
    pub fn base(&self, base: &DamperParams) -> Result<DamperParams, ModelError> {
        let mut p = *base;
        for a in &self.set {
            p.apply_assignment(a)
                .map_err(|e| ModelError::Malformed(format!("preset '{}': {e}", self.name)))?;
        }
        p.validate()?;
        Ok(p)
    }

    /// The curves of this preset, starting from `base` with the preset's own parameters, and
    /// then applying `overrides` (`KEY=VALUE` each) to every curve.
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
        let base = &self.base(base)?;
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
                // four significant digits: a tour's transition passes through values such as
                // 63962.590614671775, which a legend should not print in full
                label: format!(
                    "{} = {} {}",
                    info.symbol,
                    crate::format::approx(v),
                    info.unit
                ),
                params: base.with(key, v)?,
            })
        })
        .collect()
}
