//! The explorer reopens where it was left: the state is restored at start (a broken file is
//! reported and kept), saved a second after it changes (not mid-drag) and on exit.

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::Explorer;
use super::state::{self, AppState};
use super::status::Status;

/// Where the explorer keeps its state, and what it last wrote there.
pub struct Keeper {
    path: Option<PathBuf>,
    saved: Option<AppState>,
    last_save: Instant,
}

impl Keeper {
    /// Keeps the state at `path` (nowhere where `None`).
    pub fn at(path: Option<PathBuf>) -> Keeper {
        Keeper {
            path,
            saved: None,
            last_save: Instant::now(),
        }
    }

    pub fn path(&self) -> Option<&Path> {
        self.path.as_deref()
    }

    /// Saves `state` where it changed and a second has passed since the last save, not in the
    /// middle of a drag (the state is saved once the slider is let go). A save that fails
    /// stops the keeping and says why.
    fn autosave(&mut self, state: &AppState, dragging: bool) -> Result<(), String> {
        let Some(path) = &self.path else {
            return Ok(());
        };
        if dragging
            || self.saved.as_ref() == Some(state)
            || self.last_save.elapsed().as_secs_f64() < 1.0
        {
            return Ok(());
        }
        self.last_save = Instant::now();
        match state.save(path) {
            Ok(()) => {
                self.saved = Some(state.clone());
                Ok(())
            }
            Err(e) => {
                self.path = None;
                Err(format!("cannot keep the state: {e}"))
            }
        }
    }

    /// Saves `state` now where it changed (on exit).
    fn save_now(&self, state: &AppState) {
        if let Some(path) = &self.path
            && self.saved.as_ref() != Some(state)
        {
            let _ = state.save(path);
        }
    }
}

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
            let beside = app.keeper.path().map(|p| p.display().to_string());
            app.status = Some(Status::Error(format!(
                "{s}; this session is kept in {}",
                beside.unwrap_or_default()
            )));
        }
        app
    }

    pub(super) fn autosave(&mut self, dragging: bool) {
        if let Err(e) = self.keeper.autosave(&self.state, dragging) {
            self.status = Some(Status::Error(e));
        }
    }

    /// Saves now (on exit).
    pub fn save_now(&mut self) {
        self.keeper.save_now(&self.state);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    fn a_second_ago(k: &mut Keeper) {
        k.last_save = Instant::now() - Duration::from_secs(2);
    }

    /// A change is kept once the drag ends and a second has passed; the file then reads back
    /// as the state, and an unchanged state is not written again.
    #[test]
    fn a_changed_state_is_kept_after_the_drag_and_a_second() {
        let dir = std::env::temp_dir().join(format!("damper-keeper-{}", std::process::id()));
        let path = dir.join("state.toml");
        let mut k = Keeper::at(Some(path.clone()));
        let mut state = AppState::default();
        state.params.p = 7.5e4;
        k.autosave(&state, false).unwrap();
        assert!(!path.exists(), "written within a second of the start");
        a_second_ago(&mut k);
        k.autosave(&state, true).unwrap();
        assert!(!path.exists(), "written mid-drag");
        k.autosave(&state, false).unwrap();
        assert_eq!(AppState::load(&path).unwrap(), state);
        std::fs::remove_file(&path).unwrap();
        a_second_ago(&mut k);
        k.autosave(&state, false).unwrap();
        assert!(!path.exists(), "an unchanged state written again");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// A save that fails says why and stops the keeping (no error every second after).
    #[test]
    fn a_failed_save_says_why_and_stops_keeping() {
        // a file where the state's folder should be
        let blocker =
            std::env::temp_dir().join(format!("damper-keeper-file-{}", std::process::id()));
        std::fs::write(&blocker, b"not a folder").unwrap();
        let mut k = Keeper::at(Some(blocker.join("state.toml")));
        let mut state = AppState::default();
        state.params.mu = 0.3;
        a_second_ago(&mut k);
        let e = k.autosave(&state, false).unwrap_err();
        assert!(e.starts_with("cannot keep the state: "), "{e}");
        assert!(k.path().is_none());
        a_second_ago(&mut k);
        assert!(k.autosave(&state, false).is_ok());
        std::fs::remove_file(&blocker).unwrap();
    }
}
