//! The CLI's errors: each becomes one line on standard error and exit code 2.

use thiserror::Error;

/// Everything a command can fail with.
#[derive(Debug, Error)]
pub enum CliError {
    /// A model or configuration error (names the field).
    #[error("{0}")]
    Model(#[from] prv_model::ModelError),
    /// An analysis error (names the range or parameter).
    #[error("{0}")]
    Analysis(#[from] prv_analysis::AnalysisError),
    /// A continuation failed (Newton, step size, a singular system).
    #[error("{0}")]
    Continuation(#[from] prv_continuation::ContinuationError),
    /// A file could not be written.
    #[error("cannot write {path}: {reason}")]
    Io {
        /// The file or folder.
        path: String,
        /// The operating system's reason.
        reason: String,
    },
    /// A figure could not be drawn.
    #[error("cannot draw {path}: {reason}")]
    Plot {
        /// The figure file.
        path: String,
        /// What went wrong.
        reason: String,
    },
}

impl CliError {
    /// An I/O error on `path`.
    pub fn io(path: &std::path::Path, e: impl std::fmt::Display) -> Self {
        CliError::Io {
            path: path.display().to_string(),
            reason: e.to_string(),
        }
    }
}
