//! One background task: a closure on its own thread, given a [`Control`] (the model's
//! [`control::Control`] of a cancel flag and a progress count, with the window to wake), its
//! result taken once by [`Task::poll`]. Every job of the explorer's that does not fit in a
//! frame runs as one: the curves' solves (`app::worker` keeps the latest asked for waiting
//! while a preview runs to its end), validation, exports, the Design view's maps and sweet
//! spots, tolerance studies, the engine's views.
//! Dropping a task cancels it. A thread that ends without a result (a panic) is told apart from
//! one still running, so no job is awaited forever. The window is woken when the thread ends,
//! however it ends.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, TryRecvError};

use crate::numerics::control;

/// Wakes the window (egui's repaint request, or nothing in tests).
pub type Repaint = Arc<dyn Fn() + Send + Sync>;

/// What a task's closure is given: whether to stop, and where to count its progress.
#[derive(Clone)]
pub struct Control {
    shared: Arc<control::Control>,
    repaint: Repaint,
}

impl Control {
    /// The flag the model's long functions poll.
    pub fn flag(&self) -> &AtomicBool {
        &self.shared.cancel
    }

    /// The flag and the count, for a model function that counts its own progress (a map).
    pub fn shared(&self) -> &control::Control {
        &self.shared
    }

    /// Wakes the window.
    pub fn wake(&self) {
        (self.repaint)();
    }

    /// Counts `n` units done, without waking the window (it shows progress as it repaints
    /// anyway).
    pub fn note_done(&self, n: usize) {
        self.shared.done.store(n, Ordering::Relaxed);
    }

    /// Counts `n` units done and wakes the window.
    pub fn set_done(&self, n: usize) {
        self.note_done(n);
        self.wake();
    }

    /// Counts one more unit done; wakes the window every `every` units.
    pub fn add_one(&self, every: usize) {
        let before = self.shared.done.fetch_add(1, Ordering::Relaxed);
        if before.is_multiple_of(every.max(1)) {
            self.wake();
        }
    }
}

/// What [`Task::poll`] finds.
pub enum Poll<T> {
    Running,
    Done(T),
    /// The thread ended without a result.
    Lost,
}

pub struct Task<T> {
    control: Control,
    result: Receiver<T>,
}

impl<T: Send + 'static> Task<T> {
    /// Runs `work` on a thread named `name`; `Err` where no thread can be started.
    pub fn spawn(
        name: &str,
        repaint: Repaint,
        work: impl FnOnce(&Control) -> T + Send + 'static,
    ) -> Result<Task<T>, String> {
        let control = Control {
            shared: Arc::default(),
            repaint,
        };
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
                let _wake = Wake(c.repaint.clone());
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
        self.control.shared.done()
    }

    pub fn cancel(&self) {
        self.control.shared.stop();
    }
}

impl<T> Drop for Task<T> {
    fn drop(&mut self) {
        self.cancel();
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
            for _ in 0..5 {
                c.add_one(2);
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

    #[test]
    fn a_panicking_task_is_lost_not_running_and_dropping_one_cancels_it() {
        let mut t: Task<()> = Task::spawn("test", quiet(), |_| panic!("on purpose")).unwrap();
        assert!(matches!(wait(&mut t), Poll::Lost));
        let (tx, rx) = std::sync::mpsc::channel();
        let t = Task::spawn("test", quiet(), move |c| {
            while !c.flag().load(Ordering::Relaxed) {
                std::thread::sleep(std::time::Duration::from_millis(1));
            }
            let _ = tx.send(());
        })
        .unwrap();
        drop(t);
        assert!(rx.recv_timeout(std::time::Duration::from_secs(10)).is_ok());
    }
}
