//! The cycles of a Fig 10 branch on which the valve flow reverses, replaced by their verified
//! discretisations (issue 16 item 3).
//!
//! Each such cycle of the branch is recomputed in the order of the branch with the zeros of the
//! pressure drop as unknowns, on a mesh aligned to them and their delay copies, from its
//! neighbours ([`FlowReversalSequence`]); its record then carries the corrected orbit, the
//! eigen-residual `‖Mv − v‖/‖v‖` of its monodromy operator on that mesh and its dominant
//! non-trivial multipliers by subspace iteration
//! ([`prv_continuation::DelayCycleProblem::dominant_multipliers`]), with which its stability
//! is decided ([`crate::orbit_stability`]). A cycle whose recomputation fails keeps its branch
//! record (and stays unverified).

use crate::pipe_cycles::flow_reverses;
use crate::pipe_flow_reversal::{FlowReversalCycle, FlowReversalRefinement, FlowReversalSequence};
use num_complex::Complex64;
use prv_continuation::{
    CyclePoint, DeflatedFloquet, DelayCycleBranch, DominantMultipliers, SubspaceIteration,
};

/// The refinement of [`verify_flow_reversal_cycles`] by default: the uniform start of 200
/// intervals of degree 7, the zeros as unknowns, the dominant multipliers by subspace iteration
/// ([`SubspaceIteration::default`]), the rest [`FlowReversalRefinement::default`].
pub fn branch_flow_reversal_refinement() -> FlowReversalRefinement {
    FlowReversalRefinement {
        uniform_start: true,
        zeros_as_unknowns: true,
        stability: Some(SubspaceIteration::default()),
        ..Default::default()
    }
}

/// One recomputed flow-reversal cycle of a branch.
#[derive(Debug, Clone, PartialEq)]
pub struct VerifiedFlowReversal {
    /// Its place in the branch's points.
    pub index: usize,
    /// The cycle on its aligned mesh (multipliers: the trivial one as a Rayleigh quotient and
    /// the dominant non-trivial Ritz values).
    pub point: CyclePoint,
    /// Its Floquet check: the eigen-residual and the Ritz values as the deflated multipliers.
    pub floquet: DeflatedFloquet,
    /// The error of its multipliers: the largest of the eigen-residual and the residuals of the
    /// required Ritz pairs (infinite when they did not converge).
    pub multiplier_error: f64,
}

/// The flow-reversal cycles of `branch` (delay `tau`) recomputed in turn with `refinement` (its
/// `stability` must be set; without it nothing is recomputed), those that succeed.
pub fn verify_flow_reversal_cycles(
    branch: &DelayCycleBranch,
    tau: f64,
    refinement: &FlowReversalRefinement,
) -> Vec<VerifiedFlowReversal> {
    let Some(iteration) = &refinement.stability else {
        return Vec::new();
    };
    let mut sequence = FlowReversalSequence::new(&branch.params, refinement);
    let mut verified = Vec::new();
    for (index, c) in branch.points.iter().enumerate() {
        if !flow_reverses(c, tau) {
            continue;
        }
        let Ok(cycle) = sequence.refine(c) else {
            continue;
        };
        if let Some(m) = &cycle.multipliers {
            let (point, floquet, multiplier_error) =
                verified_point(c, &cycle, m, iteration.required);
            verified.push(VerifiedFlowReversal {
                index,
                point,
                floquet,
                multiplier_error,
            });
        }
    }
    verified
}

/// The point, Floquet check and multiplier error of the recomputed cycle `f` of the branch's
/// cycle `c`, with its multipliers `m` (`required` Ritz pairs converged).
fn verified_point(
    c: &CyclePoint,
    f: &FlowReversalCycle,
    m: &DominantMultipliers,
    required: usize,
) -> (CyclePoint, DeflatedFloquet, f64) {
    let trivial = Complex64::new(m.trivial, 0.0);
    let mut full: Vec<Complex64> = std::iter::once(trivial)
        .chain(m.multipliers.iter().copied())
        .collect();
    full.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
    let trivial_index = full.iter().position(|z| *z == trivial).unwrap_or(0);
    let unstable = m.multipliers.iter().filter(|z| z.norm() > 1.0).count();
    let multiplier_error = if m.converged {
        m.residuals
            .iter()
            .take(required)
            .fold(m.eigen_residual, |a, &r| a.max(r))
    } else {
        f64::INFINITY
    };
    let point = CyclePoint {
        parameter: c.parameter,
        period: f.orbit.period,
        orbit: f.orbit.clone(),
        multipliers: full.clone(),
        trivial: trivial_index,
        trivial_multiplier_error: (m.trivial - 1.0).abs(),
        unstable,
        stable: unstable == 0,
        residual: f.collocation_residual.unwrap_or(f64::NAN),
        newton_iterations: f.correction.as_ref().map_or(0, |a| a.iterations),
        mesh_error: f.orbit.mesh_error(),
        grazing_value: c
            .grazing_value
            .map(|_| f.orbit.minimum(&|x: &[f64]| x[0]).0),
    };
    let floquet = DeflatedFloquet {
        eigen_residual: m.eigen_residual,
        multipliers: m.multipliers.clone(),
        full_multipliers: full,
        trivial: trivial_index,
    };
    (point, floquet, multiplier_error)
}
