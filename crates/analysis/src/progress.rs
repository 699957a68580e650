//! Progress reporting: the analysis functions call a [`Progress`] (library code never prints);
//! the CLI implements it with a terminal progress bar.

/// Receives progress from long analyses; called from worker threads.
pub trait Progress: Sync {
    /// Announces `n` more units of work.
    fn add_total(&self, n: u64) {
        let _ = n;
    }
    /// `n` units are done.
    fn advance(&self, n: u64) {
        let _ = n;
    }
    /// Whether the caller asks the analysis to stop (e.g. Ctrl-C in a Python session): the
    /// emergency-opening maps then end with [`crate::AnalysisError::Interrupted`] and watched
    /// continuations stop at their next step. Default: never.
    fn stop_requested(&self) -> bool {
        false
    }
}

/// Ignores progress.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;

impl Progress for NoProgress {}

/// The continuation observer of a watched analysis: advances a [`Progress`] by one per accepted
/// continuation step and stops the continuations once a time budget is spent (the branch so far
/// is kept; see the `max_seconds` options). Shared by the continuations of one analysis call.
pub(crate) struct StepWatch<'a> {
    progress: &'a dyn Progress,
    deadline: Option<std::time::Instant>,
    expired: std::cell::Cell<bool>,
}

impl<'a> StepWatch<'a> {
    /// A watch reporting to `progress` with a budget of `max_seconds` from now (none: no budget).
    /// The budget must be finite and ≥ 0.
    pub(crate) fn new(
        progress: &'a dyn Progress,
        max_seconds: Option<f64>,
    ) -> Result<Self, prv_continuation::ContinuationError> {
        let deadline = match max_seconds {
            Some(s) if s.is_finite() && s >= 0.0 => {
                Some(std::time::Instant::now() + std::time::Duration::from_secs_f64(s.min(1e9)))
            }
            Some(s) => {
                return Err(prv_continuation::ContinuationError::InvalidInput(format!(
                    "max_seconds must be finite and >= 0, got {s}"
                )))
            }
            None => None,
        };
        Ok(StepWatch {
            progress,
            deadline,
            expired: std::cell::Cell::new(false),
        })
    }

    /// Announces a continuation of at most `steps` steps.
    pub(crate) fn expect(&self, steps: usize) {
        self.progress.add_total(steps as u64);
    }

    /// Whether the budget is spent: the deadline has passed (the caller then stops or skips
    /// work, and the analysis counts as stopped) or passed before.
    pub(crate) fn expired(&self) -> bool {
        if !self.expired.get()
            && self
                .deadline
                .is_some_and(|d| std::time::Instant::now() >= d)
        {
            self.expired.set(true);
        }
        self.expired.get()
    }

    /// One accepted step: advance the progress, stop once the budget is spent or the caller
    /// asks to stop ([`Progress::stop_requested`]).
    pub(crate) fn step(&self) -> std::ops::ControlFlow<()> {
        self.progress.advance(1);
        if self.expired() || self.interrupted() {
            std::ops::ControlFlow::Break(())
        } else {
            std::ops::ControlFlow::Continue(())
        }
    }

    /// The observer to hand to a continuation.
    pub(crate) fn observer(
        &self,
    ) -> impl FnMut(&prv_continuation::StepRecord<'_>) -> std::ops::ControlFlow<()> + '_ {
        move |_| self.step()
    }

    /// Whether the caller asked to stop ([`Progress::stop_requested`]).
    pub(crate) fn interrupted(&self) -> bool {
        self.progress.stop_requested()
    }

    /// `Some("max_seconds")` if the budget stopped the analysis, `Some("interrupted")` if the
    /// caller did (the `termination` key of the reports), else `None`.
    pub(crate) fn termination(&self) -> Option<&'static str> {
        if self.expired.get() {
            Some("max_seconds")
        } else {
            self.interrupted().then_some("interrupted")
        }
    }
}
