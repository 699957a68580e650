//! The typed errors of `prv-analysis`.

use prv_model::ModelError;
use thiserror::Error;

/// Everything that can go wrong when composing a valve answer.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum AnalysisError {
    /// A model parameter or closed form failed.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A grid or range is malformed.
    #[error("invalid range `{name}`: {reason}")]
    InvalidRange {
        /// The option naming the range (e.g. `--q`).
        name: String,
        /// What is wrong.
        reason: String,
    },
}
