//! `prv chart …`: the (q, β) charts of the paper's Figs 2b and 3, as CSV, PNG and SVG.

use super::{ensure_dir, file, load_valve, Context};
use crate::error::CliError;
use crate::options;
use crate::output::{object, render, sig4, Format};
use crate::plot::{CellColours, Curve, Heatmap};
use crate::table::commands::linear::{chart_page, paper_charts_page};
use plotters::style::RGBColor;
use prv_analysis::axis::parse_list;
use prv_analysis::{stability_boundary, stability_map, zeta_min_map, Axis, Map2D};
use prv_model::PhysicalValve;
use prv_model::ValvePoint;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// The chart kinds.
#[derive(Debug, clap::Subcommand)]
pub enum Kind {
    /// Minimal damping ratio ζ_min(q, β) (Eq 20; Fig 3), with ζ contours.
    ZetaMin(ZetaMinArgs),
    /// Stable and unstable domains at fixed ζ (Fig 2b), with the boundary ζ_min = ζ.
    Stability(StabilityArgs),
    /// The paper's charts for the built-in (or given) valve: Fig 2b at ζ = 0.6 and 0.2, Fig 3.
    Paper(PaperArgs),
    /// Sub- and supercritical Hopf points over (q, β) at ζ = ζ_min(q, β) (Fig 4), with ζ
    /// contours and the Bautin line.
    HopfType(HopfTypeArgs),
}

/// Arguments of `prv chart hopf-type`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct HopfTypeArgs {
    /// Flow-rate axis A:B:N [-].
    #[arg(long = "q", default_value = "0.5:20:120", value_parser = options::AxisText(options::POSITIVE), allow_hyphen_values = true)]
    q: String,
    /// Stiffness axis A:B:N [-] (linear).
    #[arg(long = "beta", default_value = "0.1:15:100", value_parser = options::AxisText(options::POSITIVE), allow_hyphen_values = true)]
    beta: String,
    /// Damping levels whose contours ζ_min = ζ are drawn (comma separated).
    #[arg(long, default_value = "0.39", value_parser = options::ListText(options::ZETA), allow_hyphen_values = true)]
    levels: String,
    /// Output folder for hopf_type.{csv,png,svg}.
    #[arg(long, default_value = "out")]
    out: PathBuf,
}

/// The grid options shared by the chart kinds.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Grid {
    /// Flow-rate axis A:B:N (q from A to B in N points) [-].
    #[arg(long = "q", default_value = "0.1:20:200", value_parser = options::AxisText(options::POSITIVE), allow_hyphen_values = true)]
    q: String,
    /// Stiffness axis A:B:N [-].
    #[arg(long = "beta", default_value = "0.1:15:150", value_parser = options::AxisText(options::POSITIVE), allow_hyphen_values = true)]
    beta: String,
    /// Logarithmic β axis.
    #[arg(long)]
    log_beta: bool,
    /// Output folder for the CSV, PNG and SVG files.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Valve description (TOML): its δ is used and its operating point (q, β) is marked.
    #[arg(long)]
    config: Option<PathBuf>,
}

/// Arguments of `prv chart zeta-min`.
#[derive(Debug, clap::Args)]
pub struct ZetaMinArgs {
    #[command(flatten)]
    grid: Grid,
    /// Damping levels whose contours ζ_min = ζ are drawn (comma separated).
    #[arg(long, default_value = "0.3,0.39", value_parser = options::ListText(options::ZETA), allow_hyphen_values = true)]
    levels: String,
}

/// Arguments of `prv chart stability`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct StabilityArgs {
    #[command(flatten)]
    grid: Grid,
    /// Damping ratio ζ [-].
    #[arg(long, value_parser = options::ZETA, allow_hyphen_values = true)]
    zeta: f64,
}

/// Arguments of `prv chart paper`.
#[derive(Debug, clap::Args)]
pub struct PaperArgs {
    /// Output folder.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Valve description (TOML). Default: the built-in valve.
    #[arg(long)]
    config: Option<PathBuf>,
}

const GREEN: RGBColor = RGBColor(140, 205, 140);
const RED: RGBColor = RGBColor(235, 140, 130);
const CURVE_COLOURS: [RGBColor; 4] = [
    RGBColor(0, 0, 0),
    RGBColor(200, 30, 30),
    RGBColor(30, 30, 200),
    RGBColor(230, 140, 0),
];

/// The valve's operating point, if a valve is given.
fn marker(valve: Option<&PhysicalValve>) -> Result<Option<(f64, f64, String)>, CliError> {
    Ok(match valve {
        Some(v) => {
            let d = v.dimensionless()?;
            Some((
                d.q,
                d.beta,
                format!("valve (q = {:.3}, β = {:.3})", d.q, d.beta),
            ))
        }
        None => None,
    })
}

/// The boundary ζ_min = ζ as curves (lower and upper branches, joined at the turning point).
pub(crate) fn boundary_curves(
    q: &Axis,
    zeta: f64,
    delta: f64,
    color: RGBColor,
    label: &str,
) -> Result<Vec<Curve>, CliError> {
    let fine = Axis::new("--q", q.min, q.max, (4 * q.n).max(400), false)?;
    // q runs over the axis and β is the boundary's unknown: the point's q and β are not used
    let point = ValvePoint::from_vector([zeta, delta, 1.0, fine.min])?;
    let pts = stability_boundary(&point, &fine)?;
    let lower: Vec<(f64, f64)> = pts
        .iter()
        .filter_map(|p| p.beta_lower.map(|b| (p.q, b)))
        .collect();
    let upper: Vec<(f64, f64)> = pts
        .iter()
        .filter_map(|p| p.beta_upper.map(|b| (p.q, b)))
        .collect();
    // Where the branches meet at a turning point inside the window they form one curve (along
    // the lower branch and back along the upper one); otherwise they are drawn apart.
    let meets = lower.last().is_some_and(|l| l.0 < fine.max);
    let mut curves = Vec::new();
    if meets {
        let mut line = lower;
        line.extend(upper.into_iter().rev());
        curves.push(line);
    } else {
        curves.extend([lower, upper].into_iter().filter(|c| !c.is_empty()));
    }
    Ok(curves
        .into_iter()
        .enumerate()
        .map(|(k, points)| Curve {
            label: if k == 0 {
                label.to_string()
            } else {
                String::new()
            },
            points,
            color,
        })
        .collect())
}

pub(crate) fn write_csv(
    path: &Path,
    map: &Map2D,
    value_name: &str,
    with_stable: bool,
) -> Result<(), CliError> {
    let mut w = csv::Writer::from_path(path).map_err(|e| CliError::io(path, e))?;
    let mut header = vec!["q", "beta", value_name];
    if with_stable {
        header.push("stable");
    }
    w.write_record(&header).map_err(|e| CliError::io(path, e))?;
    for (j, b) in map.beta.iter().enumerate() {
        for (i, q) in map.q.iter().enumerate() {
            let v = map.at(i, j);
            let mut rec = vec![
                format!("{q:.12e}"),
                format!("{b:.12e}"),
                format!("{v:.12e}"),
            ];
            if with_stable {
                rec.push((v > 0.0).to_string());
            }
            w.write_record(&rec).map_err(|e| CliError::io(path, e))?;
        }
    }
    w.flush().map_err(|e| CliError::io(path, e))
}

fn files_json(dir: &Path, name: &str) -> Value {
    json!(["csv", "png", "svg"]
        .iter()
        .map(|e| file(dir, name, e).display().to_string())
        .collect::<Vec<_>>())
}

pub(crate) fn zeta_min_chart(
    q: &Axis,
    beta: &Axis,
    delta: f64,
    levels: &[f64],
    dir: &Path,
    valve: Option<&PhysicalValve>,
) -> Result<Value, CliError> {
    let map = zeta_min_map(q, beta, delta)?;
    let name = "zeta_min";
    ensure_dir(dir)?;
    write_csv(&file(dir, name, "csv"), &map, "zeta_min", false)?;
    let mut curves = Vec::new();
    for (k, &z) in levels.iter().enumerate() {
        curves.extend(boundary_curves(
            q,
            z,
            delta,
            CURVE_COLOURS[k % 4],
            &format!("ζ_min = {}", sig4(z)),
        )?);
    }
    Heatmap {
        title: format!(
            "Minimal damping ratio ζ_min(q, β), δ = {} (saturated at 1)",
            sig4(delta)
        ),
        map: &map,
        log_beta: beta.log,
        colours: CellColours::Continuous {
            label: "ζ_min [-]".into(),
            min: 0.0,
            max: 1.0,
            missing: None,
        },
        curves,
        marker: marker(valve)?,
        x_label: None,
    }
    .save(&file(dir, name, "png"), &file(dir, name, "svg"))?;
    let (lo, hi) = map
        .values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    Ok(object([
        ("chart", json!(name)),
        ("delta", json!(delta)),
        ("grid", json!({"q": q, "beta": beta})),
        ("zeta_min_range", json!([lo, hi])),
        ("files", files_json(dir, name)),
    ]))
}

pub(crate) fn stability_chart(
    q: &Axis,
    beta: &Axis,
    zeta: f64,
    delta: f64,
    dir: &Path,
    valve: Option<&PhysicalValve>,
) -> Result<Value, CliError> {
    // q and β run over the grid: the point's are not used
    let point = ValvePoint::from_vector([zeta, delta, beta.min, q.min])?;
    let map = stability_map(&point, q, beta)?;
    let name = format!("stability_zeta_{}", sig4(zeta));
    ensure_dir(dir)?;
    write_csv(
        &file(dir, &name, "csv"),
        &map,
        "margin_zeta_minus_zeta_min",
        true,
    )?;
    Heatmap {
        title: format!(
            "Linear stability at ζ = {}, δ = {}",
            sig4(zeta),
            sig4(delta)
        ),
        map: &map,
        log_beta: beta.log,
        colours: CellColours::Sign {
            positive: ("stable".into(), GREEN),
            negative: ("unstable".into(), RED),
        },
        curves: boundary_curves(
            q,
            zeta,
            delta,
            CURVE_COLOURS[0],
            &format!("boundary ζ_min(q, β) = {}", sig4(zeta)),
        )?,
        marker: marker(valve)?,
        x_label: None,
    }
    .save(&file(dir, &name, "png"), &file(dir, &name, "svg"))?;
    let stable = map.values.iter().filter(|v| **v > 0.0).count();
    Ok(object([
        ("chart", json!(name)),
        ("zeta", json!(zeta)),
        ("delta", json!(delta)),
        ("grid", json!({"q": q, "beta": beta})),
        (
            "stable_fraction",
            json!(stable as f64 / map.values.len() as f64),
        ),
        ("files", files_json(dir, &name)),
    ]))
}

/// The valve (if `--config`), δ and the two axes of a grid command.
fn grid_setup(
    ctx: &Context,
    g: &Grid,
) -> Result<(Option<PhysicalValve>, f64, Axis, Axis), CliError> {
    let valve = g
        .config
        .as_deref()
        .map(|p| load_valve(Some(p)))
        .transpose()?;
    let delta = ctx.delta(valve.as_ref())?;
    let q = Axis::parse("--q", &g.q, false)?;
    let beta = Axis::parse("--beta", &g.beta, g.log_beta)?;
    Ok((valve, delta, q, beta))
}

const SUBCRITICAL: RGBColor = RGBColor(235, 120, 110);
const SUPERCRITICAL: RGBColor = RGBColor(120, 150, 235);

fn hopf_type_chart(ctx: &Context, a: &HopfTypeArgs) -> Result<Value, CliError> {
    let delta = ctx.delta(None)?;
    let q = Axis::parse("--q", &a.q, false)?;
    let beta = Axis::parse("--beta", &a.beta, false)?;
    let levels = parse_list("--levels", &a.levels)?;
    let bar = super::Bar::new("Hopf-type map");
    hopf_type_figure_watched(&q, &beta, &levels, (delta, &a.out), &bar)
}

/// The Hopf-type map (Fig 4) on the grid with the contours ζ_min = ζ of `levels` and the Bautin
/// line: `hopf_type.{csv,png,svg}` in `dir`; returns the summary.
pub(crate) fn hopf_type_figure(
    q: &Axis,
    beta: &Axis,
    levels: &[f64],
    delta: f64,
    dir: &Path,
) -> Result<Value, CliError> {
    hopf_type_figure_watched(q, beta, levels, (delta, dir), &prv_analysis::NoProgress)
}

/// [`hopf_type_figure`] at (δ, folder) reporting one unit of `progress` per β row of the map.
fn hopf_type_figure_watched(
    q: &Axis,
    beta: &Axis,
    levels: &[f64],
    (delta, dir): (f64, &Path),
    progress: &dyn prv_analysis::Progress,
) -> Result<Value, CliError> {
    let (q, beta) = (*q, *beta);
    prv_model::error::require_positive("q (lower bound)", q.min)?;
    prv_model::error::require_positive("beta (lower bound)", beta.min)?;
    let m = prv_analysis::hopf_continuation::hopf_type_map_watched(
        (q.min, q.max),
        (beta.min, beta.max),
        (q.n, beta.n),
        delta,
        progress,
    );
    let failed = m.l1.iter().filter(|v| !v.is_finite()).count();
    let map = Map2D {
        q: m.q.clone(),
        beta: m.beta.clone(),
        values: m.l1.clone(),
    };
    let name = "hopf_type";
    ensure_dir(dir)?;
    let path = file(dir, name, "csv");
    let mut w = csv::Writer::from_path(&path).map_err(|e| CliError::io(&path, e))?;
    w.write_record(["q", "beta", "zeta_min", "omega", "l1", "kind"])
        .map_err(|e| CliError::io(&path, e))?;
    for (j, b) in m.beta.iter().enumerate() {
        for (i, qq) in m.q.iter().enumerate() {
            let k = j * m.q.len() + i;
            let kind = m.kind(i, j).map_or("failed", |h| h.as_str());
            let cell = |v: f64| {
                if v.is_finite() {
                    format!("{v:.12e}")
                } else {
                    String::new()
                }
            };
            w.write_record([
                cell(*qq),
                cell(*b),
                cell(m.zeta_min[k]),
                cell(m.omega[k]),
                cell(m.l1[k]),
                kind.to_string(),
            ])
            .map_err(|e| CliError::io(&path, e))?;
        }
    }
    w.flush().map_err(|e| CliError::io(&path, e))?;
    let mut curves = Vec::new();
    for (k, &z) in levels.iter().enumerate() {
        curves.extend(boundary_curves(
            &q,
            z,
            delta,
            CURVE_COLOURS[k % 4],
            &format!("ζ_min = {}", sig4(z)),
        )?);
    }
    // The Bautin line across the damping levels of the window, where it can be continued.
    let zmin = m
        .zeta_min
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(f64::INFINITY, f64::min);
    let zmax = m
        .zeta_min
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(f64::NEG_INFINITY, f64::max)
        .min(1.0);
    let line = if zmin < 0.39 && 0.39 < zmax {
        prv_analysis::hopf_continuation::bautin_line(
            (zmin, zmax),
            0.39,
            delta,
            (q.min, q.max),
            (beta.min, beta.max),
        )
        .ok()
    } else {
        None
    };
    if let Some(l) = &line {
        curves.push(Curve {
            label: "Bautin line (l1 = 0)".into(),
            points: l.iter().map(|r| (r.q, r.beta)).collect(),
            color: RGBColor(0, 110, 0),
        });
    }
    Heatmap {
        title: format!(
            "Type of the Hopf bifurcation at ζ = ζ_min(q, β), δ = {}",
            sig4(delta)
        ),
        map: &map,
        log_beta: false,
        colours: CellColours::Sign {
            positive: ("subcritical (l1 > 0)".into(), SUBCRITICAL),
            negative: ("supercritical (l1 < 0)".into(), SUPERCRITICAL),
        },
        curves,
        x_label: None,
        marker: None,
    }
    .save(&file(dir, name, "png"), &file(dir, name, "svg"))?;
    let sub = m.l1.iter().filter(|v| **v > 0.0).count();
    Ok(object([
        ("chart", json!(name)),
        ("delta", json!(delta)),
        ("grid", json!({"q": q, "beta": beta})),
        (
            "subcritical_fraction",
            json!(sub as f64 / m.l1.len() as f64),
        ),
        ("failed_points", json!(failed)),
        (
            "bautin_line_points",
            json!(line.as_ref().map_or(0, Vec::len)),
        ),
        ("files", files_json(dir, name)),
    ]))
}

/// A chart's output: its page (`--format table`) or the value as JSON or CSV.
fn chart_output(ctx: &Context, v: &Value, title: &str) -> String {
    match ctx.format {
        Format::Table => chart_page(title.into(), v).render(),
        _ => render(v, ctx.format, title),
    }
}

/// Runs `prv chart …`.
pub fn run(ctx: &Context, kind: Kind) -> Result<String, CliError> {
    match kind {
        Kind::ZetaMin(a) => {
            let (valve, delta, q, beta) = grid_setup(ctx, &a.grid)?;
            let levels = parse_list("--levels", &a.levels)?;
            let v = zeta_min_chart(&q, &beta, delta, &levels, &a.grid.out, valve.as_ref())?;
            Ok(chart_output(ctx, &v, "Chart of ζ_min"))
        }
        Kind::Stability(a) => {
            let (valve, delta, q, beta) = grid_setup(ctx, &a.grid)?;
            let v = stability_chart(&q, &beta, a.zeta, delta, &a.grid.out, valve.as_ref())?;
            Ok(chart_output(ctx, &v, "Stability chart"))
        }
        Kind::HopfType(a) => {
            let v = hopf_type_chart(ctx, &a)?;
            Ok(chart_output(ctx, &v, "Hopf-type chart"))
        }
        Kind::Paper(a) => {
            let valve = load_valve(a.config.as_deref())?;
            let delta = ctx.delta(Some(&valve))?;
            let d = valve.dimensionless()?;
            let q = Axis::new("--q", 0.1, 20.0, 200, false)?;
            let lin_beta = Axis::new("--beta", 0.1, 15.0, 150, false)?;
            let log_beta = Axis::new("--beta", 1e-3, 1e3, 150, true)?;
            let charts = vec![
                stability_chart(&q, &lin_beta, 0.6, delta, &a.out, Some(&valve))?,
                stability_chart(&q, &log_beta, 0.2, delta, &a.out, Some(&valve))?,
                zeta_min_chart(&q, &lin_beta, delta, &[0.3, 0.39], &a.out, Some(&valve))?,
            ];
            let s = prv_model::closed_form::vessel_valve::linear_stability(
                &ValvePoint::from_vector([d.zeta, delta, d.beta, d.q])?,
            )?;
            let v = object([
                (
                    "valve",
                    json!({"zeta": d.zeta, "delta": delta, "beta": d.beta, "q": d.q,
                           "zeta_min": s.zeta_min, "linearly_stable": s.stable}),
                ),
                ("charts", json!(charts)),
            ]);
            let title = "The paper's stability charts (Figs 2b and 3) for the valve";
            Ok(match ctx.format {
                Format::Table => paper_charts_page(title.into(), &v).render(),
                _ => render(&v, ctx.format, title),
            })
        }
    }
}
