//! The eframe glue: the window around the explorer, its signals and its start-up errors.

use egui::Ui;

use super::{Explorer, gpu, torture};
use crate::model::DamperParams;

/// The eframe application around the explorer.
pub struct ExplorerApp {
    pub explorer: Explorer,
    /// Set when SIGTERM or SIGINT arrives: the window closes cleanly and the state is kept.
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
    /// CI's window torture, only where its variable asks for it.
    torture: Option<torture::Torture>,
    /// Frame times, where `--frame-stats` asks for them.
    stats: Option<FrameStats>,
}

/// Frames seen by the window: when each began and how long its work took (a bounded record).
#[derive(Default)]
pub struct FrameStats {
    last_start: Option<std::time::Instant>,
    /// Seconds between the starts of consecutive frames.
    intervals: Vec<f64>,
    /// Seconds of the explorer's own work in each frame (layout and painting submitted).
    work: Vec<f64>,
    /// Frames that brought the plot something new (curves solved, a validation), and the
    /// last generation seen.
    updates: usize,
    generation: Option<u64>,
    /// Parameter sets the panel has had, newest last, with when each first appeared (a
    /// bounded record): a drag's latency is from there to its curves on screen.
    asked: std::collections::VecDeque<(DamperParams, std::time::Instant)>,
    /// Seconds from a parameter set's first frame to the first curves of it (or of a newer
    /// one) on screen.
    latency: Vec<f64>,
    /// Seconds from the last change of the parameters to the full answer (no preview, nothing
    /// left to solve): a drag's end to the accurate curves.
    to_settled: Vec<f64>,
    /// Whether the last frame's curves were the full answer (none before the first frame).
    settled: Option<bool>,
    /// The last frame's parameters, and when they last changed.
    last_params: Option<DamperParams>,
    last_change: Option<std::time::Instant>,
}

/// Frames kept in the record: about ten minutes at 60 frames a second.
const FRAMES_KEPT: usize = 36_000;

/// Parameter sets remembered while their curves are awaited.
const ASKED_KEPT: usize = 512;

impl FrameStats {
    fn begin(&mut self) -> std::time::Instant {
        let now = std::time::Instant::now();
        if let Some(t) = self.last_start
            && self.intervals.len() < FRAMES_KEPT
        {
            self.intervals.push((now - t).as_secs_f64());
        }
        self.last_start = Some(now);
        now
    }

    fn end(&mut self, began: std::time::Instant, explorer: &Explorer) {
        if self.work.len() < FRAMES_KEPT {
            self.work.push(began.elapsed().as_secs_f64());
        }
        let now = std::time::Instant::now();
        // the first curve's parameters, as the solve will make them (a family's first value)
        if let Some(asked) = explorer
            .state
            .solve_inputs()
            .ok()
            .and_then(|i| i.specs.first().map(|s| s.params))
        {
            self.note_params(asked, began);
        }
        let generation = explorer.generation();
        if self.generation.is_some_and(|g| g != generation) {
            self.updates += 1;
            self.note_shown(explorer.curves().first().map(|c| c.params), now);
        }
        self.generation = Some(generation);
        self.note_settled(explorer.settled(), now);
    }

    /// The parameters of a frame that began at `began`.
    fn note_params(&mut self, asked: DamperParams, began: std::time::Instant) {
        // a change since the last frame (not since the last set answered: that one is gone
        // from `asked` once its curves came)
        if self.last_params != Some(asked) {
            if self.asked.len() == ASKED_KEPT {
                self.asked.pop_front();
            }
            self.asked.push_back((asked, began));
            self.last_change = Some(began);
            self.last_params = Some(asked);
        }
    }

    /// New curves on screen at `now`, of the parameters `shown`: that set and every older one
    /// are answered.
    fn note_shown(&mut self, shown: Option<DamperParams>, now: std::time::Instant) {
        if let Some(shown) = shown
            && let Some(k) = self.asked.iter().position(|(a, _)| *a == shown)
        {
            if self.latency.len() < FRAMES_KEPT {
                self.latency.push((now - self.asked[k].1).as_secs_f64());
            }
            self.asked.drain(..=k);
        }
    }

    /// Whether the curves at `now` are the full answer of the parameters.
    fn note_settled(&mut self, settled: bool, now: std::time::Instant) {
        if settled
            && self.settled == Some(false)
            && let Some(t) = self.last_change
            && self.to_settled.len() < FRAMES_KEPT
        {
            self.to_settled.push((now - t).as_secs_f64());
        }
        self.settled = Some(settled);
    }

    /// One line: frames, their rate, and the work of a frame against the interval.
    pub fn summary(&self) -> String {
        let pct = |v: &[f64], q: f64| {
            let mut v = v.to_vec();
            v.sort_by(f64::total_cmp);
            v.get(((v.len() as f64 - 1.0) * q).round() as usize)
                .copied()
                .unwrap_or(0.0)
        };
        let (gap, gap95) = (pct(&self.intervals, 0.5), pct(&self.intervals, 0.95));
        let (work, work95) = (pct(&self.work, 0.5), pct(&self.work, 0.95));
        let rate = if gap > 0.0 { 1.0 / gap } else { 0.0 };
        // the time the window was busy: idle gaps (no input, nothing moving) left out
        let span = self.intervals.iter().filter(|&&t| t < 0.25).sum::<f64>();
        let per_second = if span > 0.0 {
            self.updates as f64 / span
        } else {
            0.0
        };
        let ms = |v: &[f64]| {
            if v.is_empty() {
                "none".to_string()
            } else {
                format!(
                    "median {:.0} ms, 95th percentile {:.0} ms",
                    1e3 * pct(v, 0.5),
                    1e3 * pct(v, 0.95)
                )
            }
        };
        format!(
            "frames: {}, median interval {:.1} ms ({rate:.1} frames/s), 95th percentile {:.1} ms; \
             the explorer's layout and solves a frame (not the drawing): median {:.1} ms, 95th \
             percentile {:.1} ms; new curves {} times ({per_second:.1} a second over {span:.1} s \
             busy); from a parameter's change to its curves on screen: {}; from the last change \
             to the full answer ({} times): {}",
            self.work.len(),
            1e3 * gap,
            1e3 * gap95,
            1e3 * work,
            1e3 * work95,
            self.updates,
            ms(&self.latency),
            self.to_settled.len(),
            ms(&self.to_settled),
        )
    }
}

impl ExplorerApp {
    pub fn new(
        cc: &eframe::CreationContext<'_>,
        explorer: Explorer,
    ) -> Result<ExplorerApp, String> {
        let rs = cc
            .wgpu_render_state
            .as_ref()
            .ok_or("the window has no wgpu renderer")?;
        gpu::install(&rs.device, rs.target_format, &mut rs.renderer.write())?;
        let mut explorer = explorer;
        explorer.own_ui_meshes();
        Ok(ExplorerApp {
            explorer,
            stop: Default::default(),
            torture: None,
            stats: None,
        })
    }

    /// Closes the window when the process is asked to stop, instead of dying mid-frame.
    #[cfg(unix)]
    fn watch_signals(&self, ctx: egui::Context) -> Result<(), String> {
        use signal_hook::consts::{SIGINT, SIGTERM};
        let mut signals =
            signal_hook::iterator::Signals::new([SIGTERM, SIGINT]).map_err(|e| e.to_string())?;
        let stop = self.stop.clone();
        std::thread::spawn(move || {
            if signals.forever().next().is_some() {
                stop.store(true, std::sync::atomic::Ordering::Relaxed);
                ctx.request_repaint();
            }
        });
        Ok(())
    }

    #[cfg(not(unix))]
    fn watch_signals(&self, _ctx: egui::Context) -> Result<(), String> {
        Ok(())
    }
}

impl eframe::App for ExplorerApp {
    fn logic(&mut self, ctx: &egui::Context, _frame: &mut eframe::Frame) {
        if self.stop.load(std::sync::atomic::Ordering::Relaxed) {
            self.explorer.save_now();
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        }
        if let Some(t) = &mut self.torture {
            t.tick(ctx);
        }
    }

    fn ui(&mut self, ui: &mut Ui, _frame: &mut eframe::Frame) {
        let began = self.stats.as_mut().map(FrameStats::begin);
        self.explorer.ui(ui);
        if let (Some(s), Some(b)) = (&mut self.stats, began) {
            s.end(b, &self.explorer);
        }
        if let Some(t) = &mut self.torture {
            t.drawn(ui.ctx(), self.explorer.status());
        }
    }

    /// The panels leave their fill to the clear (see `Explorer::ui`).
    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        visuals.panel_fill.to_normalized_gamma_f32()
    }

    fn on_exit(&mut self) {
        self.explorer.save_now();
        if let Some(s) = &self.stats {
            eprintln!("{}", s.summary());
        }
    }
}

/// How the window opens.
#[derive(Clone, Debug, Default)]
pub struct WindowOptions {
    /// In presentation mode (full screen, the tour).
    pub present: bool,
    /// On the state of this link, over the restored one.
    pub open: Option<String>,
    /// Print frame statistics on closing.
    pub frame_stats: bool,
}

/// Opens the window; `Err` is one line saying what is missing and what to do.
pub fn run_window() -> Result<(), String> {
    run_window_with(WindowOptions::default())
}

/// [`run_window`] with options.
pub fn run_window_with(opts: WindowOptions) -> Result<(), String> {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("damper-explorer")
            .with_inner_size([1400.0, 900.0])
            .with_min_inner_size([640.0, 420.0])
            .with_fullscreen(opts.present),
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    let mut explorer = Explorer::restored();
    if let Some(link) = &opts.open {
        explorer.open_link(link);
    }
    let torture = torture::requested().then(torture::Torture::new);
    let report = torture.as_ref().map(|t| t.report.clone());
    eframe::run_native(
        "damper-explorer",
        options,
        Box::new(move |cc| {
            let mut app = ExplorerApp::new(cc, explorer)?;
            if opts.present {
                app.explorer.set_presenting(&cc.egui_ctx, true);
            }
            app.watch_signals(cc.egui_ctx.clone())?;
            app.torture = torture;
            app.stats = opts.frame_stats.then(FrameStats::default);
            Ok(Box::new(app) as Box<dyn eframe::App>)
        }),
    )
    .map_err(describe_start_error)?;
    if let Some(report) = report {
        let line = report.lock().unwrap_or_else(|e| e.into_inner()).verdict()?;
        eprintln!("{line}");
    }
    Ok(())
}

/// One line for each way the window can fail to start.
fn describe_start_error(e: eframe::Error) -> String {
    let headless = "the headless commands work without one: damper-explorer sweep | simulate | render --out FILE.png";
    let reason = |err: &dyn std::fmt::Display| without_source_location(&err.to_string());
    match e {
        eframe::Error::WinitEventLoop(err) => match err {
            winit::error::EventLoopError::NotSupported(_) | winit::error::EventLoopError::Os(_) => {
                format!(
                    "no display to open a window on ({}); set DISPLAY or WAYLAND_DISPLAY, or \
                     run under xvfb-run; {headless}",
                    reason(&err)
                )
            }
            other => format!("the window system failed: {}; {headless}", reason(&other)),
        },
        eframe::Error::Winit(err) => format!(
            "the window could not be created ({}); {headless}",
            reason(&err)
        ),
        eframe::Error::Wgpu(err) => format!(
            "no usable GPU adapter for the window ({}); install Mesa's GL or Vulkan drivers \
             (Debian: libegl-mesa0, mesa-vulkan-drivers) or pick a backend with \
             WGPU_BACKEND=gl|vulkan; {headless}",
            reason(&err)
        ),
        other => format!("the window could not start: {}; {headless}", reason(&other)),
    }
}

/// winit's OS errors read "os error at /…/winit-0.30.13/src/…/mod.rs:765: WHAT.": only WHAT is
/// for the user (the rest is winit's source file), on one line, without its full stop.
fn without_source_location(msg: &str) -> String {
    let mut out = String::with_capacity(msg.len());
    let mut rest = msg;
    while let Some(at) = rest.find("os error at ") {
        let after = &rest[at + "os error at ".len()..];
        // the location ends at ".rs:LINE: "
        let Some(end) = after.find(".rs:").and_then(|i| {
            let line = &after[i + 4..];
            let digits = line.find(|c: char| !c.is_ascii_digit())?;
            (digits > 0 && line[digits..].starts_with(": ")).then_some(i + 4 + digits + 2)
        }) else {
            break;
        };
        out.push_str(&rest[..at]);
        rest = &after[end..];
    }
    out.push_str(rest);
    let one_line = out.split_whitespace().collect::<Vec<_>>().join(" ");
    one_line.trim_end_matches('.').to_string()
}

#[cfg(test)]
mod tests {
    use super::{DamperParams, FrameStats, without_source_location};

    #[test]
    fn frame_statistics_report_the_rate_the_work_and_the_new_curves() {
        // 40 frames 25 ms apart with 2 ms of work each, new curves every 4th frame, then an
        // idle gap of 5 s that is not counted as busy
        let mut s = FrameStats::default();
        for i in 0..40 {
            s.intervals.push(0.025);
            s.work.push(0.002);
            if i % 4 == 0 {
                s.updates += 1;
            }
        }
        s.intervals.push(5.0);
        assert!(s.summary().ends_with("to the full answer (0 times): none"));
        s.latency = vec![0.1, 0.3, 0.1];
        s.to_settled = vec![0.5];
        let line = s.summary();
        assert!(
            line.contains("to its curves on screen: median 100 ms, 95th percentile 300 ms"),
            "{line}"
        );
        assert!(
            line.contains("full answer (1 times): median 500 ms"),
            "{line}"
        );
        assert!(
            line.starts_with("frames: 40, median interval 25.0 ms (40.0 frames/s)"),
            "{line}"
        );
        assert!(line.contains("median 2.0 ms"), "{line}");
        assert!(
            line.contains("new curves 10 times (10.0 a second over 1.0 s busy)"),
            "{line}"
        );
    }

    #[test]
    fn a_drag_s_latency_and_its_end_to_the_full_answer_are_timed_from_the_changes() {
        use std::time::{Duration, Instant};
        let t0 = Instant::now();
        let at = |ms: u64| t0 + Duration::from_millis(ms);
        let set = |p: f64| DamperParams {
            p,
            ..DamperParams::default()
        };
        let (a, b) = (set(6e4), set(7e4));
        let mut s = FrameStats::default();
        s.note_settled(true, at(0));
        // a drag: A at 0 ms, B at 10 ms; B's preview on screen at 30 ms
        s.note_params(a, at(0));
        s.note_settled(false, at(0));
        s.note_params(b, at(10));
        s.note_shown(Some(b), at(30));
        assert_eq!(s.latency, [0.020]);
        // the drag has ended: B stays, frame after frame, until its full answer at 200 ms
        for ms in [40, 50, 100] {
            s.note_params(b, at(ms));
            s.note_settled(false, at(ms));
        }
        s.note_shown(Some(b), at(200));
        s.note_settled(true, at(200));
        assert_eq!(s.latency, [0.020], "the full answer is not a new latency");
        assert_eq!(s.to_settled, [0.190], "from the last change, at 10 ms");
    }

    #[test]
    fn winit_s_source_location_is_cut_and_the_reason_kept() {
        let winit = "os error at /root/.cargo/registry/src/index.crates.io-1949cf8c6b5b557f/\
                     winit-0.30.13/src/platform_impl/linux/mod.rs:765: neither WAYLAND_DISPLAY \
                     nor WAYLAND_SOCKET nor DISPLAY is set.";
        assert_eq!(
            without_source_location(winit),
            "neither WAYLAND_DISPLAY nor WAYLAND_SOCKET nor DISPLAY is set"
        );
        // a message without a location is left as it is, on one line
        assert_eq!(
            without_source_location("the requested operation is not\nsupported by Winit"),
            "the requested operation is not supported by Winit"
        );
        // a path that is not winit's location stays: it may be what the user needs
        assert_eq!(
            without_source_location("os error at /tmp/sock: refused"),
            "os error at /tmp/sock: refused"
        );
    }
}
