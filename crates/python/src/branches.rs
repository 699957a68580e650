//! Hopf points along q and the limit-cycle branch born at the Hopf point (collocation): the JSON
//! of `prv hopf` and `prv cycles`.

use crate::closed_forms::valve_point;
use crate::errors::{json_text, Failure};
use crate::watch::run_watched;
use prv_analysis::cycles::{valve_cycles_watched, CyclesOptions};
use prv_analysis::hopf_continuation::hopf_points;
use prv_model::error::{require_non_negative, require_positive};
use prv_model::ModelError;
use pyo3::prelude::*;

/// Checks `0 < q_min < q_max`, naming the argument at fault.
fn q_range(q_min: f64, q_max: f64) -> Result<(f64, f64), Failure> {
    require_positive("q_min", q_min)?;
    if q_max.is_nan() || q_max <= q_min {
        return Err(ModelError::InvalidParameter {
            name: "q_max".into(),
            value: q_max,
            requirement: format!("must exceed q_min = {q_min}"),
        }
        .into());
    }
    Ok((q_min, q_max))
}

/// Hopf points in q ∈ [q_min, q_max] at (ζ, β, δ) with their first Lyapunov coefficient and
/// amplitude coefficient (Eq 21): the JSON of `prv hopf`.
#[pyfunction]
pub fn hopf_points_json(
    zeta: f64,
    beta: f64,
    delta: f64,
    q_min: f64,
    q_max: f64,
) -> PyResult<String> {
    require_non_negative("zeta", zeta).map_err(Failure::from)?;
    require_positive("beta", beta).map_err(Failure::from)?;
    let range = q_range(q_min, q_max)?;
    // q runs over the range: the point's q is not used
    let point = valve_point(zeta, delta, beta, q_min)?;
    let points = hopf_points(&point, range).map_err(Failure::from)?;
    json_text(&points)
}

/// The range and discretisation of a cycle branch: (q_min, q_max, NTST, NCOL).
pub type CycleMesh = (f64, f64, usize, usize);

/// The cycle branch from the Hopf point at (ζ, β, δ) by collocation, with Floquet multipliers,
/// folds and grazing: the JSON of `prv cycles --format json`. `progress(done, total)` gets the
/// accepted continuation steps; Ctrl-C stops the branch and raises `KeyboardInterrupt`.
#[pyfunction]
#[pyo3(signature = (zeta, beta, delta, mesh, max_seconds=None, progress=None))]
pub fn cycles_json(
    py: Python<'_>,
    zeta: f64,
    beta: f64,
    delta: f64,
    mesh: CycleMesh,
    max_seconds: Option<f64>,
    progress: Option<Py<PyAny>>,
) -> PyResult<String> {
    let o = CyclesOptions {
        zeta,
        delta,
        beta,
        q_min: mesh.0,
        q_max: mesh.1,
        ntst: mesh.2,
        ncol: mesh.3,
        max_seconds,
        ..CyclesOptions::default()
    };
    let report = run_watched(py, progress, |watch| valve_cycles_watched(&o, watch))?;
    json_text(&report.map_err(Failure::from)?)
}
