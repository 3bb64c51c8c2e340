//! The design studies built on the model's solvers: the design figures and objectives
//! ([`figures`], [`objective`]), a band's scan and its extremum ([`band_scan`]), limits on other
//! figures ([`limits`]), maps over two parameters and their shards ([`map`], [`shards`]),
//! one-parameter optima ([`optimize`]), tolerance studies and the robust optimum
//! ([`tolerance`]), the paper's claims checked on curves ([`claims`]), the presets and curve
//! families ([`sweep`]) and each engine order's crossing with the resonance ([`campbell`]);
//! closed-form maps on the GPU ([`gpu_map`], a wgpu compute shader checked against [`map`]).
//!
//! Imports `format`, `numerics` and `model` (and wgpu, in `gpu_map` alone); the model knows
//! nothing of the studies.

pub mod band_scan;
pub mod campbell;
pub mod claims;
pub mod figures;
pub mod gpu_map;
pub mod limits;
pub mod map;
pub mod objective;
pub mod optimize;
pub mod shards;
pub mod sweep;
pub mod tolerance;
