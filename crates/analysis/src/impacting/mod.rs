//! Impacting (chatter) periodic orbits of the vessel–valve model and the bistable ranges they
//! form with the stable equilibrium (Section 4.3, Fig 6).
//!
//! A period-1 impacting orbit (one impact per period, free flight between impacts) is found by
//! simulating the emergency opening `(0, 0, δ)` at `q_start` with [`prv_integrate::solve_hybrid`]
//! and taking the last two impacts as the start of the multi-segment BVP of
//! [`prv_continuation::hybrid::orbit`]; it is then continued up and down in q. On the branch:
//!
//! * a point is *physical* when no free segment dips below the seat (the interior minimum of
//!   `y1` is ≥ 0) and every impact is approaching (`y2⁻ < 0`); the grazing point (interior
//!   minimum = 0) ends the physical one-impact family — beyond it a new impact is born;
//! * a point is *stable* when its nontrivial Floquet multipliers (saltation monodromy) lie inside
//!   the unit circle; period doubling and folds end stable ranges;
//! * the equilibrium is stable where the Hurwitz determinant of Eq 19 is positive.
//!
//! With a seat law that lets the disc stick ([`ImpactingOptions::seat`]: a plastic seat e = 0, or
//! a finite `stick_velocity`), a settled orbit may rest on the seat: an impact with rebound
//! `e|y2⁻| ≤ stick_velocity` while `y3 < δ` enters the seated mode (`y1 = y2 = 0`, `y3' = βq`)
//! until `y3 = δ`. Such an orbit is a signature with a seated segment (its family is marked
//! `seated`, each point carries the seated duration `Σ T_seated`); its monodromy has rank 1 (the
//! lift-off is always at `(0, 0, δ)`): the multipliers are the trivial 1 and two zeros, so it is
//! stable. A point is physical only while every reset agrees with the signature (no sticking
//! impact turns into a rebound or back) and no duration is negative.
//!
//! A bistable range is a q interval where the equilibrium is stable and a physical, stable
//! impacting orbit exists. Its ends are snapped to the located special points (grazing, PD, fold)
//! or to the Hopf point of the equilibrium (closed form) that lie between the two branch points
//! where the predicate changes; otherwise the midpoint is taken (then known to the step).

use crate::cycles::{valve_cycle_branch, CyclesOptions};
use crate::error::AnalysisError;
use crate::hopf_closed_form::hopf_points_in_q;
use crate::orbit_stability::{orbit_stability, Stability};
use crate::progress::{NoProgress, Progress, StepWatch};
use prv_continuation::{
    continue_from_period_doubling_observed, continue_hybrid_orbits_observed, ContinuationSettings,
    CycleSpecialKind, HybridBranch, HybridOrbit, HybridOrbitOptions, HybridSpecialKind,
    SegmentSpec,
};
use prv_integrate::{
    solve_hybrid, EventKind, EventOptions, Ivp, Method, NoObserver, SolverOptions,
};
use prv_model::closed_form::vessel_valve::linear_stability;
use prv_model::valve::ValveParameter;
use prv_model::valve::{FREE, SEATED};
use prv_model::{SeatContact, ValvePoint, VesselValve};
use serde::Serialize;

pub mod start;

/// Options of [`impacting_orbits`]. Every default is on its field.
#[derive(Debug, Clone, PartialEq)]
pub struct ImpactingOptions {
    /// The q where the starting orbit is simulated (default 5, the paper's emergency case).
    pub q_start: f64,
    /// The β where the starting orbit is simulated, if not the target β (default `None`): the
    /// settled period-1 orbit there is continued in β to the target first (for a target β where
    /// the emergency opening does not settle on a period-1 orbit).
    pub beta_start: Option<f64>,
    /// The q range of the continuation (default 0.5 to 10).
    pub q_range: (f64, f64),
    /// Simulated time to settle the starting orbit (default 300).
    pub settle_time: f64,
    /// Relative agreement of the post-impact states one period apart required to accept a
    /// simulated start (default 1e-4; the start is then corrected by Newton on the BVP).
    pub period_rtol: f64,
    /// Without `beta_start`: when the emergency opening at `q_start` does not settle on a
    /// periodic orbit (e.g. chaotic chatter), the flow rates `q_start ∓ k · start_scan_step`
    /// (below first, inside `q_range`) are tried in turn (default 0.5) …
    pub start_scan_step: f64,
    /// … up to this many on each side (default 12); where none settles, the report has no
    /// family and says so in `no_orbit`.
    pub start_scan_points: usize,

    /// Maximum PALC steps in each direction (default 200).
    pub max_steps: usize,
    /// Maximum PALC step (default 0.1).
    pub ds_max: f64,
    /// Rounds of period-doubling branch switching (default 2: periods 2 and 4).
    pub doublings: usize,
    /// The BVP discretisation (RK4 steps per segment, default 1000).
    pub orbit: HybridOrbitOptions,
    /// The seat law of the model (default [`SeatContact::default`]: e = 0.9, no sticking
    /// before accumulation).
    pub seat: SeatContact,
    /// The largest number of events (impacts and re-openings) per period accepted for the
    /// settled starting orbit (default 1: a period-1 one-impact orbit).
    pub max_events: usize,
    /// Time budget in seconds: the running continuation stops at its first step after it, no
    /// further one starts, and the families so far are reported (with
    /// `termination: "max_seconds"`). Default: none.
    pub max_seconds: Option<f64>,
}

impl Default for ImpactingOptions {
    fn default() -> Self {
        ImpactingOptions {
            q_start: 5.0,
            beta_start: None,
            q_range: (0.5, 10.0),
            settle_time: 300.0,
            period_rtol: 1e-4,
            start_scan_step: 0.5,
            start_scan_points: 12,

            max_steps: 200,
            ds_max: 0.1,
            doublings: 2,
            orbit: HybridOrbitOptions {
                steps: 1000,
                ..Default::default()
            },
            seat: SeatContact::default(),
            max_events: 1,
            max_seconds: None,
        }
    }
}

/// A point of the impacting branch, as reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImpactingPoint {
    /// Flow rate.
    pub q: f64,
    /// Period.
    pub period: f64,
    /// Impacts per period.
    pub impacts: usize,
    /// Impact velocities `y2⁻` (negative).
    pub impact_velocities: Vec<f64>,
    /// Whether the orbit rests on the seat for part of its period.
    pub seated: bool,
    /// Time spent on the seat per period (`Σ T_i` over the seated segments; 0 without).
    pub seated_duration: f64,
    /// Largest lift.
    pub y1_max: f64,
    /// Smallest interior lift of the free segments (negative: not physical).
    pub y1_interior_min: f64,
    /// Moduli of the nontrivial multipliers, largest first.
    pub multiplier_moduli: Vec<f64>,
    /// Stable (nontrivial multipliers inside the unit circle): false when `stability` is
    /// undetermined.
    pub stable: bool,
    /// Stable, unstable or undetermined ([`crate::orbit_stability`]: undetermined when the
    /// trivial multiplier's error does not separate the others from the unit circle).
    pub stability: crate::orbit_stability::Stability,
    /// Physical (no free segment below the seat, approaching impacts).
    pub physical: bool,
    /// Whether the equilibrium is linearly stable at this q (Eq 19).
    pub equilibrium_stable: bool,
    /// BVP residual, and |μ_trivial − 1|.
    pub residual: f64,
    /// Distance of the trivial multiplier from 1.
    pub trivial_multiplier_error: f64,
    /// The orbit (segment starts and durations), to restart a continuation from this point;
    /// not serialised.
    #[serde(skip)]
    pub orbit: HybridOrbit,
}

/// A located special point of the impacting branch.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImpactingSpecial {
    /// "fold", "period_doubling", "grazing", "zero_impact_velocity" or "zero_duration" (a
    /// seated phase shrinks away).
    pub kind: &'static str,
    /// Flow rate.
    pub q: f64,
    /// Period there.
    pub period: f64,
}

/// The q range of a bistability.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BistableRange {
    /// Lower end.
    pub q_min: f64,
    /// Upper end.
    pub q_max: f64,
}

/// The impacting branch at (ζ, β, δ) and the bistable ranges.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImpactingReport {
    /// Damping ratio.
    pub zeta: f64,
    /// Stiffness.
    pub beta: f64,
    /// Set pressure.
    pub delta: f64,
    /// Coefficient of restitution of the seat.
    pub restitution: f64,
    /// Rebound velocity at or below which the disc sticks to the seat.
    pub stick_velocity: f64,
    /// Hopf points of the equilibrium in the q range (closed form).
    pub hopf_q: Vec<f64>,
    /// The families: period-1 first, then those born at period doublings.
    pub families: Vec<ImpactingFamily>,
    /// Ranges where the stable equilibrium coexists with a stable physical impacting orbit of
    /// some family (union over the families).
    pub bistable: Vec<BistableRange>,
    /// Period-doubling branch switches that failed (the simulation settled elsewhere).
    pub failures: Vec<String>,
    /// The q where the starting orbit settled (`q_start` with `beta_start`; `None` when none
    /// was found).
    pub start_q: Option<f64>,
    /// Why there is no family, in one line, when no periodic impacting orbit was found.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub no_orbit: Option<String>,
    /// `"max_seconds"` when the time budget stopped the computation
    /// ([`ImpactingOptions::max_seconds`]); absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub termination: Option<&'static str>,
}

fn kind_name(k: HybridSpecialKind) -> &'static str {
    match k {
        HybridSpecialKind::Fold => "fold",
        HybridSpecialKind::PeriodDoubling => "period_doubling",
        HybridSpecialKind::Grazing => "grazing",
        HybridSpecialKind::ZeroDuration => "zero_duration",
        _ => "zero_impact_velocity",
    }
}

/// Simulates from `x0` for `o.settle_time` (seat law `o.seat`) and returns the settled periodic
/// impacting orbit with the smallest number k ≤ `k_max` of events (impacts and re-openings)
/// per period: the post-event states and modes of the last event and of the event k earlier
/// agree (states to `o.period_rtol`, relative) and the events between leave and enter their
/// modes consistently (no accumulation in between).
pub fn settle_periodic(
    p: &[f64; 4],
    x0: &[f64],
    k_max: usize,
    settle_time: f64,
    o: &ImpactingOptions,
) -> Result<HybridOrbit, AnalysisError> {
    let (q, beta) = (p[3], p[2]);
    let tr = solve_hybrid(
        &Ivp::new(&VesselValve::new(o.seat)?, p, x0, (0.0, settle_time)),
        &SolverOptions::with(Method::Dop853, 1e-11, 1e-12),
        &EventOptions::default(),
        &mut NoObserver,
    )
    .map_err(|e| AnalysisError::Integrate { q, beta, source: e })?;
    let imp: Vec<_> = tr
        .events
        .iter()
        .filter(|e| e.kind == EventKind::Crossing)
        .cloned()
        .collect();
    let n = imp.len();
    for k in 1..=k_max {
        if n < 2 * k + 1 {
            break;
        }
        let (a, b) = (&imp[n - 1].x_after, &imp[n - 1 - k].x_after);
        let scale = a.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        let close = a
            .iter()
            .zip(b)
            .all(|(u, v)| (u - v).abs() <= o.period_rtol * scale);
        let w = &imp[n - 1 - k..];
        let chained = w.windows(2).all(|e| e[1].mode_before == e[0].mode_after);
        if close && chained && w[0].mode_after == w[k].mode_after {
            // an orbit with a seated phase starts at the lift-off (after the re-opening)
            let orbit = HybridOrbit::from_events(w)?;
            let lift_off = orbit
                .segments
                .iter()
                .position(|s| s.mode == SEATED)
                .map_or(0, |i| i + 1);
            return Ok(orbit.rotated(lift_off));
        }
    }
    Err(AnalysisError::NoRoot {
        what: "periodic impacting orbit".into(),
        reason: format!(
            "the simulation at q = {q}, beta = {beta} ({n} events) did not settle on an orbit with at most {k_max} events (impacts and re-openings) per period"
        ),
    })
}

/// One family (fixed number of impacts per period) of the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImpactingFamily {
    /// Impacts per period.
    pub impacts: usize,
    /// Whether the family's orbits rest on the seat for part of the period.
    pub seated: bool,
    /// Branch points in increasing q.
    pub points: Vec<ImpactingPoint>,
    /// Located special points in increasing q.
    pub special: Vec<ImpactingSpecial>,
    /// Where the family's physical stable part coexists with the stable equilibrium.
    pub bistable: Vec<BistableRange>,
}

/// What the families of one call share: the options, the closed-form Hopf points in the q range
/// and the watch of the continuations.
struct FamilyContext<'a> {
    o: &'a ImpactingOptions,
    hopf_q: &'a [f64],
    watch: &'a StepWatch<'a>,
}

fn family(
    point: &ValvePoint,
    p: &[f64; 4],
    orbit: &HybridOrbit,
    ctx: &FamilyContext<'_>,
) -> Result<(ImpactingFamily, Vec<HybridBranch>), AnalysisError> {
    let (o, hopf_q) = (ctx.o, ctx.hopf_q);
    let model = VesselValve::new(o.seat)?;
    let (qlo, qhi) = o.q_range;
    let mut branches: Vec<HybridBranch> = Vec::new();
    for ds in [-0.02, 0.02] {
        if !branches.is_empty() && ctx.watch.expired() {
            break;
        }
        let s = ContinuationSettings {
            ds,
            ds_max: o.ds_max,
            max_steps: o.max_steps,
            newton_tol: 1e-11,
            bounds: vec![(qlo, qhi)],
            ..Default::default()
        };
        ctx.watch.expect(o.max_steps);
        branches.push(continue_hybrid_orbits_observed(
            &model,
            p,
            orbit,
            "q",
            &s,
            &o.orbit,
            &mut ctx.watch.observer(),
        )?);
    }
    let mut points = Vec::new();
    let mut special = Vec::new();
    for (b, br) in branches.iter().enumerate() {
        let pts: Vec<_> = if b == 0 {
            br.points.iter().skip(1).rev().collect()
        } else {
            br.points.iter().collect()
        };
        for pt in pts {
            let free = |i: &usize| pt.orbit.segments[*i].mode == FREE;
            let nseg = pt.orbit.segments.len();
            let imin = (0..nseg)
                .filter(free)
                .map(|i| pt.interior_minima[i])
                .fold(f64::INFINITY, f64::min);
            let velocities: Vec<f64> = (0..nseg).filter(free).map(|i| pt.event_rates[i]).collect();
            let seated_duration: f64 = (0..nseg)
                .filter(|i| pt.orbit.segments[*i].mode == SEATED)
                .map(|i| pt.orbit.durations[i])
                .sum();
            let mut mods: Vec<f64> = pt.multipliers.iter().map(|z| z.norm()).collect();
            // drop the trivial multiplier (closest to 1)
            if let Some(k) = pt
                .multipliers
                .iter()
                .enumerate()
                .min_by(|a, b| (a.1 - 1.0).norm().total_cmp(&(b.1 - 1.0).norm()))
                .map(|(k, _)| k)
            {
                mods.remove(k);
            }
            let stability = orbit_stability(
                pt.stable(),
                mods.iter().copied(),
                pt.trivial_multiplier_error,
            );
            points.push(ImpactingPoint {
                q: pt.parameter,
                period: pt.period,
                impacts: velocities.len(),
                seated: pt.orbit.segments.iter().any(|s| s.mode == SEATED),
                seated_duration,
                y1_max: (0..nseg)
                    .filter(free)
                    .map(|i| pt.event_maxima[i])
                    .fold(f64::NEG_INFINITY, f64::max),
                y1_interior_min: imin,
                multiplier_moduli: mods,
                stable: pt.stable() && stability != Stability::Undetermined,
                stability,
                physical: imin >= 0.0
                    && velocities.iter().all(|r| *r < 0.0)
                    && pt.signature_violation.is_none()
                    && pt.orbit.durations.iter().all(|t| *t > 0.0),
                impact_velocities: velocities,
                equilibrium_stable: linear_stability(
                    &point.with(ValveParameter::Q, pt.parameter)?,
                )?
                .stable,
                residual: pt.residual,
                trivial_multiplier_error: pt.trivial_multiplier_error,
                orbit: pt.orbit.clone(),
            });
        }
        for s in &br.special {
            special.push(ImpactingSpecial {
                kind: kind_name(s.kind),
                q: s.point.parameter,
                period: s.point.period,
            });
        }
    }
    special.sort_by(|a, b| a.q.total_cmp(&b.q));
    let bistable = bistable_ranges(&points, &special, hopf_q);
    Ok((
        ImpactingFamily {
            impacts: orbit.segments.iter().filter(|s| s.mode == FREE).count(),
            seated: orbit.segments.iter().any(|s| s.mode == SEATED),
            points,
            special,
            bistable,
        },
        branches,
    ))
}

/// Continues the period-1 impacting orbit in q, then (up to `o.doublings` times) the families
/// born at its period doublings (branch switching by
/// [`prv_continuation::continue_from_period_doubling`]), and assembles the bistable ranges (the union over the families).
/// At the point's ζ, β, δ; q starts at `o.q_start` (the point's q is not used).
pub fn impacting_orbits(
    point: &ValvePoint,
    o: &ImpactingOptions,
) -> Result<ImpactingReport, AnalysisError> {
    impacting_orbits_watched(point, o, &NoProgress)
}

/// [`impacting_orbits`] reporting one unit of `progress` per accepted continuation step (each
/// continuation announces [`ImpactingOptions::max_steps`]) and honouring
/// [`ImpactingOptions::max_seconds`].
pub fn impacting_orbits_watched(
    point: &ValvePoint,
    o: &ImpactingOptions,
    progress: &dyn Progress,
) -> Result<ImpactingReport, AnalysisError> {
    let watch = StepWatch::new(progress, o.max_seconds)?;
    let (zeta, beta, delta) = (point.zeta(), point.beta(), point.delta());
    let (qlo, qhi) = o.q_range;
    if !(qlo > 0.0 && qhi > o.q_start && o.q_start > qlo) {
        return Err(AnalysisError::InvalidRange {
            name: "q_range".into(),
            reason: format!(
                "need 0 < q_min < q_start < q_max, got {qlo}, {}, {qhi}",
                o.q_start
            ),
        });
    }
    let model = VesselValve::new(o.seat)?;
    let (q_found, orbit) = match start::start_orbit(point, o, &watch)? {
        start::Start::Found { q, orbit } => (q, orbit),
        other => {
            // stopped by the time budget before a start, or no periodic impacting orbit
            let no_orbit = match other {
                start::Start::NotFound(why) => Some(why),
                _ => None,
            };
            return Ok(ImpactingReport {
                zeta,
                beta,
                delta,
                restitution: o.seat.restitution,
                stick_velocity: o.seat.stick_velocity,
                hopf_q: hopf_q_in(point, o)?,
                families: Vec::new(),
                bistable: Vec::new(),
                failures: Vec::new(),
                start_q: None,
                no_orbit,
                termination: watch.termination(),
            });
        }
    };
    let p = VesselValve::parameters(&point.with(ValveParameter::Q, q_found)?);
    let hopf_q = hopf_q_in(point, o)?;
    let mut families = Vec::new();
    let mut failures = Vec::new();
    let ctx = FamilyContext {
        o,
        hopf_q: &hopf_q,
        watch: &watch,
    };
    let (fam, branches) = family(point, &p, &orbit, &ctx)?;
    families.push(fam);
    let mut parents = vec![branches];
    for _ in 0..o.doublings {
        let mut next = Vec::new();
        for branches in &parents {
            for br in branches {
                for sp in br
                    .special
                    .iter()
                    .filter(|s| s.kind == HybridSpecialKind::PeriodDoubling)
                {
                    if watch.expired() {
                        break;
                    }
                    let mut pq = p;
                    pq[3] = sp.point.parameter;
                    let k = 2 * sp.point.events_per_period;
                    let settings = ContinuationSettings {
                        ds: 0.02,
                        ds_max: o.ds_max,
                        max_steps: o.max_steps,
                        newton_tol: 1e-11,
                        bounds: vec![(qlo, qhi)],
                        ..Default::default()
                    };
                    watch.expect(o.max_steps);
                    match continue_from_period_doubling_observed(
                        &model,
                        &pq,
                        "q",
                        &sp.point,
                        &settings,
                        &o.orbit,
                        &mut watch.observer(),
                    )
                    .map_err(AnalysisError::from)
                    .and_then(|db| {
                        let pt = db.points.get(db.points.len() / 2).ok_or_else(|| {
                            AnalysisError::NoRoot {
                                what: "period-doubled orbit".into(),
                                reason: "the doubled branch has no points".into(),
                            }
                        })?;
                        let mut pm = p;
                        pm[3] = pt.parameter;
                        if pt.orbit.segments.len() == k {
                            family(point, &pm, &pt.orbit, &ctx)
                        } else {
                            Err(AnalysisError::NoRoot {
                                what: "period-doubled orbit".into(),
                                reason: format!("{} impacts per period", pt.orbit.segments.len()),
                            })
                        }
                    }) {
                        Ok((f, b)) => {
                            if !families
                                .iter()
                                .any(|g: &ImpactingFamily| g.impacts == f.impacts)
                            {
                                families.push(f);
                                next.push(b);
                            }
                        }
                        Err(e) => failures.push(format!("PD at q = {}: {e}", sp.point.parameter)),
                    }
                }
            }
        }
        parents = next;
    }
    let mut bistable: Vec<BistableRange> =
        families.iter().flat_map(|f| f.bistable.clone()).collect();
    bistable.sort_by(|a, b| a.q_min.total_cmp(&b.q_min));
    let mut merged: Vec<BistableRange> = Vec::new();
    for r in bistable {
        match merged.last_mut() {
            Some(m) if r.q_min <= m.q_max => m.q_max = m.q_max.max(r.q_max),
            _ => merged.push(r),
        }
    }
    Ok(ImpactingReport {
        zeta,
        beta,
        delta,
        restitution: o.seat.restitution,
        stick_velocity: o.seat.stick_velocity,
        hopf_q,
        families,
        bistable: merged,
        failures,
        start_q: Some(q_found),
        no_orbit: None,
        termination: watch.termination(),
    })
}

/// The Hopf points of the equilibrium in the q range of `o` (closed form).
fn hopf_q_in(point: &ValvePoint, o: &ImpactingOptions) -> Result<Vec<f64>, AnalysisError> {
    let (qlo, qhi) = o.q_range;
    Ok(hopf_points_in_q(point, (qlo, qhi))?
        .iter()
        .map(|h| h.q)
        .collect())
}

/// The ranges where `equilibrium_stable && physical && stable` holds along the points (in
/// increasing q), each end snapped to a special point or Hopf point between the two points where
/// the predicate changes (else their midpoint).
fn bistable_ranges(
    points: &[ImpactingPoint],
    special: &[ImpactingSpecial],
    hopf_q: &[f64],
) -> Vec<BistableRange> {
    let ok = |p: &ImpactingPoint| p.equilibrium_stable && p.physical && p.stable;
    let snap = |a: f64, b: f64| -> f64 {
        let (lo, hi) = (a.min(b), a.max(b));
        special
            .iter()
            .map(|s| s.q)
            .chain(hopf_q.iter().copied())
            .find(|q| *q >= lo && *q <= hi)
            .unwrap_or(0.5 * (a + b))
    };
    let mut out = Vec::new();
    let mut start: Option<f64> = None;
    for (i, p) in points.iter().enumerate() {
        let prev = i.checked_sub(1).map(|j| &points[j]);
        match (ok(p), start) {
            (true, None) => {
                start = Some(prev.map_or(p.q, |a| snap(a.q, p.q)));
            }
            (false, Some(s)) => {
                let a = prev.map_or(p.q, |a| a.q);
                out.push(BistableRange {
                    q_min: s,
                    q_max: snap(a, p.q),
                });
                start = None;
            }
            _ => {}
        }
    }
    if let (Some(s), Some(last)) = (start, points.last()) {
        out.push(BistableRange {
            q_min: s,
            q_max: last.q,
        });
    }
    out
}

/// The one-impact family started at the grazing point of the smooth cycle branch (collocation,
/// [`crate::cycles::valve_cycle_branch`] from the Hopf point nearest `hopf_near`): there the
/// smooth orbit touches the seat (`min y1 = 0`) with zero velocity, a one-impact orbit with zero
/// impact velocity ([`HybridOrbit::from_grazing`]); it is corrected at the grazing q and continued
/// both ways in q as in [`impacting_orbits`]. Returns the smooth branch's grazing q and the
/// family (its zero-impact-velocity point is the grazing point again).
pub fn one_impact_family_from_grazing(
    point: &ValvePoint,
    hopf_near: Option<f64>,
    o: &ImpactingOptions,
) -> Result<(f64, ImpactingFamily), AnalysisError> {
    let (zeta, beta, delta) = (point.zeta(), point.beta(), point.delta());
    let (qlo, qhi) = o.q_range;
    let (br, _) = valve_cycle_branch(&CyclesOptions {
        zeta,
        delta,
        beta,
        q_min: qlo,
        q_max: qhi,
        hopf_near,
        ..Default::default()
    })?;
    let g = br
        .of_kind(CycleSpecialKind::Grazing)
        .next()
        .ok_or_else(|| AnalysisError::NoRoot {
            what: "grazing point of the smooth cycle branch".into(),
            reason: format!("none for q in [{qlo}, {qhi}]"),
        })?;
    let orbit = HybridOrbit::from_grazing(
        &g.point,
        &|x: &[f64]| x[0],
        SegmentSpec {
            mode: prv_model::valve::FREE,
            event: 0,
        },
    );
    let q_g = g.point.parameter;
    let p = VesselValve::parameters(&point.with(ValveParameter::Q, q_g)?);
    let hopf_q: Vec<f64> = hopf_points_in_q(point, (qlo, qhi))?
        .iter()
        .map(|h| h.q)
        .collect();
    let watch = StepWatch::new(&NoProgress, o.max_seconds)?;
    let ctx = FamilyContext {
        o,
        hopf_q: &hopf_q,
        watch: &watch,
    };
    let (fam, _) = family(point, &p, &orbit, &ctx)?;
    Ok((q_g, fam))
}
