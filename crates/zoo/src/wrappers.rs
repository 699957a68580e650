//! Wrappers that change what a model exposes, not what it computes.

use prv_model::{Parameterised, VectorField};

/// A wrapper that hides every analytic derivative: all come from the finite-difference defaults.
#[derive(Debug, Clone, Copy)]
pub struct FdOnly<M>(pub M);

impl<M: Parameterised> Parameterised for FdOnly<M> {
    fn parameter_names(&self) -> &[&'static str] {
        self.0.parameter_names()
    }
}

impl<M: VectorField> VectorField for FdOnly<M> {
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn rhs(&self, x: &[f64], p: &[f64], dx: &mut [f64]) {
        self.0.rhs(x, p, dx)
    }
}
