//! The paper's figures that do not depend on the valve, for `prv report`: the Hopf boundary
//! surface (Fig 2a), the Hopf-type map (Fig 4), the critical frequencies (Fig 7), the (τ, β)
//! pipe charts (Fig 8) and the (q, β) pipe boundaries with their root counts (Fig 9). Each figure
//! is one function that computes its data from the plan ([`PaperFigurePlan`]) and writes its
//! files, so that the figures can run side by side.

use super::chart::{boundary_curves, hopf_type_figure, write_csv};
use super::pipe_chart::{count_classes, write_chart_csv, ChartFigure};
use super::report::Figure;
use super::{file, write_json};
use crate::error::CliError;
use crate::output::sig4;
use crate::plot::{CellColours, Curve, Curve3D, Diagram, Heatmap, Panels, Series, Style, Surface};
use plotters::style::RGBColor;
use prv_analysis::frequencies::FrequencyRow;
use prv_analysis::pipe::{closed_form_boundaries, PipeCase, PipeChartGrid};
use prv_analysis::pipe_boundaries::{pipe_boundaries_in_q, DelayBoundaries};
use prv_analysis::pipe_chart_regions::pipe_chart_by_regions;
use prv_analysis::{zeta_min_map, Axis, GridSpan, Map2D, PaperFigurePlan};
use prv_continuation::delay::hopf::HopfOptions;
use prv_continuation::delay::roots::RootOptions;
use prv_model::valve::point::PipeValues;
use prv_model::{PipePoint, ValvePoint};
use serde_json::json;
use std::path::Path;

/// A grid span as an axis named `name` (used in errors).
fn axis(name: &str, span: &GridSpan, log: bool) -> Result<Axis, CliError> {
    Ok(Axis::new(name, span.min, span.max, span.points, log)?)
}

const PLANE_COLOURS: [RGBColor; 2] = [RGBColor(30, 80, 220), RGBColor(220, 40, 40)];

/// Fig 2a: the Hopf boundary ζ = ζ_min(q, β) (Eq 20) as a surface over (q, β) with the planes
/// ζ = 0.2 and 0.6, whose intersections with it (drawn on the surface) are the stability
/// boundaries of Fig 2b.
pub fn fig2a(plan: &PaperFigurePlan, delta: f64, dir: &Path) -> Result<Figure, CliError> {
    let q = axis("--q", &plan.surface_q, false)?;
    let beta = axis("--beta", &plan.surface_beta, false)?;
    let map = zeta_min_map(&q, &beta, delta)?;
    let stem = "fig2a_hopf_surface";
    write_csv(&file(dir, stem, "csv"), &map, "zeta_min", false)?;
    let mut curves = Vec::new();
    for (k, &z) in plan.zeta_planes.iter().enumerate() {
        let colour = PLANE_COLOURS[k % 2];
        for (j, c) in boundary_curves(&q, z, delta, colour, "")?
            .into_iter()
            .enumerate()
        {
            let label = if j == 0 {
                format!("boundary at ζ = {} (Fig 2b)", sig4(z))
            } else {
                String::new()
            };
            let pts: Vec<(f64, f64, f64)> = c
                .points
                .iter()
                .filter(|p| p.1 >= beta.min && p.1 <= beta.max)
                .map(|&(x, y)| (x, z, y))
                .collect();
            curves.push(Curve3D {
                label,
                points: pts,
                color: colour,
            });
        }
    }
    curves.retain(|c| !c.points.is_empty());
    Surface {
        title: format!("Hopf boundary ζ = ζ_min(q, β) (Eq 20), δ = {}", sig4(delta)),
        map,
        z_max: 1.0,
        planes: plan
            .zeta_planes
            .iter()
            .enumerate()
            .map(|(k, &z)| (z, format!("plane ζ = {}", sig4(z)), PLANE_COLOURS[k % 2]))
            .collect(),
        curves,
        axes: [
            "flow rate q [-]".into(),
            "damping ratio ζ [-] (capped at 1)".into(),
            "stiffness β [-]".into(),
        ],
    }
    .save(&file(dir, stem, "png"), &file(dir, stem, "svg"))?;
    Ok(Figure {
        id: "fig2a".into(),
        caption: format!(
            "The paper's Fig 2a: the Hopf boundary ζ = ζ_min(q, β) of Eq 20 as a surface over \
             the (q, β) plane (δ = {}), cut by the planes ζ = {}. Below the surface the \
             equilibrium is unstable; each plane meets the surface in the stability boundary \
             of Fig 2b at that damping (drawn on the surface).",
            sig4(delta),
            plan.zeta_planes
                .iter()
                .map(|z| sig4(*z))
                .collect::<Vec<_>>()
                .join(" and ")
        ),
        stem: stem.into(),
        data: vec!["csv".into()],
        extra: Vec::new(),
    })
}

/// Fig 4: sub- and supercritical Hopf points on the (q, β) mesh (ζ = ζ_min(q, β)), with the
/// ζ contour and the Bautin line (`prv chart hopf-type`).
pub fn fig4(plan: &PaperFigurePlan, delta: f64, dir: &Path) -> Result<Figure, CliError> {
    let q = axis("--q", &plan.hopf_type_q, false)?;
    let beta = axis("--beta", &plan.hopf_type_beta, false)?;
    let summary = hopf_type_figure(&q, &beta, &[plan.zeta], delta, dir)?;
    write_json(&file(dir, "hopf_type", "json"), &summary)?;
    Ok(Figure {
        id: "fig4".into(),
        caption: format!(
            "The paper's Fig 4: the type of the Hopf bifurcation at every point of the (q, β) \
             plane when ζ = ζ_min(q, β) (first Lyapunov coefficient l1 by the normal form; red \
             subcritical l1 > 0, blue supercritical l1 < 0), on a {} × {} mesh, δ = {}, with \
             the contour ζ_min = {} and the Bautin line (l1 = 0, {} points). Subcritical \
             fraction {:.3}.",
            q.n,
            beta.n,
            sig4(delta),
            sig4(plan.zeta),
            summary["bautin_line_points"],
            summary["subcritical_fraction"].as_f64().unwrap_or(f64::NAN)
        ),
        stem: "hopf_type".into(),
        data: vec!["csv".into(), "json".into()],
        extra: Vec::new(),
    })
}

/// The CSV of Fig 7: one row per q.
fn write_frequencies_csv(path: &Path, rows: &[FrequencyRow]) -> Result<(), CliError> {
    let io = |e: csv::Error| CliError::io(path, e);
    let mut w = csv::Writer::from_path(path).map_err(io)?;
    w.write_record([
        "q",
        "omega_1",
        "omega_2",
        "beta_lower",
        "omega_hopf_lower",
        "beta_upper",
        "omega_hopf_upper",
        "max_difference",
    ])
    .map_err(io)?;
    let cell = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x:.12e}"));
    for r in rows {
        w.write_record([
            cell(Some(r.q)),
            cell(r.omega_1),
            cell(r.omega_2),
            cell(r.hopf_lower.map(|h| h.beta)),
            cell(r.hopf_lower.map(|h| h.omega)),
            cell(r.hopf_upper.map(|h| h.beta)),
            cell(r.hopf_upper.map(|h| h.omega)),
            cell(r.max_difference()),
        ])
        .map_err(io)?;
    }
    w.flush().map_err(|e| CliError::io(path, e))
}

/// Fig 7: ω₁, ω₂ of Eq 39 against q (lines) with the frequencies of the ODE's Hopf points on the
/// ζ contour (dots; `prv frequencies`).
pub fn fig7(plan: &PaperFigurePlan, delta: f64, dir: &Path) -> Result<Figure, CliError> {
    let q = axis("--q", &plan.frequencies_q, false)?;
    let rows = super::frequencies::compute(plan.zeta, delta, &q)?;
    let stem = "fig7_frequencies";
    write_frequencies_csv(&file(dir, stem, "csv"), &rows)?;
    let json_rows: Vec<_> = rows.iter().map(super::frequencies::row_json).collect();
    write_json(&file(dir, stem, "json"), &json!(json_rows))?;
    let max = rows
        .iter()
        .filter_map(FrequencyRow::max_difference)
        .reduce(f64::max);
    let line = |f: fn(&FrequencyRow) -> Option<f64>| {
        rows.iter().filter_map(|r| f(r).map(|w| (r.q, w))).collect()
    };
    let series = vec![
        Series {
            label: "ω₁ of Eq 39 (with pipe)".into(),
            points: line(|r| r.omega_1),
            color: RGBColor(150, 40, 170),
            style: Style::Line,
        },
        Series {
            label: "ω₂ of Eq 39 (with pipe)".into(),
            points: line(|r| r.omega_2),
            color: RGBColor(230, 170, 0),
            style: Style::Line,
        },
        Series {
            label: "Hopf points, lower boundary (ODE)".into(),
            points: line(|r| r.hopf_lower.map(|h| h.omega)),
            color: RGBColor(30, 80, 220),
            style: Style::Dots,
        },
        Series {
            label: "Hopf points, upper boundary (ODE)".into(),
            points: line(|r| r.hopf_upper.map(|h| h.omega)),
            color: RGBColor(220, 40, 40),
            style: Style::Dots,
        },
    ];
    Diagram {
        title: format!(
            "Critical frequencies, ζ = {}, δ = {} (any τ, φ)",
            sig4(plan.zeta),
            sig4(delta)
        ),
        x_desc: "dimensionless flow rate q [-]".into(),
        y_desc: "dimensionless angular frequency ω = Ω / ω_n [-]".into(),
        series,
        bands: Vec::new(),
        y_range: None,
    }
    .save(&file(dir, stem, "png"), &file(dir, stem, "svg"))?;
    Ok(Figure {
        id: "fig7".into(),
        caption: format!(
            "The paper's Fig 7: the critical vibration frequencies of the vessel–valve system \
             with the downstream pipe (ω₁ and ω₂ of Eq 39, lines; they depend on neither the \
             pipe length τ nor φ = {}) and without it (the frequencies of the Hopf points of \
             the ODE on the lower and upper boundary of the contour ζ_min(q, β) = {}, dots), \
             δ = {}. Largest difference between the two: {}.",
            sig4(plan.phi),
            sig4(plan.zeta),
            sig4(delta),
            max.map_or("—".to_string(), |m| format!("{m:.1e}"))
        ),
        stem: stem.into(),
        data: vec!["csv".into(), "json".into()],
        extra: Vec::new(),
    })
}

/// Fig 8: the (τ, β) stability charts of the pipe DDAE for the plan's flow rates, side by side,
/// with the unstable-root counts as a discrete key and the Eq 56 boundaries.
pub fn fig8(plan: &PaperFigurePlan, delta: f64, dir: &Path) -> Result<Figure, CliError> {
    let tau = axis("--tau", &plan.fig8_tau, false)?;
    let beta = axis("--beta", &plan.fig8_beta, false)?;
    let mut charts: Vec<ChartFigure> = Vec::new();
    let mut extra = Vec::new();
    let mut counts = Vec::new();
    let mut spectra = 0;
    for &q in &plan.fig8_q_values {
        let grid = PipeChartGrid {
            case: PipeCase {
                q,
                zeta: plan.zeta,
                phi: plan.phi,
                delta,
            },
            tau,
            beta,
        };
        let roots = RootOptions {
            nodes: plan.spectrum_nodes,
            ..RootOptions::default()
        };
        let filled = pipe_chart_by_regions(&grid, &roots)?;
        spectra += filled.spectra;
        let name = format!("fig8_pipe_chart_q_{}", sig4(q));
        let (chart, histogram) =
            write_chart_csv(dir, &name, &grid, filled.points.into_iter().map(Ok))?;
        counts.push(json!({
            "q": q,
            "unstable_root_counts": histogram,
            "spectra_computed": filled.spectra,
        }));
        extra.push(format!("{name}.csv"));
        charts.push(ChartFigure {
            title: format!(
                "q = {}, ζ = {}, φ = {}",
                sig4(q),
                sig4(plan.zeta),
                sig4(plan.phi)
            ),
            ..chart
        });
    }
    let stem = "fig8_pipe_charts";
    write_json(&file(dir, stem, "json"), &json!(counts))?;
    Panels {
        panels: charts.iter().map(ChartFigure::heatmap).collect(),
    }
    .save(&file(dir, stem, "png"), &file(dir, stem, "svg"))?;
    Ok(Figure {
        id: "fig8".into(),
        caption: format!(
            "The paper's Fig 8: stability charts of the vessel–valve–pipe DDAE (Eqs 34–37) in \
             the plane of the pipe delay τ = 2 l ω_n / a and the system stiffness β for q = {}, \
             ζ = {}, φ = {}, δ = {}: the number of unstable characteristic roots on a {} × {} \
             grid (discrete key) with the closed-form boundaries β_cr(τ; ω₁) (purple) and \
             β_cr(τ; ω₂) (yellow) of Eq 56. The count changes by 2 across each boundary. The \
             counts are computed spectra at the cells next to each boundary in every τ column, \
             and between two such cells that agree the count they share (a root crosses the \
             imaginary axis only on a boundary): {} spectra for the {} cells.",
            plan.fig8_q_values
                .iter()
                .map(|q| sig4(*q))
                .collect::<Vec<_>>()
                .join(", "),
            sig4(plan.zeta),
            sig4(plan.phi),
            sig4(delta),
            tau.n,
            beta.n,
            spectra,
            plan.fig8_q_values.len() * tau.n * beta.n
        ),
        stem: stem.into(),
        data: vec!["json".into()],
        extra,
    })
}

/// The Fig 9 panel at one delay: the (q, β) cells coloured by the unstable-root count of the
/// region they lie in, with the Eq 56 boundaries on a fine q grid.
fn fig9_panel(
    d: &DelayBoundaries,
    q: &Axis,
    beta: &Axis,
    case: &PipeCase,
) -> Result<ChartFigure, CliError> {
    let cells = Axis::new("--beta", beta.min, beta.max, 4 * beta.n, true)?;
    let mut values = Vec::new();
    for b in cells.values() {
        for qq in q.values() {
            let region = d
                .regions
                .iter()
                .find(|c| c.q == qq && c.beta_min <= b && b <= c.beta_max);
            values.push(match region {
                Some(c) => c.unstable_count.map_or(f64::INFINITY, |n| n as f64),
                None => f64::NAN,
            });
        }
    }
    let (classes, index) = count_classes(&values);
    let fine = Axis::new("--q", q.min, q.max, (8 * q.n).max(400), false)?;
    let mut curves = Vec::new();
    for (k, (colour, label)) in [
        (RGBColor(150, 40, 170), "β_cr(τ; ω₁), Eq 56"),
        (RGBColor(230, 170, 0), "β_cr(τ; ω₂), Eq 56"),
    ]
    .into_iter()
    .enumerate()
    {
        let mut pieces: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        for qq in fine.values() {
            let at = PipeCase { q: qq, ..*case };
            let b =
                closed_form_boundaries(&at, d.tau)?[k].filter(|b| *b >= beta.min && *b <= beta.max);
            match (b, pieces.last_mut()) {
                (Some(b), Some(cur)) => cur.push((qq, b)),
                (None, Some(cur)) if !cur.is_empty() => pieces.push(Vec::new()),
                _ => {}
            }
        }
        pieces.retain(|p| !p.is_empty());
        curves.extend(pieces.into_iter().enumerate().map(|(j, points)| Curve {
            label: if j == 0 { label.into() } else { String::new() },
            points,
            color: colour,
        }));
    }
    Ok(ChartFigure {
        map: Map2D {
            q: q.values(),
            beta: cells.values(),
            values: index,
        },
        colours: CellColours::Classes(classes),
        curves,
        title: format!(
            "τ = {}, ζ = {}, φ = {}",
            sig4(d.tau),
            sig4(case.zeta),
            sig4(case.phi)
        ),
    })
}

/// Fig 9: the stability boundaries of the pipe DDAE in (q, β) for the plan's delays, one panel
/// each, with the unstable-root count of every region (`prv pipe-boundaries`).
pub fn fig9(plan: &PaperFigurePlan, delta: f64, dir: &Path) -> Result<Figure, CliError> {
    let q = axis("--q", &plan.fig9_q, false)?;
    let beta = axis("--beta", &plan.fig9_beta, true)?;
    let pipe = PipeValues {
        tau: 0.0,
        phi: plan.phi,
        stiffness: None,
    };
    // q, β and τ run over the grid and the delays: the point's are not used
    let point = PipePoint::new(
        ValvePoint::from_vector([plan.zeta, delta, beta.min, q.min])?,
        pipe,
    )?;
    let opts = HopfOptions {
        roots: RootOptions {
            nodes: plan.spectrum_nodes,
            ..RootOptions::default()
        },
        ..HopfOptions::default()
    };
    let r = pipe_boundaries_in_q(&point, &plan.fig9_taus, &q, &beta, &opts)?;
    let stem = "fig9_pipe_boundaries";
    super::pipe_boundaries::write_points(&file(dir, stem, "csv"), &r)?;
    let regions = format!("{stem}_regions");
    super::pipe_boundaries::write_regions(&file(dir, &regions, "csv"), &r)?;
    write_json(&file(dir, stem, "json"), &json!(r))?;
    let case = PipeCase {
        q: q.min,
        zeta: plan.zeta,
        phi: plan.phi,
        delta,
    };
    let panels = r
        .delays
        .iter()
        .map(|d| fig9_panel(d, &q, &beta, &case))
        .collect::<Result<Vec<_>, _>>()?;
    let heatmaps: Vec<Heatmap<'_>> = panels
        .iter()
        .map(|p| Heatmap {
            log_beta: true,
            x_label: None,
            ..p.heatmap()
        })
        .collect();
    Panels { panels: heatmaps }.save(&file(dir, stem, "png"), &file(dir, stem, "svg"))?;
    Ok(Figure {
        id: "fig9".into(),
        caption: format!(
            "The paper's Fig 9: stability boundaries of the vessel–valve–pipe DDAE in the (q, β) \
             plane for τ = {} (τ = 0: the vessel–valve system), ζ = {}, φ = {}, δ = {}: \
             β_cr(τ; ω₁,₂) of Eq 56 (lines), and in each region the number of unstable \
             characteristic roots of the computed spectrum (colour, discrete key; the circled \
             numbers of the paper). Largest difference between the closed-form boundary and \
             the Hopf point located from the roots: {}.",
            plan.fig9_taus
                .iter()
                .map(|t| sig4(*t))
                .collect::<Vec<_>>()
                .join(", "),
            sig4(plan.zeta),
            sig4(plan.phi),
            sig4(delta),
            r.max_relative_difference
                .map_or("—".to_string(), |m| format!("{m:.1e} (relative)"))
        ),
        stem: stem.into(),
        data: vec!["csv".into(), "json".into()],
        extra: vec![format!("{regions}.csv")],
    })
}
