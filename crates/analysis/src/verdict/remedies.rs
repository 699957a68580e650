//! "To make it safe": changes of one physical quantity in SI units (the damping coefficient c,
//! the vessel volume V, the downstream pipe's length l), each **checked** by recomputing the
//! verdict of the changed valve ([`check`]): a remedy is listed with the value at which the
//! recomputed verdict came out safe, or, when no tried value did, with what is still wrong.
//!
//! The values tried start from the closed-form bound of linear stability and grow by the
//! factors of [`VerdictOptions::remedy_factors`]:
//!
//! * damping: `c = f · max(c, c_min)`, `c_min = 2 m ω_n ζ_min` (Eqs 1, 20);
//! * vessel: `V = f · max(V, V_min)`, `V_min` the volume of the boundary β₁ (β < β₁ is the
//!   large-vessel stable domain S_V∞, Eq 14: `V = K Q_ref / (β ω_n p0)`); none when no boundary
//!   exists;
//! * pipe length (valve with a pipe): the middle of each linearly stable length range (Eq 56 at
//!   the frequencies of Eq 39), nearest first.

use super::statement::{pipe_reasons, valve_reasons, Words};
use super::{pipe_check, verdict, PipeLengths, SiMargins, VerdictOptions};
use crate::error::AnalysisError;
use crate::progress::Progress;
use crate::safety::PipeParameters;
use prv_model::PhysicalValve;
use serde::Serialize;

/// What a verdict is of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Scope {
    /// The valve on its vessel, without a pipe (the ODE of Eqs 11–13).
    ValveAlone,
    /// The valve with its downstream pipe (the DDAE of Eqs 34–37).
    WithPipe,
}

/// The quantity a remedy changes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Change {
    /// The viscous damping coefficient c [N·s/m]: at least the remedy's value.
    Damping,
    /// The vessel volume V \[m³\]: at least the remedy's value.
    VesselVolume,
    /// The downstream pipe's length l \[m\]: the remedy's value, inside its stable range.
    PipeLength,
}

impl Change {
    /// The quantity in words.
    pub fn quantity(self) -> &'static str {
        match self {
            Change::Damping => "damping coefficient c",
            Change::VesselVolume => "vessel volume V",
            Change::PipeLength => "downstream pipe length l",
        }
    }

    /// Its SI unit.
    pub fn unit(self) -> &'static str {
        match self {
            Change::Damping => "N·s/m",
            Change::VesselVolume => "m³",
            Change::PipeLength => "m",
        }
    }
}

/// The recomputed verdict of a changed valve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RemedyCheck {
    /// What was recomputed: the valve alone or with its pipe.
    pub scope: Scope,
    /// The recomputed verdict is safe.
    pub safe: bool,
    /// What the recomputed verdict still finds wrong (empty when safe).
    pub remaining: Vec<String>,
}

/// One change that makes the valve safe (or, if `check.safe` is false, the largest tried and
/// what else is needed).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Remedy {
    /// The quantity changed.
    pub change: Change,
    /// Its current value (SI).
    pub current: f64,
    /// The value the check was made at (SI): a lower bound for c and V, the length for l.
    pub needed: f64,
    /// The closed-form bound of linear stability alone (c_min, V_min; `None` for a pipe length).
    pub linear_bound: Option<f64>,
    /// For a pipe length: the linearly stable length range it lies in \[m\].
    pub stable_range: Option<(f64, f64)>,
    /// The recomputed verdict with the change applied.
    pub check: RemedyCheck,
}

/// The valve with one quantity set to `value` (SI): what a remedy means physically.
pub fn apply(
    valve: &PhysicalValve,
    change: Change,
    value: f64,
) -> Result<PhysicalValve, AnalysisError> {
    let mut out = *valve;
    match change {
        Change::Damping => out.damping = value,
        Change::VesselVolume => out.vessel_volume = value,
        Change::PipeLength => match out.pipe.as_mut() {
            Some(p) => p.length = value,
            None => {
                return Err(AnalysisError::InvalidOption {
                    name: "pipe length".into(),
                    value,
                    requirement: "needs a valve with a [pipe]".into(),
                })
            }
        },
    }
    out.validate()?;
    Ok(out)
}

/// The verdict of `valve` recomputed in `scope` (the valve alone: [`verdict`] at its point; with
/// its pipe: [`pipe_check`] at its point and delay).
pub fn check(
    valve: &PhysicalValve,
    scope: Scope,
    opts: &VerdictOptions,
    progress: &dyn Progress,
) -> Result<RemedyCheck, AnalysisError> {
    let d = valve.dimensionless()?;
    let point = d.valve_point()?;
    let (safe, words): (bool, Words) = match (scope, d.tau, d.phi) {
        (Scope::WithPipe, Some(tau), Some(phi)) => {
            let pc = pipe_check(&point, PipeParameters { tau, phi }, opts)?;
            (pc.safe, pipe_reasons(&pc))
        }
        (Scope::WithPipe, _, _) => {
            return Err(AnalysisError::InvalidOption {
                name: "scope".into(),
                value: f64::NAN,
                requirement: "a check with the pipe needs a valve with a [pipe]".into(),
            })
        }
        (Scope::ValveAlone, _, _) => {
            let v = verdict(&point, opts, progress)?;
            (v.safe, valve_reasons(&v))
        }
    };
    Ok(RemedyCheck {
        scope,
        safe,
        remaining: if safe { Vec::new() } else { words.problems },
    })
}

/// The remedies of `valve` in `scope`: damping, vessel volume and (with a pipe, checked with it)
/// pipe length, each checked.
pub fn remedies(
    valve: &PhysicalValve,
    scope: Scope,
    si: &SiMargins,
    pipe: Option<&PipeLengths>,
    opts: &VerdictOptions,
    progress: &dyn Progress,
) -> Result<Vec<Remedy>, AnalysisError> {
    let mut out = vec![scaled_remedy(
        valve,
        (Change::Damping, si.damping_min),
        scope,
        opts,
        progress,
    )?];
    if let Some(v_min) = si.volume_stable_above {
        out.push(scaled_remedy(
            valve,
            (Change::VesselVolume, v_min),
            scope,
            opts,
            progress,
        )?);
    }
    if let (Scope::WithPipe, Some(p)) = (scope, pipe) {
        out.extend(pipe_length_remedy(valve, p, opts, progress)?);
    }
    Ok(out)
}

/// The current value of `change` (SI).
fn current(valve: &PhysicalValve, change: Change) -> f64 {
    match change {
        Change::Damping => valve.damping,
        Change::VesselVolume => valve.vessel_volume,
        Change::PipeLength => valve.pipe.map_or(0.0, |p| p.length),
    }
}

/// A lower-bound remedy: `f · max(current, bound)` for the factors of `opts`, the first whose
/// check is safe (or the last tried).
fn scaled_remedy(
    valve: &PhysicalValve,
    (change, bound): (Change, f64),
    scope: Scope,
    opts: &VerdictOptions,
    progress: &dyn Progress,
) -> Result<Remedy, AnalysisError> {
    let now = current(valve, change);
    let base = now.max(bound);
    let mut last = None;
    for &f in &opts.remedy_factors {
        let needed = f * base;
        let c = check(&apply(valve, change, needed)?, scope, opts, progress)?;
        let safe = c.safe;
        last = Some(Remedy {
            change,
            current: now,
            needed,
            linear_bound: Some(bound),
            stable_range: None,
            check: c,
        });
        if safe {
            break;
        }
    }
    last.ok_or_else(|| AnalysisError::InvalidOption {
        name: "remedy_factors".into(),
        value: f64::NAN,
        requirement: "must not be empty".into(),
    })
}

/// The pipe-length remedy: the middle of each stable length range, nearest to the current
/// length first, until the check with the pipe is safe (`None` without a stable range).
fn pipe_length_remedy(
    valve: &PhysicalValve,
    p: &PipeLengths,
    opts: &VerdictOptions,
    progress: &dyn Progress,
) -> Result<Option<Remedy>, AnalysisError> {
    let mut ranges = p.stable_ranges.clone();
    let mid = |r: &(f64, f64)| 0.5 * (r.0 + r.1);
    ranges.sort_by(|a, b| {
        (mid(a) - p.length)
            .abs()
            .total_cmp(&(mid(b) - p.length).abs())
    });
    let mut last = None;
    for r in ranges {
        let needed = mid(&r);
        let c = check(
            &apply(valve, Change::PipeLength, needed)?,
            Scope::WithPipe,
            opts,
            progress,
        )?;
        let safe = c.safe;
        last = Some(Remedy {
            change: Change::PipeLength,
            current: p.length,
            needed,
            linear_bound: None,
            stable_range: Some(r),
            check: c,
        });
        if safe {
            break;
        }
    }
    Ok(last)
}
