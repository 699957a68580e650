//! `prv hopf`, `prv bautin`, `prv bautin-line`: Hopf points, their type and the Bautin points
//! of the vessel–valve system (Section 4.2, Fig 4).

use super::{ensure_dir, file, Context};
use crate::error::CliError;
use crate::options;
use crate::output::{csv_rows, render, Format};
use crate::plot::{Diagram, Series, Style};
use crate::table::commands::hopf::{bautin_line_page, bautin_page, hopf_page};
use plotters::style::RGBColor;
use prv_analysis::axis::parse_window;
use prv_analysis::hopf_continuation::{bautin_line, bautin_points, contour_start, hopf_points};
use prv_model::error::{require_non_negative, require_positive};
use prv_model::valve::point::ValveValues;
use prv_model::ValvePoint;
use serde_json::json;
use std::path::PathBuf;

/// The CSV columns of `prv hopf` (the keys of a Hopf point, in the JSON's order).
const HOPF_COLUMNS: &[&str] = &["amplitude_coefficient", "kind", "l1", "omega", "q"];
/// The CSV columns of `prv bautin`.
const BAUTIN_COLUMNS: &[&str] = &["beta", "l2", "omega", "q"];
/// The CSV columns of `prv bautin-line`.
const BAUTIN_LINE_COLUMNS: &[&str] = &["beta", "l2", "omega", "q", "zeta"];

/// Arguments of `prv hopf`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct HopfArgs {
    /// Damping ratio ζ [-].
    #[arg(long, value_parser = options::ZETA, allow_hyphen_values = true)]
    zeta: f64,
    /// System stiffness β [-].
    #[arg(long, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    beta: f64,
    /// Lower end of the flow-rate range searched [-].
    #[arg(long, default_value_t = 0.1, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    q_min: f64,
    /// Upper end of the flow-rate range searched [-].
    #[arg(long, default_value_t = 20.0, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    q_max: f64,
}

impl HopfArgs {
    /// Checks the options against each other (each option's own range is checked when it is parsed).
    fn validate(&self) -> Result<(), CliError> {
        options::order("--q-min", self.q_min, "--q-max", self.q_max)
    }
}

/// Arguments of `prv bautin`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct BautinArgs {
    /// Damping ratio ζ of the contour ζ_min(q, β) = ζ [-].
    #[arg(long, value_parser = options::ZETA, allow_hyphen_values = true)]
    zeta: f64,
    /// Flow-rate window [-], A:B.
    #[arg(long, default_value = "0.1:300", value_parser = options::WindowText(options::POSITIVE), allow_hyphen_values = true)]
    q_window: String,
    /// Stiffness window [-], A:B.
    #[arg(long, default_value = "0.001:500", value_parser = options::WindowText(options::POSITIVE), allow_hyphen_values = true)]
    beta_window: String,
}

/// Arguments of `prv bautin-line`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct BautinLineArgs {
    /// Lower end of the damping range [-].
    #[arg(long, value_parser = options::ZETA, allow_hyphen_values = true)]
    zeta_min: f64,
    /// Upper end of the damping range [-].
    #[arg(long, value_parser = options::ZETA, allow_hyphen_values = true)]
    zeta_max: f64,
    /// Flow-rate window [-], A:B.
    #[arg(long, default_value = "0.1:300", value_parser = options::WindowText(options::POSITIVE), allow_hyphen_values = true)]
    q_window: String,
    /// Stiffness window [-], A:B.
    #[arg(long, default_value = "0.001:500", value_parser = options::WindowText(options::POSITIVE), allow_hyphen_values = true)]
    beta_window: String,
    /// Output folder for bautin_line.{csv,png,svg}.
    #[arg(long, default_value = "out")]
    out: PathBuf,
}

impl BautinLineArgs {
    /// Checks the options against each other (each option's own range is checked when it is parsed).
    fn validate(&self) -> Result<(), CliError> {
        options::order("--zeta-min", self.zeta_min, "--zeta-max", self.zeta_max)
    }
}

/// Runs `prv hopf`.
pub fn run_hopf(ctx: &Context, a: HopfArgs) -> Result<String, CliError> {
    a.validate()?;
    let delta = ctx.delta(None)?;
    require_non_negative("zeta", a.zeta)?;
    require_positive("beta", a.beta)?;
    require_positive("q-min", a.q_min)?;
    if a.q_max.is_nan() || a.q_max <= a.q_min {
        return Err(prv_model::ModelError::InvalidParameter {
            name: "q-max".into(),
            value: a.q_max,
            requirement: format!("must exceed q-min = {}", a.q_min),
        }
        .into());
    }
    // q runs over [q_min, q_max]: the point's q is not used
    let point = ValvePoint::new(ValveValues {
        zeta: a.zeta,
        delta,
        beta: a.beta,
        q: a.q_min,
    })?;
    let points = hopf_points(&point, (a.q_min, a.q_max))?;
    let value = json!(points);
    let at = format!("ζ = {}, β = {}, δ = {delta}", a.zeta, a.beta);
    Ok(match ctx.format {
        Format::Table => hopf_page(
            format!("Hopf points in q ∈ [{}, {}] at {at}", a.q_min, a.q_max),
            format!("no Hopf point for q in [{}, {}] at {at}", a.q_min, a.q_max),
            value.as_array().map_or(&[], Vec::as_slice),
        )
        .render(),
        Format::Csv => csv_rows(&value, HOPF_COLUMNS),
        Format::Json => render(&value, ctx.format, ""),
    })
}

/// Runs `prv bautin`.
pub fn run_bautin(ctx: &Context, a: BautinArgs) -> Result<String, CliError> {
    let delta = ctx.delta(None)?;
    require_positive("zeta", a.zeta)?;
    let qw = parse_window("--q-window", &a.q_window)?;
    let bw = parse_window("--beta-window", &a.beta_window)?;
    let start = contour_start(a.zeta, delta, qw)?;
    // the contour starts at q = start; β is its unknown (the point's β is not used)
    let point = ValvePoint::from_vector([a.zeta, delta, 1.0, start])?;
    let points = bautin_points(&point, qw, bw)?;
    let value = json!(points);
    let on = format!("on the contour ζ_min(q, β) = {}, δ = {delta}", a.zeta);
    Ok(match ctx.format {
        Format::Table => bautin_page(
            format!("Bautin (generalised Hopf) points {on}"),
            format!(
                "no Bautin point {on} for q in [{}, {}], β in [{}, {}]",
                qw.0, qw.1, bw.0, bw.1
            ),
            value.as_array().map_or(&[], Vec::as_slice),
        )
        .render(),
        Format::Csv => csv_rows(&value, BAUTIN_COLUMNS),
        Format::Json => render(&value, ctx.format, ""),
    })
}

/// Runs `prv bautin-line`.
pub fn run_bautin_line(ctx: &Context, a: BautinLineArgs) -> Result<String, CliError> {
    a.validate()?;
    let delta = ctx.delta(None)?;
    require_positive("zeta-min", a.zeta_min)?;
    if a.zeta_max.is_nan() || a.zeta_max <= a.zeta_min {
        return Err(prv_model::ModelError::InvalidParameter {
            name: "zeta-max".into(),
            value: a.zeta_max,
            requirement: format!("must exceed zeta-min = {}", a.zeta_min),
        }
        .into());
    }
    let qw = parse_window("--q-window", &a.q_window)?;
    let bw = parse_window("--beta-window", &a.beta_window)?;
    // Seed on the paper's contour ζ = 0.39 when it is in range, else mid-range.
    let seed = if (a.zeta_min..=a.zeta_max).contains(&0.39) {
        0.39
    } else {
        0.5 * (a.zeta_min + a.zeta_max)
    };
    let line = bautin_line((a.zeta_min, a.zeta_max), seed, delta, qw, bw)?;
    ensure_dir(&a.out)?;
    let csv_path = file(&a.out, "bautin_line", "csv");
    let mut w = csv::Writer::from_path(&csv_path).map_err(|e| CliError::io(&csv_path, e))?;
    w.write_record(["zeta", "q", "beta", "omega", "l2"])
        .map_err(|e| CliError::io(&csv_path, e))?;
    for r in &line {
        w.write_record([r.zeta, r.q, r.beta, r.omega, r.l2].map(|v| format!("{v:.12e}")))
            .map_err(|e| CliError::io(&csv_path, e))?;
    }
    w.flush().map_err(|e| CliError::io(&csv_path, e))?;
    let points: Vec<(f64, f64)> = line.iter().map(|r| (r.q, r.beta)).collect();
    let (png, svg) = (
        file(&a.out, "bautin_line", "png"),
        file(&a.out, "bautin_line", "svg"),
    );
    let colour = RGBColor(120, 0, 160);
    Diagram {
        title: format!(
            "Bautin line (l1 = 0) for ζ ∈ [{}, {}], δ = {delta}",
            a.zeta_min, a.zeta_max
        ),
        x_desc: "dimensionless flow rate q [-]".into(),
        y_desc: "dimensionless stiffness β [-]".into(),
        series: vec![
            Series {
                label: "Bautin points (q, β); ζ = ζ_min(q, β) along the line".into(),
                points: points.clone(),
                color: colour,
                style: Style::Line,
            },
            Series {
                label: String::new(),
                points,
                color: colour,
                style: Style::Dots,
            },
        ],
        bands: Vec::new(),
        y_range: None,
    }
    .save(&png, &svg)?;
    let value = json!(line);
    let range = format!("ζ ∈ [{}, {}], δ = {delta}", a.zeta_min, a.zeta_max);
    Ok(match ctx.format {
        Format::Table => bautin_line_page(
            format!("Bautin line (l1 = 0) for {range}"),
            format!("no Bautin line for {range}"),
            value.as_array().map_or(&[], Vec::as_slice),
            &[csv_path, png, svg],
        )
        .render(),
        Format::Csv => csv_rows(&value, BAUTIN_LINE_COLUMNS),
        Format::Json => render(&value, ctx.format, ""),
    })
}
