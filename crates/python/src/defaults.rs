//! The library's option defaults that the Python signatures repeat (a test checks they agree).

use crate::errors::json_text;
use prv_analysis::bistability::BistabilityOptions;
use prv_analysis::cycles::CyclesOptions;
use prv_analysis::impacting::ImpactingOptions;
use prv_analysis::pipe_cycles::PipeCycleOptions;
use prv_analysis::{SteadyOptions, SweepOptions};
use prv_model::SeatContact;
use pyo3::prelude::*;
use serde_json::json;

/// The defaults: `cycles` ([`CyclesOptions::default`]), `bistability`
/// ([`BistabilityOptions::default`]), the map's run time ([`SteadyOptions::emergency_map`]),
/// `impact_cycles` ([`ImpactingOptions::default`], [`SeatContact::default`]) and `pipe_cycles`
/// ([`PipeCycleOptions::default`]) and `verdict` (the defaults of `prv verdict`: the run time
/// and integrator budget of [`SteadyOptions::default`], the step of [`SweepOptions::default`]),
/// as JSON.
#[pyfunction]
pub fn defaults_json() -> PyResult<String> {
    let c = CyclesOptions::default();
    let b = BistabilityOptions::default();
    let i = ImpactingOptions::default();
    let seat = SeatContact::default();
    let p = PipeCycleOptions::default();
    json_text(&json!({
        "cycles": {"q_min": c.q_min, "q_max": c.q_max, "ntst": c.ntst, "ncol": c.ncol},
        "bistability": {"q_min": b.q_min, "q_max": b.q_max},
        "safety_map": {"t_run": SteadyOptions::emergency_map().t_run},
        "simulate": {"t_run": SteadyOptions::default().t_run},
        "impact_cycles": {"q_start": i.q_start, "q_min": i.q_range.0, "q_max": i.q_range.1,
            "max_events": i.max_events, "restitution": seat.restitution,
            "stick_velocity": seat.stick_velocity},
        "verdict": {"t_run": SteadyOptions::default().t_run, "dq": SweepOptions::default().dq,
            "max_steps": SteadyOptions::default().max_steps},
        "pipe_cycles": {"tau": p.tau, "beta_min": p.beta_min, "beta_max": p.beta_max,
            "ntst": p.ntst, "ncol": p.ncol, "max_steps": p.max_steps},
    }))
}
