//! `prv safety-map --zeta Z --q A:B:N --beta A:B:N [--log-beta]`: the emergency-opening map over
//! (q, β): CSV, PNG, SVG and a JSON summary.

use super::chart::boundary_curves;
use super::run_args::{checkpoint_path, shard_done_reply, stopped_reply, RunArgs, ShardArgs};
use super::{ensure_dir, file, Bar, Context};
use crate::error::CliError;
use crate::options;
use crate::output::{object, render, sig4};
use crate::plot::{CellColours, Cells, Heatmap};
use plotters::style::RGBColor;
use prv_analysis::runs::{CheckpointError, Index};
use prv_analysis::safety::{MapSummary, PipeParameters};
use prv_analysis::{
    emergency_map_checkpointed, AnalysisError, Axis, EmergencyMap, MapGrid, MapOptions, MapPoint,
    MapRun, SteadyClass, SteadyOptions,
};
use serde_json::{json, Value};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Arguments of `prv safety-map`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Damping ratio ζ [-].
    #[arg(long, value_parser = options::ZETA, allow_hyphen_values = true)]
    zeta: f64,
    /// Flow-rate axis A:B:N [-].
    #[arg(long = "q", default_value = "0.5:12:24", value_parser = options::AxisText(options::POSITIVE), allow_hyphen_values = true)]
    q: String,
    /// Stiffness axis A:B:N [-].
    #[arg(long = "beta", default_value = "0.1:15:24", value_parser = options::AxisText(options::POSITIVE), allow_hyphen_values = true)]
    beta: String,
    /// Logarithmic β axis.
    #[arg(long)]
    log_beta: bool,
    /// Simulation time per point (dimensionless; first half discarded) [-].
    #[arg(long, default_value_t = SteadyOptions::emergency_map().t_run, value_parser = options::TIME, allow_hyphen_values = true)]
    t_run: f64,
    /// With a downstream pipe: the delay τ [-] (needs --phi); the DDAE of Eqs 34–37 from the
    /// valve closed at the set pressure with the pipe at rest.
    #[arg(long, requires = "phi", value_parser = options::DELAY, allow_hyphen_values = true)]
    tau: Option<f64>,
    /// Pipe parameter φ [-] (Eq 38; needs --tau).
    #[arg(long, requires = "tau", value_parser = options::POSITIVE, allow_hyphen_values = true)]
    phi: Option<f64>,
    /// Output folder.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    #[command(flatten)]
    run: RunArgs,
    #[command(flatten)]
    shard: ShardArgs,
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

/// Legend entry of failed points.
pub const FAILED_LABEL: &str = "failed (error in the CSV)";
/// Colour of failed points.
pub const FAILED_COLOUR: RGBColor = RGBColor(160, 160, 160);

fn class_index(c: Option<SteadyClass>) -> i8 {
    match c {
        Some(SteadyClass::Equilibrium) => 0,
        Some(SteadyClass::Oscillation) => 1,
        Some(SteadyClass::Chatter) => 2,
        Some(SteadyClass::Irregular) => 3,
        None => -1,
    }
}

const CSV_HEADER: [&str; 12] = [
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
];

fn csv_row(p: &MapPoint) -> [String; 12] {
    let s = p.steady.as_ref();
    [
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
    ]
}

/// What the files of a map say besides its points.
pub struct MapFrame<'a> {
    /// Damping ratio.
    pub zeta: f64,
    /// Set pressure.
    pub delta: f64,
    /// q values (index `i`).
    pub q: &'a [f64],
    /// β values (index `j`); point `j * q.len() + i`.
    pub beta: &'a [f64],
    /// The pipe, if any.
    pub pipe: Option<PipeParameters>,
}

/// The map's class per cell, one byte each (what the heat map draws).
struct ClassCells<'a> {
    q: &'a [f64],
    beta: &'a [f64],
    class: Vec<i8>,
}

impl Cells for ClassCells<'_> {
    fn q(&self) -> &[f64] {
        self.q
    }
    fn beta(&self) -> &[f64] {
        self.beta
    }
    fn at(&self, i: usize, j: usize) -> f64 {
        f64::from(self.class[j * self.q.len() + i])
    }
}

/// Writes the map's CSV, JSON, PNG and SVG from its points in grid order, one point at a time
/// (held: one class byte per cell for the figures and the counts); returns the summary JSON
/// with the file list (not the points: they are in the files).
pub fn write_map_points<I>(
    dir: &Path,
    name: &str,
    frame: &MapFrame<'_>,
    points: I,
    log_beta: bool,
    marker: Option<(f64, f64, String)>,
    boundary: bool,
) -> Result<Value, CliError>
where
    I: Iterator<Item = Result<MapPoint, CliError>>,
{
    ensure_dir(dir)?;
    let (csv_path, json_path) = (file(dir, name, "csv"), file(dir, name, "json"));
    let mut csv = csv::Writer::from_path(&csv_path).map_err(|e| CliError::io(&csv_path, e))?;
    csv.write_record(CSV_HEADER)
        .map_err(|e| CliError::io(&csv_path, e))?;
    let jf = std::fs::File::create(&json_path).map_err(|e| CliError::io(&json_path, e))?;
    let mut json = std::io::BufWriter::new(jf);
    let jerr = |e: std::io::Error| CliError::io(&json_path, e);
    write!(
        json,
        "{{\n  \"zeta\": {},\n  \"delta\": {},\n  \"grid\": [",
        json!(frame.zeta),
        json!(frame.delta)
    )
    .map_err(jerr)?;
    let total = frame.q.len() * frame.beta.len();
    let mut cells = ClassCells {
        q: frame.q,
        beta: frame.beta,
        class: Vec::with_capacity(total),
    };
    let mut summary = MapSummary::default();
    for p in points {
        let p = p?;
        csv.write_record(csv_row(&p))
            .map_err(|e| CliError::io(&csv_path, e))?;
        let row = json!({"q": p.q, "beta": p.beta,
            "class": p.class.map(|c| c.name()), "safe": p.safe,
            "linearly_stable": p.linearly_stable, "error": p.error});
        let sep = if cells.class.is_empty() { "" } else { "," };
        write!(json, "{sep}\n    {row}").map_err(jerr)?;
        cells.class.push(class_index(p.class));
        summary.add(&p);
    }
    if cells.class.len() != total {
        return Err(CliError::Analysis(AnalysisError::from(
            CheckpointError::Incomplete {
                reason: format!("{} of {total} points of the map", cells.class.len()),
            },
        )));
    }
    csv.flush().map_err(|e| CliError::io(&csv_path, e))?;
    let files = |f: &dyn Fn(&str) -> String| {
        json!(["csv", "json", "png", "svg"]
            .iter()
            .map(|e| f(e))
            .collect::<Vec<_>>())
    };
    // in the file, names relative to its folder: a run, a resumed run and merged shards
    // written to different folders give byte-identical files
    write!(
        json,
        "\n  ],\n  \"summary\": {},\n  \"files\": {}\n}}",
        json!(summary),
        files(&|e| format!("{name}.{e}"))
    )
    .map_err(jerr)?;
    json.flush().map_err(jerr)?;
    drop(json);
    let qa = Axis::new(
        "--q",
        frame.q[0],
        *frame.q.last().unwrap_or(&frame.q[0]),
        frame.q.len().max(2),
        false,
    );
    let mut curves = Vec::new();
    if let (Ok(qa), true) = (qa, boundary) {
        curves = boundary_curves(
            &qa,
            frame.zeta,
            frame.delta,
            RGBColor(0, 0, 0),
            &format!("stability boundary ζ_min = {}", sig4(frame.zeta)),
        )?;
    }
    let zeta = sig4(frame.zeta);
    Heatmap {
        title: match frame.pipe {
            None => format!(
                "Emergency opening y = (0, 0, δ): steady state, ζ = {zeta}, δ = {}",
                sig4(frame.delta)
            ),
            Some(pp) => format!(
                "Emergency opening with pipe (τ = {}, φ = {}): ζ = {zeta}, δ = {}",
                sig4(pp.tau),
                sig4(pp.phi),
                sig4(frame.delta)
            ),
        },
        map: &cells,
        log_beta,
        x_label: None,
        colours: CellColours::Classes({
            // failed points are drawn grey (the error is in the CSV and JSON); say so
            let mut c = class_colours();
            if summary.failed > 0 {
                c.push((FAILED_LABEL.into(), FAILED_COLOUR));
            }
            c
        }),
        curves,
        marker,
    }
    .save(&file(dir, name, "png"), &file(dir, name, "svg"))?;
    Ok(object([
        ("zeta", json!(frame.zeta)),
        ("delta", json!(frame.delta)),
        ("points", json!(total)),
        ("summary", json!(summary)),
        (
            "files",
            files(&|e| file(dir, name, e).display().to_string()),
        ),
    ]))
}

/// Writes the files of an in-memory map (the report's small maps) as [`write_map_points`].
pub fn write_map(
    dir: &Path,
    name: &str,
    m: &EmergencyMap,
    log_beta: bool,
    marker: Option<(f64, f64, String)>,
    boundary: bool,
) -> Result<Value, CliError> {
    let frame = MapFrame {
        zeta: m.zeta,
        delta: m.delta,
        q: &m.q,
        beta: &m.beta,
        pipe: m.pipe,
    };
    let points = m.points.iter().cloned().map(Ok);
    write_map_points(dir, name, &frame, points, log_beta, marker, boundary)
}

/// Writes the files of a map whose points are in checkpoints (a run or merged shards), reading
/// the records one at a time in grid order.
pub fn write_map_indexed(dir: &Path, grid: &MapGrid, index: &Index) -> Result<Value, CliError> {
    let (q, beta) = (grid.q.values(), grid.beta.values());
    let frame = MapFrame {
        zeta: grid.zeta,
        delta: grid.delta,
        q: &q,
        beta: &beta,
        pipe: grid.pipe,
    };
    let points = index.records::<MapPoint>().map(|r| {
        r.map(|r| r.result)
            .map_err(|e| CliError::Analysis(AnalysisError::from(e)))
    });
    let name = &index.header.name;
    write_map_points(
        dir,
        name,
        &frame,
        points,
        grid.beta.log,
        None,
        grid.pipe.is_none(),
    )
}

/// An error when every point of the map failed, with the first point's error; reads the
/// checkpoint until the first computed point.
fn require_a_computed_point(index: &Index) -> Result<(), CliError> {
    let mut points = 0;
    let mut first = None;
    for record in index.records::<MapPoint>() {
        let point = record
            .map_err(|e| CliError::Analysis(AnalysisError::from(e)))?
            .result;
        points += 1;
        match point.error {
            None => return Ok(()),
            Some(e) => {
                first.get_or_insert(e);
            }
        }
    }
    CliError::unless_some_succeeded("emergency-opening map", points, points, || first)
}

/// Runs the command.
pub fn run(ctx: &Context, a: Args) -> Result<String, CliError> {
    let delta = ctx.delta(None)?;
    let q = Axis::parse("--q", &a.q, false)?;
    let beta = Axis::parse("--beta", &a.beta, a.log_beta)?;
    let pipe = match (a.tau, a.phi) {
        (Some(tau), Some(phi)) => Some(PipeParameters { tau, phi }),
        _ => None,
    };
    let map_steady = match pipe {
        Some(_) => SteadyOptions::pipe_emergency_map(),
        None => SteadyOptions::emergency_map(),
    };
    let opts = MapOptions {
        steady: SteadyOptions {
            t_run: a.t_run,
            ..map_steady
        },
        pipe,
    };
    let shard = a.shard.shard()?;
    let name = match opts.pipe {
        Some(pp) => format!("safety_map_zeta_{}_tau_{}_phi_{}", a.zeta, pp.tau, pp.phi),
        None => format!("safety_map_zeta_{}", a.zeta),
    };
    let ckpt = checkpoint_path(&a.out, &name, shard);
    let ctl = a.run.control(ckpt.clone())?;
    ensure_dir(&a.out)?;
    let grid = MapGrid {
        zeta: a.zeta,
        delta,
        q,
        beta,
        pipe: opts.pipe,
    };
    let run = {
        let bar = Bar::new("emergency-opening map");
        emergency_map_checkpointed(&grid, &opts, &name, shard, &ctl, &bar)?
    };
    let index = match run {
        MapRun::Complete(index) => index,
        MapRun::ShardDone { points } => {
            return Ok(shard_done_reply(ctx.format, shard, points, &ckpt))
        }
        MapRun::Stopped { done, owned } => {
            return Ok(stopped_reply(ctx.format, done, owned, &ckpt))
        }
    };
    require_a_computed_point(&index)?;
    let v = write_map_indexed(&a.out, &grid, &index)?;
    let title = format!(
        "Emergency-opening map at ζ = {}, δ = {delta} (the classes sum to the grid; unsettled: \
         points whose class was decided by the trend of the returns, not by a settled state)",
        a.zeta
    );
    if ctx.format == crate::output::Format::Table {
        return Ok(crate::table::commands::maps::safety_map_page(title, &v).render());
    }
    Ok(render(&v, ctx.format, &title))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failed_points_are_grey_cells_with_a_legend_entry() {
        let point = |q: f64, beta: f64, class: Option<SteadyClass>| MapPoint {
            q,
            beta,
            class,
            linearly_stable: Some(true),
            safe: class == Some(SteadyClass::Equilibrium),
            steady: None,
            error: class.is_none().then(|| "simulation failed".to_string()),
        };
        let eq = Some(SteadyClass::Equilibrium);
        let mut m = EmergencyMap {
            zeta: 0.39,
            delta: 3.0,
            q: vec![1.0, 2.0],
            beta: vec![1.0, 2.0],
            points: vec![
                point(1.0, 1.0, eq),
                point(2.0, 1.0, None),
                point(1.0, 2.0, eq),
                point(2.0, 2.0, eq),
            ],
            pipe: None,
        };
        let root = tempfile::tempdir().unwrap();
        let dir = root.path();
        let grey = "#A0A0A0";
        let v = write_map(dir, "m", &m, false, None, false).unwrap();
        assert_eq!(v["summary"]["failed"], 1);
        let svg = std::fs::read_to_string(dir.join("m.svg")).unwrap();
        assert!(svg.contains(FAILED_LABEL), "legend entry");
        assert!(svg.contains(grey), "a grey cell");
        let csv = std::fs::read_to_string(dir.join("m.csv")).unwrap();
        assert!(csv.contains("failed") && csv.contains("simulation failed"));
        // without failed points: neither
        m.points[1] = point(2.0, 1.0, eq);
        write_map(dir, "m", &m, false, None, false).unwrap();
        let svg = std::fs::read_to_string(dir.join("m.svg")).unwrap();
        assert!(!svg.contains(FAILED_LABEL) && !svg.contains(grey));
    }
}
