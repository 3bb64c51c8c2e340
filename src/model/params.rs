//! Damper parameters in SI units, their validation, and the derived quantities of model docs §3–5;
//! the one table of the keys (`KEYS`: name, symbol, SI unit, accepted range, and how the explorer
//! shows each, `UiScale`) and the panel's groups (`GROUPS`).

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::fmt;

use super::ModelError;
use crate::format::{approx, short, sig, tidy};

/// How the oil torque couples the ring to the rest of the drivetrain (model docs §2).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Coupling {
    /// The paper's eq. 2.1 as printed: torque C(φ22' − φ33') on bodies 1 and 3.
    #[default]
    Printed,
    /// Torque C(φ11' − φ33') between the housing (body 1) and the ring (body 3).
    Housing,
}

/// Shape of the friction element's first-loading curve (model docs §3).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Backbone {
    /// The paper's square-root law, unbounded.
    #[default]
    Microslip,
    /// The square-root law capped at the gross-slip torque Ms.
    Capped,
}

impl Coupling {
    pub const ALL: [Coupling; 2] = [Coupling::Printed, Coupling::Housing];
    pub fn name(self) -> &'static str {
        match self {
            Coupling::Printed => "printed",
            Coupling::Housing => "housing",
        }
    }
    pub fn explanation(self) -> &'static str {
        match self {
            Coupling::Printed => "as printed (eq. 2.1): oil torque C(φ22'−φ33') on bodies 1 and 3",
            Coupling::Housing => "ring in the housing's oil: torque C(φ11'−φ33') on bodies 1 and 3",
        }
    }
}

impl Backbone {
    pub const ALL: [Backbone; 2] = [Backbone::Microslip, Backbone::Capped];
    pub fn name(self) -> &'static str {
        match self {
            Backbone::Microslip => "microslip",
            Backbone::Capped => "capped",
        }
    }
    pub fn explanation(self) -> &'static str {
        match self {
            Backbone::Microslip => "the paper's √ law: torque grows without bound",
            Backbone::Capped => "√ law up to the full-slip torque Ms, then gross slip",
        }
    }
}

impl fmt::Display for Coupling {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl fmt::Display for Backbone {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Coupling {
    type Err = ModelError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Coupling::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| ModelError::UnknownVariant {
                what: "coupling",
                value: s.to_string(),
                allowed: "printed, housing",
            })
    }
}

impl std::str::FromStr for Backbone {
    type Err = ModelError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Backbone::ALL
            .into_iter()
            .find(|b| b.name() == s)
            .ok_or_else(|| ModelError::UnknownVariant {
                what: "backbone",
                value: s.to_string(),
                allowed: "microslip, capped",
            })
    }
}

/// Every numeric parameter, by the key the CLI, presets and files use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Key {
    P,
    Mu,
    C,
    M0,
    Mm,
    R,
    H1,
    H2,
    L,
    D,
    I1,
    I2,
    I3,
    G,
}

/// What a user needs to know about one parameter: its name, unit, meaning and allowed range.
#[derive(Clone, Copy, Debug)]
pub struct KeyInfo {
    pub key: Key,
    /// Name on the command line and in files.
    pub name: &'static str,
    pub symbol: &'static str,
    pub unit: &'static str,
    pub meaning: &'static str,
    /// Inclusive lower bound; `min_exclusive` makes it strict.
    pub min: f64,
    pub min_exclusive: bool,
    pub max: f64,
    /// True where the value is the paper's; false where model docs §6 chose it.
    pub from_paper: bool,
    /// How the panel, the map labels and the pictures show it.
    pub ui: UiScale,
}

/// How a parameter is shown: engineering unit, scale from SI, slider range (in that unit), log
/// slider.
#[derive(Clone, Copy, Debug)]
pub struct UiScale {
    pub unit: &'static str,
    pub factor: f64,
    pub min: f64,
    pub max: f64,
    pub log: bool,
}

impl UiScale {
    /// What follows a value in this unit: "× 10⁵ N/m²" for a unit that is a power of ten,
    /// nothing for a dimensionless one.
    pub fn suffix(&self) -> String {
        match self.unit {
            "–" => String::new(),
            u if u.starts_with("10") => format!(" × {u}"),
            u => format!(" {u}"),
        }
    }

    /// A value given in SI as its slider shows it, rounded to three significant digits where
    /// it needs more: "0.60 × 10⁵ N/m²", "0.24", "0.640 × 10⁵ N/m²" for 63962.59 N/m².
    pub fn show(&self, si: f64) -> String {
        let v = si * self.factor;
        let exact = tidy(v, 2);
        let digits = exact
            .trim_start_matches(['-', '0', '.'])
            .replace('.', "")
            .len();
        let text = if digits <= 3 { exact } else { sig(v, 3) };
        format!("{text}{}", self.suffix())
    }

    /// A value given in SI in this unit, to `digits` significant digits: "0.600 × 10⁵ N/m²"
    /// for 6·10⁴ N/m² to 3.
    pub fn sig(&self, si: f64, digits: usize) -> String {
        format!("{}{}", sig(si * self.factor, digits), self.suffix())
    }
}

/// The panel's groups of keys, in its order.
pub const GROUPS: [(&str, &[Key]); 6] = [
    ("Friction", &[Key::P, Key::Mu]),
    ("Oil", &[Key::C]),
    ("Load", &[Key::M0, Key::Mm]),
    ("Geometry", &[Key::R, Key::H1, Key::H2, Key::D, Key::L]),
    ("Inertias", &[Key::I1, Key::I2, Key::I3]),
    ("Material", &[Key::G]),
];

/// The accepted ranges (model docs §10): generous for any damper on any engine or test rig, and
/// such that every solver stays computable in f64 anywhere inside them (a property test samples
/// the whole box). The CLI, state files and the panel all check against this one table, and the
/// panel, the map labels and the pictures show each key in its `ui` scale.
pub const KEYS: [KeyInfo; 14] = [
    KeyInfo {
        key: Key::P,
        name: "p",
        symbol: "p",
        unit: "N/m²",
        meaning: "unit pressure between the discs",
        min: 1e2,
        min_exclusive: false,
        max: 1e8,
        from_paper: true,
        ui: UiScale {
            unit: "10⁵ N/m²",
            factor: 1e-5,
            min: 0.05,
            max: 10.0,
            log: true,
        },
    },
    KeyInfo {
        key: Key::Mu,
        name: "mu",
        symbol: "μ",
        unit: "–",
        meaning: "friction coefficient",
        min: 1e-3,
        min_exclusive: false,
        max: 2.0,
        from_paper: true,
        ui: UiScale {
            unit: "–",
            factor: 1.0,
            min: 0.01,
            max: 1.0,
            log: true,
        },
    },
    KeyInfo {
        key: Key::C,
        name: "c",
        symbol: "C",
        unit: "N m s",
        meaning: "viscous damping coefficient of the ring",
        min: 0.0,
        min_exclusive: false,
        max: 1e5,
        from_paper: false,
        ui: UiScale {
            unit: "N m s",
            factor: 1.0,
            min: 0.0,
            max: 1000.0,
            log: true,
        },
    },
    KeyInfo {
        key: Key::M0,
        name: "m0",
        symbol: "M0",
        unit: "N m",
        meaning: "amplitude of the engine torque",
        min: 1e-2,
        min_exclusive: false,
        max: 1e6,
        from_paper: true,
        ui: UiScale {
            unit: "N m",
            factor: 1.0,
            min: 1.0,
            max: 2000.0,
            log: true,
        },
    },
    KeyInfo {
        key: Key::Mm,
        name: "mm",
        symbol: "Mm",
        unit: "N m",
        meaning: "mean engine torque",
        min: -1e6,
        min_exclusive: false,
        max: 1e6,
        from_paper: false,
        ui: UiScale {
            unit: "N m",
            factor: 1.0,
            min: -500.0,
            max: 500.0,
            log: false,
        },
    },
    KeyInfo {
        key: Key::R,
        name: "r",
        symbol: "R",
        unit: "m",
        meaning: "outer radius of the friction discs",
        min: 1e-3,
        min_exclusive: false,
        max: 2.0,
        from_paper: true,
        ui: UiScale {
            unit: "mm",
            factor: 1e3,
            min: 10.0,
            max: 300.0,
            log: true,
        },
    },
    KeyInfo {
        key: Key::H1,
        name: "h1",
        symbol: "h1",
        unit: "m",
        meaning: "thickness of the discs",
        min: 1e-5,
        min_exclusive: false,
        max: 0.5,
        from_paper: true,
        ui: UiScale {
            unit: "mm",
            factor: 1e3,
            min: 0.3,
            max: 30.0,
            log: true,
        },
    },
    KeyInfo {
        key: Key::H2,
        name: "h2",
        symbol: "h2",
        unit: "m",
        meaning: "thickness of the plunger",
        min: 1e-5,
        min_exclusive: false,
        max: 0.5,
        from_paper: true,
        ui: UiScale {
            unit: "mm",
            factor: 1e3,
            min: 0.3,
            max: 30.0,
            log: true,
        },
    },
    KeyInfo {
        key: Key::L,
        name: "l",
        symbol: "l",
        unit: "m",
        meaning: "length of the damper shaft",
        min: 1e-4,
        min_exclusive: false,
        max: 10.0,
        from_paper: true,
        ui: UiScale {
            unit: "mm",
            factor: 1e3,
            min: 1.0,
            max: 300.0,
            log: true,
        },
    },
    KeyInfo {
        key: Key::D,
        name: "d",
        symbol: "d",
        unit: "m",
        meaning: "diameter of the damper shaft",
        min: 1e-4,
        min_exclusive: false,
        max: 2.0,
        from_paper: true,
        ui: UiScale {
            unit: "mm",
            factor: 1e3,
            min: 5.0,
            max: 300.0,
            log: true,
        },
    },
    KeyInfo {
        key: Key::I1,
        name: "i1",
        symbol: "I1",
        unit: "kg m²",
        meaning: "inertia of the driving part (plunger)",
        min: 1e-6,
        min_exclusive: false,
        max: 1e4,
        from_paper: true,
        ui: UiScale {
            unit: "kg m²",
            factor: 1.0,
            min: 1e-3,
            max: 10.0,
            log: true,
        },
    },
    KeyInfo {
        key: Key::I2,
        name: "i2",
        symbol: "I2",
        unit: "kg m²",
        meaning: "inertia of the friction discs",
        min: 1e-6,
        min_exclusive: false,
        max: 1e4,
        from_paper: true,
        ui: UiScale {
            unit: "kg m²",
            factor: 1.0,
            min: 1e-3,
            max: 10.0,
            log: true,
        },
    },
    KeyInfo {
        key: Key::I3,
        name: "i3",
        symbol: "I3",
        unit: "kg m²",
        meaning: "inertia of the ring in the oil",
        min: 1e-6,
        min_exclusive: false,
        max: 1e4,
        from_paper: true,
        ui: UiScale {
            unit: "kg m²",
            factor: 1.0,
            min: 1e-4,
            max: 10.0,
            log: true,
        },
    },
    KeyInfo {
        key: Key::G,
        name: "g",
        symbol: "G",
        unit: "Pa",
        meaning: "shear modulus of the discs and plunger",
        min: 1e8,
        min_exclusive: false,
        max: 1e12,
        from_paper: false,
        ui: UiScale {
            unit: "GPa",
            factor: 1e-9,
            min: 1.0,
            max: 400.0,
            log: true,
        },
    },
];

impl Key {
    pub fn info(self) -> &'static KeyInfo {
        KEYS.iter()
            .find(|i| i.key == self)
            .expect("KEYS lists every Key")
    }
    pub fn name(self) -> &'static str {
        self.info().name
    }
    /// How the explorer and the pictures show this key.
    pub fn ui(self) -> UiScale {
        self.info().ui
    }
    pub fn parse(name: &str) -> Result<Key, ModelError> {
        KEYS.iter()
            .find(|i| i.name == name)
            .map(|i| i.key)
            .ok_or_else(|| ModelError::UnknownKey(name.to_string()))
    }
}

/// The damper and its drivetrain, SI units throughout.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DamperParams {
    /// Unit pressure between the discs p [N/m²].
    pub p: f64,
    /// Friction coefficient μ [–].
    pub mu: f64,
    /// Viscous damping coefficient C [N m s].
    pub c: f64,
    /// Engine torque amplitude M0 [N m].
    pub m0: f64,
    /// Mean engine torque Mm [N m].
    pub mm: f64,
    /// Outer disc radius R \[m\].
    pub r: f64,
    /// Disc thickness h1 \[m\].
    pub h1: f64,
    /// Plunger thickness h2 \[m\].
    pub h2: f64,
    /// Damper shaft length l \[m\].
    pub l: f64,
    /// Damper shaft diameter d \[m\].
    pub d: f64,
    /// Inertia of the driving part I1 [kg m²].
    pub i1: f64,
    /// Inertia of the friction discs I2 [kg m²].
    pub i2: f64,
    /// Inertia of the ring I3 [kg m²].
    pub i3: f64,
    /// Shear modulus G \[Pa\].
    pub g: f64,
    pub coupling: Coupling,
    pub backbone: Backbone,
}

impl Default for DamperParams {
    /// The paper's data, with model docs §6's assumptions for G, C and Mm.
    fn default() -> Self {
        DamperParams {
            p: 0.6e5,
            mu: 0.20,
            c: 1.0,
            m0: 100.0,
            mm: 0.0,
            r: 0.08,
            h1: 0.003,
            h2: 0.006,
            l: 0.015,
            d: 0.055,
            i1: 0.35,
            i2: 0.09,
            i3: 0.002,
            g: 8.0e10,
            coupling: Coupling::Printed,
            backbone: Backbone::Microslip,
        }
    }
}

/// A mean torque on the discs below this share of their slip torque counts as none in the
/// balances: the drift and the shift of the motion it causes lie far below every solver's
/// tolerance, while the equations of the mean (and the ratchet's switch at gross slip) grow
/// singular as it vanishes: Newton stalled below about 10⁻¹² of Ms, where Mm = 0 answers.
/// The simulation keeps Mm as given.
pub const NEGLIGIBLE_MEAN_TORQUE: f64 = 1e-9;

impl DamperParams {
    pub fn get(&self, key: Key) -> f64 {
        match key {
            Key::P => self.p,
            Key::Mu => self.mu,
            Key::C => self.c,
            Key::M0 => self.m0,
            Key::Mm => self.mm,
            Key::R => self.r,
            Key::H1 => self.h1,
            Key::H2 => self.h2,
            Key::L => self.l,
            Key::D => self.d,
            Key::I1 => self.i1,
            Key::I2 => self.i2,
            Key::I3 => self.i3,
            Key::G => self.g,
        }
    }

    pub fn field_mut(&mut self, key: Key) -> &mut f64 {
        match key {
            Key::P => &mut self.p,
            Key::Mu => &mut self.mu,
            Key::C => &mut self.c,
            Key::M0 => &mut self.m0,
            Key::Mm => &mut self.mm,
            Key::R => &mut self.r,
            Key::H1 => &mut self.h1,
            Key::H2 => &mut self.h2,
            Key::L => &mut self.l,
            Key::D => &mut self.d,
            Key::I1 => &mut self.i1,
            Key::I2 => &mut self.i2,
            Key::I3 => &mut self.i3,
            Key::G => &mut self.g,
        }
    }

    /// Sets one parameter after checking it against its range.
    pub fn set(&mut self, key: Key, value: f64) -> Result<(), ModelError> {
        check(key.info(), value)?;
        *self.field_mut(key) = value;
        Ok(())
    }

    /// Parses `KEY=VALUE` (as on the command line) and applies it.
    pub fn apply_assignment(&mut self, text: &str) -> Result<(), ModelError> {
        let (name, value) = text
            .split_once('=')
            .ok_or_else(|| ModelError::Malformed(format!("'{text}' is not KEY=VALUE")))?;
        let key = Key::parse(name.trim())?;
        let text = value.trim();
        let value: f64 = text.parse().map_err(|_| {
            ModelError::Malformed(format!("'{text}' is not a number (for {})", key.name()))
        })?;
        // a number too large for f64 is said as written, not as "inf"
        if value.is_infinite() && !text.to_ascii_lowercase().contains("inf") {
            let mut shown: String = text.chars().take(24).collect();
            if shown.len() < text.len() {
                shown = format!("{shown}… ({} characters)", text.len());
            }
            return Err(ModelError::Malformed(format!(
                "{} = {shown} is beyond any number the model takes; its range is {}",
                key.name(),
                range_text(key.info())
            )));
        }
        self.set(key, value)
    }

    /// Checks every parameter; the first offending one is named.
    pub fn validate(&self) -> Result<(), ModelError> {
        for info in &KEYS {
            check(info, self.get(info.key))?;
        }
        Ok(())
    }

    /// The mean friction torque on the discs, Mm·I2/(I1 + I2 + I3) [N m], as the balances take
    /// it: zero where it is below [`NEGLIGIBLE_MEAN_TORQUE`] of the slip torque `ms`.
    pub fn mean_disc_torque(&self, ms: f64) -> f64 {
        let mean = self.mm * self.i2 / (self.i1 + self.i2 + self.i3);
        if mean.abs() <= NEGLIGIBLE_MEAN_TORQUE * ms {
            0.0
        } else {
            mean
        }
    }

    /// Validates, then computes every derived quantity.
    pub fn derived(&self) -> Result<Derived, ModelError> {
        self.validate()?;
        let d = Derived::from_valid(self);
        d.check_finite()?;
        Ok(d)
    }

    /// A copy with one parameter changed (and checked).
    pub fn with(mut self, key: Key, value: f64) -> Result<Self, ModelError> {
        self.set(key, value)?;
        Ok(self)
    }

    /// A study's range MIN:MAX of `key` on these parameters: both ends allowed, MIN below MAX.
    pub fn check_range(&self, key: Key, min: f64, max: f64) -> Result<(), ModelError> {
        self.with(key, min)?;
        self.with(key, max)?;
        if min >= max {
            return Err(ModelError::Malformed(format!(
                "{} range {}:{} is empty (MIN must be below MAX)",
                key.name(),
                short(min),
                short(max)
            )));
        }
        Ok(())
    }
}

fn check(info: &KeyInfo, value: f64) -> Result<(), ModelError> {
    let low_ok = if info.min_exclusive {
        value > info.min
    } else {
        value >= info.min
    };
    if value.is_finite() && low_ok && value <= info.max {
        return Ok(());
    }
    Err(ModelError::OutOfRange {
        key: info.name,
        value,
        range: range_text(info),
    })
}

/// A key's accepted range as messages write it: "[100, 1e8] N/m²".
fn range_text(info: &KeyInfo) -> String {
    let low = if info.min_exclusive { "(" } else { "[" };
    format!(
        "{low}{}, {}] {}",
        short(info.min),
        short(info.max),
        info.unit
    )
}

/// Quantities that follow from the parameters (model docs §3–5), SI units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Derived {
    /// Disc stiffness k1 = G h1 [N/m].
    pub k1: f64,
    /// Plunger stiffness k2 = G h2 [N/m].
    pub k2: f64,
    /// β = μ p R / 6 [N/m].
    pub beta: f64,
    /// κ1 = 2β(k1 + k2)/(k1 k2) \[rad\].
    pub kappa1: f64,
    /// ν = 3/(2π μ p R³) [1/(N m)].
    pub nu: f64,
    /// η3 = κ1 ν²/6 [rad/(N m)²].
    pub eta3: f64,
    /// Full-slip torque Ms = 1/ν [N m].
    pub ms: f64,
    /// Twist at which the microslip backbone reaches Ms, φs = κ1/3 \[rad\].
    pub phi_s: f64,
    /// Describing-function coefficient κ = 2√2/(3π√η3) [N m/√rad].
    pub kappa: f64,
    /// Iz = I1 I2/(I1 + I2) [kg m²].
    pub iz: f64,
    /// p1 = C/I1 [1/s].
    pub p1: f64,
    /// n = C/I3 [1/s].
    pub n: f64,
    /// z = M0/I1 [rad/s²].
    pub z: f64,
    /// B = Mm/I1 [rad/s²].
    pub b: f64,
    /// Shaft stiffness k = π G d⁴/(32 l) [N m/rad].
    pub k: f64,
    /// ω0 = √(k/Iz) [rad/s].
    pub omega0: f64,
    /// φst = M0/k \[rad\].
    pub phi_st: f64,
}

impl Derived {
    fn from_valid(p: &DamperParams) -> Derived {
        let k1 = p.g * p.h1;
        let k2 = p.g * p.h2;
        let mu_p = p.mu * p.p;
        let beta = mu_p * p.r / 6.0;
        let kappa1 = 2.0 * beta * (k1 + k2) / (k1 * k2);
        let nu = 3.0 / (2.0 * PI * mu_p * p.r.powi(3));
        let eta3 = kappa1 * nu * nu / 6.0;
        let iz = p.i1 * p.i2 / (p.i1 + p.i2);
        let k = PI * p.g * p.d.powi(4) / (32.0 * p.l);
        Derived {
            k1,
            k2,
            beta,
            kappa1,
            nu,
            eta3,
            ms: 1.0 / nu,
            phi_s: kappa1 / 3.0,
            kappa: 2.0 * 2f64.sqrt() / (3.0 * PI * eta3.sqrt()),
            iz,
            p1: p.c / p.i1,
            n: p.c / p.i3,
            z: p.m0 / p.i1,
            b: p.mm / p.i1,
            k,
            omega0: (k / iz).sqrt(),
            phi_st: p.m0 / k,
        }
    }

    fn check_finite(&self) -> Result<(), ModelError> {
        let all = [
            ("k1", self.k1),
            ("k2", self.k2),
            ("κ1", self.kappa1),
            ("η3", self.eta3),
            ("Ms", self.ms),
            ("κ", self.kappa),
            ("k", self.k),
            ("ω0", self.omega0),
            ("φst", self.phi_st),
        ];
        for (name, v) in all {
            if !(v.is_finite() && v > 0.0) {
                return Err(ModelError::Degenerate(format!(
                    "the parameters give {name} = {v:e}, outside what f64 can carry"
                )));
            }
        }
        if self.phi_st > Self::MAX_PHI_ST {
            return Err(ModelError::Degenerate(format!(
                "the shaft twists by φst = M0/k = {} rad under the excitation, beyond the {} rad \
                 of the model's small twists: lower m0, or stiffen the shaft (larger d, \
                 shorter l, larger g)",
                approx(self.phi_st),
                Self::MAX_PHI_ST
            )));
        }
        Ok(())
    }

    /// The largest static twist φst the model accepts \[rad\] (model docs §10): it is a model of
    /// small elastic twists, and past this its solvers are not verified.
    pub const MAX_PHI_ST: f64 = 0.01;

    /// Angular frequency for a frequency ratio γ.
    pub fn omega(&self, gamma: f64) -> f64 {
        gamma * self.omega0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A key's value as the panel shows it: its unit's scale and suffix, the digits asked for
    /// (or, for `show`, three where the slider's own rounding would need more).
    #[test]
    fn a_key_s_value_reads_in_its_unit_to_the_digits_asked() {
        let p = Key::P.ui();
        assert_eq!(p.sig(6e4, 3), "0.600 × 10⁵ N/m²");
        assert_eq!(p.sig(63962.59, 4), "0.6396 × 10⁵ N/m²");
        assert_eq!(p.show(6e4), "0.60 × 10⁵ N/m²");
        assert_eq!(p.show(63962.59), "0.640 × 10⁵ N/m²");
        assert_eq!(Key::H1.ui().sig(3e-3, 3), "3.00 mm");
        assert_eq!(Key::Mu.ui().sig(0.2, 3), "0.200");
    }

    #[test]
    fn slider_ranges_lie_inside_the_valid_ranges_and_every_key_has_a_group() {
        for info in &KEYS {
            let s = info.ui;
            for v in [s.min / s.factor, s.max / s.factor] {
                let ok = DamperParams::default().with(info.key, v).is_ok();
                assert!(ok || (info.key == Key::C && v == 0.0), "{}: {v}", info.name);
            }
            let groups = GROUPS
                .iter()
                .filter(|(_, ks)| ks.contains(&info.key))
                .count();
            assert_eq!(groups, 1, "{} in {groups} groups", info.name);
        }
    }
}
