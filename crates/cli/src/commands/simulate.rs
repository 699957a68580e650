//! `prv simulate --q Q --beta B --zeta Z [--from emergency|equilibrium] [--t-end T]`: one
//! simulation of the vessel–valve model with impacts: the time series as CSV and a figure, and
//! the classified steady state (last half of the run) as the summary.

use super::{ensure_dir, file, Context};
use crate::error::CliError;
use crate::options;
use crate::output::{object, render, sig4};
use crate::plot::{Diagram, Series, Style};
use plotters::style::RGBColor;
use prv_analysis::{
    steady_state, steady_state_pipe, time_series, time_series_pipe, Progress, SteadyOptions,
};
use prv_model::closed_form::pipe::pipe_equilibrium;
use prv_model::closed_form::vessel_valve::equilibrium;
use prv_model::valve::point::{PipeValues, ValveValues};
use prv_model::{PipePoint, ValvePoint};
use prv_model::{VesselValve, VesselValvePipe};
use serde_json::json;
use std::path::PathBuf;

/// Initial state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum From {
    /// The emergency opening y = (0, 0, δ).
    Emergency,
    /// The equilibrium with the lift raised by 15 %.
    Equilibrium,
}

/// Arguments of `prv simulate`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Flow rate q [-].
    #[arg(long, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    q: f64,
    /// Stiffness β [-].
    #[arg(long, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    beta: f64,
    /// Damping ratio ζ [-].
    #[arg(long, value_parser = options::ZETA, allow_hyphen_values = true)]
    zeta: f64,
    /// Initial state.
    #[arg(long, value_enum, default_value_t = From::Emergency)]
    from: From,
    /// End time (dimensionless) [-].
    #[arg(long, default_value_t = 1000.0, value_parser = options::TIME, allow_hyphen_values = true)]
    t_end: f64,
    /// With a downstream pipe: the delay τ [-] (needs --phi): the DDAE of Eqs 34–37; the
    /// emergency opening then has the valve closed at the set pressure and the pipe at rest.
    #[arg(long, requires = "phi", value_parser = options::DELAY, allow_hyphen_values = true)]
    tau: Option<f64>,
    /// Pipe parameter φ [-] (Eq 38; needs --tau).
    #[arg(long, requires = "tau", value_parser = options::POSITIVE, allow_hyphen_values = true)]
    phi: Option<f64>,
    /// Samples in the CSV.
    #[arg(long, default_value_t = 20000, value_parser = options::SAMPLES, allow_hyphen_values = true)]
    samples: usize,
    /// Output folder.
    #[arg(long, default_value = "out")]
    out: PathBuf,
}

/// Writes the time series (rows `t, y1, y2, y3, mode`) as CSV.
fn write_series(path: &std::path::Path, rows: &[[f64; 5]]) -> Result<(), CliError> {
    let io = |e: csv::Error| CliError::io(path, e);
    let mut w = csv::Writer::from_path(path).map_err(io)?;
    w.write_record(["t", "y1", "y2", "y3", "mode"])
        .map_err(io)?;
    for r in rows {
        w.write_record([
            format!("{:.9e}", r[0]),
            format!("{:.12e}", r[1]),
            format!("{:.12e}", r[2]),
            format!("{:.12e}", r[3]),
            format!("{}", r[4] as usize),
        ])
        .map_err(io)?;
    }
    w.flush().map_err(|e| CliError::io(path, e))
}

/// Runs the command.
pub fn run(ctx: &Context, a: Args) -> Result<String, CliError> {
    let delta = ctx.delta(None)?;
    let point = ValvePoint::new(ValveValues {
        zeta: a.zeta,
        delta,
        beta: a.beta,
        q: a.q,
    })?;
    let p = VesselValve::parameters(&point);
    let x0 = match a.from {
        From::Emergency => VesselValve::emergency_opening(delta),
        From::Equilibrium => {
            let e = equilibrium(&point)?;
            [1.15 * e.y1, 0.0, e.y3]
        }
    };
    let o = SteadyOptions {
        t_run: a.t_end,
        max_extensions: 0,
        ..SteadyOptions::default()
    };
    let model = o.model()?;
    let n = a.samples.max(2);
    // two runs: the classified steady state and the sampled time series
    let bar = super::Bar::new("simulate");
    bar.add_total(2);
    let (s, (rows, impacts)) = match (a.tau, a.phi) {
        (Some(tau), Some(phi)) => {
            let pm = VesselValvePipe { seat: model.seat };
            let pipe = PipeValues {
                tau,
                phi,
                stiffness: None,
            };
            let pipe_point = PipePoint::new(point, pipe)?;
            let pp = VesselValvePipe::parameters(&pipe_point)?;
            let e = pipe_equilibrium(&pipe_point)?;
            let from = a.from;
            let hist = move |t: f64, out: &mut [f64]| match from {
                From::Emergency => out[..4].copy_from_slice(&[0.0, 0.0, delta, 0.0]),
                From::Equilibrium => {
                    let y1 = if t < 0.0 {
                        e.valve.y1
                    } else {
                        1.15 * e.valve.y1
                    };
                    out[..4].copy_from_slice(&[y1, 0.0, e.valve.y3, e.f]);
                }
            };
            let s = steady_state_pipe(&pm, &pp, &hist, &o)?;
            bar.advance(1);
            (s, time_series_pipe(&pm, &pp, &hist, a.t_end, n, &o)?)
        }
        _ => {
            let s = steady_state(&model, &p, x0, &o)?;
            bar.advance(1);
            (s, time_series(&model, &p, x0, a.t_end, n, &o)?)
        }
    };
    bar.advance(1);
    drop(bar);
    let dir = &a.out;
    ensure_dir(dir)?;
    let name = match (a.tau, a.phi) {
        (Some(t), Some(f)) => format!(
            "simulate_q_{}_beta_{}_zeta_{}_tau_{t}_phi_{f}",
            a.q, a.beta, a.zeta
        ),
        _ => format!("simulate_q_{}_beta_{}_zeta_{}", a.q, a.beta, a.zeta),
    };
    write_series(&file(dir, &name, "csv"), &rows)?;
    let stride = (rows.len() / 5000).max(1);
    Diagram {
        title: format!(
            "Valve lift, q = {}, β = {}, ζ = {}, δ = {}{}: {} ({} impacts)",
            sig4(a.q),
            sig4(a.beta),
            sig4(a.zeta),
            sig4(delta),
            match (a.tau, a.phi) {
                (Some(t), Some(f)) => format!(", τ = {}, φ = {}", sig4(t), sig4(f)),
                _ => String::new(),
            },
            s.class.name(),
            impacts.len()
        ),
        x_desc: "dimensionless time T [-]".into(),
        y_desc: "valve lift y1 [-]".into(),
        series: vec![Series {
            label: "valve lift y1(T)".into(),
            points: rows.iter().step_by(stride).map(|r| (r[0], r[1])).collect(),
            color: RGBColor(30, 80, 200),
            style: Style::Line,
        }],
        bands: Vec::new(),
        y_range: None,
    }
    .save(&file(dir, &name, "png"), &file(dir, &name, "svg"))?;
    let v = object([
        ("class", json!(s.class.name())),
        ("settled", json!(s.settled)),
        ("y1_min", json!(s.y1_min)),
        ("y1_max", json!(s.y1_max)),
        ("impacts", json!(s.impacts)),
        ("period", json!(s.period)),
        ("impacts_total", json!(impacts.len())),
        ("steps", json!(s.stats.steps)),
        (
            "files",
            json!(["csv", "png", "svg"]
                .iter()
                .map(|e| file(dir, &name, e).display().to_string())
                .collect::<Vec<_>>()),
        ),
    ]);
    let title = "Simulation of the vessel–valve model with impacts (steady part: last half)";
    if ctx.format == crate::output::Format::Table {
        return Ok(crate::table::commands::simulate::page(
            format!(
                "Simulation with impacts at q = {}, β = {}, ζ = {}, δ = {}{}, T in [0, {}]",
                a.q,
                a.beta,
                a.zeta,
                delta,
                match (a.tau, a.phi) {
                    (Some(t), Some(f)) => format!(", pipe τ = {t}, φ = {f}"),
                    _ => String::new(),
                },
                a.t_end
            ),
            &v,
        )
        .render());
    }
    Ok(render(&v, ctx.format, title))
}
