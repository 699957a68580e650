//! The trivial Floquet mode of a delayed periodic orbit checked by time integration: a second
//! method for the monodromy operator that is not limited by the collocation mesh.
//!
//! Along a periodic orbit `w*(t)` of `E w' = F(w, w(t − τ_1), …, α)` (`E = diag(I_n, 0)`, real
//! time, period T) the linearised system is the non-autonomous DDAE
//!
//! ```text
//! δx'(t) = [A_0(t) δw(t) + Σ_k A_k(t) δw(t − τ_k)]_{1..n}
//! 0      = [A_0(t) δw(t) + Σ_k A_k(t) δw(t − τ_k)]_{n+1..d},   A_k(t) = ∂F/∂w(t − τ_k) at w*
//! ```
//!
//! ([`LinearisedAlongOrbit`], made autonomous by a clock component `s' = 1` so that
//! prv-integrate's adaptive DDAE stepper solves it: its error control shortens the steps at the
//! kinks of the coefficients, and it hits the breaking points of the renewal part). The
//! monodromy operator M maps a history on `[−τ_max, 0]` to the solution on `[T − τ_max, T]`.
//! Differentiating `w*(t + σ)` in σ shows that `v = ẇ*` solves the linearised system, so
//! `M v = v` (the trivial multiplier 1). For a computed orbit with defect
//! `r = E ẇ − F(w, w_τ)`, `v = ẇ` solves the linearised system up to the forcing `ṙ`, and
//!
//! ```text
//! ρ = ‖M v − v‖₂ / ‖v‖₂     (samples of the last τ_max of the period)
//! ```
//!
//! measures the orbit's defect (plus the integration error, which the tolerance controls),
//! whatever mesh the orbit was computed on. [`integrated_trivial_mode_residual`] computes it.

use super::collocation::DelayedSystem;
use crate::core::error::ContinuationError;
use crate::cycles::PeriodicOrbit;
use prv_integrate::{solve_ddae, Method, NoObserver, SolverOptions, Storage};
use prv_model::{DelayAlgebraicSystem, Delays, Parameterised};

/// The linearisation of a [`DelayedSystem`] along a periodic orbit (see the module docs), as a
/// [`DelayAlgebraicSystem`] with the state `(δx, s, δz)`: the n differential perturbations, the
/// clock s (real time, `s' = 1`) and the d − n algebraic ones. Its parameter vector is unused
/// (the orbit's parameters are fixed on construction).
pub struct LinearisedAlongOrbit<'a, S: ?Sized> {
    sys: &'a S,
    orbit: &'a PeriodicOrbit,
    params: Vec<f64>,
    tau: Vec<f64>,
}

impl<'a, S: DelayedSystem + ?Sized> LinearisedAlongOrbit<'a, S> {
    /// The linearisation of `sys` at parameters `params` along `orbit` (phase t ∈ [0, 1], period
    /// `orbit.period`).
    pub fn new(
        sys: &'a S,
        orbit: &'a PeriodicOrbit,
        params: &[f64],
    ) -> Result<Self, ContinuationError> {
        if orbit.dim != sys.dim() || params.len() != sys.parameter_names().len() {
            return Err(ContinuationError::InvalidInput(format!(
                "orbit of dimension {} and {} parameters for a system of dimension {} with {}",
                orbit.dim,
                params.len(),
                sys.dim(),
                sys.parameter_names().len()
            )));
        }
        let mut tau = vec![0.0; sys.n_delays()];
        sys.delays(params, &mut tau);
        Ok(LinearisedAlongOrbit {
            sys,
            orbit,
            params: params.to_vec(),
            tau,
        })
    }

    /// The stacked Jacobians `[A_0, A_1, …]` of F on the orbit at real time `s`.
    fn coefficients(&self, s: f64) -> Vec<f64> {
        let d = self.sys.dim();
        let period = self.orbit.period;
        let mut w = vec![0.0; d];
        self.orbit.eval(s / period, &mut w);
        let mut wd = vec![0.0; d * self.tau.len()];
        for (k, chunk) in wd.chunks_exact_mut(d).enumerate() {
            self.orbit.eval((s - self.tau[k]) / period, chunk);
        }
        let mut jac = vec![0.0; d * d * (1 + self.tau.len())];
        self.sys.jacobians(&w, &wd, &self.params, &mut jac);
        jac
    }

    /// The perturbation δw (length d) of the state `(δx, s, δz)` of this system.
    fn perturbation(&self, state: &[f64], out: &mut [f64]) {
        let n = self.sys.differential_dim();
        out[..n].copy_from_slice(&state[..n]);
        out[n..].copy_from_slice(&state[n + 1..]);
    }

    /// `A_0 δw + Σ_k A_k δw(t − τ_k)` (length d) at the state `w` with delayed states `wd`.
    fn linear_part(&self, w: &[f64], wd: &[f64], jac: &[f64], out: &mut [f64]) {
        let d = self.sys.dim();
        let mut dw = vec![0.0; d];
        out.iter_mut().for_each(|o| *o = 0.0);
        for block in 0..=self.tau.len() {
            let state = if block == 0 {
                w
            } else {
                &wd[(block - 1) * (d + 1)..block * (d + 1)]
            };
            self.perturbation(state, &mut dw);
            let a = &jac[block * d * d..(block + 1) * d * d];
            for (i, o) in out.iter_mut().enumerate() {
                *o += a[i * d..(i + 1) * d]
                    .iter()
                    .zip(&dw)
                    .map(|(x, y)| x * y)
                    .sum::<f64>();
            }
        }
    }
}

impl<S: DelayedSystem + ?Sized> Parameterised for LinearisedAlongOrbit<'_, S> {
    fn parameter_names(&self) -> &[&'static str] {
        &[]
    }
}

impl<S: DelayedSystem + ?Sized> Delays for LinearisedAlongOrbit<'_, S> {
    fn n_delays(&self) -> usize {
        self.tau.len()
    }
    fn delays(&self, _p: &[f64], out: &mut [f64]) {
        out.copy_from_slice(&self.tau);
    }
}

impl<S: DelayedSystem + ?Sized> DelayAlgebraicSystem for LinearisedAlongOrbit<'_, S> {
    fn dim_differential(&self) -> usize {
        self.sys.differential_dim() + 1
    }
    fn dim_algebraic(&self) -> usize {
        self.sys.dim() - self.sys.differential_dim()
    }
    fn differential(&self, w: &[f64], wd: &[f64], _p: &[f64], dx: &mut [f64]) {
        let n = self.sys.differential_dim();
        let mut lin = vec![0.0; self.sys.dim()];
        self.linear_part(w, wd, &self.coefficients(w[n]), &mut lin);
        dx[..n].copy_from_slice(&lin[..n]);
        dx[n] = 1.0;
    }
    fn algebraic(&self, w: &[f64], wd: &[f64], _p: &[f64], res: &mut [f64]) {
        let n = self.sys.differential_dim();
        let mut lin = vec![0.0; self.sys.dim()];
        self.linear_part(w, wd, &self.coefficients(w[n]), &mut lin);
        res.copy_from_slice(&lin[n..]);
    }
    /// The algebraic part is linear in δz: one solve with `∂g/∂z` of the orbit at the clock's
    /// time. Returns the residual after the solve.
    fn solve_algebraic(&self, w: &mut [f64], wd: &[f64], _p: &[f64]) -> f64 {
        let (n, d) = (self.sys.differential_dim(), self.sys.dim());
        let m = d - n;
        let jac = self.coefficients(w[n]);
        let mut lin = vec![0.0; d];
        self.linear_part(w, wd, &jac, &mut lin);
        let mut gz: Vec<f64> = (n..d)
            .flat_map(|i| jac[i * d + n..i * d + d].iter().copied())
            .collect();
        let mut rhs = lin[n..].to_vec();
        if prv_model::linear::solve_dense(&mut gz, &mut rhs, m).is_none() {
            return f64::INFINITY;
        }
        for (z, dz) in w[n + 1..].iter_mut().zip(&rhs) {
            *z -= dz;
        }
        self.linear_part(w, wd, &jac, &mut lin);
        let scale = w[n + 1..].iter().fold(1.0_f64, |a, z| a.max(z.abs()));
        lin[n..].iter().fold(0.0_f64, |a, r| a.max(r.abs())) / scale
    }
}

/// How [`integrated_trivial_mode_residual`] integrates and samples. Every default is documented
/// on its field.
#[derive(Debug, Clone, PartialEq)]
pub struct IntegratedCheckOptions {
    /// Relative tolerance of the DDAE solve (DOP853). Default 1e-10.
    pub rtol: f64,
    /// Absolute tolerance, relative to the largest component of the trivial mode. Default 1e-12.
    pub atol: f64,
    /// Equidistant samples of the last τ_max of the period at which M v and v are compared.
    /// Default 200.
    pub samples: usize,
}

impl Default for IntegratedCheckOptions {
    fn default() -> Self {
        IntegratedCheckOptions {
            rtol: 1e-10,
            atol: 1e-12,
            samples: 200,
        }
    }
}

/// The check of [`integrated_trivial_mode_residual`].
#[derive(Debug, Clone, PartialEq)]
pub struct IntegratedCheck {
    /// `ρ = ‖M v − v‖₂ / ‖v‖₂` over the samples.
    pub eigen_residual: f64,
    /// Accepted steps of the integration.
    pub steps: u64,
}

/// `ρ = ‖M v − v‖₂/‖v‖₂` of the trivial mode `v = ẇ` of `orbit` (a periodic orbit of `sys` at
/// `params`), with M v by integration of the linearised system over one period from the
/// history v (see the module docs): `v` and `M v` compared at `o.samples` equidistant times of
/// the last τ_max of the period (all d components). Needs `0 < τ_max ≤ T` (for longer delays the
/// last τ_max of the period would reach back into the history itself).
pub fn integrated_trivial_mode_residual<S: DelayedSystem + ?Sized>(
    sys: &S,
    orbit: &PeriodicOrbit,
    params: &[f64],
    o: &IntegratedCheckOptions,
) -> Result<IntegratedCheck, ContinuationError> {
    let lin = LinearisedAlongOrbit::new(sys, orbit, params)?;
    let (n, d, period) = (sys.differential_dim(), sys.dim(), orbit.period);
    let tau_max = lin.tau.iter().fold(0.0_f64, |a, b| a.max(*b));
    if !(tau_max > 0.0 && tau_max <= period) || o.samples < 2 {
        return Err(ContinuationError::InvalidInput(format!(
            "the integrated check needs 0 < τ_max ≤ T and 2 samples (τ_max = {tau_max}, T = \
             {period}, {} samples)",
            o.samples
        )));
    }
    let trivial = |t: f64, out: &mut [f64]| {
        let mut v = vec![0.0; d];
        // the trivial mode v = ẇ in real time
        orbit.derivative(t / period, &mut v);
        v.iter_mut().for_each(|x| *x /= period);
        out[..n].copy_from_slice(&v[..n]);
        out[n] = t;
        out[n + 1..].copy_from_slice(&v[n..]);
    };
    let mut scratch = vec![0.0; d + 1];
    let scale = (0..o.samples).fold(0.0_f64, |a, i| {
        trivial(period * i as f64 / o.samples as f64, &mut scratch);
        scratch
            .iter()
            .enumerate()
            .filter(|(k, _)| *k != n)
            .fold(a, |a, (_, x)| a.max(x.abs()))
    });
    let opts = SolverOptions {
        storage: Storage::Dense,
        ..SolverOptions::with(Method::Dop853, o.rtol, o.atol * scale)
    };
    let traj = solve_ddae(&lin, &[], &trivial, (0.0, period), &opts, &mut NoObserver)?;
    let (mut mv, mut v) = (vec![0.0; d + 1], vec![0.0; d + 1]);
    let (mut r2, mut v2) = (0.0, 0.0);
    for i in 0..o.samples {
        let t = period - tau_max * i as f64 / (o.samples - 1) as f64;
        traj.eval(t, &mut mv)?;
        trivial(t, &mut v);
        for k in (0..=d).filter(|&k| k != n) {
            r2 += (mv[k] - v[k]).powi(2);
            v2 += v[k] * v[k];
        }
    }
    Ok(IntegratedCheck {
        eigen_residual: (r2 / v2).sqrt(),
        steps: traj.stats.accepted,
    })
}
