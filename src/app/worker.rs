//! The curves solved off the UI thread, each solve a [`Task`], for solves that do not fit in a
//! frame (multi-harmonic balance, large grids): the latest request wins, a newer full solve
//! cancels a running one (between batches of the sweep's chunks), and the window keeps drawing
//! the curves it has meanwhile.
//! While a slider is dragged the explorer asks for a preview (a thinned grid, few harmonics),
//! which runs to its end so that the picture follows the drag, and the full answer after it.

use rayon::prelude::*;

use std::sync::{Arc, Mutex};
use std::time::Instant;

use super::state::SolveInputs;
use super::task::{Poll, Repaint, Task};
use crate::model::grid::{Curve, GammaGrid, Solver};
use crate::model::solver::{SolverSpec, for_each_chunk, solver_for};
use crate::numerics::control::Control;

/// Points of a preview, and the most harmonics it keeps.
pub const PREVIEW_POINTS: usize = 80;
pub const PREVIEW_HARMONICS: usize = 7;

/// One solve asked for.
#[derive(Clone, Debug, PartialEq)]
pub struct Job {
    pub inputs: SolveInputs,
    /// A preview: thinned grid, few harmonics.
    pub preview: bool,
}

/// A finished solve.
pub struct Done {
    pub job: Job,
    pub result: Result<Vec<Curve>, String>,
    pub seconds: f64,
}

/// The solve under way.
struct Running {
    job: Job,
    task: Task<(Result<Vec<Curve>, String>, f64)>,
    /// Cancelled: what it delivers is dropped.
    cancelled: bool,
}

/// The latest solve asked for, one [`Task`] at a time: the one running, the one waiting for
/// it to end (the latest asked for), and the last delivered until taken. The next starts as the
/// UI thread next looks (its frame, which the ending task wakes).
#[derive(Default)]
pub struct SolveWorker {
    /// The window to wake, read as a solve ends (the worker may be made before it is known).
    window: Arc<Mutex<Option<egui::Context>>>,
    running: Option<Running>,
    next: Option<Job>,
    done: Option<Done>,
    /// Why a solve's thread could not be started, once one could not.
    unavailable: Option<String>,
}

impl SolveWorker {
    pub fn new() -> SolveWorker {
        SolveWorker::default()
    }

    /// The window to wake when a solve finishes: the first one given (a window has one
    /// context for its life; the frame gives it every time, as the worker may be new).
    pub fn set_repaint(&self, ctx: &egui::Context) {
        if let Ok(mut w) = self.window.lock()
            && w.is_none()
        {
            *w = Some(ctx.clone());
        }
    }

    /// Asks for `job` unless it is the one running (and not being cancelled) or waiting; a
    /// running full solve of other inputs is cancelled, a running preview is left to finish.
    pub fn request(&mut self, job: Job) {
        self.pump();
        // a job cancelled for a preview (a click mid-solve) and asked for again once the
        // pointer is up must run again: it will deliver nothing as it stands
        let same = self
            .running
            .as_ref()
            .is_some_and(|r| r.job == job && !r.cancelled);
        if same || self.next.as_ref() == Some(&job) {
            return;
        }
        if let Some(r) = self.running.as_mut().filter(|r| !r.job.preview) {
            r.task.cancel();
            r.cancelled = true;
        }
        self.next = Some(job);
        self.pump();
    }

    /// Drops the waiting job and cancels the running one, whatever it is (the frame has solved
    /// newer inputs itself); busy until it has stopped, within one batch of chunks.
    pub fn cancel(&mut self) {
        self.next = None;
        self.done = None;
        if let Some(r) = &mut self.running {
            r.task.cancel();
            r.cancelled = true;
        }
    }

    /// The last finished solve, once.
    pub fn take(&mut self) -> Option<Done> {
        self.pump();
        self.done.take()
    }

    /// Whether a solve is running, waiting, or finished and not yet taken (until the next frame
    /// takes it, the curves shown are still the old ones).
    pub fn busy(&self) -> bool {
        self.running.is_some() || self.next.is_some() || self.done.is_some()
    }

    /// Whether a solve's thread could be started (without one every solve runs in the frame).
    pub fn available(&self) -> bool {
        self.unavailable.is_none()
    }

    /// Collects the running solve if it has ended and starts the waiting one if none runs.
    fn pump(&mut self) {
        if let Some(r) = &mut self.running {
            let (result, seconds) = match r.task.poll() {
                Poll::Running => return,
                Poll::Done(r) => r,
                Poll::Lost => (Err("the solve stopped unexpectedly".into()), 0.0),
            };
            if !r.cancelled {
                self.done = Some(Done {
                    job: r.job.clone(),
                    result,
                    seconds,
                });
            }
            self.running = None;
        }
        let Some(job) = self.next.take() else {
            return;
        };
        let window = self.window.clone();
        let repaint: Repaint = Arc::new(move || {
            if let Ok(w) = window.lock()
                && let Some(ctx) = w.as_ref()
            {
                ctx.request_repaint();
            }
        });
        let j = job.clone();
        let started = Task::spawn("solve", repaint, move |c| {
            let t = Instant::now();
            let result = solve(&j, c);
            (result, t.elapsed().as_secs_f64())
        });
        match started {
            Ok(task) => {
                self.running = Some(Running {
                    job,
                    task,
                    cancelled: false,
                })
            }
            Err(e) => {
                // said as the solve's answer; later solves run in the frame (`available`)
                self.done = Some(Done {
                    job,
                    result: Err(e.clone()),
                    seconds: 0.0,
                });
                self.unavailable = Some(e);
            }
        }
    }
}

/// The grid and solver of a job: a preview thins the grid and caps the harmonics.
pub fn plan(job: &Job) -> (GammaGrid, SolverSpec) {
    let mut spec = job.inputs.solver;
    if !job.preview {
        return (job.inputs.grid, spec);
    }
    if spec.kind == Some(Solver::MultiHarmonic) || spec.kind.is_none() {
        let h = spec.mhb.harmonics.unwrap_or(PREVIEW_HARMONICS);
        spec.mhb.harmonics = Some(h.min(PREVIEW_HARMONICS));
    }
    (job.inputs.grid.thinned(PREVIEW_POINTS), spec)
}

/// Solves every curve of a job, the curves in parallel, each in chunks of the grid with
/// `control` read between them.
pub fn solve(job: &Job, control: &Control) -> Result<Vec<Curve>, String> {
    let (grid, spec) = plan(job);
    job.inputs
        .specs
        .par_iter()
        .map(|c| {
            let derived = c.params.derived().map_err(|e| e.to_string())?;
            let solver = solver_for(&c.params, &spec).map_err(|e| e.to_string())?;
            let mut points = Vec::with_capacity(grid.n);
            // the sweep's own chunks, so the numbers are the command line's
            for_each_chunk(solver.plan(&grid).as_ref(), grid.n, |mut c| {
                if control.cancelled() {
                    return Err("cancelled".to_string());
                }
                points.append(&mut c);
                Ok(())
            })?;
            Ok(Curve {
                label: c.label.clone(),
                params: c.params,
                derived,
                solver: solver.kind(),
                points,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::state::AppState;

    fn job(p: f64, preview: bool) -> Job {
        let mut st = AppState::default();
        st.params.p = p;
        st.solver.multi = true;
        Job {
            inputs: st.solve_inputs().unwrap(),
            preview,
        }
    }

    fn wait(w: &mut SolveWorker) -> Done {
        for _ in 0..2000 {
            if let Some(d) = w.take() {
                return d;
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        panic!("the worker never finished");
    }

    #[test]
    fn the_latest_request_wins_and_a_preview_is_thinned() {
        let mut w = SolveWorker::new();
        w.request(job(0.7e5, false));
        assert!(w.available(), "the solve's thread started");
        // asked again before it ends: the first full solve is cancelled, the second delivered
        w.request(job(0.9e5, false));
        let d = wait(&mut w);
        assert_eq!(d.job, job(0.9e5, false));
        let curves = d.result.unwrap();
        assert_eq!(curves[0].params.p, 0.9e5);
        assert_eq!(curves[0].points.len(), 500);
        assert_eq!(curves[0].solver, Solver::MultiHarmonic);
        w.request(job(1.1e5, true));
        let d = wait(&mut w);
        let curves = d.result.unwrap();
        assert_eq!(curves[0].points.len(), PREVIEW_POINTS);
        let kept = curves[0].points[40].solutions[0]
            .motion
            .as_ref()
            .unwrap()
            .harmonics;
        assert!(kept <= PREVIEW_HARMONICS, "{kept}");
        assert!(!w.busy());
    }

    #[test]
    fn a_full_solve_cancelled_for_a_preview_and_asked_for_again_is_delivered() {
        // a click while the curves are solved: the full solve gives way to a preview, and the
        // next frame (pointer up) asks for the same full solve while it is still stopping
        let mut w = SolveWorker::new();
        let full = job(0.7e5, false);
        w.request(full.clone());
        assert!(
            w.running.is_some(),
            "a request starts at once where none runs"
        );
        w.request(job(0.7e5, true));
        w.request(full.clone());
        for _ in 0..4000 {
            if let Some(d) = w.take()
                && d.job == full
            {
                assert_eq!(d.result.unwrap()[0].points.len(), 500);
                return;
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        panic!("the full solve asked for again was never delivered");
    }

    #[test]
    fn a_cancelled_solve_stops_and_delivers_nothing() {
        let mut w = SolveWorker::new();
        w.request(job(0.7e5, false));
        // once it runs: cancelled at once, it delivers nothing (left alone, it would)
        assert!(w.running.is_some());
        w.cancel();
        for _ in 0..2000 {
            // what the frame does: takes what came (nothing), which collects the ended task
            assert!(w.take().is_none());
            if !w.busy() {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        assert!(!w.busy(), "the cancelled solve is still running");
    }
}
