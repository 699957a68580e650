//! `prv stability --q Q --beta B --zeta Z`: linear stability by Eqs 17–20.

use super::Context;
use crate::error::CliError;
use crate::options;
use crate::output::{object, render};
use prv_model::ValvePoint;
use serde_json::json;

/// Arguments of `prv stability`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Dimensionless inlet flow rate q [-] (> 0).
    #[arg(long, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    q: f64,
    /// Dimensionless system stiffness β [-] (> 0).
    #[arg(long, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    beta: f64,
    /// Damping ratio ζ [-] (≥ 0).
    #[arg(long, value_parser = options::ZETA, allow_hyphen_values = true)]
    zeta: f64,
}

/// Runs the command.
pub fn run(ctx: &Context, a: Args) -> Result<String, CliError> {
    let delta = ctx.delta(None)?;
    let s = prv_model::closed_form::vessel_valve::linear_stability(&ValvePoint::from_vector([
        a.zeta, delta, a.beta, a.q,
    ])?)?;
    let eig: Vec<_> = s
        .eigenvalues
        .iter()
        .map(|l| json!({"re": l.re, "im": l.im}))
        .collect();
    let v = object([
        ("eigenvalues", json!(eig)),
        ("h2", json!(s.h2)),
        ("zeta_min", json!(s.zeta_min)),
        ("omega", json!(s.omega)),
        ("stable", json!(s.stable)),
    ]);
    let title = format!(
        "Linear stability of the equilibrium at q = {}, β = {}, ζ = {}, δ = {delta} (Eqs 17–20)",
        a.q, a.beta, a.zeta
    );
    if ctx.format == crate::output::Format::Table {
        return Ok(crate::table::commands::linear::stability_page(title, &v).render());
    }
    Ok(render(&v, ctx.format, &title))
}
