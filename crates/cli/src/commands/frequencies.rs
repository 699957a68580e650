//! `prv frequencies --zeta Z [--q A:B:N]`: the critical vibration frequencies against the flow
//! rate (Fig 7): ω₁ < ω₂ of Eq 39 (delay independent) and the frequencies of the vessel–valve
//! ODE's Hopf points on the contour ζ_min(q, β) = ζ (lower and upper boundary), each checked
//! against the other.

use super::Context;
use crate::error::CliError;
use crate::output::render;
use prv_analysis::frequencies::{critical_frequencies, FrequencyRow};
use prv_analysis::json::frequencies_json;
/// One row as JSON (the report's Fig 7 data uses it too).
pub use prv_analysis::json::frequency_row_json as row_json;
use prv_analysis::Axis;
use prv_model::ValvePoint;

/// Arguments of `prv frequencies`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Damping ratio ζ [-].
    #[arg(long)]
    zeta: f64,
    /// Flow-rate axis A:B:N [-].
    #[arg(long, default_value = "0.25:20:80")]
    q: String,
}

/// The rows at damping `zeta` and set pressure `delta` over the axis.
pub fn compute(zeta: f64, delta: f64, q: &Axis) -> Result<Vec<FrequencyRow>, CliError> {
    // ζ and δ are the point's; q runs over the axis and β over the contour
    let point = ValvePoint::from_vector([zeta, delta, 1.0, q.min])?;
    Ok(critical_frequencies(&point, q)?)
}

/// Runs the command.
pub fn run(ctx: &Context, a: Args) -> Result<String, CliError> {
    let delta = ctx.delta(None)?;
    let q = Axis::parse("--q", &a.q, false)?;
    let rows = compute(a.zeta, delta, &q)?;
    let max = rows
        .iter()
        .filter_map(FrequencyRow::max_difference)
        .reduce(f64::max);
    let v = frequencies_json(&rows);
    Ok(render(
        &v,
        ctx.format,
        &format!(
            "Critical frequencies (Eq 39, Fig 7) at ζ = {}, δ = {delta}, with the Hopf points on \
             the contour ζ_min(q, β) = ζ; max |ω_Hopf − ω_Eq39| = {}",
            a.zeta,
            max.map_or("—".to_string(), |m| format!("{m:.2e}"))
        ),
    ))
}
