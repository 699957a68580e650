//! `prv verdict [--config valve.toml]`: the engineer's verdict (one sentence, the reasons in
//! words, the checked remedies), and the margins in SI units.

use super::{Bar, Context};
use crate::error::CliError;
use crate::options;
use crate::output::{render, Format};
pub use prv_analysis::verdict::verdict_json;
use prv_analysis::verdict::{valve_verdict, PipeLengths, ValveVerdict};
use prv_analysis::{SteadyOptions, SweepOptions, VerdictOptions};
use prv_model::PhysicalValve;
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
    /// Integrator steps allowed per simulation; a simulation that needs more fails.
    #[arg(long, default_value_t = SteadyOptions::default().max_steps, value_parser = options::INTEGRATOR_STEPS, allow_hyphen_values = true)]
    max_steps: usize,
}

/// The verdict options of the valve with a run length and a sweep step.
pub fn options(valve: &PhysicalValve, t_run: f64, dq: f64) -> VerdictOptions {
    let mut o = VerdictOptions::for_valve(valve).with_run_length(t_run);
    o.sweep.dq = dq;
    o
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

/// Computes the verdict of a valve (at its own δ) with the verdict options `opts` and a progress
/// bar.
fn compute_with(valve: &PhysicalValve, opts: &VerdictOptions) -> Result<ValveVerdict, CliError> {
    let bar = Bar::new("verdict: sweep + opening");
    Ok(valve_verdict(valve, opts, &bar)?)
}

/// An error when every simulation of the verdict at the valve's point failed (the emergency
/// opening and every point of both sweeps), with the first sweep point's error.
fn require_a_simulation(r: &ValveVerdict) -> Result<(), CliError> {
    let sweep = &r.verdict.sweep;
    let opening_failed = usize::from(r.verdict.emergency.is_none());
    CliError::unless_some_succeeded(
        "verdict's simulations (the emergency opening and the sweeps)",
        1 + sweep.up.len() + sweep.down.len(),
        opening_failed + sweep.failures,
        || {
            sweep
                .up
                .iter()
                .chain(&sweep.down)
                .find_map(|p| p.error.clone())
        },
    )
}

/// Runs the command: `--delta` is applied to the valve (its set pressure), so one δ is used
/// throughout.
pub fn run(ctx: &Context, a: Args) -> Result<String, CliError> {
    let valve = ctx.valve(a.config.as_deref())?;
    let mut opts = options(&valve, a.t_run, a.dq);
    opts.sweep.steady.max_steps = a.max_steps;
    opts.map.steady.max_steps = a.max_steps;
    let r = compute_with(&valve, &opts)?;
    require_a_simulation(&r)?;
    Ok(match ctx.format {
        Format::Table => verdict_text(&r, &valve),
        f => render(&verdict_json(&r), f, "Verdict"),
    })
}
