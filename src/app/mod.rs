//! The interactive explorer: egui panel and views wired to the solver and our wgpu pipelines.
//!
//! eframe runs the window (its wgpu backend, winit underneath): it already handles resize,
//! minimise and lost surfaces, and the same `Explorer::ui` runs under egui_kittest in tests and
//! offscreen for `render`. egui's own triangles of the main layer are drawn by our pipeline too
//! (`mesh`: egui-wgpu's shader is slow on software rasterisers). Solving happens on the UI thread
//! when the inputs change (the closed form takes microseconds, continuation a few milliseconds);
//! the time-domain validation runs on a worker.

pub mod gpu;
pub mod headless;
pub mod mesh;
pub mod panel;
pub mod state;
pub mod validate;
pub mod views;

use egui::{Color32, RichText, Ui, Vec2};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use crate::model::DamperParams;
use crate::model::claims;
use crate::model::friction::Friction;
use crate::model::grid::Curve;
use crate::model::solver::SolverSpec;
use crate::model::sweep;
use crate::model::time_domain::SimResult;
use crate::report;
use state::{AppState, SolveInputs};
use validate::Validation;

/// Most points a validation simulates: the grid is thinned to this.
const VALIDATION_POINTS: usize = 40;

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
    status: Option<(String, bool)>,
    validation: Option<Validation>,
    pub validated: Option<(DamperParams, Vec<SimResult>)>,
    /// The toolbar's file name (each button adds its own extension).
    pub file_path: String,
    /// Size in pixels of the PNG export.
    pub png_size: [u32; 2],
    /// The PNG export in progress: it renders offscreen on its own thread.
    export: Option<(PathBuf, std::sync::mpsc::Receiver<Result<(), String>>)>,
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

    /// Restores the last state (reporting a broken file) and saves there from now on.
    pub fn restored() -> Explorer {
        let path = state::state_path();
        let (state, status) = match &path {
            Some(p) if p.exists() => match AppState::load(p) {
                Ok(s) => (s, None),
                Err(e) => (
                    AppState::default(),
                    Some(format!("{e}; starting from the paper's data")),
                ),
            },
            _ => (AppState::default(), None),
        };
        let broken = status.is_some();
        // keep a broken file (it is the user's): this session saves beside it
        let persist = match (&path, broken) {
            (Some(p), true) => Some(p.with_extension("recovered.toml")),
            _ => path.clone(),
        };
        let mut app = Explorer::new(state, persist);
        if let Some(s) = status {
            let beside = app.persist.as_ref().map(|p| p.display().to_string());
            app.status = Some((
                format!(
                    "{s}; this session is kept in {}",
                    beside.unwrap_or_default()
                ),
                true,
            ));
        }
        app
    }

    /// Re-solves when the parameters, the family or the grid changed; keeps the last good curves
    /// (and says why) when the new inputs cannot be solved.
    pub fn solve_if_needed(&mut self) {
        let inputs = match self.state.solve_inputs() {
            Ok(i) => i,
            Err(e) => {
                self.solve_error = Some(e.to_string());
                self.inputs_invalid = true;
                return;
            }
        };
        if self.solved.as_ref() == Some(&inputs) {
            // back to inputs already solved: their curves are the ones shown
            if std::mem::take(&mut self.inputs_invalid) {
                self.solve_error = self.last_solve_error.clone();
            }
            return;
        }
        self.inputs_invalid = false;
        // cancel first: the validation's workers would otherwise delay this solve
        let first = inputs.specs.first().map(|s| s.params);
        if self
            .validation
            .as_ref()
            .is_some_and(|v| Some(v.params) != first)
        {
            self.validation = None; // dropping cancels it
            self.status = Some(("validation cancelled: the parameters changed".into(), false));
        }
        let t = Instant::now();
        match sweep::solve_family(&inputs.specs, &inputs.grid, &SolverSpec::default()) {
            Ok(c) => {
                self.curves = c;
                self.solve_error = None;
            }
            Err(e) => self.solve_error = Some(e.to_string()),
        }
        self.last_solve_error = self.solve_error.clone();
        self.solve_seconds = t.elapsed().as_secs_f64();
        self.solved = Some(inputs);
        self.generation += 1;
        self.claims = claims::evaluate(
            &self.curves,
            self.state.family.as_ref().map(|f| f.values.as_slice()),
        );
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
                        self.status = Some((m, true));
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

    fn toolbar(&mut self, ui: &mut Ui) {
        ui.horizontal_wrapped(|ui| {
            ui.strong("damper-explorer");
            ui.separator();
            ui.checkbox(&mut self.state.dark, "dark");
            ui.checkbox(&mut self.state.animate, "animate");
            ui.separator();
            match &self.validation {
                Some(v) => {
                    ui.add(
                        egui::ProgressBar::new(v.progress())
                            .desired_width(140.0)
                            .show_percentage(),
                    );
                    if ui.button("Cancel").clicked() {
                        self.validation = None;
                        self.status = Some(("validation cancelled".into(), false));
                    }
                }
                None => {
                    if ui
                        .button("Validate")
                        .on_hover_text(
                            "simulate the equations of motion over the γ grid and mark the results",
                        )
                        .clicked()
                    {
                        self.start_validation(ui.ctx().clone());
                    }
                }
            }
            ui.separator();
            ui.add(egui::TextEdit::singleline(&mut self.file_path).desired_width(140.0))
                .on_hover_text("file name without extension; each button adds its own");
            for (label, ext) in [
                ("Save", "toml"),
                ("Load", "toml"),
                ("CSV", "csv"),
                ("JSON", "json"),
                ("PNG", "png"),
                ("Plot PNG", "png"),
            ] {
                let tip = match label {
                    "PNG" => "the whole explorer, at the size given on the right",
                    "Plot PNG" => "the resonance plot alone (NAME-plot.png), at that size",
                    _ => "",
                };
                if ui.button(label).on_hover_text(tip).clicked() {
                    let path = if label == "Plot PNG" {
                        plot_png_path(&self.file_path)
                    } else {
                        with_ext(&self.file_path, ext)
                    };
                    let r = match label {
                        "Save" => self
                            .state
                            .save(&path)
                            .map(|_| format!("saved {}", path.display())),
                        "Load" => self.load(&path),
                        "CSV" | "JSON" if self.solve_error.is_some() => Err(
                            "not exported: the curves shown are not those of the current inputs"
                                .to_string(),
                        ),
                        "CSV" => write(&path, &report::curves_csv(&self.curves)),
                        "JSON" => write(&path, &report::curves_json(&self.curves)),
                        "PNG" => {
                            self.start_export(ui.ctx().clone(), path, headless::Picture::Explorer)
                        }
                        _ => self.start_export(ui.ctx().clone(), path, headless::Picture::Plot),
                    };
                    self.status = Some(match r {
                        Ok(m) => (m, false),
                        Err(e) => (e, true),
                    });
                }
            }
            ui.add(
                egui::DragValue::new(&mut self.png_size[0])
                    .range(64..=8192)
                    .prefix("PNG "),
            );
            ui.add(
                egui::DragValue::new(&mut self.png_size[1])
                    .range(64..=8192)
                    .prefix("× "),
            );
        });
    }

    fn load(&mut self, path: &Path) -> Result<String, String> {
        let s = AppState::load(path)?;
        self.state = AppState {
            dark: self.state.dark,
            ..s
        };
        self.family_text = panel::family_values_text(&self.state);
        Ok(format!("loaded {}", path.display()))
    }

    fn status_line(&mut self, ui: &mut Ui) {
        ui.horizontal(|ui| {
            if let Some(e) = &self.solve_error {
                ui.colored_label(Color32::from_rgb(230, 90, 80), format!("cannot solve: {e}"));
            } else if let Some((m, err)) = &self.status {
                let c = if *err {
                    Color32::from_rgb(230, 90, 80)
                } else {
                    ui.visuals().text_color()
                };
                ui.colored_label(c, m);
            }
            ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                ui.weak(format!("solved in {:.2} ms", self.solve_seconds * 1e3));
            });
        });
    }

    fn start_validation(&mut self, ctx: egui::Context) {
        let Some(curve) = self.curves.first() else {
            return;
        };
        let step = curve.points.len().div_ceil(VALIDATION_POINTS).max(1);
        let gammas: Vec<f64> = curve.points.iter().step_by(step).map(|p| p.gamma).collect();
        self.validated = None;
        self.validation = Some(Validation::start(curve.params, gammas, move || {
            ctx.request_repaint()
        }));
    }

    /// Starts rendering the PNG on a thread: a large image takes seconds on a software
    /// rasteriser, and the window must not freeze meanwhile.
    fn start_export(
        &mut self,
        ctx: egui::Context,
        path: PathBuf,
        picture: headless::Picture,
    ) -> Result<String, String> {
        if let Some((p, _)) = &self.export {
            return Err(format!("still writing {}", p.display()));
        }
        let (tx, rx) = std::sync::mpsc::channel();
        let state = self.state.clone();
        let [width, height] = self.png_size;
        let out = path.clone();
        std::thread::Builder::new()
            .name("png export".into())
            .spawn(move || {
                // wakes the window when the thread ends, also by a panic (the result is then
                // missing, and the window says so)
                struct Wake(egui::Context);
                impl Drop for Wake {
                    fn drop(&mut self) {
                        self.0.request_repaint();
                    }
                }
                let _wake = Wake(ctx);
                // dropped before `_wake`, so the window wakes to a result or a closed channel
                let tx = tx;
                // the receiver may be gone (the explorer closed): nothing to tell then
                let _ = tx.send(headless::render_png(&state, width, height, picture, &out));
            })
            .map_err(|e| format!("cannot start the PNG export: {e}"))?;
        let m = format!("writing {} …", path.display());
        self.export = Some((path, rx));
        Ok(m)
    }

    fn poll_export(&mut self) {
        let Some((path, rx)) = &self.export else {
            return;
        };
        let r = match rx.try_recv() {
            Err(std::sync::mpsc::TryRecvError::Empty) => return,
            Ok(r) => r,
            Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                Err("the export stopped without a result".into())
            }
        };
        self.status = Some(match r {
            Ok(()) => (format!("wrote {}", path.display()), false),
            Err(e) => (format!("cannot write {}: {e}", path.display()), true),
        });
        self.export = None;
    }

    /// The status line's message, if any (solve errors are shown instead of it).
    pub fn status(&self) -> Option<&str> {
        self.status.as_ref().map(|(m, _)| m.as_str())
    }

    fn poll_validation(&mut self) {
        let Some(v) = &self.validation else { return };
        if let Some(r) = v.take() {
            let params = v.params;
            self.validation = None;
            match r {
                Ok(results) => {
                    let gap = self.largest_gap(&results);
                    self.status = Some((gap, false));
                    self.validated = Some((params, results));
                    self.generation += 1;
                }
                Err(e) => self.status = Some((format!("validation: {e}"), true)),
            }
        }
    }

    /// The largest relative gap between simulation and harmonic balance, as a sentence.
    fn largest_gap(&self, results: &[SimResult]) -> String {
        let Some(curve) = self.curves.first() else {
            return String::new();
        };
        let mut worst = (0.0f64, 0.0f64, "a2");
        for r in results {
            let Some(p) = curve.points.iter().min_by(|a, b| {
                (a.gamma - r.gamma)
                    .abs()
                    .total_cmp(&(b.gamma - r.gamma).abs())
            }) else {
                continue;
            };
            let Some(s) = p
                .solutions
                .iter()
                .min_by(|a, b| (a.a2 - r.a2).abs().total_cmp(&(b.a2 - r.a2).abs()))
            else {
                continue;
            };
            for (name, hb, td) in [("a1", s.a1, r.a1), ("a2", s.a2, r.a2)] {
                let g = (td / hb - 1.0).abs();
                if g > worst.0 {
                    worst = (g, r.gamma, name);
                }
            }
        }
        let unconverged = results.iter().filter(|r| !r.converged).count();
        format!(
            "validated {} points: largest gap between simulation and harmonic balance {:.1} % ({} at γ = {:.3}){}",
            results.len(),
            100.0 * worst.0,
            worst.2,
            worst.1,
            if unconverged > 0 {
                format!("; {unconverged} did not converge")
            } else {
                String::new()
            }
        )
    }

    /// The simulated points the plot marks: those of the first curve's parameters (a family's
    /// first curve, too), once they are ready.
    pub fn validation_shown(&self) -> Option<&[SimResult]> {
        shown(&self.validated, &self.curves)
    }

    /// The resonance curves `height` points high across the available width, with their axes,
    /// hover readout and (where `legend`) the legend below; a click or drag selects γ.
    fn resonance_view(&mut self, ui: &mut Ui, height: f32, legend: bool) {
        let dark = self.state.dark;
        let (rect, resp) = views::allocate_plot(ui, Vec2::new(ui.available_width(), height));
        let size = views::area_px(ui, rect);
        let fraction = |x: f32| f64::from((x - rect.left()) / rect.width().max(1.0));
        if (resp.clicked() || resp.dragged())
            && let Some(pos) = resp.interact_pointer_pos()
        {
            let g = views::gamma_at(&views::gamma_axis(&self.state), fraction(pos.x));
            self.state.selected_gamma = g.clamp(self.state.gamma_min, self.state.gamma_max);
        }
        let validation = shown(&self.validated, &self.curves);
        // what the resonance plot shows changes with a solve, a validation, a view setting or
        // its size, not with the animation: the plot (and its transform) is rebuilt, and
        // uploaded, only then
        let key = {
            use std::hash::{Hash, Hasher};
            let mut h = std::collections::hash_map::DefaultHasher::new();
            let st = &self.state;
            (self.generation, validation.map(<[_]>::len), dark).hash(&mut h);
            (st.show_a1, st.show_a2, st.log_amplitude, st.log_gamma).hash(&mut h);
            st.selected_gamma.to_bits().hash(&mut h);
            (size[0].to_bits(), size[1].to_bits()).hash(&mut h);
            h.finish()
        };
        let plot = match &self.resonance {
            Some((k, plot)) if *k == key => plot.clone(),
            _ => {
                let t = views::resonance_transform(&self.curves, &self.state, size);
                let plot = Arc::new(views::resonance_plot(
                    &self.curves,
                    &self.state,
                    t,
                    validation,
                    dark,
                ));
                self.resonance = Some((key, plot.clone()));
                plot
            }
        };
        let t = plot.transform;
        views::paint_plot(ui, ui.scope_id().with("resonance"), rect, plot, Some(key));
        views::axes(ui, rect, &t, "γ = ω/ω0", "a = A/φst");
        if let Some(pos) = resp.hover_pos().filter(|p| rect.contains(*p)) {
            let text = self.hover_text(views::gamma_at(&t.x, fraction(pos.x)));
            resp.on_hover_text_at_pointer(text);
        }
        if legend {
            views::legend(ui, &self.curves);
        }
    }

    fn central(&mut self, ui: &mut Ui) {
        let dark = self.state.dark;
        self.resonance_view(ui, (ui.available_height() * 0.58).max(160.0), true);
        // the loop, the schematic and the readouts at the selected γ
        let Some(s) = views::selected_solution(&self.curves, self.state.selected_gamma).cloned()
        else {
            return;
        };
        let Some(curve) = self.curves.first() else {
            return;
        };
        let friction = Friction::of(&curve.params, &curve.derived);
        let theta = self.phase;
        let h = (ui.available_height() - 6.0).max(120.0);
        ui.horizontal(|ui| {
            let w = (ui.available_width() / 3.0).max(120.0);
            let (rect, _) = views::allocate_plot(ui, Vec2::new(w, h));
            let lp = views::loop_plot(&s, &friction, theta, views::area_px(ui, rect), dark);
            let lt = lp.transform;
            views::paint_plot(ui, ui.scope_id().with("loop"), rect, Arc::new(lp), None);
            views::axes(ui, rect, &lt, "φ1 [µrad]", "M [N m]");
            let side = h.min(w);
            let (srect, _) = ui.allocate_exact_size(Vec2::splat(side), egui::Sense::hover());
            views::paint_schematic(
                ui,
                ui.scope_id().with("schematic"),
                srect,
                views::schematic_state(&s, &friction, theta),
            );
            let label = curve.label.clone();
            ui.vertical(|ui| {
                ui.label(RichText::new(format!("γ = {:.3} · {label}", s.gamma)).strong());
                self.readouts(ui, &s);
            });
        });
    }

    fn hover_text(&self, gamma: f64) -> String {
        let mut out = format!("γ = {gamma:.4}");
        for c in &self.curves {
            let Some(p) = c
                .points
                .iter()
                .min_by(|a, b| (a.gamma - gamma).abs().total_cmp(&(b.gamma - gamma).abs()))
            else {
                continue;
            };
            out.push_str(&format!(
                "\n{} ({} solution{})",
                c.label,
                p.solutions.len(),
                if p.solutions.len() == 1 { "" } else { "s" }
            ));
            for s in &p.solutions {
                let stable = match s.stable {
                    Some(true) => "stable",
                    Some(false) => "unstable",
                    None => "stability undecided",
                };
                out.push_str(&format!("\n  a1 = {:.4}, a2 = {:.4}, {stable}", s.a1, s.a2));
                if !s.within_microslip {
                    out.push_str(&format!(
                        "\n  outside microslip: torque {:.1} N m > Ms = {:.1} N m",
                        s.torque_amplitude, s.ms
                    ));
                }
            }
        }
        out
    }

    fn readouts(&self, ui: &mut Ui, s: &crate::model::steady::SteadyState) {
        egui::Grid::new("readouts")
            .num_columns(2)
            .striped(true)
            .show(ui, |ui| {
                let row = |ui: &mut Ui, k: &str, v: String| {
                    ui.label(k);
                    ui.label(v);
                    ui.end_row();
                };
                row(
                    ui,
                    "A1, A2",
                    format!("{:.2}, {:.2} µrad", s.amp1 * 1e6, s.amp2 * 1e6),
                );
                row(
                    ui,
                    "phase lags",
                    format!(
                        "{:.1}°, {:.1}°",
                        s.phase1.to_degrees(),
                        s.phase2.to_degrees()
                    ),
                );
                row(
                    ui,
                    "torque / Ms",
                    format!("{:.1} / {:.1} N m", s.torque_amplitude, s.ms),
                );
                row(
                    ui,
                    "in gross slip",
                    format!("{:.0} % of the period", 100.0 * s.gross_slip_share),
                );
                row(
                    ui,
                    "energy: discs",
                    format!("{:.3e} J/cycle, {:.2} W", s.energy_discs, s.heat_discs),
                );
                row(
                    ui,
                    "energy: oil",
                    format!("{:.3e} J/cycle, {:.2} W", s.energy_oil, s.heat_oil),
                );
            });
        if s.energy_oil < 0.0 {
            ui.colored_label(
                Color32::from_rgb(230, 160, 60),
                "the printed coupling feeds energy in through the oil here",
            );
        }
        ui.collapsing("The paper's claims", |ui| {
            for c in &self.claims {
                let (mark, color) = match c.holds {
                    Some(true) => ("holds", Color32::from_rgb(90, 180, 90)),
                    Some(false) => ("does not hold", Color32::from_rgb(230, 90, 80)),
                    None => ("undecided", ui.visuals().weak_text_color()),
                };
                ui.horizontal_wrapped(|ui| {
                    ui.colored_label(color, mark);
                    ui.label(c.text);
                });
                ui.weak(&c.evidence);
            }
        });
    }

    fn autosave(&mut self, dragging: bool) {
        let Some(path) = &self.persist else { return };
        // not in the middle of a drag: the state is saved once the slider is let go
        if dragging
            || self.saved.as_ref() == Some(&self.state)
            || self.last_save.elapsed().as_secs_f64() < 1.0
        {
            return;
        }
        self.last_save = Instant::now();
        match self.state.save(path) {
            Ok(()) => self.saved = Some(self.state.clone()),
            Err(e) => {
                self.status = Some((format!("cannot keep the state: {e}"), true));
                self.persist = None;
            }
        }
    }

    /// Saves now (on exit).
    pub fn save_now(&mut self) {
        if let Some(path) = &self.persist
            && self.saved.as_ref() != Some(&self.state)
        {
            let _ = self.state.save(path);
        }
    }
}

fn shown<'a>(
    validated: &'a Option<(DamperParams, Vec<SimResult>)>,
    curves: &[Curve],
) -> Option<&'a [SimResult]> {
    let first = curves.first().map(|c| c.params);
    validated
        .as_ref()
        .filter(|(p, _)| Some(*p) == first)
        .map(|(_, r)| r.as_slice())
}

fn with_ext(stem: &str, ext: &str) -> PathBuf {
    let p = PathBuf::from(stem);
    if p.extension().is_some_and(|e| e == ext) {
        p
    } else {
        p.with_extension(ext)
    }
}

/// Where "Plot PNG" writes: NAME-plot.png beside NAME.png, whatever extension NAME was given.
fn plot_png_path(name: &str) -> PathBuf {
    let p = PathBuf::from(name);
    let stem = p
        .file_stem()
        .map_or_else(|| "damper".into(), |s| s.to_string_lossy().into_owned());
    p.with_file_name(format!("{stem}-plot.png"))
}

fn write(path: &Path, text: &str) -> Result<String, String> {
    report::write_atomic(path, text.as_bytes())
        .map(|_| format!("wrote {}", path.display()))
        .map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// The eframe application around the explorer.
pub struct ExplorerApp {
    pub explorer: Explorer,
    /// Set when SIGTERM or SIGINT arrives: the window closes cleanly and the state is kept.
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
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
        explorer.ui_meshes = Some(Default::default());
        Ok(ExplorerApp {
            explorer,
            stop: Default::default(),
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
    }

    fn ui(&mut self, ui: &mut Ui, _frame: &mut eframe::Frame) {
        self.explorer.ui(ui);
    }

    /// The panels leave their fill to the clear (see `Explorer::ui`).
    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        visuals.panel_fill.to_normalized_gamma_f32()
    }

    fn on_exit(&mut self) {
        self.explorer.save_now();
    }
}

/// Opens the window; `Err` is one line saying what is missing and what to do.
pub fn run_window() -> Result<(), String> {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("damper-explorer")
            .with_inner_size([1400.0, 900.0])
            .with_min_inner_size([640.0, 420.0]),
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    let explorer = Explorer::restored();
    eframe::run_native(
        "damper-explorer",
        options,
        Box::new(move |cc| {
            let app = ExplorerApp::new(cc, explorer)?;
            app.watch_signals(cc.egui_ctx.clone())?;
            Ok(Box::new(app) as Box<dyn eframe::App>)
        }),
    )
    .map_err(describe_start_error)
}

/// One line for each way the window can fail to start.
fn describe_start_error(e: eframe::Error) -> String {
    let headless = "the headless commands work without one: damper-explorer sweep | simulate | render --out FILE.png";
    match e {
        eframe::Error::WinitEventLoop(err) => match err {
            winit::error::EventLoopError::NotSupported(_) | winit::error::EventLoopError::Os(_) => {
                format!(
                    "no display to open a window on ({err}); set DISPLAY or WAYLAND_DISPLAY, or \
                     run under xvfb-run; {headless}"
                )
            }
            other => format!("the window system failed: {other}; {headless}"),
        },
        eframe::Error::Winit(err) => format!("the window could not be created ({err}); {headless}"),
        eframe::Error::Wgpu(err) => format!(
            "no usable GPU adapter for the window ({err}); install Mesa's GL or Vulkan drivers \
             (Debian: libegl-mesa0, mesa-vulkan-drivers) or pick a backend with \
             WGPU_BACKEND=gl|vulkan; {headless}"
        ),
        other => format!("the window could not start: {other}; {headless}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_plot_png_goes_beside_the_explorer_png() {
        for (name, png, plot) in [
            ("damper", "damper.png", "damper-plot.png"),
            ("out/run.json", "out/run.png", "out/run-plot.png"),
            ("shot.png", "shot.png", "shot-plot.png"),
            ("a.v2", "a.png", "a-plot.png"),
        ] {
            assert_eq!(with_ext(name, "png"), PathBuf::from(png), "{name}");
            assert_eq!(plot_png_path(name), PathBuf::from(plot), "{name}");
        }
    }
}
