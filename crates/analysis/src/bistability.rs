//! The bistable ranges of the vessel–valve model from continuation, with the mechanism of each
//! end (Section 4.3, Fig 6).
//!
//! # The return map and the boundary crisis
//!
//! Let Σ = {y2 = 0, y2 falling, free flight} (the local maxima of the lift) and P the first-return
//! map of the hybrid flow (Eqs 11–13 with the impact law of Eqs 22–24, simulated by
//! [`prv_integrate::solve_hybrid`]). The flow contracts the vessel pressure strongly:
//! `∂y3'/∂y3 = −β y1 s'(y3) = −β y1 / (2√y3)` (Eq 13), so over one return the area of Σ shrinks by
//! `|det DP| = exp(∫ div f dt) · e^{2k} · |f·n(x)| / |f·n(P x)|` (Liouville, with
//! `div f = −2ζ − β y1/(2√y3)`, `n` the section normal, and the determinant `e²` of the saltation
//! matrix of each of the k impacts `y2⁺ = −e y2⁻`). [`ReturnMap::area_contraction`]
//! measures it (≈ 1e-16 per return at ζ = 0.39, β = 12): P(Σ) lies on a curve `y3 = g(y1)` and
//! the dynamics is, to that accuracy, the one-dimensional map
//!
//! ```text
//! F(a) = y1(P(a, g(a)))            a = the largest lift of one oscillation
//! ```
//!
//! computed parametrically: a seed `σ(s) = (s, 0, y3*)` (y3* the equilibrium pressure, Eq 15)
//! is not on the curve, but its returns are, so `r_k(s) = y1(P^k σ(s))` gives graph points
//! `(r_k, r_{k+1}) = (a, F(a))` for k ≥ 1.
//!
//! The unstable smooth cycle (from the collocation branch of [`crate::cycles`], while it does
//! not touch the seat) is a repelling fixed point `a*` of F: `F(a*) = a*`, `F'(a*) = μ` its
//! nontrivial Floquet multiplier > 1. Below `a*` orbits decay to the stable equilibrium; above it
//! they grow, hit the seat, lose energy and are thrown back. With the critical point
//! `c = argmax_{a > a*} F` and `M = F(c)`, the interval `[m, M]`, `m = min_{[c, M]} F`, is
//! invariant and lies beyond `a*` while the **crisis function**
//!
//! ```text
//! Φ(q) = m(q) − a*(q)
//! ```
//!
//! is positive: the impacting attractor exists (for a unimodal F, `m = F(M) = F²(c)`: the
//! classical boundary crisis of the second iterate of the critical point landing on the
//! repelling fixed point). Where Φ < 0 the points near `c` are mapped into the basin of the
//! equilibrium: the attractor has become a transient (a boundary crisis, Grebogi, Ott & Yorke,
//! Physica D 7 (1983)). The crisis is located by bisection of Φ in q.
//!
//! # Assembly
//!
//! The attractors are: the stable equilibrium (Eq 19), stable smooth cycles that do not touch the
//! seat (collocation branch), stable physical impacting periodic orbits of k impacts (the
//! families of [`crate::impacting`]), and the impacting attractor bounded by the unstable smooth
//! cycle (the crisis above). A bistable range is a q interval where at least two coexist; each
//! end is the nearest located special point: a Hopf point, a fold of smooth cycles, a period
//! doubling / fold / grazing of an impacting family, or the boundary crisis.
//!
//! # Agreement with the sweeps (ζ = 0.39, δ = 3; `crates/analysis/tests/bistability.rs`)
//!
//! * β = 12: [4.5244 (subcritical Hopf), 5.9702 (boundary crisis)]; the up/down sweeps of
//!   [`crate::sweep()`] (Δq = 0.2, the paper's 15 % kicks) give [4.6, 5.8]: both ends within one
//!   step. The unstable smooth cycle grazes only at 6.2011: the crisis comes first.
//! * β = 6: [7.9465 (fold of smooth cycles), 8.6899 (boundary crisis)], the partner attractor
//!   being the small stable cycle up to the supercritical Hopf point 8.1140 and the equilibrium
//!   above it. The 15 % sweep gives [8.0, 8.4]: the lower end agrees within the step, the upper
//!   does not (8.69 − 8.4 > 0.2): near the crisis the attractor lies within Φ ≈ 0.27 (q = 8.6) of
//!   the unstable cycle and the 15 % kick of the lift throws the up sweep's state into the
//!   equilibrium's basin (checked directly). A sweep with 1 % kicks keeps the attractor to 8.6:
//!   the crisis is within one step of its upper end.
//!
//! Each crisis is confirmed by direct simulation (tighter tolerance) from the critical orbit's
//! peak: 0.02 below it the orbit stays beyond `a*` for 1000 returns, 0.02 above it falls inside
//! at once and decays to the equilibrium. The map's fixed point and slope agree with the
//! collocation cycle's largest lift and nontrivial multiplier to 1e-8 and 1e-9, and the sweep's
//! chatter fills `[m, M]`.

use crate::cycles::{valve_cycles_watched, CycleRecord, CyclesOptions, CyclesReport};
use crate::error::AnalysisError;
use crate::hopf_closed_form::hopf_points_in_q;
use crate::impacting::{
    impacting_orbits_watched, ImpactingFamily, ImpactingOptions, ImpactingPoint,
};
use crate::progress::{NoProgress, Progress};
use crate::steady::locate_y2;
use prv_integrate::{
    solve_hybrid, Control, EventKind, EventOptions, EventRecord, Ivp, Method, Observer,
    SolverOptions, StepView, Storage,
};
use prv_model::closed_form::vessel_valve::linear_stability;
use prv_model::valve::ValveParameter;
use prv_model::valve::FREE;
use prv_model::{ValvePoint, VesselValve};
use serde::Serialize;

/// One return to the section Σ (a local maximum of the lift in free flight).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SectionReturn {
    /// Time of the return.
    pub t: f64,
    /// State (y1, y2 = 0, y3) there.
    pub x: [f64; 3],
    /// Impacts with the seat since the previous return (or the start).
    pub impacts: usize,
    /// Whether the disc rested on the seat (a Zeno accumulation) since the previous return.
    pub seated: bool,
    /// `∫ div f dt` of the free flight since the previous return (Liouville; impacts excluded).
    pub log_volume: f64,
}

/// Collects section returns of one solve and stops after `wanted` of them.
struct ReturnObserver {
    wanted: usize,
    zeta: f64,
    beta: f64,
    returns: Vec<SectionReturn>,
    impacts: usize,
    seated: bool,
    log_volume: f64,
}

/// Samples per step for the sign test of y2 (the continuous extension is evaluated there).
const SAMPLES: usize = 4;

impl ReturnObserver {
    /// `div f = −2ζ − β y1 / (2√y3)` of Eqs 11–13 (free flight).
    fn divergence(&self, x: &[f64]) -> f64 {
        -2.0 * self.zeta - self.beta * x[0] * prv_model::valve::signed_sqrt_d1(x[2])
    }
}

impl Observer for ReturnObserver {
    fn on_step(&mut self, step: &StepView<'_>) -> Control {
        if step.mode != FREE || !(step.t1 > step.t0) {
            return Control::Continue;
        }
        let mut buf = [0.0; 3];
        step.eval(step.t0, &mut buf);
        let (mut pt, mut pv, mut pd) = (step.t0, buf[1], self.divergence(&buf));
        for k in 1..=SAMPLES {
            let t = step.t0 + (step.t1 - step.t0) * k as f64 / SAMPLES as f64;
            if k == SAMPLES {
                buf.copy_from_slice(&step.x1[..3]);
            } else {
                step.eval(t, &mut buf);
            }
            let (v, d) = (buf[1], self.divergence(&buf));
            if pv > 0.0 && v <= 0.0 {
                let tr = locate_y2(step, pt, pv, t, v);
                let mut xr = [0.0; 3];
                step.eval(tr, &mut xr);
                let dr = self.divergence(&xr);
                self.log_volume += 0.5 * (pd + dr) * (tr - pt);
                self.returns.push(SectionReturn {
                    t: tr,
                    x: [xr[0], 0.0, xr[2]],
                    impacts: self.impacts,
                    seated: self.seated,
                    log_volume: self.log_volume,
                });
                self.impacts = 0;
                self.seated = false;
                self.log_volume = 0.5 * (dr + d) * (t - tr);
                if self.returns.len() >= self.wanted {
                    return Control::Stop;
                }
            } else {
                self.log_volume += 0.5 * (pd + d) * (t - pt);
            }
            (pt, pv, pd) = (t, v, d);
        }
        Control::Continue
    }

    fn on_event(&mut self, e: &EventRecord) -> Control {
        match e.kind {
            EventKind::Crossing if e.name == "impact" => self.impacts += 1,
            EventKind::Accumulation => self.seated = true,
            _ => {}
        }
        Control::Continue
    }
}

/// The first-return map of the valve to Σ at one parameter point.
#[derive(Debug, Clone, PartialEq)]
pub struct ReturnMap {
    point: ValvePoint,
    p: [f64; 4],
    solver: SolverOptions,
    events: EventOptions,
    /// Longest time allowed for one return (a run that exceeds it is an error).
    pub max_return_time: f64,
}

impl ReturnMap {
    /// The map at the point (ζ, δ, β, q) with DOP853 at rtol = `rtol`, atol = rtol / 10.
    pub fn new(point: &ValvePoint, rtol: f64) -> Result<Self, AnalysisError> {
        let p = VesselValve::parameters(point);
        if !(rtol > 0.0 && rtol < 1e-3) {
            return Err(AnalysisError::InvalidOption {
                name: "rtol".into(),
                value: rtol,
                requirement: "must lie in (0, 1e-3)".into(),
            });
        }
        let mut solver = SolverOptions::with(Method::Dop853, rtol, 0.1 * rtol);
        solver.storage = Storage::None;
        Ok(ReturnMap {
            point: *point,
            p,
            solver,
            events: EventOptions::default(),
            max_return_time: 200.0,
        })
    }

    /// The parameter vector `[ζ, δ, β, q]`.
    pub fn params(&self) -> [f64; 4] {
        self.p
    }

    /// The first `k` returns to Σ of the orbit from `x0` (free flight if `x0` is not seated).
    pub fn returns(&self, x0: &[f64; 3], k: usize) -> Result<Vec<SectionReturn>, AnalysisError> {
        let mut obs = ReturnObserver {
            wanted: k,
            zeta: self.p[VesselValve::ZETA],
            beta: self.p[VesselValve::BETA],
            returns: Vec::with_capacity(k),
            impacts: 0,
            seated: false,
            log_volume: 0.0,
        };
        solve_hybrid(
            &Ivp::new(
                &VesselValve::default(),
                &self.p,
                x0,
                (0.0, self.max_return_time * k as f64),
            ),
            &self.solver,
            &self.events,
            &mut obs,
        )
        .map_err(|e| AnalysisError::Integrate {
            q: self.p[VesselValve::Q],
            beta: self.p[VesselValve::BETA],
            source: e,
        })?;
        if obs.returns.len() < k {
            return Err(AnalysisError::NoRoot {
                what: "return to the section y2 = 0".into(),
                reason: format!(
                    "{} of {k} returns within t = {}",
                    obs.returns.len(),
                    self.max_return_time * k as f64
                ),
            });
        }
        Ok(obs.returns)
    }

    /// The lifts `r_1 … r_k` of the first k returns from the seed `σ(s) = (s, 0, y3*)`.
    pub fn seed_returns(&self, s: f64, k: usize) -> Result<Vec<f64>, AnalysisError> {
        let x0 = [s, 0.0, self.seed_pressure()?];
        Ok(self.returns(&x0, k)?.iter().map(|r| r.x[0]).collect())
    }

    /// The seed pressure: the equilibrium's y3* = y1* + δ (Eq 15).
    fn seed_pressure(&self) -> Result<f64, AnalysisError> {
        Ok(prv_model::closed_form::vessel_valve::equilibrium(&self.point)?.y3)
    }

    /// The area contraction `|det DP|` of one return from the point `x` of Σ, by Liouville's
    /// formula: `exp(∫ div f dt) · e^{2k}` over the k impacts of the return (see the module docs),
    /// times the ratio `f·n` at the two section points (`n` the section normal: `y2' = y3 − y1 − δ`
    /// at y2 = 0) that converts the flow's volume change into the section map's area change.
    pub fn area_contraction(&self, x: &[f64; 3]) -> Result<f64, AnalysisError> {
        let r = self.returns(x, 1)?[0];
        let delta = self.p[VesselValve::DELTA];
        let e = VesselValve::default().seat.restitution;
        let fn0 = x[2] - x[0] - delta;
        let fn1 = r.x[2] - r.x[0] - delta;
        Ok((r.log_volume.exp() * e.powi(2 * r.impacts as i32) * fn0 / fn1).abs())
    }
}

/// The crisis function at one q (see the module docs): the map's repelling fixed point, its
/// critical point and the image interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CrisisProbe {
    /// Flow rate.
    pub q: f64,
    /// `a*`: the largest lift of the unstable smooth cycle, the map's fixed point.
    pub a_star: f64,
    /// `F'(a*)`: the cycle's nontrivial Floquet multiplier along the slow curve (central
    /// difference on the map's graph).
    pub slope_at_fixed_point: f64,
    /// `c`: where F is largest beyond `a*` (the next oscillation grazes the seat).
    pub critical: f64,
    /// `M = F(c)`: the largest lift on the impacting attractor.
    pub peak: f64,
    /// `F(M)`.
    pub peak_image: f64,
    /// `m = min_{[c, M]} F`: the smallest lift the impacts throw the orbit back to.
    pub minimum: f64,
    /// `Φ = m − a*` (> 0: the impacting attractor exists).
    pub margin: f64,
    /// Largest `|det DP|` over the returns of the critical orbit (Liouville): the transverse
    /// contraction that makes the map one-dimensional.
    pub area_contraction: f64,
    /// The section state of lift `M` on the attractor (a start for direct simulation).
    pub peak_state: [f64; 3],
}

/// Options of [`crisis_probe`] and [`bistability()`]. Every default is on its field.
#[derive(Debug, Clone, PartialEq)]
pub struct BistabilityOptions {
    /// Lower end of the q range (default 0.5).
    pub q_min: f64,
    /// Upper end of the q range (default 10).
    pub q_max: f64,
    /// Relative tolerance of the return-map integrations (DOP853, default 1e-10).
    pub rtol: f64,
    /// Points of the Φ scan along each unstable smooth-cycle run (default 8).
    pub scan_points: usize,
    /// Bisection tolerance of a crisis in q (default 1e-5).
    pub q_tol: f64,
    /// Seed step of the critical-point search, relative to `a*` (default 0.01).
    pub seed_step: f64,
    /// Collocation mesh of the smooth cycles (default NTST = 50, NCOL = 4).
    pub ntst: usize,
    /// Collocation points per interval.
    pub ncol: usize,
    /// If set, the q where the emergency opening settles on a period-1 impacting orbit: the
    /// impacting families of [`crate::impacting`] are then continued from there and their
    /// stable physical parts enter the assembly (default `None`).
    pub impacting_q_start: Option<f64>,
}

impl Default for BistabilityOptions {
    fn default() -> Self {
        BistabilityOptions {
            q_min: 0.5,
            q_max: 10.0,
            rtol: 1e-10,
            scan_points: 8,
            q_tol: 1e-5,
            seed_step: 0.01,
            ntst: 50,
            ncol: 4,
            impacting_q_start: None,
        }
    }
}

fn no_shape(q: f64, reason: String) -> AnalysisError {
    AnalysisError::NoRoot {
        what: format!("return map at q = {q}"),
        reason,
    }
}

/// The seed `s` whose first return is the fixed point `a*` near `a_guess`, by the secant method
/// on `r2(s) − r1(s)` (`F(a) − a` at `a = r1(s)`); returns `(s, a*, F'(a*))`, the slope by a
/// central difference of the graph points of the seeds `s (1 ± 1e-4)`.
fn fixed_point(map: &ReturnMap, a_guess: f64) -> Result<(f64, f64, f64), AnalysisError> {
    let q = map.params()[VesselValve::Q];
    let g = |s: f64| -> Result<(f64, f64, f64), AnalysisError> {
        let r = map.seed_returns(s, 2)?;
        Ok((r[1] - r[0], r[0], r[1]))
    };
    let (mut s0, mut s1) = (a_guess, a_guess * (1.0 + 1e-3));
    let (mut g0, mut g1) = (g(s0)?, g(s1)?);
    for _ in 0..60 {
        if g1.0.abs() <= 1e-12 * g1.1.abs().max(1.0) {
            break;
        }
        if g1.0 == g0.0 {
            return Err(no_shape(q, "flat F(a) − a at the fixed point".into()));
        }
        let s2 = s1 - g1.0 * (s1 - s0) / (g1.0 - g0.0);
        (s0, g0) = (s1, g1);
        s1 = s2;
        g1 = g(s1)?;
    }
    if !(g1.0.abs() <= 1e-9 * g1.1.abs().max(1.0)) {
        return Err(no_shape(
            q,
            format!("no fixed point near a = {a_guess} (F(a) − a = {})", g1.0),
        ));
    }
    // F'(a*) by a central difference of the graph points of the seeds s* (1 ± 1e-4)
    let (m, p) = (g(s1 * (1.0 - 1e-4))?, g(s1 * (1.0 + 1e-4))?);
    let slope = (p.2 - m.2) / (p.1 - m.1);
    Ok((s1, g1.1, slope))
}

/// Seeds of the fine grid of [`crisis_probe`] between the fixed point and the first seed whose
/// first flight impacts.
const FINE_SEEDS: usize = 48;

/// Maximises `r2(s)` on `[a, b]` by golden-section search; returns `(s, r1, r2, r3)`.
fn golden_max(map: &ReturnMap, mut a: f64, mut b: f64) -> Result<[f64; 4], AnalysisError> {
    let ev = |s: f64| -> Result<[f64; 4], AnalysisError> {
        let r = map.seed_returns(s, 3)?;
        Ok([s, r[0], r[1], r[2]])
    };
    let k = 0.5 * (5f64.sqrt() - 1.0);
    let mut x1 = b - k * (b - a);
    let mut x2 = a + k * (b - a);
    let (mut f1, mut f2) = (ev(x1)?, ev(x2)?);
    while b - a > 1e-11 * b.abs().max(1.0) {
        if f1[2] >= f2[2] {
            b = x2;
            (x2, f2) = (x1, f1);
            x1 = b - k * (b - a);
            f1 = ev(x1)?;
        } else {
            a = x1;
            (x1, f1) = (x2, f2);
            x2 = a + k * (b - a);
            f2 = ev(x2)?;
        }
    }
    Ok(if f1[2] >= f2[2] { f1 } else { f2 })
}

/// The crisis function `Φ(q) = min_{[c, M]} F − a*` of the module docs at one q, with `a_guess`
/// the unstable smooth cycle's largest lift (e.g. interpolated on the collocation branch).
///
/// Steps: (1) the fixed point `a*` by `fixed_point`-secant on the seeds' returns; (2) seeds
/// `s* (1 + j·seed_step)` until the first flight itself impacts (at `s_hi`), then 48 seeds evenly
/// on `(s*, s_hi]`, each giving three graph points `(r1, r2, r3)`; (3) the critical point: golden-section maximisation of `r2(s)`
/// around the largest sampled `r2` (`c = r1`, `M = r2`, `F(M) = r3` there); (4)
/// `m = min(F(M), r3_j for r2_j ∈ [c, M])`. The map must exceed the identity on `(a*, c)` (no
/// other fixed point in between): otherwise the shape of the module docs does not hold and the
/// probe is an error.
pub fn crisis_probe(
    point: &ValvePoint,
    a_guess: f64,
    o: &BistabilityOptions,
) -> Result<CrisisProbe, AnalysisError> {
    let q = point.q();
    let map = ReturnMap::new(point, o.rtol)?;
    if !(o.seed_step > 0.0 && o.seed_step < 0.5) {
        return Err(AnalysisError::InvalidOption {
            name: "seed_step".into(),
            value: o.seed_step,
            requirement: "must lie in (0, 0.5)".into(),
        });
    }
    let (s_star, a_star, slope) = fixed_point(&map, a_guess)?;
    let y3s = map.seed_pressure()?;
    // coarse march to the first seed whose first flight impacts, then a fine grid below it
    let mut s_hi = None;
    for j in 1..=2000 {
        let s = s_star * (1.0 + j as f64 * o.seed_step);
        let r = map.returns(&[s, 0.0, y3s], 1)?;
        if r[0].impacts > 0 || r[0].seated {
            s_hi = Some(s);
            break;
        }
    }
    let s_hi = s_hi.ok_or_else(|| no_shape(q, "no seed reaches the seat".into()))?;
    let mut grid: Vec<[f64; 4]> = Vec::with_capacity(FINE_SEEDS);
    for j in 1..=FINE_SEEDS {
        let s = s_star + (s_hi - s_star) * j as f64 / FINE_SEEDS as f64;
        let r = map.seed_returns(s, 3)?;
        grid.push([s, r[0], r[1], r[2]]);
    }
    // the argmax among the seeds with an impact-free first flight (all but the last)
    let (jmax, _) = grid[..FINE_SEEDS - 1]
        .iter()
        .enumerate()
        .max_by(|a, b| a.1[2].total_cmp(&b.1[2]))
        .ok_or_else(|| no_shape(q, "no seeds".into()))?;
    if jmax + 2 >= grid.len() {
        return Err(no_shape(
            q,
            "F has no interior maximum before the first return impacts".into(),
        ));
    }
    let lo = if jmax == 0 { s_star } else { grid[jmax - 1][0] };
    let best = golden_max(&map, lo, grid[jmax + 1][0])?;
    let (c, peak, peak_image) = (best[1], best[2], best[3]);
    if let Some(g) = grid
        .iter()
        .find(|g| g[1] > a_star && g[1] < c && !(g[2] > g[1]))
    {
        return Err(no_shape(
            q,
            format!(
                "F(a) ≤ a at a = {} between the fixed point {a_star} and the critical point {c}",
                g[1]
            ),
        ));
    }
    let minimum = grid
        .iter()
        .filter(|g| g[2] >= c && g[2] <= peak)
        .map(|g| g[3])
        .fold(peak_image, f64::min);
    let x0 = [best[0], 0.0, map.seed_pressure()?];
    let rets = map.returns(&x0, 3)?;
    let mut area_contraction = 0.0f64;
    for r in &rets[..2] {
        area_contraction = area_contraction.max(map.area_contraction(&r.x)?);
    }
    Ok(CrisisProbe {
        q,
        a_star,
        slope_at_fixed_point: slope,
        critical: c,
        peak,
        peak_image,
        minimum,
        margin: minimum - a_star,
        area_contraction,
        peak_state: rets[1].x,
    })
}

/// What ends an attractor's q interval or a bistable range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Mechanism {
    /// A Hopf point of the equilibrium (closed form, Eq 19).
    Hopf,
    /// A fold of smooth cycles (collocation branch).
    FoldOfCycles,
    /// A smooth cycle grazes the seat (`min y1 = 0`).
    Grazing,
    /// Another stability change of a smooth cycle, known to the branch step.
    StabilityChange,
    /// A period doubling of an impacting family.
    PeriodDoubling,
    /// A fold of an impacting family.
    FoldOfImpactingOrbits,
    /// An impacting family's orbit grazes the seat or an impact velocity vanishes.
    ImpactGrazing,
    /// The boundary crisis of the impacting attractor (`Φ(q) = 0`, see the module docs).
    BoundaryCrisis,
    /// The end of the computed q range (or of a branch).
    RangeEnd,
}

/// The kinds of attractor in the assembly.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AttractorKind {
    /// The stable equilibrium (Eq 15, stable by Eq 19).
    StableEquilibrium,
    /// A stable smooth cycle that does not touch the seat.
    StableSmoothCycle,
    /// A stable physical impacting periodic orbit (`impacts` per period).
    StableImpactingOrbit,
    /// The non-periodic impacting attractor outside the unstable smooth cycle (the return map's
    /// invariant interval `[m, M]`).
    ImpactingAttractor,
}

/// An attractor and the q interval where it exists.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AttractorSpan {
    /// What it is.
    pub kind: AttractorKind,
    /// Impacts per period (impacting periodic orbits only).
    pub impacts: Option<usize>,
    /// Lower end of its q interval.
    pub q_min: f64,
    /// Upper end.
    pub q_max: f64,
    /// What ends it below.
    pub lower: Mechanism,
    /// What ends it above.
    pub upper: Mechanism,
}

/// A q range where at least two attractors coexist.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BistableSpan {
    /// Lower end.
    pub q_min: f64,
    /// Upper end.
    pub q_max: f64,
    /// Mechanism at the lower end.
    pub lower: Mechanism,
    /// Mechanism at the upper end.
    pub upper: Mechanism,
    /// The attractors involved (each with its whole interval).
    pub attractors: Vec<AttractorSpan>,
}

/// The answer of [`bistability`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BistabilityReport {
    /// Damping ratio.
    pub zeta: f64,
    /// Stiffness.
    pub beta: f64,
    /// Set pressure.
    pub delta: f64,
    /// The q range.
    pub q_range: (f64, f64),
    /// Hopf points of the equilibrium in the range (closed form).
    pub hopf_q: Vec<f64>,
    /// Folds of smooth cycles (collocation).
    pub folds_of_cycles: Vec<f64>,
    /// Grazing points of smooth cycles (collocation).
    pub grazing_of_cycles: Vec<f64>,
    /// Every attractor found, with its interval.
    pub attractors: Vec<AttractorSpan>,
    /// The crisis function at each located boundary crisis.
    pub crises: Vec<CrisisProbe>,
    /// The crisis function on the scan points (for plots and checks).
    pub scan: Vec<CrisisProbe>,
    /// The bistable ranges.
    pub ranges: Vec<BistableSpan>,
    /// Largest area contraction `|det DP|` of one return over every probe (the 1-D reduction's
    /// check: ≪ 1 means the transverse direction is slaved).
    pub max_area_contraction: f64,
    /// Probes or continuations that failed (the assembly went on without them).
    pub failures: Vec<String>,
}

/// A run of consecutive smooth-cycle records with one predicate, by q, with its end mechanisms.
struct Run {
    lo: (f64, Mechanism),
    hi: (f64, Mechanism),
    /// (q, y1_max) of the records, increasing in q.
    amplitude: Vec<(f64, f64)>,
}

/// Runs of `pred` on the cycle branch; ends snapped to the Hopf point (branch start), a fold
/// (its amplitude between the two records: y1_max is monotone along the branch), a grazing point
/// (y1_min changing sign) or else the midpoint ([`Mechanism::StabilityChange`]). A run that
/// turns in q is split there.
fn cycle_runs(r: &CyclesReport, pred: &dyn Fn(&CycleRecord) -> bool) -> Vec<Run> {
    let pts = &r.points;
    let end = |i: usize, j: usize| -> (f64, Mechanism) {
        // the change happens between records i (in the run) and j (outside, or none)
        let (a, b) = match pts.get(j) {
            None if i == 0 => return (r.hopf.q, Mechanism::Hopf),
            None => return (pts[i].q, Mechanism::RangeEnd),
            // the branch's first record is the Hopf point itself
            Some(_) if j == 0 => return (r.hopf.q, Mechanism::Hopf),
            Some(b) => (&pts[i], b),
        };
        if (a.y1_min >= 0.0) != (b.y1_min >= 0.0) {
            let g = r
                .grazing
                .iter()
                .map(|g| g.q)
                .min_by(|x, y| (x - a.q).abs().total_cmp(&(y - a.q).abs()));
            return (g.unwrap_or(0.5 * (a.q + b.q)), Mechanism::Grazing);
        }
        let (lo, hi) = (a.y1_max.min(b.y1_max), a.y1_max.max(b.y1_max));
        if let Some(f) = r.folds.iter().find(|f| f.y1_max >= lo && f.y1_max <= hi) {
            return (f.q, Mechanism::FoldOfCycles);
        }
        (0.5 * (a.q + b.q), Mechanism::StabilityChange)
    };
    let mut runs = Vec::new();
    let mut i = 0;
    while i < pts.len() {
        if !pred(&pts[i]) {
            i += 1;
            continue;
        }
        let start = i;
        while i + 1 < pts.len()
            && pred(&pts[i + 1])
            && (i == start || (pts[i + 1].q - pts[i].q) * (pts[i].q - pts[i - 1].q) > 0.0)
        {
            i += 1;
        }
        let first = if start == 0 {
            end(0, usize::MAX)
        } else {
            end(start, start - 1)
        };
        let last = if i + 1 < pts.len() && pred(&pts[i + 1]) {
            (pts[i].q, Mechanism::FoldOfCycles)
        } else {
            end(i, i + 1)
        };
        let mut amplitude: Vec<(f64, f64)> =
            pts[start..=i].iter().map(|p| (p.q, p.y1_max)).collect();
        let (lo, hi) = if first.0 <= last.0 {
            (first, last)
        } else {
            (last, first)
        };
        amplitude.sort_by(|a, b| a.0.total_cmp(&b.0));
        // a single record (e.g. the Hopf point flagged by rounding) is no run
        if amplitude.len() >= 2 {
            runs.push(Run { lo, hi, amplitude });
        }
        i += 1;
    }
    runs
}

fn interpolate(t: &[(f64, f64)], q: f64) -> f64 {
    match t.windows(2).find(|w| q >= w[0].0 && q <= w[1].0) {
        Some(w) if w[1].0 > w[0].0 => w[0].1 + (w[1].1 - w[0].1) * (q - w[0].0) / (w[1].0 - w[0].0),
        _ => t
            .iter()
            .min_by(|a, b| (a.0 - q).abs().total_cmp(&(b.0 - q).abs()))
            .map_or(q, |p| p.1),
    }
}

/// The crisis probe at `q` of a run of unstable cycles, from the run's amplitude there.
fn probe_run(
    point: &ValvePoint,
    run: &Run,
    q: f64,
    o: &BistabilityOptions,
) -> Result<CrisisProbe, AnalysisError> {
    let at_q = point.with(ValveParameter::Q, q)?;
    crisis_probe(&at_q, interpolate(&run.amplitude, q), o)
}

/// Bisection of the crisis function's sign change on `[lo, hi]` (`phi_lo` its value at `lo`) to
/// `o.q_tol`; returns the probe at the final midpoint.
fn bisect_crisis(
    point: &ValvePoint,
    run: &Run,
    (mut lo, phi_lo): (f64, f64),
    mut hi: f64,
    o: &BistabilityOptions,
) -> Result<CrisisProbe, AnalysisError> {
    let probe = |q: f64| probe_run(point, run, q, o);
    while hi - lo > o.q_tol {
        let c = 0.5 * (lo + hi);
        if (probe(c)?.margin > 0.0) == (phi_lo > 0.0) {
            lo = c;
        } else {
            hi = c;
        }
    }
    probe(0.5 * (lo + hi))
}

/// Stable physical runs of an impacting family, ends snapped to the family's special point
/// nearest to the change (within the bracket widened by one step), else the midpoint.
fn impacting_spans(f: &ImpactingFamily) -> Vec<AttractorSpan> {
    let ok = |p: &ImpactingPoint| p.stable && p.physical;
    let snap = |a: f64, b: f64| -> (f64, Mechanism) {
        let w = (b - a).abs();
        let (lo, hi) = (a.min(b) - w, a.max(b) + w);
        f.special
            .iter()
            .filter(|s| s.q >= lo && s.q <= hi)
            .min_by(|x, y| {
                (x.q - 0.5 * (a + b))
                    .abs()
                    .total_cmp(&(y.q - 0.5 * (a + b)).abs())
            })
            .map(|s| {
                let m = match s.kind {
                    "period_doubling" => Mechanism::PeriodDoubling,
                    "fold" => Mechanism::FoldOfImpactingOrbits,
                    _ => Mechanism::ImpactGrazing,
                };
                (s.q, m)
            })
            .unwrap_or((0.5 * (a + b), Mechanism::StabilityChange))
    };
    let pts = &f.points;
    let mut out = Vec::new();
    let mut start: Option<(f64, Mechanism)> = None;
    for i in 0..pts.len() {
        match (ok(&pts[i]), start) {
            (true, None) => {
                start = Some(if i == 0 {
                    (pts[0].q, Mechanism::RangeEnd)
                } else {
                    snap(pts[i - 1].q, pts[i].q)
                })
            }
            (false, Some(s)) => {
                let e = snap(pts[i - 1].q, pts[i].q);
                out.push(AttractorSpan {
                    kind: AttractorKind::StableImpactingOrbit,
                    impacts: Some(f.impacts),
                    q_min: s.0,
                    q_max: e.0,
                    lower: s.1,
                    upper: e.1,
                });
                start = None;
            }
            _ => {}
        }
    }
    if let (Some(s), Some(last)) = (start, pts.last()) {
        out.push(AttractorSpan {
            kind: AttractorKind::StableImpactingOrbit,
            impacts: Some(f.impacts),
            q_min: s.0,
            q_max: last.q,
            lower: s.1,
            upper: Mechanism::RangeEnd,
        });
    }
    out
}

/// The bistable ranges at the point's ζ, β, δ over `[o.q_min, o.q_max]` (the point's q is not
/// used), assembled from: the closed-form
/// stability of the equilibrium (Hopf points), the collocation branches of smooth cycles from
/// each Hopf point ([`crate::cycles::valve_cycles`]), the impacting attractor outside each run of
/// unstable physical smooth cycles (Φ scanned on `o.scan_points` interior points of the run,
/// crises located by bisection, see [`crisis_probe`]), and, if `o.impacting_q_start` is set,
/// the stable physical impacting periodic orbits of [`crate::impacting::impacting_orbits`].
///
/// Each range is a maximal q interval covered by at least two attractor intervals (ends closer
/// than 1e-9 relative are one point); its ends carry the mechanism of the attractor interval
/// ending or starting there.
pub fn bistability(
    point: &ValvePoint,
    o: &BistabilityOptions,
) -> Result<BistabilityReport, AnalysisError> {
    bistability_watched(point, o, &NoProgress)
}

/// [`bistability`] reporting to `progress`: one unit per accepted step of each cycle and
/// impacting continuation and one per crisis probe.
pub fn bistability_watched(
    point: &ValvePoint,
    o: &BistabilityOptions,
    progress: &dyn Progress,
) -> Result<BistabilityReport, AnalysisError> {
    let (zeta, beta, delta) = (point.zeta(), point.beta(), point.delta());
    if !(o.q_min > 0.0 && o.q_max > o.q_min && o.q_max.is_finite()) {
        return Err(AnalysisError::InvalidRange {
            name: "q".into(),
            reason: format!("need 0 < q_min < q_max, got {}:{}", o.q_min, o.q_max),
        });
    }
    if o.scan_points == 0 || !(o.q_tol > 0.0) {
        return Err(AnalysisError::InvalidOption {
            name: "scan_points / q_tol".into(),
            value: o.q_tol,
            requirement: "scan_points ≥ 1 and q_tol > 0".into(),
        });
    }
    let hopf = hopf_points_in_q(point, (o.q_min, o.q_max))?;
    let hopf_q: Vec<f64> = hopf.iter().map(|h| h.q).collect();
    let mut attractors = stable_equilibrium_spans(point, &hopf_q, o)?;
    let mut failures = Vec::new();
    let mut folds = Vec::new();
    let mut grazing = Vec::new();
    let mut crises = Vec::new();
    let mut scan = Vec::new();
    for h in &hopf {
        let r = valve_cycles_watched(
            &CyclesOptions {
                zeta,
                delta,
                beta,
                q_min: o.q_min,
                q_max: o.q_max,
                hopf_near: Some(h.q),
                ntst: o.ntst,
                ncol: o.ncol,
                // the crisis scan samples q between the branch's points; on the points of the
                // integral norm's step history one sample (β = 6, q = 8.4169) has r2's maximum at
                // the last impact-free seed and the probe fails, so the scan keeps the points of
                // the mean norm (the grazing point is relocated all the same)
                integral_arclength: false,
                ..Default::default()
            },
            progress,
        )?;
        folds.extend(r.folds.iter().map(|f| f.q));
        grazing.extend(r.grazing.iter().map(|g| g.q));
        for run in cycle_runs(&r, &|c| c.stable && c.y1_min >= 0.0) {
            attractors.push(AttractorSpan {
                kind: AttractorKind::StableSmoothCycle,
                impacts: None,
                q_min: run.lo.0,
                q_max: run.hi.0,
                lower: run.lo.1,
                upper: run.hi.1,
            });
        }
        for run in cycle_runs(&r, &|c| !c.stable && c.y1_min >= 0.0) {
            let (qa, qb) = (run.amplitude[0].0, run.amplitude[run.amplitude.len() - 1].0);
            let n = o.scan_points;
            let mut probes: Vec<CrisisProbe> = Vec::new();
            progress.add_total(n as u64);
            for k in 0..n {
                progress.advance(1);
                let q = qa + (qb - qa) * (k as f64 + 0.5) / n as f64;
                match probe_run(point, &run, q, o) {
                    Ok(p) => probes.push(p),
                    Err(e) => failures.push(format!("crisis probe at q = {q}: {e}")),
                }
            }
            // the impacting attractor where Φ > 0, ends at the run's ends or at crises
            let mut lower: Option<(f64, Mechanism)> = None;
            for (k, p) in probes.iter().enumerate() {
                let prev = k.checked_sub(1).map(|j| probes[j]);
                match (p.margin > 0.0, lower, prev) {
                    (true, None, None) => lower = Some(run.lo),
                    (true, None, Some(a)) => {
                        let c = bisect_crisis(point, &run, (a.q, a.margin), p.q, o)?;
                        lower = Some((c.q, Mechanism::BoundaryCrisis));
                        crises.push(c);
                    }
                    (false, Some(l), Some(a)) => {
                        let c = bisect_crisis(point, &run, (a.q, a.margin), p.q, o)?;
                        attractors.push(AttractorSpan {
                            kind: AttractorKind::ImpactingAttractor,
                            impacts: None,
                            q_min: l.0,
                            q_max: c.q,
                            lower: l.1,
                            upper: Mechanism::BoundaryCrisis,
                        });
                        crises.push(c);
                        lower = None;
                    }
                    _ => {}
                }
            }
            if let Some(l) = lower {
                attractors.push(AttractorSpan {
                    kind: AttractorKind::ImpactingAttractor,
                    impacts: None,
                    q_min: l.0,
                    q_max: run.hi.0,
                    lower: l.1,
                    upper: run.hi.1,
                });
            }
            scan.extend(probes);
        }
    }
    if let Some(q_start) = o.impacting_q_start {
        let io = ImpactingOptions {
            q_start,
            q_range: (o.q_min, o.q_max),
            doublings: 1,
            ..Default::default()
        };
        match impacting_orbits_watched(point, &io, progress) {
            Ok(rep) => attractors.extend(rep.families.iter().flat_map(impacting_spans)),
            Err(e) => failures.push(format!("impacting families from q = {q_start}: {e}")),
        }
    }
    let max_area_contraction = scan
        .iter()
        .chain(&crises)
        .map(|p| p.area_contraction)
        .fold(0.0, f64::max);
    let ranges = assemble(&attractors);
    Ok(BistabilityReport {
        zeta,
        beta,
        delta,
        q_range: (o.q_min, o.q_max),
        hopf_q,
        folds_of_cycles: folds,
        grazing_of_cycles: grazing,
        attractors,
        crises,
        scan,
        ranges,
        max_area_contraction,
        failures,
    })
}

/// The equilibrium as an attractor: stable between consecutive Hopf points (at `hopf_q`, and
/// the ends of `[o.q_min, o.q_max]`) where Eq 19 holds at the interval's middle.
fn stable_equilibrium_spans(
    point: &ValvePoint,
    hopf_q: &[f64],
    o: &BistabilityOptions,
) -> Result<Vec<AttractorSpan>, AnalysisError> {
    let mut cuts: Vec<(f64, Mechanism)> = vec![(o.q_min, Mechanism::RangeEnd)];
    cuts.extend(hopf_q.iter().map(|&q| (q, Mechanism::Hopf)));
    cuts.push((o.q_max, Mechanism::RangeEnd));
    let mut spans = Vec::new();
    for w in cuts.windows(2) {
        if linear_stability(&point.with(ValveParameter::Q, 0.5 * (w[0].0 + w[1].0))?)?.stable {
            spans.push(AttractorSpan {
                kind: AttractorKind::StableEquilibrium,
                impacts: None,
                q_min: w[0].0,
                q_max: w[1].0,
                lower: w[0].1,
                upper: w[1].1,
            });
        }
    }
    Ok(spans)
}

/// The maximal q intervals covered by at least two attractor intervals (see [`bistability`]).
fn assemble(attractors: &[AttractorSpan]) -> Vec<BistableSpan> {
    let mut cuts: Vec<(f64, Mechanism)> = attractors
        .iter()
        .flat_map(|a| [(a.q_min, a.lower), (a.q_max, a.upper)])
        .collect();
    cuts.sort_by(|a, b| a.0.total_cmp(&b.0));
    // the same point computed twice (a Hopf point in closed form and on the cycle branch)
    cuts.dedup_by(|a, b| (a.0 - b.0).abs() <= 1e-9 * b.0.abs().max(1.0));
    let covering = |lo: f64, hi: f64| -> Vec<&AttractorSpan> {
        let m = 0.5 * (lo + hi);
        attractors
            .iter()
            .filter(|a| a.q_min < m && a.q_max > m)
            .collect()
    };
    let mut out: Vec<BistableSpan> = Vec::new();
    let mut open = false;
    for w in cuts.windows(2) {
        if !(w[1].0 > w[0].0) {
            continue;
        }
        let cover = covering(w[0].0, w[1].0);
        if cover.len() >= 2 {
            match out.last_mut() {
                Some(r) if open => {
                    r.q_max = w[1].0;
                    r.upper = w[1].1;
                    for c in cover {
                        if !r.attractors.contains(c) {
                            r.attractors.push(c.clone());
                        }
                    }
                }
                _ => out.push(BistableSpan {
                    q_min: w[0].0,
                    q_max: w[1].0,
                    lower: w[0].1,
                    upper: w[1].1,
                    attractors: cover.into_iter().cloned().collect(),
                }),
            }
            open = true;
        } else {
            open = false;
        }
    }
    out
}
