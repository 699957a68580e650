//! `prv safety-map --zeta Z --q A:B:N --beta A:B:N [--log-beta]`: the emergency-opening map over
//! (q, β): CSV, PNG, SVG and a JSON summary.

use super::chart::boundary_curves;
use super::{ensure_dir, file, write_json, Bar, Context};
use crate::error::CliError;
use crate::output::{object, render, Format};
use crate::plot::{CellColours, Heatmap};
use plotters::style::RGBColor;
use prv_analysis::safety::PipeParameters;
use prv_analysis::{
    emergency_map, Axis, EmergencyMap, Map2D, MapOptions, SteadyClass, SteadyOptions,
};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// Arguments of `prv safety-map`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Damping ratio ζ [-].
    #[arg(long)]
    zeta: f64,
    /// Flow-rate axis A:B:N [-].
    #[arg(long = "q", default_value = "0.5:12:24")]
    q: String,
    /// Stiffness axis A:B:N [-].
    #[arg(long = "beta", default_value = "0.1:15:24")]
    beta: String,
    /// Logarithmic β axis.
    #[arg(long)]
    log_beta: bool,
    /// Simulation time per point (dimensionless; first half discarded) [-].
    #[arg(long, default_value_t = 1000.0)]
    t_run: f64,
    /// With a downstream pipe: the delay τ [-] (needs --phi); the DDAE of Eqs 34–37 from the
    /// valve closed at the set pressure with the pipe at rest.
    #[arg(long, requires = "phi")]
    tau: Option<f64>,
    /// Pipe parameter φ [-] (Eq 38; needs --tau).
    #[arg(long, requires = "tau")]
    phi: Option<f64>,
    /// Output folder.
    #[arg(long, default_value = "out")]
    out: PathBuf,
}

/// Class colours, indexed as [`class_index`].
pub fn class_colours() -> Vec<(String, RGBColor)> {
    vec![
        ("equilibrium".into(), RGBColor(140, 205, 140)),
        ("oscillation (no impacts)".into(), RGBColor(120, 160, 230)),
        (
            "chatter (periodic, impacts)".into(),
            RGBColor(235, 140, 130),
        ),
        ("irregular (no period)".into(), RGBColor(150, 60, 130)),
    ]
}

fn class_index(c: Option<SteadyClass>) -> f64 {
    match c {
        Some(SteadyClass::Equilibrium) => 0.0,
        Some(SteadyClass::Oscillation) => 1.0,
        Some(SteadyClass::Chatter) => 2.0,
        Some(SteadyClass::Irregular) => 3.0,
        None => -1.0,
    }
}

fn write_csv(path: &Path, m: &EmergencyMap) -> Result<(), CliError> {
    let mut w = csv::Writer::from_path(path).map_err(|e| CliError::io(path, e))?;
    w.write_record([
        "q",
        "beta",
        "class",
        "safe",
        "linearly_stable",
        "settled",
        "y1_min",
        "y1_max",
        "impacts",
        "period",
        "steps",
        "error",
    ])
    .map_err(|e| CliError::io(path, e))?;
    for p in &m.points {
        let s = p.steady.as_ref();
        w.write_record([
            format!("{:.9e}", p.q),
            format!("{:.9e}", p.beta),
            p.class.map(|c| c.name()).unwrap_or("failed").to_string(),
            p.safe.to_string(),
            p.linearly_stable.map(|b| b.to_string()).unwrap_or_default(),
            s.map(|s| s.settled.to_string()).unwrap_or_default(),
            s.map(|s| format!("{:.9e}", s.y1_min)).unwrap_or_default(),
            s.map(|s| format!("{:.9e}", s.y1_max)).unwrap_or_default(),
            s.map(|s| s.impacts.to_string()).unwrap_or_default(),
            s.and_then(|s| s.period.map(|x| format!("{x:.9e}")))
                .unwrap_or_default(),
            s.map(|s| s.stats.steps.to_string()).unwrap_or_default(),
            p.error.clone().unwrap_or_default(),
        ])
        .map_err(|e| CliError::io(path, e))?;
    }
    w.flush().map_err(|e| CliError::io(path, e))
}

/// Writes the map's CSV, JSON, PNG and SVG; returns the summary JSON with the file list.
pub fn write_map(
    dir: &Path,
    name: &str,
    m: &EmergencyMap,
    log_beta: bool,
    marker: Option<(f64, f64, String)>,
    boundary: bool,
) -> Result<Value, CliError> {
    ensure_dir(dir)?;
    write_csv(&file(dir, name, "csv"), m)?;
    let grid = Map2D {
        q: m.q.clone(),
        beta: m.beta.clone(),
        values: m.points.iter().map(|p| class_index(p.class)).collect(),
    };
    let qa = Axis::new(
        "--q",
        m.q[0],
        *m.q.last().unwrap_or(&m.q[0]),
        m.q.len().max(2),
        false,
    );
    let mut curves = Vec::new();
    if let (Ok(qa), true) = (qa, boundary) {
        curves = boundary_curves(
            &qa,
            m.zeta,
            m.delta,
            RGBColor(0, 0, 0),
            &format!("stability boundary ζ_min = {:.4}", m.zeta),
        )?;
    }
    Heatmap {
        title: match m.pipe {
            None => format!(
                "Emergency opening y = (0, 0, δ): steady state, ζ = {}, δ = {}",
                (m.zeta * 1e4).round() / 1e4,
                m.delta
            ),
            Some(pp) => format!(
                "Emergency opening with pipe (τ = {}, φ = {}): ζ = {}, δ = {}",
                pp.tau,
                pp.phi,
                (m.zeta * 1e4).round() / 1e4,
                m.delta
            ),
        },
        map: &grid,
        log_beta,
        colours: CellColours::Classes(class_colours()),
        curves,
        marker,
    }
    .save(&file(dir, name, "png"), &file(dir, name, "svg"))?;
    let summary = m.summary();
    let v = object([
        ("zeta", json!(m.zeta)),
        ("delta", json!(m.delta)),
        ("summary", json!(summary)),
        (
            "grid",
            json!(m
                .points
                .iter()
                .map(|p| json!({"q": p.q, "beta": p.beta,
                    "class": p.class.map(|c| c.name()), "safe": p.safe,
                    "linearly_stable": p.linearly_stable, "error": p.error}))
                .collect::<Vec<_>>()),
        ),
        (
            "files",
            json!(["csv", "json", "png", "svg"]
                .iter()
                .map(|e| file(dir, name, e).display().to_string())
                .collect::<Vec<_>>()),
        ),
    ]);
    write_json(&file(dir, name, "json"), &v)?;
    Ok(v)
}

/// Runs the command.
pub fn run(ctx: &Context, a: Args) -> Result<String, CliError> {
    let delta = ctx.delta(None)?;
    let q = Axis::parse("--q", &a.q, false)?;
    let beta = Axis::parse("--beta", &a.beta, a.log_beta)?;
    let opts = MapOptions {
        steady: SteadyOptions {
            t_run: a.t_run,
            ..SteadyOptions::default()
        },
        pipe: match (a.tau, a.phi) {
            (Some(tau), Some(phi)) => Some(PipeParameters { tau, phi }),
            _ => None,
        },
    };
    let m = {
        let bar = Bar::new("emergency-opening map");
        emergency_map(a.zeta, delta, &q, &beta, &opts, &bar)?
    };
    let name = match opts.pipe {
        Some(pp) => format!("safety_map_zeta_{}_tau_{}_phi_{}", a.zeta, pp.tau, pp.phi),
        None => format!("safety_map_zeta_{}", a.zeta),
    };
    let v = write_map(&a.out, &name, &m, a.log_beta, None, opts.pipe.is_none())?;
    let title = format!("Emergency-opening map at ζ = {}, δ = {delta}", a.zeta);
    if ctx.format == Format::Table {
        let short = object([
            ("summary", v["summary"].clone()),
            ("files", v["files"].clone()),
        ]);
        return Ok(render(&short, ctx.format, &title));
    }
    if ctx.format == Format::Csv {
        return Ok(render(&v["grid"], ctx.format, &title));
    }
    Ok(render(&v, ctx.format, &title))
}
