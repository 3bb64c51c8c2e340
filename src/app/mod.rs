//! The interactive explorer: egui panel and views wired to the solver and our wgpu pipelines.
//!
//! eframe runs the window (its wgpu backend, winit underneath): it already handles resize,
//! minimise and lost surfaces, and the same `Explorer::ui` runs under egui_kittest in tests and
//! offscreen for `render`. egui's own triangles of the main layer are drawn by our pipeline too
//! (`mesh`, behind the default feature `own-ui-meshes`: egui-wgpu's shader is slow on software
//! rasterisers). A solve that fits in a frame's budget runs on the UI thread when the inputs
//! change (the closed form takes microseconds, continuation a few milliseconds); a longer one
//! (multi-harmonic balance, large grids) runs on a worker (`worker`) with the last curves on
//! screen meanwhile, and so does the time-domain validation.
//!
//! `Explorer` owns every piece of state; each concern adds its methods in its own file: the solve
//! cache (`solve`), the toolbar and its files (`toolbar`), image exports (`export`), validation
//! (`validate`), the central view (`central`, `readouts`), the status line (`status`),
//! persistence (`persist`) and the window (`window`).

mod central;
pub mod design;
mod design_gpu;
pub mod design_view;
pub mod error;
mod export;
pub mod figure;
pub mod gpu;
pub mod headless;
pub mod history;
pub mod hover;
mod keys;
pub mod link;
#[cfg(feature = "own-ui-meshes")]
pub mod mesh;
pub mod panel;
mod persist;
pub mod present;
mod readouts;
pub mod resonance;
mod solve;
pub mod state;
pub mod status;
pub mod sweet_spot;
pub mod toolbar;
mod torture;
pub mod validate;
pub mod views;
mod window;
pub mod worker;

pub use error::AppError;
pub use toolbar::Action;
pub use window::{ExplorerApp, WindowOptions, run_window, run_window_with};

use egui::{Color32, Ui};
use std::path::PathBuf;
use std::time::Instant;

use crate::model::DamperParams;
use crate::model::claims;
use crate::model::grid::Curve;
use crate::model::time_domain::SimResult;
use state::{AppState, SolveInputs};
use status::Status;
use validate::Validation;

/// The column beside the damper.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InfoTab {
    Readouts,
    Claims,
}

pub struct Explorer {
    pub state: AppState,
    pub curves: Vec<Curve>,
    solved: Option<SolveInputs>,
    pub solve_error: Option<String>,
    /// The error of the last solve itself, and whether the inputs now cannot be solved at all.
    last_solve_error: Option<String>,
    inputs_invalid: bool,
    pub solve_seconds: f64,
    /// The paper's claims on the current curves, evaluated once per solve.
    pub claims: Vec<claims::Claim>,
    /// Counts solves and validation results: part of the resonance plot's key.
    generation: u64,
    /// The resonance plot last built, with its key.
    resonance: Option<(u64, resonance::Resonance)>,
    /// Curves kept for comparison ("Pin"), drawn faded behind the current ones.
    pub pinned: Vec<Curve>,
    /// Counts pins: part of the resonance plot's key.
    pin_generation: u64,
    /// Undo and redo of the design.
    history: history::History,
    /// What the column beside the damper shows.
    info_tab: InfoTab,
    /// The tour, while presenting.
    present: Option<present::Presenting>,
    /// Whether the keyboard shortcut sheet is open.
    pub shortcuts_open: bool,
    /// The panel's sliders in the last frame (Tab moves between them).
    sliders: panel::Sliders,
    /// Where the side section was drawn in the last frame (points).
    section_rect: Option<egui::Rect>,
    family_text: String,
    status: Option<Status>,
    validation: Option<Validation>,
    pub validated: Option<(DamperParams, Vec<SimResult>)>,
    /// The toolbar's file name (each button adds its own extension).
    pub file_path: String,
    /// Size in pixels of the PNG export.
    pub png_size: [u32; 2],
    /// The PNG export in progress: it renders offscreen on its own thread.
    export: Option<export::Export>,
    persist: Option<PathBuf>,
    saved: Option<AppState>,
    last_save: Instant,
    phase: f64,
    last_frame: Option<f64>,
    applied_dark: Option<bool>,
    /// Where set, egui's triangles of the main layer are drawn by our pipeline (see `mesh`);
    /// only where its GPU resources were installed.
    #[cfg(feature = "own-ui-meshes")]
    pub ui_meshes: Option<mesh::UiMeshes>,
    /// Only the resonance plot, filling the window (the plot's PNG export).
    pub plot_only: bool,
    /// The Design view: its settings, its studies on workers and what they found.
    pub design: design::Design,
    /// Solves that do not fit in a frame, off the UI thread (started at the first such solve).
    worker: Option<worker::SolveWorker>,
    /// What the worker was last asked for, and whether the curves shown are a preview of it.
    requested: Option<worker::Job>,
    pub preview: bool,
    /// Every solve in the frame (offscreen pictures, benchmarks): the same picture every time.
    pub synchronous: bool,
    /// A pointer is down: a slider may be moving.
    dragging: bool,
}

impl Explorer {
    /// A new explorer on `state`; `persist` is where the state is saved as it changes.
    pub fn new(state: AppState, persist: Option<PathBuf>) -> Explorer {
        Explorer::with_solving(state, persist, false)
    }

    /// An explorer that solves every change in the frame that asks for it: a picture of a state
    /// is then the same every time (offscreen renders, benchmarks).
    pub fn offscreen(state: AppState) -> Explorer {
        Explorer::with_solving(state, None, true)
    }

    fn with_solving(state: AppState, persist: Option<PathBuf>, synchronous: bool) -> Explorer {
        let family_text = panel::family_values_text(&state);
        let history = history::History::new(&state);
        let mut app = Explorer {
            state,
            curves: Vec::new(),
            solved: None,
            solve_error: None,
            last_solve_error: None,
            inputs_invalid: false,
            solve_seconds: 0.0,
            claims: Vec::new(),
            generation: 0,
            resonance: None,
            pinned: Vec::new(),
            pin_generation: 0,
            history,
            info_tab: InfoTab::Readouts,
            present: None,
            shortcuts_open: false,
            sliders: panel::Sliders::default(),
            section_rect: None,
            family_text,
            status: None,
            validation: None,
            validated: None,
            file_path: "damper".into(),
            png_size: [1600, 1000],
            export: None,
            persist,
            saved: None,
            last_save: Instant::now(),
            phase: 0.0,
            last_frame: None,
            applied_dark: None,
            #[cfg(feature = "own-ui-meshes")]
            ui_meshes: None,
            plot_only: false,
            design: design::Design::default(),
            worker: None,
            requested: None,
            preview: false,
            synchronous,
            dragging: false,
        };
        app.solve_if_needed();
        app
    }

    /// A solve is under way on the worker (the curves shown are older, or a preview).
    pub fn solving(&self) -> bool {
        self.worker.as_ref().is_some_and(|w| w.busy()) || self.preview
    }

    /// The curves shown are the full answer to the current inputs (or the inputs cannot be
    /// solved and say why): nothing is left to wait for.
    pub fn settled(&self) -> bool {
        !self.solving()
            && match self.state.solve_inputs() {
                Ok(inputs) => self.solved.as_ref() == Some(&inputs),
                Err(_) => true,
            }
    }

    /// The resonance plot last drawn (its data in the units shown).
    pub fn resonance_plot(&self) -> Option<std::sync::Arc<crate::render::Plot>> {
        self.resonance.as_ref().map(|(_, r)| r.plot.clone())
    }

    /// Where the side section was drawn in the last frame, in points.
    pub fn section_rect(&self) -> Option<egui::Rect> {
        self.section_rect
    }

    /// The phase of the animated motion (a picture of one instant).
    pub fn set_phase(&mut self, theta: f64) {
        if theta.is_finite() {
            self.phase = theta.rem_euclid(std::f64::consts::TAU);
        }
    }

    /// The status line's message, if any (solve errors are shown instead of it).
    pub fn status(&self) -> Option<&str> {
        self.status.as_ref().map(Status::text)
    }

    fn frame_time(&mut self, ui: &Ui) -> f64 {
        let now = ui.input(|i| i.time);
        let dt = self.last_frame.map_or(0.0, |t| (now - t).clamp(0.0, 0.1));
        self.last_frame = Some(now);
        dt
    }

    /// The whole UI, for the window, the tests and the offscreen render alike.
    pub fn ui(&mut self, ui: &mut Ui) {
        self.layout(ui);
        self.gpu_health(ui.ctx());
        #[cfg(feature = "own-ui-meshes")]
        if let Some(m) = &mut self.ui_meshes {
            m.take_over(ui.ctx(), ui.layer_id());
        }
    }

    /// Draws egui's triangles of the main layer with our pipeline, where the build has it (the
    /// default feature `own-ui-meshes`); call only once our GPU resources are installed.
    pub fn own_ui_meshes(&mut self) {
        #[cfg(feature = "own-ui-meshes")]
        {
            self.ui_meshes = Some(Default::default());
        }
    }

    /// Shows what the GPU refused in the last frame's callbacks; where our drawing of egui's
    /// triangles failed, egui-wgpu draws them from now on.
    fn gpu_health(&mut self, ctx: &egui::Context) {
        let health = gpu::GpuHealth::of(ctx);
        if let Some(e) = health.take_view_error() {
            self.status = Some(Status::Error(format!(
                "the GPU refused a view's buffers ({e}); it is tried again on the next frame"
            )));
        }
        #[cfg(feature = "own-ui-meshes")]
        if self.ui_meshes.is_some()
            && let Some(e) = health.meshes_error()
        {
            self.ui_meshes = None;
            self.status = Some(Status::Error(format!(
                "the GPU refused the UI's own drawing ({e}); egui-wgpu draws the UI instead"
            )));
        }
    }

    fn layout(&mut self, ui: &mut Ui) {
        if self.applied_dark != Some(self.state.dark) {
            ui.ctx().set_visuals(if self.state.dark {
                egui::Visuals::dark()
            } else {
                egui::Visuals::light()
            });
            self.applied_dark = Some(self.state.dark);
        }
        let dt = self.frame_time(ui);
        // a tour's transition moves the parameters as a drag does: previews until it ends
        self.dragging =
            ui.input(|i| i.pointer.any_down()) || self.present.as_ref().is_some_and(|p| p.moving());
        if let Some(w) = &self.worker {
            w.set_repaint(ui.ctx());
        }
        if self.state.animate {
            // one period in 1.5 s on screen
            self.phase = (self.phase + dt * std::f64::consts::TAU / 1.5) % std::f64::consts::TAU;
        }
        // Panels draw no fill of their own: the target is cleared to the panel colour already, and
        // on a software rasteriser every full-window fill costs several milliseconds.
        let style = ui.style().clone();
        let side = egui::Frame::side_top_panel(&style).fill(Color32::TRANSPARENT);
        let central = egui::Frame::central_panel(&style).fill(Color32::TRANSPARENT);
        if self.plot_only {
            self.solve_if_needed();
            // the legend first, so the plot gets what its wrapped lines leave
            egui::Panel::bottom("legend").frame(side).show(ui, |ui| {
                let entries = resonance::legend_entries(&self.curves, &self.pinned);
                central::legend_ui(ui, &entries)
            });
            egui::CentralPanel::default().frame(central).show(ui, |ui| {
                let h = ui.available_height().max(60.0);
                self.resonance_view(ui, h, false);
            });
            return;
        }
        let ctx = ui.ctx().clone();
        self.shortcuts(&ctx);
        self.tour_frame(&ctx);
        // the wheel over a slider steps it: the panel must not scroll then
        let wheel = egui::containers::scroll_area::ScrollSource {
            mouse_wheel: !self.sliders.hovered,
            ..Default::default()
        };
        let mut sliders = panel::Sliders {
            notes: self.sweet_spot_notes(),
            ..Default::default()
        };
        egui::Panel::left("parameters")
            .frame(side)
            .resizable(true)
            .default_size(if self.present.is_some() { 300.0 } else { 330.0 })
            .show(ui, |ui| {
                egui::ScrollArea::vertical()
                    .scroll_source(wheel)
                    .show(ui, |ui| {
                        if self.present.is_some() {
                            self.tour_panel(ui, &mut sliders);
                        } else if let Some(m) = panel::show_with(
                            ui,
                            &mut self.state,
                            &mut self.family_text,
                            &mut sliders,
                        ) {
                            self.status = Some(Status::Error(m));
                        }
                        self.sweet_spot_marker(ui, &sliders);
                    });
            });
        self.sliders = sliders;
        self.solve_if_needed();
        self.design
            .update(&self.state.params, &self.state.solver.spec(), &ctx);
        self.poll_validation();
        self.poll_export();
        if self.present.is_none() {
            egui::Panel::top("toolbar")
                .frame(side)
                .show(ui, |ui| self.toolbar(ui));
        }
        egui::Panel::bottom("status")
            .frame(side)
            .show(ui, |ui| self.status_line(ui));
        egui::CentralPanel::default()
            .frame(central)
            .show(ui, |ui| self.central(ui));
        if self.shortcuts_open {
            self.shortcut_sheet(&ctx);
        }
        if self.state.animate {
            ui.ctx().request_repaint();
        }
        let dragging = ui.input(|i| i.pointer.any_down());
        // a change is one undo step once it is finished: not mid-drag, not mid-typing, not
        // while the tour moves the parameters
        let moving = self.present.as_ref().is_some_and(|p| p.moving());
        if !dragging && !moving && !ctx.text_edit_focused() {
            self.history.commit(&self.state);
        }
        self.autosave(dragging);
    }
}
