//! `prv pipe-hopf --q Q --tau T --zeta Z --phi P [--stiffness S]`: the Hopf points in β of the
//! vessel–valve–pipe DDAE (Eqs 34–37), or of the artificial-stiffness DDE (Eqs 40–43), with
//! their first Lyapunov coefficients.

use super::Context;
use crate::error::CliError;
use crate::options;
use crate::output::render;
use prv_analysis::json::pipe_hopf_json;
use prv_analysis::pipe::{pipe_hopf_points, PipeCase};
use prv_analysis::Axis;
use prv_continuation::delay::hopf::HopfOptions;
use prv_continuation::delay::roots::RootOptions;

/// Arguments of `prv pipe-hopf`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Dimensionless inlet flow rate q [-].
    #[arg(long, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    q: f64,
    /// Dimensionless delay τ (to-and-fro travel time of the pipe) [-].
    #[arg(long, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    tau: f64,
    /// Damping ratio ζ [-].
    #[arg(long, value_parser = options::ZETA, allow_hyphen_values = true)]
    zeta: f64,
    /// Pipe parameter φ (Eq 38) [-].
    #[arg(long, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    phi: f64,
    /// Artificial stiffness S: use the DDE of Eqs 40–43 instead of the DDAE.
    #[arg(long, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    stiffness: Option<f64>,
    /// Scanned β range A:B:N (logarithmic spacing) [-].
    #[arg(long, default_value = "0.2:300:60", value_parser = options::AxisText(options::POSITIVE), allow_hyphen_values = true)]
    beta: String,
    /// Chebyshev intervals of the spectral discretisation.
    #[arg(long, default_value_t = prv_analysis::pipe::PIPE_SPECTRUM_NODES, value_parser = options::NODES, allow_hyphen_values = true)]
    nodes: usize,
    /// A full spectrum every N grid points, the tracked roots carried by Newton in between (the
    /// unstable-root count is checked at each spectrum and a mismatch redoes the stretch with a
    /// spectrum at every point); 1: a spectrum at every grid point.
    #[arg(long, default_value_t = HopfOptions::default().spectrum_every, value_parser = options::SPECTRUM_EVERY, allow_hyphen_values = true)]
    spectrum_every: usize,
}

/// Runs the command.
pub fn run(ctx: &Context, a: Args) -> Result<String, CliError> {
    let delta = ctx.delta(None)?;
    let case = PipeCase {
        q: a.q,
        zeta: a.zeta,
        phi: a.phi,
        delta,
    };
    let grid = Axis::parse("--beta", &a.beta, true)?.values();
    let opts = HopfOptions {
        roots: RootOptions {
            nodes: a.nodes,
            ..RootOptions::default()
        },
        spectrum_every: a.spectrum_every,
        ..HopfOptions::default()
    };
    let points = pipe_hopf_points(&case, a.tau, a.stiffness, &grid, &opts)?;
    let list = pipe_hopf_json(&points);
    let model = match a.stiffness {
        Some(s) => format!("artificial-stiffness DDE (Eqs 40–43), S = {s}"),
        None => "DDAE (Eqs 34–37)".to_string(),
    };
    let at = format!(
        "the {model} at q = {}, τ = {}, ζ = {}, φ = {}, δ = {delta}",
        a.q, a.tau, a.zeta, a.phi
    );
    if ctx.format == crate::output::Format::Table {
        return Ok(crate::table::commands::pipe::pipe_hopf_page(
            format!("Hopf points in β of {at}"),
            format!("no Hopf point in β of {at}"),
            list.as_array().map_or(&[], Vec::as_slice),
        )
        .render());
    }
    Ok(render(
        &list,
        ctx.format,
        &format!("Hopf points in β of {at} (l1 for a unit lift component; < 0 supercritical)"),
    ))
}
