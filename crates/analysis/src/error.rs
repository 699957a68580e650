//! The typed errors of `prv-analysis`.

use prv_continuation::delay_roots::DelayError;
use prv_model::ModelError;
use thiserror::Error;

/// Everything that can go wrong when composing a valve answer.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum AnalysisError {
    /// A model parameter or closed form failed.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A delay-root or delayed Hopf computation failed.
    #[error(transparent)]
    Delay(#[from] DelayError),
    /// A grid or range is malformed.
    #[error("invalid range `{name}`: {reason}")]
    InvalidRange {
        /// The option naming the range (e.g. `--q`).
        name: String,
        /// What is wrong.
        reason: String,
    },
}
