//! The typed errors of `prv-integrate`.

use thiserror::Error;

/// Everything that can stop an integration before it reaches its end time.
///
/// Every variant carries the time (and where useful the step size or the offending value), so
/// a front end can print one line that says where and why.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum IntegrateError {
    /// The step-size controller asked for a step below the admissible minimum.
    #[error("step size {h:e} too small at t = {t}")]
    StepSizeTooSmall {
        /// Time at which the step failed.
        t: f64,
        /// The rejected step size.
        h: f64,
    },
    /// The maximum number of steps was reached before the end time.
    #[error("maximum number of steps ({max_steps}) reached at t = {t}")]
    MaxStepsReached {
        /// Time reached.
        t: f64,
        /// The limit.
        max_steps: usize,
    },
    /// The right-hand side or the solution became non-finite and no smaller step cures it.
    #[error("non-finite value in component {component} at t = {t} (step h = {h:e})")]
    NonFinite {
        /// Time of the step start.
        t: f64,
        /// Step size at failure.
        h: f64,
        /// Index of the first non-finite component.
        component: usize,
    },
    /// Invalid input: a tolerance, a time span, a dimension.
    #[error("invalid input `{name}`: {value} ({requirement})")]
    InvalidInput {
        /// Field or argument.
        name: &'static str,
        /// Given value.
        value: f64,
        /// What it must satisfy.
        requirement: &'static str,
    },
    /// A sign change was detected but the root could not be bracketed or located.
    #[error("event `{event}` could not be located in [{t_left}, {t_right}]")]
    EventLocation {
        /// Event name.
        event: &'static str,
        /// Left end of the bracket.
        t_left: f64,
        /// Right end of the bracket.
        t_right: f64,
    },
    /// An event accumulates (a Zeno sequence) and the system defines no limit state.
    #[error("event `{event}` accumulates at t ≈ {t} after {count} firings and the system has no accumulation rule")]
    Zeno {
        /// Event name.
        event: &'static str,
        /// Predicted accumulation time.
        t: f64,
        /// Firings counted.
        count: usize,
    },
    /// The maximum number of events was exceeded.
    #[error("more than {max_events} events by t = {t}")]
    TooManyEvents {
        /// Time reached.
        t: f64,
        /// The limit.
        max_events: usize,
    },
    /// The algebraic part of a DDAE could not be solved (residual above tolerance).
    #[error("algebraic equation not solved at t = {t}: residual {residual:e} (mode {mode})")]
    AlgebraicSolve {
        /// Time of the failing stage.
        t: f64,
        /// Residual norm returned by the solver.
        residual: f64,
        /// Mode at the failure.
        mode: usize,
    },
    /// A delayed argument falls where no history is stored (before the window kept).
    #[error("delayed argument t = {t} is outside the stored history [{t_first}, ∞)")]
    HistoryUnavailable {
        /// Requested time.
        t: f64,
        /// Earliest time stored.
        t_first: f64,
    },
    /// A dense evaluation outside the integrated interval.
    #[error("t = {t} outside the trajectory [{t_start}, {t_end}]")]
    OutOfRange {
        /// Requested time.
        t: f64,
        /// Start of the trajectory.
        t_start: f64,
        /// End of the trajectory.
        t_end: f64,
    },
}
