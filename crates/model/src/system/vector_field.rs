//! The contract the engines are generic over: an ODE vector field `x' = f(x, p)`.
//!
//! A model implements [`VectorField::rhs`]; every derivative has a finite-difference default
//! (see [`crate::system::finite_difference`]) that a model overrides where it knows the analytic form.
//! Matrices are dense and row-major: `jac[i * n + j] = ∂f_i/∂x_j`.

use crate::error::ModelError;

/// Names of a model's parameters, in the order of its parameter vector.
pub trait Parameterised {
    /// Parameter names, in the order of the parameter vector `p`.
    fn parameter_names(&self) -> &[&'static str];

    /// Index of the parameter called `name`.
    fn parameter_index(&self, name: &str) -> Result<usize, ModelError> {
        let names = self.parameter_names();
        names
            .iter()
            .position(|n| *n == name)
            .ok_or_else(|| ModelError::UnknownParameter {
                name: name.to_string(),
                known: names.join(", "),
            })
    }

    /// Checks the length of a parameter vector.
    fn check_parameters(&self, p: &[f64]) -> Result<(), ModelError> {
        let expected = self.parameter_names().len();
        if p.len() == expected {
            Ok(())
        } else {
            Err(ModelError::ParameterLength {
                expected,
                got: p.len(),
            })
        }
    }
}

/// An autonomous ODE `x' = f(x, p)` with state dimension [`VectorField::dim`].
pub trait VectorField: Parameterised + Send + Sync {
    /// State dimension n.
    fn dim(&self) -> usize;

    /// Evaluates `dx = f(x, p)`.
    fn rhs(&self, x: &[f64], p: &[f64], dx: &mut [f64]);

    /// Jacobian `∂f/∂x` (n × n, row-major). Default: central differences.
    fn jacobian(&self, x: &[f64], p: &[f64], jac: &mut [f64]) {
        crate::system::finite_difference::jacobian(|y, out| self.rhs(y, p, out), x, jac);
    }

    /// Parameter Jacobian `∂f/∂p` (n × n_p, row-major). Default: central differences.
    fn param_jacobian(&self, x: &[f64], p: &[f64], jac: &mut [f64]) {
        let n = self.dim();
        let np = p.len();
        let mut t = vec![0.0; n * np];
        crate::system::finite_difference::jacobian(|q, out| self.rhs(x, q, out), p, &mut t);
        jac[..n * np].copy_from_slice(&t);
    }

    /// Second directional derivative `B(u, v)_i = Σ_jk ∂²f_i/∂x_j∂x_k u_j v_k`.
    /// Default: finite differences.
    fn second_derivative(&self, x: &[f64], p: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
        crate::system::finite_difference::second_derivative(|y, o| self.rhs(y, p, o), x, u, v, out);
    }

    /// Third directional derivative `C(u, v, w)_i = Σ_jkl ∂³f_i/∂x_j∂x_k∂x_l u_j v_k w_l`.
    /// Default: finite differences.
    fn third_derivative(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
        w: &[f64],
        out: &mut [f64],
    ) {
        crate::system::finite_difference::third_derivative(
            |y, o| self.rhs(y, p, o),
            x,
            u,
            v,
            w,
            out,
        );
    }
}
