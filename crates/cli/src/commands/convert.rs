//! `prv convert --config valve.toml`: dimensionless parameters (each explained in one line) and
//! reference scales.

use super::Context;
use crate::error::CliError;
use crate::output::{object, render, Format};
use prv_analysis::glossary::definitions;
use prv_analysis::verdict::statement::sig;
use serde_json::{json, Map, Value};
use std::fmt::Write;
use std::path::PathBuf;

/// Arguments of `prv convert`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Valve description (TOML, SI units; see examples/valve.toml). Default: the built-in valve.
    #[arg(long)]
    config: Option<PathBuf>,
}

/// Runs the command: `--delta`, if given, is applied to the valve (its set pressure).
pub fn run(ctx: &Context, a: Args) -> Result<String, CliError> {
    let valve = ctx.valve(a.config.as_deref())?;
    let d = valve.dimensionless()?;
    let s = valve.scales()?;
    let defs = definitions(&d);
    let meaning: Map<String, Value> = defs
        .iter()
        .map(|x| {
            (
                x.key.to_string(),
                json!(format!("{}: {}", x.name, x.meaning)),
            )
        })
        .collect();
    let v = object([
        (
            "dimensionless",
            json!({"zeta": d.zeta, "delta": d.delta, "beta": d.beta, "q": d.q, "tau": d.tau, "phi": d.phi}),
        ),
        ("meaning", Value::Object(meaning)),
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
    let title = format!("Dimensionless parameters and reference scales of {source}");
    if ctx.format != Format::Table {
        return Ok(render(&v, ctx.format, &title));
    }
    let mut out = format!("{title}\n");
    for x in &defs {
        let _ = writeln!(
            out,
            "  {} = {:<8} {}: {}",
            x.symbol,
            sig(x.value),
            x.name,
            x.meaning
        );
    }
    let rest = object([
        ("scales", v["scales"].clone()),
        ("valve", v["valve"].clone()),
    ]);
    out.push_str(&render(
        &rest,
        Format::Table,
        "Reference scales and set point",
    ));
    Ok(out)
}
