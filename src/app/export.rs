//! The toolbar's file row as a component: the name files are written under, the size of the
//! exported pictures, and the PNG export under way, which renders offscreen on its own thread
//! (a large image takes seconds on a software rasteriser, and the window must not freeze
//! meanwhile). Its `file_ui` draws the row and returns the action clicked; the explorer does it.

use std::path::PathBuf;

use egui::Ui;

use super::Explorer;
use super::error::AppError;
use super::headless::{self, Picture, Scene};
use super::state::AppState;
use super::status::Status;
use super::task::{Poll, Task, repaint_of};
use super::toolbar::{Action, where_written};

/// An export in progress: where it writes, and the thread's answer once it ends.
struct Export {
    path: PathBuf,
    task: Task<Result<(), String>>,
}

pub struct Exporter {
    /// The file name without extension (each action adds its own).
    pub file_path: String,
    /// Size in pixels of the exported pictures (PNG, SVG).
    pub png_size: [u32; 2],
    running: Option<Export>,
}

impl Default for Exporter {
    fn default() -> Self {
        Exporter {
            file_path: "damper".into(),
            png_size: [1600, 1000],
            running: None,
        }
    }
}

impl Exporter {
    /// Starts rendering `picture` of `state` and `scene` to `path` on a thread; one at a time.
    pub fn start(
        &mut self,
        ctx: &egui::Context,
        path: PathBuf,
        picture: Picture,
        state: AppState,
        scene: Scene,
    ) -> Result<String, AppError> {
        if let Some(e) = &self.running {
            return Err(AppError::ExportBusy(e.path.clone()));
        }
        let [width, height] = self.png_size;
        let out = path.clone();
        // a panic on the thread ends the task without a result, which the window then says
        let task = Task::spawn("PNG export", repaint_of(ctx), move |_| {
            headless::render_png_with(&state, scene, width, height, picture, &out)
        })
        .map_err(AppError::Worker)?;
        let m = format!("writing {} …", path.display());
        self.running = Some(Export { path, task });
        Ok(m)
    }

    /// How the export under way ended, once it has.
    pub fn poll(&mut self) -> Option<Result<String, AppError>> {
        let e = self.running.as_mut()?;
        let r = match e.task.poll() {
            Poll::Running => return None,
            Poll::Done(r) => r.map_err(|reason| AppError::Write {
                path: e.path.clone(),
                reason,
            }),
            Poll::Lost => Err(AppError::Write {
                path: e.path.clone(),
                reason: "the export stopped without a result".into(),
            }),
        };
        let r = r.map(|()| format!("wrote {}", where_written(&e.path)));
        self.running = None;
        Some(r)
    }

    /// The file name, Save and Load, and the Export menu with the pictures' size; the action
    /// clicked, if one was.
    pub fn file_ui(&mut self, ui: &mut Ui) -> Option<Action> {
        let mut clicked = None;
        ui.add(egui::TextEdit::singleline(&mut self.file_path).desired_width(100.0))
            .on_hover_text("file name without extension; each button adds its own");
        for action in [Action::Save, Action::Load] {
            if ui
                .button(action.label())
                .on_hover_text(action.tooltip())
                .clicked()
            {
                clicked = Some(action);
            }
        }
        // the exports in one menu: side by side they wrapped the toolbar at 1400 points
        ui.menu_button("Export", |ui| {
            for action in Action::EXPORTS {
                let text = format!(
                    "{} ({})",
                    action.label(),
                    action
                        .path(&self.file_path)
                        .map(|p| p.display().to_string())
                        .unwrap_or_default()
                );
                if ui
                    .add(egui::Button::new(text))
                    .on_hover_text(action.tooltip())
                    .clicked()
                {
                    clicked = Some(action);
                    ui.close();
                }
            }
            ui.separator();
            ui.horizontal(|ui| {
                ui.label("pictures");
                ui.add(
                    egui::DragValue::new(&mut self.png_size[0])
                        .range(64..=8192)
                        .suffix(" px"),
                );
                ui.add(
                    egui::DragValue::new(&mut self.png_size[1])
                        .range(64..=8192)
                        .prefix("× ")
                        .suffix(" px"),
                );
            });
        })
        .response
        .on_hover_text("CSV, JSON, SVG and PNG of what is shown");
        clicked
    }
}

impl Explorer {
    /// Starts rendering `picture` of what is shown to `path` on a thread.
    pub(super) fn start_export(
        &mut self,
        ctx: &egui::Context,
        path: PathBuf,
        picture: Picture,
    ) -> Result<String, AppError> {
        let scene = Scene {
            pinned: self.pins.curves().to_vec(),
            runup: self.runup_shown().cloned(),
            orders: self.orders_shown().cloned(),
            design: (picture == Picture::Explorer).then(|| self.design.for_picture()),
            progress: None,
        };
        let state = self.state.clone();
        self.exporter.start(ctx, path, picture, state, scene)
    }

    /// Reports a finished export on the status line.
    pub(super) fn poll_export(&mut self) {
        if let Some(r) = self.exporter.poll() {
            self.status = Some(Status::from(r));
        }
    }
}
