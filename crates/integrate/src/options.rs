//! Solver options: plain structs with documented defaults.

use crate::error::IntegrateError;
use crate::methods::Method;

/// What a solve keeps besides the final state, events and statistics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Storage {
    /// Nothing per step (stream through an [`crate::Observer`] instead).
    None,
    /// The accepted step ends and states.
    Steps,
    /// Step ends, states and the continuous extension of every step (dense evaluation).
    #[default]
    Dense,
}

/// Options of the explicit Runge–Kutta solvers.
#[derive(Debug, Clone, PartialEq)]
pub struct SolverOptions {
    /// The Runge–Kutta pair (default [`Method::Dopri5`]).
    pub method: Method,
    /// Relative tolerance (default 1e-6).
    pub rtol: f64,
    /// Absolute tolerance (default 1e-9).
    pub atol: f64,
    /// Initial step; `None` chooses it as in Hairer's codes.
    pub h0: Option<f64>,
    /// Largest step (default ∞; a DDE solve also caps it by the smallest delay).
    pub h_max: f64,
    /// Smallest step before [`IntegrateError::StepSizeTooSmall`]; the effective minimum is at
    /// least `16·ε·|t|` (default 0).
    pub h_min: f64,
    /// Maximum number of attempted steps (default 10⁸).
    pub max_steps: usize,
    /// Safety factor of the step-size controller (default 0.9).
    pub safety: f64,
    /// PI exponent β of the controller; `None` takes the method default (0.04 for Dopri5, 0 for
    /// DOP853 and Rosenbrock23, as in Hairer's codes).
    pub pi_beta: Option<f64>,
    /// What to store (default [`Storage::Dense`]).
    pub storage: Storage,
    /// Take every step with size `h0` and no error control (for convergence-order studies;
    /// default `false`).
    pub fixed_step: bool,
    /// Depth of the breaking points of a reset in a delayed problem: a jump of the solution
    /// at an event `t_e` is hit as a step end at `t_e + Σ k_j τ_j` for up to this many delays
    /// (`Σ k_j ≤ levels`). `None` (default): order p + 1 of the method, after which the
    /// jump of a retarded DDE is smoothed below the method's order (Bellen & Zennaro,
    /// Sec. 4.1). A neutral or renewal part (the pipe DDAE's flow, Eq 37) does not smooth it:
    /// the kink recurs at every multiple of τ, and a step across an echo not hit is rejected
    /// or loses order there.
    pub reset_break_levels: Option<usize>,
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            method: Method::Dopri5,
            rtol: 1e-6,
            atol: 1e-9,
            h0: None,
            h_max: f64::INFINITY,
            h_min: 0.0,
            max_steps: 100_000_000,
            safety: 0.9,
            pi_beta: None,
            storage: Storage::Dense,
            fixed_step: false,
            reset_break_levels: None,
        }
    }
}

impl SolverOptions {
    /// Options with the given tolerances and method, defaults otherwise.
    pub fn with(method: Method, rtol: f64, atol: f64) -> Self {
        SolverOptions {
            method,
            rtol,
            atol,
            ..Default::default()
        }
    }

    pub(crate) fn validate(&self) -> Result<(), IntegrateError> {
        if !(self.rtol.is_finite() && self.rtol > 0.0) {
            return Err(IntegrateError::InvalidInput {
                name: "rtol",
                value: self.rtol,
                requirement: "must be finite and > 0",
            });
        }
        if !(self.atol.is_finite() && self.atol >= 0.0) {
            return Err(IntegrateError::InvalidInput {
                name: "atol",
                value: self.atol,
                requirement: "must be finite and >= 0",
            });
        }
        if !(self.h_max > 0.0) {
            return Err(IntegrateError::InvalidInput {
                name: "h_max",
                value: self.h_max,
                requirement: "must be > 0",
            });
        }
        if self.fixed_step && self.h0.is_none() {
            return Err(IntegrateError::InvalidInput {
                name: "h0",
                value: f64::NAN,
                requirement: "a fixed-step solve needs h0",
            });
        }
        if let Some(h0) = self.h0 {
            if !(h0.is_finite() && h0 > 0.0) {
                return Err(IntegrateError::InvalidInput {
                    name: "h0",
                    value: h0,
                    requirement: "must be finite and > 0",
                });
            }
        }
        if !(self.safety > 0.0 && self.safety <= 1.0) {
            return Err(IntegrateError::InvalidInput {
                name: "safety",
                value: self.safety,
                requirement: "must lie in (0, 1]",
            });
        }
        Ok(())
    }
}
