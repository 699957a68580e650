//! Bifurcation sweeps on a refined q grid: coarse steps where the diagram is smooth, the fine
//! step Δq near every Hopf point and wherever the diagram changes (issue 16 item 2: Δq ≤ 0.1
//! near every Hopf point and bistable range, at a fraction of the cost of a uniform fine sweep).
//!
//! 1. **Coarse pass**: the up and down branches of [`crate::sweep::sweep`] at the coarse step
//!    `SweepOptions::dq` (a whole multiple of [`Refinement::fine_dq`]).
//! 2. **Where to refine**: a coarse interval `[q_i, q_{i+1}]` is refined when
//!    * a closed-form Hopf point (Eq 19's boundary crossed in q) lies within
//!      [`Refinement::hopf_window`] of it, or the equilibrium's linear stability differs at its
//!      ends;
//!    * the up and down sweeps disagree at either end (different attractors, a failed point, or
//!      a motion beside the linearly stable equilibrium: the bistable ranges of the coarse pass
//!      and their ends);
//!    * either branch does not continue smoothly from one end to the other ([`continues`]: a
//!      change of class, of the impacts per period or of the period by more than
//!      [`Refinement::period_ratio`] — a period doubling of the chatter, where the narrow
//!      bistable ranges of Figs 6a and 6b lie —, or a jump of the lift extrema by more than
//!      [`Refinement::amplitude_rtol`] of the oscillation's range).
//! 3. **Fine pass**: the fine points are inserted into the refined intervals and each branch is
//!    walked again in its own direction. An inserted point starts, as in a uniform sweep, from
//!    the final state of the point before it (perturbed); a coarse point after an inserted one is
//!    taken from the coarse pass if the inserted point continues smoothly to it (the uniform
//!    sweep would reach the same attractor there), and is recomputed from the inserted point
//!    otherwise, and so on until the branch is back on the coarse pass's attractors.
//!
//! The result is a [`Sweep`] on the merged grid, assembled as a uniform sweep is (the bistable
//! ranges, their confirmation by longer runs, grazing); each range end is known to within the
//! local step, Δq_fine where the coarse pass saw a change. A bistable range narrower than the
//! coarse step with no change of either branch at the coarse points around it is not seen; the
//! paper's cases are checked against the uniform fine sweep in the tests.

use crate::error::AnalysisError;
use crate::hopf_closed_form::hopf_points_in_q;
use crate::progress::Progress;
use crate::steady::{SteadyClass, SteadyState};
use crate::sweep::{
    assemble, branches, carry, perturbed, plan, plan_on, same_attractor, step, DownStart, Plan,
    Sweep, SweepOptions, SweepPoint,
};
use prv_model::{ValvePoint, VesselValve};

/// Where and how finely a sweep is refined, with the defaults of the report.
#[derive(Debug, Clone, PartialEq)]
pub struct Refinement {
    /// The fine step Δq (default 0.1, the report's resolution); the coarse step
    /// `SweepOptions::dq` must be a whole multiple of it.
    pub fine_dq: f64,
    /// Coarse intervals within this distance in q of a closed-form Hopf point are refined
    /// (default 0.3: the fine step on at least ±0.3 around every Hopf point).
    pub hopf_window: f64,
    /// Two neighbouring periodic states of one branch whose periods differ by more than this
    /// factor do not continue each other (default 1.25: a period doubling or halving).
    pub period_ratio: f64,
    /// Two neighbouring motions of one branch whose largest or smallest lifts differ by more
    /// than `amplitude_atol + amplitude_rtol · range` (range: the larger y1_max − y1_min) do not
    /// continue each other (default 0.15; a smooth branch moves ≈ 0.07 of its range per coarse
    /// step of 0.2 on the paper's cases).
    pub amplitude_rtol: f64,
    /// The absolute part of that threshold (default 0.01).
    pub amplitude_atol: f64,
}

impl Default for Refinement {
    fn default() -> Self {
        Refinement {
            fine_dq: 0.1,
            hopf_window: 0.3,
            period_ratio: 1.25,
            amplitude_rtol: 0.15,
            amplitude_atol: 0.01,
        }
    }
}

/// Whether the steady state `b` at the next flow rate continues `a` smoothly on one branch: the
/// same class and, for motions, the same impacts per period, periods within
/// [`Refinement::period_ratio`] of each other (or both without a period) and lift extrema within
/// the amplitude threshold. Equilibria always continue each other (the equilibrium of Eq 15 is
/// unique and moves smoothly with q).
pub fn continues(a: &SteadyState, b: &SteadyState, r: &Refinement) -> bool {
    if a.class != b.class {
        return false;
    }
    if a.class == SteadyClass::Equilibrium {
        return true;
    }
    let periods_alike = match (a.period, b.period) {
        (Some(pa), Some(pb)) => pa.max(pb) <= r.period_ratio * pa.min(pb) && a.impacts == b.impacts,
        (None, None) => true,
        _ => false,
    };
    let range = (a.y1_max - a.y1_min).max(b.y1_max - b.y1_min);
    let tol = r.amplitude_atol + r.amplitude_rtol * range;
    periods_alike && (a.y1_max - b.y1_max).abs() <= tol && (a.y1_min - b.y1_min).abs() <= tol
}

/// [`continues`] for two sweep points (a failed point continues nothing).
fn points_continue(a: &SweepPoint, b: &SweepPoint, r: &Refinement) -> bool {
    match (&a.steady, &b.steady) {
        (Some(x), Some(y)) => continues(x, y, r),
        _ => false,
    }
}

/// Whether the up and down points at one q are the same attractor, and not a motion beside the
/// linearly stable equilibrium (`stable`): the coarse pass's test for refinement (no longer
/// confirmation runs; those are made once, on the merged grid).
fn coarse_agree(up: &SweepPoint, down: &SweepPoint, stable: bool, o: &SweepOptions) -> bool {
    match (&up.steady, &down.steady) {
        (Some(a), Some(b)) => {
            let motion_beside_stable = stable
                && (a.class != SteadyClass::Equilibrium || b.class != SteadyClass::Equilibrium);
            same_attractor(a, b, o.agree_rtol, o.agree_atol) && !motion_beside_stable
        }
        _ => false,
    }
}

/// The fine points per coarse step: `o.dq / r.fine_dq`, which must be a whole number ≥ 1.
fn subdivisions(o: &SweepOptions, r: &Refinement) -> Result<usize, AnalysisError> {
    let ratio = o.dq / r.fine_dq;
    let k = ratio.round();
    if !(r.fine_dq > 0.0 && r.fine_dq.is_finite() && k >= 1.0 && (ratio - k).abs() < 1e-9 * k) {
        return Err(AnalysisError::InvalidOption {
            name: "fine_dq".into(),
            value: r.fine_dq,
            requirement: format!("must be > 0 and divide the coarse step {} evenly", o.dq),
        });
    }
    Ok(k as usize)
}

/// Which coarse intervals `[qs[i], qs[i+1]]` are refined (module documentation, step 2); `down`
/// in increasing q.
fn refined_intervals(
    p: &Plan,
    o: &SweepOptions,
    r: &Refinement,
    up: &[SweepPoint],
    down: &[SweepPoint],
) -> Result<Vec<bool>, AnalysisError> {
    let qs = &p.qs;
    let (q0, q_last) = (qs[0], qs[qs.len() - 1]);
    let hopf = hopf_points_in_q(&p.point, (q0.min(q_last * 0.5), q_last))?;
    let agree: Vec<bool> = (0..qs.len())
        .map(|i| coarse_agree(&up[i], &down[i], p.stable[i], o))
        .collect();
    Ok((0..qs.len() - 1)
        .map(|i| {
            let (a, b) = (qs[i], qs[i + 1]);
            let near_hopf = hopf
                .iter()
                .any(|h| h.q >= a - r.hopf_window && h.q <= b + r.hopf_window);
            near_hopf
                || p.stable[i] != p.stable[i + 1]
                || !agree[i]
                || !agree[i + 1]
                || !points_continue(&up[i], &up[i + 1], r)
                || !points_continue(&down[i], &down[i + 1], r)
        })
        .collect())
}

/// A point of the merged grid: a coarse point (its index in the coarse grid) or an inserted one.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Node {
    Coarse(usize),
    Inserted(f64),
}

/// One branch of the coarse pass (by coarse index) and the state its run started from.
struct CoarseBranch<'a> {
    points: &'a [SweepPoint],
    start: [f64; 3],
}

/// One branch walked again over the merged grid `nodes` (in the branch's run order; module
/// documentation, step 3).
fn refine_branch(
    fine: &Plan,
    nodes: &[Node],
    coarse: CoarseBranch<'_>,
    o: &SweepOptions,
    r: &Refinement,
    progress: &dyn Progress,
) -> Vec<SweepPoint> {
    let (coarse, mut x) = (coarse.points, coarse.start);
    let mut out: Vec<SweepPoint> = Vec::with_capacity(nodes.len());
    // whether the branch so far has left the coarse pass (an inserted point, or a coarse point
    // recomputed after one)
    let mut off_coarse = false;
    for node in nodes {
        let p = match *node {
            Node::Coarse(i)
                if !off_coarse
                    || out
                        .last()
                        .is_some_and(|l| points_continue(l, &coarse[i], r)) =>
            {
                off_coarse = false;
                coarse[i].clone()
            }
            Node::Coarse(i) => {
                progress.add_total(1);
                let p = step(fine, coarse[i].q, perturbed(x, o.perturbation), o);
                progress.advance(1);
                p
            }
            Node::Inserted(q) => {
                off_coarse = true;
                let p = step(fine, q, perturbed(x, o.perturbation), o);
                progress.advance(1);
                p
            }
        };
        x = carry(x, &p);
        out.push(p);
    }
    out
}

/// The bifurcation diagram in q at the point's ζ, β, δ on the refined grid (module
/// documentation): `o.dq` is the coarse step, [`Refinement::fine_dq`] the step near every Hopf
/// point and wherever the coarse pass sees a change. With `o.dq == r.fine_dq` this is
/// [`crate::sweep::sweep`].
pub fn refined_sweep(
    point: &ValvePoint,
    o: &SweepOptions,
    r: &Refinement,
    progress: &dyn Progress,
) -> Result<Sweep, AnalysisError> {
    let k = subdivisions(o, r)?;
    let coarse = plan(point, o)?;
    let (up, mut down) = branches(&coarse, o, progress);
    if k == 1 {
        return assemble(coarse, o, up, down);
    }
    down.reverse();
    let refine = refined_intervals(&coarse, o, r, &up, &down)?;
    let mut nodes = Vec::with_capacity(coarse.qs.len() * 2);
    for (i, &q) in coarse.qs.iter().enumerate() {
        nodes.push(Node::Coarse(i));
        if refine.get(i).copied().unwrap_or(false) {
            nodes.extend((1..k).map(|j| Node::Inserted(q + j as f64 * r.fine_dq)));
        }
    }
    let qs: Vec<f64> = nodes
        .iter()
        .map(|n| match *n {
            Node::Coarse(i) => coarse.qs[i],
            Node::Inserted(q) => q,
        })
        .collect();
    let inserted = nodes.len() - coarse.qs.len();
    progress.add_total(2 * inserted as u64);
    let fine = plan_on(point, o, qs)?;
    let reversed: Vec<Node> = nodes.iter().rev().copied().collect();
    let up_branch = CoarseBranch {
        points: &up,
        start: coarse.up_start,
    };
    // the down branch's first point (at q_max) is always the coarse pass's, so its start state
    // matters only after a failure there; the up sweep's end for `DownStart::UpSweepEnd`
    let down_start = match o.down_start {
        DownStart::Emergency => VesselValve::emergency_opening(point.delta()),
        DownStart::UpSweepEnd => perturbed(
            up.iter()
                .rev()
                .find_map(|p| p.steady.as_ref().map(|s| s.final_state))
                .unwrap_or(coarse.up_start),
            o.perturbation,
        ),
    };
    let down_branch = CoarseBranch {
        points: &down,
        start: down_start,
    };
    let (up, down) = match o.down_start {
        DownStart::Emergency => rayon::join(
            || refine_branch(&fine, &nodes, up_branch, o, r, progress),
            || refine_branch(&fine, &reversed, down_branch, o, r, progress),
        ),
        DownStart::UpSweepEnd => (
            refine_branch(&fine, &nodes, up_branch, o, r, progress),
            refine_branch(&fine, &reversed, down_branch, o, r, progress),
        ),
    };
    assemble(fine, o, up, down)
}
