//! A physical valve in SI units (TOML) converted to the dimensionless parameters and reference
//! scales (Eqs 1, 2, 9, 10, 14, 38): the JSON of `prv convert`.

use crate::errors::{json_text, Failure};
use prv_analysis::glossary::definitions;
use prv_model::PhysicalValve;
use pyo3::prelude::*;
use serde_json::json;

/// The TOML text of the built-in valve (the CLI's default when no `--config` is given).
#[pyfunction]
pub fn example_valve_toml() -> String {
    PhysicalValve::example().to_toml_string()
}

/// The valve described by `toml` (SI units) converted: the JSON of `prv convert`
/// (`dimensionless`, `scales`, `valve`). A bad file is a `ValueError` naming the field.
#[pyfunction]
pub fn convert_json(toml: &str) -> PyResult<String> {
    let valve = PhysicalValve::from_toml_str(toml).map_err(Failure::from)?;
    let d = valve.dimensionless().map_err(Failure::from)?;
    let s = valve.scales().map_err(Failure::from)?;
    // what each dimensionless number means, as `prv convert` prints it
    let meaning: serde_json::Map<String, serde_json::Value> = definitions(&d)
        .iter()
        .map(|x| {
            (
                x.key.to_string(),
                json!(format!("{}: {}", x.name, x.meaning)),
            )
        })
        .collect();
    json_text(&json!({
        "dimensionless": {"zeta": d.zeta, "delta": d.delta, "beta": d.beta, "q": d.q, "tau": d.tau, "phi": d.phi},
        "meaning": meaning,
        "scales": {
            "omega_n_rad_per_s": s.omega_n,
            "natural_frequency_hz": s.frequency_hz(1.0),
            "z_ref_m": s.z_ref,
            "v_ref_m_per_s": s.v_ref,
            "p_ref_pa": s.p_ref,
            "q_ref_m3_per_s": s.q_ref,
        },
        "valve": {
            "set_pressure_pa": valve.set_pressure(),
            "precompression_m": valve.precompression(),
            "restitution": valve.restitution,
        },
    }))
}
