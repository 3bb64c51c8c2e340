//! The interactive explorer: egui panel and views wired to the solver and our wgpu pipelines.
//!
//! eframe runs the window (its wgpu backend, winit underneath): it already handles resize,
//! minimise and lost surfaces, and the same `Explorer::ui` runs under egui_kittest in tests and
//! offscreen for `render`. egui's own triangles of the main layer are drawn by our pipeline too
//! (`mesh`: egui-wgpu's shader is slow on software rasterisers). Solving happens on the UI thread
//! when the inputs change (the closed form takes microseconds, continuation a few milliseconds);
//! the time-domain validation runs on a worker.
//!
//! `Explorer` owns every piece of state; each concern adds its methods in its own file: the solve
//! cache (`solve`), the toolbar and its files (`toolbar`), image exports (`export`), validation
//! (`validate`), the central view (`central`, `readouts`), the status line (`status`),
//! persistence (`persist`) and the window (`window`).

mod central;
pub mod error;
mod export;
pub mod gpu;
pub mod headless;
pub mod mesh;
pub mod panel;
mod persist;
mod readouts;
mod solve;
pub mod state;
pub mod status;
pub mod toolbar;
pub mod validate;
pub mod views;
mod window;

pub use error::AppError;
pub use toolbar::Action;
pub use window::{ExplorerApp, run_window};

use egui::{Color32, Ui};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use crate::model::DamperParams;
use crate::model::claims;
use crate::model::grid::Curve;
use crate::model::time_domain::SimResult;
use state::{AppState, SolveInputs};
use status::Status;
use validate::Validation;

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
    resonance: Option<(u64, Arc<crate::render::Plot>)>,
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
    pub ui_meshes: Option<mesh::UiMeshes>,
    /// Only the resonance plot, filling the window (the plot's PNG export).
    pub plot_only: bool,
}

impl Explorer {
    /// A new explorer on `state`; `persist` is where the state is saved as it changes.
    pub fn new(state: AppState, persist: Option<PathBuf>) -> Explorer {
        let family_text = panel::family_values_text(&state);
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
            ui_meshes: None,
            plot_only: false,
        };
        app.solve_if_needed();
        app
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
        if let Some(m) = &mut self.ui_meshes {
            m.take_over(ui.ctx(), ui.layer_id());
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
            egui::Panel::bottom("legend")
                .frame(side)
                .show(ui, |ui| views::legend(ui, &self.curves));
            egui::CentralPanel::default().frame(central).show(ui, |ui| {
                let h = ui.available_height().max(60.0);
                self.resonance_view(ui, h, false);
            });
            return;
        }
        egui::Panel::left("parameters")
            .frame(side)
            .resizable(true)
            .default_size(330.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    if let Some(m) = panel::show(ui, &mut self.state, &mut self.family_text) {
                        self.status = Some(Status::Error(m));
                    }
                });
            });
        self.solve_if_needed();
        self.poll_validation();
        self.poll_export();
        egui::Panel::top("toolbar")
            .frame(side)
            .show(ui, |ui| self.toolbar(ui));
        egui::Panel::bottom("status")
            .frame(side)
            .show(ui, |ui| self.status_line(ui));
        egui::CentralPanel::default()
            .frame(central)
            .show(ui, |ui| self.central(ui));
        if self.state.animate {
            ui.ctx().request_repaint();
        }
        let dragging = ui.input(|i| i.pointer.any_down());
        self.autosave(dragging);
    }
}
