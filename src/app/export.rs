//! Image exports render offscreen on their own thread: a large image takes seconds on a
//! software rasteriser, and the window must not freeze meanwhile.

use std::path::PathBuf;

use super::Explorer;
use super::error::AppError;
use super::headless::{self, Picture};
use super::status::Status;
use super::task::{Poll, Task, repaint_of};

/// An export in progress: where it writes, and the thread's answer once it ends.
pub(super) struct Export {
    path: PathBuf,
    task: Task<Result<(), String>>,
}

impl Explorer {
    /// Starts rendering `picture` to `path` on a thread.
    pub(super) fn start_export(
        &mut self,
        ctx: egui::Context,
        path: PathBuf,
        picture: Picture,
    ) -> Result<String, AppError> {
        if let Some(e) = &self.export {
            return Err(AppError::ExportBusy(e.path.clone()));
        }
        let state = self.state.clone();
        let scene = headless::Scene {
            pinned: self.pins.curves().to_vec(),
            runup: self.runup_shown().cloned(),
            orders: self.orders_shown().cloned(),
            design: (picture == Picture::Explorer).then(|| self.design.for_picture()),
            progress: None,
        };
        let [width, height] = self.png_size;
        let out = path.clone();
        // a panic on the thread ends the task without a result, which the window then says
        let task = Task::spawn("PNG export", repaint_of(&ctx), move |_| {
            headless::render_png_with(&state, scene, width, height, picture, &out)
        })
        .map_err(AppError::Worker)?;
        let m = format!("writing {} …", path.display());
        self.export = Some(Export { path, task });
        Ok(m)
    }

    /// Reports a finished export on the status line.
    pub(super) fn poll_export(&mut self) {
        let Some(e) = &mut self.export else {
            return;
        };
        let r = match e.task.poll() {
            Poll::Running => return,
            Poll::Done(r) => r.map_err(|reason| AppError::Write {
                path: e.path.clone(),
                reason,
            }),
            Poll::Lost => Err(AppError::Write {
                path: e.path.clone(),
                reason: "the export stopped without a result".into(),
            }),
        };
        self.status =
            Some(Status::from(r.map(|()| {
                format!("wrote {}", super::toolbar::where_written(&e.path))
            })));
        self.export = None;
    }
}
