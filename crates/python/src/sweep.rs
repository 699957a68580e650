//! The brute-force bifurcation diagram in q (Section 4.3, Figs 5–6): up and down sweeps of
//! simulations, bistable ranges, Hopf points and grazing estimates, as the JSON of `prv sweep`.

use crate::closed_forms::valve_point;
use crate::errors::{json_text, Failure};
use crate::watch::run_watched;
use prv_analysis::{sweep, sweep_json, DownStart, SteadyOptions, SweepOptions};
use pyo3::prelude::*;

/// The flow-rate grid and the run of each step: (q_min, q_max, Δq, ΔT run time per step).
pub type SweepGrid = (f64, f64, f64, f64);

/// The sweep at `point` = (ζ, β, δ) over the grid, the down sweep started from the emergency
/// opening at q_max (or, with `down_from_up`, from the end of the up sweep): the JSON of
/// `prv sweep --format json` without its `files` and `cycle_branch`. `progress(done, total)`
/// gets the steps; Ctrl-C raises `KeyboardInterrupt` when the sweep ends.
#[pyfunction]
#[pyo3(signature = (point, grid, down_from_up, progress=None))]
pub fn sweep_json_text(
    py: Python<'_>,
    point: (f64, f64, f64),
    grid: SweepGrid,
    down_from_up: bool,
    progress: Option<Py<PyAny>>,
) -> PyResult<String> {
    let (zeta, beta, delta) = point;
    prv_model::error::require_positive("t_run", grid.3).map_err(Failure::from)?;
    let o = SweepOptions {
        q_min: grid.0,
        q_max: grid.1,
        dq: grid.2,
        down_start: if down_from_up {
            DownStart::UpSweepEnd
        } else {
            DownStart::Emergency
        },
        steady: SteadyOptions {
            t_run: grid.3,
            ..SteadyOptions::default()
        },
        ..SweepOptions::default()
    };
    // the sweep's point starts at q_min (q runs over the grid of `o`)
    let point = valve_point(zeta, delta, beta, grid.0)?;
    let s = run_watched(py, progress, |watch| sweep(&point, &o, watch))?;
    json_text(&sweep_json(&s.map_err(Failure::from)?))
}
