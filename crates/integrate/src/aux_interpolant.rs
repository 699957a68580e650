//! The stored interpolant of the auxiliary (algebraic) components of a step: C¹ across step
//! ends.
//!
//! On a step `[t_0, t_0 + h]`, with `θ = (t − t_0)/h`, the algebraic state z is re-solved at
//! the five nodes `θ_j = j/4` (values `v_0 … v_4`) and its time derivative `z'` is known at both
//! ends (by the implicit function theorem, `prv_model::DelayAlgebraicSystem::algebraic_slope`),
//! as `σ_0 = h z'(t_0)`, `σ_1 = h z'(t_0 + h)`. The interpolant is the degree-6
//! Hermite–Birkhoff polynomial with these seven values:
//!
//! ```text
//! p(θ) = L(θ) + ω(θ) (c_0 (1 − θ) + c_1 θ),   ω(θ) = Π_{j=0}^{4} (θ − θ_j),
//! ```
//!
//! `L` the degree-4 Lagrange interpolant of the node values. `ω` vanishes at every node, so `p`
//! keeps the values; `ω(0) = ω(1) = 0` and `ω'(0) = ω'(1) = 3/32` give
//! `p'(0) = L'(0) + (3/32) c_0`, `p'(1) = L'(1) + (3/32) c_1`, so `c_0 = (32/3)(σ_0 − L'(0))`,
//! `c_1 = (32/3)(σ_1 − L'(1))`, with the 5-point end differences
//! `L'(0) = (−25 v_0 + 48 v_1 − 36 v_2 + 16 v_3 − 3 v_4)/3` and its mirror `L'(1)`.
//! The interpolation error of a smooth z is O(h⁷) (seven conditions; Hairer–Nørsett–Wanner I,
//! Sec. II.6 for Hermite interpolation), against O(h⁵) of `L` alone. Two steps meeting at a
//! step end share its value and slope, so the stored z is C¹ there, except at breaking points
//! and resets, where the right and left slopes differ as the solution's do.
//!
//! Stored per component with stride `aux`: `v_0 … v_4, c_0, c_1` ([`AUX_VALUES`] values), so
//! an evaluation is one 7-term dot product with the weights of [`weights`].

/// Number of interpolation nodes (re-solved values) per step.
pub(crate) const AUX_NODES: usize = 5;

/// Number of stored values per auxiliary component and step: the node values and the two
/// end-slope coefficients `c_0`, `c_1`.
pub(crate) const AUX_VALUES: usize = AUX_NODES + 2;

/// `ω'(0) = ω'(1) = 3/32` of `ω(θ) = θ(θ − 1/4)(θ − 1/2)(θ − 3/4)(θ − 1)`.
const OMEGA_END_SLOPE: f64 = 3.0 / 32.0;

/// The weights of `v_0 … v_4, c_0, c_1` in `p(θ)`: the Lagrange basis on the nodes
/// `l_j(θ) = Π_{k≠j} (s − k)/(j − k)` with `s = 4θ`, then `ω(θ)(1 − θ)` and `ω(θ) θ` with
/// `ω = s(s − 1)(s − 2)(s − 3)(s − 4)/4⁵`.
#[inline(always)]
pub(crate) fn weights(theta: f64) -> [f64; AUX_VALUES] {
    let s = 4.0 * theta;
    let (a, b, c, d) = (s - 1.0, s - 2.0, s - 3.0, s - 4.0);
    let omega = s * a * b * c * d / 1024.0;
    [
        a * b * c * d / 24.0,
        s * b * c * d / -6.0,
        s * a * c * d / 4.0,
        s * a * b * d / -6.0,
        s * a * b * c / 24.0,
        omega * (1.0 - theta),
        omega * theta,
    ]
}

/// `(Π (s − k), d/ds Π (s − k))` over the nodes `k = 0 … 4` other than `skip` (forward-mode
/// product rule; `skip` ≥ 5 skips none).
#[inline(always)]
fn node_product(s: f64, skip: usize) -> (f64, f64) {
    let (mut p, mut dp) = (1.0, 0.0);
    for k in 0..AUX_NODES {
        if k != skip {
            let f = s - k as f64;
            dp = dp * f + p;
            p *= f;
        }
    }
    (p, dp)
}

/// `Π_{k≠j} (j − k)`, the denominators of the Lagrange basis on the nodes 0 … 4.
const NODE_DENOMINATORS: [f64; AUX_NODES] = [24.0, -6.0, 4.0, -6.0, 24.0];

/// The derivatives `d/dθ` of the weights of [`weights`] (for the slope of the stored history).
pub(crate) fn slope_weights(theta: f64) -> [f64; AUX_VALUES] {
    let s = 4.0 * theta;
    let mut out = [0.0; AUX_VALUES];
    for (j, o) in out.iter_mut().take(AUX_NODES).enumerate() {
        *o = 4.0 * node_product(s, j).1 / NODE_DENOMINATORS[j];
    }
    let (product, product_slope) = node_product(s, AUX_NODES);
    let (omega, omega_slope) = (product / 1024.0, 4.0 * product_slope / 1024.0);
    out[AUX_NODES] = omega_slope * (1.0 - theta) - omega;
    out[AUX_NODES + 1] = omega_slope * theta + omega;
    out
}

/// `Σ_v w_v values[v·stride + i]`: component `i` of the interpolant (or its slope) from the
/// weights of [`weights`] (or [`slope_weights`]).
#[inline(always)]
pub(crate) fn weighted_sum(w: &[f64; AUX_VALUES], values: &[f64], stride: usize, i: usize) -> f64 {
    let mut acc = w[0] * values[i];
    for v in 1..AUX_VALUES {
        acc += w[v] * values[v * stride + i];
    }
    acc
}

/// Sets the end-slope coefficients `c_0, c_1` of every component in `values` (layout of the
/// module doc, the node values already in place) from the step size `h` and the end slopes
/// `z'(t_0)`, `z'(t_0 + h)` (one per component; `σ = h z'`).
pub(crate) fn set_end_slopes(
    values: &mut [f64],
    stride: usize,
    h: f64,
    slope0: &[f64],
    slope1: &[f64],
) {
    for i in 0..stride {
        let v = |j: usize| values[j * stride + i];
        let start = (-25.0 * v(0) + 48.0 * v(1) - 36.0 * v(2) + 16.0 * v(3) - 3.0 * v(4)) / 3.0;
        let end = (3.0 * v(0) - 16.0 * v(1) + 36.0 * v(2) - 48.0 * v(3) + 25.0 * v(4)) / 3.0;
        values[AUX_NODES * stride + i] = (h * slope0[i] - start) / OMEGA_END_SLOPE;
        values[(AUX_NODES + 1) * stride + i] = (h * slope1[i] - end) / OMEGA_END_SLOPE;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The interpolant of `z` on `[t0, t0 + h]` from its node values and end slopes, at θ.
    fn interpolate(z: impl Fn(f64) -> f64, dz: impl Fn(f64) -> f64, t0: f64, h: f64) -> [f64; 7] {
        let mut values = [0.0; AUX_VALUES];
        for j in 0..AUX_NODES {
            values[j] = z(t0 + h * j as f64 / 4.0);
        }
        set_end_slopes(&mut values, 1, h, &[dz(t0)], &[dz(t0 + h)]);
        values
    }

    #[test]
    fn the_interpolant_keeps_the_nodes_and_the_end_slopes() {
        let values = interpolate(
            |t| (1.3 * t).sin() + t * t,
            |t| 1.3 * (1.3 * t).cos() + 2.0 * t,
            0.4,
            0.3,
        );
        for j in 0..AUX_NODES {
            let p = weighted_sum(&weights(j as f64 / 4.0), &values, 1, 0);
            assert!((p - values[j]).abs() < 1e-14, "node {j}");
        }
        for (theta, t) in [(0.0, 0.4_f64), (1.0, 0.7)] {
            let slope = weighted_sum(&slope_weights(theta), &values, 1, 0) / 0.3;
            let want = 1.3 * (1.3 * t).cos() + 2.0 * t;
            assert!(
                (slope - want).abs() < 1e-12,
                "θ = {theta}: {slope} against {want}"
            );
        }
    }

    #[test]
    fn slope_weights_are_the_derivatives_of_the_weights() {
        for theta in [-0.1, 0.0, 0.13, 0.5, 0.77, 1.0] {
            let (e, a, b) = (1e-6, weights(theta + 1e-6), weights(theta - 1e-6));
            let d = slope_weights(theta);
            for v in 0..AUX_VALUES {
                let diff = (a[v] - b[v]) / (2.0 * e);
                assert!((diff - d[v]).abs() < 1e-8, "θ = {theta}, weight {v}");
            }
        }
    }

    /// The largest error of the interpolant of `exp(t) sin(3t)` on `[0.5, 0.5 + h]` (where
    /// its 7th derivative, which sets the leading error, is not small).
    fn max_error(h: f64) -> f64 {
        let z = |t: f64| t.exp() * (3.0 * t).sin();
        let dz = |t: f64| t.exp() * ((3.0 * t).sin() + 3.0 * (3.0 * t).cos());
        let values = interpolate(z, dz, 0.5, h);
        (0..=200)
            .map(|i| {
                let theta = i as f64 / 200.0;
                (weighted_sum(&weights(theta), &values, 1, 0) - z(0.5 + theta * h)).abs()
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn the_interpolation_error_decreases_as_h_to_the_seventh() {
        // halving h divides the error by 2⁷ = 128 (degree 6 from seven conditions)
        for h in [0.2, 0.1] {
            let order = (max_error(h) / max_error(h / 2.0)).log2();
            assert!(
                (6.7..7.3).contains(&order),
                "h = {h}: observed order {order}"
            );
        }
    }
}
