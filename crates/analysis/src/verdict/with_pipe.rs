//! The valve with its downstream pipe, as specified (Section 5): the linear stability of the
//! DDAE's equilibrium (Eqs 34–37, the unstable roots of its characteristic function counted at
//! the valve's own delay τ) and the emergency opening of the DDAE with impacts (the valve closed
//! at the set pressure, the pipe at rest).
//!
//! The valve with its pipe **opens safely** when the equilibrium has no unstable root and the
//! emergency opening settles on it. A second attractor of the DDAE is not swept (the sweep of
//! Section 4.3 is of the valve alone); the emergency opening is the large disturbance it checks.

use super::VerdictOptions;
use crate::error::AnalysisError;
use crate::pipe::{pipe_spectrum, PipeCase};
use crate::safety::{emergency_point, MapOptions, PipeParameters};
use crate::steady::{SteadyClass, SteadyState};
use prv_continuation::delay::hopf::HopfOptions;
use prv_model::ValvePoint;
use serde::Serialize;

/// The valve with its pipe at one parameter point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PipeCheck {
    /// The pipe's delay τ and parameter φ.
    pub pipe: PipeParameters,
    /// Unstable roots of the linearised DDAE at τ (`None`: an unstable neutral chain, or the
    /// roots could not be computed: see `roots_error`).
    pub unstable_roots: Option<usize>,
    /// No unstable root at τ (false when the roots could not be computed).
    pub linearly_stable: bool,
    /// Why the roots could not be computed, if they could not.
    pub roots_error: Option<String>,
    /// The steady state reached by the DDAE's emergency opening (absent if it failed).
    pub emergency: Option<SteadyState>,
    /// Why the emergency opening could not be simulated, if it could not.
    pub emergency_error: Option<String>,
    /// Linearly stable and the emergency opening settles on the equilibrium.
    pub safe: bool,
}

/// The valve at `point` with the pipe `pipe`: roots at τ ([`pipe_spectrum`], default
/// [`HopfOptions`]) and the emergency opening with `opts.map`'s run options.
pub fn pipe_check(
    point: &ValvePoint,
    pipe: PipeParameters,
    opts: &VerdictOptions,
) -> Result<PipeCheck, AnalysisError> {
    let case = PipeCase {
        q: point.q(),
        zeta: point.zeta(),
        phi: pipe.phi,
        delta: point.delta(),
    };
    let roots = pipe_spectrum(&case, point.beta(), pipe.tau, None, &HopfOptions::default());
    let (unstable_roots, roots_error) = match roots {
        Ok(s) => (s.unstable_count, None),
        Err(e) => (None, Some(e.to_string())),
    };
    let linearly_stable = unstable_roots == Some(0);
    let map = MapOptions {
        pipe: Some(pipe),
        ..opts.map.clone()
    };
    let opening = emergency_point(point, &map)?;
    let safe = linearly_stable && opening.class == Some(SteadyClass::Equilibrium);
    Ok(PipeCheck {
        pipe,
        unstable_roots,
        linearly_stable,
        roots_error,
        emergency: opening.steady,
        emergency_error: opening.error,
        safe,
    })
}
