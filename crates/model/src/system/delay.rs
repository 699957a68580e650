//! Systems with constant delays: delay differential equations (DDEs) and delay
//! differential-algebraic equations with a renewal (difference) part (DDAEs).
//!
//! Delayed states are passed back to back: for delays `τ_1 … τ_m` of a system with state
//! dimension `d`, `xd[(k-1)·d .. k·d]` is the state at `t − τ_k`. Linearisations are returned as
//! stacked row-major blocks `[A_0, A_1, …, A_m]`, `A_0 = ∂F/∂x(t)` and `A_k = ∂F/∂x(t − τ_k)`,
//! which is what characteristic matrices `Δ(λ) = λE − A_0 − Σ A_k e^{−λτ_k}` are built from.

use crate::system::Parameterised;

/// Constant delays `τ_k(p)` of a system.
pub trait Delays: Parameterised + Send + Sync {
    /// Number of delays m.
    fn n_delays(&self) -> usize;
    /// Writes the delays `τ_1 … τ_m` for parameters `p` into `out`.
    fn delays(&self, p: &[f64], out: &mut [f64]);
}

/// A DDE with constant delays: `x'(t) = f(x(t), x(t − τ_1), …, x(t − τ_m), p)`.
pub trait DelayVectorField: Delays {
    /// State dimension n.
    fn dim(&self) -> usize;

    /// Evaluates `dx = f(x, xd, p)`; `xd` holds the m delayed states back to back.
    fn rhs(&self, x: &[f64], xd: &[f64], p: &[f64], dx: &mut [f64]);

    /// Stacked Jacobians `[∂f/∂x, ∂f/∂x(t−τ_1), …]`: (1 + m) row-major n × n blocks.
    /// Default: central differences in the joint argument `(x, xd)`.
    fn delay_jacobians(&self, x: &[f64], xd: &[f64], p: &[f64], out: &mut [f64]) {
        let n = self.dim();
        let joint: Vec<f64> = x.iter().chain(xd).copied().collect();
        let big = joint.len();
        let mut full = vec![0.0; n * big];
        crate::system::finite_difference::jacobian(
            |y, o| self.rhs(&y[..n], &y[n..], p, o),
            &joint,
            &mut full,
        );
        split_blocks(&full, n, n, big / n, out);
    }

    /// Parameter Jacobian `∂f/∂p` (n × n_p, row-major) at `(x, xd)`. Default: central
    /// differences.
    fn param_jacobian(&self, x: &[f64], xd: &[f64], p: &[f64], jac: &mut [f64]) {
        crate::system::finite_difference::jacobian(|q, o| self.rhs(x, xd, q, o), p, jac);
    }

    /// Second directional derivative of `f` in the joint argument `X = (x, xd)`; `u` and `v` have
    /// length n(1 + m). Default: finite differences.
    fn second_derivative(
        &self,
        x: &[f64],
        xd: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
        out: &mut [f64],
    ) {
        let n = self.dim();
        let joint: Vec<f64> = x.iter().chain(xd).copied().collect();
        crate::system::finite_difference::second_derivative(
            |y, o| self.rhs(&y[..n], &y[n..], p, o),
            &joint,
            u,
            v,
            out,
        );
    }

    /// Third directional derivative `D³f(X)[u, v, w]` of `f` in the joint argument
    /// `X = (x, xd)`; the directions `[u, v, w]` have length n(1 + m) each.
    /// Default: finite differences.
    fn third_derivative(
        &self,
        x: &[f64],
        xd: &[f64],
        p: &[f64],
        [u, v, w]: [&[f64]; 3],
        out: &mut [f64],
    ) {
        let n = self.dim();
        let joint: Vec<f64> = x.iter().chain(xd).copied().collect();
        crate::system::finite_difference::third_derivative(
            |y, o| self.rhs(&y[..n], &y[n..], p, o),
            &joint,
            u,
            v,
            w,
            out,
        );
    }
}

/// A delay differential-algebraic system in semi-explicit form with a renewal part:
///
/// ```text
/// x'(t) = f(w(t), w(t − τ_1), …, p),   0 = g(w(t), w(t − τ_1), …, p),   w = (x, z),
/// ```
///
/// with n differential states x and m algebraic states z (the pipe models' f(T), Eq 37).
pub trait DelayAlgebraicSystem: Delays {
    /// Number n of differential states.
    fn dim_differential(&self) -> usize;
    /// Number m of algebraic states.
    fn dim_algebraic(&self) -> usize;

    /// Differential part: `dx = f(w, wd, p)` (length n).
    fn differential(&self, w: &[f64], wd: &[f64], p: &[f64], dx: &mut [f64]);

    /// Algebraic residual: `res = g(w, wd, p)` (length m); the solution satisfies `g = 0`.
    fn algebraic(&self, w: &[f64], wd: &[f64], p: &[f64], res: &mut [f64]);

    /// Solves `g(x, z, wd, p) = 0` for z given x and the history, starting from the z already in
    /// `w[n..]`, and writes it there. Default: Newton with the finite-difference `∂g/∂z`
    /// (at most 50 iterations, relative tolerance 1e-14). Returns the final residual norm; a model
    /// may return a scaled residual (an estimate of the error in z) instead, and says so.
    fn solve_algebraic(&self, w: &mut [f64], wd: &[f64], p: &[f64]) -> f64 {
        let n = self.dim_differential();
        let m = self.dim_algebraic();
        let mut res = vec![0.0; m];
        let mut jac = vec![0.0; m * m];
        let mut norm = f64::INFINITY;
        for _ in 0..50 {
            self.algebraic(w, wd, p, &mut res);
            norm = res.iter().fold(0.0_f64, |a, r| a.max(r.abs()));
            let zscale = w[n..].iter().fold(1.0_f64, |a, z| a.max(z.abs()));
            if norm <= 1e-14 * zscale {
                break;
            }
            let x = w[..n].to_vec();
            let z = w[n..].to_vec();
            crate::system::finite_difference::jacobian(
                |zz, o| {
                    let mut ww = x.clone();
                    ww.extend_from_slice(zz);
                    self.algebraic(&ww, wd, p, o)
                },
                &z,
                &mut jac,
            );
            match crate::system::linear::solve_dense(&mut jac, &mut res, m) {
                Some(()) => {
                    for k in 0..m {
                        w[n + k] -= res[k];
                    }
                }
                None => break,
            }
        }
        norm
    }

    /// Stacked Jacobians of `F = (f, g)` in `[w(t), w(t−τ_1), …]`: (1 + m_delays) row-major
    /// (n+m) × (n+m) blocks. Default: central differences.
    fn delay_jacobians(&self, w: &[f64], wd: &[f64], p: &[f64], out: &mut [f64]) {
        let d = self.dim_differential() + self.dim_algebraic();
        let joint: Vec<f64> = w.iter().chain(wd).copied().collect();
        let big = joint.len();
        let mut full = vec![0.0; d * big];
        crate::system::finite_difference::jacobian(
            |y, o| self.joint_residual(&y[..d], &y[d..], p, o),
            &joint,
            &mut full,
        );
        split_blocks(&full, d, d, big / d, out);
    }

    /// Parameter Jacobian of `F = (f, g)`: (n+m) × n_p, row-major. Default: central differences.
    fn param_jacobian(&self, w: &[f64], wd: &[f64], p: &[f64], jac: &mut [f64]) {
        crate::system::finite_difference::jacobian(|q, o| self.joint_residual(w, wd, q, o), p, jac);
    }

    /// `F = (f, g)` stacked: the joint residual whose derivatives give the linearisation and the
    /// normal-form coefficients.
    fn joint_residual(&self, w: &[f64], wd: &[f64], p: &[f64], out: &mut [f64]) {
        let n = self.dim_differential();
        let (a, b) = out.split_at_mut(n);
        self.differential(w, wd, p, a);
        self.algebraic(w, wd, p, b);
    }

    /// Second directional derivative of `F = (f, g)` in the joint argument `(w, wd)`.
    /// Default: finite differences.
    fn second_derivative(
        &self,
        w: &[f64],
        wd: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
        out: &mut [f64],
    ) {
        let d = self.dim_differential() + self.dim_algebraic();
        let joint: Vec<f64> = w.iter().chain(wd).copied().collect();
        crate::system::finite_difference::second_derivative(
            |y, o| self.joint_residual(&y[..d], &y[d..], p, o),
            &joint,
            u,
            v,
            out,
        );
    }

    /// Third directional derivative `D³F(W)[u, v, s]` of `F = (f, g)` in the joint argument
    /// `W = (w, wd)`; the directions `[u, v, s]` have length (n+m)(1 + m_delays) each.
    /// Default: finite differences.
    fn third_derivative(
        &self,
        w: &[f64],
        wd: &[f64],
        p: &[f64],
        [u, v, s]: [&[f64]; 3],
        out: &mut [f64],
    ) {
        let d = self.dim_differential() + self.dim_algebraic();
        let joint: Vec<f64> = w.iter().chain(wd).copied().collect();
        crate::system::finite_difference::third_derivative(
            |y, o| self.joint_residual(&y[..d], &y[d..], p, o),
            &joint,
            u,
            v,
            s,
            out,
        );
    }
}

/// Splits a row-major `rows × (cols·blocks)` matrix into `blocks` row-major `rows × cols` blocks
/// stored back to back.
pub fn split_blocks(full: &[f64], rows: usize, cols: usize, blocks: usize, out: &mut [f64]) {
    let width = cols * blocks;
    for b in 0..blocks {
        for i in 0..rows {
            for j in 0..cols {
                out[b * rows * cols + i * cols + j] = full[i * width + b * cols + j];
            }
        }
    }
}
