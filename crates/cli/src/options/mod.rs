//! The documented range of every option, checked when the command line is parsed: before any
//! work and before any file is written, with the flag's own name in the one-line message
//! (`--t-end must be > 0, got 0`, exit code 2).
//!
//! | quantity                                   | range                                 |
//! |--------------------------------------------|---------------------------------------|
//! | ζ (`--zeta`, `--zeta-min`, `--levels`, …)  | 0 or [`MIN_PARAMETER`] ≤ ζ ≤ [`MAX_PARAMETER`] |
//! | δ, β, q, φ, S (`--delta`, `--beta`, …)     | [`MIN_PARAMETER`] ≤ x ≤ [`MAX_PARAMETER`] |
//! | τ (`--tau`)                                | 0 or [`MIN_PARAMETER`] ≤ τ ≤ [`MAX_PARAMETER`] |
//! | times (`--t-run`, `--t-end`)               | 0 < T ≤ [`MAX_TIME`]                  |
//! | `--dq`                                     | [`MIN_DQ`] ≤ Δq ≤ [`MAX_PARAMETER`]   |
//! | `--restitution`                            | 0 ≤ e ≤ 1                             |
//! | `--max-seconds`                            | 0 ≤ s ≤ 10⁹                           |
//! | grids `A:B:N`                              | the quantity's range, 2 ≤ N ≤ [`MAX_AXIS_POINTS`] |
//! | counts (`--nodes`, `--ntst`, …)            | the bounds of their parser, e.g. [`NODES`] |
//!
//! A valve file (`--config`) is checked when it is loaded ([`check_valve`]): the message names
//! the file and the TOML fields of the value out of range. Checks between two options
//! (`--q-min` below `--q-max`, a start inside its range) are in [`order`] and [`within`], called
//! by each command's `validate`.

mod config;
mod grids;
mod values;

pub use config::check_valve;
pub use grids::{AxisText, ListText, NumberOrAxisText, WindowText};
pub use values::{shown, Count, Real};

use crate::error::CliError;

/// The largest dimensionless parameter accepted (ζ, δ, β, q, τ, φ, S): far beyond the paper's
/// ranges (q ≤ 20, β ≤ 500, ζ ≤ 1) and far below where the closed forms lose their digits (the
/// eigenvalues of Eq 18 spread over 30 orders of magnitude at q = 10⁵⁰).
pub const MAX_PARAMETER: f64 = 1e6;
/// The smallest size of a dimensionless parameter other than 0: the parameters go into file
/// names (`sweep_zeta_0.39_beta_6.csv`), where `1e-300` would be 300 digits.
pub const MIN_PARAMETER: f64 = 1e-6;
/// The longest simulation time accepted (dimensionless; the paper's runs are 1000).
pub const MAX_TIME: f64 = 1e6;
/// The smallest flow-rate step of a sweep or a verdict (the paper's is 0.2).
pub const MIN_DQ: f64 = 1e-4;
/// The most points of one grid axis (a 2000 × 2000 chart is 4 million points).
pub const MAX_AXIS_POINTS: usize = 2000;
/// The most steps of a sweep in one direction.
pub const MAX_SWEEP_STEPS: f64 = 10_000.0;

/// ζ: 0 or [`MIN_PARAMETER`] ≤ ζ ≤ [`MAX_PARAMETER`].
pub const ZETA: Real = Real::at_least(0.0, MAX_PARAMETER).with_smallest(MIN_PARAMETER);
/// δ, β, q, φ and the S-model's stiffness: [`MIN_PARAMETER`] ≤ x ≤ [`MAX_PARAMETER`].
pub const POSITIVE: Real = Real::above(0.0, MAX_PARAMETER).with_smallest(MIN_PARAMETER);
/// The pipe delay τ of the pipe model (Eq 36, a delay must be > 0):
/// [`MIN_PARAMETER`] ≤ τ ≤ [`MAX_PARAMETER`].
pub const DELAY: Real = Real::above(0.0, MAX_PARAMETER).with_smallest(MIN_PARAMETER);
/// A delay of a boundary list, where τ = 0 stands for the vessel–valve system without a pipe:
/// 0 or [`MIN_PARAMETER`] ≤ τ ≤ [`MAX_PARAMETER`].
pub const DELAY_OR_NONE: Real = Real::at_least(0.0, MAX_PARAMETER).with_smallest(MIN_PARAMETER);
/// A simulation time: 0 < T ≤ [`MAX_TIME`].
pub const TIME: Real = Real::above(0.0, MAX_TIME);
/// A flow-rate step: [`MIN_DQ`] ≤ Δq ≤ [`MAX_PARAMETER`].
pub const DQ: Real = Real::at_least(MIN_DQ, MAX_PARAMETER);
/// A coefficient of restitution or another fraction: 0 ≤ e ≤ 1.
pub const FRACTION: Real = Real::at_least(0.0, 1.0);
/// A non-negative quantity (a velocity threshold): 0 ≤ x ≤ [`MAX_PARAMETER`].
pub const NON_NEGATIVE: Real = Real::at_least(0.0, MAX_PARAMETER);
/// A wall-clock budget in seconds: 0 ≤ s ≤ 10⁹.
pub const SECONDS: Real = Real::at_least(0.0, 1e9);

/// Pseudospectral nodes of the delay spectra: 4 ≤ n ≤ 400 (the generator is a dense matrix of
/// about 3n rows; 400 nodes is 23 MB).
pub const NODES: Count = Count::new(4, 400);
/// Newton iterations of a root refinement: 1 ≤ n ≤ 1000.
pub const NEWTON_ITERATIONS: Count = Count::new(1, 1000);
/// Collocation mesh intervals: 4 ≤ ntst ≤ 1000 (fewer cannot resolve the valve's orbit: the
/// reduced collocation system is singular or the branch stops after its first steps).
pub const MESH_INTERVALS: Count = Count::new(4, 1000);
/// Collocation points per interval: 2 ≤ ncol ≤ 7 (the Gauss tables available).
pub const COLLOCATION_POINTS: Count = Count::new(2, 7);
/// Continuation steps: 1 ≤ n ≤ 100 000.
pub const CONTINUATION_STEPS: Count = Count::new(1, 100_000);
/// Integrator steps of one simulation: 1 ≤ n ≤ 10⁹.
pub const INTEGRATOR_STEPS: Count = Count::new(1, 1_000_000_000);
/// Samples of a time series: 2 ≤ n ≤ 1 000 000.
pub const SAMPLES: Count = Count::new(2, 1_000_000);
/// Rounds of period-doubling branch switching: 0 ≤ n ≤ 6.
pub const DOUBLINGS: Count = Count::new(0, 6);
/// Events per period of an impacting orbit: 1 ≤ n ≤ 100.
pub const EVENTS: Count = Count::new(1, 100);
/// Continuation steps between two full spectra: 1 ≤ n ≤ 1000.
pub const SPECTRUM_EVERY: Count = Count::new(1, 1000);
/// Points per axis of the report's emergency-opening map: 2 ≤ n ≤ 200.
pub const MAP_POINTS: Count = Count::new(2, 200);

/// `low_flag` must be below `high_flag`.
pub fn order(low_flag: &str, low: f64, high_flag: &str, high: f64) -> Result<(), CliError> {
    if low < high {
        Ok(())
    } else {
        Err(CliError::Option(format!(
            "{low_flag} must be below {high_flag}, got {} and {}",
            shown(low),
            shown(high)
        )))
    }
}

/// `flag` must lie in `[low, high]`, the range given by `range_flags`.
pub fn within(
    flag: &str,
    value: f64,
    range_flags: &str,
    low: f64,
    high: f64,
) -> Result<(), CliError> {
    if (low..=high).contains(&value) {
        Ok(())
    } else {
        Err(CliError::Option(format!(
            "{flag} must lie in {range_flags} = [{}, {}], got {}",
            shown(low),
            shown(high),
            shown(value)
        )))
    }
}
