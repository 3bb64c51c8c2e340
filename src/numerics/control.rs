//! What a long computation shares with whoever waits on it: a flag it polls to stop, and the
//! count of the units (cells, samples, points) it has done. The command line's maps and the
//! explorer's background tasks (`app::task`) hand the same type to the model's long functions,
//! which take its flag (`&control.cancel`) where they need no count.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

#[derive(Debug, Default)]
pub struct Control {
    /// Set to stop: work under way finishes, none new starts.
    pub cancel: AtomicBool,
    /// Units done so far.
    pub done: AtomicUsize,
}

impl Control {
    pub fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }

    pub fn stop(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    pub fn done(&self) -> usize {
        self.done.load(Ordering::Relaxed)
    }
}
