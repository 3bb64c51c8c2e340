//! What the explorer remembers: the parameters, the family, the γ grid and the view settings.
//! Saved as TOML (atomically) and restored on the next start; a broken file is reported and
//! replaced by the paper's data, never half-applied.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::format::tidy_numbers;
use crate::format::units::{self, AmpUnit, XUnit};
use crate::io::report;
use crate::model::grid::{CurveSpec, GammaGrid, Solver};
use crate::model::mhb::MhbSettings;
use crate::model::solver::SolverSpec;
use crate::model::{DamperParams, Key, ModelError};
use crate::study::sweep;
use crate::study::tolerance::Spread;

/// Which picture of the damper the lower row shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SchematicTab {
    /// The side section after the paper's Fig. 1, parts labelled.
    #[default]
    Section,
    /// The damper seen face-on: concentric rings.
    Front,
}

/// Which solver draws the curves.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SolverChoice {
    /// Multi-harmonic balance (the default); else the first harmonic (the closed form where it
    /// applies, and multi-harmonic balance anyway where only it is right: the cap with a mean
    /// torque). A file without it was written when the first harmonic was the default.
    #[serde(default)]
    pub multi: bool,
    /// The highest harmonic kept (multi-harmonic only); `None`: chosen per point to `tol`.
    pub harmonics: Option<usize>,
    pub tol: f64,
}

impl Default for SolverChoice {
    fn default() -> Self {
        SolverChoice {
            multi: true,
            ..SolverChoice::legacy()
        }
    }
}

impl SolverChoice {
    /// What a state file or link written before multi-harmonic balance became the default
    /// meant by saying nothing: the first harmonic.
    pub fn legacy() -> SolverChoice {
        SolverChoice {
            multi: false,
            harmonics: None,
            tol: MhbSettings::default().tol,
        }
    }

    /// The note for a state opened with the first harmonic (a file or link that chose it, or was
    /// written when it was the default).
    pub fn note(&self) -> Option<&'static str> {
        (!self.multi).then_some(
            "opened with the first harmonic, as it was saved; multi-harmonic balance, which \
             agrees with the simulation, is one click away (Model: multi-harmonic, in the panel)",
        )
    }

    pub fn spec(&self) -> SolverSpec {
        SolverSpec {
            kind: self.multi.then_some(Solver::MultiHarmonic),
            first_harmonic: !self.multi,
            mhb: MhbSettings {
                harmonics: self.harmonics,
                tol: self.tol,
                ..MhbSettings::default()
            },
        }
    }
}

/// A family of curves: one parameter and its values (SI units).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Family {
    pub key: String,
    pub values: Vec<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AppState {
    pub params: DamperParams,
    pub family: Option<Family>,
    pub gamma_min: f64,
    pub gamma_max: f64,
    pub gamma_points: usize,
    pub log_gamma: bool,
    pub log_amplitude: bool,
    pub show_a1: bool,
    pub show_a2: bool,
    pub selected_gamma: f64,
    pub dark: bool,
    pub animate: bool,
    /// The frequency axis: γ, Hz, or rpm of engine order `order`.
    pub x_unit: XUnit,
    pub order: f64,
    pub amp_unit: AmpUnit,
    pub schematic: SchematicTab,
    /// Absent from a file written before the solver was saved: the first harmonic it meant.
    #[serde(default = "SolverChoice::legacy")]
    pub solver: SolverChoice,
    /// With multi-harmonic balance: the paper's first harmonic of the same inputs drawn faded
    /// behind the accurate curves.
    pub first_harmonic_overlay: bool,
    /// The parameters' scatter for a tolerance study, by key: `mu = "uniform:25%"` (the
    /// `[spread]` table; `tolerance --spread mu=uniform:25%` on the command line).
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub spread: BTreeMap<String, String>,
}

impl Default for AppState {
    fn default() -> Self {
        AppState {
            params: DamperParams::default(),
            family: None,
            gamma_min: 0.05,
            gamma_max: 5.0,
            gamma_points: 500,
            log_gamma: false,
            log_amplitude: true,
            show_a1: true,
            show_a2: true,
            selected_gamma: 0.9,
            dark: true,
            animate: true,
            x_unit: XUnit::Gamma,
            order: 2.0,
            amp_unit: AmpUnit::Ratio,
            schematic: SchematicTab::Section,
            solver: SolverChoice::default(),
            first_harmonic_overlay: false,
            spread: BTreeMap::new(),
        }
    }
}

/// The largest state file read (1 MiB): the explorer writes a few hundred bytes, and a parser
/// fed a huge file (50 MiB of `[`) takes gigabytes before it fails.
pub const STATE_FILE_LIMIT: u64 = 1 << 20;

/// Most γ points and most curves of a family the explorer solves on every change.
pub const MAX_POINTS: usize = 20_000;
pub const MAX_CURVES: usize = 12;

/// The inputs of a solve: what must change for the curves to change.
#[derive(Clone, Debug, PartialEq)]
pub struct SolveInputs {
    pub specs: Vec<CurveSpec>,
    pub grid: GammaGrid,
    pub solver: SolverSpec,
}

impl AppState {
    pub fn grid(&self) -> Result<GammaGrid, ModelError> {
        GammaGrid::new(
            self.gamma_min,
            self.gamma_max,
            self.gamma_points,
            self.log_gamma,
        )
    }

    /// One curve for the current parameters, or one per value of the family.
    pub fn specs(&self) -> Result<Vec<CurveSpec>, ModelError> {
        self.params.validate()?;
        match &self.family {
            Some(f) if !f.values.is_empty() => {
                // labelled as the slider shows the value
                let key = Key::parse(&f.key)?;
                let sc = key.ui();
                let mut specs = sweep::family(&self.params, key, &f.values)?;
                for (c, v) in specs.iter_mut().zip(&f.values) {
                    c.label = format!("{} = {}", key.info().symbol, sc.show(*v));
                }
                Ok(specs)
            }
            _ => Ok(vec![CurveSpec {
                label: "current".into(),
                params: self.params,
            }]),
        }
    }

    /// The spreads of the `[spread]` table, checked against the parameters, in key order.
    pub fn spreads(&self) -> Result<Vec<Spread>, ModelError> {
        let texts: Vec<String> = self
            .spread
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect();
        let spreads = Spread::parse_all(&texts)?;
        for s in &spreads {
            s.marginal(&self.params)?;
        }
        Ok(spreads)
    }

    pub fn solve_inputs(&self) -> Result<SolveInputs, ModelError> {
        Ok(SolveInputs {
            specs: self.specs()?,
            grid: self.grid()?,
            solver: self.solver.spec(),
        })
    }

    /// Fails, saying why, where some curve of the state has no solver at all (a shaft twisted
    /// past the model's small twists, a mean torque beyond Ms): a link or a picture of such a
    /// state would show nothing but the refusal.
    pub fn check_solvable(&self) -> Result<(), ModelError> {
        let inputs = self.solve_inputs()?;
        for c in &inputs.specs {
            crate::model::solver::solver_for(&c.params, &inputs.solver)?;
        }
        Ok(())
    }

    /// Loads a preset: the paper's data with the preset's parameters (keeping the variant
    /// switches) and its family.
    pub fn apply_preset(&mut self, name: &str) -> Result<(), ModelError> {
        let p = sweep::preset(name)?;
        let coupling = self.params.coupling;
        let backbone = self.params.backbone;
        self.params = p.base(&DamperParams {
            coupling,
            backbone,
            ..DamperParams::default()
        })?;
        self.family = p.vary.map(|key| Family {
            key,
            values: p.values.clone(),
        });
        Ok(())
    }

    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_default()
    }

    pub fn from_toml(text: &str) -> Result<AppState, String> {
        // toml echoes a number as Display writes it: 1e107 with 108 digits
        let state: AppState = toml::from_str(text).map_err(|e| tidy_numbers(e.message()))?;
        state.validated()
    }

    /// The state if every part of it can be shown (the selected γ clamped into the range), or
    /// the first thing wrong with it.
    pub fn validated(self) -> Result<AppState, String> {
        let state = self;
        state.params.validate().map_err(|e| e.to_string())?;
        units::check_order(state.order)?;
        state
            .solver
            .spec()
            .mhb
            .validate()
            .map_err(|e| e.to_string())?;
        state.grid().map_err(|e| e.to_string())?;
        state.spreads().map_err(|e| format!("[spread]: {e}"))?;
        // the panel's limits: more would stall every frame that solves
        if state.gamma_points > MAX_POINTS {
            return Err(format!(
                "gamma_points = {} is more than the explorer draws ({MAX_POINTS})",
                state.gamma_points
            ));
        }
        if !state.selected_gamma.is_finite() {
            return Err(format!(
                "selected_gamma = {} is not a number",
                state.selected_gamma
            ));
        }
        let mut state = state;
        state.selected_gamma = state.selected_gamma.clamp(state.gamma_min, state.gamma_max);
        if let Some(f) = &state.family {
            Key::parse(&f.key).map_err(|e| e.to_string())?;
            if f.values.len() > MAX_CURVES {
                return Err(format!(
                    "a family of {} curves is more than the explorer draws ({MAX_CURVES})",
                    f.values.len()
                ));
            }
            for &v in &f.values {
                state
                    .params
                    .with(Key::parse(&f.key).map_err(|e| e.to_string())?, v)
                    .map_err(|e| e.to_string())?;
            }
        }
        Ok(state)
    }

    pub fn save(&self, path: &Path) -> Result<(), String> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        }
        report::write_atomic(path, self.to_toml().as_bytes())
            .map_err(|e| format!("cannot write {}: {e}", path.display()))
    }

    /// Reads a state file; one larger than [`STATE_FILE_LIMIT`] is refused unread.
    pub fn load(path: &Path) -> Result<AppState, String> {
        let text = crate::io::files::read_limited(path, STATE_FILE_LIMIT)?;
        AppState::from_toml(&text)
            .map_err(|e| format!("{} is not a parameter set: {e}", path.display()))
    }
}

/// Where the last state lives: `$DAMPER_EXPLORER_STATE`, else the user's config folder.
pub fn state_path() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("DAMPER_EXPLORER_STATE") {
        return Some(PathBuf::from(p));
    }
    let base = std::env::var_os("XDG_CONFIG_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".config")))?;
    Some(base.join("damper-explorer").join("state.toml"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spreads_are_saved_as_a_table_and_a_broken_one_refuses_the_file() {
        let mut s = AppState::default();
        s.spread.insert("mu".into(), "uniform:25%".into());
        s.spread.insert("h1".into(), "uniform:0.00005".into());
        let text = s.to_toml();
        assert!(text.contains("[spread]"), "{text}");
        let back = AppState::from_toml(&text).unwrap();
        assert_eq!(back, s);
        assert_eq!(back.spreads().unwrap().len(), 2);
        // a file without the table has no spreads
        let plain = AppState::from_toml(&AppState::default().to_toml()).unwrap();
        assert!(plain.spread.is_empty());
        for bad in [
            "[spread]\nmu = \"gauss:5%\"\n",
            "[spread]\nzz = \"normal:5%\"\n",
            "[spread]\nmm = \"lognormal:5%\"\n",
            "[spread]\nmu = 5\n",
        ] {
            let e = AppState::from_toml(bad).unwrap_err();
            assert!(!e.is_empty(), "{bad}");
        }
    }

    /// A tour's transition passes through values like 63962.590614671775 N/m²: the legend
    /// shows them rounded, in the slider's unit, with a multiplication sign before a power of
    /// ten and no unit sign for a dimensionless key.
    #[test]
    fn family_labels_are_rounded_in_the_slider_s_units() {
        let mut s = AppState {
            family: Some(Family {
                key: "p".into(),
                values: vec![63962.590614671775, 0.6e5, 1.25e5],
            }),
            ..AppState::default()
        };
        let labels = |s: &AppState| -> Vec<String> {
            s.specs().unwrap().into_iter().map(|c| c.label).collect()
        };
        assert_eq!(
            labels(&s),
            [
                "p = 0.640 × 10⁵ N/m²",
                "p = 0.60 × 10⁵ N/m²",
                "p = 1.25 × 10⁵ N/m²"
            ]
        );
        s.family = Some(Family {
            key: "mu".into(),
            values: vec![0.24, 0.3412345],
        });
        assert_eq!(labels(&s), ["μ = 0.24", "μ = 0.341"]);
        s.family = Some(Family {
            key: "c".into(),
            values: vec![1.0691331726639464],
        });
        assert_eq!(labels(&s), ["C = 1.07 N m s"]);
    }

    #[test]
    fn state_round_trips_through_toml() {
        let mut s = AppState::default();
        s.apply_preset("fig5").unwrap();
        s.params.c = 1.7;
        let back = AppState::from_toml(&s.to_toml()).unwrap();
        assert_eq!(back, s);
    }

    #[test]
    fn broken_files_are_reported() {
        for text in [
            "params = 3",
            "[params]\np = -1.0",
            "gamma_points = 0",
            "[family]\nkey = \"zz\"\nvalues = [1.0]",
            "nonsense ===",
        ] {
            assert!(AppState::from_toml(text).is_err(), "{text}");
        }
    }
}
