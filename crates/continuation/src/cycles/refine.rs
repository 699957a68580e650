//! Verification of computed cycles by local mesh refinement: a cycle whose Floquet check
//! ([`VerificationCheck`]) exceeds a tolerance is moved to a mesh with more intervals where the
//! error density of its orbit is large, re-corrected there and its multipliers recomputed, until
//! the check passes or a bound on the mesh is reached; a fold of cycles is located again on
//! meshes of twice, four times, … as many intervals until its parameter changes by at most
//! [`MeshRefinement::fold_tolerance`] (its location is a global property of the orbit, whose
//! error the adapted mesh spreads evenly).
//!
//! The trivial multiplier μ = 1 (the orbit's time derivative is a Floquet mode) is known exactly,
//! so `|μ_trivial − 1|` measures the discretisation error of the monodromy operator away from a
//! fold of cycles; near one (a second multiplier close to 1, a near Jordan block) it is
//! ill-conditioned, and the eigen-residual of the known mode
//! ([`crate::delay::collocation::DeflatedFloquet`]) is the well-conditioned check. Where the
//! vector field is only finitely smooth along the orbit (a kink of a square root at a flow
//! reversal, say) the error of collocation is concentrated in the few intervals round the kink,
//! and equidistribution of the smooth-solution monitor does not remove it. There the density
//! φ_j of [`PeriodicOrbit::error_density`] (the (m+1)-th derivative estimate to the power
//! 1/(m+1)) is largest: splitting the intervals with `φ_j ≥ split_fraction · max φ` halves the
//! mesh where the error is made, and each round shrinks a local error `O(h^p)` by `2^p`.
//! Where the orbit is smooth but sharp (a valve closing nearly to its seat), raising the degree
//! m of the collocation polynomials first ([`MeshRefinement::raise_degree`]) pays more than any
//! splitting: the error falls like `h^m` with the larger m on the same intervals.

use crate::core::error::ContinuationError;
use crate::core::linalg::norm2;
use crate::core::palc::{
    continue_curve_observed, keep_going, tangent, ContinuationProblem, ContinuationSettings,
    CurvePoint,
};
use crate::cycles::branch::{correct_orthogonal, cycle_point, CyclePoint};
use crate::cycles::{CycleCollocation, Mesh, PeriodicOrbit};

/// The accuracy check of a cycle's multipliers that the refinement drives below its tolerance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum VerificationCheck {
    /// `|μ_trivial − 1|` of the computed eigenvalue nearest 1 (ill-conditioned near a fold).
    TrivialMultiplier,
    /// The relative eigen-residual `‖M v − v‖ / ‖v‖` of the known trivial mode v = ẇ (delayed
    /// systems; [`crate::delay::collocation::DeflatedFloquet`]).
    #[default]
    EigenResidual,
}

/// How far a cycle is refined. Every default is documented on its field.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshRefinement {
    /// The cycle is verified when its check is at most this. Default 1e-6.
    pub tolerance: f64,
    /// The check. Default [`VerificationCheck::EigenResidual`].
    pub check: VerificationCheck,
    /// A relocated fold is accepted when one more doubling of its mesh moves its parameter by at
    /// most this. Default 1e-7.
    pub fold_tolerance: f64,
    /// The largest number of intervals of a relocated fold's mesh. Default 800.
    pub fold_max_ntst: usize,
    /// A round splits every interval whose error density is at least this fraction of the
    /// largest. Default 0.5.
    pub split_fraction: f64,
    /// The largest number of intervals of a refined mesh. Default 400.
    pub max_ntst: usize,
    /// The largest number of refinement rounds of a cycle (0: cycles are checked, not refined;
    /// folds are still relocated). Default 8.
    pub max_rounds: usize,
    /// The degree (collocation points per interval, at most 7) the first round of a failing
    /// cycle raises its polynomials to on the same intervals; later rounds split intervals at
    /// that degree. None: every round splits, at the branch's degree. Default None.
    pub raise_degree: Option<usize>,
}

impl Default for MeshRefinement {
    fn default() -> Self {
        MeshRefinement {
            tolerance: 1e-6,
            check: VerificationCheck::default(),
            fold_tolerance: 1e-7,
            fold_max_ntst: 800,
            split_fraction: 0.5,
            max_ntst: 400,
            max_rounds: 8,
            raise_degree: None,
        }
    }
}

/// A cycle after refinement.
#[derive(Debug, Clone, PartialEq)]
pub struct RefinedCycle {
    /// The cycle with the smallest check met, on its mesh (the input cycle if it passed the
    /// check already or no refinement improved it).
    pub point: CyclePoint,
    /// The check ([`MeshRefinement::check`]) of `point`.
    pub error: f64,
    /// `error ≤` [`MeshRefinement::tolerance`] on the final mesh (for a fold also: its last
    /// refinement round moved it by at most [`MeshRefinement::fold_tolerance`]).
    pub verified: bool,
    /// Refinement rounds taken.
    pub rounds: usize,
    /// A relocated fold: the change of its parameter in its last refinement round (None for a
    /// cycle, or a fold located on one mesh only).
    pub fold_change: Option<f64>,
}

/// The check ([`MeshRefinement::check`]) of a cycle of the problem `P` at its unknowns u.
pub(crate) type CheckFn<'c, P> = &'c dyn Fn(&P, &[f64]) -> Result<f64, ContinuationError>;

impl Mesh {
    /// The mesh with every interval j where `split[j]` cut into two halves.
    pub fn split(&self, split: &[bool]) -> Result<Mesh, ContinuationError> {
        let mut t = Vec::with_capacity(self.t.len() + split.len());
        for j in 0..self.ntst {
            t.push(self.t[j]);
            if split.get(j).copied().unwrap_or(false) {
                t.push(0.5 * (self.t[j] + self.t[j + 1]));
            }
        }
        t.push(1.0);
        Mesh::new(t, self.ncol)
    }
}

/// The intervals to split in one round: those with `φ_j ≥ fraction · max φ`, the densest first,
/// at most `room` of them.
fn intervals_to_split(orbit: &PeriodicOrbit, fraction: f64, room: usize) -> Vec<bool> {
    let phi = orbit.error_density();
    let top = phi.iter().copied().fold(0.0_f64, f64::max);
    let mut order: Vec<usize> = (0..phi.len())
        .filter(|&j| phi[j] >= fraction * top)
        .collect();
    order.sort_by(|&a, &b| phi[b].total_cmp(&phi[a]).then(a.cmp(&b)));
    let mut split = vec![false; phi.len()];
    for &j in order.iter().take(room) {
        split[j] = true;
    }
    split
}

/// The unit bordering row in the `(T, α)` components along `secant = (ΔT, Δα)` (the branch's
/// direction at the cycle; `(0, 1)` fixes α).
fn border<P: CycleCollocation>(pr: &P, secant: (f64, f64)) -> Vec<f64> {
    let nx = pr.period_index();
    let mut b = vec![0.0; nx + 2];
    let norm = secant.0.hypot(secant.1);
    if norm > 0.0 && norm.is_finite() {
        (b[nx], b[nx + 1]) = (secant.0 / norm, secant.1 / norm);
    } else {
        b[nx + 1] = 1.0;
    }
    b
}

/// Refines `point` (a cycle of `pr`'s problem, on `pr`'s mesh) until its `check` passes
/// [`MeshRefinement::tolerance`] or a bound is reached. Each round raises the degree (the first,
/// with [`MeshRefinement::raise_degree`]) or splits the intervals of largest error density,
/// interpolates the orbit onto the new mesh and corrects it by Newton on
/// the hyperplane through the cycle orthogonal to `secant = (ΔT, Δα)`. Returns the cycle with the
/// smallest check met (the input one included); a failed correction ends the refinement. The
/// multipliers are computed for the returned cycle only (the check needs none).
pub(crate) fn refine_cycle<P: CycleCollocation>(
    pr: &P,
    point: &CyclePoint,
    secant: (f64, f64),
    refinement: &MeshRefinement,
    continuation: &ContinuationSettings,
    stability_tol: f64,
    check: CheckFn<'_, P>,
) -> Result<RefinedCycle, ContinuationError> {
    let (mut current, mut alpha) = (point.orbit.clone(), point.parameter);
    let mut best: Option<(P, CurvePoint)> = None;
    let mut best_error = check(pr, &pr.pack_orbit(&point.orbit, point.parameter)?)?;
    let mut rounds = 0;
    // a NaN error is not within the tolerance: refine on
    let within = |e: f64| {
        matches!(
            e.partial_cmp(&refinement.tolerance),
            Some(std::cmp::Ordering::Less | std::cmp::Ordering::Equal)
        )
    };
    while !within(best_error) && rounds < refinement.max_rounds {
        let mesh = &current.mesh;
        let finer = match refinement.raise_degree {
            Some(m) if m > mesh.ncol => Mesh::new(mesh.t.clone(), m)?,
            _ => {
                let room = refinement.max_ntst.saturating_sub(mesh.ntst);
                let split = intervals_to_split(&current, refinement.split_fraction, room);
                if !split.contains(&true) {
                    break;
                }
                mesh.split(&split)?
            }
        };
        let orbit = current.remesh(finer);
        let npr = pr.with_reference(&orbit)?;
        let u0 = npr.pack_orbit(&orbit, alpha)?;
        let b = border(&npr, secant);
        let Ok((u, its, residual)) = correct_orthogonal(&npr, &u0, &b, continuation) else {
            break;
        };
        let c = CurvePoint {
            u,
            tangent: b,
            residual,
            newton_iterations: its,
            tests: Vec::new(),
        };
        (current, alpha) = (npr.unpack_orbit(&c.u), c.u[npr.period_index() + 1]);
        rounds += 1;
        let error = check(&npr, &c.u)?;
        if error < best_error {
            best = Some((npr, c));
            best_error = error;
        }
    }
    let point = match best {
        Some((npr, c)) => cycle_point(&npr, &c, stability_tol)?,
        None => point.clone(),
    };
    Ok(RefinedCycle {
        point,
        error: best_error,
        verified: within(best_error),
        rounds,
        fold_change: None,
    })
}

/// Locates a fold of cycles again on refined meshes: with `fold`'s mesh (the problem `pr`'s)
/// cut into halves, quarters, …, the fold is located on each mesh in turn ([`fold_on_mesh`], from
/// `before`, the branch's cycle before it) until a doubling moves it by at most
/// [`MeshRefinement::fold_tolerance`] or the next mesh would exceed
/// [`MeshRefinement::fold_max_ntst`] intervals. The last fold located is returned with its
/// `check`; it is verified when the check passes and the last doubling moved it by at most the
/// fold tolerance.
pub(crate) fn relocate_fold<P: CycleCollocation>(
    pr: P,
    before: &CyclePoint,
    fold: &CyclePoint,
    refinement: &MeshRefinement,
    continuation: &ContinuationSettings,
    stability_tol: f64,
    check: CheckFn<'_, P>,
) -> Result<RefinedCycle, ContinuationError> {
    let (mut located, mut npr) = (fold.clone(), None);
    let (mut rounds, mut fold_change) = (0, None);
    while 2 * located.orbit.mesh.ntst <= refinement.fold_max_ntst {
        let mesh = &located.orbit.mesh;
        let mut finer = located.clone();
        finer.orbit = located.orbit.remesh(mesh.split(&vec![true; mesh.ntst])?);
        let Ok((next, next_pr)) = fold_on_mesh(&pr, before, &finer, continuation, stability_tol)
        else {
            break;
        };
        rounds += 1;
        let change = (next.parameter - located.parameter).abs();
        fold_change = Some(change);
        (located, npr) = (next, Some(next_pr));
        if change <= refinement.fold_tolerance {
            break;
        }
    }
    let error = match &npr {
        Some(p) => check(p, &p.pack_orbit(&located.orbit, located.parameter)?)?,
        None => check(&pr, &pr.pack_orbit(&located.orbit, located.parameter)?)?,
    };
    let verified = error <= refinement.tolerance
        && fold_change.is_some_and(|c| c <= refinement.fold_tolerance);
    Ok(RefinedCycle {
        point: located,
        error,
        verified,
        rounds,
        fold_change,
    })
}

/// The cycle problem `P` with its fold test function alone, `LPC`: the α-component of the unit
/// tangent ([`CycleCollocation::cycle_test_functions`]' first). Locating a fold needs no
/// Floquet multipliers, which the other test functions (PD, NS) cost at every step; the curve,
/// its steps and the located fold are those of `P` (the driver's steps do not depend on the
/// test functions, only the zeros it locates).
struct FoldTest<'p, P>(&'p P);

impl<P: CycleCollocation> ContinuationProblem for FoldTest<'_, P> {
    fn equations(&self) -> usize {
        self.0.equations()
    }

    fn residual(&self, u: &[f64], out: &mut [f64]) -> Result<(), ContinuationError> {
        self.0.residual(u, out)
    }

    fn jacobian(&self, u: &[f64], out: &mut [f64]) -> Result<(), ContinuationError> {
        self.0.jacobian(u, out)
    }

    fn parameter_components(&self) -> Vec<usize> {
        self.0.parameter_components()
    }

    fn test_names(&self) -> Vec<&'static str> {
        vec!["LPC"]
    }

    fn test_functions(
        &self,
        _u: &[f64],
        t: &[f64],
        out: &mut [f64],
    ) -> Result<(), ContinuationError> {
        out[0] = t[self.0.period_index() + 1];
        Ok(())
    }

    fn solve_bordered(
        &self,
        v: &[f64],
        border: &[f64],
        rhs: &[f64],
    ) -> Option<Result<Vec<f64>, ContinuationError>> {
        self.0.solve_bordered(v, border, rhs)
    }
}

/// The fold of cycles on the mesh of `target` (a cycle near the fold, its orbit on that mesh,
/// not necessarily corrected there): `before` is moved to that mesh and corrected there, and the
/// curve is continued from it through the fold (steps of the distance between the two cycles, at
/// most `2 · 4` of them); the first zero of the LPC test function is the fold. Returns it and the
/// problem on its mesh.
fn fold_on_mesh<P: CycleCollocation>(
    pr: &P,
    before: &CyclePoint,
    target: &CyclePoint,
    continuation: &ContinuationSettings,
    stability_tol: f64,
) -> Result<(CyclePoint, P), ContinuationError> {
    let npr = pr.with_reference(&target.orbit)?;
    let mesh = target.orbit.mesh.clone();
    let ub = npr.pack_orbit(&before.orbit.remesh(mesh), before.parameter)?;
    let uf = npr.pack_orbit(&target.orbit, target.parameter)?;
    let mut dir: Vec<f64> = uf.iter().zip(&ub).map(|(a, b)| a - b).collect();
    let dist = norm2(&dir);
    dir.iter_mut().for_each(|x| *x /= dist);
    let (ub, its, residual) = correct_orthogonal(&npr, &ub, &dir, continuation)?;
    let t = tangent(&npr, &ub, &dir)?;
    let fold_test = FoldTest(&npr);
    let mut tests = vec![0.0];
    fold_test.test_functions(&ub, &t, &mut tests)?;
    let start = CurvePoint {
        u: ub,
        tangent: t,
        residual,
        newton_iterations: its,
        tests,
    };
    let settings = ContinuationSettings {
        ds: dist,
        ds_max: 2.0 * dist,
        ds_min: 1e-6 * dist,
        max_steps: 8,
        bounds: Vec::new(),
        stop_at: vec!["LPC"],
        ..continuation.clone()
    };
    let curve = continue_curve_observed(&fold_test, start, &settings, &mut keep_going)?;
    let Some(z) = curve.zeros.iter().find(|z| z.name == "LPC") else {
        return Err(ContinuationError::NoSpecialPoint {
            kind: "fold of cycles",
            parameter: "the refined mesh".into(),
            from: before.parameter,
            to: curve
                .points
                .last()
                .map_or(before.parameter, |p| p.u[npr.period_index() + 1]),
        });
    };
    let point = cycle_point(&npr, &z.point, stability_tol)?;
    Ok((point, npr))
}
