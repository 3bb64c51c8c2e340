//! The toolbar: view switches, validation, and the file actions (save, load, exports), each an
//! [`Action`] so that buttons and shortcuts do the same thing.

use egui::Ui;
use std::path::{Path, PathBuf};

use super::error::AppError;
use super::headless::Picture;
use super::state::AppState;
use super::status::Status;
use super::{Explorer, panel};
use crate::io::report;

/// What the toolbar can do.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Action {
    /// Runs the time-domain validation of the first curve.
    Validate,
    CancelValidation,
    /// Saves the parameter set as NAME.toml.
    Save,
    /// Loads NAME.toml.
    Load,
    ExportCsv,
    ExportJson,
    /// The whole explorer as NAME.png.
    ExportPng,
    /// The resonance plot alone as NAME-plot.png.
    ExportPlotPng,
    /// The resonance plot as NAME.svg.
    ExportSvg,
    Undo,
    Redo,
    /// Keeps the current curves for comparison, or lets them go.
    Pin,
    /// Puts the state's link on the clipboard.
    CopyLink,
    /// Presentation mode on or off.
    Present,
    /// The shortcut sheet.
    Shortcuts,
}

/// Widths of the toolbar's buttons whose text changes (points).
const PIN_WIDTH: f32 = 58.0;
const VALIDATE_WIDTH: f32 = 122.0;
const CANCEL_WIDTH: f32 = 60.0;

impl Action {
    /// The exports, in their menu's order.
    pub const EXPORTS: [Action; 5] = [
        Action::ExportCsv,
        Action::ExportJson,
        Action::ExportSvg,
        Action::ExportPng,
        Action::ExportPlotPng,
    ];

    pub fn label(self) -> &'static str {
        match self {
            Action::Validate => "Validate",
            Action::CancelValidation => "Cancel",
            Action::Save => "Save",
            Action::Load => "Load",
            Action::ExportCsv => "CSV",
            Action::ExportJson => "JSON",
            Action::ExportPng => "PNG",
            Action::ExportPlotPng => "Plot PNG",
            Action::ExportSvg => "SVG",
            Action::Undo => "Undo",
            Action::Redo => "Redo",
            Action::Pin => "Pin",
            Action::CopyLink => "Copy link",
            Action::Present => "Present",
            Action::Shortcuts => "?",
        }
    }

    pub fn tooltip(self) -> &'static str {
        match self {
            Action::Validate => {
                "simulate the equations of motion over the γ grid and mark the results"
            }
            Action::ExportPng => "the whole explorer, at the size given on the right",
            Action::ExportPlotPng => "the resonance plot alone (NAME-plot.png), at that size",
            Action::ExportSvg => "the resonance plot as a vector picture (NAME.svg), at that size",
            Action::Save => "Ctrl+S",
            Action::Load => "Ctrl+O",
            Action::Undo => "undo the last change of the design (Ctrl+Z)",
            Action::Redo => "redo (Ctrl+Shift+Z)",
            Action::Pin => "keep the curves shown, faded, to compare with what comes next",
            Action::CopyLink => {
                "the whole state as one short line; paste it over the window (Ctrl+V) or open \
                 it with damper-explorer --open LINK"
            }
            Action::Present => "presentation mode: full screen, large type, a guided tour (F11)",
            Action::Shortcuts => "the keyboard shortcuts (? or F1)",
            _ => "",
        }
    }

    /// The file a file action reads or writes, from the toolbar's file name.
    pub fn path(self, name: &str) -> Option<PathBuf> {
        match self {
            Action::Save | Action::Load => Some(with_ext(name, "toml")),
            Action::ExportCsv => Some(with_ext(name, "csv")),
            Action::ExportJson => Some(with_ext(name, "json")),
            Action::ExportPng => Some(with_ext(name, "png")),
            Action::ExportPlotPng => Some(plot_png_path(name)),
            Action::ExportSvg => Some(with_ext(name, "svg")),
            _ => None,
        }
    }
}

impl Explorer {
    pub(super) fn toolbar_ui(&mut self, ui: &mut Ui) {
        ui.horizontal_wrapped(|ui| {
            ui.checkbox(&mut self.state.dark, "dark");
            ui.checkbox(&mut self.state.animate, "animate");
            ui.separator();
            let can_undo = self.history.can_undo(&self.state);
            let can_redo = self.history.can_redo();
            for (action, enabled) in [(Action::Undo, can_undo), (Action::Redo, can_redo)] {
                if ui
                    .add_enabled(enabled, egui::Button::new(action.label()))
                    .on_hover_text(action.tooltip())
                    .clicked()
                {
                    self.perform(ui.ctx(), action);
                }
            }
            // buttons that change their text keep one width, so nothing after them moves
            let h = ui.spacing().interact_size.y;
            let pin = if self.pins.is_empty() { "Pin" } else { "Unpin" };
            if ui
                .add_sized(
                    [PIN_WIDTH, h],
                    egui::Button::selectable(!self.pins.is_empty(), pin),
                )
                .on_hover_text(Action::Pin.tooltip())
                .clicked()
            {
                self.perform(ui.ctx(), Action::Pin);
            }
            ui.separator();
            match self.validator.running() {
                Some(v) => {
                    let cancel = Action::CancelValidation.label();
                    ui.add(
                        egui::ProgressBar::new(v.progress())
                            .desired_width(
                                VALIDATE_WIDTH - CANCEL_WIDTH - ui.spacing().item_spacing.x,
                            )
                            .show_percentage(),
                    );
                    if ui
                        .add_sized([CANCEL_WIDTH, h], egui::Button::new(cancel))
                        .clicked()
                    {
                        self.perform(ui.ctx(), Action::CancelValidation);
                    }
                }
                None => {
                    if ui
                        .add_sized(
                            [VALIDATE_WIDTH, h],
                            egui::Button::new(Action::Validate.label()),
                        )
                        .on_hover_text(Action::Validate.tooltip())
                        .clicked()
                    {
                        self.perform(ui.ctx(), Action::Validate);
                    }
                }
            }
            ui.separator();
            if let Some(action) = self.exporter.file_ui(ui) {
                self.perform(ui.ctx(), action);
            }
            ui.separator();
            for action in [Action::CopyLink, Action::Present, Action::Shortcuts] {
                if ui
                    .button(action.label())
                    .on_hover_text(action.tooltip())
                    .clicked()
                {
                    self.perform(ui.ctx(), action);
                }
            }
        });
    }

    /// Does what the toolbar's `action` button does; the outcome goes to the status line.
    pub fn perform(&mut self, ctx: &egui::Context, action: Action) {
        let path = action.path(&self.exporter.file_path);
        let outcome = match (action, path) {
            (Action::Validate, _) => {
                self.start_validation(ctx.clone());
                return;
            }
            (Action::Undo | Action::Redo, _) => {
                let moved = if action == Action::Undo {
                    self.history.undo(&mut self.state)
                } else {
                    self.history.redo(&mut self.state)
                };
                if moved {
                    self.family_text = panel::family_values_text(&self.state);
                }
                return;
            }
            (Action::Pin, _) => Ok(self.pins.toggle(self.solves.curves())),
            (Action::CopyLink, _) => {
                let text = super::link::encode(&self.state);
                ctx.copy_text(text.clone());
                Ok(format!("copied the link: {text}"))
            }
            (Action::Present, _) => {
                self.set_presenting(ctx, !self.tour.is_on());
                return;
            }
            (Action::Shortcuts, _) => {
                self.shortcuts_open = !self.shortcuts_open;
                return;
            }
            (Action::CancelValidation, _) => {
                self.validator.stop();
                Ok("validation cancelled".to_string())
            }
            (_, None) => return,
            (Action::Save, Some(p)) => self
                .state
                .save(&p)
                .map(|_| format!("saved {}", p.display()))
                .map_err(AppError::State),
            (Action::Load, Some(p)) => self.load(&p),
            (Action::ExportCsv | Action::ExportJson | Action::ExportSvg, Some(_))
                if self.solves.error().is_some() =>
            {
                Err(AppError::StaleCurves)
            }
            (Action::ExportCsv, Some(p)) => write(&p, &self.csv()),
            (Action::ExportSvg, Some(p)) => write(&p, &self.svg(self.exporter.png_size)),
            (Action::ExportJson, Some(p)) => write(&p, &report::curves_json(self.solves.curves())),
            (Action::ExportPng, Some(p)) => self.start_export(ctx, p, Picture::Explorer),
            (Action::ExportPlotPng, Some(p)) => self.start_export(ctx, p, Picture::Plot),
        };
        self.status = Some(Status::from(outcome));
    }

    fn load(&mut self, path: &Path) -> Result<String, AppError> {
        let s = AppState::load(path).map_err(AppError::State)?;
        self.state = AppState {
            dark: self.state.dark,
            ..s
        };
        self.family_text = panel::family_values_text(&self.state);
        Ok(match self.state.solver.note() {
            Some(n) => format!("loaded {}, {n}", path.display()),
            None => format!("loaded {}", path.display()),
        })
    }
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

/// The path a status line names for a file written: absolute, so that the folder shows.
pub(super) fn where_written(path: &Path) -> String {
    std::path::absolute(path)
        .unwrap_or_else(|_| path.to_path_buf())
        .display()
        .to_string()
}

/// Writes `text` atomically.
pub(super) fn write(path: &Path, text: &str) -> Result<String, AppError> {
    report::write_atomic(path, text.as_bytes())
        .map(|_| format!("wrote {}", where_written(path)))
        .map_err(|e| AppError::Write {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })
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
            assert_eq!(Action::ExportPng.path(name), Some(PathBuf::from(png)));
            assert_eq!(Action::ExportPlotPng.path(name), Some(PathBuf::from(plot)));
        }
    }
}
