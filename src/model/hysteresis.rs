//! The friction element with memory, for time stepping (model docs §3).
//!
//! The state is the stack of reversal points. The current branch starts at the top one and runs
//! towards the one below it (or, for the first branch, towards the mirror of the first reversal,
//! where it meets the virgin curve). Reaching that point closes the inner loop (Madelung's
//! rule): both points are forgotten and the motion continues on the branch they interrupted.

use super::friction::Friction;

#[derive(Clone, Debug, PartialEq)]
pub struct Element {
    pub friction: Friction,
    /// Reversal points (φ, M), oldest first.
    stack: Vec<(f64, f64)>,
    /// Direction of the current branch: +1 while φ grows, −1 while it falls, 0 on the virgin
    /// curve before the first motion.
    dir: f64,
}

impl Element {
    pub fn new(friction: Friction) -> Element {
        Element {
            friction,
            stack: Vec::new(),
            dir: 0.0,
        }
    }

    /// Torque at twist φ on the current branch [N m].
    pub fn torque(&self, phi: f64) -> f64 {
        match self.stack.last() {
            None => self.friction.backbone(phi),
            Some(&(pr, mr)) => self.friction.branch(phi, pr, mr, self.dir > 0.0),
        }
    }

    pub fn direction(&self) -> f64 {
        self.dir
    }

    /// Sets the direction of first motion on the virgin curve.
    pub fn start_moving(&mut self, dir: f64) {
        if self.stack.is_empty() {
            self.dir = dir.signum();
        }
    }

    /// Where the current branch rejoins an earlier one; `None` on the virgin curve.
    pub fn target(&self) -> Option<f64> {
        match self.stack.len() {
            0 => None,
            1 => Some(-self.stack[0].0),
            n => Some(self.stack[n - 2].0),
        }
    }

    /// The motion turned at φ: a new branch starts there.
    pub fn reverse(&mut self, phi: f64) {
        let m = self.torque(phi);
        self.stack.push((phi, m));
        self.dir = -self.dir;
    }

    /// The branch reached its target: forget the loop it closed.
    pub fn rejoin(&mut self) {
        match self.stack.len() {
            0 => {}
            1 => {
                self.stack.clear();
            }
            n => self.stack.truncate(n - 2),
        }
    }

    pub fn depth(&self) -> usize {
        self.stack.len()
    }

    /// Drives the twist from `start` through monotone pieces to each turning point in turn;
    /// returns `samples` points (φ, M) per piece. For tests and loop drawings.
    pub fn drive(&mut self, start: f64, turning_points: &[f64], samples: usize) -> Vec<[f64; 2]> {
        let mut out = Vec::new();
        let mut phi = start;
        for &next in turning_points {
            let dir = (next - phi).signum();
            if self.dir == 0.0 {
                self.start_moving(dir);
            } else if dir != self.dir {
                self.reverse(phi);
            }
            for i in 1..=samples {
                let x = phi + (next - phi) * i as f64 / samples as f64;
                // pass every target on the way, in order
                while let Some(t) = self.target() {
                    if (x - t) * self.dir >= 0.0 {
                        self.rejoin();
                    } else {
                        break;
                    }
                }
                out.push([x, self.torque(x)]);
            }
            phi = next;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Backbone, DamperParams};

    fn element(backbone: Backbone) -> Element {
        let d = DamperParams::default().derived().unwrap();
        Element::new(Friction::new(&d, backbone))
    }

    #[test]
    fn a_symmetric_cycle_reproduces_the_steady_loop() {
        let mut e = element(Backbone::Microslip);
        let a = 3e-6;
        e.drive(0.0, &[a], 10);
        let pts = e.drive(a, &[-a, a], 400);
        let f = e.friction;
        for (i, p) in pts.iter().enumerate() {
            let want = f.loop_torque(a, p[0], i >= 400);
            assert!(
                (p[1] - want).abs() <= 1e-12 * f.backbone(a),
                "{i}: {p:?} vs {want}"
            );
        }
    }

    #[test]
    fn inner_loops_close_on_their_start_points() {
        let a = 5e-6;
        let scale = element(Backbone::Microslip).friction.backbone(a);
        // up from −a to 0.5a, an inner excursion down to 0.1a, back up past 0.5a to 0.7a
        let mut e = element(Backbone::Microslip);
        e.drive(0.0, &[a, -a, 0.5 * a], 50);
        let at_start = e.torque(0.5 * a);
        let depth = e.depth();
        let back = e.drive(0.5 * a, &[0.1 * a, 0.5 * a], 50);
        // the inner loop closes exactly on the point it started from
        assert!((back.last().unwrap()[1] - at_start).abs() < 1e-12 * scale);
        e.drive(0.5 * a, &[0.7 * a], 50);
        assert_eq!(e.depth(), depth, "the inner loop was not forgotten");
        // and the outer branch goes on as if the excursion had not happened
        let mut fresh = element(Backbone::Microslip);
        fresh.drive(0.0, &[a, -a, 0.7 * a], 50);
        assert!((e.torque(0.7 * a) - fresh.torque(0.7 * a)).abs() < 1e-12 * scale);
    }

    /// Madelung's rule step by step, without `drive` (whose loop passes every target it can and
    /// so would also pass one left behind by a rejoin that forgot too little): reaching the
    /// point an inner branch started from forgets exactly that loop's two reversal points, and
    /// the motion goes on on the branch they interrupted, towards that branch's own target.
    #[test]
    fn a_rejoin_forgets_exactly_the_two_points_of_the_closed_loop() {
        let mut e = element(Backbone::Microslip);
        // the √ law written out: f(x) = √(x/2η3)
        let eta3 = e.friction.eta3;
        let f = |x: f64| (x / (2.0 * eta3)).sqrt();
        let a = 5e-6;
        e.start_moving(1.0);
        e.reverse(a); // down from a
        e.reverse(-0.5 * a); // up from −a/2
        e.reverse(0.2 * a); // down from a/5
        e.reverse(-0.3 * a); // up from −0.3a: its target is a/5
        assert_eq!((e.depth(), e.target()), (4, Some(0.2 * a)));
        // up through a/5: the inner loop (a/5, −0.3a) closes
        e.rejoin();
        assert_eq!(
            e.depth(),
            2,
            "a rejoin must forget both points of the loop it closes"
        );
        assert_eq!(
            e.target(),
            Some(a),
            "the branch up from −a/2 runs towards a"
        );
        assert_eq!(e.direction(), 1.0);
        // on the branch up from (−a/2, M(−a/2)), M(−a/2) = f(a) − 2 f(3a/4) by Masing's rule
        let m_half = f(a) - 2.0 * f(0.75 * a);
        let want = m_half + 2.0 * f(0.4 * a);
        let got = e.torque(0.3 * a);
        assert!((got - want).abs() < 1e-12 * f(a), "{got} vs {want}");
        // up through a: the outer loop closes and the virgin curve goes on
        e.rejoin();
        assert_eq!((e.depth(), e.target()), (0, None));
        assert!((e.torque(1.2 * a) - f(1.2 * a)).abs() < 1e-12 * f(a));
        // the first branch rejoins the virgin curve at the mirror of its start
        e.reverse(1.2 * a);
        assert_eq!((e.depth(), e.target()), (1, Some(-1.2 * a)));
        e.rejoin();
        assert_eq!(e.depth(), 0);
        assert!((e.torque(-1.5 * a) + f(1.5 * a)).abs() < 1e-12 * f(a));
    }

    #[test]
    fn gross_slip_sits_at_ms_when_capped() {
        let mut e = element(Backbone::Capped);
        let ms = e.friction.ms;
        let a = 50.0 * e.friction.phi_s;
        let up = e.drive(0.0, &[a], 100);
        assert!((up.last().unwrap()[1] - ms).abs() < 1e-12 * ms);
        let down = e.drive(a, &[-a], 100);
        assert!((down.last().unwrap()[1] + ms).abs() < 1e-12 * ms);
        assert!(down.iter().all(|p| p[1].abs() <= ms * (1.0 + 1e-14)));
    }
}
