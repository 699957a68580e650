//! Finite-difference derivatives: the one place where the default derivatives of every system
//! trait are computed.
//!
//! All functions take the function to differentiate as a closure `f(x, out)` so that they serve
//! ordinary vector fields, delayed vector fields (with the delayed states appended to `x`) and
//! algebraic parts alike. Steps are scaled with the size of the point, so the formulas stay
//! accurate for states of any magnitude:
//!
//! * first derivatives: central differences, `h = ε^{1/3} · max(1, |x_j|)`, error O(h²);
//! * second directional derivative `B(u, v) = Σ ∂²f/∂x_j∂x_k u_j v_k`: the four-point
//!   mixed central difference, `h = ε^{1/4} · scale`, error O(h²);
//! * third directional derivative `C(u, v, w)`: the eight-point mixed central difference
//!   `Σ_{s ∈ {±1}³} s₁s₂s₃ f(x + h(s₁u + s₂v + s₃w)) / (8h³)` with `h = ε^{1/5} · scale`,
//!   error O(h²).
//!
//! These are the textbook formulas (e.g. Kuznetsov, *Elements of Applied Bifurcation Theory*,
//! §10.2): adequate for first derivatives to about 1e-10 and for the normal-form derivatives to
//! about 1e-6 relative. Models that know their derivatives override the trait defaults.

/// Step scale for a point: `max(1, ‖x‖∞)`.
fn scale(x: &[f64]) -> f64 {
    x.iter().fold(1.0_f64, |m, v| m.max(v.abs()))
}

/// Jacobian of `f: R^n → R^m` at `x` by central differences, written row-major into `jac`
/// (`jac[i * n + j] = ∂f_i/∂x_j`); `m` is `jac.len() / x.len()`.
pub fn jacobian<F>(mut f: F, x: &[f64], jac: &mut [f64])
where
    F: FnMut(&[f64], &mut [f64]),
{
    let n = x.len();
    if n == 0 {
        return;
    }
    let m = jac.len() / n;
    let mut xp = x.to_vec();
    let mut fp = vec![0.0; m];
    let mut fm = vec![0.0; m];
    for j in 0..n {
        let h = f64::EPSILON.cbrt() * x[j].abs().max(1.0);
        xp[j] = x[j] + h;
        f(&xp, &mut fp);
        xp[j] = x[j] - h;
        f(&xp, &mut fm);
        xp[j] = x[j];
        for i in 0..m {
            jac[i * n + j] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
}

/// The k-th mixed directional derivative `D^k f(x)[d₁, …, d_k]` by the 2^k-point mixed central
/// difference `Σ_{s ∈ {±1}^k} s₁⋯s_k f(x + h Σ s_i d̂_i) / (2h)^k · Π ‖d_i‖∞` (d̂_i = d_i/‖d_i‖∞),
/// with `h = ε^{1/(k+2)} · max(1, ‖x‖∞)`, which balances the O(h²) truncation against rounding.
/// k = 1 is the central directional difference, k = 2 and 3 the stencils of
/// [`second_derivative`] and [`third_derivative`]; the continuation engine uses k = 4, 5 (and
/// k = 1, 2 on a third derivative) for the second Lyapunov coefficient. A zero direction gives 0.
pub fn mixed_derivative<F>(mut f: F, x: &[f64], dirs: &[&[f64]], out: &mut [f64])
where
    F: FnMut(&[f64], &mut [f64]),
{
    let k = dirs.len();
    out.iter_mut().for_each(|o| *o = 0.0);
    let norms: Vec<f64> = dirs
        .iter()
        .map(|d| d.iter().fold(0.0_f64, |m, v| m.max(v.abs())))
        .collect();
    if k == 0 || norms.contains(&0.0) {
        return;
    }
    let h = f64::EPSILON.powf(1.0 / (k as f64 + 2.0)) * scale(x);
    let mut y = vec![0.0; x.len()];
    let mut fy = vec![0.0; out.len()];
    for mask in 0..(1u32 << k) {
        let mut sign = 1.0;
        y.copy_from_slice(x);
        for (i, d) in dirs.iter().enumerate() {
            let s = if (mask >> i) & 1 == 0 { 1.0 } else { -1.0 };
            sign *= s;
            for (yj, dj) in y.iter_mut().zip(d.iter()) {
                *yj += s * h * dj / norms[i];
            }
        }
        f(&y, &mut fy);
        for (o, v) in out.iter_mut().zip(&fy) {
            *o += sign * v;
        }
    }
    let factor = norms.iter().product::<f64>() / (2.0 * h).powi(k as i32);
    out.iter_mut().for_each(|o| *o *= factor);
}

/// Second directional derivative `B(u, v)` of `f` at `x` (four-point mixed central difference).
pub fn second_derivative<F>(f: F, x: &[f64], u: &[f64], v: &[f64], out: &mut [f64])
where
    F: FnMut(&[f64], &mut [f64]),
{
    mixed_derivative(f, x, &[u, v], out);
}

/// Third directional derivative `C(u, v, w)` of `f` at `x` (eight-point mixed central difference).
pub fn third_derivative<F>(f: F, x: &[f64], u: &[f64], v: &[f64], w: &[f64], out: &mut [f64])
where
    F: FnMut(&[f64], &mut [f64]),
{
    mixed_derivative(f, x, &[u, v, w], out);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cubic(x: &[f64], out: &mut [f64]) {
        out[0] = x[0] * x[0] * x[1] + x[1].sin();
        out[1] = x[0].powi(3) - 2.0 * x[0] * x[1];
    }

    #[test]
    fn jacobian_matches_analytic() {
        let x = [0.7, -1.3];
        let mut j = [0.0; 4];
        jacobian(cubic, &x, &mut j);
        let exact = [
            2.0 * x[0] * x[1],
            x[0] * x[0] + x[1].cos(),
            3.0 * x[0] * x[0] - 2.0 * x[1],
            -2.0 * x[0],
        ];
        for (a, b) in j.iter().zip(exact) {
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
    }

    #[test]
    fn second_and_third_derivatives_match_analytic() {
        let x = [0.7, -1.3];
        let u = [1.0, 0.5];
        let v = [-0.3, 2.0];
        let mut b = [0.0; 2];
        second_derivative(cubic, &x, &u, &v, &mut b);
        // f0: H = [[2 x1, 2 x0], [2 x0, -sin x1]]; f1: H = [[6 x0, -2], [-2, 0]]
        let b0 = 2.0 * x[1] * u[0] * v[0] + 2.0 * x[0] * (u[0] * v[1] + u[1] * v[0])
            - x[1].sin() * u[1] * v[1];
        let b1 = 6.0 * x[0] * u[0] * v[0] - 2.0 * (u[0] * v[1] + u[1] * v[0]);
        assert!(
            (b[0] - b0).abs() < 1e-6 && (b[1] - b1).abs() < 1e-6,
            "{b:?} vs {b0} {b1}"
        );
        let w = [0.4, -0.9];
        let mut c = [0.0; 2];
        third_derivative(cubic, &x, &u, &v, &w, &mut c);
        // f0: d3 = 2 (u0 v0 w1 + u0 v1 w0 + u1 v0 w0) - cos x1 u1 v1 w1 ; f1: 6 u0 v0 w0
        let c0 = 2.0 * (u[0] * v[0] * w[1] + u[0] * v[1] * w[0] + u[1] * v[0] * w[0])
            - x[1].cos() * u[1] * v[1] * w[1];
        let c1 = 6.0 * u[0] * v[0] * w[0];
        assert!(
            (c[0] - c0).abs() < 1e-5 && (c[1] - c1).abs() < 1e-5,
            "{c:?} vs {c0} {c1}"
        );
    }

    #[test]
    fn mixed_derivative_of_orders_one_and_four_match_analytic() {
        // f(x) = x0⁴ x1 + exp(x1): ∂f/∂z = 4x0³x1 z0 + (x0⁴ + e^{x1}) z1; ∂⁴f/∂x0⁴ = 24 x1
        let f = |x: &[f64], o: &mut [f64]| o[0] = x[0].powi(4) * x[1] + x[1].exp();
        let x = [0.6, -0.4];
        let z = [0.7, 1.3];
        let mut d = [0.0];
        mixed_derivative(f, &x, &[&z], &mut d);
        let exact = 4.0 * x[0].powi(3) * x[1] * z[0] + (x[0].powi(4) + x[1].exp()) * z[1];
        assert!((d[0] - exact).abs() < 1e-9, "{} vs {exact}", d[0]);
        let e = [1.0, 0.0];
        mixed_derivative(f, &x, &[&e, &e, &e, &e], &mut d);
        assert!((d[0] - 24.0 * x[1]).abs() < 1e-3, "{}", d[0]);
        mixed_derivative(f, &x, &[&e, &[0.0, 0.0]], &mut d);
        assert_eq!(d[0], 0.0);
    }
}
