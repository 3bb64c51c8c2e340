//! The curves solved off the UI thread, for solves that do not fit in a frame (multi-harmonic
//! balance, large grids): the latest request wins, a newer full solve cancels a running one
//! (between batches of the sweep's chunks), and the window keeps drawing the curves it has meanwhile.
//! While a slider is dragged the explorer asks for a preview (a thinned grid, few harmonics),
//! which runs to its end so that the picture follows the drag, and the full answer after it.

use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::time::Instant;

use super::state::SolveInputs;
use crate::model::grid::{Curve, GammaGrid, Solver};
use crate::model::solver::{SolverSpec, for_each_chunk, solver_for};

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

#[derive(Default)]
struct Queue {
    next: Option<Job>,
    running: Option<Job>,
    done: Option<Done>,
    quit: bool,
}

struct Shared {
    queue: Mutex<Queue>,
    wake: Condvar,
    cancel: AtomicBool,
    repaint: Mutex<Option<egui::Context>>,
}

pub struct SolveWorker {
    shared: Arc<Shared>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl SolveWorker {
    pub fn new() -> SolveWorker {
        let shared = Arc::new(Shared {
            queue: Mutex::new(Queue::default()),
            wake: Condvar::new(),
            cancel: AtomicBool::new(false),
            repaint: Mutex::new(None),
        });
        let s = shared.clone();
        let thread = std::thread::Builder::new()
            .name("solve".into())
            .spawn(move || run(&s))
            .ok();
        SolveWorker { shared, thread }
    }

    /// The window to wake when a solve finishes.
    pub fn set_repaint(&self, ctx: &egui::Context) {
        if let Ok(mut r) = self.shared.repaint.lock() {
            *r = Some(ctx.clone());
        }
    }

    /// Asks for `job` unless it is the one running (and not being cancelled) or waiting; a
    /// running full solve of other inputs is cancelled, a running preview is left to finish.
    pub fn request(&self, job: Job) {
        let Ok(mut q) = self.shared.queue.lock() else {
            return;
        };
        // a job cancelled for a preview (a click mid-solve) and asked for again once the
        // pointer is up must run again: it will deliver nothing as it stands
        let cancelling = self.shared.cancel.load(Ordering::Relaxed);
        if (q.running.as_ref() == Some(&job) && !cancelling) || q.next.as_ref() == Some(&job) {
            return;
        }
        if q.running.as_ref().is_some_and(|r| !r.preview) {
            self.shared.cancel.store(true, Ordering::Relaxed);
        }
        q.next = Some(job);
        self.shared.wake.notify_one();
    }

    /// Drops the waiting job and cancels the running one, whatever it is (the frame has solved
    /// newer inputs itself); busy until it has stopped, within one batch of chunks.
    pub fn cancel(&self) {
        let Ok(mut q) = self.shared.queue.lock() else {
            return;
        };
        q.next = None;
        q.done = None;
        if q.running.is_some() {
            self.shared.cancel.store(true, Ordering::Relaxed);
        }
    }

    /// The last finished solve, once.
    pub fn take(&self) -> Option<Done> {
        self.shared.queue.lock().ok()?.done.take()
    }

    /// Whether a solve is running, waiting, or finished and not yet taken (until the next frame
    /// takes it, the curves shown are still the old ones).
    pub fn busy(&self) -> bool {
        self.shared
            .queue
            .lock()
            .map(|q| q.running.is_some() || q.next.is_some() || q.done.is_some())
            .unwrap_or(false)
    }

    /// Whether the thread could be started (without it every solve runs in the frame).
    pub fn available(&self) -> bool {
        self.thread.is_some()
    }
}

impl Default for SolveWorker {
    fn default() -> Self {
        SolveWorker::new()
    }
}

impl Drop for SolveWorker {
    fn drop(&mut self) {
        if let Ok(mut q) = self.shared.queue.lock() {
            q.quit = true;
        }
        self.shared.cancel.store(true, Ordering::Relaxed);
        self.shared.wake.notify_one();
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn run(shared: &Shared) {
    loop {
        let job = {
            let Ok(mut q) = shared.queue.lock() else {
                return;
            };
            loop {
                if q.quit {
                    return;
                }
                if let Some(job) = q.next.take() {
                    q.running = Some(job.clone());
                    break job;
                }
                q = match shared.wake.wait(q) {
                    Ok(q) => q,
                    Err(_) => return,
                };
            }
        };
        shared.cancel.store(false, Ordering::Relaxed);
        let t = Instant::now();
        let result = solve(&job, &shared.cancel);
        let cancelled = shared.cancel.load(Ordering::Relaxed);
        if let Ok(mut q) = shared.queue.lock() {
            q.running = None;
            if !cancelled {
                q.done = Some(Done {
                    job,
                    result,
                    seconds: t.elapsed().as_secs_f64(),
                });
            }
        }
        if let Ok(r) = shared.repaint.lock()
            && let Some(ctx) = r.as_ref()
        {
            ctx.request_repaint();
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

/// Solves every curve of a job, the curves in parallel, each in chunks of the grid with the
/// cancel flag read between them.
pub fn solve(job: &Job, cancel: &AtomicBool) -> Result<Vec<Curve>, String> {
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
                if cancel.load(Ordering::Relaxed) {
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

    fn wait(w: &SolveWorker) -> Done {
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
        let w = SolveWorker::new();
        assert!(w.available());
        w.request(job(0.7e5, false));
        // asked again before it ends: the first full solve is cancelled, the second delivered
        w.request(job(0.9e5, false));
        let d = wait(&w);
        assert_eq!(d.job, job(0.9e5, false));
        let curves = d.result.unwrap();
        assert_eq!(curves[0].params.p, 0.9e5);
        assert_eq!(curves[0].points.len(), 500);
        assert_eq!(curves[0].solver, Solver::MultiHarmonic);
        w.request(job(1.1e5, true));
        let d = wait(&w);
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
        let w = SolveWorker::new();
        let full = job(0.7e5, false);
        w.request(full.clone());
        for _ in 0..400 {
            if w.shared.queue.lock().unwrap().running.is_some() {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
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
        let w = SolveWorker::new();
        w.request(job(0.7e5, false));
        // once it runs: cancelled at once, it delivers nothing (left alone, it would)
        for _ in 0..400 {
            if w.shared.queue.lock().unwrap().running.is_some() {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        w.cancel();
        for _ in 0..2000 {
            if !w.busy() {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        assert!(!w.busy(), "the cancelled solve is still running");
        assert!(w.take().is_none());
    }
}
