//! Emergency-opening maps: the steady state reached from the emergency opening `(0, 0, δ)` (the
//! closed valve with the vessel at the set pressure, Section 4.3) over a (q, β) grid at fixed ζ,
//! classified by the rule of [`crate::steady`].
//!
//! A grid point is *safe on the map* when the equilibrium is linearly stable (Eq 19) and the
//! emergency opening reaches it. (Bistability needs the sweep too: see [`crate::verdict`].)

use crate::axis::Axis;
use crate::error::AnalysisError;
use crate::progress::Progress;
use crate::steady::{steady_state, SteadyClass, SteadyOptions, SteadyState};
use prv_model::closed_form::vessel_valve::linear_stability;
use prv_model::VesselValve;
use rayon::prelude::*;
use serde::Serialize;

/// Options of an emergency-opening map.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MapOptions {
    /// Run and classification options (ΔT = 1000, half discarded, by default).
    pub steady: SteadyOptions,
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
    /// Linear stability of the equilibrium (Eq 19).
    pub linearly_stable: bool,
    /// Stable equilibrium reached from the emergency opening.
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
    let lin = linear_stability(q, beta, zeta, delta)?;
    let model = opts.steady.model()?;
    Ok(
        match steady_state(
            &model,
            &p,
            VesselValve::emergency_opening(delta),
            &opts.steady,
        ) {
            Ok(s) => MapPoint {
                q,
                beta,
                class: Some(s.class),
                linearly_stable: lin.stable,
                safe: lin.stable && s.class == SteadyClass::Equilibrium,
                steady: Some(s),
                error: None,
            },
            Err(e) => MapPoint {
                q,
                beta,
                class: None,
                linearly_stable: lin.stable,
                safe: false,
                steady: None,
                error: Some(e.to_string()),
            },
        },
    )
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
    })
}
