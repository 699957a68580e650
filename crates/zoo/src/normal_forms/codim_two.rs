//! Codimension-two points of equilibria: the Bogdanov–Takens and zero-Hopf normal forms.

use prv_model::{Parameterised, VectorField};

/// The Bogdanov–Takens normal form `ẋ = y`, `ẏ = β₁ + β₂x + x² − xy`: the Hopf curve is
/// β₁ = 0, β₂ < 0 (equilibrium at the origin, ω² = −β₂), ending at the BT point β = 0.
#[derive(Debug, Clone, Copy)]
pub struct BogdanovTakens;

impl BogdanovTakens {
    /// The Hopf frequency on the Hopf curve β₁ = 0, β₂ < 0: `ω = √(−β₂)`.
    pub fn hopf_frequency(beta2: f64) -> f64 {
        (-beta2).sqrt()
    }
}

impl Parameterised for BogdanovTakens {
    fn parameter_names(&self) -> &[&'static str] {
        &["beta1", "beta2"]
    }
}

impl VectorField for BogdanovTakens {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, x: &[f64], p: &[f64], dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = p[0] + p[1] * x[0] + x[0] * x[0] - x[0] * x[1];
    }
}

/// A zero-Hopf point: `ẋ = β₁x − y + xz`, `ẏ = x + β₁y + yz`, `ż = β₂ + z²`. Equilibria
/// `(0, 0, z*)` with `z*² = −β₂`; Hopf where β₁ = −z*, i.e. on the parabola β₂ = −β₁², with
/// ω = 1 and the third eigenvalue 2z*: zero-Hopf at β = (0, 0).
#[derive(Debug, Clone, Copy)]
pub struct ZeroHopf;

impl ZeroHopf {
    /// β₂ on the Hopf curve at β₁: `β₂ = −β₁²` (with ω = 1).
    pub fn hopf_beta2(beta1: f64) -> f64 {
        -beta1 * beta1
    }
}

impl Parameterised for ZeroHopf {
    fn parameter_names(&self) -> &[&'static str] {
        &["beta1", "beta2"]
    }
}

impl VectorField for ZeroHopf {
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&self, x: &[f64], p: &[f64], dx: &mut [f64]) {
        dx[0] = p[0] * x[0] - x[1] + x[0] * x[2];
        dx[1] = x[0] + p[0] * x[1] + x[1] * x[2];
        dx[2] = p[1] + x[2] * x[2];
    }
}
