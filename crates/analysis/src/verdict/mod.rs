//! The safety verdict of a parameter point (ζ, δ, β, q), and its margins in SI units for a
//! physical valve.
//!
//! A point is **safe** when (1) the equilibrium is linearly stable (Eq 19), (2) the emergency
//! opening `(0, 0, δ)` reaches it, and (3) no other attractor coexists with it in the sweep of
//! Section 4.3 (the up and down sweeps agree at its q). Otherwise it is unsafe with every reason
//! that applies.
//!
//! A physical valve with a downstream pipe is judged *as specified*, with its pipe
//! ([`with_pipe`]: the DDAE's roots at its delay and its emergency opening); the verdict of the
//! valve alone is kept beside it. The engineer's answer — one sentence, the reasons in words and
//! the checked remedies — is [`statement`] and [`remedies`].

pub mod json;
pub mod remedies;
pub mod statement;
pub mod with_pipe;

pub use json::verdict_json;
pub use remedies::{Change, Remedy, RemedyCheck, Scope};
pub use statement::Assessment;
pub use with_pipe::{pipe_check, PipeCheck};

use crate::error::AnalysisError;
use crate::progress::Progress;
use crate::safety::{emergency_point, MapOptions};
use crate::steady::{SteadyClass, SteadyState};
use crate::sweep::{sweep, Sweep, SweepOptions};
use crate::sweep_refined::{refined_sweep, Refinement};
use prv_model::closed_form::vessel_valve::{beta_boundaries, linear_stability};
use prv_model::valve::ValveParameter;
use prv_model::{Dimensionless, PhysicalValve, ValvePoint};
use serde::Serialize;

/// Why a point is unsafe.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Reason {
    /// The equilibrium is linearly unstable (ζ < ζ_min).
    Unstable,
    /// The emergency opening ends in chatter (a periodic motion with seat impacts).
    Chatter,
    /// The emergency opening ends in an irregular motion (no period found in the run).
    Irregular,
    /// The emergency opening ends in an impact-free oscillation.
    Oscillation,
    /// A second attractor coexists with the equilibrium (the sweeps disagree at q).
    Bistable,
    /// A simulation failed, so safety could not be shown.
    SimulationFailed,
}

/// Options of the verdict: what `prv verdict` decides, with its defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct VerdictOptions {
    /// The sweep options; the grid is shifted so that it contains q exactly, and extends to at
    /// least `max(q_max, 1.5 q)`. Default: [`SweepOptions::default`] with `q_max = 12`.
    pub sweep: SweepOptions,
    /// The refinement of the sweep's grid near the Hopf points and the changes of the diagram
    /// ([`crate::sweep_refined`]; `sweep.dq` is then the coarse step). Default `None`: the
    /// uniform grid of `sweep.dq`.
    pub refinement: Option<Refinement>,
    /// The emergency-opening run. Default: [`MapOptions::default`].
    pub map: MapOptions,
    /// Pipe lengths are searched for delays τ up to this, or up to twice the valve's own τ if
    /// that is larger (default 4).
    pub pipe_tau_max: f64,
    /// The large-vessel check is made at `β = factor · β₁` (default 0.8: a vessel 25 % larger
    /// than the boundary's).
    pub large_vessel_factor: f64,
    /// The margins tried by a remedy, in increasing order: a damping remedy tries
    /// `c = f · max(c, c_min)`, a vessel remedy `V = f · V_min` for each factor `f` until the
    /// recomputed verdict is safe (default 1.1, 1.25, 1.5, 2, 3).
    pub remedy_factors: Vec<f64>,
}

impl Default for VerdictOptions {
    fn default() -> Self {
        VerdictOptions {
            sweep: SweepOptions {
                q_max: 12.0,
                ..SweepOptions::default()
            },
            refinement: None,
            map: MapOptions::default(),
            pipe_tau_max: 4.0,
            large_vessel_factor: 0.8,
            remedy_factors: vec![1.1, 1.25, 1.5, 2.0, 3.0],
        }
    }
}

impl VerdictOptions {
    /// The default options with the valve's coefficient of restitution in every run.
    pub fn for_valve(valve: &PhysicalValve) -> Self {
        let mut o = VerdictOptions::default();
        o.sweep.steady.restitution = valve.restitution;
        o.map.steady.restitution = valve.restitution;
        o
    }

    /// The same options with the run length `t_run` of every simulation.
    pub fn with_run_length(mut self, t_run: f64) -> Self {
        self.sweep.steady.t_run = t_run;
        self.map.steady.t_run = t_run;
        self
    }
}

/// Everything the verdict of a physical valve reports: the verdict at its point, its SI margins,
/// the large-vessel check, with a pipe the stable pipe lengths and the valve with its pipe, and
/// the engineer's assessment.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ValveVerdict {
    /// The verdict at the valve's point, of the valve alone (without its pipe).
    pub verdict: Verdict,
    /// The linear-stability margins in SI units.
    pub si: SiMargins,
    /// The emergency opening with a larger vessel (`None` without a boundary β₁).
    pub large_vessel: Option<VolumeCheck>,
    /// The stable pipe lengths (`None` without a pipe).
    pub pipe: Option<PipeLengths>,
    /// The valve with its pipe as specified (`None` without a pipe).
    pub with_pipe: Option<PipeCheck>,
    /// The engineer's answer: the sentence, the reasons in words, the checked remedies.
    pub assessment: Assessment,
}

/// The verdict of a physical valve at its own dimensionless point (one set pressure δ, the
/// valve's, in every part: apply another δ to the valve first, with
/// [`PhysicalValve::with_dimensionless`]), its SI margins, the large-vessel check at
/// `opts.large_vessel_factor`, the pipe lengths searched up to `max(opts.pipe_tau_max, 2τ)`, the
/// valve with its pipe, and the assessment with its remedies, each checked by recomputing the
/// verdict with it applied: what `prv verdict` prints.
pub fn valve_verdict(
    valve: &PhysicalValve,
    opts: &VerdictOptions,
    progress: &dyn Progress,
) -> Result<ValveVerdict, AnalysisError> {
    let d = valve.dimensionless()?;
    let verdict = verdict(&d.valve_point()?, opts, progress)?;
    let large_vessel = large_vessel_check(valve, opts.large_vessel_factor, &opts.map)?;
    let tau_max = opts.pipe_tau_max.max(2.0 * d.tau.unwrap_or(0.0));
    let pipe = pipe_length_margins(
        valve,
        tau_max,
        &prv_continuation::delay::hopf::HopfOptions::default(),
    )?;
    let with_pipe = match (d.tau, d.phi) {
        (Some(tau), Some(phi)) => Some(pipe_check(
            &d.valve_point()?,
            crate::safety::PipeParameters { tau, phi },
            opts,
        )?),
        _ => None,
    };
    let si = si_margins(valve)?;
    let assessment = statement::assess(
        valve,
        &statement::Parts {
            verdict: &verdict,
            si: &si,
            pipe: pipe.as_ref(),
            with_pipe: with_pipe.as_ref(),
        },
        opts,
        progress,
    )?;
    Ok(ValveVerdict {
        verdict,
        si,
        large_vessel,
        pipe,
        with_pipe,
        assessment,
    })
}

/// The verdict of one parameter point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Verdict {
    /// ζ.
    pub zeta: f64,
    /// δ.
    pub delta: f64,
    /// β.
    pub beta: f64,
    /// q.
    pub q: f64,
    /// Safe or not.
    pub safe: bool,
    /// Every reason for an unsafe verdict.
    pub reasons: Vec<Reason>,
    /// Linear stability (Eq 19).
    pub linearly_stable: bool,
    /// ζ_min(q, β) (Eq 20).
    pub zeta_min: f64,
    /// The stability boundaries in β at this q and ζ: stable for β < β₁ or β > β₂.
    pub beta_boundaries: Option<(f64, f64)>,
    /// The steady state of the emergency opening.
    pub emergency: Option<SteadyState>,
    /// The bifurcation diagram used for the bistability test.
    pub sweep: Sweep,
    /// Whether q lies in a bistable range of the sweep.
    pub bistable_at_q: bool,
}

/// The verdict at the point (ζ, δ, β, q).
pub fn verdict(
    point: &ValvePoint,
    opts: &VerdictOptions,
    progress: &dyn Progress,
) -> Result<Verdict, AnalysisError> {
    let (zeta, delta, beta, q) = (point.zeta(), point.delta(), point.beta(), point.q());
    let lin = linear_stability(point)?;
    let dq = opts.sweep.dq;
    if !(dq > 0.0 && dq.is_finite()) {
        return Err(AnalysisError::InvalidOption {
            name: "dq".into(),
            value: dq,
            requirement: "must be finite and > 0".into(),
        });
    }
    // a grid through q: q_min in (0, dq] + k dq = q
    let k_below = ((q - opts.sweep.q_min.max(1e-9)) / dq).floor().max(0.0);
    let q_min = q - k_below * dq;
    let q_min = if q_min > 0.0 { q_min } else { q };
    let top = opts.sweep.q_max.max(1.5 * q);
    let k_above = ((top - q) / dq).ceil().max(1.0);
    let so = SweepOptions {
        q_min,
        q_max: q + k_above * dq,
        ..opts.sweep.clone()
    };
    progress.add_total(1);
    let emergency = emergency_point(point, &opts.map)?;
    progress.advance(1);
    let sw = match &opts.refinement {
        Some(r) => refined_sweep(point, &so, r, progress)?,
        None => sweep(point, &so, progress)?,
    };
    let i =
        sw.q.iter()
            .enumerate()
            .min_by(|a, b| (a.1 - q).abs().total_cmp(&(b.1 - q).abs()))
            .map(|(i, _)| i)
            .unwrap_or(0);
    let qi = sw.q[i];
    let bistable_at_q = sw
        .bistable
        .iter()
        .any(|r| qi >= r.q_min - 1e-9 && qi <= r.q_max + 1e-9);
    let mut reasons = Vec::new();
    if !lin.stable {
        reasons.push(Reason::Unstable);
    }
    match emergency.class {
        Some(SteadyClass::Equilibrium) => {}
        Some(SteadyClass::Oscillation) => reasons.push(Reason::Oscillation),
        Some(SteadyClass::Chatter) => reasons.push(Reason::Chatter),
        Some(SteadyClass::Irregular) => reasons.push(Reason::Irregular),
        None => reasons.push(Reason::SimulationFailed),
    }
    if bistable_at_q {
        reasons.push(Reason::Bistable);
    }
    if sw.up[i].error.is_some() || sw.down[i].error.is_some() {
        reasons.push(Reason::SimulationFailed);
    }
    Ok(Verdict {
        zeta,
        delta,
        beta,
        q,
        safe: reasons.is_empty(),
        reasons,
        linearly_stable: lin.stable,
        zeta_min: lin.zeta_min,
        beta_boundaries: beta_boundaries(point)?,
        emergency: emergency.steady,
        sweep: sw,
        bistable_at_q,
    })
}

/// The linear-stability margins of a physical valve in SI units (via
/// [`PhysicalValve::with_dimensionless`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SiMargins {
    /// The valve's damping ratio ζ.
    pub zeta: f64,
    /// The minimal damping ratio ζ_min(q, β) at its flow rate and vessel (Eq 20).
    pub zeta_min: f64,
    /// The valve's damping coefficient c [N·s/m].
    pub damping: f64,
    /// The damping coefficient that ζ_min means, `c_min = 2 m ω_n ζ_min` [N·s/m].
    pub damping_min: f64,
    /// The valve's vessel volume V \[m³\].
    pub vessel_volume: f64,
    /// Vessels at least this large are linearly stable at the valve's flow and damping (β < β₁,
    /// the domain S_V∞) \[m³\]; `None` when no boundary exists at this q (stable for all V when
    /// ζ > 0 past the turning point).
    pub volume_stable_above: Option<f64>,
    /// Vessels at most this large are linearly stable too (β > β₂, the domain S_V0, usually
    /// bistable: check with the verdict) \[m³\].
    pub volume_stable_below: Option<f64>,
    /// The inlet flow Q_in [m³/s].
    pub inlet_flow: f64,
}

/// The SI margins of a physical valve.
pub fn si_margins(valve: &PhysicalValve) -> Result<SiMargins, AnalysisError> {
    let d = valve.dimensionless()?;
    let point = d.valve_point()?;
    let lin = linear_stability(&point)?;
    let at = |dd: Dimensionless| valve.with_dimensionless(&dd);
    let damping_min = at(Dimensionless {
        zeta: lin.zeta_min,
        ..d
    })?
    .damping;
    let b = beta_boundaries(&point)?;
    let vol = |beta: f64| -> Result<f64, AnalysisError> {
        Ok(at(Dimensionless { beta, ..d })?.vessel_volume)
    };
    Ok(SiMargins {
        zeta: d.zeta,
        zeta_min: lin.zeta_min,
        damping: valve.damping,
        damping_min,
        vessel_volume: valve.vessel_volume,
        volume_stable_above: b.map(|(lo, _)| vol(lo)).transpose()?,
        volume_stable_below: b.map(|(_, hi)| vol(hi)).transpose()?,
        inlet_flow: valve.inlet_flow,
    })
}

/// A simulated check of a larger vessel: the emergency opening at `β = factor · β₁` (inside the
/// large-vessel stable domain S_V∞ for `factor < 1`), in SI units.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VolumeCheck {
    /// The stiffness checked.
    pub beta: f64,
    /// The vessel volume it means \[m³\].
    pub vessel_volume: f64,
    /// Linear stability there.
    pub linearly_stable: bool,
    /// The class reached by the emergency opening (absent if the simulation failed).
    pub emergency: Option<SteadyClass>,
    /// Stable and reached by the emergency opening (bistability is not swept here).
    pub opening_reaches_equilibrium: bool,
}

/// The emergency opening of `valve` with its vessel replaced by the one of `β = factor · β₁`
/// (`None` when the boundary β₁ does not exist at the valve's q and ζ).
pub fn large_vessel_check(
    valve: &PhysicalValve,
    factor: f64,
    opts: &MapOptions,
) -> Result<Option<VolumeCheck>, AnalysisError> {
    if !(factor > 0.0 && factor.is_finite()) {
        return Err(AnalysisError::InvalidOption {
            name: "factor".into(),
            value: factor,
            requirement: "must be finite and > 0".into(),
        });
    }
    let d = valve.dimensionless()?;
    let point = d.valve_point()?;
    let Some((b1, _)) = beta_boundaries(&point)? else {
        return Ok(None);
    };
    let beta = factor * b1;
    let p = emergency_point(&point.with(ValveParameter::Beta, beta)?, opts)?;
    Ok(Some(VolumeCheck {
        beta,
        vessel_volume: valve
            .with_dimensionless(&Dimensionless { beta, ..d })?
            .vessel_volume,
        linearly_stable: p.linearly_stable.unwrap_or(false),
        emergency: p.class,
        opening_reaches_equilibrium: p.safe,
    }))
}

/// The downstream-pipe lengths for which a physical valve is linearly stable at its flow rate
/// (Section 5), in SI units. Only τ = 2 l ω_n / a depends on the length l; φ (Eq 38) depends on
/// the pipe's area and sound speed, not on l.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PipeLengths {
    /// The valve's pipe length l (in m).
    pub length: f64,
    /// Its delay τ.
    pub tau: f64,
    /// The DDAE's equilibrium is linearly stable at the valve's own length (roots counted at τ).
    pub stable_at_length: bool,
    /// Unstable roots at the valve's own length (`None`: an unstable neutral chain).
    pub unstable_count_at_length: Option<usize>,
    /// The lengths at which a root pair crosses the imaginary axis (in m), with the crossing
    /// frequency ω (Eq 39) in Hz.
    pub critical_lengths: Vec<(f64, f64)>,
    /// The stable length ranges `(l_a, l_b)` (in m) in the searched range; `l_b` equal to
    /// `searched_to` means stable up to the end of the search.
    pub stable_ranges: Vec<(f64, f64)>,
    /// The end of the searched lengths (in m).
    pub searched_to: f64,
    /// Whether the search over lengths applies: it does not when Eq 39 has no real crossing
    /// frequency (then no root crosses the imaginary axis as l changes, the root count at the
    /// valve's own length holds for every length, and `stable_ranges` is `(0, searched_to)` or
    /// empty accordingly).
    pub length_search: PartStatus,
    /// The dimensionless analysis (τ intervals and root counts; `None` when the length search
    /// does not apply).
    pub delays: Option<crate::pipe::DelayStability>,
}

/// Whether a part of the verdict applies at the valve's parameters.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum PartStatus {
    /// It applies and was computed.
    Applicable,
    /// It does not apply here, for this reason.
    NotApplicable {
        /// Why, in words.
        reason: String,
    },
}

/// The pipe lengths `l ∈ (0, l(τ_max)]` for which `valve` (with a `[pipe]`) is linearly stable at
/// its flow rate and vessel: the critical delays of Eq 56 at the valve's β
/// ([`crate::pipe::delay_stability`]) with the root counts between them, converted by
/// `l = τ a / (2 ω_n)`. `None` without a pipe.
pub fn pipe_length_margins(
    valve: &PhysicalValve,
    tau_max: f64,
    opts: &prv_continuation::delay::hopf::HopfOptions,
) -> Result<Option<PipeLengths>, AnalysisError> {
    let d = valve.dimensionless()?;
    let (Some(pipe), Some(tau), Some(phi)) = (valve.pipe, d.tau, d.phi) else {
        return Ok(None);
    };
    let sc = valve.scales()?;
    let length = |t: f64| t * pipe.sound_speed / (2.0 * sc.omega_n);
    let case = crate::pipe::PipeCase {
        q: d.q,
        zeta: d.zeta,
        phi,
        delta: d.delta,
    };
    let own = crate::pipe::pipe_spectrum(&case, d.beta, tau, None, opts)?.unstable_count;
    let stable_at_length = own == Some(0);
    let (delays, length_search) = match case.linearisation()?.critical_frequencies() {
        Ok(_) => (
            Some(crate::pipe::delay_stability(&case, d.beta, tau_max, opts)?),
            PartStatus::Applicable,
        ),
        Err(_) => (
            None,
            PartStatus::NotApplicable {
                reason: "Eq 39 has no real crossing frequency at these parameters, so no root \
                         crosses the imaginary axis as the pipe length changes: the linear \
                         stability at the valve's own length holds for every length"
                    .into(),
            },
        ),
    };
    let (critical_lengths, stable_ranges) = match &delays {
        Some(s) => (
            s.critical
                .iter()
                .map(|c| (length(c.tau), sc.frequency_hz(c.omega)))
                .collect(),
            s.stable_ranges()
                .into_iter()
                .map(|(a, b)| (length(a), length(b)))
                .collect(),
        ),
        None if stable_at_length => (Vec::new(), vec![(0.0, length(tau_max))]),
        None => (Vec::new(), Vec::new()),
    };
    Ok(Some(PipeLengths {
        length: pipe.length,
        tau,
        stable_at_length,
        unstable_count_at_length: own,
        critical_lengths,
        stable_ranges,
        searched_to: length(tau_max),
        length_search,
        delays,
    }))
}
