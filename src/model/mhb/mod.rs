//! Multi-harmonic balance (model docs §10).

pub mod aft;
pub mod series;
