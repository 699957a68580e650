//! `prv pipe-chart --q Q --zeta Z --phi P`: the (τ, β) stability chart of the vessel–valve–pipe
//! DDAE (Fig 8): the number of unstable characteristic roots on a grid, with the closed-form
//! boundaries β_cr(τ; ω₁,₂) of Eq 56, as CSV, PNG and SVG.
//!
//! Each grid point goes to the checkpoint `OUT/NAME.checkpoint.jsonl` as it is done (a failed
//! root computation with its error kind and message); `--resume` continues it, and the final
//! files are written from the checkpoint in grid order. With `--shard K/N` only the points of
//! shard K are computed, into `NAME.shard-K-of-N.checkpoint.jsonl`; `prv merge` writes the chart
//! from the N shards.

use super::run_args::{checkpoint_path, shard_done_reply, stopped_reply, RunArgs, ShardArgs};
use super::safety_map::{FAILED_COLOUR, FAILED_LABEL};
use super::{ensure_dir, file, Bar, Context};
use crate::error::CliError;
use crate::options;
use crate::output::{object, render, sig4};
use crate::plot::{CellColours, Curve, Heatmap};
use plotters::style::RGBColor;
use prv_analysis::pipe::{
    closed_form_boundaries, pipe_chart_checkpointed, PipeCase, PipeChartGrid, PipeChartPoint,
    RootCount,
};
use prv_analysis::runs::{CheckpointError, Index, Outcome};
use prv_analysis::{AnalysisError, Axis, Map2D};
use prv_continuation::delay::roots::RootOptions;
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Arguments of `prv pipe-chart`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Dimensionless inlet flow rate q [-].
    #[arg(long, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    q: f64,
    /// Damping ratio ζ [-].
    #[arg(long, value_parser = options::ZETA, allow_hyphen_values = true)]
    zeta: f64,
    /// Pipe parameter φ (Eq 38) [-].
    #[arg(long, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    phi: f64,
    /// Delay axis A:B:N [-].
    #[arg(long, default_value = "0.02:2:80", value_parser = options::AxisText(options::DELAY), allow_hyphen_values = true)]
    tau: String,
    /// Stiffness axis A:B:N [-].
    #[arg(long, default_value = "0.5:60:80", value_parser = options::AxisText(options::POSITIVE), allow_hyphen_values = true)]
    beta: String,
    /// Chebyshev intervals of the spectral discretisation.
    #[arg(long, default_value_t = prv_analysis::pipe::PIPE_SPECTRUM_NODES, value_parser = options::NODES, allow_hyphen_values = true)]
    nodes: usize,
    /// Newton iterations allowed per characteristic root; a candidate root in the closed right
    /// half-plane that does not converge makes its grid point a failed one.
    #[arg(long, default_value_t = RootOptions::default().max_newton, value_parser = options::NEWTON_ITERATIONS, allow_hyphen_values = true)]
    max_newton: usize,
    /// Output folder.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    #[command(flatten)]
    run: RunArgs,
    #[command(flatten)]
    shard: ShardArgs,
}

const PURPLE: RGBColor = RGBColor(150, 40, 170);
const YELLOW: RGBColor = RGBColor(230, 170, 0);

/// The CSV label of a point's count (`0`, `2`, …, `infinite`, `failed`).
fn count_label(r: &RootCount) -> String {
    match r {
        RootCount::Counted { unstable_roots } => unstable_roots.to_string(),
        RootCount::NeutralChain => "infinite".into(),
        RootCount::Failed(_) => "failed".into(),
    }
}

/// The discrete key of unstable-root counts: one class per count that occurs (ascending), then
/// the unstable neutral chain and the failed points if any; returns the classes and the class
/// index of each value (`values`: counts, `∞` for a neutral chain, NaN for a failure).
pub fn count_classes(values: &[f64]) -> (Vec<(String, RGBColor)>, Vec<f64>) {
    let mut counts: Vec<usize> = values
        .iter()
        .filter(|v| v.is_finite())
        .map(|v| *v as usize)
        .collect();
    counts.sort_unstable();
    counts.dedup();
    let mut classes: Vec<(String, RGBColor)> = counts
        .iter()
        .map(|&n| {
            let label = match n {
                0 => "0 unstable roots (stable)".to_string(),
                1 => "1 unstable root".to_string(),
                n => format!("{n} unstable roots"),
            };
            (label, count_colour(n))
        })
        .collect();
    let chain = values.iter().any(|v| v.is_infinite());
    let failed = values.iter().any(|v| v.is_nan());
    let chain_index = classes.len();
    if chain {
        classes.push((
            "unstable neutral chain (infinitely many)".into(),
            RGBColor(40, 0, 60),
        ));
    }
    let failed_index = classes.len();
    if failed {
        classes.push((FAILED_LABEL.to_string(), FAILED_COLOUR));
    }
    let index = values
        .iter()
        .map(|v| {
            if v.is_nan() {
                failed_index as f64
            } else if v.is_infinite() {
                chain_index as f64
            } else {
                counts.binary_search(&(*v as usize)).unwrap_or(0) as f64
            }
        })
        .collect();
    (classes, index)
}

/// The colour of `n` unstable roots: green when stable, then darker reds.
fn count_colour(n: usize) -> RGBColor {
    const REDS: [RGBColor; 5] = [
        RGBColor(250, 190, 170),
        RGBColor(240, 120, 100),
        RGBColor(210, 50, 40),
        RGBColor(150, 20, 20),
        RGBColor(90, 0, 0),
    ];
    if n == 0 {
        RGBColor(150, 210, 150)
    } else {
        REDS[((n - 1) / 2).min(REDS.len() - 1)]
    }
}

/// A (τ, β) chart ready to draw: the cells (class indices of the discrete key), the closed-form
/// boundaries and the title.
pub struct ChartFigure {
    /// The cells over (τ, β).
    pub map: Map2D,
    /// The discrete key.
    pub colours: CellColours,
    /// The boundaries β_cr(τ; ω₁,₂) of Eq 56.
    pub curves: Vec<Curve>,
    /// The title.
    pub title: String,
}

impl ChartFigure {
    /// The chart as a heat map.
    pub fn heatmap(&self) -> Heatmap<'_> {
        Heatmap {
            title: self.title.clone(),
            map: &self.map,
            log_beta: false,
            colours: self.colours.clone(),
            curves: self.curves.clone(),
            marker: None,
            x_label: Some("dimensionless delay τ = 2 l ω_n / a [-]".into()),
        }
    }
}

/// The crossing frequencies ω₁ < ω₂ of Eq 39 at the chart's case, or `None` where Eq 39 has no
/// real frequency (then Eq 56 gives no boundary: the chart has its counts and no curves).
fn crossing_frequencies(case: &PipeCase) -> Result<Option<[f64; 2]>, CliError> {
    match case.linearisation()?.critical_frequencies() {
        Ok(w) => Ok(Some(w)),
        Err(prv_model::ModelError::NoSolution { .. }) => Ok(None),
        Err(e) => Err(e.into()),
    }
}

/// The closed-form boundaries β_cr(τ; ω₁,₂) of Eq 56 inside the chart's window, on a fine τ
/// grid, split where they leave the window or do not exist (none where Eq 39 has no real
/// frequency).
fn boundary_curves(grid: &PipeChartGrid) -> Result<Vec<Curve>, CliError> {
    let (case, tau, beta) = (&grid.case, &grid.tau, &grid.beta);
    if crossing_frequencies(case)?.is_none() {
        return Ok(Vec::new());
    }
    let fine = Axis::new("--tau", tau.min, tau.max, (8 * tau.n).max(400), false)?;
    let mut curves = Vec::new();
    for (k, (colour, label)) in [
        (PURPLE, "β_cr(τ; ω₁), Eq 56"),
        (YELLOW, "β_cr(τ; ω₂), Eq 56"),
    ]
    .into_iter()
    .enumerate()
    {
        let mut pieces: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        for t in fine.values() {
            let b =
                closed_form_boundaries(case, t)?[k].filter(|b| *b >= beta.min && *b <= beta.max);
            match (b, pieces.last_mut()) {
                (Some(b), Some(cur)) => cur.push((t, b)),
                (None, Some(cur)) if !cur.is_empty() => pieces.push(Vec::new()),
                _ => {}
            }
        }
        pieces.retain(|p| !p.is_empty());
        curves.extend(pieces.into_iter().enumerate().map(|(j, points)| Curve {
            label: if j == 0 {
                label.to_string()
            } else {
                String::new()
            },
            points,
            color: colour,
        }));
    }
    Ok(curves)
}

/// Writes the chart's CSV from its points in grid order (point `j * tau.n + i` at
/// `(tau[i], beta[j])`), one point at a time; returns the figure to draw and the counts per
/// label.
pub fn write_chart_csv<I>(
    dir: &Path,
    name: &str,
    grid: &PipeChartGrid,
    points: I,
) -> Result<(ChartFigure, BTreeMap<String, usize>), CliError>
where
    I: Iterator<Item = Result<PipeChartPoint, CliError>>,
{
    let (case, tau, beta) = (&grid.case, &grid.tau, &grid.beta);
    ensure_dir(dir)?;
    let csv_path = file(dir, name, "csv");
    let mut w = csv::Writer::from_path(&csv_path).map_err(|e| CliError::io(&csv_path, e))?;
    w.write_record([
        "tau",
        "beta",
        "unstable_roots",
        "stable",
        "error_kind",
        "error",
    ])
    .map_err(|e| CliError::io(&csv_path, e))?;
    let total = tau.n * beta.n;
    let mut histogram: BTreeMap<String, usize> = BTreeMap::new();
    let mut values = Vec::with_capacity(total);
    for p in points {
        let p = p?;
        let label = count_label(&p.roots);
        *histogram.entry(label.clone()).or_default() += 1;
        let (kind, message) = match &p.roots {
            RootCount::Failed(f) => (f.kind.clone(), f.message.clone()),
            _ => (String::new(), String::new()),
        };
        values.push(match p.roots {
            RootCount::Counted { unstable_roots } => unstable_roots as f64,
            RootCount::NeutralChain => f64::INFINITY,
            RootCount::Failed(_) => f64::NAN,
        });
        w.write_record([
            format!("{:.12e}", p.tau),
            format!("{:.12e}", p.beta),
            label,
            // unknown where the roots failed
            match &p.roots {
                RootCount::Counted { unstable_roots } => (*unstable_roots == 0).to_string(),
                RootCount::NeutralChain => "false".into(),
                RootCount::Failed(_) => String::new(),
            },
            kind,
            message,
        ])
        .map_err(|e| CliError::io(&csv_path, e))?;
    }
    if values.len() != total {
        return Err(CliError::Analysis(AnalysisError::from(
            CheckpointError::Incomplete {
                reason: format!("{} of {total} points of the chart", values.len()),
            },
        )));
    }
    w.flush().map_err(|e| CliError::io(&csv_path, e))?;
    let (classes, index) = count_classes(&values);
    let figure = ChartFigure {
        map: Map2D {
            q: tau.values(),
            beta: beta.values(),
            values: index,
        },
        colours: CellColours::Classes(classes),
        curves: boundary_curves(grid)?,
        title: format!(
            "Unstable roots of the pipe DDAE, q = {}, ζ = {}, φ = {}, δ = {}",
            sig4(case.q),
            sig4(case.zeta),
            sig4(case.phi),
            sig4(case.delta)
        ),
    };
    Ok((figure, histogram))
}

/// Writes the chart's CSV, PNG and SVG from its points in grid order ([`write_chart_csv`]);
/// returns the counts per label and the file list.
pub fn write_chart_points<I>(
    dir: &Path,
    name: &str,
    grid: &PipeChartGrid,
    points: I,
) -> Result<Value, CliError>
where
    I: Iterator<Item = Result<PipeChartPoint, CliError>>,
{
    let (figure, histogram) = write_chart_csv(dir, name, grid, points)?;
    figure
        .heatmap()
        .save(&file(dir, name, "png"), &file(dir, name, "svg"))?;
    Ok(object([
        ("unstable_root_counts", json!(histogram)),
        (
            "files",
            json!(["csv", "png", "svg"]
                .iter()
                .map(|e| file(dir, name, e).display().to_string())
                .collect::<Vec<_>>()),
        ),
    ]))
}

/// An error when the roots of every point of the chart failed, with the first point's error;
/// reads the checkpoint until the first computed point.
fn require_a_computed_point(index: &Index) -> Result<(), CliError> {
    let mut points = 0;
    let mut first = None;
    for record in index.records::<PipeChartPoint>() {
        let point = record
            .map_err(|e| CliError::Analysis(AnalysisError::from(e)))?
            .result;
        points += 1;
        match point.roots {
            RootCount::Failed(f) => {
                first.get_or_insert(f.message);
            }
            _ => return Ok(()),
        }
    }
    CliError::unless_some_succeeded("pipe stability chart", points, points, || first)
}

/// Writes the files of a chart whose points are in checkpoints (a run or merged shards),
/// reading the records one at a time in grid order ([`write_chart_points`]).
pub fn write_chart_indexed(
    dir: &Path,
    grid: &PipeChartGrid,
    index: &Index,
) -> Result<Value, CliError> {
    let points = index.records::<PipeChartPoint>().map(|r| {
        r.map(|r| r.result)
            .map_err(|e| CliError::Analysis(AnalysisError::from(e)))
    });
    write_chart_points(dir, &index.header.name, grid, points)
}

/// Runs the command.
pub fn run(ctx: &Context, a: Args) -> Result<String, CliError> {
    let delta = ctx.delta(None)?;
    let grid = PipeChartGrid {
        case: PipeCase {
            q: a.q,
            zeta: a.zeta,
            phi: a.phi,
            delta,
        },
        tau: Axis::parse("--tau", &a.tau, false)?,
        beta: Axis::parse("--beta", &a.beta, false)?,
    };
    let opts = RootOptions {
        nodes: a.nodes,
        max_newton: a.max_newton,
        ..RootOptions::default()
    };
    let name = format!("pipe_chart_q_{}_zeta_{}_phi_{}", a.q, a.zeta, a.phi);
    let shard = a.shard.shard()?;
    let ckpt = checkpoint_path(&a.out, &name, shard);
    let ctl = a.run.control(ckpt.clone())?;
    ensure_dir(&a.out)?;
    let run = {
        let bar = Bar::new("pipe stability chart");
        pipe_chart_checkpointed(&grid, &opts, &name, shard, &ctl, &bar)?
    };
    let index = match run {
        Outcome::Complete(index) if shard.n > 1 => {
            return Ok(shard_done_reply(ctx.format, shard, index.len(), &ckpt))
        }
        Outcome::Complete(index) => index,
        Outcome::Stopped { done, owned } => {
            return Ok(stopped_reply(ctx.format, done, owned, &ckpt))
        }
    };
    require_a_computed_point(&index)?;
    let files = write_chart_indexed(&a.out, &grid, &index)?;
    let case = grid.case;
    let omegas = crossing_frequencies(&case)?;
    let v = object([
        ("chart", json!(name)),
        ("case", json!(case)),
        ("omegas", json!(omegas)),
        (
            "grid",
            json!({"tau": grid.tau, "beta": grid.beta, "nodes": a.nodes}),
        ),
        (
            "unstable_root_counts",
            files["unstable_root_counts"].clone(),
        ),
        ("files", files["files"].clone()),
        ("checkpoint", json!(ckpt.display().to_string())),
    ]);
    if ctx.format == crate::output::Format::Table {
        return Ok(crate::table::commands::maps::pipe_chart_page(
            "Pipe DDAE stability chart in (τ, β) (Fig 8): unstable-root counts".into(),
            &v,
        )
        .render());
    }
    Ok(render(
        &v,
        ctx.format,
        "Pipe stability chart (Fig 8) written",
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use prv_analysis::pipe::PointFailure;

    #[test]
    fn failed_points_are_grey_cells_with_a_legend_entry_and_csv_errors() {
        let grid = PipeChartGrid {
            case: PipeCase {
                q: 3.0,
                zeta: 0.39,
                phi: 48.2,
                delta: 3.0,
            },
            tau: Axis::new("--tau", 0.1, 1.0, 2, false).unwrap(),
            beta: Axis::new("--beta", 1.0, 40.0, 2, false).unwrap(),
        };
        let cell = |tau: f64, beta: f64, roots: RootCount| PipeChartPoint { tau, beta, roots };
        let failure = RootCount::Failed(PointFailure {
            kind: "delay.eigen".into(),
            message: "eigenvalue computation failed".into(),
        });
        let mut points = vec![
            cell(0.1, 1.0, RootCount::Counted { unstable_roots: 0 }),
            cell(1.0, 1.0, failure),
            cell(0.1, 40.0, RootCount::Counted { unstable_roots: 2 }),
            cell(1.0, 40.0, RootCount::NeutralChain),
        ];
        let root = tempfile::tempdir().unwrap();
        let dir = root.path();
        let grey = "#A0A0A0";
        let write = |p: &[PipeChartPoint]| {
            write_chart_points(dir, "c", &grid, p.iter().cloned().map(Ok)).unwrap()
        };
        let v = write(&points);
        assert_eq!(v["unstable_root_counts"]["failed"], 1);
        assert_eq!(v["unstable_root_counts"]["infinite"], 1);
        let svg = std::fs::read_to_string(dir.join("c.svg")).unwrap();
        assert!(svg.contains(FAILED_LABEL), "legend entry");
        assert!(svg.contains(grey), "a grey cell");
        let csv = std::fs::read_to_string(dir.join("c.csv")).unwrap();
        assert!(csv.contains(",failed,,delay.eigen,eigenvalue computation failed"));
        // without failed points: neither
        points[1] = cell(1.0, 1.0, RootCount::Counted { unstable_roots: 0 });
        write(&points);
        let svg = std::fs::read_to_string(dir.join("c.svg")).unwrap();
        assert!(!svg.contains(FAILED_LABEL) && !svg.contains(grey));
        // a chart missing points is an error, not a figure with holes
        let short = write_chart_points(dir, "c", &grid, points[..3].iter().cloned().map(Ok));
        assert!(short.is_err());
    }
}
