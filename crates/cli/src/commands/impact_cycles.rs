//! `prv impact-cycles`: branches of impacting (chatter) periodic orbits of the vessel–valve
//! model by continuation of the hybrid BVP, with folds, period doublings, grazing and the
//! bistable ranges where they coexist with the stable equilibrium.

use super::run_args::deadline;
use super::{Context, StepProgress};
use crate::error::CliError;
use crate::options;
use crate::output::{render, Format};
use prv_analysis::impacting::{impacting_orbits_watched, ImpactingOptions};
use prv_model::error::{require_non_negative, require_positive};
use prv_model::valve::point::ValveValues;
use prv_model::SeatContact;
use prv_model::ValvePoint;
use serde_json::json;

/// Arguments of `prv impact-cycles`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Damping ratio ζ [-].
    #[arg(long, value_parser = options::ZETA, allow_hyphen_values = true)]
    zeta: f64,
    /// System stiffness β [-].
    #[arg(long, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    beta: f64,
    /// Lower end of the flow-rate range [-].
    #[arg(long, default_value_t = ImpactingOptions::default().q_range.0, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    q_min: f64,
    /// Upper end of the flow-rate range [-].
    #[arg(long, default_value_t = ImpactingOptions::default().q_range.1, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    q_max: f64,
    /// Flow rate where the starting orbit is simulated from the emergency opening; where it does
    /// not settle on a periodic impacting orbit, q ∓ 0.5, q ∓ 1, … (inside the range) are tried [-].
    #[arg(long, default_value_t = ImpactingOptions::default().q_start, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    q_start: f64,
    /// Stiffness where the starting orbit is simulated, if the emergency opening at --beta does
    /// not settle on a period-1 orbit; the orbit is then continued in β to --beta [-].
    #[arg(long, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    beta_start: Option<f64>,
    /// Rounds of period-doubling branch switching.
    #[arg(long, default_value_t = 1, value_parser = options::DOUBLINGS, allow_hyphen_values = true)]
    doublings: usize,
    /// Coefficient of restitution e of the seat, in [0, 1] (0: a plastic seat, every impact
    /// that the pressure pushes closed sticks).
    #[arg(long, default_value_t = SeatContact::default().restitution, value_parser = options::FRACTION, allow_hyphen_values = true)]
    restitution: f64,
    /// Rebound velocity e·|y2⁻| at or below which the disc sticks to the seat (a chatter then
    /// ends on the seat after finitely many impacts) [-].
    #[arg(long, default_value_t = SeatContact::default().stick_velocity, value_parser = options::NON_NEGATIVE, allow_hyphen_values = true)]
    stick_velocity: f64,
    /// Largest number of events (impacts and re-openings) per period of the settled starting
    /// orbit (an orbit with a seated phase has at least two).
    #[arg(long, default_value_t = ImpactingOptions::default().max_events, value_parser = options::EVENTS, allow_hyphen_values = true)]
    max_events: usize,
    /// Stop the continuations at the first step after this many seconds (no further branch
    /// starts) and report the families so far (the JSON then has `"termination":
    /// "max_seconds"`).
    #[arg(long, value_parser = options::SECONDS, allow_hyphen_values = true)]
    max_seconds: Option<f64>,
}

impl Args {
    /// Checks the options against each other (each option's own range is checked when it is parsed).
    fn validate(&self) -> Result<(), CliError> {
        options::order("--q-min", self.q_min, "--q-max", self.q_max)?;
        options::within(
            "--q-start",
            self.q_start,
            "[--q-min, --q-max]",
            self.q_min,
            self.q_max,
        )
    }
}

/// Runs `prv impact-cycles`.
pub fn run(ctx: &Context, a: Args) -> Result<String, CliError> {
    a.validate()?;
    let delta = ctx.delta(None)?;
    require_non_negative("zeta", a.zeta)?;
    require_positive("beta", a.beta)?;
    if let Some(b) = a.beta_start {
        require_positive("beta-start", b)?;
    }
    let seat = SeatContact {
        restitution: a.restitution,
        stick_velocity: a.stick_velocity,
    };
    seat.validate()?;
    require_positive("max-events", a.max_events as f64)?;
    let o = ImpactingOptions {
        seat,
        max_events: a.max_events,
        q_start: a.q_start,
        q_range: (a.q_min, a.q_max),
        beta_start: a.beta_start,
        doublings: a.doublings,
        max_seconds: a.max_seconds,
        ..Default::default()
    };
    deadline(a.max_seconds)?;
    // q starts at q_start: the point's q is not used
    let point = ValvePoint::new(ValveValues {
        zeta: a.zeta,
        delta,
        beta: a.beta,
        q: a.q_start,
    })?;
    let progress = StepProgress::start(&format!("impact cycles ζ = {}, β = {}", a.zeta, a.beta));
    let r = impacting_orbits_watched(&point, &o, &progress)?;
    progress.finish(r.termination.is_some());
    if let (Some(why), Format::Table) = (&r.no_orbit, ctx.format) {
        return Ok(format!("{why}\n"));
    }
    if ctx.format == Format::Table {
        return Ok(crate::table::commands::impact_cycles::page(
            format!(
                "Impacting periodic orbits continued in q ∈ [{}, {}] at ζ = {}, β = {}, δ = {delta}, restitution {}, stick velocity {}",
                a.q_min, a.q_max, a.zeta, a.beta, a.restitution, a.stick_velocity
            ),
            &json!(r),
        )
        .render());
    }
    Ok(render(
        &json!(r),
        ctx.format,
        &format!(
            "Impacting periodic orbits at ζ = {}, β = {}, δ = {delta}, e = {}, stick velocity {}, q ∈ [{}, {}] (families by impacts per period; bistable = stable equilibrium and a stable physical impacting orbit)",
            a.zeta, a.beta, a.restitution, a.stick_velocity, a.q_min, a.q_max
        ),
    ))
}
