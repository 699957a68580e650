//! Wright's equation `x' = −α x(t − 1)(1 + x(t))`: as a DDE with analytic derivatives, as a DDAE
//! with a delayed algebraic state, and as the DDE relaxing that algebraic state.

use prv_model::{DelayAlgebraicSystem, DelayVectorField, Delays, Parameterised};
use std::f64::consts::PI;

/// Wright's equation x' = −α x(t − 1)(1 + x(t)), parameter `p = [α]`.
#[derive(Debug, Clone, Copy)]
pub struct Wright;
impl Parameterised for Wright {
    fn parameter_names(&self) -> &[&'static str] {
        &["alpha"]
    }
}
impl Delays for Wright {
    fn n_delays(&self) -> usize {
        1
    }
    fn delays(&self, _p: &[f64], out: &mut [f64]) {
        out[0] = 1.0;
    }
}
impl DelayVectorField for Wright {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, x: &[f64], xd: &[f64], p: &[f64], dx: &mut [f64]) {
        dx[0] = -p[0] * xd[0] * (1.0 + x[0]);
    }
    fn second_derivative(
        &self,
        _x: &[f64],
        _xd: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
        out: &mut [f64],
    ) {
        out[0] = -p[0] * (u[0] * v[1] + u[1] * v[0]);
    }
    fn third_derivative(
        &self,
        _x: &[f64],
        _xd: &[f64],
        _p: &[f64],
        _directions: [&[f64]; 3],
        out: &mut [f64],
    ) {
        out[0] = 0.0;
    }
}

impl Wright {
    /// The Hopf point of x = 0: α = π/2 with ω = π/2.
    pub const HOPF_ALPHA: f64 = PI / 2.0;
    /// The Hopf frequency.
    pub const HOPF_OMEGA: f64 = PI / 2.0;

    /// The crossing speed Re dλ/dα at the Hopf point, from dλ/dα = −e^{−λ}/(1 − α e^{−λ}) at
    /// λ = iπ/2, α = π/2: `(π/2)/(1 + π²/4)`.
    pub fn crossing_speed() -> f64 {
        (PI / 2.0) / (1.0 + PI * PI / 4.0)
    }

    /// Kakutani & Markus (1958): at α = π/2 + ε the orbit is x ≈ √(40ε/(3π − 2)) cos(πt/2);
    /// returns amplitude²/ε, `40/(3π − 2)`.
    pub fn amplitude_squared_per_epsilon() -> f64 {
        40.0 / (3.0 * PI - 2.0)
    }
}

/// Wright's equation as a DDAE with a delayed algebraic state: `x' = −α z(t − 1)(1 + x)`,
/// `0 = z − x` (so z ≡ x), and its relaxation `z' = S (x − z)`. The DDAE must reproduce the
/// Kakutani–Markus amplitude, and the relaxed DDE's l1 must converge to it at first order in 1/S.
#[derive(Debug, Clone, Copy)]
pub struct WrightDdae;
impl Parameterised for WrightDdae {
    fn parameter_names(&self) -> &[&'static str] {
        &["alpha"]
    }
}
impl Delays for WrightDdae {
    fn n_delays(&self) -> usize {
        1
    }
    fn delays(&self, _p: &[f64], out: &mut [f64]) {
        out[0] = 1.0;
    }
}
impl DelayAlgebraicSystem for WrightDdae {
    fn dim_differential(&self) -> usize {
        1
    }
    fn dim_algebraic(&self) -> usize {
        1
    }
    fn differential(&self, w: &[f64], wd: &[f64], p: &[f64], dx: &mut [f64]) {
        dx[0] = -p[0] * wd[1] * (1.0 + w[0]);
    }
    fn algebraic(&self, w: &[f64], _wd: &[f64], _p: &[f64], res: &mut [f64]) {
        res[0] = w[1] - w[0];
    }
}
/// Wright's equation with its delayed state relaxed: `x' = −α z(t − 1)(1 + x)`,
/// `z' = S (x − z)`, a DDE tending to [`WrightDdae`] as S → ∞.
#[derive(Debug, Clone, Copy)]
pub struct WrightRelaxed {
    /// The relaxation rate S of z' = S (x − z).
    pub s: f64,
}
impl Parameterised for WrightRelaxed {
    fn parameter_names(&self) -> &[&'static str] {
        &["alpha"]
    }
}
impl Delays for WrightRelaxed {
    fn n_delays(&self) -> usize {
        1
    }
    fn delays(&self, _p: &[f64], out: &mut [f64]) {
        out[0] = 1.0;
    }
}
impl DelayVectorField for WrightRelaxed {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, x: &[f64], xd: &[f64], p: &[f64], dx: &mut [f64]) {
        dx[0] = -p[0] * xd[1] * (1.0 + x[0]);
        dx[1] = self.s * (x[0] - x[1]);
    }
}
