//! Damped Newton on F(u) = 0, written once for first-harmonic and multi-harmonic balance: the
//! full step where it lowers ‖F‖, else halved; [`Options`] say when it has converged and when a
//! residual it cannot lower further still counts as a solution, and [`NewtonFailure`] says why it
//! stopped without one.
//!
//! The system says what each evaluation must compute ([`Need`]): where F is costly
//! (multi-harmonic balance's friction torque by AFT) a halved step's trial computes F alone, and
//! the full step's trial the Jacobian the next iteration needs, as it is nearly always taken.

use nalgebra::{DMatrix, DVector};

/// What an evaluation computes beside F.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Need {
    /// F alone: a halved step's trial.
    Residual,
    /// F and ∂F/∂u.
    Jacobian,
    /// F at what is expected to be the last iterate (its Jacobian would go unused): whatever the
    /// caller reports from there.
    Final,
}

/// A system of equations F(u) = 0 and its evaluations.
pub trait System {
    /// One evaluation: F and what else it was asked for.
    type Eval;
    fn eval(&self, u: &DVector<f64>, need: Need) -> Self::Eval;
    fn residual(e: &Self::Eval) -> &DVector<f64>;
    /// The Jacobian an evaluation for [`Need::Jacobian`] computed, taken out of it.
    fn take_jacobian(e: &mut Self::Eval) -> Option<DMatrix<f64>>;
}

/// Damped steps that do not lower ‖F‖ below `share` of its value `window` iterations back, from
/// iteration `after` on, are not closing in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stall {
    pub after: usize,
    pub window: usize,
    pub share: f64,
}

/// When Newton stops, and with what.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    pub max_iter: usize,
    /// Converged once ‖F‖ is at most this before a step.
    pub converged: f64,
    /// A residual at most this is a solution where Newton can go no further: a full step that
    /// does not lower it (round-off's floor in F), a stall, a step too small to move u, the
    /// budget.
    pub accept: f64,
    /// A trial whose ‖F‖ is below this is taken though it does not lower ‖F‖.
    pub floor: f64,
    /// A step below this share of ‖u‖ ends the iteration.
    pub step_tol: f64,
    pub stall: Option<Stall>,
    /// From a residual at most this the next step is expected to converge: its trial is
    /// evaluated for [`Need::Final`].
    pub last_step: f64,
    /// Most halvings of one step.
    pub halvings: usize,
}

/// A converged solve: the solution, its evaluation and ‖F‖ there.
#[derive(Debug)]
pub struct Solved<E> {
    pub u: DVector<f64>,
    pub eval: E,
    pub residual: f64,
    pub iterations: usize,
}

/// Why a Newton solve stopped without a solution.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum NewtonFailure {
    #[error("the residual is not finite")]
    NotFinite,
    #[error("Newton left the finite numbers")]
    LeftFinite,
    #[error("no Jacobian")]
    NoJacobian,
    #[error("the Jacobian is singular (residual {residual:.1e} after {iterations} iterations)")]
    Singular { residual: f64, iterations: usize },
    #[error(
        "Newton found no descent direction (residual {residual:.1e} after {iterations} iterations)"
    )]
    NoDescent { residual: f64, iterations: usize },
    /// Damped steps that stopped lowering ‖F‖ ([`Options::stall`]).
    #[error("Newton stalls (residual {residual:.1e} after {iterations} iterations)")]
    Stalls { residual: f64, iterations: usize },
    /// A step too small to move the unknowns, short of the residual's tolerance.
    #[error("Newton stalled at residual {residual:.1e} after {iterations} iterations")]
    StepTooSmall { residual: f64, iterations: usize },
    #[error("Newton did not converge in {max_iter} iterations (residual {residual:.1e})")]
    Budget { max_iter: usize, residual: f64 },
}

/// Newton from `u` under `opts`.
pub fn solve<S: System + ?Sized>(
    sys: &S,
    mut u: DVector<f64>,
    opts: &Options,
) -> Result<Solved<S::Eval>, NewtonFailure> {
    let solved = |u: DVector<f64>, eval: S::Eval, iterations: usize| {
        if !u.iter().all(|v| v.is_finite()) {
            return Err(NewtonFailure::LeftFinite);
        }
        let residual = S::residual(&eval).norm();
        Ok(Solved {
            u,
            eval,
            residual,
            iterations,
        })
    };
    let mut e = sys.eval(&u, Need::Jacobian);
    let mut history = Vec::with_capacity(opts.max_iter);
    for it in 0..opts.max_iter {
        let norm0 = S::residual(&e).norm();
        if !norm0.is_finite() {
            return Err(NewtonFailure::NotFinite);
        }
        if let Some(st) = opts.stall
            && it >= st.after
            && norm0 > st.share * history[it - st.window]
        {
            if norm0 <= opts.accept {
                return solved(u, e, it);
            }
            return Err(NewtonFailure::Stalls {
                residual: norm0,
                iterations: it,
            });
        }
        history.push(norm0);
        if norm0 <= opts.converged {
            return solved(u, e, it);
        }
        let j = match S::take_jacobian(&mut e) {
            Some(j) => j,
            None => {
                e = sys.eval(&u, Need::Jacobian);
                S::take_jacobian(&mut e).ok_or(NewtonFailure::NoJacobian)?
            }
        };
        let Some(step) = j.lu().solve(&(-S::residual(&e))) else {
            return Err(NewtonFailure::Singular {
                residual: norm0,
                iterations: it,
            });
        };
        let full = &u + &step;
        let need = if norm0 <= opts.last_step {
            Need::Final
        } else {
            Need::Jacobian
        };
        let trial = sys.eval(&full, need);
        let small = step.norm() <= opts.step_tol * full.norm();
        let lowered = |n: f64| n < norm0 || n < opts.floor;
        if lowered(S::residual(&trial).norm()) {
            u = full;
            e = trial;
        } else if norm0 <= opts.accept {
            // round-off's floor in F, below the tolerance that verifies a solution: halving the
            // step only crawls along it
            return solved(u, e, it);
        } else {
            let mut t = 0.5;
            let mut next = None;
            for _ in 0..opts.halvings {
                let candidate = &u + &step * t;
                if lowered(S::residual(&sys.eval(&candidate, Need::Residual)).norm()) {
                    next = Some(candidate);
                    break;
                }
                t *= 0.5;
            }
            let Some(candidate) = next else {
                return Err(NewtonFailure::NoDescent {
                    residual: norm0,
                    iterations: it,
                });
            };
            u = candidate;
            e = sys.eval(&u, Need::Jacobian);
        }
        if small {
            let residual = S::residual(&e).norm();
            return if residual <= opts.accept {
                solved(u, e, it + 1)
            } else {
                Err(NewtonFailure::StepTooSmall {
                    residual,
                    iterations: it + 1,
                })
            };
        }
    }
    let residual = S::residual(&e).norm();
    if residual <= opts.accept {
        return solved(u, e, opts.max_iter);
    }
    Err(NewtonFailure::Budget {
        max_iter: opts.max_iter,
        residual,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::RefCell;

    /// F(u) = u² − c, counting what each evaluation was asked for.
    struct Square {
        c: f64,
        needs: RefCell<Vec<Need>>,
    }

    impl System for Square {
        type Eval = (DVector<f64>, Option<DMatrix<f64>>);
        fn eval(&self, u: &DVector<f64>, need: Need) -> Self::Eval {
            self.needs.borrow_mut().push(need);
            let f = DVector::from_element(1, u[0] * u[0] - self.c);
            let j = (need == Need::Jacobian).then(|| DMatrix::from_element(1, 1, 2.0 * u[0]));
            (f, j)
        }
        fn residual(e: &Self::Eval) -> &DVector<f64> {
            &e.0
        }
        fn take_jacobian(e: &mut Self::Eval) -> Option<DMatrix<f64>> {
            e.1.take()
        }
    }

    const OPTS: Options = Options {
        max_iter: 40,
        converged: 1e-12,
        accept: 1e-9,
        floor: 0.0,
        step_tol: 1e-14,
        stall: None,
        last_step: 1e-4,
        halvings: 30,
    };

    fn square(c: f64) -> Square {
        Square {
            c,
            needs: RefCell::new(Vec::new()),
        }
    }

    #[test]
    fn it_converges_to_the_root_and_evaluates_the_last_step_for_the_caller() {
        let sys = square(2.0);
        let s = solve(&sys, DVector::from_element(1, 1.0), &OPTS).unwrap();
        let root = 2f64.sqrt();
        assert!(
            (s.u[0] - root).abs() <= 1e-12 * root,
            "{} against {root}",
            s.u[0]
        );
        assert!(s.residual <= OPTS.converged, "{}", s.residual);
        // quadratic convergence from 1: a handful of steps, not dozens
        assert!(
            (3..=8).contains(&s.iterations),
            "{} iterations",
            s.iterations
        );
        // the step from below 1e-4 was evaluated for the caller, without a Jacobian, and it is
        // the evaluation handed back
        let needs = sys.needs.borrow();
        assert_eq!(needs.last(), Some(&Need::Final), "{needs:?}");
        assert!(s.eval.1.is_none());
    }

    #[test]
    fn a_step_that_overshoots_is_halved() {
        // from 0.05 the full step for u² = 1 lands near 10, where ‖F‖ is far larger
        let sys = square(1.0);
        let s = solve(&sys, DVector::from_element(1, 0.05), &OPTS).unwrap();
        assert!((s.u[0] - 1.0).abs() < 1e-12, "{}", s.u[0]);
        assert!(sys.needs.borrow().contains(&Need::Residual));
    }

    /// F(u) = u − 1 with a Jacobian `scale` times too large: each step goes 1/scale of the way.
    struct Slow {
        scale: f64,
    }

    impl System for Slow {
        type Eval = (DVector<f64>, Option<DMatrix<f64>>);
        fn eval(&self, u: &DVector<f64>, _: Need) -> Self::Eval {
            (
                DVector::from_element(1, u[0] - 1.0),
                Some(DMatrix::from_element(1, 1, self.scale)),
            )
        }
        fn residual(e: &Self::Eval) -> &DVector<f64> {
            &e.0
        }
        fn take_jacobian(e: &mut Self::Eval) -> Option<DMatrix<f64>> {
            e.1.take()
        }
    }

    #[test]
    fn it_says_why_it_stopped() {
        // J = 2u = 0 at the start
        let e = solve(&square(2.0), DVector::from_element(1, 0.0), &OPTS).unwrap_err();
        assert!(
            matches!(e, NewtonFailure::Singular { iterations: 0, .. }),
            "{e}"
        );
        // steps that lower ‖F‖ by 1 % each: past the sixth, less than a tenth in four
        let stalling = Options {
            stall: Some(Stall {
                after: 6,
                window: 4,
                share: 0.9,
            }),
            ..OPTS
        };
        let slow = Slow { scale: 100.0 };
        let e = solve(&slow, DVector::from_element(1, 2.0), &stalling).unwrap_err();
        assert!(
            matches!(e, NewtonFailure::Stalls { iterations: 6, .. }),
            "{e}"
        );
        let budget = Options {
            max_iter: 2,
            ..OPTS
        };
        let e = solve(&slow, DVector::from_element(1, 2.0), &budget).unwrap_err();
        assert!(
            matches!(e, NewtonFailure::Budget { max_iter: 2, .. }),
            "{e}"
        );
        assert!(e.to_string().contains("in 2 iterations"), "{e}");
        // a residual the budget leaves below `accept` is a solution
        let loose = Options {
            accept: 0.99,
            ..budget
        };
        let s = solve(&slow, DVector::from_element(1, 2.0), &loose).unwrap();
        assert!(
            (s.residual - 0.99f64.powi(2)).abs() < 1e-12,
            "{}",
            s.residual
        );
    }
}
