//! DDEs with constant delays by the method of steps on the continuous extension
//! (continuous Runge–Kutta; Bellen & Zennaro, *Numerical Methods for Delay Differential
//! Equations*, Ch. 4–5; Hairer–Nørsett–Wanner I, Sec. II.17).
//!
//! * Delayed arguments `x(t − τ_j)` are read from the dense output of earlier steps, or from the
//!   initial history function for `t − τ_j < t0`. The step size is capped by the smallest delay,
//!   so every delayed argument lies in a completed step (no iteration needed).
//! * Breaking points: a mismatch between the history and the solution at `t0` (or a reset
//!   jump) makes derivatives jump at `t0 + Σ k_j τ_j`; these points, up to order p + 1 of the
//!   method, are hit exactly as step ends and the stages are restarted there. Each reset of a
//!   hybrid DDE adds its own breaking points.
//! * Long runs ([`crate::Storage::Steps`] or [`crate::Storage::None`]) keep only the window of
//!   history that the delays reach back to.

use crate::error::IntegrateError;
use crate::events::EventOptions;
use crate::ivp::{DelayIvp, History};
use crate::options::SolverOptions;
use crate::stepper::{Observer, Problem, StartSpec, Stepper};
use crate::Trajectory;
use prv_model::{DelayVectorField, EventSpec, HybridDelayVectorField};

struct Dde<'a, F: ?Sized> {
    f: &'a F,
    p: &'a [f64],
}

impl<F: DelayVectorField + ?Sized> Problem for Dde<'_, F> {
    fn dim(&self) -> usize {
        self.f.dim()
    }
    #[inline(always)]
    fn rhs(
        &self,
        _mode: usize,
        _t: f64,
        x: &[f64],
        xd: &[f64],
        dx: &mut [f64],
    ) -> Result<(), IntegrateError> {
        self.f.rhs(x, xd, self.p, dx);
        Ok(())
    }
}

fn delays_of<F: prv_model::Delays + ?Sized>(f: &F, p: &[f64]) -> Result<Vec<f64>, IntegrateError> {
    if f.parameter_names().len() != p.len() {
        return Err(IntegrateError::InvalidInput {
            name: "p",
            value: p.len() as f64,
            requirement: "parameter vector must have the model's length",
        });
    }
    let mut tau = vec![0.0; f.n_delays()];
    f.delays(p, &mut tau);
    Ok(tau)
}

/// Solves the DDE `x'(t) = f(x(t), x(t − τ_1), …, p)` on `span` with the initial history
/// `history(t, out)` for `t ≤ t0` (the initial state is `history(t0)`).
pub fn solve_dde<F: DelayVectorField + ?Sized, O: Observer>(
    f: &F,
    p: &[f64],
    history: History<'_>,
    span: (f64, f64),
    opts: &SolverOptions,
    obs: &mut O,
) -> Result<Trajectory, IntegrateError> {
    let delays = delays_of(f, p)?;
    let mut x0 = vec![0.0; f.dim()];
    history(span.0, &mut x0);
    let ev = EventOptions::default();
    let start = StartSpec {
        span,
        x0: &x0,
        mode0: 0,
        delays,
        history: Some(history),
        opts,
        ev: &ev,
    };
    Stepper::new(Dde { f, p }, start)?.run(obs)
}

struct HybridDde<'a, F: ?Sized> {
    f: &'a F,
    p: &'a [f64],
}

impl<F: HybridDelayVectorField + ?Sized> Problem for HybridDde<'_, F> {
    fn dim(&self) -> usize {
        HybridDelayVectorField::dim(self.f)
    }
    #[inline(always)]
    fn rhs(
        &self,
        mode: usize,
        _t: f64,
        x: &[f64],
        xd: &[f64],
        dx: &mut [f64],
    ) -> Result<(), IntegrateError> {
        self.f.mode_rhs(mode, x, xd, self.p, dx);
        Ok(())
    }
    fn n_modes(&self) -> usize {
        self.f.modes().len()
    }
    fn events(&self, mode: usize) -> &[EventSpec] {
        self.f.events(mode)
    }
    fn event_value(&self, mode: usize, k: usize, _t: f64, w: &[f64], xd: &[f64]) -> f64 {
        self.f.event_value(mode, k, w, xd, self.p)
    }
    fn reset(&self, mode: usize, k: usize, _t: f64, w: &mut [f64], xd: &[f64]) -> usize {
        self.f.reset(mode, k, w, xd, self.p)
    }
    fn accumulation(
        &self,
        mode: usize,
        k: usize,
        _t: f64,
        w: &mut [f64],
        xd: &[f64],
    ) -> Option<usize> {
        self.f.accumulation(mode, k, w, xd, self.p)
    }
}

/// Solves a hybrid DDE ([`HybridDelayVectorField`], e.g. the artificial-stiffness pipe model
/// with impacts) with events, resets and the accumulation rule as in [`crate::solve_hybrid`].
pub fn solve_hybrid_dde<F: HybridDelayVectorField + ?Sized, O: Observer>(
    ivp: &DelayIvp<'_, F>,
    opts: &SolverOptions,
    ev: &EventOptions,
    obs: &mut O,
) -> Result<Trajectory, IntegrateError> {
    let (f, p, history, span) = (ivp.system, ivp.params, ivp.history, ivp.span);
    let delays = delays_of(f, p)?;
    let n = HybridDelayVectorField::dim(f);
    let mut x0 = vec![0.0; n];
    history(span.0, &mut x0);
    let mut xd = vec![0.0; n * delays.len()];
    for (j, t) in delays.iter().enumerate() {
        history(span.0 - t, &mut xd[j * n..(j + 1) * n]);
    }
    let mode = ivp.mode0.unwrap_or_else(|| f.initial_mode(&x0, &xd, p));
    let start = StartSpec {
        span,
        x0: &x0,
        mode0: mode,
        delays,
        history: Some(history),
        opts,
        ev,
    };
    Stepper::new(HybridDde { f, p }, start)?.run(obs)
}
