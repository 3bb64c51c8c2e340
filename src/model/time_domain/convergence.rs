//! When a simulation has settled: the first harmonics change by less than the tolerance from one
//! period to the next, and, where the changes shrink geometrically, so does all that is left of
//! them; a slowly beating envelope pauses at its extremes, so the longer the run, the longer
//! the calm it takes. Changes that do not shrink but stay a tenth of the tolerance around where
//! the calm began are the integration's own scatter (events located to round-off, seen at
//! 10⁻⁸–10⁻⁷ a period), not a drift.

/// Periods before changes that do not shrink may count as scatter.
const SCATTER_AFTER: usize = 100;

pub struct Monitor {
    tol: f64,
    last: Option<(f64, f64)>,
    last_change: f64,
    quiet_run: usize,
    /// The amplitudes where the current quiet run began.
    anchor: (f64, f64),
}

impl Monitor {
    pub fn new(tol: f64) -> Monitor {
        Monitor {
            tol,
            last: None,
            last_change: f64::INFINITY,
            quiet_run: 0,
            anchor: (f64::NAN, f64::NAN),
        }
    }

    /// Takes the amplitudes of period number `done` (counted from 1); true once settled.
    pub fn settled(&mut self, amps: (f64, f64), done: usize) -> bool {
        let change = self.last.map_or(f64::INFINITY, |(p1, p2)| {
            ((amps.0 - p1) / amps.0)
                .abs()
                .max(((amps.1 - p2) / amps.1).abs())
        });
        let ratio = change / self.last_change;
        let rest = if ratio < 0.9 {
            change * ratio / (1.0 - ratio)
        } else if change < 1e-3 * self.tol {
            0.0
        } else {
            f64::INFINITY
        };
        let band = 0.1 * self.tol;
        let off = |(a, b): (f64, f64)| {
            ((amps.0 - a) / amps.0)
                .abs()
                .max(((amps.1 - b) / amps.1).abs())
        };
        // only once a calm must last ten periods or more: a creep leaves the band in two
        let scatter =
            done >= SCATTER_AFTER && change < band && self.quiet_run > 0 && off(self.anchor) < band;
        let quiet = change < self.tol && (rest < self.tol || scatter);
        if quiet && self.quiet_run == 0 {
            self.anchor = amps;
        }
        self.quiet_run = if quiet { self.quiet_run + 1 } else { 0 };
        self.last = Some(amps);
        self.last_change = change;
        self.quiet_run >= (done / 10).max(3)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_geometric_approach_settles_and_a_beat_does_not() {
        let mut m = Monitor::new(1e-6);
        let settled_at = (1..200).find(|&k| m.settled((1.0 + 0.5f64.powi(k as i32), 1.0), k));
        // 2^-k < 1e-6 from k = 20 on, three quiet periods after that
        assert!(
            matches!(settled_at, Some(k) if (21..=26).contains(&k)),
            "{settled_at:?}"
        );
        let mut m = Monitor::new(1e-6);
        let beat = (1..2000).find(|&k| m.settled((1.0 + 1e-3 * (k as f64 * 0.01).sin(), 1.0), k));
        assert_eq!(beat, None);
    }

    #[test]
    fn scatter_around_a_value_settles_and_a_steady_creep_does_not() {
        // a deterministic scatter of ±4e-8 (a quarter of the band), no trend
        let scatter = |k: usize| 4e-8 * ((k as f64 * 2.399).sin());
        let mut m = Monitor::new(1e-6);
        let settled_at = (1..2000).find(|&k| m.settled((1.0 + scatter(k), 1.0), k));
        assert!(settled_at.is_some_and(|k| k < 150), "{settled_at:?}");
        // a steady creep of 5e-8 a period, as small per period as the scatter but never
        // shrinking: not a steady state
        let mut m = Monitor::new(1e-6);
        let creep = (1..2000).find(|&k| m.settled((1.0 + 5e-8 * k as f64, 1.0), k));
        assert_eq!(creep, None);
    }
}
