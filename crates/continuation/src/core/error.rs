//! The typed errors of `prv-continuation`.

use thiserror::Error;

/// Everything that can go wrong in a continuation or a normal-form computation.
///
/// Variants carry the numbers that explain the failure, so that a caller (or a command-line front
/// end) can say what happened in one line.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ContinuationError {
    /// A matrix that must be invertible is singular to working precision: the ratio of its
    /// smallest to its largest LU pivot is below the threshold.
    #[error("singular {what} matrix ({size}×{size}): pivot ratio {pivot_ratio:e}")]
    SingularMatrix {
        /// Which matrix (e.g. "bordered Jacobian", "A − iωI").
        what: &'static str,
        /// Its dimension.
        size: usize,
        /// min |u_ii| / max |u_ii| of the LU factor U.
        pivot_ratio: f64,
    },
    /// Newton's method did not converge.
    #[error("Newton's method failed after {iterations} iterations: residual {residual:e}, last step {step:e}")]
    NewtonFailed {
        /// Iterations performed.
        iterations: usize,
        /// ‖F‖∞ at the last iterate.
        residual: f64,
        /// ‖Δu‖∞ of the last Newton step.
        step: f64,
    },
    /// The step length fell below `ds_min` after repeated rejections.
    #[error("step length {ds:e} fell below ds_min = {ds_min:e} at parameter {parameter}")]
    StepSizeTooSmall {
        /// The step length that was rejected last.
        ds: f64,
        /// The minimum allowed.
        ds_min: f64,
        /// The value of the (first) continuation parameter at the last accepted point.
        parameter: f64,
    },
    /// A test function changed sign but its zero could not be located.
    #[error("could not locate a zero of the {kind} test function between s = 0 and s = {ds:e} (|ψ| = {residual:e})")]
    LocationFailed {
        /// Which test function.
        kind: &'static str,
        /// The arclength interval searched.
        ds: f64,
        /// The smallest |ψ| reached.
        residual: f64,
    },
    /// The eigenvalue decomposition did not converge.
    #[error("the eigenvalue decomposition of a {size}×{size} matrix did not converge")]
    EigenFailed {
        /// The matrix dimension.
        size: usize,
    },
    /// A computed quantity is not finite (NaN or infinite residual, derivative or test function).
    #[error("non-finite {quantity} at u = {at:?}")]
    NonFinite {
        /// What was not finite.
        quantity: &'static str,
        /// Where (the unknowns, possibly truncated).
        at: Vec<f64>,
    },
    /// The point is not a Hopf point: no pair of eigenvalues ±iω with ω > 0 near the imaginary axis.
    #[error("no eigenvalue pair ±iω near the imaginary axis (closest: {re:e} ± {im:e}i)")]
    NotHopf {
        /// Real part of the closest eigenvalue.
        re: f64,
        /// Imaginary part of the closest eigenvalue.
        im: f64,
    },
    /// A special point that a computation starts from was not found on a branch (e.g. no Hopf
    /// point between two parameter values).
    #[error("no {kind} point on the branch for {parameter} in [{from}, {to}]")]
    NoSpecialPoint {
        /// What was looked for ("Hopf", "fold", …).
        kind: &'static str,
        /// The parameter name.
        parameter: String,
        /// Lower end of the range searched.
        from: f64,
        /// Upper end.
        to: f64,
    },
    /// Invalid input (dimensions, settings, parameter names).
    #[error("invalid input: {0}")]
    InvalidInput(String),
    /// An error of the model layer (unknown parameter name, wrong parameter length).
    #[error(transparent)]
    Model(#[from] prv_model::ModelError),
    /// A time integration failed (the integrated Floquet check of a delayed cycle).
    #[error(transparent)]
    Integrate(#[from] prv_integrate::IntegrateError),
}
