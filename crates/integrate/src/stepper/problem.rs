//! The contract between a problem and the [`crate::stepper::Stepper`]: dimensions, the
//! right-hand side with delayed arguments, the algebraic (auxiliary) components, and the
//! hybrid structure (modes, events, reset maps, the accumulation rule).
//!
//! The solvers of this crate implement it for every system trait of `prv-model`
//! ([`crate::ode::OdeProblem`], [`crate::ode::HybridProblem`], and private adapters for the
//! delayed and delay-algebraic systems).

use crate::error::IntegrateError;
use crate::events::EventAction;
use prv_model::EventSpec;

/// What the stepper needs to know of a problem. Every method but [`Problem::dim`] and
/// [`Problem::rhs`] has the default of a smooth system without delays.
pub trait Problem {
    /// Dimension n of the Runge–Kutta state.
    fn dim(&self) -> usize;
    /// Number of auxiliary (algebraic) components stored with the history.
    fn aux_dim(&self) -> usize {
        0
    }
    /// Right-hand side; `xd` holds the delayed full states (n + aux each).
    fn rhs(
        &self,
        mode: usize,
        t: f64,
        x: &[f64],
        xd: &[f64],
        dx: &mut [f64],
    ) -> Result<(), IntegrateError>;
    /// Auxiliary components at `(t, x)`: writes `w[n..]`, with `w[..n] = x` on entry.
    fn aux(&self, mode: usize, t: f64, w: &mut [f64], xd: &[f64]) -> Result<(), IntegrateError> {
        let _ = (mode, t, w, xd);
        Ok(())
    }
    /// The time derivative `dz` of the auxiliary components at the full state `w` (z solved),
    /// given the delayed states `xd` and their time derivatives `xd_slope`; it makes the stored
    /// auxiliary interpolant C¹ (a degree-6 Hermite–Birkhoff interpolant through the re-solved
    /// nodes and both end slopes). Default: zero (no auxiliary
    /// components).
    fn aux_slope(
        &self,
        mode: usize,
        t: f64,
        w: &[f64],
        xd: &[f64],
        xd_slope: &[f64],
        dz: &mut [f64],
    ) -> Result<(), IntegrateError> {
        let _ = (mode, t, w, xd, xd_slope);
        dz.iter_mut().for_each(|v| *v = 0.0);
        Ok(())
    }
    /// Whether `rhs`, `aux`, `aux_slope`, the events and the resets read the differential
    /// components of the delayed states (default `true`); when not, with auxiliary
    /// components, the history fills only the auxiliary ones
    /// ([`prv_model::Delays::reads_delayed_differential`]).
    fn reads_delayed_differential(&self) -> bool {
        true
    }
    /// Whether jumps of the history recur at every multiple of the delays (neutral/renewal
    /// equations), so breaking points from `t0` are propagated to the end time.
    fn neutral(&self) -> bool {
        false
    }
    /// Number of modes (1 for a smooth system).
    fn n_modes(&self) -> usize {
        1
    }
    /// Events of `mode`.
    fn events(&self, mode: usize) -> &[EventSpec] {
        let _ = mode;
        &[]
    }
    /// Value of event `k` of `mode` at the full state `w`.
    fn event_value(&self, mode: usize, k: usize, t: f64, w: &[f64], xd: &[f64]) -> f64 {
        let _ = (mode, k, t, w, xd);
        1.0
    }
    /// `Some((i, c))` when event `k` of `mode` is `x_i − c` ([`prv_model::Hybrid::event_component`]):
    /// the stepper then skips the event test on a step whose continuous extension keeps
    /// `x_i − c` away from zero (`crate::events::keeps_sign`). Default `None`.
    fn event_component(&self, mode: usize, k: usize) -> Option<(usize, f64)> {
        let _ = (mode, k);
        None
    }
    /// Action when no override is given.
    fn default_action(&self, mode: usize, k: usize) -> EventAction {
        let _ = (mode, k);
        EventAction::Reset
    }
    /// Reset map; returns the new mode.
    fn reset(&self, mode: usize, k: usize, t: f64, w: &mut [f64], xd: &[f64]) -> usize {
        let _ = (k, t, w, xd);
        mode
    }
    /// Accumulation rule.
    fn accumulation(
        &self,
        mode: usize,
        k: usize,
        t: f64,
        w: &mut [f64],
        xd: &[f64],
    ) -> Option<usize> {
        let _ = (mode, k, t, w, xd);
        None
    }
}
