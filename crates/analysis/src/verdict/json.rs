//! The verdict of a physical valve as the JSON of `prv verdict --format json` (and of Python's
//! `prv.verdict(...).to_dict()`): the margins in SI units (lengths in m, volumes in m³, damping
//! in N·s/m, flows in m³/s, frequencies in Hz) beside the dimensionless verdict.

use super::{PartStatus, PipeCheck, PipeLengths, ValveVerdict};
use serde_json::{json, Map, Value};

/// A JSON object of `pairs`.
fn object<const N: usize>(pairs: [(&'static str, Value); N]) -> Value {
    Value::Object(
        pairs
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect::<Map<_, _>>(),
    )
}

/// The pipe-length margins as JSON (lengths in m, frequencies in Hz).
fn pipe_json(p: &PipeLengths) -> Value {
    json!({
        "length_m": p.length,
        "tau": p.tau,
        "stable_at_length": p.stable_at_length,
        "unstable_roots_at_length": p.unstable_count_at_length,
        "critical_lengths": p.critical_lengths.iter()
            .map(|(l, f)| json!({"length_m": l, "frequency_hz": f}))
            .collect::<Vec<_>>(),
        "stable_length_ranges_m": p.stable_ranges.iter()
            .map(|(a, b)| json!({"from": a, "to": b}))
            .collect::<Vec<_>>(),
        "searched_to_m": p.searched_to,
        "length_search": match &p.length_search {
            PartStatus::Applicable => "applicable".to_string(),
            PartStatus::NotApplicable { reason } => format!("not applicable: {reason}"),
        },
    })
}

/// The valve with its pipe as JSON.
fn with_pipe_json(c: &PipeCheck) -> Value {
    json!({
        "tau": c.pipe.tau,
        "phi": c.pipe.phi,
        "unstable_roots": c.unstable_roots,
        "linearly_stable": c.linearly_stable,
        "roots_error": c.roots_error,
        "emergency_opening": c.emergency.as_ref().map(|s| json!({
            "class": s.class.name(), "settled": s.settled,
            "y1_min": s.y1_min, "y1_max": s.y1_max, "impacts": s.impacts,
            "period": s.period})),
        "emergency_error": c.emergency_error,
        "safe": c.safe,
    })
}

/// The verdict and margins as JSON.
pub fn verdict_json(r: &ValveVerdict) -> Value {
    let (v, m) = (&r.verdict, &r.si);
    object([
        ("pipe_lengths", json!(r.pipe.as_ref().map(pipe_json))),
        (
            "large_vessel_check",
            json!(r.large_vessel.as_ref().map(|c| json!({
                "beta": c.beta, "vessel_volume_m3": c.vessel_volume,
                "linearly_stable": c.linearly_stable,
                "emergency_class": c.emergency.map(|k| k.name()),
                "opening_reaches_equilibrium": c.opening_reaches_equilibrium}))),
        ),
        ("with_pipe", json!(r.with_pipe.as_ref().map(with_pipe_json))),
        ("assessment", json!(r.assessment)),
        ("safe", json!(v.safe)),
        ("reasons", json!(v.reasons)),
        (
            "dimensionless",
            json!({"zeta": v.zeta, "delta": v.delta, "beta": v.beta, "q": v.q}),
        ),
        ("linearly_stable", json!(v.linearly_stable)),
        ("zeta_min", json!(v.zeta_min)),
        (
            "emergency_opening",
            json!(v.emergency.as_ref().map(|s| json!({
                "class": s.class.name(), "settled": s.settled,
                "y1_min": s.y1_min, "y1_max": s.y1_max, "impacts": s.impacts,
                "period": s.period}))),
        ),
        ("bistable_at_q", json!(v.bistable_at_q)),
        (
            "bistable_ranges",
            json!(v
                .sweep
                .bistable
                .iter()
                .map(|b| json!({"q_min": b.q_min, "q_max": b.q_max}))
                .collect::<Vec<_>>()),
        ),
        ("bistable_unconfirmed_q", json!(v.sweep.unconfirmed)),
        (
            "hopf_q",
            json!(v.sweep.hopf.iter().map(|h| h.q).collect::<Vec<_>>()),
        ),
        (
            "beta_boundaries",
            json!(v
                .beta_boundaries
                .map(|(a, b)| json!({"lower": a, "upper": b}))),
        ),
        (
            "si",
            json!({
                "damping_ratio": m.zeta,
                "minimal_damping_ratio": m.zeta_min,
                "damping_n_s_per_m": m.damping,
                "minimal_damping_n_s_per_m": m.damping_min,
                "vessel_volume_m3": m.vessel_volume,
                "stable_vessel_volume_at_least_m3": m.volume_stable_above,
                "stable_vessel_volume_at_most_m3": m.volume_stable_below,
                "inlet_flow_m3_per_s": m.inlet_flow,
            }),
        ),
    ])
}
