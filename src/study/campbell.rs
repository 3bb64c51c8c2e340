//! The Campbell diagram's numbers: where each engine order crosses the damper's resonance.
//!
//! Order N excites at N times the crank's speed, f = N n / 60, so it meets the resonance f_r at
//! n = 60 f_r / N. The resonance moves with amplitude (the microslip law softens as the twist
//! grows), so each order's crossing is read off the steady curve at that order's own torque:
//! its a1 peak (`claims::interior_peak`) over the band, by the solver asked for. An order whose
//! curve has no interior peak in the band (it only falls from the band's low end, as under the
//! gross-slip cap) has no crossing, and says so.

use super::claims::interior_peak;
use crate::format::short;
use crate::model::ModelError;
use crate::model::grid::{CurveSpec, GammaGrid, Solver};
use crate::model::params::{DamperParams, Key};
use crate::model::solver::{SolverSpec, solve_curve};

/// One order's crossing with the resonance.
#[derive(Clone, Debug, PartialEq)]
pub struct Crossing {
    pub order: f64,
    /// The order's torque amplitude [N m] (the curve's M0).
    pub torque: f64,
    /// The resonance at that torque: γ of the a1 peak, its frequency \[Hz\], the peak a1.
    pub gamma: f64,
    pub hz: f64,
    pub a1: f64,
    /// The engine speed of the crossing \[rpm\].
    pub rpm: f64,
    pub solver: Solver,
}

/// Each order's crossing (`orders`: (N, torque [N m])), or why it has none, over the γ band
/// `grid` on `params` by `solver`.
pub fn crossings(
    params: &DamperParams,
    orders: &[(f64, f64)],
    grid: &GammaGrid,
    solver: &SolverSpec,
) -> Result<Vec<Result<Crossing, String>>, ModelError> {
    grid.validate()?;
    orders
        .iter()
        .map(|&(order, torque)| {
            if !(0.5..=48.0).contains(&order) {
                return Err(ModelError::Malformed(format!(
                    "order {order} must be from 0.5 to 48"
                )));
            }
            let p = params.with(Key::M0, torque)?;
            let spec = CurveSpec {
                label: format!("order {order}"),
                params: p,
            };
            let curve = solve_curve(&spec, grid, solver)?;
            Ok(match interior_peak(&curve, |s| s.a1) {
                Some((gamma, a1)) => {
                    let hz = gamma * curve.derived.omega0 / (2.0 * std::f64::consts::PI);
                    Ok(Crossing {
                        order,
                        torque,
                        gamma,
                        hz,
                        a1,
                        rpm: 60.0 * hz / order,
                        solver: curve.solver,
                    })
                }
                None => Err(format!(
                    "at {} N m the curve has no resonance peak inside γ {}..{} (it only \
                     falls from the band's low end)",
                    short(torque),
                    short(grid.min),
                    short(grid.max)
                )),
            })
        })
        .collect()
}
