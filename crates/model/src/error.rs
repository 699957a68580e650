//! The typed errors of `prv-model`.

use thiserror::Error;

/// Everything that can go wrong when building a model or evaluating a closed form.
///
/// Every variant names the offending field or parameter, so a command-line front end can print one
/// line that tells the user what to fix.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ModelError {
    /// A parameter is outside its admissible range (non-positive mass, negative flow rate, …).
    #[error("invalid value for `{name}`: {value} ({requirement})")]
    InvalidParameter {
        /// The parameter or configuration field.
        name: String,
        /// The value that was given.
        value: f64,
        /// What the value must satisfy, in words.
        requirement: String,
    },
    /// A parameter name that the model does not have.
    #[error("unknown parameter `{name}`; this model has: {known}")]
    UnknownParameter {
        /// The requested name.
        name: String,
        /// The model's parameter names, comma separated.
        known: String,
    },
    /// A parameter vector of the wrong length.
    #[error("parameter vector has length {got}, the model expects {expected}")]
    ParameterLength {
        /// Expected length.
        expected: usize,
        /// Given length.
        got: usize,
    },
    /// The configuration file could not be read or parsed.
    #[error("configuration: {0}")]
    Config(String),
    /// A closed form has no solution at these parameters (e.g. no real critical frequency).
    #[error("{quantity} does not exist at these parameters: {reason}")]
    NoSolution {
        /// The quantity asked for.
        quantity: &'static str,
        /// Why it does not exist.
        reason: String,
    },
}

/// Checks that `value` is finite and strictly positive.
pub fn require_positive(name: &str, value: f64) -> Result<f64, ModelError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ModelError::InvalidParameter {
            name: name.to_string(),
            value,
            requirement: "must be finite and > 0".to_string(),
        })
    }
}

/// Checks that `value` is finite and non-negative.
pub fn require_non_negative(name: &str, value: f64) -> Result<f64, ModelError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(ModelError::InvalidParameter {
            name: name.to_string(),
            value,
            requirement: "must be finite and >= 0".to_string(),
        })
    }
}

/// Checks that `value` is finite.
pub fn require_finite(name: &str, value: f64) -> Result<f64, ModelError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ModelError::InvalidParameter {
            name: name.to_string(),
            value,
            requirement: "must be finite".to_string(),
        })
    }
}
