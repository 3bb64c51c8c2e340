//! What a long computation shares with whoever waits on it: a flag it polls to stop, the count
//! of the units (cells, rows, samples, points) it has done, and who is told as the count grows.
//! Every long function of the model and the studies takes one (`&Control`): the command line
//! prints from its report, the explorer's background tasks (`app::task`) wake the window from
//! it, tests and scripts that neither stop nor watch pass `&Control::default()`.
//! The loops inside poll the flag alone ([`Control::flag`]).

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Told (units done, units in all) as the count grows; `'a` lets the command line lend a
/// reporter that lives on its stack.
type Tell<'a> = Box<dyn Fn(usize, usize) + Send + Sync + 'a>;

#[derive(Default)]
pub struct Control<'a> {
    /// Set to stop: work under way finishes, none new starts.
    pub cancel: AtomicBool,
    /// Units done so far.
    pub done: AtomicUsize,
    /// Units in all, once the computation has said ([`Control::begin`]); 0 before.
    total: AtomicUsize,
    /// Told each time the count reaches a multiple of `every`.
    tell: Option<Tell<'a>>,
    every: AtomicUsize,
}

impl std::fmt::Debug for Control<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Control")
            .field("cancelled", &self.cancelled())
            .field("done", &self.done())
            .field("total", &self.total())
            .field("reports", &self.tell.is_some())
            .finish()
    }
}

impl<'a> Control<'a> {
    /// A control whose count is told to `tell` at every unit (see [`Control::report_every`]).
    pub fn reporting(tell: impl Fn(usize, usize) + Send + Sync + 'a) -> Control<'a> {
        Control {
            tell: Some(Box::new(tell)),
            every: AtomicUsize::new(1),
            ..Control::default()
        }
    }

    /// Tells the count every `n` units (at least 1) from now on: the caller's choice of how
    /// often it hears (a window's progress bar needs a few dozen reports, not one a cell).
    pub fn report_every(&self, n: usize) {
        self.every.store(n.max(1), Ordering::Relaxed);
    }

    /// The flag the loops inside a computation poll.
    pub fn flag(&self) -> &AtomicBool {
        &self.cancel
    }

    pub fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }

    pub fn stop(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    pub fn done(&self) -> usize {
        self.done.load(Ordering::Relaxed)
    }

    pub fn total(&self) -> usize {
        self.total.load(Ordering::Relaxed)
    }

    /// The computation says how many units it has in all.
    pub fn begin(&self, total: usize) {
        self.total.store(total, Ordering::Relaxed);
    }

    /// Counts `k` more units done (from any thread), telling the count where it reaches a
    /// multiple of the report's step.
    pub fn count(&self, k: usize) {
        let before = self.done.fetch_add(k, Ordering::Relaxed);
        if let Some(tell) = &self.tell {
            let every = self.every.load(Ordering::Relaxed).max(1);
            if k > 0 && before / every != (before + k) / every {
                tell(before + k, self.total());
            }
        }
    }

    /// Tells the count now, wherever it stands (a pass of a map has ended).
    pub fn report(&self) {
        if let Some(tell) = &self.tell {
            tell(self.done(), self.total());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    #[test]
    fn the_count_is_told_at_each_step_of_the_report_and_on_demand() {
        let told = Mutex::new(Vec::new());
        let c = Control::reporting(|d, t| told.lock().unwrap().push((d, t)));
        c.begin(10);
        c.report_every(3);
        for _ in 0..7 {
            c.count(1);
        }
        c.count(0);
        // 5 units at once pass 9 and 12
        c.count(5);
        c.report();
        assert_eq!(c.done(), 12);
        assert_eq!(
            *told.lock().unwrap(),
            [(3, 10), (6, 10), (12, 10), (12, 10)]
        );
        let quiet = Control::default();
        quiet.count(4);
        quiet.report();
        quiet.stop();
        assert!(quiet.cancelled() && quiet.flag().load(Ordering::Relaxed));
        assert_eq!((quiet.done(), quiet.total()), (4, 0));
    }
}
