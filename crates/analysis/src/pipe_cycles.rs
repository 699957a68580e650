//! Limit cycles of the vessel–valve–pipe system (Section 5, Fig 10): the branch of periodic
//! orbits in β born at the delayed Hopf point, at fixed q, τ, ζ, φ, for the DDAE (Eqs 34–37)
//! directly or the artificial-stiffness DDE (Eqs 40–43), with Floquet stability, folds of cycles
//! and the grazing point `min_t y1(t) = 0` where the valve starts to hit its seat.
//!
//! Composition only: the Hopf point and l1 from [`crate::pipe`], the cycle branch from
//! [`prv_continuation::delay::branch`].

use crate::error::AnalysisError;
use crate::orbit_stability::{orbit_stability, Stability};
use crate::pipe::{hopf_points_with_lyapunov, PipeCase, PipeHopf};
use crate::progress::{NoProgress, Progress, StepWatch};
use prv_continuation::delay::branch::DelayCycleBranch;
use prv_continuation::delay::hopf::{DelayHopfPoint, HopfOptions, LyapunovCoefficient};
use prv_continuation::delay::roots::RootOptions;
use prv_continuation::{
    delay_cycle_floquet, refine_delay_cycle, relocate_delay_fold, DeflatedFloquet, MeshRefinement,
    RefinedCycle, VerificationCheck,
};
use prv_continuation::{
    delay_cycles_from_hopf_observed, CollocationNodes, ContinuationError, ContinuationObserver,
    ContinuationSettings, CycleSettings, CycleSpecialKind, Ddae, Dde, DelayCycleSettings,
    DelayHopfStart, DelayedSystem, Mesh,
};
use prv_model::{VesselValvePipe, VesselValvePipeStiff};
use serde::Serialize;

/// The degree a failing cycle's polynomials are raised to by `prv pipe-cycles --refine` and the
/// report ([`MeshRefinement::raise_degree`]): the largest the collocation supports. On the
/// q = 10 branch of Fig 10 at NTST 100 it brings the trivial-mode residual of the cycles near
/// the seat from 1e-2 to 4e-5 on the same intervals (degree 4: 3e-4 on 200 intervals).
pub const REFINED_DEGREE: usize = 7;

/// What to compute. Every default is documented on its field.
#[derive(Debug, Clone, PartialEq)]
pub struct PipeCycleOptions {
    /// Delay τ. Default 0.25.
    pub tau: f64,
    /// Artificial stiffness S (None: the DDAE itself). Default None.
    pub stiffness: Option<f64>,
    /// The β range `[beta_min, beta_max]` searched for the Hopf point (the first one, smallest β)
    /// and bounding the branch. Default [0.5, 30].
    pub beta_min: f64,
    /// Upper end of the β range. Default 30.
    pub beta_max: f64,
    /// β grid points of the Hopf search (logarithmic). Default 40.
    pub beta_points: usize,
    /// Chebyshev intervals of the spectra of the Hopf search. Default 24.
    pub nodes: usize,
    /// Collocation intervals NTST. Default 50.
    pub ntst: usize,
    /// Collocation points per interval NCOL. Default 4.
    pub ncol: usize,
    /// Maximum number of branch steps. Default 200.
    pub max_steps: usize,
    /// Initial pseudo-arclength step. Default 0.01.
    pub ds: f64,
    /// Maximum pseudo-arclength step (in `(∫|Δw|²dt + ΔT² + Δβ²)^{1/2}`, dominated by the
    /// pressure f whose oscillation is ~50 times the lift's). Default 3.
    pub ds_max: f64,
    /// Amplitude r of the first cycle (`w ≈ w* + 2r Re(q e^{2πit})`, ‖q‖ = 1). Default 0.05.
    pub hopf_amplitude: f64,
    /// Collocation points. Default Radau IIA (L-stable: the S-model's stiff pressure component
    /// and the DDAE's renewal equation; see [`CollocationNodes`]).
    pub nodes_kind: CollocationNodes,
    /// Stop at the grazing point (`min y1 = 0`): beyond it the smooth orbit penetrates the seat.
    /// Default true.
    pub stop_at_grazing: bool,
    /// Verify the branch: every cycle whose check ([`MeshRefinement::check`], by default the
    /// eigen-residual of the trivial mode) exceeds the tolerance is recomputed on a locally
    /// refined mesh (of a raised degree with [`MeshRefinement::raise_degree`]), and every fold
    /// located again on doubled meshes until it stays put to
    /// [`MeshRefinement::fold_tolerance`] ([`prv_continuation::cycles::refine`]). A cycle on
    /// which the valve flow reverses ([`PipeCycleRecord::flow_reversal`]) is not refined: the
    /// signed root is not differentiable where the flow changes sign, and there the check does
    /// not fall under refinement (it does on meshes aligned to the zeros of the pressure drop:
    /// [`PipeCycleOptions::flow_reversal`]). Default None (the branch as computed).
    pub refinement: Option<MeshRefinement>,
    /// Verify the cycles on which the valve flow reverses (DDAE only; ignored for the S-model):
    /// each is recomputed in turn along the branch with the zeros of the pressure drop as
    /// unknowns on a mesh aligned to them and their delay copies, and its record, check and
    /// stability taken from that discretisation
    /// ([`crate::pipe_flow_reversal_branch::verify_flow_reversal_cycles`]; its `stability`
    /// must be set, [`crate::pipe_flow_reversal_branch::branch_flow_reversal_refinement`]).
    /// Default None (they are checked on the branch's mesh and stay unverified).
    pub flow_reversal: Option<crate::pipe_flow_reversal::FlowReversalRefinement>,
}

impl Default for PipeCycleOptions {
    fn default() -> Self {
        PipeCycleOptions {
            tau: 0.25,
            stiffness: None,
            beta_min: 0.5,
            beta_max: 30.0,
            beta_points: 40,
            nodes: crate::pipe::PIPE_SPECTRUM_NODES,
            ntst: 50,
            ncol: 4,
            max_steps: 200,
            ds: 0.01,
            ds_max: 3.0,
            hopf_amplitude: 0.05,
            nodes_kind: CollocationNodes::Radau,
            stop_at_grazing: true,
            refinement: None,
            flow_reversal: None,
        }
    }
}

/// A Floquet multiplier.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PipeMultiplier {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

/// One cycle of the branch.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PipeCycleRecord {
    /// Stiffness ratio β.
    pub beta: f64,
    /// Period (dimensionless time).
    pub period: f64,
    /// min over the orbit of the lift y1.
    pub y1_min: f64,
    /// max over the orbit of y1.
    pub y1_max: f64,
    /// Orbitally stable: true only when `stability` is stable.
    pub stable: bool,
    /// Stable, unstable or undetermined ([`crate::orbit_stability`] of the deflated
    /// multipliers `nontrivial_multipliers` with the error `eigen_residual`: undetermined when
    /// it does not separate them from the unit circle).
    pub stability: crate::orbit_stability::Stability,
    /// The largest multipliers by modulus (the trivial one included; at most 8).
    pub multipliers: Vec<PipeMultiplier>,
    /// `|μ_trivial − 1|` of the computed eigenvalue nearest 1 (ill-conditioned near a fold of
    /// cycles: a diagnostic).
    pub trivial_multiplier_error: f64,
    /// `‖M v − v‖₂/‖v‖₂` of the trivial mode v = ẇ: the accuracy check of the multipliers
    /// ([`DeflatedFloquet`]).
    pub eigen_residual: f64,
    /// The non-trivial multipliers from the monodromy operator deflated by v, by decreasing
    /// modulus (at most 8).
    pub nontrivial_multipliers: Vec<PipeMultiplier>,
    /// `eigen_residual` at most the check's tolerance ([`PipeCycleDiagnostics::unverified_points`]).
    pub verified: bool,
    /// The valve flow `φ y1 s(u)` of Eq 37 changes sign on the orbit: the pressure drop
    /// `u = y3 − f(T) + f(T − τ)` across the valve, the signed root's argument, takes both signs
    /// (sampled at 16 points per mesh interval). The vector field is not differentiable where u
    /// vanishes, and the trivial-mode residual of such a cycle does not converge under mesh or
    /// degree refinement, only on meshes with a boundary at every zero of u and at its delay
    /// copies ([`PipeCycleOptions::flow_reversal`]).
    pub flow_reversal: bool,
    /// Collocation intervals of the cycle's mesh (NTST, more if refined).
    pub ntst: usize,
    /// Collocation points per interval of the cycle's mesh (NCOL, more if its degree was raised).
    pub ncol: usize,
}

/// A special point of the branch (fold or grazing).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PipeSpecialRecord {
    /// β there.
    pub beta: f64,
    /// Period.
    pub period: f64,
    /// min y1.
    pub y1_min: f64,
    /// max y1.
    pub y1_max: f64,
    /// `|μ_trivial − 1|` there.
    pub trivial_multiplier_error: f64,
    /// The eigen-residual of the trivial mode there ([`PipeCycleRecord::eigen_residual`]).
    pub eigen_residual: f64,
    /// Collocation intervals of its mesh (more than NTST where it was located on a refined mesh).
    pub ntst: usize,
}

/// Diagnostics of the computation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PipeCycleDiagnostics {
    /// NTST.
    pub ntst: usize,
    /// NCOL.
    pub ncol: usize,
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps.
    pub rejections: usize,
    /// Newton iterations.
    pub newton_iterations: usize,
    /// Sparse LU factorisations.
    pub factorisations: usize,
    /// Mesh re-equidistributions.
    pub mesh_adaptations: usize,
    /// Largest ‖G‖∞ over the branch.
    pub max_residual: f64,
    /// Largest |μ_trivial − 1| over the branch.
    pub max_trivial_multiplier_error: f64,
    /// Largest eigen-residual of the trivial mode over the branch.
    pub max_eigen_residual: f64,
    /// Cycles recomputed on a refined mesh or at a raised degree
    /// ([`PipeCycleOptions::refinement`]; 0 without it).
    pub refined_points: usize,
    /// Cycles whose check ([`MeshRefinement::check`] of the refinement, without one
    /// [`MeshRefinement::default`]'s: the eigen-residual) still exceeds the tolerance.
    pub unverified_points: usize,
    /// Cycles whose |μ_trivial − 1| exceeds the tolerance (the old, ill-conditioned check).
    pub trivial_multiplier_over_tolerance: usize,
    /// Cycles on which the valve flow reverses ([`PipeCycleRecord::flow_reversal`]; not
    /// refined).
    pub flow_reversal_points: usize,
    /// Unverified cycles without flow reversal (those the refinement could not verify).
    pub unverified_smooth_points: usize,
    /// Cycles with flow reversal on the branch's mesh recomputed on meshes aligned to the zeros
    /// of the pressure drop ([`PipeCycleOptions::flow_reversal`]; 0 without it). The records'
    /// `flow_reversal` is that of the recomputed orbit (on Fig 10's q = 10 branch 47 of the 48:
    /// the first has no zero of the pressure drop once recomputed).
    pub flow_reversal_recomputed: usize,
    /// The most collocation points per interval of a cycle on the branch (NCOL without a raised
    /// degree).
    pub max_ncol: usize,
    /// The most intervals of a cycle's mesh on the branch (NTST without refinement).
    pub max_ntst: usize,
    /// Why the branch ended.
    pub termination: String,
}

/// The answer of `prv pipe-cycles`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PipeCycleReport {
    /// The case.
    pub case: PipeCase,
    /// Delay τ.
    pub tau: f64,
    /// Artificial stiffness (None: the DDAE).
    pub stiffness: Option<f64>,
    /// The Hopf point of origin.
    pub hopf: PipeHopf,
    /// The cycles from the Hopf point on.
    pub points: Vec<PipeCycleRecord>,
    /// Folds of cycles.
    pub folds: Vec<PipeSpecialRecord>,
    /// Grazing points.
    pub grazing: Vec<PipeSpecialRecord>,
    /// Diagnostics.
    pub diagnostics: PipeCycleDiagnostics,
}

fn y1(w: &[f64]) -> f64 {
    w[0]
}

/// Samples per mesh interval of the flow-reversal test.
const FLOW_SAMPLES: usize = 16;

/// Whether the valve flow reverses on the orbit of `c` with delay `tau`: the pressure drop
/// `u(t) = y3(t) − f(t) + f(t − τ/T)` (the argument of the signed root in Eq 37; w = (y1, y2,
/// y3, f) for the DDAE and the S-model alike) takes both signs at 16 points per
/// mesh interval.
pub fn flow_reverses(c: &prv_continuation::CyclePoint, tau: f64) -> bool {
    let orbit = &c.orbit;
    let theta = tau / orbit.period;
    let (mut w, mut wd) = (vec![0.0; orbit.dim], vec![0.0; orbit.dim]);
    let (mut positive, mut negative) = (false, false);
    for j in 0..orbit.mesh.ntst {
        let (t0, h) = (orbit.mesh.t[j], orbit.mesh.h(j));
        for i in 0..FLOW_SAMPLES {
            let t = t0 + h * i as f64 / FLOW_SAMPLES as f64;
            orbit.eval(t, &mut w);
            orbit.eval(t - theta, &mut wd);
            let u = w[2] - w[3] + wd[3];
            positive |= u > 0.0;
            negative |= u < 0.0;
        }
    }
    positive && negative
}

/// The Hopf point a branch starts from: the located point, its Lyapunov coefficient (unit-norm
/// eigenvector) and the summary with the lift-normalised l1.
#[derive(Debug, Clone, PartialEq)]
pub struct PipeHopfStart {
    /// The located Hopf point.
    pub hopf: DelayHopfPoint,
    /// Its first Lyapunov coefficient.
    pub lyapunov: LyapunovCoefficient,
    /// The summary.
    pub summary: PipeHopf,
}

/// The first (smallest-β) Hopf point on the β range of `o`.
pub fn pipe_hopf_start(
    case: &PipeCase,
    o: &PipeCycleOptions,
) -> Result<PipeHopfStart, AnalysisError> {
    if !(o.beta_min > 0.0 && o.beta_max > o.beta_min && o.beta_points >= 2) {
        return Err(ContinuationError::InvalidInput(format!(
            "need 0 < beta_min < beta_max and at least 2 grid points (got {}, {}, {})",
            o.beta_min, o.beta_max, o.beta_points
        ))
        .into());
    }
    // the parameters are validated before the search (a one-line model error)
    case.parameters(o.beta_min, o.tau, o.stiffness)?;
    let grid: Vec<f64> = (0..o.beta_points)
        .map(|i| o.beta_min * (o.beta_max / o.beta_min).powf(i as f64 / (o.beta_points - 1) as f64))
        .collect();
    let hopt = HopfOptions {
        roots: RootOptions {
            nodes: o.nodes,
            ..RootOptions::default()
        },
        ..HopfOptions::default()
    };
    let (hopf, lyapunov, summary) =
        hopf_points_with_lyapunov(case, o.tau, o.stiffness, &grid, &hopt)?
            .into_iter()
            .next()
            .ok_or_else(|| ContinuationError::NoSpecialPoint {
                kind: "Hopf",
                parameter: "beta".into(),
                from: o.beta_min,
                to: o.beta_max,
            })?;
    Ok(PipeHopfStart {
        hopf,
        lyapunov,
        summary,
    })
}

/// The raw cycle branch and its Hopf point (see [`PipeCycleOptions`]).
pub fn pipe_cycle_branch(
    case: &PipeCase,
    o: &PipeCycleOptions,
) -> Result<(PipeHopf, DelayCycleBranch), AnalysisError> {
    let start = pipe_hopf_start(case, o)?;
    let branch = pipe_cycle_branch_from(case, o, &start)?;
    Ok((start.summary, branch))
}

/// The cycle branch from a located Hopf point (see [`PipeCycleOptions`]; the β range bounds the
/// branch).
pub fn pipe_cycle_branch_from(
    case: &PipeCase,
    o: &PipeCycleOptions,
    start: &PipeHopfStart,
) -> Result<DelayCycleBranch, AnalysisError> {
    let mut ignore = |_: &prv_continuation::StepRecord<'_>| std::ops::ControlFlow::Continue(());
    Ok(checked_branch(case, o, start, &mut ignore)?.branch)
}

/// A branch with the Floquet check of each of its cycles and special points.
struct CheckedBranch {
    branch: DelayCycleBranch,
    points: Vec<DeflatedFloquet>,
    /// The error of each point's non-trivial multipliers (its eigen-residual, with the Ritz
    /// residuals for a recomputed flow-reversal cycle).
    multiplier_errors: Vec<f64>,
    /// Flow-reversal cycles recomputed ([`PipeCycleOptions::flow_reversal`]).
    recomputed: usize,
    special: Vec<DeflatedFloquet>,
}

/// The branch from a located Hopf point, verified if `o.refinement`, with its Floquet checks;
/// `observer` is called after every accepted continuation step.
fn checked_branch(
    case: &PipeCase,
    o: &PipeCycleOptions,
    start: &PipeHopfStart,
    observer: &mut dyn ContinuationObserver,
) -> Result<CheckedBranch, AnalysisError> {
    let (hp, ly) = (&start.hopf, &start.lyapunov);
    let w = case.equilibrium()?;
    let params = case.parameters(hp.parameter, o.tau, o.stiffness)?;
    let settings = delay_settings(o);
    let mesh = Mesh::uniform(o.ntst, o.ncol)?;
    let grazing: Option<prv_continuation::GrazingFn<'_>> = Some(&y1);
    let (ddae, dde) = (
        Ddae(&VesselValvePipe::default()),
        Dde(&VesselValvePipeStiff::default()),
    );
    let sys: &dyn DelayedSystem = match o.stiffness {
        None => &ddae,
        Some(_) => &dde,
    };
    let start = DelayHopfStart {
        equilibrium: &w,
        params: &params,
        parameter: "beta",
        hopf: hp,
        lyapunov: ly,
    };
    let mut branch =
        delay_cycles_from_hopf_observed(sys, &start, mesh, grazing, &settings, observer)?;
    if o.stop_at_grazing {
        truncate_at_grazing(&mut branch);
    }
    let mut points = floquet_checks(sys, &branch, &branch.points, &settings)?;
    if let Some(r) = &o.refinement {
        let smooth: Vec<bool> = branch
            .points
            .iter()
            .map(|c| !flow_reverses(c, o.tau))
            .collect();
        let refine = BranchRefinement {
            smooth: &smooth,
            grazing,
            refinement: r,
        };
        verify_branch(sys, &mut branch, &mut points, &settings, &refine)?;
    }
    let mut multiplier_errors: Vec<f64> = points.iter().map(|f| f.eigen_residual).collect();
    let mut recomputed = 0;
    if let (Some(r), None) = (&o.flow_reversal, o.stiffness) {
        let verified =
            crate::pipe_flow_reversal_branch::verify_flow_reversal_cycles(&branch, o.tau, r);
        recomputed = verified.len();
        for v in verified {
            branch.points[v.index] = v.point;
            points[v.index] = v.floquet;
            multiplier_errors[v.index] = v.multiplier_error;
        }
    }
    let special: Vec<_> = branch.special.iter().map(|s| s.point.clone()).collect();
    let special = floquet_checks(sys, &branch, &special, &settings)?;
    Ok(CheckedBranch {
        branch,
        points,
        multiplier_errors,
        recomputed,
        special,
    })
}

/// The Floquet checks of `cycles` of `branch` ([`delay_cycle_floquet`]), in parallel.
fn floquet_checks(
    sys: &dyn DelayedSystem,
    branch: &DelayCycleBranch,
    cycles: &[prv_continuation::CyclePoint],
    settings: &DelayCycleSettings,
) -> Result<Vec<DeflatedFloquet>, AnalysisError> {
    use rayon::prelude::*;
    Ok(cycles
        .par_iter()
        .map(|c| delay_cycle_floquet(sys, branch, c, settings))
        .collect::<Result<_, _>>()?)
}

/// The check of `r` of a cycle with Floquet check `f`.
fn check_value(r: &MeshRefinement, c: &prv_continuation::CyclePoint, f: &DeflatedFloquet) -> f64 {
    match r.check {
        VerificationCheck::TrivialMultiplier => c.trivial_multiplier_error,
        VerificationCheck::EigenResidual => f.eigen_residual,
    }
}

/// The collocation settings of a branch (see [`PipeCycleOptions`]).
fn delay_settings(o: &PipeCycleOptions) -> DelayCycleSettings {
    DelayCycleSettings {
        cycles: CycleSettings {
            continuation: ContinuationSettings {
                ds: o.ds,
                ds_max: o.ds_max,
                max_steps: o.max_steps,
                bounds: vec![(o.beta_min, o.beta_max)],
                // beyond grazing the smooth orbit penetrates the seat: do not compute it
                stop_at: if o.stop_at_grazing {
                    vec!["GR"]
                } else {
                    Vec::new()
                },
                ..CycleSettings::default().continuation
            },
            hopf_amplitude: Some(o.hopf_amplitude),
            ..Default::default()
        },
        // the S-model's pressure component is stiff (S h T ≫ 1): L-stable Radau collocation
        nodes: o.nodes_kind,
    }
}

/// What [`verify_branch`] refines with: the cycles it may refine (`smooth`: no flow reversal),
/// the branch's grazing function and the refinement's options.
#[derive(Clone, Copy)]
struct BranchRefinement<'a> {
    smooth: &'a [bool],
    grazing: Option<prv_continuation::GrazingFn<'a>>,
    refinement: &'a MeshRefinement,
}

/// Verifies the branch in place: the cycles whose check (`r.check`, from their Floquet checks
/// `checks`) exceeds `r.tolerance` and whose orbit is `smooth` (no flow reversal) are replaced
/// by their refined versions (and their checks recomputed), the folds by their relocation on doubled meshes ([`refine_delay_cycle`],
/// [`relocate_delay_fold`]), in parallel (each cycle on its own; the result does not depend on
/// the order).
fn verify_branch(
    sys: &dyn DelayedSystem,
    branch: &mut DelayCycleBranch,
    checks: &mut [DeflatedFloquet],
    settings: &DelayCycleSettings,
    refine: &BranchRefinement<'_>,
) -> Result<(), AnalysisError> {
    use rayon::prelude::*;
    let BranchRefinement {
        smooth,
        grazing,
        refinement: r,
    } = *refine;
    let b = &*branch;
    let failing: Vec<usize> = (0..b.points.len())
        .filter(|&k| smooth[k] && !(check_value(r, &b.points[k], &checks[k]) <= r.tolerance))
        .collect();
    let refined: Vec<RefinedCycle> = failing
        .par_iter()
        .map(|&k| refine_delay_cycle(sys, b, k, grazing, settings, r))
        .collect::<Result<_, _>>()?;
    let folds: Vec<usize> = (0..b.special.len())
        .filter(|&s| b.special[s].kind == CycleSpecialKind::Fold)
        .collect();
    let relocated: Vec<RefinedCycle> = folds
        .par_iter()
        .map(|&s| relocate_delay_fold(sys, b, s, grazing, settings, r))
        .collect::<Result<_, _>>()?;
    let replaced: Vec<prv_continuation::CyclePoint> =
        refined.into_iter().map(|c| c.point).collect();
    let rechecked = floquet_checks(sys, b, &replaced, settings)?;
    for ((k, c), f) in failing.into_iter().zip(replaced).zip(rechecked) {
        branch.points[k] = c;
        checks[k] = f;
    }
    for (s, c) in folds.into_iter().zip(relocated) {
        branch.special[s].point = c.point;
    }
    Ok(())
}

/// Drops the points after the first grazing point (the smooth orbit then crosses the seat) and
/// ends the branch with the grazing cycle.
fn truncate_at_grazing(b: &mut DelayCycleBranch) {
    let Some(pos) = b
        .special
        .iter()
        .position(|s| s.kind == CycleSpecialKind::Grazing)
    else {
        return;
    };
    let gr = b.special[pos].clone();
    b.special.truncate(pos + 1);
    b.points.truncate(gr.after + 1);
    b.points.push(gr.point);
}

fn special(p: &prv_continuation::CyclePoint, f: &DeflatedFloquet) -> PipeSpecialRecord {
    let (y1_min, y1_max) = p.component_range(0);
    PipeSpecialRecord {
        beta: p.parameter,
        period: p.period,
        y1_min,
        y1_max,
        trivial_multiplier_error: p.trivial_multiplier_error,
        eigen_residual: f.eigen_residual,
        ntst: p.orbit.mesh.ntst,
    }
}

/// The first 8 of the multipliers `(re, im)`.
fn multiplier_records(z: impl IntoIterator<Item = (f64, f64)>) -> Vec<PipeMultiplier> {
    z.into_iter()
        .take(8)
        .map(|(re, im)| PipeMultiplier { re, im })
        .collect()
}

/// The record of cycle `c` with its Floquet check `f` and the error `multiplier_error` of its
/// non-trivial multipliers, verified when its eigen-residual is at most `tolerance`.
fn cycle_record(
    c: &prv_continuation::CyclePoint,
    (f, multiplier_error): (&DeflatedFloquet, f64),
    tolerance: f64,
    tau: f64,
) -> PipeCycleRecord {
    let (y1_min, y1_max) = c.component_range(0);
    let moduli: Vec<f64> = f.multipliers.iter().map(|z| z.norm()).collect();
    let largest = moduli.iter().copied().fold(0.0, f64::max);
    let stability = orbit_stability(largest < 1.0, moduli, multiplier_error);
    PipeCycleRecord {
        beta: c.parameter,
        period: c.period,
        y1_min,
        y1_max,
        stable: stability == Stability::Stable,
        stability,
        multipliers: multiplier_records(c.multipliers.iter().map(|z| (z.re, z.im))),
        trivial_multiplier_error: c.trivial_multiplier_error,
        eigen_residual: f.eigen_residual,
        nontrivial_multipliers: multiplier_records(f.multipliers.iter().map(|z| (z.re, z.im))),
        verified: f.eigen_residual <= tolerance,
        flow_reversal: flow_reverses(c, tau),
        ntst: c.orbit.mesh.ntst,
        ncol: c.orbit.mesh.ncol,
    }
}

/// The cycle branch of the pipe model in β from its first Hopf point (see [`PipeCycleOptions`]).
pub fn pipe_cycles(
    case: &PipeCase,
    o: &PipeCycleOptions,
) -> Result<PipeCycleReport, AnalysisError> {
    pipe_cycles_watched(case, o, &NoProgress)
}

/// [`pipe_cycles`] reporting one unit of `progress` per accepted continuation step of the cycle
/// branch (announced: [`PipeCycleOptions::max_steps`]); the branch ends early when
/// [`Progress::stop_requested`].
pub fn pipe_cycles_watched(
    case: &PipeCase,
    o: &PipeCycleOptions,
    progress: &dyn Progress,
) -> Result<PipeCycleReport, AnalysisError> {
    let start = pipe_hopf_start(case, o)?;
    let watch = StepWatch::new(progress, None)?;
    watch.expect(o.max_steps);
    let checked = checked_branch(case, o, &start, &mut watch.observer())?;
    let (hopf, br) = (start.summary, &checked.branch);
    let refinement = o.refinement.clone().unwrap_or_default();
    let tolerance = refinement.tolerance;
    let points: Vec<PipeCycleRecord> = br
        .points
        .iter()
        .zip(checked.points.iter().zip(&checked.multiplier_errors))
        .map(|(c, (f, &e))| cycle_record(c, (f, e), tolerance, o.tau))
        .collect();
    let specials = |kind: CycleSpecialKind| -> Vec<PipeSpecialRecord> {
        br.special
            .iter()
            .zip(&checked.special)
            .filter(|(s, _)| s.kind == kind)
            .map(|(s, f)| special(&s.point, f))
            .collect()
    };
    let (folds, grazing) = (
        specials(CycleSpecialKind::Fold),
        specials(CycleSpecialKind::Grazing),
    );
    let diagnostics = PipeCycleDiagnostics {
        ntst: o.ntst,
        ncol: o.ncol,
        steps: br.steps(),
        rejections: br.rejections(),
        newton_iterations: br.newton_iterations(),
        factorisations: br.condensations,
        mesh_adaptations: br.mesh_adaptations,
        max_residual: br.max_residual(),
        max_trivial_multiplier_error: br.max_trivial_multiplier_error(),
        max_eigen_residual: points.iter().fold(0.0, |a, p| a.max(p.eigen_residual)),
        refined_points: br
            .points
            .iter()
            .filter(|p| p.orbit.mesh.ntst > o.ntst || p.orbit.mesh.ncol > o.ncol)
            .count(),
        unverified_points: br
            .points
            .iter()
            .zip(&checked.points)
            .filter(|(c, f)| !(check_value(&refinement, c, f) <= tolerance))
            .count(),
        trivial_multiplier_over_tolerance: br
            .points
            .iter()
            .filter(|p| !(p.trivial_multiplier_error <= tolerance))
            .count(),
        flow_reversal_points: points.iter().filter(|p| p.flow_reversal).count(),
        unverified_smooth_points: br
            .points
            .iter()
            .zip(&checked.points)
            .zip(&points)
            .filter(|((c, f), p)| {
                !p.flow_reversal && !(check_value(&refinement, c, f) <= tolerance)
            })
            .count(),
        flow_reversal_recomputed: checked.recomputed,
        max_ncol: br
            .points
            .iter()
            .map(|p| p.orbit.mesh.ncol)
            .fold(o.ncol, usize::max),
        max_ntst: br
            .points
            .iter()
            .map(|p| p.orbit.mesh.ntst)
            .fold(o.ntst, usize::max),
        termination: format!("{:?}", br.termination),
    };
    Ok(PipeCycleReport {
        case: *case,
        tau: o.tau,
        stiffness: o.stiffness,
        hopf,
        points,
        folds,
        grazing,
        diagnostics,
    })
}

/// One model of the convergence study in S: the Hopf point, l1 and the first fold of cycles.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StiffnessRow {
    /// S (None: the DDAE, the limit S → ∞).
    pub stiffness: Option<f64>,
    /// β_cr of the first Hopf point.
    pub beta_cr: f64,
    /// ω there.
    pub omega: f64,
    /// l1 (lift-normalised eigenvector).
    pub l1: f64,
    /// β of the first fold of cycles on the branch (None: none within the step budget).
    pub fold_beta: Option<f64>,
    /// `|μ_trivial − 1|` at the fold.
    pub fold_trivial_multiplier_error: Option<f64>,
}

/// The S-models at `stiffnesses` and the DDAE (last row) with the options `o` (its `stiffness`
/// is overridden), computed in parallel.
pub fn convergence_in_stiffness(
    case: &PipeCase,
    o: &PipeCycleOptions,
    stiffnesses: &[f64],
) -> Result<Vec<StiffnessRow>, AnalysisError> {
    use rayon::prelude::*;
    let models: Vec<Option<f64>> = stiffnesses
        .iter()
        .map(|&s| Some(s))
        .chain(std::iter::once(None))
        .collect();
    models
        .par_iter()
        .map(|&stiffness| {
            let oo = PipeCycleOptions {
                stiffness,
                ..o.clone()
            };
            let (h, b) = pipe_cycle_branch(case, &oo)?;
            let fold = b.of_kind(CycleSpecialKind::Fold).next();
            Ok(StiffnessRow {
                stiffness,
                beta_cr: h.beta,
                omega: h.omega,
                l1: h.l1,
                fold_beta: fold.map(|f| f.point.parameter),
                fold_trivial_multiplier_error: fold.map(|f| f.point.trivial_multiplier_error),
            })
        })
        .collect()
}
