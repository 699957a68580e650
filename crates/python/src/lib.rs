//! The native part of the Python package `prv` (`prv._prv`): a thin layer over prv-model,
//! prv-analysis and prv-continuation with no numerics of its own. Each function validates its
//! arguments (a `ValueError` naming the one at fault), calls the library and returns the JSON of
//! the matching CLI command, which the Python part (`python/prv/`) turns into result objects
//! with numpy arrays. Long computations release the GIL and stop on Ctrl-C ([`watch`]).

mod bistability;
mod branches;
mod closed_forms;
mod defaults;
mod errors;
mod families;
mod maps;
mod pipe;
mod pipe_cycles;
mod simulate;
mod sweep;
mod valve;
mod verdict;
pub mod watch;

use pyo3::prelude::*;

/// The module `prv._prv`.
#[pymodule]
fn _prv(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(closed_forms::check_valve_point, m)?)?;
    m.add_function(wrap_pyfunction!(closed_forms::equilibrium_json, m)?)?;
    m.add_function(wrap_pyfunction!(closed_forms::stability_json, m)?)?;
    m.add_function(wrap_pyfunction!(branches::hopf_points_json, m)?)?;
    m.add_function(wrap_pyfunction!(branches::cycles_json, m)?)?;
    m.add_function(wrap_pyfunction!(families::bautin_points_json, m)?)?;
    m.add_function(wrap_pyfunction!(families::impact_cycles_json, m)?)?;
    m.add_function(wrap_pyfunction!(pipe_cycles::pipe_cycles_json, m)?)?;
    m.add_function(wrap_pyfunction!(bistability::bistability_json, m)?)?;
    m.add_function(wrap_pyfunction!(maps::safety_map_json, m)?)?;
    m.add_function(wrap_pyfunction!(maps::class_codes_json, m)?)?;
    m.add_function(wrap_pyfunction!(pipe::pipe_hopf_json, m)?)?;
    m.add_function(wrap_pyfunction!(pipe::pipe_hopf_defaults_json, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::simulate_json, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_json_text, m)?)?;
    m.add_function(wrap_pyfunction!(valve::example_valve_toml, m)?)?;
    m.add_function(wrap_pyfunction!(valve::convert_json, m)?)?;
    m.add_function(wrap_pyfunction!(defaults::defaults_json, m)?)?;
    m.add_function(wrap_pyfunction!(verdict::verdict_json_text, m)?)?;
    m.add_function(wrap_pyfunction!(verdict::frequencies_json_text, m)?)?;
    Ok(())
}
