//! The library's option defaults that the Python signatures repeat (a test checks they agree).

use crate::errors::json_text;
use prv_analysis::bistability::BistabilityOptions;
use prv_analysis::cycles::CyclesOptions;
use prv_analysis::SteadyOptions;
use pyo3::prelude::*;
use serde_json::json;

/// The defaults: `cycles` ([`CyclesOptions::default`]), `bistability`
/// ([`BistabilityOptions::default`]) and the map's run time
/// ([`SteadyOptions::emergency_map`]), as JSON.
#[pyfunction]
pub fn defaults_json() -> PyResult<String> {
    let c = CyclesOptions::default();
    let b = BistabilityOptions::default();
    json_text(&json!({
        "cycles": {"q_min": c.q_min, "q_max": c.q_max, "ntst": c.ntst, "ncol": c.ncol},
        "bistability": {"q_min": b.q_min, "q_max": b.q_max},
        "safety_map": {"t_run": SteadyOptions::emergency_map().t_run},
        "simulate": {"t_run": SteadyOptions::default().t_run},
    }))
}
