//! `prv cycles --zeta Z --beta B`: the limit-cycle branch born at the Hopf point, by collocation
//! (smooth cycles, impacts ignored), with Floquet multipliers, folds and grazing (Figs 5–6).

use super::run_args::deadline;
use super::{ensure_dir, file, Context, StepProgress};
use crate::error::CliError;
use crate::options;
use crate::output::{render, Format};
use crate::plot::{branch_series, BranchPoint, Diagram, Series, Style, BRANCH_COLOURS};
use plotters::style::RGBColor;
use prv_analysis::cycles::{valve_cycles, valve_cycles_watched, CyclesOptions, CyclesReport};
use prv_analysis::{CycleSeries, CycleSeriesPoint};
use prv_model::closed_form::vessel_valve::{equilibrium_lift, linear_stability};
use prv_model::ValvePoint;
use serde_json::json;
use std::path::PathBuf;

/// Arguments of `prv cycles`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Damping ratio ζ [-].
    #[arg(long, value_parser = options::ZETA, allow_hyphen_values = true)]
    zeta: f64,
    /// System stiffness β [-].
    #[arg(long, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    beta: f64,
    /// Lower end of the flow-rate range (equilibria are continued from here) [-].
    #[arg(long, default_value_t = CyclesOptions::default().q_min, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    q_min: f64,
    /// Upper end of the flow-rate range [-].
    #[arg(long, default_value_t = CyclesOptions::default().q_max, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    q_max: f64,
    /// Collocation intervals NTST.
    #[arg(long, default_value_t = CyclesOptions::default().ntst, value_parser = options::MESH_INTERVALS, allow_hyphen_values = true)]
    ntst: usize,
    /// Collocation points per interval NCOL (2 to 7).
    #[arg(long, default_value_t = CyclesOptions::default().ncol, value_parser = options::COLLOCATION_POINTS, allow_hyphen_values = true)]
    ncol: usize,
    /// Output folder for cycles_zeta_Z_beta_B.{json,png,svg}.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Stop the cycle branch at the first step after this many seconds and report the branch so
    /// far (the JSON then has `"termination": "max_seconds"`).
    #[arg(long, value_parser = options::SECONDS, allow_hyphen_values = true)]
    max_seconds: Option<f64>,
    /// Measure the pseudo-arclength in AUTO's norm, the quadrature of ∫|Δx|² dt over the
    /// representation points (default); `--integral-arclength=false`: the mean of |Δx|² over
    /// them.
    #[arg(long, default_value_t = CyclesOptions::default().integral_arclength, num_args = 0..=1, require_equals = true, default_missing_value = "true", action = clap::ArgAction::Set)]
    integral_arclength: bool,
    /// Locate the grazing point again on the mesh equidistributed for its own orbit, started at
    /// its minimum (default); `--relocate-grazing=false`: where the branch crossed it.
    #[arg(long, default_value_t = CyclesOptions::default().relocate_grazing, num_args = 0..=1, require_equals = true, default_missing_value = "true", action = clap::ArgAction::Set)]
    relocate_grazing: bool,
}

impl Args {
    /// Checks the options against each other (each option's own range is checked when it is parsed).
    fn validate(&self) -> Result<(), CliError> {
        options::order("--q-min", self.q_min, "--q-max", self.q_max)
    }
}

/// The smooth-cycle branch of a valve in the shape the bifurcation diagrams draw.
pub fn cycle_branch(r: &CyclesReport) -> CycleSeries {
    CycleSeries {
        label: "cycles by collocation".into(),
        points: r
            .points
            .iter()
            .map(|p| CycleSeriesPoint {
                q: p.q,
                y1_min: p.y1_min,
                y1_max: p.y1_max,
                stable: p.stable,
            })
            .collect(),
    }
}

/// The cycle branch of the valve at (ζ, β, δ) over [q_min, q_max] with the default
/// discretisation, for overlays.
pub fn default_branch(
    zeta: f64,
    beta: f64,
    delta: f64,
    q_min: f64,
    q_max: f64,
) -> Result<CycleSeries, CliError> {
    let o = CyclesOptions {
        zeta,
        beta,
        delta,
        q_min,
        q_max,
        ..CyclesOptions::default()
    };
    Ok(cycle_branch(&valve_cycles(&o)?))
}

fn diagram(r: &CyclesReport, o: &CyclesOptions) -> Diagram {
    let mut series = Vec::new();
    // the equilibrium (Eq 15), solid where stable
    let n = 200;
    let eq: Vec<(f64, f64, bool)> = (0..=n)
        .filter_map(|k| {
            let q = o.q_min + (o.q_max - o.q_min) * k as f64 / n as f64;
            let point = ValvePoint::from_vector([o.zeta, o.delta, o.beta, q]).ok()?;
            let y = equilibrium_lift(&point);
            let st = linear_stability(&point).ok()?.stable;
            Some((q, y, st))
        })
        .collect();
    for stable in [true, false] {
        let mut first = true;
        let mut run: Vec<(f64, f64)> = Vec::new();
        let flush = |run: &mut Vec<(f64, f64)>, series: &mut Vec<Series>, first: &mut bool| {
            if run.len() > 1 {
                series.push(Series {
                    label: if *first {
                        format!(
                            "equilibrium ({})",
                            if stable { "stable" } else { "unstable" }
                        )
                    } else {
                        String::new()
                    },
                    points: std::mem::take(run),
                    color: RGBColor(0, 0, 0),
                    style: if stable { Style::Line } else { Style::Dashed },
                });
                *first = false;
            }
            run.clear();
        };
        for &(q, y, st) in &eq {
            if st == stable {
                run.push((q, y));
            } else {
                flush(&mut run, &mut series, &mut first);
            }
        }
        flush(&mut run, &mut series, &mut first);
    }
    // the cycle branch: y1 min and max, split into runs of equal stability
    series.extend(branch_series(
        &r.points
            .iter()
            .map(|p| BranchPoint {
                x: p.q,
                y1_min: p.y1_min,
                y1_max: p.y1_max,
                stable: p.stable,
            })
            .collect::<Vec<_>>(),
        "cycle y1 min/max",
        BRANCH_COLOURS,
    ));
    series.push(Series {
        label: "Hopf point".into(),
        points: vec![(
            r.hopf.q,
            ValvePoint::from_vector([o.zeta, o.delta, o.beta, r.hopf.q])
                .map_or(f64::NAN, |point| equilibrium_lift(&point)),
        )],
        color: RGBColor(0, 140, 0),
        style: Style::Crosses,
    });
    if !r.folds.is_empty() {
        series.push(Series {
            label: "fold of cycles".into(),
            points: r
                .folds
                .iter()
                .flat_map(|f| [(f.q, f.y1_min), (f.q, f.y1_max)])
                .collect(),
            color: RGBColor(150, 0, 150),
            style: Style::Crosses,
        });
    }
    if !r.grazing.is_empty() {
        series.push(Series {
            label: "grazing (y1 min = 0)".into(),
            points: r.grazing.iter().map(|g| (g.q, 0.0)).collect(),
            color: RGBColor(230, 120, 0),
            style: Style::Crosses,
        });
    }
    Diagram {
        title: format!(
            "Limit cycles by collocation, ζ = {}, β = {}, δ = {}",
            o.zeta, o.beta, o.delta
        ),
        x_desc: "dimensionless flow rate q [-]".into(),
        y_desc: "valve lift y1 [-] (smooth cycles, seat ignored)".into(),
        series,
        bands: Vec::new(),
        y_range: None,
    }
}

/// Runs the command.
pub fn run(ctx: &Context, a: Args) -> Result<String, CliError> {
    a.validate()?;
    let delta = ctx.delta(None)?;
    let o = CyclesOptions {
        zeta: a.zeta,
        delta,
        beta: a.beta,
        q_min: a.q_min,
        q_max: a.q_max,
        ntst: a.ntst,
        ncol: a.ncol,
        max_seconds: a.max_seconds,
        integral_arclength: a.integral_arclength,
        relocate_grazing: a.relocate_grazing,
        ..CyclesOptions::default()
    };
    deadline(a.max_seconds)?;
    let progress = StepProgress::start(&format!("cycles ζ = {}, β = {}", a.zeta, a.beta));
    let r = valve_cycles_watched(&o, &progress)?;
    progress.finish(r.termination.is_some());
    ensure_dir(&a.out)?;
    let name = format!("cycles_zeta_{}_beta_{}", a.zeta, a.beta);
    let json_path = file(&a.out, &name, "json");
    let value = json!(r);
    std::fs::write(
        &json_path,
        serde_json::to_string_pretty(&value).unwrap_or_default(),
    )
    .map_err(|e| CliError::io(&json_path, e))?;
    let (png, svg) = (file(&a.out, &name, "png"), file(&a.out, &name, "svg"));
    diagram(&r, &o).save(&png, &svg)?;
    match ctx.format {
        Format::Json => Ok(render(&value, ctx.format, "")),
        Format::Table => Ok(crate::table::commands::cycles::page(
            format!(
                "Limit cycles from the Hopf point by collocation (seat ignored), ζ = {}, β = {}, δ = {delta}, q in [{}, {}]",
                a.zeta, a.beta, a.q_min, a.q_max
            ),
            &value,
            &[json_path, png, svg],
        )
        .render()),
        // CSV: the branch points without the multiplier lists
        Format::Csv => {
            let rows: Vec<_> = r
                .points
                .iter()
                .map(|p| json!({"q": p.q, "period": p.period, "y1_min": p.y1_min, "y1_max": p.y1_max, "stable": p.stable, "stability": p.stability}))
                .collect();
            Ok(render(&json!(rows), ctx.format, ""))
        }
    }
}
