//! Helpers shared by the physics tests (each test binary uses some of them).
#![allow(dead_code)]

use damper_explorer::model::grid::CurveSpec;
use damper_explorer::model::sweep;
use damper_explorer::model::{Backbone, Coupling, DamperParams};

pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// Every curve of every shipped preset.
pub fn family_curves() -> Vec<CurveSpec> {
    sweep::presets()
        .unwrap()
        .iter()
        .flat_map(|p| p.curves(&DamperParams::default(), &[]).unwrap())
        .collect()
}

/// The paper's data with every coupling and every backbone.
pub fn variants() -> Vec<DamperParams> {
    Coupling::ALL
        .into_iter()
        .flat_map(|coupling| {
            Backbone::ALL.into_iter().map(move |backbone| DamperParams {
                coupling,
                backbone,
                ..Default::default()
            })
        })
        .collect()
}
