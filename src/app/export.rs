//! Image exports render offscreen on their own thread: a large image takes seconds on a
//! software rasteriser, and the window must not freeze meanwhile.

use std::path::PathBuf;
use std::sync::mpsc::{Receiver, TryRecvError};

use super::Explorer;
use super::error::AppError;
use super::headless::{self, Picture};
use super::status::Status;

/// An export in progress: where it writes, and the thread's answer once it ends.
pub(super) struct Export {
    path: PathBuf,
    done: Receiver<Result<(), String>>,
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
        let (tx, rx) = std::sync::mpsc::channel();
        let state = self.state.clone();
        let scene = headless::Scene {
            pinned: self.pinned.clone(),
            runup: self.runup_shown().cloned(),
            orders: self.orders_shown().cloned(),
            design: (picture == Picture::Explorer).then(|| self.design.for_picture()),
            progress: None,
        };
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
                let _ = tx.send(headless::render_png_with(
                    &state, scene, width, height, picture, &out,
                ));
            })
            .map_err(|e| AppError::Worker(format!("cannot start the PNG export: {e}")))?;
        let m = format!("writing {} …", path.display());
        self.export = Some(Export { path, done: rx });
        Ok(m)
    }

    /// Reports a finished export on the status line.
    pub(super) fn poll_export(&mut self) {
        let Some(e) = &self.export else {
            return;
        };
        let r = match e.done.try_recv() {
            Err(TryRecvError::Empty) => return,
            Ok(r) => r.map_err(|reason| AppError::Write {
                path: e.path.clone(),
                reason,
            }),
            Err(TryRecvError::Disconnected) => Err(AppError::Write {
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
