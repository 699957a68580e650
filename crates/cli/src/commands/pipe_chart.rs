//! `prv pipe-chart --q Q --zeta Z --phi P`: the (τ, β) stability chart of the vessel–valve–pipe
//! DDAE (Fig 8): the number of unstable characteristic roots on a grid, with the closed-form
//! boundaries β_cr(τ; ω₁,₂) of Eq 56, as CSV, PNG and SVG.

use super::{ensure_dir, file, Context};
use crate::error::CliError;
use crate::output::{object, render};
use crate::plot::{CellColours, Curve, Heatmap};
use plotters::style::RGBColor;
use prv_analysis::pipe::{closed_form_boundaries, pipe_chart, PipeCase};
use prv_analysis::{Axis, Map2D};
use prv_continuation::delay_hopf::HopfOptions;
use prv_continuation::delay_roots::RootOptions;
use serde_json::json;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Arguments of `prv pipe-chart`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Dimensionless inlet flow rate q [-].
    #[arg(long)]
    q: f64,
    /// Damping ratio ζ [-].
    #[arg(long)]
    zeta: f64,
    /// Pipe parameter φ (Eq 38) [-].
    #[arg(long)]
    phi: f64,
    /// Delay axis A:B:N [-].
    #[arg(long, default_value = "0.02:2:80")]
    tau: String,
    /// Stiffness axis A:B:N [-].
    #[arg(long, default_value = "0.5:60:80")]
    beta: String,
    /// Chebyshev intervals of the spectral discretisation.
    #[arg(long, default_value_t = 24)]
    nodes: usize,
    /// Output folder.
    #[arg(long, default_value = "out")]
    out: PathBuf,
}

const PURPLE: RGBColor = RGBColor(150, 40, 170);
const YELLOW: RGBColor = RGBColor(230, 170, 0);

/// Runs the command.
pub fn run(ctx: &Context, a: Args) -> Result<String, CliError> {
    let delta = ctx.delta(None)?;
    let case = PipeCase {
        q: a.q,
        zeta: a.zeta,
        phi: a.phi,
        delta,
    };
    let tau = Axis::parse("--tau", &a.tau, false)?;
    let beta = Axis::parse("--beta", &a.beta, false)?;
    let opts = HopfOptions {
        roots: RootOptions {
            nodes: a.nodes,
            ..RootOptions::default()
        },
        ..HopfOptions::default()
    };
    let chart = pipe_chart(&case, &tau, &beta, &opts)?;
    let name = format!("pipe_chart_q_{}_zeta_{}_phi_{}", a.q, a.zeta, a.phi);
    ensure_dir(&a.out)?;
    let csv_path = file(&a.out, &name, "csv");
    let mut w = csv::Writer::from_path(&csv_path).map_err(|e| CliError::io(&csv_path, e))?;
    w.write_record(["tau", "beta", "unstable_roots", "stable"])
        .map_err(|e| CliError::io(&csv_path, e))?;
    let nt = chart.tau.len();
    let mut histogram: BTreeMap<String, usize> = BTreeMap::new();
    let mut values = Vec::with_capacity(chart.counts.len());
    for (j, b) in chart.beta.iter().enumerate() {
        for (i, t) in chart.tau.iter().enumerate() {
            let c = chart.counts[j * nt + i];
            let label = c.map_or("infinite".to_string(), |n| n.to_string());
            *histogram.entry(label.clone()).or_default() += 1;
            values.push(c.map_or(f64::INFINITY, |n| n as f64));
            w.write_record([
                format!("{t:.12e}"),
                format!("{b:.12e}"),
                label,
                (c == Some(0)).to_string(),
            ])
            .map_err(|e| CliError::io(&csv_path, e))?;
        }
    }
    w.flush().map_err(|e| CliError::io(&csv_path, e))?;
    let max_count = values
        .iter()
        .filter(|v| v.is_finite())
        .fold(0.0_f64, |m, v| m.max(*v));
    let map = Map2D {
        q: chart.tau.clone(),
        beta: chart.beta.clone(),
        values,
    };
    // closed-form boundaries on a fine τ grid, split where they leave the window or do not exist
    let fine = Axis::new("--tau", tau.min, tau.max, (8 * tau.n).max(400), false)?;
    let mut curves = Vec::new();
    for (k, (colour, label)) in [
        (PURPLE, "β_cr(τ; ω₁), Eq 56"),
        (YELLOW, "β_cr(τ; ω₂), Eq 56"),
    ]
    .into_iter()
    .enumerate()
    {
        let mut cur: Vec<(f64, f64)> = Vec::new();
        let mut first = true;
        for t in fine.values() {
            let b =
                closed_form_boundaries(&case, t)?[k].filter(|b| *b >= beta.min && *b <= beta.max);
            match b {
                Some(b) => cur.push((t, b)),
                None if !cur.is_empty() => {
                    curves.push(Curve {
                        label: if first {
                            label.to_string()
                        } else {
                            String::new()
                        },
                        points: std::mem::take(&mut cur),
                        color: colour,
                    });
                    first = false;
                }
                None => {}
            }
        }
        if !cur.is_empty() {
            curves.push(Curve {
                label: if first {
                    label.to_string()
                } else {
                    String::new()
                },
                points: cur,
                color: colour,
            });
        }
    }
    Heatmap {
        title: format!(
            "Unstable roots of the pipe DDAE, q = {}, ζ = {}, φ = {}, δ = {delta}",
            a.q, a.zeta, a.phi
        ),
        map: &map,
        log_beta: false,
        colours: CellColours::Continuous {
            label: "number of unstable roots".into(),
            min: 0.0,
            max: max_count + 1.0,
        },
        curves,
        marker: None,
        x_label: Some("dimensionless delay τ [-]".into()),
    }
    .save(&file(&a.out, &name, "png"), &file(&a.out, &name, "svg"))?;
    let v = object([
        ("chart", json!(name)),
        ("case", json!(case)),
        ("omegas", json!(chart.omegas)),
        ("grid", json!({"tau": tau, "beta": beta, "nodes": a.nodes})),
        ("unstable_root_counts", json!(histogram)),
        (
            "files",
            json!(["csv", "png", "svg"]
                .iter()
                .map(|e| file(&a.out, &name, e).display().to_string())
                .collect::<Vec<_>>()),
        ),
    ]);
    Ok(render(
        &v,
        ctx.format,
        "Pipe stability chart (Fig 8) written",
    ))
}
