//! `prv bistability`: the q ranges where two attractors coexist, assembled from continuation
//! (Hopf points, smooth-cycle collocation branches, the boundary crisis of the impacting
//! attractor located on the one-dimensional return map), with the mechanism of each end.

use super::Context;
use crate::error::CliError;
use crate::options;
use crate::output::{csv_rows, render, Format};
use prv_analysis::bistability::{bistability_watched, BistabilityOptions};
use prv_model::error::{require_non_negative, require_positive};
use prv_model::valve::point::ValveValues;
use prv_model::ValvePoint;
use serde_json::{json, Value};

/// Arguments of `prv bistability`.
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
    #[arg(long, default_value_t = BistabilityOptions::default().q_min, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    q_min: f64,
    /// Upper end of the flow-rate range [-].
    #[arg(long, default_value_t = BistabilityOptions::default().q_max, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    q_max: f64,
    /// Also continue the impacting periodic families from an emergency-opening run at this q
    /// (as `prv impact-cycles --q-start`) and include their stable physical parts [-].
    #[arg(long, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    impact_q_start: Option<f64>,
}

impl Args {
    /// Checks the options against each other (each option's own range is checked when it is parsed).
    fn validate(&self) -> Result<(), CliError> {
        options::order("--q-min", self.q_min, "--q-max", self.q_max)?;
        match self.impact_q_start {
            Some(q) => options::within(
                "--impact-q-start",
                q,
                "[--q-min, --q-max]",
                self.q_min,
                self.q_max,
            ),
            None => Ok(()),
        }
    }
}

/// Runs `prv bistability`: JSON is the whole report; table and CSV list the ranges.
pub fn run(ctx: &Context, a: Args) -> Result<String, CliError> {
    a.validate()?;
    let delta = ctx.delta(None)?;
    require_non_negative("zeta", a.zeta)?;
    require_positive("beta", a.beta)?;
    let o = BistabilityOptions {
        q_min: a.q_min,
        q_max: a.q_max,
        impacting_q_start: a.impact_q_start,
        ..Default::default()
    };
    // q runs over [q_min, q_max]: the point's q is not used
    let point = ValvePoint::new(ValveValues {
        zeta: a.zeta,
        delta,
        beta: a.beta,
        q: a.q_min,
    })?;
    let progress =
        super::StepProgress::start(&format!("bistability ζ = {}, β = {}", a.zeta, a.beta));
    let r = bistability_watched(&point, &o, &progress)?;
    progress.finish(false);
    let title = format!(
        "Bistable ranges from continuation at ζ = {}, β = {}, δ = {delta}, q in [{}, {}]",
        a.zeta, a.beta, a.q_min, a.q_max
    );
    if ctx.format == Format::Table {
        return Ok(crate::table::commands::bistability::page(title, &json!(r)).render());
    }
    let value = if ctx.format == Format::Json {
        json!(r)
    } else {
        Value::Array(
            r.ranges
                .iter()
                .map(|g| {
                    let who: Vec<String> = g
                        .attractors
                        .iter()
                        .map(|x| {
                            let k = serde_json::to_value(x.kind).unwrap_or_default();
                            let name = k.as_str().unwrap_or("?").to_string();
                            let name = match x.impacts {
                                Some(n) => format!("{name}({n} impacts)"),
                                None => name,
                            };
                            format!("{name} [{:.4}, {:.4}]", x.q_min, x.q_max)
                        })
                        .collect();
                    json!({
                        "q_min": g.q_min,
                        "q_max": g.q_max,
                        "lower": g.lower,
                        "upper": g.upper,
                        "attractors": who.join("; "),
                    })
                })
                .collect(),
        )
    };
    Ok(match ctx.format {
        Format::Csv => csv_rows(&value, &["attractors", "lower", "q_max", "q_min", "upper"]),
        _ => render(&value, ctx.format, &title),
    })
}
