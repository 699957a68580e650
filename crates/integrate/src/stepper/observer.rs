//! What a caller sees of a running solve: every accepted step ([`StepView`], with its
//! continuous extension) and every event, and whether to go on ([`Control`]).

use crate::dense::eval_terms;
use crate::events::EventRecord;

/// Whether the caller wants the solve to go on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    /// Go on.
    Continue,
    /// Stop after this step or event.
    Stop,
}

/// One accepted step as seen by an [`Observer`]: its interval, mode, end state and its
/// continuous extension.
#[derive(Debug)]
pub struct StepView<'a> {
    /// Step start.
    pub t0: f64,
    /// Step end (an event time if the step was truncated by an event).
    pub t1: f64,
    /// Mode during the step.
    pub mode: usize,
    /// State at `t0` (differential components).
    pub x0: &'a [f64],
    /// State at `t1` (differential components, then auxiliary ones).
    pub x1: &'a [f64],
    pub(crate) n: usize,
    pub(crate) m: usize,
    pub(crate) h: f64,
    pub(crate) data: &'a [f64],
}

impl StepView<'_> {
    /// Evaluates the continuous extension of the differential components at `t ∈ [t0, t1]`.
    pub fn eval(&self, t: f64, out: &mut [f64]) {
        if self.data.is_empty() {
            // no dense output computed: linear fallback between the ends
            let th = if self.t1 > self.t0 {
                (t - self.t0) / (self.t1 - self.t0)
            } else {
                0.0
            };
            for i in 0..self.n {
                out[i] = self.x0[i] + th * (self.x1[i] - self.x0[i]);
            }
        } else {
            eval_terms(self.data, self.n, self.m, (t - self.t0) / self.h, out);
        }
    }

    /// Whether [`StepView::eval`] uses the continuous extension (always, unless the observer
    /// declined it with [`Observer::wants_dense`] on a solve that needs none).
    pub fn has_dense(&self) -> bool {
        !self.data.is_empty()
    }
}

/// Receives every accepted step and every event of a solve, so long runs can be processed
/// without storing them ([`crate::Storage::None`]).
pub trait Observer {
    /// Whether steps need the continuous extension (costs three evaluations per step for DOP853
    /// when nothing else needs it). Default: `true`.
    fn wants_dense(&self) -> bool {
        true
    }
    /// Called after each accepted step.
    fn on_step(&mut self, step: &StepView<'_>) -> Control {
        let _ = step;
        Control::Continue
    }
    /// Called after each event.
    fn on_event(&mut self, event: &EventRecord) -> Control {
        let _ = event;
        Control::Continue
    }
}

/// The observer that does nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoObserver;

impl Observer for NoObserver {
    fn wants_dense(&self) -> bool {
        false
    }
}

impl<F: FnMut(&StepView<'_>) -> Control> Observer for F {
    fn on_step(&mut self, step: &StepView<'_>) -> Control {
        self(step)
    }
}
