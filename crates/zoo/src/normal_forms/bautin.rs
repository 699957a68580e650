//! The Bautin (generalised Hopf) normal form, with analytic derivatives up to the fifth.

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

impl Bautin {
    /// The first Lyapunov coefficient at β₁ = 0 (⟨q, q⟩ = 1): `l1 = 2β₂/ω`.
    pub fn l1(p: &[f64]) -> f64 {
        2.0 * p[2] / p[1]
    }

    /// The second Lyapunov coefficient at β₁ = β₂ = 0 (⟨q, q⟩ = 1): `l2 = 4s/ω`.
    pub fn l2(p: &[f64]) -> f64 {
        4.0 * p[4] / p[1]
    }

    /// The fold of cycles: the cycles are the roots `r²` of `β₁ + β₂r² + s r⁴ = 0`, which merge
    /// at `β₁ = β₂²/(4s)`, `r² = −β₂/(2s)`; returns `(β₁, r²)` (for β₂ = 1, s = −1: (−1/4, 1/2)).
    pub fn cycle_fold(p: &[f64]) -> (f64, f64) {
        (p[2] * p[2] / (4.0 * p[4]), -p[2] / (2.0 * p[4]))
    }

    /// The period of the cycle of radius² `r2`: `2π/(ω + b r² + d r⁴)`.
    pub fn cycle_period(p: &[f64], r2: f64) -> f64 {
        2.0 * std::f64::consts::PI / (p[1] + p[3] * r2 + p[5] * r2 * r2)
    }
}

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
    fn fifth_derivative(&self, _x: &[f64], p: &[f64], args: [&[f64]; 5], out: &mut [f64]) {
        let n = (p[4], p[5]);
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
