//! One simulation of the vessel–valve model with impacts (Eqs 11–13, 22–24): the time series and
//! the classified steady state of its last half, as `prv simulate`.

use crate::closed_forms::valve_point;
use crate::errors::{json_text, Failure};
use crate::watch::run_watched;
use prv_analysis::{steady_state, time_series, SteadyOptions};
use prv_model::closed_form::vessel_valve::equilibrium;
use prv_model::VesselValve;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use serde_json::json;

/// The start of a run (the CLI's `--from`): `"emergency"` is the emergency opening
/// y = (0, 0, δ), `"equilibrium"` the equilibrium (Eq 15) with the lift raised by 15 %.
fn initial_state(start: &str, point: &prv_model::ValvePoint) -> PyResult<[f64; 3]> {
    match start {
        "emergency" => Ok(VesselValve::emergency_opening(point.delta())),
        "equilibrium" => {
            let e = equilibrium(point).map_err(Failure::from)?;
            Ok([1.15 * e.y1, 0.0, e.y3])
        }
        other => Err(PyValueError::new_err(format!(
            "start must be \"emergency\" or \"equilibrium\", got {other:?}"
        ))),
    }
}

/// The run at the point (ζ, δ, β, q) from `start` to `t_end`, sampled at `samples` times
/// (`run` = (t_end, start, samples)): the JSON of `prv simulate` (without its file list) with
/// the samples as `series` rows (t, y1, y2, y3, mode) and the seat impacts as `impact_events`
/// rows (t, y2⁻).
#[pyfunction]
pub fn simulate_json(
    py: Python<'_>,
    point: (f64, f64, f64, f64),
    run: (f64, String, usize),
) -> PyResult<String> {
    let (t_end, start, samples) = (run.0, run.1.as_str(), run.2);
    let point = valve_point(point.0, point.1, point.2, point.3)?;
    let x0 = initial_state(start, &point)?;
    prv_model::error::require_positive("t_end", t_end).map_err(Failure::from)?;
    let o = SteadyOptions {
        t_run: t_end,
        max_extensions: 0,
        ..SteadyOptions::default()
    };
    let model = o.model().map_err(Failure::from)?;
    let p = VesselValve::parameters(&point);
    let n = samples.max(2);
    let (steady, series) = run_watched(py, None, |_| {
        (
            steady_state(&model, &p, x0, &o),
            time_series(&model, &p, x0, t_end, n, &o),
        )
    })?;
    let s = steady.map_err(Failure::from)?;
    let (rows, impacts) = series.map_err(Failure::from)?;
    json_text(&json!({
        "class": s.class.name(),
        "settled": s.settled,
        "y1_min": s.y1_min,
        "y1_max": s.y1_max,
        "impacts": s.impacts,
        "period": s.period,
        "impacts_total": impacts.len(),
        "steps": s.stats.steps,
        "series": rows,
        "impact_events": impacts.iter().map(|i| [i.t, i.velocity]).collect::<Vec<_>>(),
    }))
}
