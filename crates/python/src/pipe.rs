//! Hopf points in β of the vessel–valve–pipe DDAE (Eqs 34–37) or of the artificial-stiffness
//! DDE (Eqs 40–43), with their first Lyapunov coefficients: the JSON of `prv pipe-hopf`.

use crate::errors::{json_text, Failure};
use crate::watch::run_watched;
use prv_analysis::pipe::{pipe_hopf_points, PipeCase};
use prv_analysis::Axis;
use prv_continuation::delay::hopf::HopfOptions;
use prv_continuation::delay::roots::RootOptions;
use pyo3::prelude::*;
use serde_json::json;

/// The defaults of `pipe_hopf`: the spectrum's nodes and how often a whole spectrum is taken.
#[pyfunction]
pub fn pipe_hopf_defaults_json() -> PyResult<String> {
    json_text(&json!({
        "nodes": prv_analysis::pipe::PIPE_SPECTRUM_NODES,
        "spectrum_every": HopfOptions::default().spectrum_every,
    }))
}

/// The default β grid of `prv pipe-hopf` (`--beta 0.2:300:60`, geometric).
fn default_beta_grid() -> Result<Vec<f64>, Failure> {
    Ok(Axis::new("beta", 0.2, 300.0, 60, true)?.values())
}

/// The Hopf points in β over the grid `beta` (default: that of `prv pipe-hopf`) for the case
/// (q, ζ, φ, δ) at delay τ; with `stiffness` S the artificial-stiffness DDE. `spectrum` is
/// (nodes, spectrum_every). Runs without the GIL.
#[pyfunction]
#[pyo3(signature = (case, tau, beta, stiffness, spectrum))]
pub fn pipe_hopf_json(
    py: Python<'_>,
    case: (f64, f64, f64, f64),
    tau: f64,
    beta: Option<Vec<f64>>,
    stiffness: Option<f64>,
    spectrum: (usize, usize),
) -> PyResult<String> {
    let beta = match beta {
        Some(grid) => grid,
        None => default_beta_grid()?,
    };
    let (q, zeta, phi, delta) = case;
    let case = PipeCase {
        q,
        zeta,
        phi,
        delta,
    };
    let opts = HopfOptions {
        roots: RootOptions {
            nodes: spectrum.0,
            ..RootOptions::default()
        },
        spectrum_every: spectrum.1,
        ..HopfOptions::default()
    };
    let points = run_watched(py, None, |_| {
        pipe_hopf_points(&case, tau, stiffness, &beta, &opts)
    })?
    .map_err(Failure::from)?;
    json_text(&prv_analysis::json::pipe_hopf_json(&points))
}
