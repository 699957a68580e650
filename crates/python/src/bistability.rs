//! Bistable ranges from continuation (Hopf points, folds of smooth cycles, the boundary crisis of
//! the impacting attractor): the JSON of `prv bistability --format json`.

use crate::closed_forms::valve_point;
use crate::errors::{json_text, Failure};
use crate::watch::run_watched;
use prv_analysis::bistability::{bistability, BistabilityOptions};
use prv_model::error::{require_non_negative, require_positive};
use pyo3::prelude::*;

/// The bistable ranges at (ζ, β, δ) in q ∈ [q_min, q_max], optionally with the impacting
/// families continued from an emergency-opening run at `impact_q_start`. Runs without the GIL.
#[pyfunction]
#[pyo3(signature = (zeta, beta, delta, q_min, q_max, impact_q_start=None))]
pub fn bistability_json(
    py: Python<'_>,
    zeta: f64,
    beta: f64,
    delta: f64,
    q_min: f64,
    q_max: f64,
    impact_q_start: Option<f64>,
) -> PyResult<String> {
    require_non_negative("zeta", zeta).map_err(Failure::from)?;
    require_positive("beta", beta).map_err(Failure::from)?;
    let o = BistabilityOptions {
        q_min,
        q_max,
        impacting_q_start: impact_q_start,
        ..Default::default()
    };
    // q runs over [q_min, q_max]: the point's q is not used
    let point = valve_point(zeta, delta, beta, q_min)?;
    let report = run_watched(py, None, |_| bistability(&point, &o))?;
    json_text(&report.map_err(Failure::from)?)
}
