//! Codimension-one normal forms of equilibria: the fold, the transcritical point and a neutral
//! saddle.

use prv_model::{Parameterised, VectorField};

/// `x' = α − x²`: folds at α = 0.
#[derive(Debug, Clone, Copy)]
pub struct FoldNormalForm;

impl FoldNormalForm {
    /// The equilibria at α ≥ 0, `x = ±√α` (stable, unstable: eigenvalue `−2x`).
    pub fn equilibria(alpha: f64) -> [f64; 2] {
        [alpha.sqrt(), -alpha.sqrt()]
    }
}

impl Parameterised for FoldNormalForm {
    fn parameter_names(&self) -> &[&'static str] {
        &["alpha"]
    }
}

impl VectorField for FoldNormalForm {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, x: &[f64], p: &[f64], dx: &mut [f64]) {
        dx[0] = p[0] - x[0] * x[0];
    }
}

/// `x' = αx − x²`, `y' = −y`: a transcritical branch point at (0, 0), α = 0.
#[derive(Debug, Clone, Copy)]
pub struct Transcritical;

impl Transcritical {
    /// The two branches of equilibria `x = 0` and `x = α` (exchanging stability at α = 0).
    pub fn equilibria(alpha: f64) -> [[f64; 2]; 2] {
        [[0.0, 0.0], [alpha, 0.0]]
    }
}

impl Parameterised for Transcritical {
    fn parameter_names(&self) -> &[&'static str] {
        &["alpha"]
    }
}

impl VectorField for Transcritical {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, x: &[f64], p: &[f64], dx: &mut [f64]) {
        dx[0] = p[0] * x[0] - x[0] * x[0];
        dx[1] = -x[1];
    }
}

/// `ẋ = (α + 1)x`, `ẏ = (α − 1)y`: a neutral saddle (λ₁ + λ₂ = 0 with real λ) at α = 0.
#[derive(Debug, Clone, Copy)]
pub struct NeutralSaddle;

impl Parameterised for NeutralSaddle {
    fn parameter_names(&self) -> &[&'static str] {
        &["alpha"]
    }
}

impl VectorField for NeutralSaddle {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, x: &[f64], p: &[f64], dx: &mut [f64]) {
        dx[0] = (p[0] + 1.0) * x[0];
        dx[1] = (p[0] - 1.0) * x[1];
    }
}
