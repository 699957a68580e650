//! The subcommands: each parses its arguments, calls the library and returns the rendered output.

pub mod chart;
pub mod convert;
pub mod equilibrium;
pub mod pipe_chart;
pub mod pipe_hopf;
pub mod stability;

use crate::error::CliError;
use crate::output::Format;
use prv_model::PhysicalValve;
use std::path::{Path, PathBuf};

/// Options shared by all subcommands.
pub struct Context {
    /// Output format.
    pub format: Format,
    /// `--delta`, if given.
    pub delta: Option<f64>,
}

impl Context {
    /// δ: `--delta` if given, else the valve's, else 3 (the paper's case).
    pub fn delta(&self, valve: Option<&PhysicalValve>) -> Result<f64, CliError> {
        match (self.delta, valve) {
            (Some(d), _) => Ok(prv_model::error::require_positive("delta", d)?),
            (None, Some(v)) => Ok(v.dimensionless()?.delta),
            (None, None) => Ok(3.0),
        }
    }
}

/// Loads `--config`, or the built-in default valve when absent.
pub fn load_valve(config: Option<&Path>) -> Result<PhysicalValve, CliError> {
    match config {
        Some(p) => Ok(PhysicalValve::from_file(p)?),
        None => Ok(PhysicalValve::example()),
    }
}

/// Creates the output folder.
pub fn ensure_dir(dir: &Path) -> Result<(), CliError> {
    std::fs::create_dir_all(dir).map_err(|e| CliError::io(dir, e))
}

/// `dir/name.ext`.
pub fn file(dir: &Path, name: &str, ext: &str) -> PathBuf {
    dir.join(format!("{name}.{ext}"))
}
