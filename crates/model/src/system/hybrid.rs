//! Hybrid behaviour: modes, event functions with a direction, reset maps.
//!
//! A hybrid system has a finite set of modes (the valve: free flight and seated). In each mode
//! its dynamics are one of the smooth system traits evaluated through the mode-aware methods
//! here, and a list of events `h_k(x) = 0` may fire. An event fires when `h_k` crosses zero in its
//! [`Crossing`] direction; the engine then applies [`Hybrid::reset`], which may change the state
//! and the mode. Delayed systems pass their delayed states as `xd` (empty for ODEs), so one event
//! engine serves ODEs, DDEs and DDAEs.

use crate::system::Parameterised;

/// The direction in which an event function must cross zero to fire.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Crossing {
    /// From negative to positive.
    Rising,
    /// From positive to negative.
    Falling,
    /// Either way.
    Either,
}

impl Crossing {
    /// Whether a sign change from `before` to `after` counts as a crossing in this direction.
    pub fn accepts(self, before: f64, after: f64) -> bool {
        match self {
            Crossing::Rising => before < 0.0 && after >= 0.0,
            Crossing::Falling => before > 0.0 && after <= 0.0,
            Crossing::Either => (before < 0.0 && after >= 0.0) || (before > 0.0 && after <= 0.0),
        }
    }
}

/// The description of one event function of a mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EventSpec {
    /// A short name (`"impact"`, `"reopen"`), used in trajectories and errors.
    pub name: &'static str,
    /// The direction of the crossing that fires the event.
    pub direction: Crossing,
}

/// Modes, events and resets of a hybrid system.
pub trait Hybrid: Parameterised + Send + Sync {
    /// Mode names; a mode is identified by its index in this list.
    fn modes(&self) -> &[&'static str];

    /// The mode a trajectory starting at `x` (with history `xd`) is in.
    fn initial_mode(&self, x: &[f64], xd: &[f64], p: &[f64]) -> usize;

    /// The events watched in `mode`.
    fn events(&self, mode: usize) -> &[EventSpec];

    /// Value of the event function `event` of `mode`.
    fn event_value(&self, mode: usize, event: usize, x: &[f64], xd: &[f64], p: &[f64]) -> f64;

    /// `Some((i, c))` when the event function `event` of `mode` is `x_i − c` (a state
    /// component crossing a level), so that an integrator can bound it on a step from the
    /// step's continuous extension alone and skip the event test where it keeps its sign.
    /// Default `None` (any other event function).
    fn event_component(&self, mode: usize, event: usize, p: &[f64]) -> Option<(usize, f64)> {
        let _ = (mode, event, p);
        None
    }

    /// Applies the reset map of `event` (fired in `mode`) to `x` in place and returns the new mode.
    fn reset(&self, mode: usize, event: usize, x: &mut [f64], xd: &[f64], p: &[f64]) -> usize;

    /// Jacobian of the reset map (row-major, d × d) at the pre-event state, for saltation
    /// matrices. Default: central differences of [`Hybrid::reset`] (valid where the reset is smooth).
    fn reset_jacobian(
        &self,
        mode: usize,
        event: usize,
        x: &[f64],
        xd: &[f64],
        p: &[f64],
        jac: &mut [f64],
    ) {
        crate::system::finite_difference::jacobian(
            |y, o| {
                o.copy_from_slice(y);
                self.reset(mode, event, o, xd, p);
            },
            x,
            jac,
        );
    }

    /// What happens when `event` accumulates: an infinite sequence of firings whose times
    /// converge (a Zeno sequence, e.g. impacts with a rebound velocity shrinking geometrically).
    /// The engine calls this at the accumulation point; the model projects `x` onto the state
    /// reached in the limit and returns the mode it enters, or `None` when the event cannot
    /// accumulate. Default: `None`.
    fn accumulation(
        &self,
        mode: usize,
        event: usize,
        x: &mut [f64],
        xd: &[f64],
        p: &[f64],
    ) -> Option<usize> {
        let _ = (mode, event, x, xd, p);
        None
    }
}

/// A hybrid ODE: in each mode an ODE `x' = f_mode(x, p)`.
pub trait HybridVectorField: Hybrid {
    /// State dimension.
    fn dim(&self) -> usize;
    /// The vector field of `mode`.
    fn mode_rhs(&self, mode: usize, x: &[f64], p: &[f64], dx: &mut [f64]);
    /// The Jacobian of the vector field of `mode` (row-major). Default: central differences.
    fn mode_jacobian(&self, mode: usize, x: &[f64], p: &[f64], jac: &mut [f64]) {
        crate::system::finite_difference::jacobian(|y, o| self.mode_rhs(mode, y, p, o), x, jac);
    }
}

/// A hybrid DDE: in each mode a DDE `x' = f_mode(x, xd, p)` with the delays of [`crate::Delays`].
pub trait HybridDelayVectorField: Hybrid + crate::system::delay::Delays {
    /// State dimension.
    fn dim(&self) -> usize;
    /// The delayed vector field of `mode`.
    fn mode_rhs(&self, mode: usize, x: &[f64], xd: &[f64], p: &[f64], dx: &mut [f64]);
}

/// A hybrid DDAE: in each mode a semi-explicit DDAE (see [`crate::DelayAlgebraicSystem`]).
pub trait HybridDelayAlgebraic: Hybrid + crate::system::delay::Delays {
    /// The differential part of `mode`.
    fn mode_differential(&self, mode: usize, w: &[f64], wd: &[f64], p: &[f64], dx: &mut [f64]);
    /// Solves the algebraic part of `mode` for z (in `w[n..]`), returning the residual norm.
    fn mode_solve_algebraic(&self, mode: usize, w: &mut [f64], wd: &[f64], p: &[f64]) -> f64;
    /// The time derivative of z in `mode` (see
    /// [`crate::DelayAlgebraicSystem::algebraic_slope`]); `n` is the number of differential
    /// states. Default: the central difference of [`HybridDelayAlgebraic::mode_solve_algebraic`]
    /// ([`crate::system::delay::algebraic_slope_by_differences`]).
    fn mode_algebraic_slope(
        &self,
        mode: usize,
        (n, w, wd): (usize, &[f64], &[f64]),
        slopes: crate::system::delay::AlgebraicSlopeInput<'_>,
        p: &[f64],
        dz: &mut [f64],
    ) {
        crate::system::delay::algebraic_slope_by_differences(
            |ww, wwd| {
                self.mode_solve_algebraic(mode, ww, wwd, p);
            },
            n,
            (w, wd),
            slopes,
            dz,
        );
    }
}
