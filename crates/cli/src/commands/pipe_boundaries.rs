//! `prv pipe-boundaries --zeta Z --phi P [--tau 0,0.1,0.25,0.5] [--q A:B:N --beta A:B:N]`: the
//! linear stability boundaries of the vessel–valve–pipe DDAE in the (q, β) plane for several
//! delays τ (Fig 9): β_cr(τ; ω₁,₂) of Eq 56 at the frequencies of Eq 39, each point checked
//! against the Hopf point located from the computed characteristic roots, with the unstable-root
//! counts on either side; CSV, PNG and SVG.

use super::{ensure_dir, file, Context};
use crate::error::CliError;
use crate::options;
use crate::output::{object, render, Format};
use crate::plot::{Diagram, Series, Style};
use plotters::style::RGBColor;
use prv_analysis::axis::parse_list;
use prv_analysis::pipe_boundaries::{pipe_boundaries_in_q_watched, QBetaBoundaries};
use prv_analysis::Axis;
use prv_continuation::delay::hopf::HopfOptions;
use prv_continuation::delay::roots::RootOptions;
use prv_model::valve::point::PipeValues;
use prv_model::{PipePoint, ValvePoint};
use serde_json::{json, Value};
use std::path::Path;

/// Arguments of `prv pipe-boundaries`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Damping ratio ζ [-].
    #[arg(long, value_parser = options::ZETA, allow_hyphen_values = true)]
    zeta: f64,
    /// Pipe parameter φ (Eq 38) [-].
    #[arg(long, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    phi: f64,
    /// Delays τ, comma-separated (τ = 0: the vessel–valve system) [-].
    #[arg(long, default_value = "0,0.1,0.25,0.5", value_parser = options::ListText(options::DELAY_OR_NONE), allow_hyphen_values = true)]
    tau: String,
    /// Flow-rate axis A:B:N [-].
    #[arg(long, default_value = "1:10:19", value_parser = options::AxisText(options::POSITIVE), allow_hyphen_values = true)]
    q: String,
    /// Stiffness window and root-tracking grid A:B:N (logarithmic spacing) [-].
    #[arg(long, default_value = "0.2:100:60", value_parser = options::AxisText(options::POSITIVE), allow_hyphen_values = true)]
    beta: String,
    /// Chebyshev intervals of the spectral discretisation.
    #[arg(long, default_value_t = prv_analysis::pipe::PIPE_SPECTRUM_NODES, value_parser = options::NODES, allow_hyphen_values = true)]
    nodes: usize,
    /// Output folder.
    #[arg(long, default_value = "out")]
    out: std::path::PathBuf,
}

const PALETTE: [RGBColor; 6] = [
    RGBColor(0, 0, 0),
    RGBColor(30, 100, 200),
    RGBColor(200, 60, 40),
    RGBColor(40, 150, 70),
    RGBColor(150, 40, 170),
    RGBColor(230, 140, 0),
];

fn opt<T: ToString>(v: Option<T>) -> String {
    v.map_or(String::new(), |x| x.to_string())
}

/// Runs the command.
pub fn run(ctx: &Context, a: Args) -> Result<String, CliError> {
    let delta = ctx.delta(None)?;
    let taus = parse_list("--tau", &a.tau)?;
    let q = Axis::parse("--q", &a.q, false)?;
    let beta = Axis::parse("--beta", &a.beta, true)?;
    let opts = HopfOptions {
        roots: RootOptions {
            nodes: a.nodes,
            ..RootOptions::default()
        },
        ..HopfOptions::default()
    };
    // q, β and τ run over the grid and the delays: the point's are not used
    let pipe = PipeValues {
        tau: taus.first().copied().unwrap_or(0.0),
        phi: a.phi,
        stiffness: None,
    };
    let point = PipePoint::new(
        ValvePoint::from_vector([a.zeta, delta, beta.min, q.min])?,
        pipe,
    )?;
    let r = {
        // a bad point fails inside the run: no start line before its one-line error
        let bar = super::Bar::terminal_only("pipe stability boundaries");
        pipe_boundaries_in_q_watched(&point, &taus, &q, &beta, &opts, &bar)?
    };
    CliError::unless_some_succeeded(
        "pipe stability boundaries",
        taus.len() * q.n,
        r.failures.len(),
        || {
            r.failures
                .first()
                .map(|f| format!("at τ = {}, q = {}: {}", f.tau, f.q, f.error))
        },
    )?;
    let name = format!("pipe_boundaries_zeta_{}_phi_{}", a.zeta, a.phi);
    ensure_dir(&a.out)?;
    let csv_path = file(&a.out, &name, "csv");
    write_points(&csv_path, &r)?;
    let regions_path = file(&a.out, &format!("{name}_regions"), "csv");
    write_regions(&regions_path, &r)?;
    let mut series = Vec::new();
    for (k, d) in r.delays.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        for (branch, style, om) in [(1, Style::Line, "ω₁"), (2, Style::Dashed, "ω₂")] {
            for (j, piece) in d.curve(branch, &r.q).into_iter().enumerate() {
                series.push(Series {
                    label: if j == 0 {
                        format!("τ = {}, β_cr(τ; {om})", d.tau)
                    } else {
                        String::new()
                    },
                    points: piece,
                    color: colour,
                    style,
                });
            }
        }
    }
    series.push(Series {
        label: "Hopf points from the roots".into(),
        points: r
            .delays
            .iter()
            .flat_map(|d| d.points.iter())
            .filter_map(|p| p.beta_from_roots.map(|b| (p.q, b)))
            .collect(),
        color: RGBColor(90, 90, 90),
        style: Style::Dots,
    });
    Diagram {
        title: format!(
            "Stability boundaries of the pipe DDAE (Eq 56), ζ = {}, φ = {}, δ = {delta}",
            a.zeta, a.phi
        ),
        x_desc: "dimensionless flow rate q [-]".into(),
        y_desc: "dimensionless stiffness β [-]".into(),
        series,
        bands: Vec::new(),
        y_range: None,
    }
    .save(&file(&a.out, &name, "png"), &file(&a.out, &name, "svg"))?;
    let summary = delay_summary(&r);
    let files: Vec<String> = [
        csv_path.clone(),
        regions_path.clone(),
        file(&a.out, &name, "png"),
        file(&a.out, &name, "svg"),
    ]
    .iter()
    .map(|p| p.display().to_string())
    .collect();
    let title = format!(
        "Pipe DDAE stability boundaries in (q, β) (Fig 9), ζ = {}, φ = {}, δ = {delta}; max |β_roots − β_Eq56|/β = {}; files: {}",
        a.zeta,
        a.phi,
        opt(r.max_relative_difference.map(|v| format!("{v:.2e}"))),
        files.join(", ")
    );
    let v = match ctx.format {
        Format::Json | Format::Table => object([
            ("chart", json!(name)),
            (
                "parameters",
                json!({"zeta": a.zeta, "phi": a.phi, "delta": delta}),
            ),
            ("grid", json!({"q": q, "beta": beta, "nodes": a.nodes})),
            ("delays", json!(summary)),
            (
                "points",
                json!(r
                    .delays
                    .iter()
                    .flat_map(|d| d.points.iter())
                    .collect::<Vec<_>>()),
            ),
            ("max_relative_difference", json!(r.max_relative_difference)),
            ("unmatched", json!(r.unmatched)),
            ("failures", json!(r.failures)),
            ("files", json!(files)),
        ]),
        Format::Csv => json!(summary),
    };
    if ctx.format == Format::Table {
        return Ok(crate::table::commands::maps::pipe_boundaries_page(
            format!(
                "Pipe DDAE stability boundaries in (q, β) (Fig 9), ζ = {}, φ = {}, δ = {delta}",
                a.zeta, a.phi
            ),
            &v,
        )
        .render());
    }
    Ok(render(&v, ctx.format, &title))
}

/// Per delay: the boundary points on each branch, how many were located from the roots, the
/// largest relative difference and the most unstable roots of a region.
fn delay_summary(r: &QBetaBoundaries) -> Vec<Value> {
    r
        .delays
        .iter()
        .map(|d| {
            let max = d
                .points
                .iter()
                .filter_map(|p| p.relative_difference)
                .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))));
            let count = |b: usize| d.points.iter().filter(|p| p.branch == b).count();
            json!({
                "tau": d.tau,
                "points_omega1": count(1),
                "points_omega2": count(2),
                "located_from_roots": d.points.iter().filter(|p| p.beta_from_roots.is_some()).count(),
                "max_relative_difference": max,
                "max_unstable_roots": d.regions.iter().filter_map(|c| c.unstable_count).max(),
            })
        })
        .collect()
}

/// An unstable-root count; `None` is an unstable neutral chain.
fn count(c: Option<usize>) -> String {
    c.map_or("infinite".to_string(), |n| n.to_string())
}

pub(crate) fn write_points(path: &Path, r: &QBetaBoundaries) -> Result<(), CliError> {
    let io = |e: csv::Error| CliError::io(path, e);
    let mut w = csv::Writer::from_path(path).map_err(io)?;
    w.write_record([
        "tau",
        "q",
        "branch",
        "omega",
        "beta_eq56",
        "beta_from_roots",
        "relative_difference",
        "crossing_speed",
        "unstable_below",
        "unstable_above",
    ])
    .map_err(io)?;
    for p in r.delays.iter().flat_map(|d| d.points.iter()) {
        w.write_record([
            p.tau.to_string(),
            format!("{:.12e}", p.q),
            p.branch.to_string(),
            format!("{:.12e}", p.omega),
            format!("{:.12e}", p.beta),
            opt(p.beta_from_roots.map(|b| format!("{b:.12e}"))),
            opt(p.relative_difference.map(|b| format!("{b:.3e}"))),
            opt(p.crossing_speed.map(|b| format!("{b:.6e}"))),
            count(p.count_below),
            count(p.count_above),
        ])
        .map_err(io)?;
    }
    w.flush().map_err(|e| CliError::io(path, e))
}

pub(crate) fn write_regions(path: &Path, r: &QBetaBoundaries) -> Result<(), CliError> {
    let io = |e: csv::Error| CliError::io(path, e);
    let mut w = csv::Writer::from_path(path).map_err(io)?;
    w.write_record([
        "tau",
        "q",
        "beta_min",
        "beta_max",
        "probe",
        "unstable_roots",
    ])
    .map_err(io)?;
    for c in r.delays.iter().flat_map(|d| d.regions.iter()) {
        w.write_record([
            c.tau.to_string(),
            format!("{:.12e}", c.q),
            format!("{:.12e}", c.beta_min),
            format!("{:.12e}", c.beta_max),
            format!("{:.12e}", c.probe),
            count(c.unstable_count),
        ])
        .map_err(io)?;
    }
    w.flush().map_err(|e| CliError::io(path, e))
}
