//! Linear delay equations: `x' = −a x(t − τ)` with its Lambert-W characteristic roots, and
//! `y' = y(t − 1)` with its exponential solution.

use num_complex::Complex64 as C;
use prv_model::{DelayVectorField, Delays, Parameterised};
use std::f64::consts::PI;

/// `x' = −a x(t − τ)`, parameters `[a, tau]`. Its characteristic roots are
/// `λ = W_k(−aτ)/τ` (λ = −a e^{−λτ} ⇔ λτ e^{λτ} = −aτ), and the origin has a Hopf point at
/// `aτ = π/2` with ω = π/(2τ). From the history 1 on [−1, 0] with a = τ = 1 the solution is the
/// piecewise polynomial `y(t) = Σ_{j=0}^{k} (−1)^j (t − (j − 1))^j / j!` on [k − 1, k].
#[derive(Debug, Clone, Copy)]
pub struct LinearDelay;
impl Parameterised for LinearDelay {
    fn parameter_names(&self) -> &[&'static str] {
        &["a", "tau"]
    }
}
impl Delays for LinearDelay {
    fn n_delays(&self) -> usize {
        1
    }
    fn delays(&self, p: &[f64], out: &mut [f64]) {
        out[0] = p[1];
    }
}
impl DelayVectorField for LinearDelay {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, _x: &[f64], xd: &[f64], p: &[f64], dx: &mut [f64]) {
        dx[0] = -p[0] * xd[0];
    }
}

impl LinearDelay {
    /// The characteristic root on branch `k`, `W_k(−aτ)/τ`.
    pub fn root(a: f64, tau: f64, k: i64) -> C {
        lambert_w(C::new(-a * tau, 0.0), k) / tau
    }

    /// The Hopf point in a at delay τ: `a = π/(2τ)`.
    pub fn hopf_a(tau: f64) -> f64 {
        PI / (2.0 * tau)
    }
}

/// `y'(t) = y(t − 1)` with the consistent history e^{λt}, λ = W(1) (λ = e^{−λ}): the exact
/// solution is e^{λt} for all t, smooth, with no breaking points.
#[derive(Debug, Clone, Copy)]
pub struct Growth;

impl Growth {
    /// The growth rate λ = W₀(1), the omega constant.
    pub const RATE: f64 = 0.567_143_290_409_783_8;
}

impl Parameterised for Growth {
    fn parameter_names(&self) -> &[&'static str] {
        &[]
    }
}
impl Delays for Growth {
    fn n_delays(&self) -> usize {
        1
    }
    fn delays(&self, _p: &[f64], out: &mut [f64]) {
        out[0] = 1.0;
    }
}
impl DelayVectorField for Growth {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, _x: &[f64], xd: &[f64], _p: &[f64], dx: &mut [f64]) {
        dx[0] = xd[0];
    }
}

/// Complex Lambert W, branch k, by Halley's iteration from the asymptotic start
/// `L1 − L2 + L2/L1` (`L1 = ln z + 2πik`, `L2 = ln L1`), or the branch-point series for k = 0
/// near z = −1/e. Independent of prv's root finders.
pub fn lambert_w(z: C, k: i64) -> C {
    let e = std::f64::consts::E;
    let mut w = if k == 0 && (z + 1.0 / e).norm() < 0.3 {
        let p = (2.0 * (e * z + 1.0)).sqrt();
        -1.0 + p - p * p / 3.0
    } else if k == 0 && z.norm() < 1.0 {
        z
    } else {
        let l1 = z.ln() + C::new(0.0, 2.0 * PI * k as f64);
        let l2 = l1.ln();
        l1 - l2 + l2 / l1
    };
    for _ in 0..100 {
        let ew = w.exp();
        let f = w * ew - z;
        let wp1 = w + 1.0;
        let step = f / (ew * wp1 - (w + 2.0) * f / (2.0 * wp1));
        w -= step;
        if step.norm() <= 1e-16 * w.norm().max(1.0) {
            break;
        }
    }
    w
}
