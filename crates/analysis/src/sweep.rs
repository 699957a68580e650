//! Brute-force bifurcation diagrams of the vessel–valve model with impacts (Section 4.3).
//!
//! The flow rate q is swept up from `q_min` and down from `q_max` in steps Δq (default 0.2).
//! At each step the final state of the previous step, with its lift perturbed by 15 %
//! (`y1 → 1.15 y1`), starts a run of ΔT = 1000 whose steady state is classified by
//! [`crate::steady`] (the transient rule is documented there). The up sweep starts from the
//! equilibrium at `q_min`, perturbed the same way. The down sweep starts either from the
//! emergency opening `(0, 0, δ)` at `q_max` ([`DownStart::Emergency`], default: the large
//! perturbation of Section 4.3's last paragraphs, so the down sweep follows the large-amplitude
//! attractor if there is one; the two sweeps then run in parallel) or from the end of the up
//! sweep ([`DownStart::UpSweepEnd`], the paper's literal order, sequential).
//!
//! Where the two sweeps disagree at the same q (different classes, or different largest lifts
//! beyond [`SweepOptions::agree_rtol`]), two attractors coexist: the contiguous runs of such q
//! are the bistable ranges (hysteresis), each end known to within one step Δq. A q where the
//! equilibrium is linearly stable (Eq 19) but a sweep found another attractor belongs to a
//! bistable range too (the stable equilibrium is an attractor of its own), so a range is not
//! missed when both sweeps land on the same oscillation. Points whose
//! transient still drifts after all extensions (see [`crate::steady`], rule 4) are reported but
//! cannot establish a disagreement. A disagreement of two motions (neither the stable
//! equilibrium) is **confirmed** by a longer run: both are continued from their final states for
//! [`SweepOptions::confirm_factor`] × ΔT, and the point counts only if the two longer runs still
//! differ (a slow transient near a period doubling, or two samples of one chaotic chatter, come
//! out as one attractor and are listed in [`Sweep::unconfirmed`] instead).

use crate::error::AnalysisError;
use crate::hopf_closed_form::{hopf_points_in_q, ClosedFormHopfPoint};
use crate::progress::Progress;
use crate::runs::{run_chains, Chains, GridPoint, Header, Outcome, RunControl, Shard};
use crate::safety::steady_json;
use crate::steady::{steady_state, SteadyClass, SteadyOptions, SteadyState, Trend};
use prv_model::closed_form::vessel_valve::{equilibrium, linear_stability};
use prv_model::valve::ValveParameter;
use prv_model::{ValvePoint, VesselValve};
use serde::{Deserialize, Serialize};

/// Where the down sweep starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DownStart {
    /// From the emergency opening `(0, 0, δ)` at `q_max`; up and down run in parallel.
    #[default]
    Emergency,
    /// From the final state of the up sweep (perturbed), after it.
    UpSweepEnd,
}

/// Options of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepOptions {
    /// Lower end of the sweep (default 0.2).
    pub q_min: f64,
    /// Upper end (default 15).
    pub q_max: f64,
    /// Step Δq (default 0.2, the paper's).
    pub dq: f64,
    /// Relative perturbation of the lift at each step (default 0.15, the paper's 15 %).
    pub perturbation: f64,
    /// Where the down sweep starts.
    pub down_start: DownStart,
    /// Steady-state run and classification options (ΔT = 1000 by default).
    pub steady: SteadyOptions,
    /// Relative difference of the largest lifts above which up and down disagree (default 0.05
    /// of the larger oscillation range).
    pub agree_rtol: f64,
    /// Absolute part of that threshold (default 1e-3).
    pub agree_atol: f64,
    /// A disagreement of two motions is confirmed by runs this many times ΔT long from the two
    /// final states (default 4; see the module documentation).
    pub confirm_factor: f64,
}

impl Default for SweepOptions {
    fn default() -> Self {
        SweepOptions {
            q_min: 0.2,
            q_max: 15.0,
            dq: 0.2,
            perturbation: 0.15,
            down_start: DownStart::Emergency,
            steady: SteadyOptions::default(),
            agree_rtol: 0.05,
            agree_atol: 1e-3,
            confirm_factor: 4.0,
        }
    }
}

/// One step of a sweep: its steady state, or the error that stopped the simulation there.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepPoint {
    /// Flow rate.
    pub q: f64,
    /// The steady state (absent if the simulation failed).
    pub steady: Option<SteadyState>,
    /// The failure, if any (the next step then starts from the last good state).
    pub error: Option<String>,
}

/// A q range where the sweeps disagree: two attractors coexist.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Bistable {
    /// First disagreeing q.
    pub q_min: f64,
    /// Last disagreeing q.
    pub q_max: f64,
    /// Classes of the up sweep over the range.
    pub up_classes: Vec<SteadyClass>,
    /// Classes of the down sweep over the range.
    pub down_classes: Vec<SteadyClass>,
}

/// The grazing estimate: where the smallest lift of the impact-free oscillation reaches zero.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Grazing {
    /// Estimate by linear extrapolation of `y1_min(q)` of the last two impact-free points,
    /// clamped into the bracket.
    pub q: f64,
    /// The last impact-free and the first impacting q.
    pub bracket: (f64, f64),
}

/// A bifurcation diagram.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sweep {
    /// Damping ratio.
    pub zeta: f64,
    /// Stiffness.
    pub beta: f64,
    /// Set pressure.
    pub delta: f64,
    /// The q values of both sweeps (increasing).
    pub q: Vec<f64>,
    /// The closed-form equilibrium lift y1*(q) (Eq 15) at each q.
    pub equilibrium: Vec<f64>,
    /// Linear stability of the equilibrium at each q (Eq 19).
    pub stable: Vec<bool>,
    /// Up sweep, in increasing q.
    pub up: Vec<SweepPoint>,
    /// Down sweep, in increasing q (computed from `q_max` down).
    pub down: Vec<SweepPoint>,
    /// The q ranges where the sweeps disagree (confirmed by longer runs where both are motions).
    pub bistable: Vec<Bistable>,
    /// The q where the sweeps ended on different motions but the longer runs from both ended on
    /// one attractor: not bistable.
    pub unconfirmed: Vec<f64>,
    /// The Hopf points in the swept range (closed form).
    pub hopf: Vec<ClosedFormHopfPoint>,
    /// Grazing on the up sweep (onset of impacts after an impact-free oscillation).
    pub grazing_up: Option<Grazing>,
    /// Grazing on the down sweep (end of impacts towards lower q with an impact-free
    /// oscillation next to it).
    pub grazing_down: Option<Grazing>,
    /// Failed points in both sweeps.
    pub failures: usize,
    /// Where the down sweep started.
    pub down_start: DownStart,
}

pub(crate) fn grid(o: &SweepOptions) -> Result<Vec<f64>, AnalysisError> {
    if !(o.q_min > 0.0 && o.q_max > o.q_min && o.q_max.is_finite()) {
        return Err(AnalysisError::InvalidRange {
            name: "--q-min/--q-max".into(),
            reason: format!("need 0 < q_min < q_max, got {} and {}", o.q_min, o.q_max),
        });
    }
    if !(o.dq > 0.0 && o.dq.is_finite()) {
        return Err(AnalysisError::InvalidOption {
            name: "dq".into(),
            value: o.dq,
            requirement: "must be finite and > 0".into(),
        });
    }
    let n = ((o.q_max - o.q_min) / o.dq + 1e-9).floor() as usize + 1;
    if n < 2 {
        return Err(AnalysisError::InvalidRange {
            name: "--dq".into(),
            reason: format!("the step {} leaves fewer than 2 points in the range", o.dq),
        });
    }
    if n > 100_000 {
        return Err(AnalysisError::InvalidRange {
            name: "--dq".into(),
            reason: format!("{n} steps are too many (at most 100000)"),
        });
    }
    Ok((0..n).map(|i| o.q_min + i as f64 * o.dq).collect())
}

pub(crate) fn perturbed(x: [f64; 3], pert: f64) -> [f64; 3] {
    [x[0] * (1.0 + pert), x[1], x[2]]
}

/// One step of a branch at `q` (and the plan's ζ, δ, β) from `x0`.
pub(crate) fn step(plan: &Plan, q: f64, x0: [f64; 3], o: &SweepOptions) -> SweepPoint {
    let [zeta, delta, beta, _] = plan.point.to_vector();
    match steady_state(&plan.model, &[zeta, delta, beta, q], x0, &o.steady) {
        Ok(s) => SweepPoint {
            q,
            steady: Some(s),
            error: None,
        },
        Err(e) => SweepPoint {
            q,
            steady: None,
            error: Some(e.to_string()),
        },
    }
}

/// The state a branch carries past a point: its final state, or (after a failure) the state
/// before it.
pub(crate) fn carry(x: [f64; 3], p: &SweepPoint) -> [f64; 3] {
    p.steady.as_ref().map_or(x, |s| s.final_state)
}

/// One branch of the sweep: the steps at `qs` in order, each from the (perturbed) end of the
/// one before.
fn run_branch(
    plan: &Plan,
    qs: &[f64],
    start: [f64; 3],
    o: &SweepOptions,
    progress: &dyn Progress,
) -> Vec<SweepPoint> {
    let mut x = start;
    let mut out = Vec::with_capacity(qs.len());
    for (k, &q) in qs.iter().enumerate() {
        let x0 = if k == 0 {
            x
        } else {
            perturbed(x, o.perturbation)
        };
        let p = step(plan, q, x0, o);
        x = carry(x, &p);
        out.push(p);
        progress.advance(1);
    }
    out
}

/// Whether two steady states are the same attractor (see the module documentation).
pub fn same_attractor(a: &SteadyState, b: &SteadyState, rtol: f64, atol: f64) -> bool {
    use SteadyClass::*;
    let family = |c: SteadyClass| match c {
        Equilibrium => 0,
        Oscillation => 1,
        Chatter | Irregular => 2,
    };
    if family(a.class) != family(b.class) {
        return false;
    }
    let range = (a.y1_max - a.y1_min).max(b.y1_max - b.y1_min);
    (a.y1_max - b.y1_max).abs() <= atol + rtol * range
        && (a.y1_min - b.y1_min).abs() <= atol + rtol * range
}

/// A classification that can establish bistability: settled, a decay to the equilibrium, or
/// irregular; not a transient still drifting after all extensions.
fn confirmed(s: &SteadyState) -> bool {
    !matches!(s.trend, Trend::Drifting { .. })
}

fn has_impacts(s: &SteadyState) -> bool {
    s.impacts_in_window + s.seatings_in_window > 0
}

/// Grazing along `pts` taken in the order given (`pts` in sweep order).
fn grazing(pts: &[&SweepPoint]) -> Option<Grazing> {
    for k in 1..pts.len() {
        let (a, b) = (pts[k - 1].steady.as_ref()?, pts[k].steady.as_ref()?);
        if a.class == SteadyClass::Oscillation && a.settled && has_impacts(b) {
            let (qa, qb) = (pts[k - 1].q, pts[k].q);
            let mut q = qb;
            if k >= 2 {
                if let Some(c) = pts[k - 2].steady.as_ref() {
                    if c.class == SteadyClass::Oscillation {
                        let qc = pts[k - 2].q;
                        let slope = (a.y1_min - c.y1_min) / (qa - qc);
                        if slope.is_finite() && slope != 0.0 {
                            q = qa - a.y1_min / slope;
                        }
                    }
                }
            }
            let (lo, hi) = (qa.min(qb), qa.max(qb));
            return Some(Grazing {
                q: q.clamp(lo, hi),
                bracket: (qa, qb),
            });
        }
    }
    None
}

pub(crate) fn plan(point: &ValvePoint, o: &SweepOptions) -> Result<Plan, AnalysisError> {
    plan_on(point, o, grid(o)?)
}

/// The plan of a sweep over the increasing flow rates `qs` (the uniform grid of `o`, or a
/// refined one: [`crate::sweep_refined`]).
pub(crate) fn plan_on(
    point: &ValvePoint,
    o: &SweepOptions,
    qs: Vec<f64>,
) -> Result<Plan, AnalysisError> {
    let point = *point;
    if !(o.perturbation.is_finite() && o.perturbation > -1.0) {
        return Err(AnalysisError::InvalidOption {
            name: "perturbation".into(),
            value: o.perturbation,
            requirement: "must be finite and > -1".into(),
        });
    }
    if !(o.confirm_factor >= 1.0 && o.confirm_factor.is_finite()) {
        return Err(AnalysisError::InvalidOption {
            name: "confirm_factor".into(),
            value: o.confirm_factor,
            requirement: "must be finite and ≥ 1".into(),
        });
    }
    let model = o.steady.model()?;
    let mut equilibrium_lift = Vec::with_capacity(qs.len());
    let mut stable = Vec::with_capacity(qs.len());
    for &q in &qs {
        let at_q = point.with(ValveParameter::Q, q)?;
        equilibrium_lift.push(equilibrium(&at_q)?.y1);
        stable.push(linear_stability(&at_q)?.stable);
    }
    let e0 = equilibrium(&point.with(ValveParameter::Q, qs[0])?)?;
    let up_start = perturbed([e0.y1, e0.y2, e0.y3], o.perturbation);
    Ok(Plan {
        point,
        qs,
        equilibrium_lift,
        stable,
        up_start,
        model,
    })
}

/// What a sweep computes before its branches: the q grid, the equilibrium and its stability
/// along it, the start of the up sweep and the model.
pub(crate) struct Plan {
    /// ζ, δ, β of the sweep (its q is not used: q runs over `qs`).
    pub(crate) point: ValvePoint,
    pub(crate) qs: Vec<f64>,
    equilibrium_lift: Vec<f64>,
    pub(crate) stable: Vec<bool>,
    pub(crate) up_start: [f64; 3],
    model: VesselValve,
}

/// Whether up and down differ at each q (both in increasing q): beside the linearly stable
/// equilibrium any other confirmed attractor differs from it; two disagreeing motions differ
/// only if the longer runs from both still disagree ([`confirmed_disagreement`]). Also the q of
/// the disagreements the longer runs did not confirm.
fn differing_points(
    p: &Plan,
    o: &SweepOptions,
    up: &[SweepPoint],
    down: &[SweepPoint],
) -> (Vec<bool>, Vec<f64>) {
    use rayon::prelude::*;
    let verdicts: Vec<(bool, bool)> = up
        .par_iter()
        .zip(down)
        .enumerate()
        .map(|(i, (u, d))| {
            let pair = match (&u.steady, &d.steady) {
                (Some(a), Some(b)) if confirmed(a) && confirmed(b) => Some((a, b)),
                _ => None,
            };
            let disagree =
                pair.is_some_and(|(a, b)| !same_attractor(a, b, o.agree_rtol, o.agree_atol));
            // a linearly stable equilibrium is an attractor: any other attractor found there
            // coexists with it, even if both sweeps found the same one
            let beside_stable = p.stable[i]
                && [u, d].iter().any(|p| {
                    p.steady
                        .as_ref()
                        .is_some_and(|s| confirmed(s) && s.class != SteadyClass::Equilibrium)
                });
            let two_motions = pair.is_some_and(|(a, b)| {
                a.class != SteadyClass::Equilibrium && b.class != SteadyClass::Equilibrium
            });
            match pair {
                Some((a, b)) if disagree && two_motions && !beside_stable => {
                    let real = confirmed_disagreement(p, u.q, a, b, o);
                    (real, !real)
                }
                _ => (disagree || beside_stable, false),
            }
        })
        .collect();
    let unconfirmed = up
        .iter()
        .zip(&verdicts)
        .filter(|(_, v)| v.1)
        .map(|(u, _)| u.q)
        .collect();
    (verdicts.into_iter().map(|v| v.0).collect(), unconfirmed)
}

/// Whether two disagreeing motions at `q` are two attractors: continued from their final states
/// for `o.confirm_factor` × ΔT, the two longer runs are still not [`same_attractor`] (a failed
/// or drifting longer run confirms nothing).
fn confirmed_disagreement(
    p: &Plan,
    q: f64,
    a: &SteadyState,
    b: &SteadyState,
    o: &SweepOptions,
) -> bool {
    let long = SweepOptions {
        steady: SteadyOptions {
            t_run: o.steady.t_run * o.confirm_factor,
            ..o.steady.clone()
        },
        ..o.clone()
    };
    let (la, lb) = rayon::join(
        || step(p, q, a.final_state, &long),
        || step(p, q, b.final_state, &long),
    );
    match (la.steady, lb.steady) {
        (Some(x), Some(y)) if confirmed(&x) && confirmed(&y) => {
            !same_attractor(&x, &y, o.agree_rtol, o.agree_atol)
        }
        _ => false,
    }
}

/// The sweep from its branches (`down` in run order, from q_max down): grazing, bistable
/// ranges, Hopf points.
pub(crate) fn assemble(
    p: Plan,
    o: &SweepOptions,
    up: Vec<SweepPoint>,
    mut down: Vec<SweepPoint>,
) -> Result<Sweep, AnalysisError> {
    let grazing_up = grazing(&up.iter().collect::<Vec<_>>());
    let grazing_down = grazing(&down.iter().collect::<Vec<_>>());
    down.reverse();
    let (differ, unconfirmed) = differing_points(&p, o, &up, &down);
    let mut bistable: Vec<Bistable> = Vec::new();
    let mut open: Option<Bistable> = None;
    for ((u, d), differ) in up.iter().zip(&down).zip(differ) {
        if differ {
            let (a, b) = (u.steady.as_ref(), d.steady.as_ref());
            let (ca, cb) = (
                a.map(|s| s.class).unwrap_or(SteadyClass::Irregular),
                b.map(|s| s.class).unwrap_or(SteadyClass::Irregular),
            );
            match open.as_mut() {
                Some(r) => {
                    r.q_max = u.q;
                    r.up_classes.push(ca);
                    r.down_classes.push(cb);
                }
                None => {
                    open = Some(Bistable {
                        q_min: u.q,
                        q_max: u.q,
                        up_classes: vec![ca],
                        down_classes: vec![cb],
                    })
                }
            }
        } else if let Some(r) = open.take() {
            bistable.push(r);
        }
    }
    bistable.extend(open);
    let Plan {
        point,
        qs,
        equilibrium_lift,
        stable,
        ..
    } = p;
    let (zeta, beta, delta) = (point.zeta(), point.beta(), point.delta());
    let q_last = *qs.last().unwrap_or(&o.q_max);
    let failures = up.iter().chain(&down).filter(|p| p.error.is_some()).count();
    let hopf = hopf_points_in_q(&point, (qs[0].min(q_last * 0.5), q_last))?
        .into_iter()
        .filter(|h| h.q >= qs[0] && h.q <= q_last)
        .collect();
    Ok(Sweep {
        zeta,
        beta,
        delta,
        q: qs,
        equilibrium: equilibrium_lift,
        stable,
        up,
        down,
        bistable,
        unconfirmed,
        hopf,
        grazing_up,
        grazing_down,
        failures,
        down_start: o.down_start,
    })
}
/// The bifurcation diagram in q at the point's ζ, β, δ (q runs over the grid of `o`): up and
/// down sweeps, bistable ranges, Hopf points and grazing estimates. Each point reports its
/// integrator work; a failed point is recorded with its error.
pub fn sweep(
    point: &ValvePoint,
    o: &SweepOptions,
    progress: &dyn Progress,
) -> Result<Sweep, AnalysisError> {
    let p = plan(point, o)?;
    let (up, down) = branches(&p, o, progress);
    assemble(p, o, up, down)
}

/// The up branch (in increasing q) and the down branch (in its run order, from q_max down) over
/// the plan's grid, side by side or one after the other as `o.down_start` says.
pub(crate) fn branches(
    p: &Plan,
    o: &SweepOptions,
    progress: &dyn Progress,
) -> (Vec<SweepPoint>, Vec<SweepPoint>) {
    let (qs, up_start) = (&p.qs, p.up_start);
    let delta = p.point.delta();
    let rev: Vec<f64> = qs.iter().rev().copied().collect();
    progress.add_total(2 * qs.len() as u64);
    match o.down_start {
        DownStart::Emergency => rayon::join(
            || run_branch(p, qs, up_start, o, progress),
            || run_branch(p, &rev, VesselValve::emergency_opening(delta), o, progress),
        ),
        DownStart::UpSweepEnd => {
            let up = run_branch(p, qs, up_start, o, progress);
            let end = up
                .iter()
                .rev()
                .find_map(|p| p.steady.as_ref().map(|s| s.final_state))
                .unwrap_or(up_start);
            let down = run_branch(p, &rev, perturbed(end, o.perturbation), o, progress);
            (up, down)
        }
    }
}

/// The end of a checkpointed sweep.
#[derive(Debug, Clone, PartialEq)]
pub enum SweepRun {
    /// The whole sweep, assembled from the checkpoint.
    Complete(Box<Sweep>),
    /// The deadline stopped the run; the checkpoint is resumable.
    Stopped {
        /// Points (both branches) in the checkpoint.
        done: usize,
        /// Points of the sweep.
        owned: usize,
    },
}

/// The checkpoint header of a sweep at the point's ζ, β, δ: the q grid and every option that
/// changes a point.
pub fn sweep_header(point: &ValvePoint, o: &SweepOptions, name: &str) -> Header {
    let (zeta, beta, delta) = (point.zeta(), point.beta(), point.delta());
    let n = grid(o).map_or(0, |q| q.len());
    Header::new(
        "sweep",
        name,
        2 * n,
        serde_json::json!({"zeta": zeta, "beta": beta, "delta": delta,
            "q_min": o.q_min, "q_max": o.q_max, "dq": o.dq, "n": n}),
        serde_json::json!({
            "steady": steady_json(&o.steady),
            "perturbation": o.perturbation,
            "down_start": o.down_start,
        }),
        Shard::WHOLE,
    )
}

/// [`sweep`] as a checkpointed run: each step is appended to the checkpoint `ctl.path` as it is
/// done (point `k` of the up branch is index `k`, point `k` of the down branch in its run
/// order, from q_max down, is index `n + k`). Resuming continues each branch from the state
/// its recorded prefix ends in, so a killed-and-resumed sweep gives the same points as an
/// uninterrupted one; the sweep is then assembled from the file.
pub fn sweep_checkpointed(
    point: &ValvePoint,
    o: &SweepOptions,
    name: &str,
    ctl: &RunControl,
    progress: &dyn Progress,
) -> Result<SweepRun, AnalysisError> {
    let p = plan(point, o)?;
    let header = sweep_header(point, o, name);
    let delta = point.delta();
    let n = p.qs.len();
    let (up, down): (Vec<usize>, Vec<usize>) = ((0..n).collect(), (n..2 * n).collect());
    let chains = match o.down_start {
        DownStart::Emergency => vec![up, down],
        DownStart::UpSweepEnd => vec![[up, down].concat()],
    };
    let q_of = |i: usize| if i < n { p.qs[i] } else { p.qs[2 * n - 1 - i] };
    let point = |i: usize| GridPoint {
        index: i,
        indices: vec![i / n, i % n],
        params: serde_json::json!({"q": q_of(i), "branch": if i < n { "up" } else { "down" }}),
    };
    let start = |c: usize| {
        if c == 0 {
            p.up_start
        } else {
            VesselValve::emergency_opening(delta)
        }
    };
    let compute = |g: &GridPoint, pos: usize, x: &[f64; 3]| {
        let x0 = if pos == 0 {
            *x
        } else {
            perturbed(*x, o.perturbation)
        };
        step(&p, q_of(g.index), x0, o)
    };
    let unrepresentable = |g: &GridPoint, reason: String| SweepPoint {
        q: q_of(g.index),
        steady: None,
        error: Some(format!("non-finite result: {reason}")),
    };
    let run = Chains {
        chains: &chains,
        point,
        start,
        compute,
        carry,
        unrepresentable,
    };
    let index = match run_chains(&header, ctl, run, progress)? {
        Outcome::Stopped { done, owned } => return Ok(SweepRun::Stopped { done, owned }),
        Outcome::Complete(index) => index,
    };
    let mut points = index
        .records::<SweepPoint>()
        .map(|r| r.map(|r| r.result))
        .collect::<Result<Vec<_>, _>>()?;
    let down = points.split_off(n);
    Ok(SweepRun::Complete(Box::new(assemble(p, o, points, down)?)))
}
