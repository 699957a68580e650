//! The Lyapunov coefficients are invariant under near-identity changes of coordinates: the Bautin
//! normal form written in curvilinear coordinates has quadratic, cubic, quartic and quintic terms
//! everywhere (so every term of the l1 and l2 formulas — h20, h11, h30, h21, h31, h22 and the
//! −G21 corrections — contributes), yet the same l1 = 2β₂/ω and, at β₂ = 0, l2 = 4s/ω.
//!
//! The transformed field is evaluated with hyper-dual numbers (k infinitesimals ε_i with
//! ε_i² = 0), so its directional derivatives of every order are exact to rounding.

use prv_continuation::equilibria::normal_form::{
    first_lyapunov, second_lyapunov, FiniteDifferenceHigher,
};
use prv_continuation::HigherDerivatives;
use prv_model::{Parameterised, VectorField};
mod hyperdual;
use hyperdual::{sc, Hd};

/// The Bautin normal form `ż = (β₁ + iω)z + (β₂ + ib)z|z|² + (s + id)z|z|⁴` in the coordinates y
/// with `x = φ₂(φ₁(y))`, `φ₁(y) = (y₁, y₂ + a y₁² + e y₁³)`, `φ₂(z) = (z₁ + c z₂², z₂)`:
/// `ẏ = Dφ₁(y)⁻¹ Dφ₂(z)⁻¹ f(x)`. Parameters `[beta1, omega, beta2, b, s, d, a, e, c]`.
struct Curvilinear;

/// The three-dimensional version, [`field3`].
struct Curvilinear3;

fn field(y: [Hd; 2], p: &[f64]) -> [Hd; 2] {
    let (a, e, c) = (p[6], p[7], p[8]);
    let y1 = y[0].clone();
    let z2 = y[1].clone()
        + sc(a, &(y1.clone() * y1.clone()))
        + sc(e, &(y1.clone() * y1.clone() * y1.clone()));
    let x1 = y1.clone() + sc(c, &(z2.clone() * z2.clone()));
    let x2 = z2.clone();
    let r2 = x1.clone() * x1.clone() + x2.clone() * x2.clone();
    let r4 = r2.clone() * r2.clone();
    let rot = |s: f64, d: f64| (sc(s, &x1) - sc(d, &x2), sc(d, &x1) + sc(s, &x2));
    let (l1, l2) = rot(p[0], p[1]);
    let (c1, c2) = rot(p[2], p[3]);
    let (q1, q2) = rot(p[4], p[5]);
    let f1 = l1 + r2.clone() * c1 + r4.clone() * q1;
    let f2 = l2 + r2 * c2 + r4 * q2;
    let w1 = f1 - sc(2.0 * c, &(z2 * f2.clone()));
    let w2 = f2;
    let g = sc(2.0 * a, &y1) + sc(3.0 * e, &(y1.clone() * y1));
    let v2 = w2 - g * w1.clone();
    [w1, v2]
}

/// The planar field in Euclidean coordinates extended by a stable direction, `ẋ₃ = −μ x₃`, then
/// written in `X = φ₄(φ₃(Y))` with `φ₃(u) = (u₁, u₂, u₃ + g u₁u₂ + h u₁²)` and
/// `φ₄(v) = (v₁ + m v₂v₃, v₂, v₃)` on top of the planar changes φ₁, φ₂ of [`field`]: the centre
/// manifold is curved and the stable direction couples to the critical ones at second order.
/// Parameters `[beta1, omega, beta2, b, s, d, a, e, c, mu, g, h, m]`.
fn field3(y: [Hd; 3], p: &[f64]) -> [Hd; 3] {
    let (a, e, c, mu, g, h, m) = (p[6], p[7], p[8], p[9], p[10], p[11], p[12]);
    let y1 = y[0].clone();
    let u2 = y[1].clone()
        + sc(a, &(y1.clone() * y1.clone()))
        + sc(e, &(y1.clone() * y1.clone() * y1.clone()));
    let u1 = y1.clone() + sc(c, &(u2.clone() * u2.clone()));
    let u3 = y[2].clone();
    // φ₃, φ₄
    let v3 = u3 + sc(g, &(u1.clone() * u2.clone())) + sc(h, &(u1.clone() * u1.clone()));
    let (x1, x2, x3) = (
        u1.clone() + sc(m, &(u2.clone() * v3.clone())),
        u2.clone(),
        v3.clone(),
    );
    let r2 = x1.clone() * x1.clone() + x2.clone() * x2.clone();
    let r4 = r2.clone() * r2.clone();
    let rot = |s: f64, d: f64| (sc(s, &x1) - sc(d, &x2), sc(d, &x1) + sc(s, &x2));
    let (l1, l2) = rot(p[0], p[1]);
    let (c1, c2) = rot(p[2], p[3]);
    let (q1, q2) = rot(p[4], p[5]);
    let f1 = l1 + r2.clone() * c1 + r4.clone() * q1;
    let f2 = l2 + r2 * c2 + r4 * q2;
    let f3 = sc(-mu, &x3);
    // Dφ₄⁻¹ = [[1, −m v₃, −m v₂], [0, 1, 0], [0, 0, 1]] at v = (u₁, u₂, v₃)
    let g1 = f1 - sc(m, &(v3 * f2.clone())) - sc(m, &(u2.clone() * f3.clone()));
    let (g2, g3) = (f2, f3);
    // Dφ₃⁻¹: third row (−(g u₂ + 2h u₁), −g u₁, 1)
    let k3 = g3 - (sc(g, &u2) + sc(2.0 * h, &u1)) * g1.clone() - sc(g, &(u1 * g2.clone()));
    // Dφ₂⁻¹, Dφ₁⁻¹ as in the planar case
    let w1 = g1 - sc(2.0 * c, &(u2 * g2.clone()));
    let gg = sc(2.0 * a, &y1) + sc(3.0 * e, &(y1.clone() * y1));
    let w2 = g2 - gg * w1.clone();
    [w1, w2, k3]
}

/// The top coefficient of the field at x + Σ ε_i dirs_i: the mixed directional derivative.
fn derivative(x: &[f64], p: &[f64], dirs: &[&[f64]], out: &mut [f64]) {
    let k = dirs.len();
    let top = (1usize << k) - 1;
    let n = x.len();
    let y: Vec<Hd> = (0..n)
        .map(|j| {
            let mut h = Hd::constant(k, x[j]);
            for (i, d) in dirs.iter().enumerate() {
                h.c[1 << i] = d[j];
            }
            h
        })
        .collect();
    if n == 2 {
        let f = field([y[0].clone(), y[1].clone()], p);
        out[0] = f[0].c[top];
        out[1] = f[1].c[top];
    } else {
        let f = field3([y[0].clone(), y[1].clone(), y[2].clone()], p);
        for j in 0..3 {
            out[j] = f[j].c[top];
        }
    }
}

impl Parameterised for Curvilinear {
    fn parameter_names(&self) -> &[&'static str] {
        &["beta1", "omega", "beta2", "b", "s", "d", "a", "e", "c"]
    }
}

impl VectorField for Curvilinear {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, x: &[f64], p: &[f64], dx: &mut [f64]) {
        derivative(x, p, &[], dx)
    }
    fn jacobian(&self, x: &[f64], p: &[f64], jac: &mut [f64]) {
        let mut col = [0.0; 2];
        for j in 0..2 {
            let mut e = [0.0; 2];
            e[j] = 1.0;
            derivative(x, p, &[&e], &mut col);
            jac[j] = col[0];
            jac[2 + j] = col[1];
        }
    }
    fn second_derivative(&self, x: &[f64], p: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
        derivative(x, p, &[u, v], out)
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
        derivative(x, p, &[u, v, w], out)
    }
}

impl HigherDerivatives for Curvilinear {
    fn fourth_derivative(&self, x: &[f64], p: &[f64], [u, v, w, z]: [&[f64]; 4], out: &mut [f64]) {
        derivative(x, p, &[u, v, w, z], out)
    }
    fn fifth_derivative(
        &self,
        x: &[f64],
        p: &[f64],
        [u, v, w, y, z]: [&[f64]; 5],
        out: &mut [f64],
    ) {
        derivative(x, p, &[u, v, w, y, z], out)
    }
}

impl Parameterised for Curvilinear3 {
    fn parameter_names(&self) -> &[&'static str] {
        &[
            "beta1", "omega", "beta2", "b", "s", "d", "a", "e", "c", "mu", "g", "h", "m",
        ]
    }
}

impl VectorField for Curvilinear3 {
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&self, x: &[f64], p: &[f64], dx: &mut [f64]) {
        derivative(x, p, &[], dx)
    }
    fn jacobian(&self, x: &[f64], p: &[f64], jac: &mut [f64]) {
        let mut col = [0.0; 3];
        for j in 0..3 {
            let mut e = [0.0; 3];
            e[j] = 1.0;
            derivative(x, p, &[&e], &mut col);
            for i in 0..3 {
                jac[i * 3 + j] = col[i];
            }
        }
    }
    fn second_derivative(&self, x: &[f64], p: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
        derivative(x, p, &[u, v], out)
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
        derivative(x, p, &[u, v, w], out)
    }
}

impl HigherDerivatives for Curvilinear3 {
    fn fourth_derivative(&self, x: &[f64], p: &[f64], [u, v, w, z]: [&[f64]; 4], out: &mut [f64]) {
        derivative(x, p, &[u, v, w, z], out)
    }
    fn fifth_derivative(
        &self,
        x: &[f64],
        p: &[f64],
        [u, v, w, y, z]: [&[f64]; 5],
        out: &mut [f64],
    ) {
        derivative(x, p, &[u, v, w, y, z], out)
    }
}

#[test]
fn hyper_dual_derivatives_are_consistent() {
    let p = [0.1, 1.3, -0.2, 0.7, -0.9, 0.5, 0.8, -0.6, 0.4];
    let x = [0.3, -0.2];
    let (u, v) = ([0.5, 1.0], [-1.0, 0.3]);
    let mut b = [0.0; 2];
    Curvilinear.second_derivative(&x, &p, &u, &v, &mut b);
    let mut fd = [0.0; 2];
    prv_model::finite_difference::second_derivative(
        |y, o| Curvilinear.rhs(y, &p, o),
        &x,
        &u,
        &v,
        &mut fd,
    );
    assert!(
        (b[0] - fd[0]).abs() < 1e-6 && (b[1] - fd[1]).abs() < 1e-6,
        "{b:?} {fd:?}"
    );
}

#[test]
fn l1_is_invariant_under_a_nonlinear_change_of_coordinates() {
    for &(omega, beta2, b, a, e, c) in &[
        (1.3, -0.4, 0.7, 0.8, -0.6, 0.4),
        (0.9, 0.25, -1.2, -1.5, 0.7, 0.9),
    ] {
        let p = [0.0, omega, beta2, b, -0.9, 0.5, a, e, c];
        let l1 = 2.0 * beta2 / omega;
        let nf = first_lyapunov(&Curvilinear, &[0.0, 0.0], &p).unwrap();
        assert!(
            nf.h20.iter().any(|z| z.norm() > 0.1),
            "the quadratic terms must matter"
        );
        assert!((nf.l1 - l1).abs() < 1e-8 * l1.abs(), "{} vs {l1}", nf.l1);
    }
}

#[test]
fn l2_is_invariant_under_a_nonlinear_change_of_coordinates() {
    for &(omega, b, s, d, a, e, c) in &[
        (1.3, 0.7, -0.9, 0.5, 0.8, -0.6, 0.4),
        (0.9, -1.2, 0.6, -0.3, -1.5, 0.7, 0.9),
    ] {
        let p = [0.0, omega, 0.0, b, s, d, a, e, c];
        let l2 = 4.0 * s / omega;
        let an = second_lyapunov(&Curvilinear, &Curvilinear, &[0.0, 0.0], &p).unwrap();
        assert!(an.first.l1.abs() < 1e-12, "l1 = {}", an.first.l1);
        assert!(
            (an.l2 - l2).abs() < 1e-8 * l2.abs(),
            "analytic: {} vs {l2}",
            an.l2
        );
        let fd = second_lyapunov(
            &Curvilinear,
            &FiniteDifferenceHigher(&Curvilinear),
            &[0.0, 0.0],
            &p,
        )
        .unwrap();
        assert!(
            (fd.l2 - l2).abs() < 1e-5 * l2.abs(),
            "fd: {} vs {l2}",
            fd.l2
        );
    }
}

#[test]
fn l1_and_l2_are_invariant_in_three_dimensions_with_a_curved_centre_manifold() {
    // (ω, b, s, d, a, e, c, μ, g, h, m)
    for &(omega, b, s, d, a, e, c, mu, g, h, m) in &[
        (1.3, 0.7, -0.9, 0.5, 0.8, -0.6, 0.4, 0.7, 1.1, -0.8, 0.6),
        (0.9, -1.2, 0.6, -0.3, -1.5, 0.7, 0.9, 2.5, -0.7, 1.3, -1.1),
    ] {
        let x0 = [0.0; 3];
        for beta2 in [-0.35, 0.2] {
            let p = [0.0, omega, beta2, b, s, d, a, e, c, mu, g, h, m];
            let nf = first_lyapunov(&Curvilinear3, &x0, &p).unwrap();
            let l1 = 2.0 * beta2 / omega;
            assert!(nf.h11.iter().any(|z| z.norm() > 0.1) && nf.h20[2].norm() > 0.1);
            assert!((nf.l1 - l1).abs() < 1e-8 * l1.abs(), "{} vs {l1}", nf.l1);
        }
        let p = [0.0, omega, 0.0, b, s, d, a, e, c, mu, g, h, m];
        let l2 = 4.0 * s / omega;
        let an = second_lyapunov(&Curvilinear3, &Curvilinear3, &x0, &p).unwrap();
        assert!(an.first.l1.abs() < 1e-12, "l1 = {}", an.first.l1);
        assert!(
            (an.l2 - l2).abs() < 1e-8 * l2.abs(),
            "analytic: {} vs {l2}",
            an.l2
        );
        let fd = second_lyapunov(
            &Curvilinear3,
            &FiniteDifferenceHigher(&Curvilinear3),
            &x0,
            &p,
        )
        .unwrap();
        assert!(
            (fd.l2 - l2).abs() < 1e-5 * l2.abs(),
            "fd: {} vs {l2}",
            fd.l2
        );
    }
}
