//! Branches of periodic orbits of constant-delay DDEs and DDAEs: pseudo-arclength continuation
//! ([`crate::core::palc`]) of the [`DelayCycleProblem`] in one parameter with the period free, mesh
//! adaptation, Floquet multipliers with the trivial-multiplier check, folds (LPC), PD, NS and
//! grazing, and the start at a delayed Hopf point.
//!
//! The branch is computed in segments of [`CycleSettings::adapt_every`] steps by the driver of
//! [`crate::cycles::branch`]: after each segment the phase reference is moved to the last point and the
//! mesh re-equidistributed if it is off equidistribution by more than
//! [`CycleSettings::adapt_tolerance`] (the last point is then re-corrected on the new mesh; if
//! that fails, the old mesh is kept).
//!
//! A computed cycle whose Floquet check fails (by default the eigen-residual of its trivial mode,
//! [`delay_cycle_floquet`]) is verified on a locally refined mesh by [`refine_delay_cycle`], a
//! fold of cycles located again on doubled meshes until it stays put by [`relocate_delay_fold`]
//! ([`crate::cycles::refine`]).
//!
//! Start at a Hopf point `λ = iω` of the linearisation at the equilibrium `w₀` (from
//! [`crate::delay::hopf`]): with `Δ(iω) q = 0`, `p Δ'(iω) q = 1`, crossing speed `μ' = Re dλ/dα`
//! and `l1 = Re c1/ω` for that q, the normal form `z' = (μ'(α − α₀) + iω) z + c1 z|z|²` gives
//! the cycle `w(t) ≈ w₀(α) + 2 r Re(q e^{2πi t})`, `T ≈ 2π/ω`, with
//! `r² = −μ'(α − α₀)/(ω l1)` (Kuznetsov, *Elements*, §3.5), i.e. `α = α₀ − ω l1 r²/μ'`.

use crate::core::error::ContinuationError;
use crate::core::linalg::{norm_inf, Lu};
use crate::core::palc::{keep_going, ContinuationObserver};
use crate::cycles::branch::{
    continue_segments, BranchStart, CycleBranch, CyclePoint, CycleSettings, CycleSpecialKind,
};
use crate::cycles::refine::{
    refine_cycle, relocate_fold, MeshRefinement, RefinedCycle, VerificationCheck,
};
use crate::cycles::{GrazingFn, Mesh, PeriodicOrbit};
use crate::delay::collocation::{
    CollocationNodes, DeflatedFloquet, DelayCycleProblem, DelayedSystem,
};
use crate::delay::hopf::{DelayHopfPoint, LyapunovCoefficient};
use num_complex::Complex64;

/// Settings of a delayed cycle continuation.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DelayCycleSettings {
    /// The cycle-continuation settings (steps, bounds, mesh adaptation, Hopf amplitude,
    /// stability tolerance), as for ODE cycles.
    pub cycles: CycleSettings,
    /// Where the differential equations are collocated. Default: Gauss points.
    pub nodes: CollocationNodes,
}

/// A branch of periodic orbits of a delayed system: the ODE cycles' [`CycleBranch`] (its
/// multipliers from the discretised monodromy operator, its `condensations` the forward-sweep
/// factorisations).
pub type DelayCycleBranch = CycleBranch;

/// Continues the periodic orbits of `sys` from the guess `guess` at parameters `params` (the
/// free parameter `parameter` at its value in `params`) in the direction of
/// `sign(settings.continuation.ds)`. The guess is first corrected at fixed parameter.
pub fn continue_delay_cycles<S: DelayedSystem + ?Sized>(
    sys: &S,
    guess: &PeriodicOrbit,
    params: &[f64],
    parameter: &str,
    grazing: Option<GrazingFn<'_>>,
    dsettings: &DelayCycleSettings,
) -> Result<DelayCycleBranch, ContinuationError> {
    continue_delay_cycles_observed(
        sys,
        guess,
        params,
        parameter,
        grazing,
        dsettings,
        &mut keep_going,
    )
}

/// [`continue_delay_cycles`] with an observer called after every accepted step of the branch
/// (as [`crate::cycles::branch::continue_cycles_observed`]).
pub fn continue_delay_cycles_observed<S: DelayedSystem + ?Sized>(
    sys: &S,
    guess: &PeriodicOrbit,
    params: &[f64],
    parameter: &str,
    grazing: Option<GrazingFn<'_>>,
    dsettings: &DelayCycleSettings,
    observer: &mut dyn ContinuationObserver,
) -> Result<DelayCycleBranch, ContinuationError> {
    let index = sys.parameter_index(parameter)?;
    let pr = DelayCycleProblem::new(sys, params, index, guess, grazing, dsettings.nodes)?;
    let start = BranchStart {
        guess,
        parameter,
        params,
        alpha: params[index],
    };
    continue_segments(pr, start, &dsettings.cycles, observer)
}

/// A delayed Hopf point to start a cycle branch at: the equilibrium `w₀` at
/// `α₀ = hopf.parameter`, all parameters, the free parameter's name, the Hopf point and its first
/// Lyapunov coefficient (with the eigenvector q).
#[derive(Debug, Clone, Copy)]
pub struct DelayHopfStart<'a> {
    /// The equilibrium `w₀` at the Hopf point.
    pub equilibrium: &'a [f64],
    /// All parameters (the free one is replaced by the Hopf point's value).
    pub params: &'a [f64],
    /// The free parameter's name.
    pub parameter: &'a str,
    /// The Hopf point.
    pub hopf: &'a DelayHopfPoint,
    /// Its first Lyapunov coefficient and eigenvectors.
    pub lyapunov: &'a LyapunovCoefficient,
}

/// The first cycle of a Hopf start (see the module docs): the orbit guess at amplitude `r` on
/// `mesh` and the parameter value `α₀ − ω l1 r²/μ'`.
///
/// `equilibrium` is `w₀` at `α₀ = hopf.parameter`; `params` holds the other parameters.
pub fn delay_hopf_cycle_guess<S: DelayedSystem + ?Sized>(
    sys: &S,
    start: &DelayHopfStart<'_>,
    mesh: Mesh,
    amplitude: f64,
) -> Result<(PeriodicOrbit, f64), ContinuationError> {
    let DelayHopfStart {
        equilibrium,
        params,
        parameter,
        hopf,
        lyapunov,
    } = *start;
    let index = sys.parameter_index(parameter)?;
    let d = sys.dim();
    let (omega, mu, l1) = (hopf.omega, hopf.crossing_speed, lyapunov.l1);
    if equilibrium.len() != d || lyapunov.vectors.q.len() != d {
        return Err(ContinuationError::InvalidInput(format!(
            "Hopf start: equilibrium of length {}, eigenvector of length {}, system dimension {d}",
            equilibrium.len(),
            lyapunov.vectors.q.len()
        )));
    }
    if !(omega > 0.0 && mu != 0.0 && mu.is_finite() && l1 != 0.0 && l1.is_finite()) {
        return Err(ContinuationError::InvalidInput(format!(
            "degenerate Hopf point: ω = {omega}, μ' = {mu}, l1 = {l1}"
        )));
    }
    let dalpha = -omega * l1 * amplitude * amplitude / mu;
    let mut p = params.to_vec();
    p[index] = hopf.parameter;
    // equilibrium drift: (A_0 + Σ A_k) w₀' = −F_α
    let nd = sys.n_delays();
    let mut wd = Vec::with_capacity(d * nd);
    for _ in 0..nd {
        wd.extend_from_slice(equilibrium);
    }
    let mut jac = vec![0.0; d * d * (1 + nd)];
    sys.jacobians(equilibrium, &wd, &p, &mut jac);
    let mut a = vec![0.0; d * d];
    for b in 0..=nd {
        for (x, y) in a.iter_mut().zip(&jac[b * d * d..(b + 1) * d * d]) {
            *x += y;
        }
    }
    let np = p.len();
    let mut fp = vec![0.0; d * np];
    sys.param_jacobian(equilibrium, &wd, &p, &mut fp);
    let fa: Vec<f64> = (0..d).map(|i| -fp[i * np + index]).collect();
    let drift = Lu::new(&a, d, "Jacobian sum at the Hopf point")?.solve(&fa);
    let q = &lyapunov.vectors.q;
    let period = 2.0 * std::f64::consts::PI / omega;
    let orbit = PeriodicOrbit::from_fn(mesh, d, period, |t, out| {
        let e = Complex64::from_polar(1.0, 2.0 * std::f64::consts::PI * t);
        for i in 0..d {
            out[i] = equilibrium[i] + drift[i] * dalpha + 2.0 * amplitude * (q[i] * e).re;
        }
    });
    Ok((orbit, hopf.parameter + dalpha))
}

/// Starts the cycle branch at a delayed Hopf point and continues it away from the Hopf point
/// (on the side `sign(−l1/μ')` where the cycle exists), on `mesh`. The amplitude of the first
/// cycle is [`CycleSettings::hopf_amplitude`] of [`DelayCycleSettings::cycles`] (default `1e-3 · max(1, ‖w₀‖∞)`).
pub fn delay_cycles_from_hopf<S: DelayedSystem + ?Sized>(
    sys: &S,
    start: &DelayHopfStart<'_>,
    mesh: Mesh,
    grazing: Option<GrazingFn<'_>>,
    settings: &DelayCycleSettings,
) -> Result<DelayCycleBranch, ContinuationError> {
    delay_cycles_from_hopf_observed(sys, start, mesh, grazing, settings, &mut keep_going)
}

/// [`delay_cycles_from_hopf`] with an observer (see [`continue_delay_cycles_observed`]).
pub fn delay_cycles_from_hopf_observed<S: DelayedSystem + ?Sized>(
    sys: &S,
    start: &DelayHopfStart<'_>,
    mesh: Mesh,
    grazing: Option<GrazingFn<'_>>,
    settings: &DelayCycleSettings,
    observer: &mut dyn ContinuationObserver,
) -> Result<DelayCycleBranch, ContinuationError> {
    let index = sys.parameter_index(start.parameter)?;
    let amp = settings
        .cycles
        .hopf_amplitude
        .unwrap_or(1e-3 * norm_inf(start.equilibrium).max(1.0));
    let (guess, alpha) = delay_hopf_cycle_guess(sys, start, mesh, amp)?;
    let mut p = start.params.to_vec();
    p[index] = alpha;
    let mut s = settings.clone();
    s.cycles.continuation.ds =
        settings.cycles.continuation.ds.abs() * (alpha - start.hopf.parameter).signum();
    continue_delay_cycles_observed(sys, &guess, &p, start.parameter, grazing, &s, observer)
}

/// The problem of `sys` on the mesh of `point`, a cycle of `branch` (its free parameter at the
/// cycle's value).
fn point_problem<'a, S: DelayedSystem + ?Sized>(
    sys: &'a S,
    branch: &DelayCycleBranch,
    point: &CyclePoint,
    grazing: Option<GrazingFn<'a>>,
    dsettings: &DelayCycleSettings,
) -> Result<DelayCycleProblem<'a, S>, ContinuationError> {
    let index = sys.parameter_index(&branch.parameter)?;
    let mut params = branch.params.clone();
    params[index] = point.parameter;
    DelayCycleProblem::new(sys, &params, index, &point.orbit, grazing, dsettings.nodes)
}

/// The well-conditioned Floquet check of `point`, a cycle of `branch` (a branch of `sys`
/// computed with `dsettings`): the eigen-residual of its trivial mode and its deflated
/// multipliers on its own mesh ([`DeflatedFloquet`]).
pub fn delay_cycle_floquet<S: DelayedSystem + ?Sized>(
    sys: &S,
    branch: &DelayCycleBranch,
    point: &CyclePoint,
    dsettings: &DelayCycleSettings,
) -> Result<DeflatedFloquet, ContinuationError> {
    let pr = point_problem(sys, branch, point, None, dsettings)?;
    pr.deflated_floquet(&pr.pack(&point.orbit, point.parameter)?)
}

/// The check of `refinement` of a cycle of `pr` at its unknowns u (on `pr`'s mesh).
fn refinement_check<S: DelayedSystem + ?Sized>(
    refinement: &MeshRefinement,
    pr: &DelayCycleProblem<'_, S>,
    u: &[f64],
) -> Result<f64, ContinuationError> {
    match refinement.check {
        VerificationCheck::TrivialMultiplier => {
            let (multipliers, trivial) = pr.multipliers(u)?;
            Ok((multipliers[trivial] - 1.0).norm())
        }
        VerificationCheck::EigenResidual => pr.trivial_mode_residual(u),
    }
}

/// The secant `(ΔT, Δα)` of the branch at its point `k` (central where both neighbours exist).
fn branch_secant(branch: &DelayCycleBranch, k: usize) -> (f64, f64) {
    let p = &branch.points;
    let (a, b) = (&p[k.saturating_sub(1)], &p[(k + 1).min(p.len() - 1)]);
    (b.period - a.period, b.parameter - a.parameter)
}

/// Verifies the cycle `k` of `branch` (a branch of `sys` computed with `dsettings` and the
/// grazing function `grazing`): refines its mesh where its error density is large until its
/// check ([`MeshRefinement::check`]) passes `refinement.tolerance` or a bound is reached
/// ([`crate::cycles::refine`]); each refined cycle is corrected on the hyperplane orthogonal to
/// the branch's secant at `k`, so it stays at the branch's place.
pub fn refine_delay_cycle<S: DelayedSystem + ?Sized>(
    sys: &S,
    branch: &DelayCycleBranch,
    k: usize,
    grazing: Option<GrazingFn<'_>>,
    dsettings: &DelayCycleSettings,
    refinement: &MeshRefinement,
) -> Result<RefinedCycle, ContinuationError> {
    let point = branch.points.get(k).ok_or_else(|| {
        ContinuationError::InvalidInput(format!(
            "cycle {k} of a branch of {} points",
            branch.points.len()
        ))
    })?;
    let pr = point_problem(sys, branch, point, grazing, dsettings)?;
    let cs = &dsettings.cycles;
    let secant = branch_secant(branch, k);
    refine_cycle(
        &pr,
        point,
        secant,
        refinement,
        &cs.continuation,
        cs.stability_tol,
        &|p, c| refinement_check(refinement, p, c),
    )
}

/// Locates the fold of cycles `special[s]` of `branch` again on refined meshes
/// ([`crate::cycles::refine`]): on the fold's mesh cut into halves, quarters, …, the branch's
/// cycle before the fold is moved to the mesh and the curve continued from there through the
/// fold, until a doubling moves the fold by at most [`MeshRefinement::fold_tolerance`].
pub fn relocate_delay_fold<S: DelayedSystem + ?Sized>(
    sys: &S,
    branch: &DelayCycleBranch,
    s: usize,
    grazing: Option<GrazingFn<'_>>,
    dsettings: &DelayCycleSettings,
    refinement: &MeshRefinement,
) -> Result<RefinedCycle, ContinuationError> {
    let sp = branch
        .special
        .get(s)
        .filter(|sp| sp.kind == CycleSpecialKind::Fold && sp.after < branch.points.len());
    let sp = sp.ok_or_else(|| {
        ContinuationError::InvalidInput(format!("special point {s} is not a fold of cycles"))
    })?;
    let pr = point_problem(sys, branch, &sp.point, grazing, dsettings)?;
    let cs = &dsettings.cycles;
    relocate_fold(
        pr,
        &branch.points[sp.after],
        &sp.point,
        refinement,
        &cs.continuation,
        cs.stability_tol,
        &|p, c| refinement_check(refinement, p, c),
    )
}
