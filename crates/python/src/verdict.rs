//! The engineer's verdict on a physical valve (the JSON of `prv verdict`) and the critical
//! vibration frequencies against the flow rate (Fig 7, the JSON of `prv frequencies`).

use crate::errors::{json_text, Failure};
use crate::watch::run_watched;
use prv_analysis::frequencies::critical_frequencies;
use prv_analysis::json::frequencies_json;
use prv_analysis::verdict::{valve_verdict, verdict_json};
use prv_analysis::{Axis, VerdictOptions};
use prv_model::{PhysicalValve, ValvePoint};
use pyo3::prelude::*;

/// The runs of a verdict: (ΔT run time of every simulation, Δq of the bistability sweep,
/// integrator steps allowed per simulation).
pub type VerdictRuns = (f64, f64, usize);

/// The verdict of the valve described by `toml` (SI units) at its own point, with the options
/// of `prv verdict --t-run T --dq D --max-steps N`: the JSON of `prv verdict --format json`.
/// `progress(done, total)` gets the steps; Ctrl-C raises `KeyboardInterrupt` when it ends.
#[pyfunction]
#[pyo3(signature = (toml, runs, progress=None))]
pub fn verdict_json_text(
    py: Python<'_>,
    toml: &str,
    runs: VerdictRuns,
    progress: Option<Py<PyAny>>,
) -> PyResult<String> {
    let (t_run, dq, max_steps) = runs;
    let valve = PhysicalValve::from_toml_str(toml).map_err(Failure::from)?;
    prv_model::error::require_positive("t_run", t_run).map_err(Failure::from)?;
    prv_model::error::require_positive("dq", dq).map_err(Failure::from)?;
    prv_model::error::require_positive("max_steps", max_steps as f64).map_err(Failure::from)?;
    let mut o = VerdictOptions::for_valve(&valve).with_run_length(t_run);
    o.sweep.dq = dq;
    o.sweep.steady.max_steps = max_steps;
    o.map.steady.max_steps = max_steps;
    let r = run_watched(py, progress, |watch| valve_verdict(&valve, &o, watch))?;
    json_text(&verdict_json(&r.map_err(Failure::from)?))
}

/// The critical frequencies at damping ζ and set pressure δ over the uniform flow-rate axis
/// (q_min, q_max, points): the JSON of `prv frequencies --zeta Z --q A:B:N --format json`.
#[pyfunction]
pub fn frequencies_json_text(zeta: f64, delta: f64, q: (f64, f64, usize)) -> PyResult<String> {
    let axis = Axis::new("q", q.0, q.1, q.2, false).map_err(Failure::from)?;
    // ζ and δ are the point's; q runs over the axis and β over the contour
    let point = ValvePoint::from_vector([zeta, delta, 1.0, axis.min]).map_err(Failure::from)?;
    let rows = critical_frequencies(&point, &axis).map_err(Failure::from)?;
    json_text(&frequencies_json(&rows))
}
