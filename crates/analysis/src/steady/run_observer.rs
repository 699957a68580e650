//! The observer of one run: the analysis window, the sliding confirmation window before it
//! (`SteadyOptions::confirm_from`) and the certificate of rest (`SteadyOptions::rest_certificate`).

use super::rest_certificate::RestCertificate;
use super::{RunEnd, WindowObserver};
use prv_integrate::{Control, EventRecord, Observer, StepView};

/// The analysis window with the early ends of the options.
pub(super) struct RunObserver<'a> {
    window: WindowObserver<'a>,
    sliding: Option<WindowObserver<'a>>,
    certificate: Option<RestCertificate>,
    ended: RunEnd,
}

impl<'a> RunObserver<'a> {
    /// `window` is the analysis window; a sliding window is kept from `confirm_from` up to its
    /// start when the options have one and `with_sliding` (first runs only).
    pub(super) fn new(
        window: WindowObserver<'a>,
        with_sliding: bool,
        certificate: Option<RestCertificate>,
    ) -> Self {
        let opts = window.opts;
        let sliding = match (with_sliding, opts.confirm_window, opts.confirm_from) {
            (true, Some(_), Some(from)) if from < window.t_window => {
                let mut s = WindowObserver::new(from, window.x_eq, window.stable_equilibrium, opts);
                s.sliding = true;
                Some(s)
            }
            _ => None,
        };
        RunObserver {
            window,
            sliding,
            certificate,
            ended: RunEnd::Complete,
        }
    }

    /// How the run ended and the records that decide it: the sliding window if rule 2 was
    /// confirmed on it, else the analysis window.
    pub(super) fn decided(self) -> (RunEnd, WindowObserver<'a>) {
        match (self.ended, self.sliding) {
            (RunEnd::ConfirmedBeforeWindow, Some(s)) => (self.ended, s),
            _ => (self.ended, self.window),
        }
    }

    /// Rule 1 is proven on the whole window: the state at the step's end is certified, and
    /// the window so far (if it has begun) had no impact and stayed within `rest_tol`.
    fn certified_rest(&self, step: &StepView<'_>) -> bool {
        let Some(cert) = &self.certificate else {
            return false;
        };
        let w = &self.window;
        let window_so_far = step.t1 <= w.t_window
            || (w.impacts.is_empty() && w.seatings.is_empty() && w.max_dist <= w.opts.rest_tol);
        step.mode != prv_model::valve::SEATED && window_so_far && cert.holds(step.x1)
    }

    fn stop(&mut self, ended: RunEnd) -> Control {
        self.ended = ended;
        Control::Stop
    }
}

impl Observer for RunObserver<'_> {
    fn on_step(&mut self, step: &StepView<'_>) -> Control {
        if matches!(self.window.on_step(step), Control::Stop) {
            return self.stop(RunEnd::ConfirmedInWindow);
        }
        if step.t1 >= self.window.t_window {
            self.sliding = None;
        } else if let Some(s) = &mut self.sliding {
            if matches!(s.on_step(step), Control::Stop) {
                return self.stop(RunEnd::ConfirmedBeforeWindow);
            }
        }
        if self.certified_rest(step) {
            return self.stop(RunEnd::RestCertified);
        }
        Control::Continue
    }

    fn on_event(&mut self, e: &EventRecord) -> Control {
        if let Some(s) = &mut self.sliding {
            s.on_event(e);
        }
        self.window.on_event(e)
    }
}
