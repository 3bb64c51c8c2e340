//! The physics of the damper: pure f64, no I/O, no GPU.

pub mod claims;
pub mod closed_form;
pub mod continuation;
pub mod friction;
pub mod harmonic;
pub mod hysteresis;
pub mod ode;
pub mod params;
pub mod steady;
pub mod sweep;
pub mod time_domain;

pub use params::{Backbone, Coupling, DamperParams, Derived, KEYS, Key};

/// Why the model cannot answer; every message names what the user can change.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    #[error("unknown parameter '{0}' (known: p, mu, c, m0, mm, r, h1, h2, l, d, i1, i2, i3, g)")]
    UnknownKey(String),
    #[error("{key} = {value} is outside its allowed range {range}")]
    OutOfRange {
        key: &'static str,
        value: f64,
        range: String,
    },
    #[error("{0}")]
    Malformed(String),
    #[error("unknown {what} '{value}' (allowed: {allowed})")]
    UnknownVariant {
        what: &'static str,
        value: String,
        allowed: &'static str,
    },
    #[error("{0}")]
    Degenerate(String),
    #[error("{0}")]
    Unsupported(String),
    #[error("{0}")]
    NoSolution(String),
}
