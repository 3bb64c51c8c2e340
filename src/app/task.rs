//! One background task: a closure on its own thread, given a [`Control`] (the model's
//! [`control::Control`] of a cancel flag and a progress count, which wakes the window as it
//! counts), its result taken once by [`Task::poll`]. Every job of the explorer's that does not fit in a
//! frame runs as one: the curves' solves (`app::worker` keeps the latest asked for waiting
//! while a preview runs to its end), validation, exports, the Design view's maps and sweet
//! spots, tolerance studies, the engine's views.
//! Jobs of one kind that newer inputs replace, on a pool they share, are held by [`Latest`]
//! (the Design view's maps and sweet spots): the replaced one winds down before the next starts.
//! Dropping a task cancels it. A thread that ends without a result (a panic) is told apart from
//! one still running, so no job is awaited forever. The window is woken when the thread ends,
//! however it ends.

use std::sync::Arc;
use std::sync::mpsc::{Receiver, TryRecvError};

use crate::numerics::control;

/// Wakes the window (egui's repaint request, or nothing in tests).
pub type Repaint = Arc<dyn Fn() + Send + Sync>;

/// What a task's closure is given: whether to stop, and where to count its progress, which
/// wakes the window (at every unit, unless the closure asks for fewer with
/// [`Control::report_every`]).
pub type Control = control::Control<'static>;

/// What [`Task::poll`] finds.
pub enum Poll<T> {
    Running,
    Done(T),
    /// The thread ended without a result.
    Lost,
}

pub struct Task<T> {
    control: Arc<Control>,
    result: Receiver<T>,
}

impl<T: Send + 'static> Task<T> {
    /// Runs `work` on a thread named `name`; `Err` where no thread can be started.
    pub fn spawn(
        name: &str,
        repaint: Repaint,
        work: impl FnOnce(&Control) -> T + Send + 'static,
    ) -> Result<Task<T>, String> {
        let wake = repaint.clone();
        let control = Arc::new(Control::reporting(move |_, _| wake()));
        let (tx, rx) = std::sync::mpsc::channel();
        let c = control.clone();
        std::thread::Builder::new()
            .name(name.into())
            .spawn(move || {
                // wakes the window as the thread ends, by a panic too
                struct Wake(Repaint);
                impl Drop for Wake {
                    fn drop(&mut self) {
                        (self.0)();
                    }
                }
                let _wake = Wake(repaint);
                // dropped before the wake (locals drop in reverse): a window woken by a panic
                // finds the task lost, not running
                let tx = tx;
                // the task may be gone (its window closed, its job replaced): nobody to tell
                let _ = tx.send(work(&c));
            })
            .map_err(|e| format!("cannot start the {name}: {e}"))?;
        Ok(Task {
            control,
            result: rx,
        })
    }
}

impl<T> Task<T> {
    /// The result, once it has come.
    pub fn poll(&mut self) -> Poll<T> {
        match self.result.try_recv() {
            Ok(r) => Poll::Done(r),
            Err(TryRecvError::Empty) => Poll::Running,
            Err(TryRecvError::Disconnected) => Poll::Lost,
        }
    }

    /// The units its closure has counted done.
    pub fn done(&self) -> usize {
        self.control.done()
    }

    pub fn cancel(&self) {
        self.control.stop();
    }
}

impl<T> Drop for Task<T> {
    fn drop(&mut self) {
        self.cancel();
    }
}

/// A job that [`Latest`] holds: the inputs it was started for, and how to stop it.
pub trait Job {
    type Inputs: PartialEq + Clone;
    fn inputs(&self) -> &Self::Inputs;
    fn cancel(&self);
}

/// Said in place of the answer of a job whose thread ended without one.
pub const LOST: &str =
    "the study stopped without an answer (a fault in the program): change an input to try again";

/// The latest job of one kind, where jobs share a pool: the one for the inputs asked for now;
/// those it replaced, cancelled and winding down (the next starts only once they have ended, so
/// a stale job never holds the pool); the inputs waiting for them; and the inputs whose thread
/// last ended without an answer, not started again.
pub struct Latest<J: Job> {
    running: Option<J>,
    winding: Vec<J>,
    waiting: Option<J::Inputs>,
    lost: Option<J::Inputs>,
}

impl<J: Job> Default for Latest<J> {
    fn default() -> Self {
        Latest {
            running: None,
            winding: Vec::new(),
            waiting: None,
            lost: None,
        }
    }
}

impl<J: Job> Latest<J> {
    /// Asks for the job of `inputs` (whose answer is in hand where `answered`): a running job of
    /// other inputs winds down, even where the answer is in hand (back to earlier inputs); one
    /// is started by `start`, or waits for the replaced ones to end, unless it runs or is
    /// answered. `Err`: why none runs for them ([`LOST`], or `start`'s error).
    pub fn ask(
        &mut self,
        inputs: J::Inputs,
        answered: bool,
        start: impl FnOnce(J::Inputs) -> Result<J, String>,
    ) -> Result<(), String> {
        let running = self.running.as_ref().is_some_and(|j| *j.inputs() == inputs);
        if !running {
            self.wind_down();
        }
        self.waiting = None;
        if self.lost.as_ref() == Some(&inputs) {
            return Err(LOST.into());
        }
        if running || answered {
            return Ok(());
        }
        if !self.winding.is_empty() {
            self.waiting = Some(inputs);
            return Ok(());
        }
        self.running = Some(start(inputs)?);
        Ok(())
    }

    /// Asks for none: the running job winds down, none waits.
    pub fn ask_none(&mut self) {
        self.wind_down();
        self.waiting = None;
    }

    /// The inputs waiting are no longer asked for (a job not yet begun is not begun).
    pub fn forget_waiting(&mut self) {
        self.waiting = None;
    }

    fn wind_down(&mut self) {
        if let Some(j) = self.running.take() {
            j.cancel();
            self.winding.push(j);
        }
    }

    pub fn running(&self) -> Option<&J> {
        self.running.as_ref()
    }

    pub fn running_mut(&mut self) -> Option<&mut J> {
        self.running.as_mut()
    }

    /// The running job has ended: taken out; where `lost` (its thread ended without an
    /// answer) its inputs are not started again.
    pub fn end(&mut self, lost: bool) -> Option<J> {
        let j = self.running.take()?;
        if lost {
            self.lost = Some(j.inputs().clone());
        }
        Some(j)
    }

    pub fn waiting(&self) -> Option<&J::Inputs> {
        self.waiting.as_ref()
    }

    /// Keeps the winding-down jobs for which `still` (given each) is true: those that have not
    /// ended.
    pub fn retain_winding(&mut self, still: impl FnMut(&mut J) -> bool) {
        self.winding.retain_mut(still);
    }

    /// Nothing runs, waits or winds down.
    pub fn is_idle(&self) -> bool {
        self.running.is_none() && self.waiting.is_none() && self.winding.is_empty()
    }
}

/// The window's repaint request as a [`Repaint`].
pub fn repaint_of(ctx: &egui::Context) -> Repaint {
    let ctx = ctx.clone();
    Arc::new(move || ctx.request_repaint())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quiet() -> Repaint {
        Arc::new(|| {})
    }

    fn wait<T>(t: &mut Task<T>) -> Poll<T> {
        let start = std::time::Instant::now();
        loop {
            match t.poll() {
                Poll::Running => {
                    assert!(start.elapsed().as_secs() < 10, "the task never ended");
                    std::thread::sleep(std::time::Duration::from_millis(1));
                }
                other => return other,
            }
        }
    }

    #[test]
    fn a_result_is_taken_once_and_progress_counted() {
        let mut t = Task::spawn("test", quiet(), |c| {
            c.report_every(2);
            for _ in 0..5 {
                c.count(1);
            }
            41 + 1
        })
        .unwrap();
        assert!(matches!(wait(&mut t), Poll::Done(42)));
        assert_eq!(t.done(), 5);
        assert!(matches!(t.poll(), Poll::Lost));
    }

    /// The wake comes after the result (or its loss): the frame it starts finds the task ended.
    #[test]
    fn a_window_woken_as_a_task_ends_finds_it_ended() {
        for round in 0..20 {
            let (tx, woken) = std::sync::mpsc::channel();
            let repaint: Repaint = Arc::new(move || {
                let _ = tx.send(());
            });
            let mut t: Task<usize> = Task::spawn("test", repaint, move |_| {
                if round % 2 == 1 {
                    panic!("on purpose");
                }
                round
            })
            .unwrap();
            woken
                .recv_timeout(std::time::Duration::from_secs(10))
                .unwrap();
            match t.poll() {
                Poll::Done(r) => assert_eq!(r, round),
                Poll::Lost => assert_eq!(round % 2, 1, "round {round} lost its answer"),
                Poll::Running => panic!("round {round}: woken while still running"),
            }
        }
    }

    /// A job that runs until cancelled.
    struct Until {
        inputs: u32,
        task: Task<()>,
    }

    impl Job for Until {
        type Inputs = u32;
        fn inputs(&self) -> &u32 {
            &self.inputs
        }
        fn cancel(&self) {
            self.task.cancel();
        }
    }

    fn until(inputs: u32, started: &mut Vec<u32>) -> Result<Until, String> {
        started.push(inputs);
        let task = Task::spawn("test", quiet(), |c| {
            while !c.cancelled() {
                std::thread::sleep(std::time::Duration::from_millis(1));
            }
        })?;
        Ok(Until { inputs, task })
    }

    #[test]
    fn a_newer_ask_winds_the_job_down_and_starts_once_it_has_ended() {
        let (mut latest, mut started) = (Latest::default(), Vec::new());
        latest.ask(1, false, |i| until(i, &mut started)).unwrap();
        latest.ask(1, false, |i| until(i, &mut started)).unwrap();
        assert_eq!(
            started,
            [1],
            "the job running for the inputs is not started again"
        );
        latest.ask(2, false, |i| until(i, &mut started)).unwrap();
        assert_eq!(started, [1], "started while the replaced job still ran");
        assert_eq!(
            (latest.waiting(), latest.running().is_none()),
            (Some(&2), true)
        );
        let t = std::time::Instant::now();
        while !latest.winding.is_empty() {
            assert!(
                t.elapsed().as_secs() < 10,
                "the replaced job never wound down"
            );
            latest.retain_winding(|j| matches!(j.task.poll(), Poll::Running));
        }
        latest.ask(2, false, |i| until(i, &mut started)).unwrap();
        assert_eq!(started, [1, 2]);
        assert_eq!(latest.running().map(|j| j.inputs), Some(2));
        // inputs whose answer is in hand: the job of others winds down, none starts
        latest.ask(1, true, |i| until(i, &mut started)).unwrap();
        assert_eq!(started, [1, 2]);
        assert!(latest.running().is_none() && latest.waiting().is_none());
        latest.ask_none();
        assert!(!latest.is_idle(), "a job winding down is not idle");
    }

    #[test]
    fn a_lost_job_is_not_started_again_and_a_failed_start_is_said() {
        let (mut latest, mut started) = (Latest::default(), Vec::new());
        latest.ask(1, false, |i| until(i, &mut started)).unwrap();
        assert!(latest.end(true).is_some());
        let e = latest
            .ask(1, false, |i| until(i, &mut started))
            .unwrap_err();
        assert_eq!((e.as_str(), started.as_slice()), (LOST, &[1][..]));
        latest.ask(3, false, |i| until(i, &mut started)).unwrap();
        assert_eq!(started, [1, 3], "other inputs start");
        assert!(latest.end(false).is_some());
        let e = latest.ask(4, false, |_| Err::<Until, _>("no thread".into()));
        assert_eq!(e, Err("no thread".to_string()));
        assert!(latest.is_idle());
        assert!(latest.ask(1, false, |i| until(i, &mut started)).is_err());
    }

    #[test]
    fn a_panicking_task_is_lost_not_running_and_dropping_one_cancels_it() {
        let mut t: Task<()> = Task::spawn("test", quiet(), |_| panic!("on purpose")).unwrap();
        assert!(matches!(wait(&mut t), Poll::Lost));
        let (tx, rx) = std::sync::mpsc::channel();
        let t = Task::spawn("test", quiet(), move |c| {
            while !c.cancelled() {
                std::thread::sleep(std::time::Duration::from_millis(1));
            }
            let _ = tx.send(());
        })
        .unwrap();
        drop(t);
        assert!(rx.recv_timeout(std::time::Duration::from_secs(10)).is_ok());
    }
}
