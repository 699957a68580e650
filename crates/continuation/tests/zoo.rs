//! Test models with closed-form answers, shared by the integration tests.
#![allow(dead_code)]

use prv_continuation::HigherDerivatives;
use prv_model::{Parameterised, VectorField};

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// `N v` for `N = [[s, −d], [d, s]]`.
fn rot(s: f64, d: f64, v: &[f64]) -> [f64; 2] {
    [s * v[0] - d * v[1], d * v[0] + s * v[1]]
}

/// The Bautin normal form in Euclidean coordinates, `z = x + iy`:
/// `ż = (β₁ + iω) z + (β₂ + i b) z|z|² + (s + i d) z|z|⁴`, parameters `[beta1, omega, beta2, b, s, d]`.
/// With ⟨q,q⟩ = 1 (q = (1, −i)/√2): `l1 = 2β₂/ω`, and at β₂ = 0 `l2 = 4s/ω`.
/// With s = d = 0 it is the Hopf normal form. Derivatives analytic (including D and E).
#[derive(Debug, Clone, Copy)]
pub struct Bautin;

impl Parameterised for Bautin {
    fn parameter_names(&self) -> &[&'static str] {
        &["beta1", "omega", "beta2", "b", "s", "d"]
    }
}

// φ(x) = (x·x)², h(x) = φ(x) N x; derivatives of φ
fn d1phi(x: &[f64], u: &[f64]) -> f64 {
    4.0 * dot(x, x) * dot(x, u)
}
fn d2phi(x: &[f64], u: &[f64], v: &[f64]) -> f64 {
    8.0 * dot(x, u) * dot(x, v) + 4.0 * dot(x, x) * dot(u, v)
}
fn d3phi(x: &[f64], u: &[f64], v: &[f64], w: &[f64]) -> f64 {
    8.0 * (dot(u, w) * dot(x, v) + dot(v, w) * dot(x, u) + dot(u, v) * dot(x, w))
}
fn d4phi(u: &[f64], v: &[f64], w: &[f64], z: &[f64]) -> f64 {
    8.0 * (dot(u, w) * dot(z, v) + dot(v, w) * dot(z, u) + dot(u, v) * dot(z, w))
}

impl VectorField for Bautin {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, x: &[f64], p: &[f64], dx: &mut [f64]) {
        let r2 = dot(x, x);
        let l = rot(p[0], p[1], x);
        let c = rot(p[2], p[3], x);
        let f = rot(p[4], p[5], x);
        for i in 0..2 {
            dx[i] = l[i] + r2 * c[i] + r2 * r2 * f[i];
        }
    }
    fn jacobian(&self, x: &[f64], p: &[f64], jac: &mut [f64]) {
        let r2 = dot(x, x);
        let (mx, nx) = (rot(p[2], p[3], x), rot(p[4], p[5], x));
        for j in 0..2 {
            let mut e = [0.0; 2];
            e[j] = 1.0;
            let l = rot(p[0], p[1], &e);
            let m = rot(p[2], p[3], &e);
            let n = rot(p[4], p[5], &e);
            for i in 0..2 {
                jac[i * 2 + j] =
                    l[i] + 2.0 * x[j] * mx[i] + r2 * m[i] + d1phi(x, &e) * nx[i] + r2 * r2 * n[i];
            }
        }
    }
    fn second_derivative(&self, x: &[f64], p: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
        let (m, n) = ((p[2], p[3]), (p[4], p[5]));
        let (mx, mu, mv) = (rot(m.0, m.1, x), rot(m.0, m.1, u), rot(m.0, m.1, v));
        let (nx, nu, nv) = (rot(n.0, n.1, x), rot(n.0, n.1, u), rot(n.0, n.1, v));
        for i in 0..2 {
            out[i] = 2.0 * dot(u, v) * mx[i]
                + 2.0 * dot(x, u) * mv[i]
                + 2.0 * dot(x, v) * mu[i]
                + d2phi(x, u, v) * nx[i]
                + d1phi(x, u) * nv[i]
                + d1phi(x, v) * nu[i];
        }
    }
    fn third_derivative(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
        w: &[f64],
        out: &mut [f64],
    ) {
        let (m, n) = ((p[2], p[3]), (p[4], p[5]));
        let (mu, mv, mw) = (rot(m.0, m.1, u), rot(m.0, m.1, v), rot(m.0, m.1, w));
        let (nx, nu, nv, nw) = (
            rot(n.0, n.1, x),
            rot(n.0, n.1, u),
            rot(n.0, n.1, v),
            rot(n.0, n.1, w),
        );
        for i in 0..2 {
            out[i] = 2.0 * (dot(u, v) * mw[i] + dot(w, u) * mv[i] + dot(w, v) * mu[i])
                + d3phi(x, u, v, w) * nx[i]
                + d2phi(x, v, w) * nu[i]
                + d2phi(x, u, w) * nv[i]
                + d2phi(x, u, v) * nw[i];
        }
    }
}

impl HigherDerivatives for Bautin {
    fn fourth_derivative(&self, x: &[f64], p: &[f64], [u, v, w, z]: [&[f64]; 4], out: &mut [f64]) {
        let n = (p[4], p[5]);
        let (nx, nu, nv, nw, nz) = (
            rot(n.0, n.1, x),
            rot(n.0, n.1, u),
            rot(n.0, n.1, v),
            rot(n.0, n.1, w),
            rot(n.0, n.1, z),
        );
        for i in 0..2 {
            out[i] = d4phi(u, v, w, z) * nx[i]
                + d3phi(x, v, w, z) * nu[i]
                + d3phi(x, u, w, z) * nv[i]
                + d3phi(x, u, v, z) * nw[i]
                + d3phi(x, u, v, w) * nz[i];
        }
    }
    fn fifth_derivative(
        &self,
        _x: &[f64],
        p: &[f64],
        [u, v, w, y, z]: [&[f64]; 5],
        out: &mut [f64],
    ) {
        let n = (p[4], p[5]);
        let args = [u, v, w, y, z];
        out[0] = 0.0;
        out[1] = 0.0;
        for k in 0..5 {
            let o: Vec<&[f64]> = (0..5).filter(|&j| j != k).map(|j| args[j]).collect();
            let nk = rot(n.0, n.1, args[k]);
            let c = d4phi(o[0], o[1], o[2], o[3]);
            out[0] += c * nk[0];
            out[1] += c * nk[1];
        }
    }
}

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

/// `x' = α − x²`: folds at α = 0.
#[derive(Debug, Clone, Copy)]
pub struct FoldNormalForm;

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

/// The Bogdanov–Takens normal form `ẋ = y`, `ẏ = β₁ + β₂x + x² − xy`: the Hopf curve is
/// β₁ = 0, β₂ < 0 (equilibrium at the origin, ω² = −β₂), ending at the BT point β = 0.
#[derive(Debug, Clone, Copy)]
pub struct BogdanovTakens;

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
