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
//! factorisation of A per iteration carries the `k + 2` right-hand sides; with
//! [`BreakNewtonOptions::chord_contraction`] the factorisation, the mesh columns' solutions and
//! the mesh rows of an earlier iterate are kept while the steps contract (the chord method,
//! Deuflhard, *Newton Methods for Nonlinear Problems*, Springer 2004, §2.1.4), also from one
//! orbit to the next ([`BreakJacobian`]). The mesh's
//! dependence on T enters as an extra unknown `s` (the period the mesh is built with) with the
//! equation `s − T = 0`, kept exactly by every Newton step.

use super::{DelayCycleProblem, DelayedSystem, SweepFactors};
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
    /// The chord method: the Jacobian of an earlier iterate (or of an earlier orbit,
    /// [`BreakJacobian`]) is kept while each step is at most this times the step before; a
    /// larger step is taken and the Jacobian is rebuilt at the next iterate, a step larger
    /// than the step before is discarded. 0: Newton's method (a Jacobian every iteration).
    /// Default 0.5 (a Jacobian costs about as much as eight chord iterations on the Fig 10
    /// meshes).
    pub chord_contraction: f64,
    /// Newton's method is taken to diverge, and the correction fails, when a step exceeds this
    /// times `1 + ‖x‖∞` (0: never). Default 0.05 (the corrections of the Fig 10 cycles that
    /// converge take steps of at most 1e-3 of it; one that diverges grows without bound, and its
    /// forward sweeps lose their accuracy).
    pub divergence: f64,
}

impl Default for BreakNewtonOptions {
    fn default() -> Self {
        BreakNewtonOptions {
            max_iterations: 30,
            step_tolerance: 1e-11,
            mesh_step: 1e-7,
            chord_contraction: 0.5,
            divergence: 0.05,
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
    /// Newton iterations taken (chord iterations and discarded steps included).
    pub iterations: usize,
    /// The ∞-norm of each step, in order (a discarded chord step negated).
    pub steps: Vec<f64>,
    /// Jacobians built (factorisations of the bordered system).
    pub jacobians: usize,
}

/// The bordered Jacobian of one iterate, kept for the chord method
/// ([`BreakNewtonOptions::chord_contraction`], [`correct_with_moving_breaks_reusing`]): the
/// factored forward sweep of A, `A⁻¹` of the mesh columns `∂G/∂(z, s)` and the mesh rows
/// `∂c/∂(z, s)`.
pub struct BreakJacobian {
    /// `None` when the forward sweep did not solve A (the Jacobian cannot be kept).
    factors: Option<SweepFactors>,
    /// `A⁻¹ [∂G/∂z_j; 0]` (j = 1 … k) and `A⁻¹ [∂G/∂s; 0]`.
    mesh_solutions: Vec<Vec<f64>>,
    /// `∂c/∂z_j` and `∂c/∂s` through the mesh, one vector of the k conditions per column.
    mesh_conditions: Vec<Vec<f64>>,
}

impl BreakJacobian {
    /// Whether it can be kept for a system of `unknowns` collocation unknowns and `zeros` zeros.
    fn fits(&self, unknowns: usize, zeros: usize) -> bool {
        self.factors.is_some()
            && self.mesh_solutions.len() == zeros + 1
            && self.mesh_solutions.iter().all(|s| s.len() == unknowns)
    }

    /// `A⁻¹ rhs` by the kept factorisation, two forward sweeps (`None` without one or if not
    /// finite).
    fn solve(&self, rhs: &[f64]) -> Option<Vec<f64>> {
        self.factors.as_ref()?.solve_by_sweeps(rhs)
    }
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

/// The Newton step of the bordered system at one iterate: the collocation part `dx` and the
/// steps `dz` of the zeros.
struct BreakStep {
    dx: Vec<f64>,
    dz: Vec<f64>,
}

impl<S: DelayedSystem + ?Sized> Corrector<'_, '_, S> {
    /// The bordered Jacobian at the values x and zeros z (`at`) on the mesh of `pr`, with the
    /// solution of `A dx0 = rhs`.
    fn linearise(
        &self,
        pr: &DelayCycleProblem<'_, S>,
        at: (&[f64], &[f64]),
        border: &[f64],
        rhs: &[f64],
        o: &BreakNewtonOptions,
    ) -> Result<(Vec<f64>, BreakJacobian), ContinuationError> {
        let (x, z) = at;
        let mesh_columns = self.mesh_columns(x, z, pr.period_component(), o.mesh_step)?;
        let with_border = |v: &[f64]| -> Vec<f64> { v.iter().copied().chain([0.0]).collect() };
        let mut columns = vec![rhs.to_vec()];
        columns.extend(mesh_columns.iter().map(|g| with_border(&g.residual)));
        let refs: Vec<&[f64]> = columns.iter().map(|r| r.as_slice()).collect();
        let (mut mesh_solutions, factors) = pr.factor_and_solve_many(x, border, &refs)?;
        let dx0 = mesh_solutions.remove(0);
        Ok((
            dx0,
            BreakJacobian {
                factors,
                mesh_solutions,
                mesh_conditions: mesh_columns.into_iter().map(|e| e.conditions).collect(),
            },
        ))
    }

    /// The step of the extended unknowns from `dx0 = A⁻¹(−G)` and the Jacobian's mesh parts, at
    /// the values x with the conditions `conditions` at the zeros z on the mesh of `pr`: the
    /// (k + 1) × (k + 1) system of y = (dz, ds), `(D − C X) y = −e − C X0` for the conditions and
    /// `y_s + Σ_j X_j[T] y_j = X0[T]`, then `dx = X0 − X y`.
    fn bordered_step(
        &self,
        pr: &DelayCycleProblem<'_, S>,
        x: &[f64],
        (z, conditions): (&[f64], &[f64]),
        dx0: &[f64],
        jacobian: &BreakJacobian,
    ) -> Result<BreakStep, ContinuationError> {
        let k = z.len();
        let tc = pr.period_component();
        let solutions = &jacobian.mesh_solutions;
        // ∂c/∂x along each solution by directional central differences
        let along = |v: &[f64]| -> Vec<f64> {
            let size = norm_inf(v);
            if size == 0.0 {
                return vec![0.0; k];
            }
            let h = 1e-6 * (1.0 + x[tc].abs()) / size;
            let moved = |sign: f64| -> Vec<f64> {
                let xs: Vec<f64> = x.iter().zip(v).map(|(a, b)| a + sign * h * b).collect();
                self.conditions(pr, &xs, z)
            };
            let (p, m) = (moved(1.0), moved(-1.0));
            p.iter().zip(&m).map(|(a, b)| (a - b) / (2.0 * h)).collect()
        };
        let n = k + 1;
        let c0 = along(dx0);
        let cx: Vec<Vec<f64>> = solutions.iter().map(|s| along(s)).collect();
        let mut a = vec![0.0; n * n];
        let mut b = vec![0.0; n];
        for i in 0..k {
            for j in 0..n {
                a[i * n + j] = jacobian.mesh_conditions[j][i] - cx[j][i];
            }
            b[i] = -conditions[i] - c0[i];
        }
        for j in 0..n {
            a[k * n + j] = solutions[j][tc];
        }
        a[k * n + k] += 1.0;
        b[k] = dx0[tc];
        let y = Lu::new(&a, n, "moving-break Schur complement")?.solve(&b);
        let dx = (0..x.len())
            .map(|r| dx0[r] - (0..n).map(|j| solutions[j][r] * y[j]).sum::<f64>())
            .collect();
        Ok(BreakStep {
            dx,
            dz: y[..k].to_vec(),
        })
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
    correct_with_moving_breaks_reusing(sys, params, index, start, breaks, o, &mut None)
}

/// [`correct_with_moving_breaks`] starting the chord iterations from the Jacobian `jacobian` of
/// an earlier orbit when it fits (the same numbers of unknowns and zeros), and leaving there the
/// last Jacobian used (`None` when it could not be kept).
pub fn correct_with_moving_breaks_reusing<S: DelayedSystem + ?Sized>(
    sys: &S,
    params: &[f64],
    index: usize,
    start: &PeriodicOrbit,
    breaks: &MovingBreaks<'_>,
    o: &BreakNewtonOptions,
    jacobian: &mut Option<BreakJacobian>,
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
    let first = corrector.problem(&z, start.period)?;
    let mut x = first.pack(&start.remesh(first.mesh().clone()), params[index])?;
    let tc = first.period_component();
    let nu = x.len();
    let mut border = vec![0.0; nu];
    border[tc + 1] = 1.0;
    let mut kept = jacobian.take().filter(|j| j.fits(nu, k));
    let (mut step, mut previous) = (f64::INFINITY, f64::INFINITY);
    let (mut steps, mut jacobians) = (Vec::new(), 0);
    for iteration in 1..=o.max_iterations {
        let pr = corrector.problem(&z, x[tc])?;
        let here = corrector.evaluate_on(&pr, &x, &z)?;
        let rhs: Vec<f64> = here.residual.iter().map(|g| -g).chain([0.0]).collect();
        let chord_step = kept.take().and_then(|j| j.solve(&rhs).map(|dx0| (dx0, j)));
        let chord = chord_step.is_some();
        let (dx0, jac) = match chord_step {
            Some(step) => step,
            None => {
                jacobians += 1;
                corrector.linearise(&pr, (&x, &z), &border, &rhs, o)?
            }
        };
        let s = corrector.bordered_step(&pr, &x, (&z, &here.conditions), &dx0, &jac)?;
        step = norm_inf(&s.dx).max(norm_inf(&s.dz));
        if chord && step >= previous {
            // no contraction: discard the step and rebuild the Jacobian here
            steps.push(-step);
            continue;
        }
        steps.push(step);
        if o.divergence > 0.0 && step > o.divergence * (1.0 + norm_inf(&x)) {
            break;
        }
        let contracted = !chord || step <= o.chord_contraction * previous;
        if o.chord_contraction > 0.0 && contracted && jac.factors.is_some() {
            kept = Some(jac);
        }
        previous = step;
        x.iter_mut().zip(&s.dx).for_each(|(a, d)| *a += d);
        z.iter_mut().zip(&s.dz).for_each(|(a, d)| *a += d);
        if step <= o.step_tolerance * (1.0 + norm_inf(&x)) {
            let pr = corrector.problem(&z, x[tc])?;
            let conditions = corrector.conditions(&pr, &x, &z);
            *jacobian = kept;
            return Ok(AlignedOrbit {
                orbit: pr.unpack(&x),
                zeros: z,
                condition_residual: norm_inf(&conditions),
                iterations: iteration,
                steps,
                jacobians,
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
