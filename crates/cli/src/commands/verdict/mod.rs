//! `prv verdict [--config valve.toml]`: the engineer's verdict (one sentence, the reasons in
//! words, the checked remedies), and the margins in SI units.

use super::{Bar, Context};
use crate::error::CliError;
use crate::options;
use crate::output::{object, render, Format};
use prv_analysis::verdict::{valve_verdict, PipeCheck, PipeLengths, ValveVerdict};
use prv_analysis::{PartStatus, SteadyOptions, SweepOptions, VerdictOptions};
use prv_model::PhysicalValve;
use serde_json::{json, Value};
use std::path::PathBuf;

mod text;
pub use text::{remedy_line, verdict_text};

/// Arguments of `prv verdict`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Valve description (TOML, SI units). Default: the built-in valve.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Simulation time per step and for the emergency opening (dimensionless) [-].
    #[arg(long, default_value_t = SteadyOptions::default().t_run, value_parser = options::TIME, allow_hyphen_values = true)]
    t_run: f64,
    /// Flow-rate step of the bistability sweep [-].
    #[arg(long, default_value_t = SweepOptions::default().dq, value_parser = options::DQ, allow_hyphen_values = true)]
    dq: f64,
}

/// The verdict options of the valve with a run length and a sweep step.
pub fn options(valve: &PhysicalValve, t_run: f64, dq: f64) -> VerdictOptions {
    let mut o = VerdictOptions::for_valve(valve).with_run_length(t_run);
    o.sweep.dq = dq;
    o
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

/// The pipe-length margins as table rows (label, value) for the report's verdict table.
pub fn pipe_rows(p: &PipeLengths) -> Vec<(String, String)> {
    let ranges: Vec<String> = p
        .stable_ranges
        .iter()
        .map(|(a, b)| format!("{a:.4} m < l < {b:.4} m"))
        .collect();
    let critical: Vec<String> = p
        .critical_lengths
        .iter()
        .map(|(l, f)| format!("{l:.4} m ({f:.1} Hz)"))
        .collect();
    let none = |v: Vec<String>| {
        if v.is_empty() {
            "none".to_string()
        } else {
            v.join(", ")
        }
    };
    vec![
        (
            "downstream pipe length l".into(),
            format!("{:.4} m (τ = {:.4})", p.length, p.tau),
        ),
        (
            "with its pipe: equilibrium linearly stable (DDAE roots, Eqs 34–37)".into(),
            match p.unstable_count_at_length {
                Some(n) => format!("{} ({n} unstable roots)", p.stable_at_length),
                None => "false (unstable neutral chain)".into(),
            },
        ),
        (
            format!(
                "linearly stable pipe lengths at the valve's flow rate and vessel (searched up to {:.3} m)",
                p.searched_to
            ),
            none(ranges),
        ),
        (
            "critical pipe lengths (Eq 56 at the frequencies of Eq 39)".into(),
            none(critical),
        ),
    ]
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

/// Computes the verdict of a valve (at its own δ) with a progress bar.
pub fn compute(valve: &PhysicalValve, t_run: f64, dq: f64) -> Result<ValveVerdict, CliError> {
    let bar = Bar::new("verdict: sweep + opening");
    Ok(valve_verdict(valve, &options(valve, t_run, dq), &bar)?)
}

/// Runs the command: `--delta` is applied to the valve (its set pressure), so one δ is used
/// throughout.
pub fn run(ctx: &Context, a: Args) -> Result<String, CliError> {
    let valve = ctx.valve(a.config.as_deref())?;
    let r = compute(&valve, a.t_run, a.dq)?;
    Ok(match ctx.format {
        Format::Table => verdict_text(&r, &valve),
        f => render(&verdict_json(&r), f, "Verdict"),
    })
}
