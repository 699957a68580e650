//! Floquet multipliers of a delayed periodic orbit from the discretised monodromy operator
//! (DDE-BIFTOOL's `mult_app`), its trivial mode and the deflated non-trivial multipliers.
//!
//! With `θ = max_k τ_k/T`, the history segment `[−θ, 0]` is covered by the H intervals of the
//! periodically extended mesh that intersect it (H > N when τ > T). The linearised collocation
//! equations on `[0, 1]` map the values of a history on these intervals to the solution on
//! `[0, 1]` (solved interval by interval: each delayed time lies before its collocation point,
//! so the system is block lower triangular), and the values on the H intervals before `t = 1`
//! form the new history (for τ > T partly a shift of the old one). This linear map is the
//! discretised monodromy operator; its eigenvalues approximate the Floquet multipliers. One of
//! them is 1 (the trivial multiplier); its computed distance from 1 is reported as a diagnostic.
//!
//! # The trivial mode and deflation
//!
//! The orbit's derivative `v = ẇ` on the history intervals is the eigenvector of the monodromy
//! operator M for the trivial multiplier 1 (differentiate `w(t + s)` in s), known to the
//! discretisation's order from the collocation polynomials. Near a fold of cycles a second
//! multiplier approaches 1 and the pair forms (nearly) a Jordan block; the eigenvalue problem of
//! the double multiplier is then ill-conditioned: a discretisation error ε of M moves the computed
//! eigenvalue nearest 1 by `O(√ε)` (Golub & Van Loan, *Matrix Computations*, 4th ed., §7.2.2), so
//! `|μ_trivial − 1|` grows there although the discretisation is no worse. Two well-conditioned
//! replacements:
//!
//! * the **eigen-residual** `ρ = ‖M v − v‖₂ / ‖v‖₂` of the known vector: a backward error of
//!   (M, 1, v), which converges at the order of the collocation polynomials' derivative (`O(h^m)`)
//!   and does not degrade at a fold;
//! * the **deflated multipliers**: with the Householder reflector H mapping v to a multiple of
//!   `e₁` (Golub & Van Loan §5.1.2), `H M H = [[μ, bᵀ], [r, A]]` where `r = 0` if v is an exact
//!   eigenvector (`‖r‖₂ ≤ ρ ‖v‖₂`-sized otherwise); the eigenvalues of the `(n − 1) × (n − 1)` block A
//!   are then exactly the other eigenvalues of M (orthogonal deflation, Golub & Van Loan
//!   §7.4.1 / Saad, *Numerical Methods for Large Eigenvalue Problems*, §4.2). Near a fold the
//!   fold's own multiplier is a simple eigenvalue of A and is computed to `O(ρ)`.

use super::{ContinuationError, DelayCycleProblem, DelayedSystem, CACHE_SIZE};
use crate::core::linalg::{eigenvalues, floquet_multipliers};
use crate::cycles::tables::lagrange;
use num_complex::Complex64;

/// The well-conditioned Floquet check of a cycle (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct DeflatedFloquet {
    /// `ρ = ‖M v − v‖₂ / ‖v‖₂` of the trivial mode v = ẇ on the history intervals.
    pub eigen_residual: f64,
    /// The eigenvalues of M deflated by v (the non-trivial multipliers), by decreasing modulus.
    pub multipliers: Vec<Complex64>,
    /// All eigenvalues of M by decreasing modulus (the trivial one included).
    pub full_multipliers: Vec<Complex64>,
    /// Index of the trivial multiplier in `full_multipliers` (the closest to 1).
    pub trivial: usize,
}

impl DeflatedFloquet {
    /// `|μ_trivial − 1|` of the full eigenvalue set (ill-conditioned near a fold: a diagnostic).
    pub fn trivial_multiplier_error(&self) -> f64 {
        self.full_multipliers
            .get(self.trivial)
            .map_or(f64::NAN, |z| (z - 1.0).norm())
    }
}

/// `‖M v − v‖₂ / ‖v‖₂` for the row-major n × n matrix M.
fn eigen_residual(mono: &[f64], n: usize, v: &[f64]) -> f64 {
    let r2: f64 = (0..n)
        .map(|i| {
            let mv: f64 = mono[i * n..(i + 1) * n]
                .iter()
                .zip(v)
                .map(|(a, b)| a * b)
                .sum();
            (mv - v[i]).powi(2)
        })
        .sum();
    let v2: f64 = v.iter().map(|x| x * x).sum();
    (r2 / v2).sqrt()
}

/// The trailing `(n − 1) × (n − 1)` block A of `H M H` with the Householder reflector
/// `H = I − β w wᵀ`, `w = v + sign(v₁) ‖v‖ e₁`, `β = 2 / wᵀw` (so `H v = −sign(v₁) ‖v‖ e₁`).
pub(crate) fn deflate(mono: &[f64], n: usize, v: &[f64]) -> Vec<f64> {
    let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let mut w = v.to_vec();
    w[0] += if v[0] >= 0.0 { norm } else { -norm };
    let beta = 2.0 / w.iter().map(|x| x * x).sum::<f64>();
    // C = M H = M − β (M w) wᵀ
    let mw: Vec<f64> = (0..n)
        .map(|i| {
            mono[i * n..(i + 1) * n]
                .iter()
                .zip(&w)
                .map(|(a, b)| a * b)
                .sum()
        })
        .collect();
    let mut c = mono.to_vec();
    for i in 0..n {
        let f = beta * mw[i];
        for (cij, wj) in c[i * n..(i + 1) * n].iter_mut().zip(&w) {
            *cij -= f * wj;
        }
    }
    // H C = C − β w (Cᵀ w)ᵀ; keep rows and columns 1..n
    let mut ctw = vec![0.0; n];
    for i in 0..n {
        for (o, cij) in ctw.iter_mut().zip(&c[i * n..(i + 1) * n]) {
            *o += w[i] * cij;
        }
    }
    let k = n - 1;
    let mut a = vec![0.0; k * k];
    for i in 1..n {
        let f = beta * w[i];
        for j in 1..n {
            a[(i - 1) * k + j - 1] = c[i * n + j] - f * ctw[j];
        }
    }
    a
}

impl<S: DelayedSystem + ?Sized> DelayCycleProblem<'_, S> {
    /// The number H of intervals of the periodically extended mesh covering the history
    /// `[−θ, 0]`, `θ = max_k τ_k / T`.
    pub(super) fn history_intervals(&self, theta: f64) -> usize {
        let nt = self.mesh.ntst;
        let mut hcount = 0usize;
        loop {
            let q = -(hcount as i64) - 1;
            let j = q.rem_euclid(nt as i64) as usize;
            let left = self.mesh.t[j] + q.div_euclid(nt as i64) as f64;
            hcount += 1;
            if left <= -theta + 1e-14 {
                return hcount;
            }
        }
    }

    /// `θ = max_k τ_k / T` at u.
    pub(super) fn history_length(&self, u: &[f64]) -> f64 {
        let p = self.params_at(u);
        let mut tau = vec![0.0; self.sys.n_delays()];
        self.sys.delays(&p, &mut tau);
        tau.iter().fold(0.0_f64, |a, b| a.max(*b)) / u[self.period_component()]
    }

    /// The discretised monodromy operator at u (see the module docs): a square row-major matrix
    /// acting on the history values, and its dimension.
    pub fn monodromy(&self, u: &[f64]) -> Result<(Vec<f64>, usize), ContinuationError> {
        let cols = self.history_size(u);
        let mut identity = vec![0.0; cols * cols];
        for r in 0..cols {
            identity[r * cols + r] = 1.0;
        }
        Ok((self.propagate_histories(u, identity, cols)?, cols))
    }

    /// The number of history values (points × d) the monodromy operator at u acts on.
    fn history_size(&self, u: &[f64]) -> usize {
        let hcount = self.history_intervals(self.history_length(u));
        (hcount * self.mesh.ncol + 1) * self.d
    }

    /// `M V` for the `k` histories in the columns of the row-major `(history values) × k` matrix
    /// `histories` ([`DelayCycleProblem::monodromy`] is `M I`): the linearised collocation
    /// equations solved interval by interval (block forward substitution) from the history
    /// values, and the values on the last H intervals of `[0, 1]`. One history (k = 1) costs
    /// one small solve per interval instead of the whole operator.
    pub fn propagate_histories(
        &self,
        u: &[f64],
        histories: Vec<f64>,
        k: usize,
    ) -> Result<Vec<f64>, ContinuationError> {
        self.monodromy_factors(u)?.apply(&histories, k)
    }

    /// The Floquet multipliers at u by decreasing modulus, with the index of the trivial one
    /// (the closest to 1).
    pub fn multipliers(&self, u: &[f64]) -> Result<(Vec<Complex64>, usize), ContinuationError> {
        if let Ok(g) = self.cache.lock() {
            if let Some((_, ev, tr)) = g.iter().rev().find(|c| c.0 == u) {
                return Ok((ev.clone(), *tr));
            }
        }
        let (mono, size) = self.monodromy(u)?;
        let (ev, trivial) = floquet_multipliers(&mono, size)?;
        if let Ok(mut g) = self.cache.lock() {
            if g.len() >= CACHE_SIZE {
                g.remove(0);
            }
            g.push((u.to_vec(), ev.clone(), trivial));
        }
        Ok((ev, trivial))
    }

    /// The trivial mode at u: the orbit's derivative `dw/dt` (t ∈ [0, 1]) at the history points
    /// of [`DelayCycleProblem::monodromy`], from the collocation polynomials (at a mesh point the
    /// mean of the two one-sided derivatives).
    pub fn trivial_mode(&self, u: &[f64]) -> Vec<f64> {
        let (nt, m, d) = (self.mesh.ntst, self.mesh.ncol, self.d);
        let hcount = self.history_intervals(self.history_length(u));
        let orbit = self.unpack(u);
        // L_i'(l/m), row l
        let mut der = vec![0.0; (m + 1) * (m + 1)];
        let mut val = vec![0.0; m + 1];
        for l in 0..=m {
            lagrange(
                m,
                l as f64 / m as f64,
                &mut val,
                &mut der[l * (m + 1)..(l + 1) * (m + 1)],
            );
        }
        let derivative = |j: usize, l: usize, out: &mut [f64]| {
            let h = self.mesh.h(j);
            for (i, c) in der[l * (m + 1)..(l + 1) * (m + 1)].iter().enumerate() {
                let x = orbit.point(j * m + i);
                for (o, xi) in out.iter_mut().zip(x) {
                    *o += c * xi / h;
                }
            }
        };
        let hp = hcount * m + 1;
        let period_points = (nt * m) as i64;
        let mut v = vec![0.0; hp * d];
        for (r, out) in v.chunks_exact_mut(d).enumerate() {
            let k = (r as i64 - (hcount * m) as i64).rem_euclid(period_points) as usize;
            let (j, l) = (k / m, k % m);
            if l == 0 {
                let mut left = vec![0.0; d];
                derivative((j + nt - 1) % nt, m, &mut left);
                derivative(j, 0, out);
                for (o, a) in out.iter_mut().zip(&left) {
                    *o = 0.5 * (*o + a);
                }
            } else {
                derivative(j, l, out);
            }
        }
        v
    }

    /// The eigen-residual `‖M v − v‖₂ / ‖v‖₂` of the trivial mode at u alone (no eigenvalues;
    /// M v by [`DelayCycleProblem::propagate_histories`], without forming M).
    pub fn trivial_mode_residual(&self, u: &[f64]) -> Result<f64, ContinuationError> {
        let v = self.trivial_mode(u);
        let mv = self.propagate_histories(u, v.clone(), 1)?;
        let r2: f64 = mv.iter().zip(&v).map(|(a, b)| (a - b).powi(2)).sum();
        let v2: f64 = v.iter().map(|x| x * x).sum();
        Ok((r2 / v2).sqrt())
    }

    /// The well-conditioned Floquet check at u (see the module docs): the eigen-residual of the
    /// trivial mode, the deflated multipliers and the full eigenvalue set.
    pub fn deflated_floquet(&self, u: &[f64]) -> Result<DeflatedFloquet, ContinuationError> {
        let (mono, n) = self.monodromy(u)?;
        let v = self.trivial_mode(u);
        if v.len() != n || !v.iter().any(|x| *x != 0.0) {
            return Err(ContinuationError::InvalidInput(
                "the orbit is constant: no trivial Floquet mode".into(),
            ));
        }
        let (full_multipliers, trivial) = floquet_multipliers(&mono, n)?;
        let mut multipliers = eigenvalues(&deflate(&mono, n, &v), n - 1)?;
        multipliers.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
        Ok(DeflatedFloquet {
            eigen_residual: eigen_residual(&mono, n, &v),
            multipliers,
            full_multipliers,
            trivial,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn householder_deflation_keeps_the_other_eigenvalues() {
        // M = S diag(1, 0.5, -0.25) S⁻¹ with S upper unitriangular: v = S e₁ = e₁ + ... is the
        // eigenvector of 1; the deflated block has eigenvalues 0.5 and -0.25 exactly
        let s = [1.0, 2.0, -1.0, 0.0, 1.0, 3.0, 0.0, 0.0, 1.0];
        let s_inv = [1.0, -2.0, 7.0, 0.0, 1.0, -3.0, 0.0, 0.0, 1.0];
        let dg = [1.0, 0.5, -0.25];
        let mut m = [0.0; 9];
        for i in 0..3 {
            for j in 0..3 {
                m[i * 3 + j] = (0..3)
                    .map(|k| s[i * 3 + k] * dg[k] * s_inv[k * 3 + j])
                    .sum();
            }
        }
        let v = [2.0, 0.0, 0.0];
        assert!(eigen_residual(&m, 3, &v) < 1e-15);
        let mut ev = eigenvalues(&deflate(&m, 3, &v), 2).unwrap();
        ev.sort_by(|a, b| b.re.total_cmp(&a.re));
        assert!(
            (ev[0] - 0.5).norm() < 1e-14 && (ev[1] + 0.25).norm() < 1e-14,
            "{ev:?}"
        );
        // a Jordan block at 1 ⊕ 0.3: the deflated block keeps the double 1 once, simple
        let j = [1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.3];
        let mut ev = eigenvalues(&deflate(&j, 3, &[1.0, 0.0, 0.0]), 2).unwrap();
        ev.sort_by(|a, b| b.re.total_cmp(&a.re));
        assert!(
            (ev[0] - 1.0).norm() < 1e-14 && (ev[1] - 0.3).norm() < 1e-14,
            "{ev:?}"
        );
    }
}
