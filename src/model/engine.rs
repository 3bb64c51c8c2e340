//! An engine's torque as its orders: M(α) = M0 Σ_j r_j cos(N_j α + ψ_j) (+ Mm) over the crank
//! angle α, each order N_j with its amplitude r_j over M0 and its phase ψ_j, and the engine
//! files that give them. A run-up drives the damper with them in the time domain
//! ([`super::time_domain::runup`]); the steady state at one speed is solved by multi-harmonic
//! balance on the orders' common base ([`super::engine_steady`]).

use super::ModelError;

/// The most engine orders one excitation holds.
pub const MAX_ORDERS: usize = 8;

/// One engine order of the torque: N, its amplitude over M0, its phase \[rad\], and where the
/// amplitude changes with speed, its table (then `amplitude` is the table's largest).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EngineOrder {
    pub order: f64,
    pub amplitude: f64,
    pub phase: f64,
    pub table: Option<TorqueTable>,
}

impl EngineOrder {
    /// Order N of a constant amplitude over M0.
    pub const fn constant(order: f64, amplitude: f64, phase: f64) -> EngineOrder {
        EngineOrder {
            order,
            amplitude,
            phase,
            table: None,
        }
    }

    /// The amplitude over M0 at `rpm`.
    pub fn at(&self, rpm: f64) -> f64 {
        self.table.map_or(self.amplitude, |t| t.at(rpm))
    }
}

/// The most points a piecewise-linear function of the engine holds (a torque table, a run-up's
/// speed profile).
pub const MAX_POINTS: usize = 32;

/// A piecewise-linear function through 2 to [`MAX_POINTS`] (x, y) points, x increasing: linear
/// between them, the end values beyond. Each user checks its own rules on the values first.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Polyline {
    points: [(f64, f64); MAX_POINTS],
    len: usize,
}

impl Polyline {
    /// The line through `points`, or why not: `what` names the points ("a torque table's
    /// speeds"), `x` the abscissa and its unit ("rpm").
    pub fn new(points: &[(f64, f64)], what: &str, x: &str) -> Result<Polyline, String> {
        if !(2..=MAX_POINTS).contains(&points.len()) {
            return Err(format!(
                "{what}: 2 to {MAX_POINTS} points are needed, not {}",
                points.len()
            ));
        }
        if let Some(p) = points
            .iter()
            .find(|p| !(p.0.is_finite() && p.1.is_finite()))
        {
            return Err(format!(
                "{what}: ({}, {}) is not a pair of numbers",
                p.0, p.1
            ));
        }
        for w in points.windows(2) {
            if w[1].0 <= w[0].0 {
                return Err(format!(
                    "{what} must increase: {} {x} follows {} {x}",
                    w[1].0, w[0].0
                ));
            }
        }
        let mut list = [(0.0, 0.0); MAX_POINTS];
        list[..points.len()].copy_from_slice(points);
        Ok(Polyline {
            points: list,
            len: points.len(),
        })
    }

    pub fn points(&self) -> &[(f64, f64)] {
        &self.points[..self.len]
    }

    /// The value at `x`.
    pub fn at(&self, x: f64) -> f64 {
        let p = self.points();
        if x <= p[0].0 {
            return p[0].1;
        }
        match p.windows(2).find(|w| x <= w[1].0) {
            Some(w) => w[0].1 + (w[1].1 - w[0].1) * (x - w[0].0) / (w[1].0 - w[0].0),
            None => p[p.len() - 1].1,
        }
    }
}

/// An order's amplitude against engine speed: (rpm, amplitude over M0) points, rpm
/// increasing; linear between them, the end values beyond.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TorqueTable {
    line: Polyline,
}

impl TorqueTable {
    /// The table of `points` ((rpm, amplitude)), refused (naming what is wrong) unless 2 to
    /// [`MAX_POINTS`] of them, speeds above 0 and increasing, amplitudes finite and at least 0.
    pub fn new(points: &[(f64, f64)]) -> Result<TorqueTable, ModelError> {
        if let Some(&(n, a)) = points.iter().find(|p| !(p.0 > 0.0 && p.1 >= 0.0)) {
            return Err(ModelError::Malformed(format!(
                "a torque table's point ({n} rpm, {a}) needs a speed above 0 and a torque of \
                 at least 0"
            )));
        }
        Polyline::new(points, "a torque table's speeds", "rpm")
            .map(|line| TorqueTable { line })
            .map_err(ModelError::Malformed)
    }

    pub fn points(&self) -> &[(f64, f64)] {
        self.line.points()
    }

    /// The amplitude at `rpm`.
    pub fn at(&self, rpm: f64) -> f64 {
        self.line.at(rpm)
    }

    /// The largest amplitude.
    pub fn peak(&self) -> f64 {
        self.points().iter().map(|p| p.1).fold(0.0, f64::max)
    }

    /// The same table, its amplitudes times `k`.
    fn scaled(&self, k: f64) -> TorqueTable {
        let mut t = *self;
        for p in &mut t.line.points[..t.line.len] {
            p.1 *= k;
        }
        t
    }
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
        let mut list = [EngineOrder::constant(0.0, 0.0, 0.0); MAX_ORDERS];
        list[0] = EngineOrder::constant(order, 1.0, 0.0);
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

    /// Whether an order's amplitude changes with speed.
    pub fn tabled(&self) -> bool {
        self.as_slice().iter().any(|o| o.table.is_some())
    }

    /// The orders at `rpm`: each amplitude constant, its value there.
    pub fn at_speed(&self, rpm: f64) -> Orders {
        let mut o = *self;
        for x in &mut o.list[..o.len] {
            *x = EngineOrder::constant(x.order, x.at(rpm), x.phase);
        }
        o
    }
}

/// An order's torque in an engine file [N m]: one value, or a table of [rpm, N m] points.
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
#[serde(untagged)]
pub enum FileTorque {
    Constant(f64),
    Table(Vec<[f64; 2]>),
}

impl FileTorque {
    /// The largest torque [N m].
    pub fn peak(&self) -> f64 {
        match self {
            FileTorque::Constant(v) => *v,
            FileTorque::Table(t) => t.iter().map(|p| p[1]).fold(f64::NAN, f64::max),
        }
    }
}

/// An engine's torque orders as a file gives them (`assets/engine-4cyl.toml` is one): a title,
/// where the values come from, and `[[order]]` tables of `order`, `torque` [N m] (one value,
/// or `[[rpm, N m], …]` against speed) and `phase` \[rad\].
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EngineFile {
    pub title: String,
    pub origin: String,
    pub order: Vec<EngineFileOrder>,
}

#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EngineFileOrder {
    pub order: f64,
    pub torque: FileTorque,
    #[serde(default)]
    pub phase: f64,
}

/// The largest engine file read (64 KiB).
pub const ENGINE_FILE_LIMIT: u64 = 64 << 10;

impl EngineFile {
    pub fn parse(text: &str) -> Result<EngineFile, ModelError> {
        toml::from_str(text).map_err(|e| {
            let why = crate::format::tidy_numbers(e.message());
            // serde names its own enum where a torque is neither form
            let why = if why.contains("FileTorque") {
                "an order's torque must be a number [N m] or a table [[rpm, N m], …]".to_string()
            } else {
                why.trim().to_string()
            };
            ModelError::Malformed(format!("broken engine file: {why}"))
        })
    }

    /// The orders over the torque of `reference` (the order whose torque is M0; its largest,
    /// where it changes with speed), or why not.
    pub fn orders(&self, reference: f64) -> Result<(Orders, f64), ModelError> {
        let m0 = self
            .order
            .iter()
            .find(|o| o.order == reference)
            .map(|o| o.torque.peak())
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
            .map(|o| {
                let named =
                    |e: ModelError| ModelError::Malformed(format!("order {}: {e}", o.order));
                Ok(match &o.torque {
                    FileTorque::Constant(v) => EngineOrder::constant(o.order, v / m0, o.phase),
                    FileTorque::Table(points) => {
                        let pts: Vec<(f64, f64)> = points.iter().map(|p| (p[0], p[1])).collect();
                        let table = TorqueTable::new(&pts).map_err(named)?.scaled(1.0 / m0);
                        EngineOrder {
                            table: Some(table),
                            ..EngineOrder::constant(o.order, table.peak(), o.phase)
                        }
                    }
                })
            })
            .collect::<Result<_, ModelError>>()?;
        Ok((Orders::new(&list)?, m0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn orders(ns: &[f64]) -> Orders {
        let list: Vec<EngineOrder> = ns
            .iter()
            .map(|&order| EngineOrder::constant(order, 1.0, 0.0))
            .collect();
        Orders::new(&list).unwrap()
    }

    #[test]
    fn a_torque_table_interpolates_and_holds_its_ends() {
        let t = TorqueTable::new(&[(1000.0, 0.5), (3000.0, 1.0), (6000.0, 0.8)]).unwrap();
        assert_eq!(t.at(500.0), 0.5);
        assert_eq!(t.at(2000.0), 0.75);
        assert!((t.at(4500.0) - 0.9).abs() < 1e-12);
        assert_eq!(t.at(9000.0), 0.8);
        assert_eq!(t.peak(), 1.0);
        for bad in [
            &[(1000.0, 0.5)][..],
            &[(1000.0, 0.5), (900.0, 1.0)],
            &[(1000.0, 0.5), (2000.0, -1.0)],
            &[(0.0, 0.5), (2000.0, 1.0)],
        ] {
            assert!(TorqueTable::new(bad).is_err(), "{bad:?}");
        }
        // in a file: M0 is the reference order's largest torque
        let file = EngineFile::parse(
            "title = \"t\"\norigin = \"o\"\n[[order]]\norder = 2.0\n\
             torque = [[1000.0, 50.0], [3000.0, 100.0]]\n[[order]]\norder = 4.0\ntorque = 20.0\n",
        )
        .unwrap();
        let (orders, m0) = file.orders(2.0).unwrap();
        assert_eq!(m0, 100.0);
        assert_eq!(orders.as_slice()[0].at(2000.0), 0.75);
        assert_eq!(orders.at_speed(1000.0).as_slice()[0].amplitude, 0.5);
        assert!(!orders.at_speed(1000.0).tabled());
        assert_eq!(orders.as_slice()[1].at(2000.0), 0.2);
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
