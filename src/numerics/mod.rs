//! Generic numerics, with no knowledge of the damper: the bounded eigenvalue routine, the
//! Dormand–Prince step, Brent's minimiser and the local optima of a sampled curve,
//! pseudo-arclength continuation, the damped Newton every balance solver corrects with, the
//! harmonics of one angle, a cancellable parallel loop and the control (cancel, progress) every
//! long computation shares with its caller. Every loop here has a budget.
//!
//! A leaf beside `format`: it imports nothing else of the crate, and `model` builds on it.

pub mod batches;
pub mod continuation;
pub mod control;
pub mod eigen;
pub mod fourier;
pub mod newton;
pub mod ode;
pub mod search;

/// Why a numerical method found no answer, in words; the model's error takes it as "no
/// solution".
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct NoSolution(pub String);
