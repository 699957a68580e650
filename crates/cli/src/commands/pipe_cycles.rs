//! `prv pipe-cycles --q Q --tau T --zeta Z --phi P [--stiffness S]`: the limit-cycle branch in β
//! of the vessel–valve–pipe system born at its first delayed Hopf point (Fig 10), by collocation
//! of the DDAE (Eqs 34–37) or of the S-model (Eqs 40–43), with Floquet multipliers and their
//! accuracy check (the residual of the trivial mode; `--refine` recomputes the cycles that fail
//! it on refined meshes), folds and the grazing point.

use super::{ensure_dir, file, Context, StepProgress};
use crate::error::CliError;
use crate::options;
use crate::output::{render, sig4};
use crate::plot::{branch_series, BranchPoint, Diagram, Series, Style, BRANCH_COLOURS};
use plotters::style::RGBColor;
use prv_analysis::pipe::PipeCase;
use prv_analysis::pipe_cycles::{
    pipe_cycles_watched, PipeCycleOptions, PipeCycleReport, REFINED_DEGREE,
};
use serde_json::json;
use std::path::PathBuf;

/// Arguments of `prv pipe-cycles`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Dimensionless flow rate q [-].
    #[arg(long, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    q: f64,
    /// Dimensionless pipe delay τ [-].
    #[arg(long, value_parser = options::DELAY, allow_hyphen_values = true)]
    tau: f64,
    /// Damping ratio ζ [-].
    #[arg(long, value_parser = options::ZETA, allow_hyphen_values = true)]
    zeta: f64,
    /// Pipe parameter φ (Eq 38) [-].
    #[arg(long, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    phi: f64,
    /// Artificial stiffness S: continue the cycles of the DDE of Eqs 40–43 instead of the DDAE.
    #[arg(long, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    stiffness: Option<f64>,
    /// Lower end of the β range (Hopf search and branch bound) [-].
    #[arg(long, default_value_t = PipeCycleOptions::default().beta_min, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    beta_min: f64,
    /// Upper end of the β range [-].
    #[arg(long, default_value_t = PipeCycleOptions::default().beta_max, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    beta_max: f64,
    /// Collocation intervals NTST.
    #[arg(long, default_value_t = PipeCycleOptions::default().ntst, value_parser = options::MESH_INTERVALS, allow_hyphen_values = true)]
    ntst: usize,
    /// Collocation points per interval NCOL (2 to 7).
    #[arg(long, default_value_t = PipeCycleOptions::default().ncol, value_parser = options::COLLOCATION_POINTS, allow_hyphen_values = true)]
    ncol: usize,
    /// Maximum number of branch steps.
    #[arg(long, default_value_t = PipeCycleOptions::default().max_steps, value_parser = options::CONTINUATION_STEPS, allow_hyphen_values = true)]
    max_steps: usize,
    /// Verify the branch: recompute every cycle whose trivial-mode residual exceeds 1e-6 (and on
    /// which the valve flow does not reverse) at degree 7, then on locally refined meshes (up to
    /// 400 intervals), and locate each fold again on meshes of 2, 4, … times NTST intervals (up
    /// to 800) until it moves by at most 1e-7.
    #[arg(long)]
    refine: bool,
    /// Output folder for `pipe_cycles_q_Q_tau_T[_S_S].{json,png,svg}`.
    #[arg(long, default_value = "out")]
    out: PathBuf,
}

impl Args {
    /// Checks the options against each other (each option's own range is checked when it is parsed).
    fn validate(&self) -> Result<(), CliError> {
        options::order("--beta-min", self.beta_min, "--beta-max", self.beta_max)
    }
}

/// The branch diagram: lift min/max against β, stable solid, unstable dashed, with the Hopf point,
/// the folds and the grazing point (also drawn by the report's Fig 10).
pub(super) fn diagram(r: &PipeCycleReport) -> Diagram {
    let mut series = Vec::new();
    let y1_eq = r.case.equilibrium().map(|w| w[0]).unwrap_or(f64::NAN);
    series.extend(branch_series(
        &r.points
            .iter()
            .map(|p| BranchPoint {
                x: p.beta,
                y1_min: p.y1_min,
                y1_max: p.y1_max,
                stable: p.stable,
            })
            .collect::<Vec<_>>(),
        "cycle y1 min/max",
        BRANCH_COLOURS,
    ));
    series.push(Series {
        label: format!("Hopf point ({})", r.hopf.kind),
        points: vec![(r.hopf.beta, y1_eq)],
        color: RGBColor(0, 140, 0),
        style: Style::Crosses,
    });
    if !r.folds.is_empty() {
        series.push(Series {
            label: "fold of cycles".into(),
            points: r
                .folds
                .iter()
                .flat_map(|f| [(f.beta, f.y1_min), (f.beta, f.y1_max)])
                .collect(),
            color: RGBColor(150, 0, 150),
            style: Style::Crosses,
        });
    }
    if !r.grazing.is_empty() {
        series.push(Series {
            label: "grazing (y1 min = 0)".into(),
            points: r.grazing.iter().map(|g| (g.beta, 0.0)).collect(),
            color: RGBColor(230, 120, 0),
            style: Style::Crosses,
        });
    }
    let model = match r.stiffness {
        None => "DDAE".to_string(),
        Some(s) => format!("S-model, S = {s}"),
    };
    Diagram {
        title: format!(
            "Pipe limit cycles ({model}), q = {}, τ = {}, ζ = {}, φ = {}",
            sig4(r.case.q),
            sig4(r.tau),
            sig4(r.case.zeta),
            sig4(r.case.phi)
        ),
        x_desc: "dimensionless stiffness β [-]".into(),
        y_desc: "valve lift y1 [-]".into(),
        series,
        bands: Vec::new(),
        y_range: None,
    }
}

/// Runs the command.
pub fn run(ctx: &Context, a: Args) -> Result<String, CliError> {
    a.validate()?;
    let delta = ctx.delta(None)?;
    let case = PipeCase {
        q: a.q,
        zeta: a.zeta,
        phi: a.phi,
        delta,
    };
    let o = PipeCycleOptions {
        tau: a.tau,
        stiffness: a.stiffness,
        beta_min: a.beta_min,
        beta_max: a.beta_max,
        ntst: a.ntst,
        ncol: a.ncol,
        max_steps: a.max_steps,
        refinement: a.refine.then(|| prv_continuation::MeshRefinement {
            raise_degree: Some(REFINED_DEGREE),
            ..Default::default()
        }),
        ..PipeCycleOptions::default()
    };
    let progress = StepProgress::start(&format!("pipe cycles q = {}, τ = {}", a.q, a.tau));
    let r = pipe_cycles_watched(&case, &o, &progress)?;
    progress.finish(false);
    ensure_dir(&a.out)?;
    let name = match a.stiffness {
        None => format!("pipe_cycles_q_{}_tau_{}", a.q, a.tau),
        Some(s) => format!("pipe_cycles_q_{}_tau_{}_S_{s}", a.q, a.tau),
    };
    let json_path = file(&a.out, &name, "json");
    let value = json!(r);
    std::fs::write(
        &json_path,
        serde_json::to_string_pretty(&value).unwrap_or_default(),
    )
    .map_err(|e| CliError::io(&json_path, e))?;
    let (png, svg) = (file(&a.out, &name, "png"), file(&a.out, &name, "svg"));
    diagram(&r).save(&png, &svg)?;
    let title = format!(
        "Cycle branch from the {} Hopf point β = {:.10} at q = {}, τ = {}: {} points, {} folds, {} grazing, max |μ_trivial − 1| = {:.1e}, max trivial-mode residual = {:.1e} ({} points above 1e-6) (written to {})",
        r.hopf.kind,
        r.hopf.beta,
        a.q,
        a.tau,
        r.points.len(),
        r.folds.len(),
        r.grazing.len(),
        r.diagnostics.max_trivial_multiplier_error,
        r.diagnostics.max_eigen_residual,
        r.diagnostics.unverified_points,
        a.out.display()
    );
    if ctx.format == crate::output::Format::Json {
        return Ok(render(&value, ctx.format, &title));
    }
    if ctx.format == crate::output::Format::Table {
        return Ok(crate::table::commands::pipe::pipe_cycles_page(
            format!(
                "Limit cycles of the pipe DDAE from the Hopf point in β, q = {}, τ = {}, ζ = {}, φ = {}, δ = {}",
                a.q, a.tau, a.zeta, a.phi, case.delta
            ),
            &value,
            &[json_path, png, svg],
        )
        .render());
    }
    let rows: Vec<_> = r
        .points
        .iter()
        .map(|p| {
            json!({"beta": p.beta, "period": p.period, "y1_min": p.y1_min, "y1_max": p.y1_max,
                   "stable": p.stable, "stability": p.stability,
                   "trivial_multiplier_error": p.trivial_multiplier_error,
                   "eigen_residual": p.eigen_residual, "verified": p.verified})
        })
        .collect();
    Ok(render(&json!(rows), ctx.format, &title))
}
