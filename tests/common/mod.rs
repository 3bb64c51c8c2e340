//! Helpers shared by the physics tests (each test binary uses some of them).
#![allow(dead_code)]

pub mod cli;

use damper_explorer::model::grid::CurveSpec;
use damper_explorer::model::{Backbone, Coupling, DamperParams};
use damper_explorer::study::sweep;

/// |a − b| / |b|.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// Asserts `rel(a, b) < tol` and, where it fails, says both values, their gap and the context
/// given after the tolerance (as `assert!`'s message).
#[macro_export]
macro_rules! assert_rel {
    ($a:expr, $b:expr, $tol:expr $(,)?) => {
        $crate::assert_rel!($a, $b, $tol, "")
    };
    ($a:expr, $b:expr, $tol:expr, $($context:tt)+) => {{
        let (a, b, tol): (f64, f64, f64) = ($a, $b, $tol);
        let gap = $crate::common::rel(a, b);
        assert!(
            gap < tol,
            "{} = {a} against {} = {b}: relative gap {gap:.3e}, allowed {tol:e}. {}",
            stringify!($a),
            stringify!($b),
            format_args!($($context)+)
        );
    }};
}

/// Every curve of the paper's presets (its data and Figs. 3–6; not the engine preset, the
/// paper's curves again at other speeds).
pub fn family_curves() -> Vec<CurveSpec> {
    sweep::presets()
        .unwrap()
        .iter()
        .filter(|p| p.set.is_empty())
        .flat_map(|p| p.curves(&DamperParams::default(), &[]).unwrap())
        .collect()
}

/// The jump-region case (model docs §12): a heavy ring in very viscous oil, I3 = 1 kg m² and
/// C = 1000 N m s, the paper's data otherwise; three steady states for γ ≈ 0.39–0.82.
pub fn heavy_ring() -> DamperParams {
    DamperParams {
        i3: 1.0,
        c: 1000.0,
        ..Default::default()
    }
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

/// xorshift64*: reproducible random cases without a dependency.
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + self.unit() * (hi - lo)
    }
    pub fn log_range(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + self.unit() * (hi.ln() - lo.ln())).exp()
    }
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    pub fn coin(&mut self) -> bool {
        self.next() & 1 == 1
    }
}
