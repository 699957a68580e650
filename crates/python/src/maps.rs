//! The emergency-opening map over given flow rates and stiffnesses: the JSON of the CLI's
//! `safety_map_zeta_Z.json` file (without its file list).

use crate::closed_forms::valve_point;
use crate::errors::{json_text, Failure};
use crate::watch::run_watched;
use prv_analysis::{emergency_map_at, EmergencyMap, MapOptions, SteadyClass, SteadyOptions};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use serde_json::json;

/// The class code of a map cell (the CLI's heat map and colours): 0 equilibrium, 1 oscillation,
/// 2 chatter, 3 irregular, −1 a failed simulation.
fn class_code(c: Option<SteadyClass>) -> i8 {
    match c {
        Some(SteadyClass::Equilibrium) => 0,
        Some(SteadyClass::Oscillation) => 1,
        Some(SteadyClass::Chatter) => 2,
        Some(SteadyClass::Irregular) => 3,
        None => -1,
    }
}

/// The class codes and their names, as `[[code, name], …]`.
#[pyfunction]
pub fn class_codes_json() -> PyResult<String> {
    let classes = [
        SteadyClass::Equilibrium,
        SteadyClass::Oscillation,
        SteadyClass::Chatter,
        SteadyClass::Irregular,
    ];
    let mut codes: Vec<_> = classes
        .iter()
        .map(|&c| json!([class_code(Some(c)), c.name()]))
        .collect();
    codes.push(json!([class_code(None), "failed"]));
    json_text(&codes)
}

/// The map's JSON: the rows of the CLI's file and the summary.
fn map_json(m: &EmergencyMap) -> serde_json::Value {
    let grid: Vec<_> = m
        .points
        .iter()
        .map(|p| {
            json!({"q": p.q, "beta": p.beta, "class": p.class.map(|c| c.name()), "safe": p.safe,
                "linearly_stable": p.linearly_stable, "error": p.error})
        })
        .collect();
    json!({"zeta": m.zeta, "delta": m.delta, "grid": grid, "summary": m.summary()})
}

/// Runs `work` on a pool of `threads` threads, or on the global pool (every core) if `None`.
fn on_threads<T: Send>(
    threads: Option<usize>,
    work: impl FnOnce() -> T + Send,
) -> Result<T, String> {
    match threads {
        None => Ok(work()),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map(|pool| pool.install(work))
            .map_err(|e| e.to_string()),
    }
}

/// The emergency-opening map at (ζ, δ) over the axes (q, β) (run time `t_run` per point, first
/// half discarded): one steady state per cell, in parallel. `threads` limits the worker threads
/// (default: every core, as the CLI). Ctrl-C stops it with `KeyboardInterrupt`.
#[pyfunction]
#[pyo3(signature = (zeta, delta, axes, t_run, threads=None, progress=None))]
pub fn safety_map_json(
    py: Python<'_>,
    zeta: f64,
    delta: f64,
    axes: (Vec<f64>, Vec<f64>),
    t_run: f64,
    threads: Option<usize>,
    progress: Option<Py<PyAny>>,
) -> PyResult<String> {
    if threads == Some(0) {
        return Err(PyValueError::new_err("threads must be >= 1, got 0"));
    }
    let (q, beta) = axes;
    prv_model::error::require_positive("t_run", t_run).map_err(Failure::from)?;
    let point = valve_point(zeta, delta, beta.first().copied().unwrap_or(1.0), 1.0)?;
    let opts = MapOptions {
        steady: SteadyOptions {
            t_run,
            ..SteadyOptions::emergency_map()
        },
        pipe: None,
    };
    let map = run_watched(py, progress, |watch| {
        on_threads(threads, || {
            emergency_map_at(&point, &q, &beta, &opts, watch)
        })
    })?
    .map_err(PyValueError::new_err)?;
    json_text(&map_json(&map.map_err(Failure::from)?))
}
