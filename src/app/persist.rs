//! The explorer reopens where it was left: the state is restored at start (a broken file is
//! reported and kept), saved a second after it changes (not mid-drag) and on exit.

use std::time::Instant;

use super::Explorer;
use super::state::{self, AppState};
use super::status::Status;

impl Explorer {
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
        let note = state.solver.note();
        let mut app = Explorer::new(state, persist);
        if let Some(n) = note {
            app.status = Some(Status::Info(n.into()));
        }
        if let Some(s) = status {
            let beside = app.persist.as_ref().map(|p| p.display().to_string());
            app.status = Some(Status::Error(format!(
                "{s}; this session is kept in {}",
                beside.unwrap_or_default()
            )));
        }
        app
    }

    pub(super) fn autosave(&mut self, dragging: bool) {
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
                self.status = Some(Status::Error(format!("cannot keep the state: {e}")));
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
