//! The typed errors of `prv-analysis`.

use prv_continuation::delay::roots::DelayError;
use prv_continuation::ContinuationError;
use prv_integrate::IntegrateError;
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
    /// An analysis option is out of its domain.
    #[error("invalid option `{name}` = {value}: {requirement}")]
    InvalidOption {
        /// The option.
        name: String,
        /// Its value.
        value: f64,
        /// What it must satisfy.
        requirement: String,
    },
    /// A simulation failed at a parameter point.
    #[error("simulation at q = {q}, β = {beta} failed: {source}")]
    Integrate {
        /// Flow rate of the point.
        q: f64,
        /// Stiffness of the point.
        beta: f64,
        /// The integrator's error.
        source: IntegrateError,
    },
    /// A checkpoint file is unreadable, torn in the middle, or of another grid.
    #[error(transparent)]
    Checkpoint(#[from] crate::runs::CheckpointError),
    /// A root of a closed form could not be bracketed or located.
    #[error("{what}: {reason}")]
    NoRoot {
        /// The quantity sought.
        what: String,
        /// Why it was not found.
        reason: String,
    },
    /// A continuation (e.g. of an impacting orbit) failed.
    #[error(transparent)]
    Continuation(#[from] ContinuationError),
    /// The caller asked the analysis to stop ([`crate::Progress::stop_requested`]).
    #[error("interrupted")]
    Interrupted,
}

impl AnalysisError {
    /// A short, stable name of the error's kind (`model`, `invalid_range`, `delay.newton_failed`,
    /// …), recorded with the message where failures are data (e.g. a grid point of a chart).
    pub fn kind(&self) -> &'static str {
        match self {
            AnalysisError::Model(_) => "model",
            AnalysisError::Delay(d) => match d {
                DelayError::Dimension { .. } => "delay.dimension",
                DelayError::InvalidDelay { .. } => "delay.invalid_delay",
                DelayError::NonFinite { .. } => "delay.non_finite",
                DelayError::InvalidOption { .. } => "delay.invalid_option",
                DelayError::Eigen { .. } => "delay.eigen",
                DelayError::Singular { .. } => "delay.singular",
                DelayError::NewtonFailed { .. } => "delay.newton_failed",
                DelayError::NoCrossing { .. } => "delay.no_crossing",
                DelayError::Family { .. } => "delay.family",
                _ => "delay",
            },
            AnalysisError::InvalidRange { .. } => "invalid_range",
            AnalysisError::InvalidOption { .. } => "invalid_option",
            AnalysisError::Integrate { .. } => "integrate",
            AnalysisError::Checkpoint(_) => "checkpoint",
            AnalysisError::NoRoot { .. } => "no_root",
            AnalysisError::Continuation(_) => "continuation",
            AnalysisError::Interrupted => "interrupted",
        }
    }
}
