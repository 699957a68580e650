//! Closed forms of the vessel–valve system: the parameter point, the equilibrium (Eq 15) and its
//! linear stability (Eqs 17–20). Each returns the JSON of the matching CLI command.

use crate::errors::{json_text, Failure};
use prv_model::closed_form::vessel_valve::{equilibrium, linear_stability};
use prv_model::valve::point::ValveValues;
use prv_model::ValvePoint;
use pyo3::prelude::*;
use serde_json::json;

/// The validated point (ζ, δ, β, q); an invalid field is a `ValueError` naming it.
pub fn valve_point(zeta: f64, delta: f64, beta: f64, q: f64) -> Result<ValvePoint, Failure> {
    Ok(ValvePoint::new(ValveValues {
        zeta,
        delta,
        beta,
        q,
    })?)
}

/// Validates a parameter point (ζ ≥ 0, δ > 0, β > 0, q > 0) and returns it as JSON.
#[pyfunction]
pub fn check_valve_point(zeta: f64, delta: f64, beta: f64, q: f64) -> PyResult<String> {
    let p = valve_point(zeta, delta, beta, q)?;
    json_text(&json!({"zeta": p.zeta(), "delta": p.delta(), "beta": p.beta(), "q": p.q()}))
}

/// The open-valve equilibrium (Eq 15) at flow rate `q` and set pressure `delta`: the JSON of
/// `prv equilibrium` (`y1`, `y2`, `y3`).
#[pyfunction]
pub fn equilibrium_json(q: f64, delta: f64) -> PyResult<String> {
    // the equilibrium depends on q and δ only: ζ and β of the point are not used
    let point = valve_point(0.0, delta, 1.0, q)?;
    let e = equilibrium(&point).map_err(Failure::from)?;
    json_text(&json!({"y1": e.y1, "y2": e.y2, "y3": e.y3}))
}

/// Linear stability of the equilibrium (Eqs 17–20): the JSON of `prv stability`.
#[pyfunction]
pub fn stability_json(q: f64, beta: f64, zeta: f64, delta: f64) -> PyResult<String> {
    let s = linear_stability(&valve_point(zeta, delta, beta, q)?).map_err(Failure::from)?;
    let eigenvalues: Vec<_> = s
        .eigenvalues
        .iter()
        .map(|l| json!({"re": l.re, "im": l.im}))
        .collect();
    json_text(&json!({
        "eigenvalues": eigenvalues,
        "h2": s.h2,
        "zeta_min": s.zeta_min,
        "omega": s.omega,
        "stable": s.stable,
    }))
}
