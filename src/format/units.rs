//! The units a designer reads: the frequency axis as the paper's γ = ω/ω0, as the excitation
//! frequency in Hz, or as the engine speed in rpm for an engine order; amplitudes as the paper's
//! a = A/φst, in µrad or in degrees. Each conversion takes the curve's own ω0 or φst, so a family
//! that varies them (M0 changes φst, d or I1 change ω0) is shown as the machine would behave.

use super::sig;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// What the frequency axis shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum XUnit {
    /// γ = ω/ω0, the paper's.
    #[default]
    Gamma,
    /// The excitation frequency f = ω/2π.
    Hz,
    /// The engine speed at which engine order N excites ω: n = 60 ω/(2π N).
    Rpm,
}

/// What the amplitude axis shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AmpUnit {
    /// a = A/φst, the paper's.
    #[default]
    Ratio,
    Microrad,
    Degree,
}

/// The engine orders accepted: a half order is a four-stroke engine's.
pub const ORDER_RANGE: (f64, f64) = (0.5, 48.0);

impl XUnit {
    pub const ALL: [XUnit; 3] = [XUnit::Gamma, XUnit::Hz, XUnit::Rpm];

    /// The name on the command line and in links.
    pub fn name(self) -> &'static str {
        match self {
            XUnit::Gamma => "gamma",
            XUnit::Hz => "hz",
            XUnit::Rpm => "rpm",
        }
    }

    pub fn parse(s: &str) -> Result<XUnit, String> {
        XUnit::ALL
            .into_iter()
            .find(|u| u.name() == s)
            .ok_or_else(|| format!("unknown x unit '{s}' (allowed: gamma, hz, rpm)"))
    }

    /// The frequency axis value of γ = 1 for a curve with ω0 [rad/s] (the axis is linear in γ).
    pub fn factor(self, omega0: f64, order: f64) -> f64 {
        match self {
            XUnit::Gamma => 1.0,
            XUnit::Hz => omega0 / (2.0 * PI),
            XUnit::Rpm => 60.0 * omega0 / (2.0 * PI * order),
        }
    }

    /// The axis title, naming the conversion and the ω0 it uses.
    pub fn axis_label(self, omega0: Option<f64>, order: f64) -> String {
        let w0 = omega0.map_or(String::new(), |w| format!(", ω0 = {w:.0} rad/s"));
        match self {
            XUnit::Gamma => "γ = ω/ω0".into(),
            XUnit::Hz => format!("f [Hz] = γ ω0/2π{w0}"),
            XUnit::Rpm => format!("engine speed [rpm], order {}{w0}", order_text(order)),
        }
    }

    /// A value on this axis with its unit, e.g. "1234 rpm".
    pub fn show(self, x: f64) -> String {
        match self {
            XUnit::Gamma => format!("γ = {x:.4}"),
            XUnit::Hz => format!("{} Hz", sig(x, 4)),
            XUnit::Rpm => format!("{x:.0} rpm"),
        }
    }

    /// Where γ lies, in this unit first, for a design with ω0 [rad/s]: "35276 rpm (γ = 0.953)";
    /// γ alone where the unit is γ or ω0 is unknown.
    pub fn at(self, gamma: f64, omega0: Option<f64>, order: f64) -> String {
        let g = format!("γ = {}", sig(gamma, 3));
        match omega0.filter(|w| w.is_finite() && *w > 0.0) {
            Some(w) if self != XUnit::Gamma => {
                format!("{} ({g})", self.show(gamma * self.factor(w, order)))
            }
            _ => g,
        }
    }

    /// A band of γ as [`XUnit::at`] gives a point: "17638–176380 rpm (γ 0.5–5)".
    pub fn band(self, min: f64, max: f64, omega0: Option<f64>, order: f64) -> String {
        let g = format!("γ {}–{}", sig(min, 3), sig(max, 3));
        match omega0.filter(|w| w.is_finite() && *w > 0.0) {
            Some(w) if self != XUnit::Gamma => {
                let k = self.factor(w, order);
                let hi = self.show(max * k);
                let lo = self.show(min * k);
                let lo = lo.split(' ').next().unwrap_or(&lo);
                format!("{lo}–{hi} ({g})")
            }
            _ => g,
        }
    }

    /// The CSV column of this unit: `f_hz`, `speed_rpm`; none for γ (already a column).
    pub fn csv_column(self) -> Option<&'static str> {
        match self {
            XUnit::Gamma => None,
            XUnit::Hz => Some("f_hz"),
            XUnit::Rpm => Some("speed_rpm"),
        }
    }
}

impl AmpUnit {
    pub const ALL: [AmpUnit; 3] = [AmpUnit::Ratio, AmpUnit::Microrad, AmpUnit::Degree];

    pub fn name(self) -> &'static str {
        match self {
            AmpUnit::Ratio => "a",
            AmpUnit::Microrad => "urad",
            AmpUnit::Degree => "deg",
        }
    }

    pub fn parse(s: &str) -> Result<AmpUnit, String> {
        AmpUnit::ALL
            .into_iter()
            .find(|u| u.name() == s)
            .ok_or_else(|| format!("unknown amplitude unit '{s}' (allowed: a, urad, deg)"))
    }

    /// The axis value of a = 1 for a curve with φst \[rad\].
    pub fn factor(self, phi_st: f64) -> f64 {
        match self {
            AmpUnit::Ratio => 1.0,
            AmpUnit::Microrad => phi_st * 1e6,
            AmpUnit::Degree => phi_st.to_degrees(),
        }
    }

    pub fn axis_label(self) -> &'static str {
        match self {
            AmpUnit::Ratio => "a = A/φst",
            AmpUnit::Microrad => "A [µrad]",
            AmpUnit::Degree => "A [°]",
        }
    }

    /// The unit after a number ("" for the ratio).
    pub fn suffix(self) -> &'static str {
        match self {
            AmpUnit::Ratio => "",
            AmpUnit::Microrad => " µrad",
            AmpUnit::Degree => "°",
        }
    }

    /// An amplitude in this unit, with the unit.
    pub fn show(self, v: f64) -> String {
        format!("{}{}", sig(v, 4), self.suffix())
    }
}

/// An engine order as written: "2", "1.5".
pub fn order_text(order: f64) -> String {
    format!("{order}")
}

/// Checks an engine order.
pub fn check_order(order: f64) -> Result<f64, String> {
    let (lo, hi) = ORDER_RANGE;
    if order.is_finite() && (lo..=hi).contains(&order) {
        Ok(order)
    } else {
        Err(format!(
            "engine order {} is outside {lo}..{hi} (a half order is a four-stroke engine's)",
            crate::format::short(order)
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speeds_follow_from_the_definitions() {
        // ω0 = 2π·50 rad/s: γ = 1 is 50 Hz, and order 2 excites it at 1500 rpm
        let w0 = 2.0 * PI * 50.0;
        assert!((XUnit::Hz.factor(w0, 2.0) - 50.0).abs() < 1e-12);
        assert!((XUnit::Rpm.factor(w0, 2.0) - 1500.0).abs() < 1e-9);
        assert!((XUnit::Rpm.factor(w0, 0.5) - 6000.0).abs() < 1e-9);
        assert_eq!(XUnit::Gamma.factor(w0, 2.0), 1.0);
        assert!((AmpUnit::Degree.factor(PI / 180.0) - 1.0).abs() < 1e-15);
        assert!((AmpUnit::Microrad.factor(2e-6) - 2.0).abs() < 1e-12);
        for u in XUnit::ALL {
            assert_eq!(XUnit::parse(u.name()), Ok(u));
        }
        assert!(XUnit::parse("rad").is_err());
        assert!(check_order(0.0).is_err() && check_order(f64::NAN).is_err());
    }

    #[test]
    fn frequencies_are_reported_in_the_unit_shown() {
        let w0 = 2.0 * PI * 50.0;
        assert_eq!(XUnit::Rpm.at(0.5, Some(w0), 2.0), "750 rpm (γ = 0.500)");
        assert_eq!(XUnit::Hz.at(2.0, Some(w0), 2.0), "100.0 Hz (γ = 2.00)");
        assert_eq!(XUnit::Rpm.at(0.5, None, 2.0), "γ = 0.500");
        assert_eq!(XUnit::Gamma.at(0.5, Some(w0), 2.0), "γ = 0.500");
        assert_eq!(
            XUnit::Rpm.band(0.5, 3.0, Some(w0), 2.0),
            "750–4500 rpm (γ 0.500–3.00)"
        );
        assert_eq!(XUnit::Gamma.band(0.5, 3.0, Some(w0), 2.0), "γ 0.500–3.00");
    }
}
