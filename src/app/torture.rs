//! The window torture of CI: with `DAMPER_EXPLORER_TORTURE=1` the window drives
//! itself through a resize storm, a 1×1 window, minimise and restore, hide and show, then
//! closes, and says on stderr what it saw. Not part of the command-line contract: CI's
//! `.ci/window-check` runs it under Xvfb. The steps advance on frames, not on a clock, so a
//! run is the same every time; a wall-clock cap ends a run whose window stopped answering.

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use egui::{Vec2, ViewportCommand};

/// The variable that turns it on, only with the value `1`.
pub const VAR: &str = "DAMPER_EXPLORER_TORTURE";

/// Where a run that stopped answering is ended (and failed).
const CAP: Duration = Duration::from_secs(45);
/// Frames a size is held before the next step, and most ticks to wait for it to arrive.
const HOLD_FRAMES: u32 = 3;
const WAIT_TICKS: u32 = 400;
/// Ticks the window stays minimised or hidden (the app's logic keeps ticking meanwhile).
const AWAY_TICKS: u32 = 30;

/// Turned on by the environment.
pub fn requested() -> bool {
    std::env::var_os(VAR).is_some_and(|v| v == "1")
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Step {
    /// Ask for this size in physical pixels and go on at the next tick.
    Storm([u32; 2]),
    /// Ask for this size and draw [`HOLD_FRAMES`] frames at it.
    Hold([u32; 2]),
    Minimise(bool),
    Show(bool),
    Close,
}

/// What the run saw, read after the window closed.
#[derive(Debug, Default)]
pub struct Report {
    pub ticks: u64,
    pub frames: u64,
    /// Frames drawn at 1×1 pixels.
    pub frames_1x1: u64,
    /// Distinct sizes drawn; the smallest and largest, in physical pixels.
    pub sizes: std::collections::BTreeSet<[u32; 2]>,
    pub smallest: Option<[u32; 2]>,
    pub largest: Option<[u32; 2]>,
    /// Ticks while the window said it was minimised, and while hidden.
    pub ticks_minimised: u64,
    pub ticks_hidden: u64,
    /// Frames drawn after the last restore (the window came back).
    pub frames_after_restore: u64,
    pub finished: bool,
    /// What went wrong (a size never arrived, the cap).
    pub failures: Vec<String>,
    pub seconds: f64,
}

impl Report {
    /// One line for stderr, and whether the run passed.
    pub fn verdict(&self) -> Result<String, String> {
        let line = format!(
            "torture: {} ticks, {} frames in {:.1} s; {} frames at 1x1; {} sizes drawn, {:?} to \
             {:?}; {} ticks minimised, {} hidden; {} frames after restore",
            self.ticks,
            self.frames,
            self.seconds,
            self.frames_1x1,
            self.sizes.len(),
            self.smallest.unwrap_or_default(),
            self.largest.unwrap_or_default(),
            self.ticks_minimised,
            self.ticks_hidden,
            self.frames_after_restore
        );
        let mut wrong = self.failures.clone();
        if !self.finished {
            wrong.push("the run did not reach its end".into());
        }
        if self.frames_1x1 == 0 {
            wrong.push("no frame was drawn at 1x1".into());
        }
        if self.frames_after_restore == 0 {
            wrong.push("no frame was drawn after the restore".into());
        }
        if wrong.is_empty() {
            Ok(line)
        } else {
            Err(format!("{line}; failed: {}", wrong.join("; ")))
        }
    }
}

pub struct Torture {
    steps: Vec<Step>,
    at: usize,
    /// Ticks and frames since the current step began.
    ticks_here: u32,
    frames_here: u32,
    started: Instant,
    restored: bool,
    pub report: Arc<Mutex<Report>>,
}

/// The storm's sizes: a fixed pseudo-random walk (the same every run) with the extremes in it.
fn storm() -> Vec<[u32; 2]> {
    let mut x: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = |n: u32| {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        1 + (x % u64::from(n)) as u32
    };
    let mut sizes: Vec<[u32; 2]> = (0..60).map(|_| [next(1900), next(1100)]).collect();
    sizes.splice(10..10, [[1, 1], [1900, 1], [1, 1100], [2, 2], [1900, 1100]]);
    sizes
}

impl Torture {
    pub fn new() -> Torture {
        let mut steps: Vec<Step> = storm().into_iter().map(Step::Storm).collect();
        steps.extend([
            Step::Hold([1, 1]),
            Step::Hold([3, 2]),
            Step::Hold([1, 1]),
            Step::Hold([1000, 700]),
            Step::Minimise(true),
            Step::Minimise(false),
            // what a window manager does on minimise (bare Xvfb has none): unmap the window
            Step::Show(false),
            Step::Show(true),
            Step::Hold([1200, 800]),
            Step::Close,
        ]);
        Torture {
            steps,
            at: 0,
            ticks_here: 0,
            frames_here: 0,
            started: Instant::now(),
            restored: false,
            report: Default::default(),
        }
    }

    /// Each pass of the app's logic (also while minimised or hidden): the next command.
    pub fn tick(&mut self, ctx: &egui::Context) {
        ctx.request_repaint();
        let mut r = self.report.lock().unwrap_or_else(|e| e.into_inner());
        r.ticks += 1;
        r.seconds = self.started.elapsed().as_secs_f64();
        ctx.input(|i| {
            if i.viewport().minimized == Some(true) {
                r.ticks_minimised += 1;
            }
        });
        if self.at == 0 && self.ticks_here == 0 {
            // the 640×420 floor is a hint that tiling window managers ignore: lift it
            ctx.send_viewport_cmd(ViewportCommand::MinInnerSize(Vec2::splat(1.0)));
        }
        if self.started.elapsed() > CAP {
            r.failures
                .push(format!("stopped at step {} by the cap", self.at));
            ctx.send_viewport_cmd(ViewportCommand::Close);
            return;
        }
        let Some(&step) = self.steps.get(self.at) else {
            return;
        };
        let first = self.ticks_here == 0;
        self.ticks_here += 1;
        let ppp = ctx.pixels_per_point();
        let ask = |[w, h]: [u32; 2]| {
            ctx.send_viewport_cmd(ViewportCommand::InnerSize(Vec2::new(
                w as f32 / ppp,
                h as f32 / ppp,
            )))
        };
        let done = match step {
            Step::Storm(size) => {
                ask(size);
                true
            }
            Step::Hold(size) => {
                if first {
                    ask(size);
                }
                if self.ticks_here > WAIT_TICKS {
                    r.failures.push(format!("{size:?} was never drawn"));
                    true
                } else {
                    self.frames_here >= HOLD_FRAMES
                }
            }
            Step::Minimise(on) => {
                if first {
                    ctx.send_viewport_cmd(ViewportCommand::Minimized(on));
                }
                !on || self.ticks_here > AWAY_TICKS
            }
            Step::Show(on) => {
                if first {
                    ctx.send_viewport_cmd(ViewportCommand::Visible(on));
                }
                if !on {
                    r.ticks_hidden += 1;
                } else {
                    self.restored = true;
                }
                on || self.ticks_here > AWAY_TICKS
            }
            Step::Close => {
                r.finished = true;
                ctx.send_viewport_cmd(ViewportCommand::Close);
                true
            }
        };
        if done {
            self.at += 1;
            self.ticks_here = 0;
            self.frames_here = 0;
        }
    }

    /// Each frame drawn: its size in physical pixels, and the explorer's status line (where a
    /// GPU error caught in a scope is said).
    pub fn drawn(&mut self, ctx: &egui::Context, status: Option<&str>) {
        let size = ctx.input(|i| i.viewport_rect().size()) * ctx.pixels_per_point();
        let px = [size.x.round() as u32, size.y.round() as u32];
        let mut r = self.report.lock().unwrap_or_else(|e| e.into_inner());
        r.frames += 1;
        if let Some(e) = status.filter(|s| s.contains("the GPU refused"))
            && !r.failures.iter().any(|f| f == e)
        {
            r.failures.push(e.to_string());
        }
        r.sizes.insert(px);
        if px == [1, 1] {
            r.frames_1x1 += 1;
        }
        let area = |s: [u32; 2]| u64::from(s[0]) * u64::from(s[1]);
        if r.smallest.is_none_or(|s| area(px) < area(s)) {
            r.smallest = Some(px);
        }
        if r.largest.is_none_or(|s| area(px) > area(s)) {
            r.largest = Some(px);
        }
        if self.restored {
            r.frames_after_restore += 1;
        }
        if let Some(Step::Hold(want)) = self.steps.get(self.at)
            && *want == px
        {
            self.frames_here += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_that_never_drew_at_1x1_or_after_the_restore_fails() {
        let e = Report::default().verdict().unwrap_err();
        assert!(e.contains("did not reach its end"), "{e}");
        assert!(e.contains("no frame was drawn at 1x1"), "{e}");
        assert!(e.contains("after the restore"), "{e}");
        let whole = Report {
            finished: true,
            frames_1x1: 3,
            frames_after_restore: 3,
            ..Report::default()
        };
        assert!(whole.verdict().is_ok());
        let refused = Report {
            failures: vec!["the GPU refused a view's buffers".into()],
            ..whole
        };
        assert!(refused.verdict().unwrap_err().contains("GPU refused"));
    }

    #[test]
    fn the_storm_is_the_same_every_run_and_has_the_extremes() {
        let s = storm();
        assert_eq!(s, storm());
        for extreme in [[1, 1], [1900, 1], [1, 1100]] {
            assert!(s.contains(&extreme), "{extreme:?}");
        }
        assert!(
            s.iter()
                .all(|&[w, h]| (1..=1900).contains(&w) && (1..=1100).contains(&h))
        );
        // a storm: the size changes at every step
        assert!(s.windows(2).all(|p| p[0] != p[1]));
    }
}
