//! An engine's torque as its orders: M(α) = M0 Σ_j r_j cos(N_j α + ψ_j) (+ Mm) over the crank
//! angle α, each order N_j with its amplitude r_j over M0 and its phase ψ_j, and the engine
//! files that give them. A run-up drives the damper with them in the time domain
//! ([`super::time_domain::runup`]); the steady state at one speed is solved by multi-harmonic
//! balance on the orders' common base ([`super::engine_steady`]).

use super::ModelError;

/// The most engine orders one excitation holds.
pub const MAX_ORDERS: usize = 8;

/// One engine order of the torque: N, its amplitude over M0, its phase [rad].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EngineOrder {
    pub order: f64,
    pub amplitude: f64,
    pub phase: f64,
}

/// The engine torque's orders, M(α) = M0 Σ_j r_j cos(N_j α + ψ_j) (+ Mm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orders {
    list: [EngineOrder; MAX_ORDERS],
    len: usize,
}

impl Orders {
    /// One order N of amplitude M0, phase 0: the paper's excitation at N excitations a turn.
    pub const fn single(order: f64) -> Orders {
        let none = EngineOrder {
            order: 0.0,
            amplitude: 0.0,
            phase: 0.0,
        };
        let mut list = [none; MAX_ORDERS];
        list[0] = EngineOrder {
            order,
            amplitude: 1.0,
            phase: 0.0,
        };
        Orders { list, len: 1 }
    }

    /// The orders of `list`, refused (naming what is wrong) unless 1 to [`MAX_ORDERS`] of
    /// them, each N from 0.5 to 48 and no N twice, each amplitude finite, at least 0 and at
    /// most 10⁶ (over M0), each phase finite.
    pub fn new(list: &[EngineOrder]) -> Result<Orders, ModelError> {
        let bad = |what: String| Err(ModelError::Malformed(what));
        if list.is_empty() || list.len() > MAX_ORDERS {
            return bad(format!(
                "an engine torque needs 1 to {MAX_ORDERS} orders, not {}",
                list.len()
            ));
        }
        for (i, o) in list.iter().enumerate() {
            if !(0.5..=48.0).contains(&o.order) {
                return bad(format!("order {} must be from 0.5 to 48", o.order));
            }
            if list[..i].iter().any(|p| p.order == o.order) {
                return bad(format!("order {} is given twice", o.order));
            }
            if !(o.amplitude.is_finite() && (0.0..=1e6).contains(&o.amplitude)) {
                return bad(format!(
                    "order {}: the amplitude {} over M0 must be from 0 to 1e6",
                    o.order, o.amplitude
                ));
            }
            if !o.phase.is_finite() {
                return bad(format!("order {}: the phase must be a number", o.order));
            }
        }
        let mut orders = Orders::single(list[0].order);
        orders.list[..list.len()].copy_from_slice(list);
        orders.len = list.len();
        Ok(orders)
    }

    pub fn as_slice(&self) -> &[EngineOrder] {
        &self.list[..self.len]
    }

    /// The orders' common base ν (the largest order of which each is a whole multiple, half
    /// orders allowed: ν is a multiple of 0.5) and each order's harmonic N_j/ν of it, in the
    /// list's order: a steady motion under these orders repeats every 1/ν revolutions. Refused
    /// where an order is no multiple of 0.5 (no common period within two revolutions).
    pub fn base(&self) -> Result<(f64, Vec<usize>), ModelError> {
        let halves: Vec<u64> = self
            .as_slice()
            .iter()
            .map(|o| {
                let h = (2.0 * o.order).round();
                if (2.0 * o.order - h).abs() <= 1e-9 * h {
                    Ok(h as u64)
                } else {
                    Err(ModelError::Malformed(format!(
                        "order {} is no multiple of 0.5: the orders have no common period \
                         within two revolutions",
                        o.order
                    )))
                }
            })
            .collect::<Result<_, _>>()?;
        let gcd = |mut a: u64, mut b: u64| {
            while b != 0 {
                (a, b) = (b, a % b);
            }
            a
        };
        let g = halves.iter().copied().fold(0, gcd).max(1);
        Ok((
            g as f64 / 2.0,
            halves.iter().map(|&h| (h / g) as usize).collect(),
        ))
    }

    /// The highest N.
    pub fn highest(&self) -> f64 {
        self.as_slice().iter().map(|o| o.order).fold(0.0, f64::max)
    }
}

/// An engine's torque orders as a file gives them (`assets/engine-4cyl.toml` is one): a title,
/// where the values come from, and `[[order]]` tables of `order`, `torque` [N m] and `phase`
/// [rad].
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EngineFile {
    pub title: String,
    pub origin: String,
    pub order: Vec<EngineFileOrder>,
}

#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EngineFileOrder {
    pub order: f64,
    pub torque: f64,
    #[serde(default)]
    pub phase: f64,
}

/// The largest engine file read (64 KiB).
pub const ENGINE_FILE_LIMIT: u64 = 64 << 10;

impl EngineFile {
    pub fn parse(text: &str) -> Result<EngineFile, ModelError> {
        toml::from_str(text).map_err(|e| {
            ModelError::Malformed(format!(
                "broken engine file: {}",
                crate::format::tidy_numbers(e.message()).trim()
            ))
        })
    }

    /// The orders over the torque of `reference` (the order whose torque is M0), or why not.
    pub fn orders(&self, reference: f64) -> Result<(Orders, f64), ModelError> {
        let m0 = self
            .order
            .iter()
            .find(|o| o.order == reference)
            .map(|o| o.torque)
            .ok_or_else(|| {
                ModelError::Malformed(format!("the engine file has no order {reference}"))
            })?;
        if !(m0.is_finite() && m0 > 0.0) {
            return Err(ModelError::Malformed(format!(
                "order {reference}: its torque {m0} N m must be above 0"
            )));
        }
        let list: Vec<EngineOrder> = self
            .order
            .iter()
            .map(|o| EngineOrder {
                order: o.order,
                amplitude: o.torque / m0,
                phase: o.phase,
            })
            .collect();
        Ok((Orders::new(&list)?, m0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn orders(ns: &[f64]) -> Orders {
        let list: Vec<EngineOrder> = ns
            .iter()
            .map(|&order| EngineOrder {
                order,
                amplitude: 1.0,
                phase: 0.0,
            })
            .collect();
        Orders::new(&list).unwrap()
    }

    #[test]
    fn the_base_is_the_largest_order_every_order_is_a_multiple_of() {
        assert_eq!(
            orders(&[2.0, 4.0, 6.0]).base().unwrap(),
            (2.0, vec![1, 2, 3])
        );
        assert_eq!(orders(&[1.5, 3.0]).base().unwrap(), (1.5, vec![1, 2]));
        assert_eq!(
            orders(&[0.5, 2.0, 4.5]).base().unwrap(),
            (0.5, vec![1, 4, 9])
        );
        assert_eq!(orders(&[2.0, 3.0]).base().unwrap(), (1.0, vec![2, 3]));
        assert_eq!(orders(&[3.0]).base().unwrap(), (3.0, vec![1]));
        let e = orders(&[2.0, 2.3]).base().unwrap_err().to_string();
        assert!(e.contains("2.3") && e.contains("0.5"), "{e}");
    }
}
