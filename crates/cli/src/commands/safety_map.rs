//! `prv safety-map --zeta Z --q A:B:N --beta A:B:N [--log-beta]`: the emergency-opening map over
//! (q, β): CSV, PNG, SVG and a JSON summary.

use super::chart::boundary_curves;
use super::{ensure_dir, file, write_json, Bar, Context};
use crate::error::CliError;
use crate::output::{object, render, Format};
use crate::plot::{CellColours, Heatmap};
use plotters::style::RGBColor;
use prv_analysis::checkpoint::{RunControl, Shard};
use prv_analysis::safety::PipeParameters;
use prv_analysis::{
    emergency_map_checkpointed, Axis, EmergencyMap, Map2D, MapGrid, MapOptions, MapRun,
    SteadyClass, SteadyOptions,
};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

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
    /// Continue the checkpoint in the output folder (`NAME.checkpoint.jsonl`): points already
    /// there are skipped; its grid and options must match. Without it a new checkpoint starts.
    #[arg(long)]
    resume: bool,
    /// Compute only shard K of N (the points with index mod N = K−1) into
    /// `NAME.shard-K-of-N.checkpoint.jsonl`; `prv merge` combines the shards.
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// Start no new point after this many seconds; the checkpoint stays resumable.
    #[arg(long)]
    max_seconds: Option<f64>,
}

/// The checkpoint file of a run (`NAME.checkpoint.jsonl`, or per shard).
pub fn checkpoint_path(dir: &Path, name: &str, shard: Shard) -> PathBuf {
    if shard.n == 1 {
        dir.join(format!("{name}.checkpoint.jsonl"))
    } else {
        dir.join(format!(
            "{name}.shard-{}-of-{}.checkpoint.jsonl",
            shard.k, shard.n
        ))
    }
}

/// Renders the result of a map (or of merged shards) as `prv safety-map` prints it.
pub fn render_map(v: &Value, format: Format, title: &str) -> String {
    if format == Format::Table {
        let short = object([
            ("summary", v["summary"].clone()),
            ("files", v["files"].clone()),
        ]);
        return render(&short, format, title);
    }
    if format == Format::Csv {
        return render(&v["grid"], format, title);
    }
    render(v, format, title)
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
        x_label: None,
        colours: CellColours::Classes({
            // failed points are drawn grey (the error is in the CSV and JSON); say so
            let mut c = class_colours();
            if m.points.iter().any(|p| p.class.is_none()) {
                c.push(("failed (error in the CSV)".into(), RGBColor(160, 160, 160)));
            }
            c
        }),
        curves,
        marker,
    }
    .save(&file(dir, name, "png"), &file(dir, name, "svg"))?;
    let summary = m.summary();
    let mut v = object([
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
        // in the file, names relative to its folder: a run, a resumed run and merged shards
        // written to different folders give byte-identical files
        (
            "files",
            json!(["csv", "json", "png", "svg"]
                .iter()
                .map(|e| format!("{name}.{e}"))
                .collect::<Vec<_>>()),
        ),
    ]);
    write_json(&file(dir, name, "json"), &v)?;
    v["files"] = json!(["csv", "json", "png", "svg"]
        .iter()
        .map(|e| file(dir, name, e).display().to_string())
        .collect::<Vec<_>>());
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
            ..SteadyOptions::emergency_map()
        },
        pipe: match (a.tau, a.phi) {
            (Some(tau), Some(phi)) => Some(PipeParameters { tau, phi }),
            _ => None,
        },
    };
    let shard = match &a.shard {
        Some(s) => Shard::parse(s).map_err(prv_analysis::AnalysisError::from)?,
        None => Shard::WHOLE,
    };
    let deadline = match a.max_seconds {
        Some(s) if s.is_finite() && s >= 0.0 => {
            Some(Instant::now() + Duration::from_secs_f64(s.min(1e9)))
        }
        Some(s) => {
            return Err(prv_analysis::AnalysisError::InvalidOption {
                name: "--max-seconds".into(),
                value: s,
                requirement: "must be finite and >= 0".into(),
            }
            .into())
        }
        None => None,
    };
    let name = match opts.pipe {
        Some(pp) => format!("safety_map_zeta_{}_tau_{}_phi_{}", a.zeta, pp.tau, pp.phi),
        None => format!("safety_map_zeta_{}", a.zeta),
    };
    ensure_dir(&a.out)?;
    let ckpt = checkpoint_path(&a.out, &name, shard);
    let grid = MapGrid {
        zeta: a.zeta,
        delta,
        q,
        beta,
        pipe: opts.pipe,
    };
    let ctl = RunControl {
        path: ckpt.clone(),
        resume: a.resume,
        deadline,
    };
    let run = {
        let bar = Bar::new("emergency-opening map");
        emergency_map_checkpointed(&grid, &opts, &name, shard, &ctl, &bar)?
    };
    let m = match run {
        MapRun::Complete(m) => m,
        MapRun::ShardDone { points } => {
            let v = object([
                ("complete", json!(true)),
                ("shard", json!(format!("{}/{}", shard.k, shard.n))),
                ("points", json!(points)),
                ("checkpoint", json!(ckpt.display().to_string())),
            ]);
            return Ok(render(
                &v,
                ctx.format,
                "Shard done; combine the shards with `prv merge`",
            ));
        }
        MapRun::Stopped { done, owned } => {
            let v = object([
                ("complete", json!(false)),
                ("done", json!(done)),
                ("points", json!(owned)),
                ("checkpoint", json!(ckpt.display().to_string())),
            ]);
            return Ok(render(
                &v,
                ctx.format,
                "Stopped by --max-seconds; rerun with --resume to continue",
            ));
        }
    };
    let v = write_map(&a.out, &name, &m, a.log_beta, None, opts.pipe.is_none())?;
    let title = format!("Emergency-opening map at ζ = {}, δ = {delta}", a.zeta);
    Ok(render_map(&v, ctx.format, &title))
}
