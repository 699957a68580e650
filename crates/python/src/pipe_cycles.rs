//! The limit-cycle branch in β of the vessel–valve–pipe system born at its first delayed Hopf
//! point (Fig 10), by collocation of the DDAE (Eqs 34–37) or of the S-model (Eqs 40–43): the
//! JSON of `prv pipe-cycles`.

use crate::errors::{json_text, Failure};
use crate::watch::run_watched;
use prv_analysis::pipe::PipeCase;
use prv_analysis::pipe_cycles::{pipe_cycles, PipeCycleOptions};
use pyo3::prelude::*;

/// The β range and the discretisation of a pipe cycle branch: (beta_min, beta_max, NTST, NCOL,
/// max_steps).
pub type PipeCycleMesh = (f64, f64, usize, usize, usize);

/// The cycle branch for the case (q, ζ, φ, δ) at delay τ (with `stiffness` S the S-model) from
/// the first Hopf point in [beta_min, beta_max], with Floquet multipliers, folds and grazing: the
/// JSON of `prv pipe-cycles --format json`. Runs without the GIL (Ctrl-C raises
/// `KeyboardInterrupt` when the branch ends).
#[pyfunction]
#[pyo3(signature = (case, tau, stiffness, mesh))]
pub fn pipe_cycles_json(
    py: Python<'_>,
    case: (f64, f64, f64, f64),
    tau: f64,
    stiffness: Option<f64>,
    mesh: PipeCycleMesh,
) -> PyResult<String> {
    let (q, zeta, phi, delta) = case;
    let case = PipeCase {
        q,
        zeta,
        phi,
        delta,
    };
    let o = PipeCycleOptions {
        tau,
        stiffness,
        beta_min: mesh.0,
        beta_max: mesh.1,
        ntst: mesh.2,
        ncol: mesh.3,
        max_steps: mesh.4,
        ..PipeCycleOptions::default()
    };
    let report = run_watched(py, None, |_| pipe_cycles(&case, &o))?;
    json_text(&report.map_err(Failure::from)?)
}
