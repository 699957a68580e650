//! `prv convert --config valve.toml`: dimensionless parameters and reference scales.

use super::{load_valve, Context};
use crate::error::CliError;
use crate::output::{object, render};
use serde_json::json;
use std::path::PathBuf;

/// Arguments of `prv convert`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Valve description (TOML, SI units; see examples/valve.toml). Default: the built-in valve.
    #[arg(long)]
    config: Option<PathBuf>,
}

/// Runs the command.
pub fn run(ctx: &Context, a: Args) -> Result<String, CliError> {
    let valve = load_valve(a.config.as_deref())?;
    let d = valve.dimensionless()?;
    let s = valve.scales()?;
    let v = object([
        (
            "dimensionless",
            json!({"zeta": d.zeta, "delta": d.delta, "beta": d.beta, "q": d.q, "tau": d.tau, "phi": d.phi}),
        ),
        (
            "scales",
            json!({
                "omega_n_rad_per_s": s.omega_n,
                "natural_frequency_hz": s.frequency_hz(1.0),
                "z_ref_m": s.z_ref,
                "v_ref_m_per_s": s.v_ref,
                "p_ref_pa": s.p_ref,
                "q_ref_m3_per_s": s.q_ref,
            }),
        ),
        (
            "valve",
            json!({
                "set_pressure_pa": valve.set_pressure(),
                "precompression_m": valve.precompression(),
                "restitution": valve.restitution,
            }),
        ),
    ]);
    let source = a
        .config
        .as_ref()
        .map_or("the built-in valve".to_string(), |p| {
            p.display().to_string()
        });
    Ok(render(
        &v,
        ctx.format,
        &format!("Dimensionless parameters and reference scales of {source}"),
    ))
}
