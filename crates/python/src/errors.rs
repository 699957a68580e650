//! The Rust typed errors as Python exceptions: a bad argument is a `ValueError` whose message
//! names it (the library's errors name the parameter or option), a computation that fails is a
//! `RuntimeError`, and a stop asked for by Ctrl-C is a `KeyboardInterrupt`.

use prv_analysis::AnalysisError;
use prv_continuation::ContinuationError;
use prv_model::ModelError;
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyValueError};
use pyo3::PyErr;

/// A failure of one of the prv crates, on its way to Python.
#[derive(Debug)]
pub enum Failure {
    /// From prv-model: parameters and valve files.
    Model(ModelError),
    /// From prv-analysis.
    Analysis(AnalysisError),
    /// From prv-continuation.
    Continuation(ContinuationError),
}

impl From<ModelError> for Failure {
    fn from(e: ModelError) -> Self {
        Failure::Model(e)
    }
}

impl From<AnalysisError> for Failure {
    fn from(e: AnalysisError) -> Self {
        Failure::Analysis(e)
    }
}

impl From<ContinuationError> for Failure {
    fn from(e: ContinuationError) -> Self {
        Failure::Continuation(e)
    }
}

/// Whether a model error is about the caller's input (a parameter, a valve file) rather than a
/// closed form without solution.
fn model_input(e: &ModelError) -> bool {
    !matches!(e, ModelError::NoSolution { .. })
}

impl From<Failure> for PyErr {
    fn from(f: Failure) -> PyErr {
        let message = match &f {
            Failure::Model(e) => e.to_string(),
            Failure::Analysis(e) => e.to_string(),
            Failure::Continuation(e) => e.to_string(),
        };
        let bad_input = match &f {
            Failure::Model(e) => model_input(e),
            Failure::Analysis(AnalysisError::Interrupted) => {
                return PyKeyboardInterrupt::new_err(message)
            }
            Failure::Analysis(AnalysisError::Model(e)) => model_input(e),
            Failure::Analysis(e) => matches!(
                e,
                AnalysisError::InvalidRange { .. } | AnalysisError::InvalidOption { .. }
            ),
            Failure::Continuation(ContinuationError::Model(e)) => model_input(e),
            Failure::Continuation(e) => matches!(e, ContinuationError::InvalidInput(_)),
        };
        if bad_input {
            PyValueError::new_err(message)
        } else {
            PyRuntimeError::new_err(message)
        }
    }
}

/// `value` as JSON text (serde_json: the CLI's `--format json` numbers, to the last bit).
pub fn json_text(value: &impl serde::Serialize) -> Result<String, PyErr> {
    serde_json::to_string(value).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}
