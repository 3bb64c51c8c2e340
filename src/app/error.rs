//! What can go wrong in the explorer's own actions (files, exports, workers): each becomes one
//! line on the status line, never a panic.

use std::path::PathBuf;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AppError {
    /// A file could not be written.
    #[error("cannot write {}: {reason}", path.display())]
    Write { path: PathBuf, reason: String },
    /// A parameter set could not be saved or loaded (the message names the file and why).
    #[error("{0}")]
    State(String),
    /// The curves on screen are the last good ones, not those of the current inputs.
    #[error("not exported: the curves shown are not those of the current inputs")]
    StaleCurves,
    /// One export at a time.
    #[error("still writing {}", .0.display())]
    ExportBusy(PathBuf),
    /// The export thread could not start, or stopped without a result.
    #[error("{0}")]
    Worker(String),
}
