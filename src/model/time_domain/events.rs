//! Branch events inside one integrator step: where the motion turns (a reversal, past the
//! velocity dead band) and where the branch reaches the earlier reversal it returns to (a
//! rejoin), each located on the step's dense output.

use crate::model::hysteresis::Element;
use crate::numerics::ode::Step;

/// What happens first inside a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Event {
    /// The velocity against the branch passed the dead band at this fraction of the step.
    Reversal(f64),
    /// The twist reached the branch's target at this fraction of the step.
    Rejoin(f64),
}

impl Event {
    pub fn at(self) -> f64 {
        match self {
            Event::Reversal(t) | Event::Rejoin(t) => t,
        }
    }
}

/// The earliest branch event inside the step `s` taken on the element's current branch;
/// `scale` converts the scaled twist to radians, `dead_band` is relative to ω φst.
pub fn first(s: &Step, elem: &Element, scale: f64, dead_band: f64) -> Option<Event> {
    let dir = elem.direction();
    if dir == 0.0 {
        return None;
    }
    let mut event = None;
    // the farthest point of the step along the branch: its end, or where it turned
    let mut th_far = 1.0;
    if s.y1[1] * dir < -dead_band {
        event = Some(Event::Reversal(bisect(
            |th| s.at(th)[1] * dir + dead_band,
            1.0,
        )));
        th_far = turn(s, dir);
    }
    // a target passed on the way there comes first, even if the motion turned back
    if let Some(target) = elem.target().map(|t| t / scale)
        && (s.at(th_far)[0] - target) * dir >= 0.0
    {
        let th = bisect(|th| -(s.at(th)[0] - target) * dir, th_far);
        if event.is_none_or(|e: Event| th < e.at()) {
            event = Some(Event::Rejoin(th));
        }
    }
    event
}

/// The fraction of the step where the velocity along `dir` crosses zero (the extreme twist).
pub fn turn(s: &Step, dir: f64) -> f64 {
    bisect(|th| s.at(th)[1] * dir, 1.0)
}

/// θ in [0, hi] where `g` crosses from ≥ 0 to < 0 (g(0) ≥ 0 > g(hi) assumed), to 1e-13.
pub fn bisect(g: impl Fn(f64) -> f64, hi: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, hi);
    if g(lo) < 0.0 {
        return 0.0;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if g(mid) >= 0.0 {
            lo = mid
        } else {
            hi = mid
        }
        if hi - lo < 1e-13 {
            break;
        }
    }
    hi
}
