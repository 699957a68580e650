//! Step-size control: the PI controller of Hairer–Nørsett–Wanner I, Sec. II.4 (Eq. (4.13) with
//! the step-size memory of Hairer–Wanner II, Sec. IV.2, Eq. (2.43c) and Gustafsson's PI idea),
//!
//! ```text
//! h_new = h / fac,   fac = clamp(err^α · err_old^{−β} / safety, 1/fac_max, 1/fac_min),
//! ```
//!
//! with `err_old = max(err_prev, 1e-4)`, no growth right after a rejection, and after a
//! rejection `h_new = h / min(1/fac_min, err^α / safety)` (a quarter of the step when the error
//! is not finite).

use crate::methods::Method;
use crate::options::SolverOptions;

/// The controller's constants and its memory of the previous step.
#[derive(Debug, Clone)]
pub(crate) struct StepControl {
    alpha: f64,
    beta: f64,
    fac_min: f64,
    fac_max: f64,
    safety: f64,
    fixed_step: bool,
    /// ln of the previous accepted error (PI memory), err_old = max(err, 1e-4).
    ln_facold: f64,
    last_rejected: bool,
}

impl StepControl {
    /// The controller of `opts.method` with the options' β, safety factor and fixed-step flag.
    pub fn new(opts: &SolverOptions) -> Self {
        let method: Method = opts.method;
        let (beta_def, fac_min, fac_max) = method.controller();
        let beta = opts.pi_beta.unwrap_or(beta_def);
        StepControl {
            alpha: method.alpha(beta),
            beta,
            fac_min,
            fac_max,
            safety: opts.safety,
            fixed_step: opts.fixed_step,
            ln_facold: 1e-4_f64.ln(),
            last_rejected: false,
        }
    }

    /// Whether a step with scaled error `err` is accepted (always with a finite error when
    /// the step size is fixed).
    #[inline]
    pub fn accepts(&self, err: f64) -> bool {
        (self.fixed_step && err.is_finite()) || !(err > 1.0)
    }

    /// The retry size after a step of size `h` was rejected with error `err`.
    #[inline]
    pub fn rejected(&mut self, err: f64, h: f64) -> f64 {
        self.last_rejected = true;
        if err.is_finite() {
            let fac11 = err.powf(self.alpha);
            h / (1.0 / self.fac_min).min(fac11 / self.safety)
        } else {
            h * 0.25
        }
    }

    /// The next step size after a step of size `h` was accepted with error `err`;
    /// `h_proposed` is the size that was proposed for it (kept when the step size is fixed).
    #[inline]
    pub fn accepted(&mut self, err: f64, h: f64, h_proposed: f64) -> f64 {
        // fac = err^α / err_old^β / safety, with one ln and one exp
        let ln_err = err.max(1e-300).ln();
        let fac = ((self.alpha * ln_err - self.beta * self.ln_facold).exp() / self.safety)
            .clamp(1.0 / self.fac_max, 1.0 / self.fac_min);
        let mut h_new = h / fac;
        self.ln_facold = ln_err.max(1e-4_f64.ln());
        if self.last_rejected {
            h_new = h_new.min(h);
        }
        if self.fixed_step {
            h_new = h_proposed;
        }
        self.last_rejected = false;
        h_new
    }
}
