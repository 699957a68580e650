//! The periodic impacting orbit the families start from.
//!
//! Without [`ImpactingOptions::beta_start`], the emergency opening `(0, 0, δ)` is simulated at
//! `q_start` and, where it does not settle on a periodic orbit with at most `max_events` events
//! per period (a chaotic chatter, an impact-free cycle, the equilibrium), at the flow rates
//! `q_start − step, q_start + step, q_start − 2 step, …` inside `q_range` in turn
//! ([`start_flow_rates`]): the first that settles is the start. The settled orbit is an
//! attractor of the simulation, so a stable physical point of its family. With `beta_start`,
//! the orbit settled at (`q_start`, `beta_start`) is continued in β to the target β.

use super::{settle_periodic, ImpactingOptions};
use crate::error::AnalysisError;
use crate::progress::StepWatch;
use prv_continuation::{continue_hybrid_orbits_observed, ContinuationSettings, HybridOrbit};
use prv_model::valve::ValveParameter;
use prv_model::{ValvePoint, VesselValve};

/// The outcome of the search for a start.
#[derive(Debug, Clone, PartialEq)]
pub enum Start {
    /// A periodic impacting orbit settled at `q`.
    Found {
        /// The flow rate of the orbit.
        q: f64,
        /// The orbit.
        orbit: HybridOrbit,
    },
    /// The time budget stopped the continuation to the target β first.
    Stopped,
    /// No tried flow rate settled on a periodic impacting orbit: why, in one line.
    NotFound(String),
}

/// The flow rates tried for the start: `q_start`, then `q_start ∓ k · start_scan_step` for
/// `k = 1 … start_scan_points` (below first), those strictly inside `q_range`.
pub fn start_flow_rates(o: &ImpactingOptions) -> Vec<f64> {
    let (lo, hi) = o.q_range;
    let mut out = vec![o.q_start];
    for k in 1..=o.start_scan_points {
        for sign in [-1.0, 1.0] {
            let q = o.q_start + sign * k as f64 * o.start_scan_step;
            if q > lo && q < hi {
                out.push(q);
            }
        }
    }
    out
}

/// The start of the families at the point's ζ, β, δ (its q is not used).
pub(crate) fn start_orbit(
    point: &ValvePoint,
    o: &ImpactingOptions,
    watch: &StepWatch<'_>,
) -> Result<Start, AnalysisError> {
    if o.beta_start.is_some() {
        return continued_in_beta(point, o, watch);
    }
    if !(o.start_scan_step > 0.0 && o.start_scan_step.is_finite()) {
        return Err(AnalysisError::InvalidOption {
            name: "start_scan_step".into(),
            value: o.start_scan_step,
            requirement: "must be finite and > 0".into(),
        });
    }
    let delta = point.delta();
    let tried = start_flow_rates(o);
    for &q in &tried {
        if watch.expired() {
            return Ok(Start::Stopped);
        }
        let p = VesselValve::parameters(&point.with(ValveParameter::Q, q)?);
        match settle_periodic(
            &p,
            &VesselValve::emergency_opening(delta),
            o.max_events,
            o.settle_time,
            o,
        ) {
            Ok(orbit) => return Ok(Start::Found { q, orbit }),
            Err(AnalysisError::NoRoot { .. }) => continue,
            Err(e) => return Err(e),
        }
    }
    let (first, last) = (tried[0], tried.iter().copied().fold(f64::NAN, f64::max));
    let low = tried.iter().copied().fold(f64::NAN, f64::min);
    Ok(Start::NotFound(format!(
        "no impacting orbit found for ζ = {}, β = {}, δ = {delta}: the emergency opening settled \
         on no periodic orbit with seat impacts (at most {} events per period) at any of {} flow \
         rates from q = {first} in [{low}, {last}]",
        point.zeta(),
        point.beta(),
        o.max_events,
        tried.len()
    )))
}

/// The orbit settled at (`q_start`, `beta_start`) continued in β to the point's β.
fn continued_in_beta(
    point: &ValvePoint,
    o: &ImpactingOptions,
    watch: &StepWatch<'_>,
) -> Result<Start, AnalysisError> {
    let (beta, delta) = (point.beta(), point.delta());
    let b0 = o.beta_start.unwrap_or(beta);
    let model = VesselValve::new(o.seat)?;
    let p0 = VesselValve::parameters(
        &point
            .with(ValveParameter::Q, o.q_start)?
            .with(ValveParameter::Beta, b0)?,
    );
    let start = settle_periodic(
        &p0,
        &VesselValve::emergency_opening(delta),
        o.max_events,
        o.settle_time,
        o,
    )?;
    let s = ContinuationSettings {
        ds: 0.02 * (beta - b0).signum(),
        ds_max: o.ds_max,
        max_steps: o.max_steps,
        newton_tol: 1e-11,
        bounds: vec![(b0.min(beta), b0.max(beta))],
        detect: false,
        ..Default::default()
    };
    watch.expect(o.max_steps);
    let br = continue_hybrid_orbits_observed(
        &model,
        &p0,
        &start,
        "beta",
        &s,
        &o.orbit,
        &mut watch.observer(),
    )?;
    match br.points.last() {
        Some(pt) if (pt.parameter - beta).abs() <= 1e-9 * beta.abs().max(1.0) => Ok(Start::Found {
            q: o.q_start,
            orbit: pt.orbit.clone(),
        }),
        _ if watch.termination().is_some() => Ok(Start::Stopped),
        _ => Err(AnalysisError::NoRoot {
            what: "period-1 impacting orbit".into(),
            reason: format!("the continuation in beta from {b0} did not reach {beta}"),
        }),
    }
}
