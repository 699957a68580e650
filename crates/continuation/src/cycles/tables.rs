//! The tables of the collocation schemes (ODE and delay cycles): Gauss–Legendre nodes and weights
//! on [0, 1], the Lagrange basis on m + 1 equidistant nodes with its derivative, and the closed
//! Newton–Cotes weights of those nodes.

use super::orbit::MAX_NCOL;

/// Gauss–Legendre nodes and weights on [0, 1] (weights summing to 1).
///
/// Nodes by Newton's method on the Legendre polynomial `P_m` from Tricomi's initial guesses
/// `cos(π(k − 1/4)/(m + 1/2))`; weights `2/((1 − x²) P_m'(x)²)` mapped to [0, 1].
pub fn gauss_legendre(m: usize) -> (Vec<f64>, Vec<f64>) {
    let mut nodes = Vec::with_capacity(m);
    let mut weights = Vec::with_capacity(m);
    for k in 1..=m {
        let mut x = (std::f64::consts::PI * (k as f64 - 0.25) / (m as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            // P_m(x), P_m'(x) by the three-term recurrence
            let (mut p0, mut p1) = (1.0, x);
            for j in 2..=m {
                let p2 = ((2 * j - 1) as f64 * x * p1 - (j - 1) as f64 * p0) / j as f64;
                p0 = p1;
                p1 = p2;
            }
            let pm = if m == 0 { 1.0 } else { p1 };
            let pm1 = if m == 1 { 1.0 } else { p0 };
            dp = m as f64 * (x * pm - pm1) / (x * x - 1.0);
            let dx = pm / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        nodes.push(0.5 * (1.0 - x));
        weights.push(1.0 / ((1.0 - x * x) * dp * dp));
    }
    // ascending order
    nodes.reverse();
    weights.reverse();
    (nodes, weights)
}

/// Values and derivatives at `s` of the Lagrange basis on the m + 1 equidistant nodes `l/m`.
pub fn lagrange(m: usize, s: f64, val: &mut [f64], der: &mut [f64]) {
    let tau = |l: usize| l as f64 / m as f64;
    for l in 0..=m {
        let mut v = 1.0;
        let mut d = 0.0;
        for i in 0..=m {
            if i == l {
                continue;
            }
            let den = tau(l) - tau(i);
            // product rule: d(v·(s−τ_i)/den) = d·(s−τ_i)/den + v/den
            d = d * (s - tau(i)) / den + v / den;
            v *= (s - tau(i)) / den;
        }
        val[l] = v;
        der[l] = d;
    }
}

/// The values of [`lagrange`] alone (the same operations on them, so the same bits; the nodes
/// computed once): the orbit's evaluation between nodes, without the derivatives' work.
pub fn lagrange_values(m: usize, s: f64, val: &mut [f64]) {
    let mut tau = [0.0; MAX_NCOL + 1];
    for (l, t) in tau.iter_mut().enumerate().take(m + 1) {
        *t = l as f64 / m as f64;
    }
    let tau = &tau[..=m];
    for (l, out) in val.iter_mut().enumerate().take(m + 1) {
        let mut v = 1.0;
        for (i, &ti) in tau.iter().enumerate() {
            if i != l {
                v *= (s - ti) / (tau[l] - ti);
            }
        }
        *out = v;
    }
}

/// The weights on [0, 1] of the closed Newton–Cotes rule on the m + 1 equidistant nodes `l/m`
/// (the integrals of the Lagrange basis, `∫₀¹ L_l(s) ds`, by the m-point Gauss rule, exact for
/// their degree m; AUTO-07p's `WINT`). m = 4 is Boole's rule `(7, 32, 12, 32, 7)/90`.
pub fn newton_cotes(m: usize) -> Vec<f64> {
    let (nodes, gauss) = gauss_legendre(m);
    let mut w = vec![0.0; m + 1];
    let (mut val, mut der) = (vec![0.0; m + 1], vec![0.0; m + 1]);
    for (&z, &g) in nodes.iter().zip(&gauss) {
        lagrange(m, z, &mut val, &mut der);
        w.iter_mut().zip(&val).for_each(|(w, l)| *w += g * l);
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The values alone are [`lagrange`]'s to the bit, and the basis interpolates: `L_l(τ_i)
    /// = δ_li`, `Σ_l L_l(s) = 1`.
    #[test]
    fn lagrange_values_are_the_values_of_lagrange() {
        for m in 1..=7 {
            let (mut val, mut der, mut alone) = ([0.0; 8], [0.0; 8], [0.0; 8]);
            for s in [-0.1, 0.0, 0.137, 0.5, 0.81, 1.0] {
                lagrange(m, s, &mut val, &mut der);
                lagrange_values(m, s, &mut alone);
                for (v, a) in val.iter().zip(&alone).take(m + 1) {
                    assert_eq!(v.to_bits(), a.to_bits(), "m = {m}, s = {s}");
                }
                assert!((alone[..=m].iter().sum::<f64>() - 1.0).abs() < 1e-12);
            }
            for i in 0..=m {
                lagrange_values(m, i as f64 / m as f64, &mut alone);
                for (l, &a) in alone.iter().enumerate().take(m + 1) {
                    assert_eq!(a, if l == i { 1.0 } else { 0.0 });
                }
            }
        }
    }

    #[test]
    fn gauss_legendre_integrates_degree_2m_minus_1() {
        for m in 1..=7 {
            let (x, w) = gauss_legendre(m);
            for d in 0..2 * m {
                let q: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(d as i32)).sum();
                assert!(
                    (q - 1.0 / (d as f64 + 1.0)).abs() < 1e-14,
                    "m = {m}, d = {d}"
                );
            }
            let d = 2 * m;
            let q: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(d as i32)).sum();
            // the Gauss error (m!)⁴/((2m+1)((2m)!)²) is 5.6e-9 at m = 7
            let e = (1..=m).map(|k| k as f64).product::<f64>().powi(4)
                / ((2 * m + 1) as f64 * (1..=2 * m).map(|k| k as f64).product::<f64>().powi(2));
            assert!(
                ((1.0 / (d as f64 + 1.0) - q) / e - 1.0).abs() < 1e-4,
                "m = {m}: error {} vs {e}",
                1.0 / (d as f64 + 1.0) - q
            );
        }
    }

    #[test]
    fn lagrange_basis_is_cardinal_and_differentiates_polynomials() {
        let m = 5;
        let (mut v, mut d) = (vec![0.0; m + 1], vec![0.0; m + 1]);
        for l in 0..=m {
            lagrange(m, l as f64 / m as f64, &mut v, &mut d);
            for (i, vi) in v.iter().enumerate() {
                assert!((vi - if i == l { 1.0 } else { 0.0 }).abs() < 1e-13);
            }
        }
        // p(s) = s^5 − 2 s²: derivative at s = 0.3
        let s = 0.3;
        lagrange(m, s, &mut v, &mut d);
        let p = |s: f64| s.powi(5) - 2.0 * s * s;
        let dp: f64 = (0..=m).map(|l| d[l] * p(l as f64 / m as f64)).sum();
        assert!((dp - (5.0 * s.powi(4) - 4.0 * s)).abs() < 1e-12);
    }

    #[test]
    fn newton_cotes_is_booles_rule_at_m_4_and_integrates_degree_m() {
        let boole = [7.0, 32.0, 12.0, 32.0, 7.0].map(|w| w / 90.0);
        for (w, b) in newton_cotes(4).iter().zip(&boole) {
            assert!((w - b).abs() < 1e-15, "{w} vs {b}");
        }
        for m in 2..=7 {
            let w = newton_cotes(m);
            for d in 0..=m {
                let q: f64 = (0..=m)
                    .map(|l| w[l] * (l as f64 / m as f64).powi(d as i32))
                    .sum();
                assert!(
                    (q - 1.0 / (d as f64 + 1.0)).abs() < 1e-14,
                    "m = {m}, d = {d}"
                );
            }
        }
    }
}
