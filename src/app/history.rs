//! Undo and redo of the design: the parameters, the variants, the family and the γ grid. What
//! only changes the view (theme, units, the selected γ) is not a step. A change becomes a step
//! once it is finished: a slider drag when the button is let go, typing when the field is left.

use super::state::{AppState, Family};
use crate::model::DamperParams;

/// Most steps kept.
const DEPTH: usize = 200;

/// The part of the state undo restores.
#[derive(Clone, Debug, PartialEq)]
struct Design {
    params: DamperParams,
    family: Option<Family>,
    gamma_min: f64,
    gamma_max: f64,
    gamma_points: usize,
    log_gamma: bool,
}

impl Design {
    fn of(s: &AppState) -> Design {
        Design {
            params: s.params,
            family: s.family.clone(),
            gamma_min: s.gamma_min,
            gamma_max: s.gamma_max,
            gamma_points: s.gamma_points,
            log_gamma: s.log_gamma,
        }
    }

    fn apply(self, s: &mut AppState) {
        s.params = self.params;
        s.family = self.family;
        s.gamma_min = self.gamma_min;
        s.gamma_max = self.gamma_max;
        s.gamma_points = self.gamma_points;
        s.log_gamma = self.log_gamma;
        s.selected_gamma = s.selected_gamma.clamp(s.gamma_min, s.gamma_max);
    }
}

#[derive(Clone, Debug)]
pub struct History {
    past: Vec<Design>,
    future: Vec<Design>,
    current: Design,
}

impl History {
    pub fn new(state: &AppState) -> History {
        History {
            past: Vec::new(),
            future: Vec::new(),
            current: Design::of(state),
        }
    }

    /// Records a finished change of the design as one step; true if there was one.
    pub fn commit(&mut self, state: &AppState) -> bool {
        let now = Design::of(state);
        if now == self.current {
            return false;
        }
        self.past.push(std::mem::replace(&mut self.current, now));
        if self.past.len() > DEPTH {
            self.past.remove(0);
        }
        self.future.clear();
        true
    }

    /// Back one step (a change not yet finished counts as the last step); false if there is
    /// none.
    pub fn undo(&mut self, state: &mut AppState) -> bool {
        self.commit(state);
        let Some(prev) = self.past.pop() else {
            return false;
        };
        self.future
            .push(std::mem::replace(&mut self.current, prev.clone()));
        prev.apply(state);
        true
    }

    /// Forward one step; false if there is none.
    pub fn redo(&mut self, state: &mut AppState) -> bool {
        let Some(next) = self.future.pop() else {
            return false;
        };
        self.past
            .push(std::mem::replace(&mut self.current, next.clone()));
        next.apply(state);
        true
    }

    pub fn can_undo(&self, state: &AppState) -> bool {
        !self.past.is_empty() || Design::of(state) != self.current
    }

    pub fn can_redo(&self) -> bool {
        !self.future.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn undo_and_redo_walk_the_steps_exactly() {
        let mut s = AppState::default();
        let mut h = History::new(&s);
        let paper = s.params;
        assert!(!h.can_undo(&s) && !h.undo(&mut s));
        s.params.p = 1.1e5;
        assert!(h.commit(&s));
        s.params.c = 0.3;
        s.selected_gamma = 2.0; // a view setting, kept through undo
        assert!(h.commit(&s));
        let second = s.params;
        assert!(h.undo(&mut s));
        assert_eq!(s.params, DamperParams { p: 1.1e5, ..paper });
        assert_eq!(s.selected_gamma, 2.0);
        assert!(h.undo(&mut s));
        assert_eq!(s.params, paper);
        assert!(h.redo(&mut s) && h.redo(&mut s));
        assert_eq!(s.params, second);
        assert!(!h.redo(&mut s));
        // a new change after an undo drops the redo steps
        assert!(h.undo(&mut s));
        s.params.mu = 0.3;
        assert!(h.commit(&s));
        assert!(!h.can_redo());
    }

    #[test]
    fn an_unfinished_change_is_undone_and_can_be_redone() {
        let mut s = AppState::default();
        let mut h = History::new(&s);
        s.params.p = 2e5;
        h.commit(&s);
        s.params.p = 3e5; // mid-drag: not committed
        assert!(h.undo(&mut s));
        assert_eq!(s.params.p, 2e5);
        assert!(h.undo(&mut s));
        assert_eq!(s.params.p, 0.6e5);
        assert!(h.redo(&mut s) && h.redo(&mut s));
        assert_eq!(s.params.p, 3e5);
    }
}
