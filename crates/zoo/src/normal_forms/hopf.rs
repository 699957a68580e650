//! Hopf points: the normal form with its circles of cycles, and a planar system with quadratic
//! and cubic terms whose first Lyapunov coefficient has the Guckenheimer–Holmes closed form.

use prv_model::{Parameterised, VectorField};

/// Hopf normal form `ż = (α + iω) z + (σ + i b) z|z|²` in Euclidean coordinates,
/// parameters `[alpha, omega, sigma, b]`. For σ = −1 the cycle is `|z|² = α`, period
/// `2π/(ω + bα)`, non-trivial multiplier `exp(−2αT)`; for σ = +1, `|z|² = −α`, `exp(2|α|T)`.
#[derive(Debug, Clone, Copy)]
pub struct HopfNormalFormField;

impl Parameterised for HopfNormalFormField {
    fn parameter_names(&self) -> &[&'static str] {
        &["alpha", "omega", "sigma", "b"]
    }
}

impl VectorField for HopfNormalFormField {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, x: &[f64], p: &[f64], dx: &mut [f64]) {
        let (a, w, s, b) = (p[0], p[1], p[2], p[3]);
        let r2 = x[0] * x[0] + x[1] * x[1];
        dx[0] = a * x[0] - w * x[1] + (s * x[0] - b * x[1]) * r2;
        dx[1] = w * x[0] + a * x[1] + (b * x[0] + s * x[1]) * r2;
    }
    fn jacobian(&self, x: &[f64], p: &[f64], j: &mut [f64]) {
        let (a, w, s, b) = (p[0], p[1], p[2], p[3]);
        let r2 = x[0] * x[0] + x[1] * x[1];
        let (u, v) = (s * x[0] - b * x[1], b * x[0] + s * x[1]);
        j[0] = a + s * r2 + 2.0 * x[0] * u;
        j[1] = -w - b * r2 + 2.0 * x[1] * u;
        j[2] = w + b * r2 + 2.0 * x[0] * v;
        j[3] = a + s * r2 + 2.0 * x[1] * v;
    }
}

impl HopfNormalFormField {
    /// `|z|²` of the cycle at `p`: `−α/σ` (σ = ±1; a cycle exists where it is positive).
    pub fn cycle_radius_squared(p: &[f64]) -> f64 {
        -p[0] / p[2]
    }

    /// The cycle's period `2π/(ω + b|z|²)`.
    pub fn cycle_period(p: &[f64]) -> f64 {
        2.0 * std::f64::consts::PI / (p[1] + p[3] * Self::cycle_radius_squared(p))
    }

    /// The cycle's non-trivial Floquet multiplier `exp(2σ|z|²T)`: `exp(−2αT)` for σ = −1,
    /// `exp(2|α|T)` for σ = +1.
    pub fn cycle_multiplier(p: &[f64]) -> f64 {
        (2.0 * p[2] * Self::cycle_radius_squared(p) * Self::cycle_period(p)).exp()
    }

    /// The first Lyapunov coefficient at α = 0 with ⟨q, q⟩ = 1: `l1 = 2σ/ω` (as for
    /// [`super::Bautin`]).
    pub fn l1(p: &[f64]) -> f64 {
        2.0 * p[2] / p[1]
    }
}

/// A planar system with quadratic and cubic terms at a Hopf point (x = 0, α = 0):
/// `ẋ = αx − ωy + f(x, y)`, `ẏ = ωx + αy + g(x, y)` with
/// `f = a₁x² + a₂xy + a₃y² + a₄x³ + a₅xy²`, `g = b₁x² + b₂xy + b₃y² + b₄x²y + b₅y³`;
/// parameters `[alpha, omega, a1..a5, b1..b5]`. Its first Lyapunov coefficient is `2a/ω` with
/// the Guckenheimer–Holmes coefficient
/// `16a = f_xxx + f_xyy + g_xxy + g_yyy + [f_xy(f_xx + f_yy) − g_xy(g_xx + g_yy) − f_xx g_xx + f_yy g_yy]/ω`.
#[derive(Debug, Clone, Copy)]
pub struct Quadratic;

impl Quadratic {
    /// The Guckenheimer–Holmes prediction `2a/ω`.
    pub fn l1(p: &[f64]) -> f64 {
        let w = p[1];
        let a = &p[2..7];
        let b = &p[7..12];
        let (fxxx, fxyy, gxxy, gyyy) = (6.0 * a[3], 2.0 * a[4], 2.0 * b[3], 6.0 * b[4]);
        let (fxy, fxx, fyy, gxy, gxx, gyy) =
            (a[1], 2.0 * a[0], 2.0 * a[2], b[1], 2.0 * b[0], 2.0 * b[2]);
        let s = fxxx
            + fxyy
            + gxxy
            + gyyy
            + (fxy * (fxx + fyy) - gxy * (gxx + gyy) - fxx * gxx + fyy * gyy) / w;
        2.0 * (s / 16.0) / w
    }
}

impl Parameterised for Quadratic {
    fn parameter_names(&self) -> &[&'static str] {
        &[
            "alpha", "omega", "a1", "a2", "a3", "a4", "a5", "b1", "b2", "b3", "b4", "b5",
        ]
    }
}

impl VectorField for Quadratic {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, v: &[f64], p: &[f64], dx: &mut [f64]) {
        let (x, y) = (v[0], v[1]);
        let a = &p[2..7];
        let b = &p[7..12];
        dx[0] = p[0] * x - p[1] * y
            + a[0] * x * x
            + a[1] * x * y
            + a[2] * y * y
            + a[3] * x * x * x
            + a[4] * x * y * y;
        dx[1] = p[1] * x
            + p[0] * y
            + b[0] * x * x
            + b[1] * x * y
            + b[2] * y * y
            + b[3] * x * x * y
            + b[4] * y * y * y;
    }
    fn second_derivative(&self, v: &[f64], p: &[f64], u: &[f64], w: &[f64], out: &mut [f64]) {
        let (x, y) = (v[0], v[1]);
        let a = &p[2..7];
        let b = &p[7..12];
        let sym = u[0] * w[1] + u[1] * w[0];
        out[0] = 2.0 * a[0] * u[0] * w[0]
            + a[1] * sym
            + 2.0 * a[2] * u[1] * w[1]
            + 6.0 * a[3] * x * u[0] * w[0]
            + a[4] * (2.0 * y * sym + 2.0 * x * u[1] * w[1]);
        out[1] = 2.0 * b[0] * u[0] * w[0]
            + b[1] * sym
            + 2.0 * b[2] * u[1] * w[1]
            + b[3] * (2.0 * y * u[0] * w[0] + 2.0 * x * sym)
            + 6.0 * b[4] * y * u[1] * w[1];
    }
    fn third_derivative(
        &self,
        _v: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
        w: &[f64],
        out: &mut [f64],
    ) {
        let a = &p[2..7];
        let b = &p[7..12];
        out[0] = 6.0 * a[3] * u[0] * v[0] * w[0]
            + 2.0 * a[4] * (u[0] * v[1] * w[1] + u[1] * v[0] * w[1] + u[1] * v[1] * w[0]);
        out[1] = 2.0 * b[3] * (u[0] * v[0] * w[1] + u[0] * v[1] * w[0] + u[1] * v[0] * w[0])
            + 6.0 * b[4] * u[1] * v[1] * w[1];
    }
}
