//! When a simulation has settled: the first harmonics change by less than the tolerance from one
//! period to the next, and, where the changes shrink geometrically, so does all that is left of
//! them; a slowly beating envelope pauses at its extremes, so the longer the run, the longer
//! the calm it takes.

pub struct Monitor {
    tol: f64,
    last: Option<(f64, f64)>,
    last_change: f64,
    quiet_run: usize,
}

impl Monitor {
    pub fn new(tol: f64) -> Monitor {
        Monitor {
            tol,
            last: None,
            last_change: f64::INFINITY,
            quiet_run: 0,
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
        let quiet = change < self.tol && rest < self.tol;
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
}
