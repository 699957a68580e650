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
    /// Whether the equations, events and resets of a delay-algebraic system read the
    /// differential components `x(t − τ_k)` of its delayed arguments `w(t − τ_k) = (x, z)`
    /// (default `true`). A system that reads only the delayed algebraic state `z(t − τ_k)`
    /// returns `false`: its integrator then evaluates only z from the stored history, and the
    /// differential slots of the delayed arguments hold NaN after the first delay interval (so
    /// that a read of them shows). Only the DDAE solvers use it; a DDE reads its whole state.
    fn reads_delayed_differential(&self) -> bool {
        true
    }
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

    /// The time derivative `dz = z'` of the algebraic states along a solution, by the implicit
    /// function theorem applied to `0 = g(x, z, w(t−τ))`:
    /// `g_z z' = −(g_x x' + Σ_k g_{w_k} w'(t−τ_k))`, given the full state `w` (z solved), the
    /// delayed states `wd`, `dx = x'` (the differential part at `w`) and `wd_slope`, the time
    /// derivatives of the delayed states. Default: the central difference of
    /// [`DelayAlgebraicSystem::solve_algebraic`] along the direction `(x', w'(t−τ))`
    /// ([`algebraic_slope_by_differences`]).
    fn algebraic_slope(
        &self,
        w: &[f64],
        wd: &[f64],
        slopes: AlgebraicSlopeInput<'_>,
        p: &[f64],
        dz: &mut [f64],
    ) {
        algebraic_slope_by_differences(
            |ww, wwd| {
                self.solve_algebraic(ww, wwd, p);
            },
            self.dim_differential(),
            (w, wd),
            slopes,
            dz,
        );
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

/// The time derivatives an algebraic slope is computed from (see
/// [`DelayAlgebraicSystem::algebraic_slope`]): `dx = x'` and `wd_slope = w'(t − τ_k)` back to
/// back.
#[derive(Debug, Clone, Copy)]
pub struct AlgebraicSlopeInput<'a> {
    /// The derivative of the differential states (length n).
    pub dx: &'a [f64],
    /// The derivatives of the delayed full states (length (n + m)·m_delays).
    pub wd_slope: &'a [f64],
}

/// `z'` by the central difference `(z(s + ε) − z(s − ε)) / 2ε` of the algebraic solution
/// `z(s)` of `solve(w(s), wd(s))` along `x(s) = x + s x'`, `wd(s) = wd + s w'(t−τ)`, with
/// `ε = 1e-5 (1 + ‖(w, wd)‖∞) / ‖(x', w'(t−τ))‖∞` (error O(ε²)); `z' = 0` when the direction
/// is zero. `solve` writes the solved z into `w[n..]`, starting from the z given there.
pub fn algebraic_slope_by_differences<S: FnMut(&mut [f64], &[f64])>(
    mut solve: S,
    n: usize,
    (w, wd): (&[f64], &[f64]),
    slopes: AlgebraicSlopeInput<'_>,
    dz: &mut [f64],
) {
    let size = |v: &[f64]| v.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
    let reach = size(slopes.dx).max(size(slopes.wd_slope));
    // a zero (or non-finite) direction: nothing moves
    if reach.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        dz.iter_mut().for_each(|v| *v = 0.0);
        return;
    }
    let eps = 1e-5 * (1.0 + size(w).max(size(wd))) / reach;
    let shifted = |sign: f64| {
        let mut ww = w.to_vec();
        for (v, d) in ww[..n].iter_mut().zip(slopes.dx) {
            *v += sign * eps * d;
        }
        let wwd: Vec<f64> = wd
            .iter()
            .zip(slopes.wd_slope)
            .map(|(v, d)| v + sign * eps * d)
            .collect();
        (ww, wwd)
    };
    let (mut wp, wdp) = shifted(1.0);
    solve(&mut wp, &wdp);
    let (mut wm, wdm) = shifted(-1.0);
    solve(&mut wm, &wdm);
    for (k, out) in dz.iter_mut().enumerate() {
        *out = (wp[n + k] - wm[n + k]) / (2.0 * eps);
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
