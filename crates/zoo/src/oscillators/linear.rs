//! Linear ODEs (and ones with a constant-speed clock) with exact solutions.

use prv_model::{Parameterised, VectorField};

/// x'' = −ω² x as (x, v); exact: x = cos ωt, v = −ω sin ωt from (1, 0).
#[derive(Debug, Clone, Copy)]
pub struct HarmonicOscillator;
impl HarmonicOscillator {
    /// The exact solution from (1, 0): `(cos ωt, −ω sin ωt)`.
    pub fn exact(omega: f64, t: f64) -> [f64; 2] {
        [(omega * t).cos(), -omega * (omega * t).sin()]
    }
}
impl Parameterised for HarmonicOscillator {
    fn parameter_names(&self) -> &[&'static str] {
        &["omega"]
    }
}
impl VectorField for HarmonicOscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, x: &[f64], p: &[f64], dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = -p[0] * p[0] * x[0];
    }
}

/// x1' = −x1/2 + x2, x2' = −2 x2 (upper triangular linear system).
#[derive(Debug, Clone, Copy)]
pub struct TriangularLinear;
impl Parameterised for TriangularLinear {
    fn parameter_names(&self) -> &[&'static str] {
        &[]
    }
}
impl VectorField for TriangularLinear {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, x: &[f64], _p: &[f64], dx: &mut [f64]) {
        dx[0] = -0.5 * x[0] + x[1];
        dx[1] = -2.0 * x[1];
    }
}

impl TriangularLinear {
    /// The exact solution from `x0` at time `t`: `x2 = x2(0) e^{−2t}`,
    /// `x1 = (x1(0) + c) e^{−t/2} − c e^{−2t}` with `c = x2(0)/1.5`.
    pub fn exact(t: f64, x0: [f64; 2]) -> [f64; 2] {
        let c = x0[1] / 1.5;
        [
            (x0[0] + c) * (-0.5 * t).exp() - c * (-2.0 * t).exp(),
            x0[1] * (-2.0 * t).exp(),
        ]
    }
}

/// (s, y) with s' = 1, y' = 2(s − 1): y(t) = (t − 1)² + y(0) − 1 (a parabola with a shallow dip).
#[derive(Debug, Clone, Copy)]
pub struct Parabola;
impl Parabola {
    /// The exact solution from `(0, y0)`: `(t, (t − 1)² + y0 − 1)`.
    pub fn exact(t: f64, y0: f64) -> [f64; 2] {
        [t, (t - 1.0).powi(2) + y0 - 1.0]
    }
}
impl Parameterised for Parabola {
    fn parameter_names(&self) -> &[&'static str] {
        &[]
    }
}
impl VectorField for Parabola {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, x: &[f64], _p: &[f64], dx: &mut [f64]) {
        dx[0] = 1.0;
        dx[1] = 2.0 * (x[0] - 1.0);
    }
}

/// Prothero–Robinson: x = (s, y), s' = 1, y' = −λ (y − cos s) − sin s, parameter `[lambda]`;
/// exact y = cos t from (0, 1), stiff for large λ (Prothero & Robinson 1974).
#[derive(Debug, Clone, Copy)]
pub struct ProtheroRobinson;
impl Parameterised for ProtheroRobinson {
    fn parameter_names(&self) -> &[&'static str] {
        &["lambda"]
    }
}
impl VectorField for ProtheroRobinson {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, x: &[f64], p: &[f64], dx: &mut [f64]) {
        dx[0] = 1.0;
        dx[1] = -p[0] * (x[1] - x[0].cos()) - x[0].sin();
    }
}
