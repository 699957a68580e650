//! The Van der Pol oscillator.

use prv_model::{Parameterised, VectorField};

/// Van der Pol `x'' − μ(1 − x²)x' + x = 0`, parameter `[mu]`.
#[derive(Debug, Clone, Copy)]
pub struct VanDerPol;

impl Parameterised for VanDerPol {
    fn parameter_names(&self) -> &[&'static str] {
        &["mu"]
    }
}

impl VectorField for VanDerPol {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, x: &[f64], p: &[f64], dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = p[0] * (1.0 - x[0] * x[0]) * x[1] - x[0];
    }
    fn jacobian(&self, x: &[f64], p: &[f64], j: &mut [f64]) {
        j[0] = 0.0;
        j[1] = 1.0;
        j[2] = -2.0 * p[0] * x[0] * x[1] - 1.0;
        j[3] = p[0] * (1.0 - x[0] * x[0]);
    }
}

impl VanDerPol {
    /// The Hopf point of the origin: μ = 0 with ω = 1 (eigenvalues `μ/2 ± i√(1 − μ²/4)`).
    pub const HOPF_MU: f64 = 0.0;

    /// The period of the relaxation oscillation at μ = 5, 11.6123 (Grasman, *Asymptotic
    /// methods for relaxation oscillations and applications*, 1987).
    pub const PERIOD_AT_MU_5: f64 = 11.6123;

    /// The period for small μ, `2π(1 + μ²/16)` to second order (Lindstedt–Poincaré).
    pub fn period_small_mu(mu: f64) -> f64 {
        2.0 * std::f64::consts::PI * (1.0 + mu * mu / 16.0)
    }
}
