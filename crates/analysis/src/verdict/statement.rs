//! The engineer's answer: one sentence on whether the valve as specified (with its pipe when it
//! has one) opens safely, the reasons in words that follow the computed classes, the parts that
//! do not apply, the remedies (checked, see [`super::remedies`]) and the definitions of the
//! dimensionless quantities.
//!
//! The words are chosen from the computed classes only: an opening classified `irregular` is
//! "irregular motion", never "chatter" (which is periodic); "linearly unstable" is said of the
//! valve alone when it is, and of the valve with its pipe only when the DDAE has unstable roots.

use super::remedies::{remedies, Remedy, Scope};
use super::{PartStatus, PipeCheck, PipeLengths, SiMargins, Verdict, VerdictOptions};
use crate::error::AnalysisError;
use crate::glossary::{definitions, Definition};
use crate::progress::Progress;
use crate::steady::{SteadyClass, SteadyState, Trend};
use prv_model::PhysicalValve;
use serde::Serialize;

/// The engineer's verdict of a physical valve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Assessment {
    /// Safe as specified: with its pipe when it has one ([`PipeCheck::safe`]), else the valve
    /// alone ([`Verdict::safe`]).
    pub safe: bool,
    /// What "as specified" is: the valve with its pipe, or the valve alone.
    pub scope: Scope,
    /// The verdict in one sentence.
    pub sentence: String,
    /// The reasons in words: first those of the valve as specified, then (with a pipe) those of
    /// the valve alone, each prefixed with its scope.
    pub reasons: Vec<String>,
    /// What the remedies make safe: the valve as specified when it is unsafe; the valve alone
    /// when only its pipe makes it safe; `None` when nothing needs to change.
    pub remedies_for: Option<Scope>,
    /// The remedies, each checked by recomputing the verdict with it applied.
    pub remedies: Vec<Remedy>,
    /// The parts of the verdict that do not apply at these parameters, in words.
    pub not_applicable: Vec<String>,
    /// What the verdict does not check.
    pub caveats: Vec<String>,
    /// ζ, δ, β, q (and τ, φ) in physical terms, with the valve's values.
    pub definitions: Vec<Definition>,
}

/// The computed parts the assessment is made of.
#[derive(Debug, Clone, Copy)]
pub struct Parts<'a> {
    /// The valve alone.
    pub verdict: &'a Verdict,
    /// Its SI margins.
    pub si: &'a SiMargins,
    /// The pipe lengths (with a pipe).
    pub pipe: Option<&'a PipeLengths>,
    /// The valve with its pipe (with a pipe).
    pub with_pipe: Option<&'a PipeCheck>,
}

/// The assessment of `valve` from its computed parts, with the remedies searched and checked
/// with `opts` (see [`remedies`]).
pub fn assess(
    valve: &PhysicalValve,
    parts: &Parts<'_>,
    opts: &VerdictOptions,
    progress: &dyn Progress,
) -> Result<Assessment, AnalysisError> {
    let v = parts.verdict;
    let alone = valve_reasons(v);
    let (scope, safe, piped) = match parts.with_pipe {
        Some(pc) => (Scope::WithPipe, pc.safe, pipe_reasons(pc)),
        None => (Scope::ValveAlone, v.safe, Words::default()),
    };
    let flow = format!("its inlet flow of {} m³/s", sig(valve.inlet_flow));
    let subject = match valve.pipe {
        Some(p) if scope == Scope::WithPipe => {
            format!("The valve with its {} m downstream pipe", sig(p.length))
        }
        _ => "The valve".to_string(),
    };
    let first_problem = |r: &[String]| r.first().cloned().unwrap_or_default();
    let sentence = match (scope, safe, v.safe) {
        (Scope::WithPipe, true, false) => format!(
            "{subject} opens safely at {flow}, but only because of the pipe: without it {}.",
            first_problem(&alone.problems)
        ),
        (_, true, _) => format!("{subject} opens safely at {flow}."),
        (Scope::WithPipe, false, _) => format!(
            "{subject} does not open safely at {flow}: {}.",
            first_problem(&piped.problems)
        ),
        (Scope::ValveAlone, false, _) => format!(
            "{subject} does not open safely at {flow}: {}.",
            first_problem(&alone.problems)
        ),
    };
    let mut reasons: Vec<String> = piped
        .problems
        .iter()
        .chain(&piped.fine)
        .map(|r| format!("with its pipe: {r}"))
        .collect();
    let alone_words = alone.problems.iter().chain(&alone.fine);
    match scope {
        Scope::WithPipe => {
            reasons.extend(alone_words.map(|r| format!("the valve alone (without its pipe): {r}")))
        }
        Scope::ValveAlone => reasons.extend(alone_words.cloned()),
    }
    let remedies_for = match (safe, v.safe) {
        (false, _) => Some(scope),
        (true, false) => Some(Scope::ValveAlone),
        (true, true) => None,
    };
    let remedies = match remedies_for {
        Some(s) => remedies(valve, s, parts.si, parts.pipe, opts, progress)?,
        None => Vec::new(),
    };
    Ok(Assessment {
        safe,
        scope,
        sentence,
        reasons,
        remedies_for,
        remedies,
        not_applicable: not_applicable(parts),
        caveats: caveats(parts),
        definitions: definitions(&valve.dimensionless()?),
    })
}

/// The reasons of the valve alone in words: what makes it unsafe, and what is fine.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Words {
    /// What makes it unsafe (empty when safe).
    pub problems: Vec<String>,
    /// What was checked and is fine.
    pub fine: Vec<String>,
}

/// The verdict of the valve alone in words.
pub fn valve_reasons(v: &Verdict) -> Words {
    let mut w = Words::default();
    let (z, zm) = (sig(v.zeta), sig(v.zeta_min));
    if v.linearly_stable {
        w.fine.push(format!(
            "the equilibrium is linearly stable (ζ = {z} > ζ_min = {zm}, Eq 20)"
        ));
    } else {
        w.problems.push(format!(
            "the equilibrium is linearly unstable (ζ = {z} < ζ_min = {zm}, Eq 20)"
        ));
    }
    let opening = format!(
        "the emergency opening {}",
        opening_words(v.emergency.as_ref())
    );
    match v.emergency.as_ref().map(|s| s.class) {
        Some(SteadyClass::Equilibrium) => w.fine.push(opening),
        _ => w.problems.push(opening),
    }
    if v.bistable_at_q {
        w.problems.push(format!(
            "a second attractor coexists with the equilibrium at q = {}: the up and down \
             sweeps of the flow rate end on different motions",
            sig(v.q)
        ));
    } else {
        w.fine.push(format!(
            "no second attractor at q = {} (the up and down sweeps agree)",
            sig(v.q)
        ));
    }
    if v.reasons.contains(&super::Reason::SimulationFailed) {
        w.problems
            .push("a simulation failed, so safety could not be shown".into());
    }
    w
}

/// The valve with its pipe in words: what makes it unsafe, and what is fine.
pub fn pipe_reasons(pc: &PipeCheck) -> Words {
    let mut w = Words::default();
    match (pc.unstable_roots, &pc.roots_error) {
        (Some(0), _) => w.fine.push(
            "the equilibrium is linearly stable (no unstable root of the DDAE, Eqs 34–37)".into(),
        ),
        (Some(n), _) => w.problems.push(format!(
            "the equilibrium is linearly unstable ({n} unstable roots of the DDAE, Eqs 34–37)"
        )),
        (None, Some(e)) => w
            .problems
            .push(format!("the DDAE's roots could not be computed ({e})")),
        (None, None) => w
            .problems
            .push("the equilibrium is linearly unstable (an unstable neutral root chain)".into()),
    }
    match (&pc.emergency_error, pc.emergency.as_ref()) {
        (Some(e), _) => w.problems.push(format!(
            "the emergency opening could not be simulated ({e})"
        )),
        (None, s) => {
            let words = format!("the emergency opening {}", opening_words(s));
            if s.is_some_and(|s| s.class == SteadyClass::Equilibrium) {
                w.fine.push(words);
            } else {
                w.problems.push(words);
            }
        }
    }
    w
}

/// What the emergency opening ends in, in words that follow its class.
pub fn opening_words(s: Option<&SteadyState>) -> String {
    let Some(s) = s else {
        return "could not be simulated".into();
    };
    if let Trend::Drifting { .. } = s.trend {
        return format!(
            "has not settled by the end of the run (still drifting, lift y1 from {} to {}, \
             classed {}): a longer run (--t-run) decides",
            sig(s.y1_min),
            sig(s.y1_max),
            s.class.name()
        );
    }
    let trend = match s.class {
        SteadyClass::Irregular => "",
        _ if !s.settled => " (judged by its trend: not settled at the end of the run)",
        _ => "",
    };
    let words = match s.class {
        SteadyClass::Equilibrium => "settles at the open-valve equilibrium".to_string(),
        SteadyClass::Oscillation => format!(
            "ends in a sustained oscillation without seat impacts (lift y1 from {} to {})",
            sig(s.y1_min),
            sig(s.y1_max)
        ),
        SteadyClass::Chatter => format!(
            "ends in chatter: a periodic motion with {} seat impacts per period",
            s.impacts
        ),
        SteadyClass::Irregular => format!(
            "ends in irregular motion with no period found in the run ({} seat impacts in the \
             analysis window, lift y1 up to {})",
            s.impacts_in_window,
            sig(s.y1_max)
        ),
    };
    format!("{words}{trend}")
}

/// The parts that do not apply, in words.
fn not_applicable(parts: &Parts<'_>) -> Vec<String> {
    let mut out = Vec::new();
    if let Some(PartStatus::NotApplicable { reason }) = parts.pipe.map(|p| &p.length_search) {
        out.push(format!("stable pipe lengths: not applicable ({reason})"));
    }
    if parts.si.volume_stable_above.is_none() {
        out.push(
            "vessel volume: not applicable (no stability boundary in β at this flow rate and \
             damping: the vessel size does not change the linear stability)"
                .into(),
        );
    }
    out
}

/// What the verdict does not check.
fn caveats(parts: &Parts<'_>) -> Vec<String> {
    let mut out = Vec::new();
    if parts.with_pipe.is_some() {
        out.push(
            "with its pipe, a second attractor is not swept (the sweep is of the valve alone); \
             the emergency opening is the large disturbance checked"
                .into(),
        );
    }
    out.push(format!(
        "the verdict holds at the inlet flow q = {}; other flow rates are in the sweep",
        sig(parts.verdict.q)
    ));
    out
}

/// `x` with 4 significant digits (scientific notation outside [1e-3, 1e5); 0 for |x| < 1e-12).
pub fn sig(x: f64) -> String {
    if x.abs() < 1e-12 {
        return "0".into();
    }
    let a = x.abs();
    if !(1e-3..1e5).contains(&a) {
        return format!("{x:.3e}");
    }
    let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
    format!("{x:.decimals$}")
}

#[cfg(test)]
mod tests {
    use super::sig;

    #[test]
    fn four_significant_digits() {
        assert_eq!(sig(0.390541), "0.3905");
        assert_eq!(sig(36.148), "36.15");
        assert_eq!(sig(8.4e-3), "0.008400");
        assert_eq!(sig(-4.5e-13), "0");
        assert_eq!(sig(2.5e-4), "2.500e-4");
        assert_eq!(sig(1234.6), "1235");
    }
}
