//! Time-domain validation of the current curve on a worker thread: progress, cancel, and a
//! parameter change cancels it.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use crate::model::DamperParams;
use crate::model::time_domain::{self, SimOptions, SimResult};

/// What the worker leaves behind: the simulated points, or why they failed.
type Outcome = Option<Result<Vec<SimResult>, String>>;

pub struct Validation {
    pub params: DamperParams,
    pub gammas: Vec<f64>,
    cancel: Arc<AtomicBool>,
    done: Arc<AtomicUsize>,
    result: Arc<Mutex<Outcome>>,
}

impl Validation {
    /// Starts simulating `params` at each γ; `repaint` is called as points finish.
    pub fn start(
        params: DamperParams,
        gammas: Vec<f64>,
        repaint: impl Fn() + Send + Sync + 'static,
    ) -> Validation {
        let cancel = Arc::new(AtomicBool::new(false));
        let done = Arc::new(AtomicUsize::new(0));
        let result = Arc::new(Mutex::new(None));
        let (c, d, r, g) = (cancel.clone(), done.clone(), result.clone(), gammas.clone());
        std::thread::spawn(move || {
            let progress = |n: usize, _total: usize| {
                d.store(n, Ordering::Relaxed);
                repaint();
            };
            let run = || {
                time_domain::sweep(&params, &g, &SimOptions::default(), &c, &progress)
                    .map_err(|e| e.to_string())
            };
            // its own workers, so the UI's solves never queue behind long simulations
            let out = match rayon::ThreadPoolBuilder::new().build() {
                Ok(pool) => pool.install(run),
                Err(_) => run(),
            };
            if let Ok(mut slot) = r.lock() {
                *slot = Some(out);
            }
            repaint();
        });
        Validation {
            params,
            gammas,
            cancel,
            done,
            result,
        }
    }

    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    pub fn progress(&self) -> f32 {
        self.done.load(Ordering::Relaxed) as f32 / self.gammas.len().max(1) as f32
    }

    /// The finished result, once.
    pub fn take(&self) -> Outcome {
        self.result.lock().ok().and_then(|mut r| r.take())
    }
}

impl Drop for Validation {
    fn drop(&mut self) {
        self.cancel();
    }
}
