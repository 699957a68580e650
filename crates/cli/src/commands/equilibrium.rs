//! `prv equilibrium --q Q`: the open-valve equilibrium of Eq 15.

use super::Context;
use crate::error::CliError;
use crate::options;
use crate::output::{object, render};
use prv_model::ValvePoint;
use serde_json::json;

/// Arguments of `prv equilibrium`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Dimensionless inlet flow rate q = Q_in / Q_ref [-] (> 0).
    #[arg(long, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    q: f64,
}

/// Runs the command.
pub fn run(ctx: &Context, a: Args) -> Result<String, CliError> {
    let delta = ctx.delta(None)?;
    // the equilibrium (Eq 15) depends on q and δ only: ζ and β of the point are not used
    let point = ValvePoint::from_vector([0.0, delta, 1.0, a.q])?;
    let e = prv_model::closed_form::vessel_valve::equilibrium(&point)?;
    let v = object([
        ("y1", json!(e.y1)),
        ("y2", json!(e.y2)),
        ("y3", json!(e.y3)),
    ]);
    let title = format!("Equilibrium at q = {}, δ = {delta} (Eq 15)", a.q);
    if ctx.format == crate::output::Format::Table {
        return Ok(crate::table::commands::linear::equilibrium_page(title, &v).render());
    }
    Ok(render(&v, ctx.format, &title))
}
