//! Emergency-opening maps: the steady state reached from the emergency opening `(0, 0, δ)` (the
//! closed valve with the vessel at the set pressure, Section 4.3) over a (q, β) grid at fixed ζ,
//! classified by the rule of [`crate::steady`].
//!
//! A grid point is *safe on the map* when the equilibrium is linearly stable (Eq 19) and the
//! emergency opening reaches it. (Bistability needs the sweep too: see [`crate::verdict`].)

use crate::axis::Axis;
use crate::error::AnalysisError;
use crate::progress::Progress;
use crate::steady::{
    pipe_emergency_history, steady_state, steady_state_pipe, SteadyClass, SteadyOptions,
    SteadyState,
};
use prv_model::closed_form::vessel_valve::linear_stability;
use prv_model::{VesselValve, VesselValvePipe};
use rayon::prelude::*;
use serde::Serialize;

/// The downstream pipe of Section 5: delay τ and pipe parameter φ (Eq 38).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PipeParameters {
    /// Delay τ = 2 l ω_n / a.
    pub tau: f64,
    /// Pipe parameter φ.
    pub phi: f64,
}

/// Options of an emergency-opening map.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MapOptions {
    /// Run and classification options (ΔT = 1000, half discarded, by default).
    pub steady: SteadyOptions,
    /// With a pipe: the DDAE (Eqs 34–37) from the valve closed at the set pressure with the pipe
    /// at rest ([`crate::steady::pipe_emergency_history`]); without: the vessel–valve ODE.
    pub pipe: Option<PipeParameters>,
}

/// One grid point of the map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapPoint {
    /// Flow rate.
    pub q: f64,
    /// Stiffness.
    pub beta: f64,
    /// The class of the steady state (absent if the simulation failed).
    pub class: Option<SteadyClass>,
    /// Linear stability of the equilibrium (Eq 19); `None` with a pipe (its closed-form
    /// stability test is not part of this crate yet: the map then reports only what the
    /// simulation shows).
    pub linearly_stable: Option<bool>,
    /// The emergency opening reaches the equilibrium, and it is linearly stable (where known).
    pub safe: bool,
    /// The steady state.
    pub steady: Option<SteadyState>,
    /// The failure, if any.
    pub error: Option<String>,
}

/// An emergency-opening map; `points[j * q.len() + i]` is `(q[i], beta[j])`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EmergencyMap {
    /// Damping ratio.
    pub zeta: f64,
    /// Set pressure.
    pub delta: f64,
    /// q values.
    pub q: Vec<f64>,
    /// β values.
    pub beta: Vec<f64>,
    /// Points, row by row in β.
    pub points: Vec<MapPoint>,
    /// The pipe, if the map is of the vessel–valve–pipe DDAE.
    pub pipe: Option<PipeParameters>,
}

/// Counts per class.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct MapSummary {
    /// Points reaching the equilibrium.
    pub equilibrium: usize,
    /// Points ending in an impact-free oscillation.
    pub oscillation: usize,
    /// Points ending in periodic chatter.
    pub chatter: usize,
    /// Points without a period found.
    pub irregular: usize,
    /// Failed simulations.
    pub failed: usize,
    /// Safe points.
    pub safe: usize,
    /// Points whose classification was reached by a trend (not settled).
    pub unsettled: usize,
}

impl EmergencyMap {
    /// The point at `(q[i], beta[j])`.
    pub fn at(&self, i: usize, j: usize) -> &MapPoint {
        &self.points[j * self.q.len() + i]
    }

    /// Counts per class.
    pub fn summary(&self) -> MapSummary {
        let mut s = MapSummary::default();
        for p in &self.points {
            match p.class {
                Some(SteadyClass::Equilibrium) => s.equilibrium += 1,
                Some(SteadyClass::Oscillation) => s.oscillation += 1,
                Some(SteadyClass::Chatter) => s.chatter += 1,
                Some(SteadyClass::Irregular) => s.irregular += 1,
                None => s.failed += 1,
            }
            if p.safe {
                s.safe += 1;
            }
            if p.steady.as_ref().is_some_and(|st| !st.settled) {
                s.unsettled += 1;
            }
        }
        s
    }
}

/// The steady state from the emergency opening at one point.
pub fn emergency_point(
    zeta: f64,
    delta: f64,
    q: f64,
    beta: f64,
    opts: &MapOptions,
) -> Result<MapPoint, AnalysisError> {
    let p = VesselValve::parameters(zeta, delta, beta, q)?;
    let model = opts.steady.model()?;
    let (lin, run) = match opts.pipe {
        None => (
            Some(linear_stability(q, beta, zeta, delta)?.stable),
            steady_state(
                &model,
                &p,
                VesselValve::emergency_opening(delta),
                &opts.steady,
            ),
        ),
        Some(pp) => {
            let pm = VesselValvePipe { seat: model.seat };
            let pv = VesselValvePipe::parameters(zeta, delta, beta, q, pp.tau, pp.phi)?;
            let h = pipe_emergency_history(delta);
            (None, steady_state_pipe(&pm, &pv, &h, &opts.steady))
        }
    };
    Ok(match run {
        Ok(s) => MapPoint {
            q,
            beta,
            class: Some(s.class),
            linearly_stable: lin,
            safe: lin != Some(false) && s.class == SteadyClass::Equilibrium,
            steady: Some(s),
            error: None,
        },
        Err(e) => MapPoint {
            q,
            beta,
            class: None,
            linearly_stable: lin,
            safe: false,
            steady: None,
            error: Some(e.to_string()),
        },
    })
}

/// The emergency-opening map over the grid, in parallel (rayon), one progress unit per point.
pub fn emergency_map(
    zeta: f64,
    delta: f64,
    q: &Axis,
    beta: &Axis,
    opts: &MapOptions,
    progress: &dyn Progress,
) -> Result<EmergencyMap, AnalysisError> {
    VesselValve::parameters(zeta, delta, beta.min, q.min)?;
    if !(q.min > 0.0) {
        return Err(AnalysisError::InvalidRange {
            name: "--q".into(),
            reason: format!("flow rates must be > 0, got {}", q.min),
        });
    }
    let qs = q.values();
    let bs = beta.values();
    progress.add_total((qs.len() * bs.len()) as u64);
    let cells: Vec<(f64, f64)> = bs
        .iter()
        .flat_map(|&b| qs.iter().map(move |&qq| (qq, b)))
        .collect();
    let points: Result<Vec<MapPoint>, AnalysisError> = cells
        .par_iter()
        .map(|&(qq, b)| {
            let r = emergency_point(zeta, delta, qq, b, opts);
            progress.advance(1);
            r
        })
        .collect();
    Ok(EmergencyMap {
        zeta,
        delta,
        q: qs,
        beta: bs,
        points: points?,
        pipe: opts.pipe,
    })
}
