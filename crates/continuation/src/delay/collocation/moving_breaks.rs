//! A delayed periodic orbit corrected together with the zeros of a scalar function of it, on a
//! mesh that follows those zeros (break-aligned collocation).
//!
//! Where the solution of a DDE/DDAE has a break (a jump of a derivative) at the zeros `t_b` of a
//! scalar function `c(w, t)` of the orbit — and, carried by the delay, at `t_b + kτ/T` — the
//! collocation polynomials converge at their full order only if every break is a mesh point.
//! The zeros depend on the orbit, the orbit on the mesh; correcting the orbit on a mesh built
//! from the zeros of the previous correction leaves each break off the mesh by the change of
//! the zeros between meshes. Here the zeros are unknowns: with `x` the collocation unknowns
//! (values, T; α fixed) and `z = (t_1 … t_k)`, Newton's method solves
//!
//! ```text
//! G(x; mesh(z, T)) = 0,     c(w_x, t_i; mesh(z, T)) = 0   (i = 1 … k)
//! ```
//!
//! where `mesh(z, T)` is a caller-given mesh of a fixed number of intervals whose boundaries
//! follow the zeros and their delay copies (so it depends on T too), and `w_x` the piecewise
//! polynomial of the values x on that mesh. At the solution every break is exactly a mesh point.
//!
//! The Jacobian is bordered (Keller's block elimination, Govaerts, *Numerical Methods for
//! Bifurcations of Dynamical Equilibria*, SIAM 2000, §3.6): `A = [G_x; e_αᵀ]` is the engine's
//! sparse collocation Jacobian; the columns `∂G/∂z_i` and `∂G/∂T` through the mesh, and the
//! rows `∂c/∂(z, T)` through the mesh, are central differences in the mesh positions (step
//! [`BreakNewtonOptions::mesh_step`]); the rows `∂c/∂x` are directional central differences
//! (c is linear in the values, so they are exact up to rounding and T's contribution). One
//! factorisation of A per iteration carries the `k + 2` right-hand sides. The mesh's
//! dependence on T enters as an extra unknown `s` (the period the mesh is built with) with the
//! equation `s − T = 0`, kept exactly by every Newton step.

use super::{DelayCycleProblem, DelayedSystem};
use crate::core::error::ContinuationError;
use crate::core::linalg::{norm_inf, Lu};
use crate::cycles::{Mesh, PeriodicOrbit};
use crate::CollocationNodes;

/// The mesh of the zeros z and the period T ([`MovingBreaks::mesh`]).
pub type BreakMeshFn<'f> = &'f dyn Fn(&[f64], f64) -> Result<Mesh, ContinuationError>;

/// The zeros followed by the mesh: their initial phases, the scalar function whose zeros they
/// are, and the mesh they define.
pub struct MovingBreaks<'f> {
    /// Initial phases of the zeros in `[0, 1)`.
    pub zeros: Vec<f64>,
    /// The scalar function `c(orbit, t)` whose zeros are followed (it may read the orbit at
    /// delayed phases).
    pub condition: &'f dyn Fn(&PeriodicOrbit, f64) -> f64,
    /// The mesh for the zeros `z` and the period T; its number of intervals and degree must not
    /// depend on them.
    pub mesh: BreakMeshFn<'f>,
}

/// Options of [`correct_with_moving_breaks`]. Every default is documented on its field.
#[derive(Debug, Clone, PartialEq)]
pub struct BreakNewtonOptions {
    /// Newton iterations at most. Default 30.
    pub max_iterations: usize,
    /// Converged when the largest step is at most this times `1 + ‖x‖∞`. Default 1e-11.
    pub step_tolerance: f64,
    /// Step of the central differences in the mesh positions (phase units) and T (relative).
    /// Default 1e-7.
    pub mesh_step: f64,
}

impl Default for BreakNewtonOptions {
    fn default() -> Self {
        BreakNewtonOptions {
            max_iterations: 30,
            step_tolerance: 1e-11,
            mesh_step: 1e-7,
        }
    }
}

/// The result of [`correct_with_moving_breaks`].
#[derive(Debug, Clone, PartialEq)]
pub struct AlignedOrbit {
    /// The corrected orbit on its final mesh (the free parameter at the input value).
    pub orbit: PeriodicOrbit,
    /// The zeros of the condition on it, each a boundary of its mesh when the caller's mesh
    /// makes it one.
    pub zeros: Vec<f64>,
    /// The largest |condition| at the zeros after the last step.
    pub condition_residual: f64,
    /// Newton iterations taken.
    pub iterations: usize,
}

/// The problem's residual and the condition at the zeros for one (z, T) and one x, or their
/// derivatives in one mesh unknown ([`Corrector::mesh_columns`]).
struct Evaluation {
    residual: Vec<f64>,
    conditions: Vec<f64>,
}

/// The break-aligned Newton corrector (see the module documentation).
struct Corrector<'a, 'f, S: ?Sized> {
    sys: &'a S,
    params: Vec<f64>,
    index: usize,
    /// The phase reference (the start orbit, remeshed onto every mesh).
    start: &'a PeriodicOrbit,
    breaks: &'a MovingBreaks<'f>,
}

impl<'a, S: DelayedSystem + ?Sized> Corrector<'a, '_, S> {
    fn problem(
        &self,
        z: &[f64],
        period: f64,
    ) -> Result<DelayCycleProblem<'a, S>, ContinuationError> {
        let mesh = (self.breaks.mesh)(z, period)?;
        let reference = self.start.remesh(mesh);
        DelayCycleProblem::new(
            self.sys,
            &self.params,
            self.index,
            &reference,
            None,
            CollocationNodes::Radau,
        )
    }

    /// Residual and conditions of the values x on the mesh of (z, s).
    fn evaluate(&self, x: &[f64], z: &[f64], s: f64) -> Result<Evaluation, ContinuationError> {
        self.evaluate_on(&self.problem(z, s)?, x, z)
    }

    /// Residual and conditions of the values x on the mesh of `pr` (that of the zeros z).
    fn evaluate_on(
        &self,
        pr: &DelayCycleProblem<'_, S>,
        x: &[f64],
        z: &[f64],
    ) -> Result<Evaluation, ContinuationError> {
        if pr.unknowns() != x.len() {
            return Err(ContinuationError::InvalidInput(format!(
                "the moving mesh changed size: {} unknowns for {}",
                pr.unknowns(),
                x.len()
            )));
        }
        let mut residual = vec![0.0; pr.unknowns() - 1];
        crate::cycles::CycleCollocation::collocation_residual(pr, x, &mut residual)?;
        Ok(Evaluation {
            residual,
            conditions: self.conditions(pr, x, z),
        })
    }

    /// The mesh columns ∂(G, c)/∂z_i (i = 1 … k) and ∂(G, c)/∂s by central differences in the
    /// mesh positions (step `h`, phase units) and the mesh's period (step `h·s`, relative), at
    /// the values x (period component `tc`).
    fn mesh_columns(
        &self,
        x: &[f64],
        z: &[f64],
        tc: usize,
        h: f64,
    ) -> Result<Vec<Evaluation>, ContinuationError> {
        let k = z.len();
        (0..=k)
            .map(|j| {
                let h = if j < k { h } else { h * x[tc] };
                let shifted = |sign: f64| {
                    let mut zs = z.to_vec();
                    let mut s = x[tc];
                    if j < k {
                        zs[j] += sign * h;
                    } else {
                        s += sign * h;
                    }
                    self.evaluate(x, &zs, s)
                };
                let (plus, minus) = (shifted(1.0)?, shifted(-1.0)?);
                let diff = |a: &[f64], b: &[f64]| -> Vec<f64> {
                    a.iter().zip(b).map(|(p, m)| (p - m) / (2.0 * h)).collect()
                };
                Ok(Evaluation {
                    residual: diff(&plus.residual, &minus.residual),
                    conditions: diff(&plus.conditions, &minus.conditions),
                })
            })
            .collect()
    }

    fn conditions(&self, pr: &DelayCycleProblem<'_, S>, x: &[f64], z: &[f64]) -> Vec<f64> {
        let orbit = pr.unpack(x);
        z.iter()
            .map(|&t| (self.breaks.condition)(&orbit, t))
            .collect()
    }
}

/// Corrects `start` (a periodic orbit of `sys` at parameters `params`, the free parameter
/// `index` held at `params[index]`) together with the zeros of `breaks.condition`, on the mesh
/// `breaks.mesh(z, T)` that follows them (see the module documentation).
pub fn correct_with_moving_breaks<S: DelayedSystem + ?Sized>(
    sys: &S,
    params: &[f64],
    index: usize,
    start: &PeriodicOrbit,
    breaks: &MovingBreaks<'_>,
    o: &BreakNewtonOptions,
) -> Result<AlignedOrbit, ContinuationError> {
    let corrector = Corrector {
        sys,
        params: params.to_vec(),
        index,
        start,
        breaks,
    };
    let k = breaks.zeros.len();
    let mut z = breaks.zeros.clone();
    let alpha = params[index];
    let first = corrector.problem(&z, start.period)?;
    let mut x = first.pack(&start.remesh(first.mesh().clone()), alpha)?;
    let tc = first.period_component();
    let nu = x.len();
    let mut border = vec![0.0; nu];
    border[tc + 1] = 1.0;
    let mut step = f64::INFINITY;
    for iteration in 1..=o.max_iterations {
        let pr = corrector.problem(&z, x[tc])?;
        let here = corrector.evaluate_on(&pr, &x, &z)?;
        let mesh_columns = corrector.mesh_columns(&x, &z, tc, o.mesh_step)?;
        let with_border = |v: &[f64]| -> Vec<f64> { v.iter().copied().chain([0.0]).collect() };
        let mut rhs = vec![with_border(
            &here.residual.iter().map(|g| -g).collect::<Vec<_>>(),
        )];
        rhs.extend(mesh_columns.iter().map(|g| with_border(&g.residual)));
        let refs: Vec<&[f64]> = rhs.iter().map(|r| r.as_slice()).collect();
        let sols = pr.sparse_solve_many(&x, &border, &refs)?;
        // ∂c/∂x along each solution by directional central differences
        let along = |v: &[f64]| -> Vec<f64> {
            let size = norm_inf(v);
            if size == 0.0 {
                return vec![0.0; k];
            }
            let h = 1e-6 * (1.0 + x[tc].abs()) / size;
            let moved = |sign: f64| -> Vec<f64> {
                let xs: Vec<f64> = x.iter().zip(v).map(|(a, b)| a + sign * h * b).collect();
                corrector.conditions(&pr, &xs, &z)
            };
            let (p, m) = (moved(1.0), moved(-1.0));
            p.iter().zip(&m).map(|(a, b)| (a - b) / (2.0 * h)).collect()
        };
        // the (k + 1) × (k + 1) system of the extra unknowns y = (dz, ds):
        // (D − C X) y = −e − C X0 for the conditions, y_s + Σ_j X_j[T] y_j = X0[T]
        let n = k + 1;
        let c0 = along(&sols[0]);
        let cx: Vec<Vec<f64>> = sols[1..].iter().map(|s| along(s)).collect();
        let mut a = vec![0.0; n * n];
        let mut b = vec![0.0; n];
        for i in 0..k {
            for j in 0..n {
                a[i * n + j] = mesh_columns[j].conditions[i] - cx[j][i];
            }
            b[i] = -here.conditions[i] - c0[i];
        }
        for j in 0..n {
            a[k * n + j] = sols[1 + j][tc];
        }
        a[k * n + k] += 1.0;
        b[k] = sols[0][tc];
        let y = Lu::new(&a, n, "moving-break Schur complement")?.solve(&b);
        let dx: Vec<f64> = (0..nu)
            .map(|r| sols[0][r] - (0..n).map(|j| sols[1 + j][r] * y[j]).sum::<f64>())
            .collect();
        x.iter_mut().zip(&dx).for_each(|(a, d)| *a += d);
        z.iter_mut().zip(&y[..k]).for_each(|(a, d)| *a += d);
        step = norm_inf(&dx).max(norm_inf(&y[..k]));
        let size = norm_inf(&x);
        if step <= o.step_tolerance * (1.0 + size) {
            let pr = corrector.problem(&z, x[tc])?;
            let conditions = corrector.conditions(&pr, &x, &z);
            return Ok(AlignedOrbit {
                orbit: pr.unpack(&x),
                zeros: z,
                condition_residual: norm_inf(&conditions),
                iterations: iteration,
            });
        }
    }
    let last = corrector.evaluate(&x, &z, x[tc])?;
    Err(ContinuationError::NewtonFailed {
        iterations: o.max_iterations,
        residual: norm_inf(&last.residual).max(norm_inf(&last.conditions)),
        step,
    })
}
