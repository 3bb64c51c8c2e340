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

/// Reproducible random cases: proptest's generator (XorShift) from a fixed seed, so a failing
/// case is the same on every run.
pub struct Rng(proptest::test_runner::TestRng);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        let mut bytes = [0u8; 16];
        bytes[..8].copy_from_slice(&seed.to_le_bytes());
        bytes[8..].copy_from_slice(&(!seed).to_le_bytes());
        Rng(proptest::test_runner::TestRng::from_seed(
            proptest::test_runner::RngAlgorithm::XorShift,
            &bytes,
        ))
    }
    pub fn next(&mut self) -> u64 {
        rand::Rng::next_u64(&mut self.0)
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
