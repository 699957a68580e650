//! `prv sweep --zeta Z --beta B [--q-min A --q-max B --dq D]`: the brute-force bifurcation
//! diagram of Section 4.3 (Figs 5–6) as CSV, JSON, PNG and SVG. With `--beta A:B:N`, one sweep
//! per β in one checkpoint that shards by β (`--shard K/N`, then `prv merge`), and the files of
//! each β as `--beta B` writes them.

use super::run_args::{checkpoint_path, shard_done_reply, stopped_reply, RunArgs, ShardArgs};
use super::{ensure_dir, file, write_json, Bar, Context};
use crate::error::CliError;
use crate::options;
use crate::output::{object, render, sig4};
use crate::plot::{branch_series, BranchPoint, Diagram, Series, Style};
use plotters::style::RGBColor;
use prv_analysis::runs::{Index, Outcome, Shard};
use prv_analysis::{
    family_sweeps, sweep_checkpointed, sweep_family_checkpointed, sweep_json, AnalysisError, Axis,
    CycleSeries, DownStart, SteadyOptions, Sweep, SweepOptions, SweepPoint, SweepRun,
};
use prv_model::closed_form::vessel_valve::equilibrium_lift;
use prv_model::valve::point::ValveValues;
use prv_model::ValvePoint;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// Arguments of `prv sweep`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Damping ratio ζ [-].
    #[arg(long, value_parser = options::ZETA, allow_hyphen_values = true)]
    zeta: f64,
    /// Dimensionless system stiffness β [-], or an axis A:B:N of β values: one sweep per β
    /// (shardable by β with `--shard K/N`).
    #[arg(long, value_parser = options::NumberOrAxisText(options::POSITIVE), allow_hyphen_values = true)]
    beta: String,
    /// Lowest flow rate of the sweep [-].
    #[arg(long, default_value_t = SweepOptions::default().q_min, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    q_min: f64,
    /// Highest flow rate of the sweep [-].
    #[arg(long, default_value_t = 12.0, value_parser = options::POSITIVE, allow_hyphen_values = true)]
    q_max: f64,
    /// Flow-rate step Δq [-] (the paper's 0.2).
    #[arg(long, default_value_t = SweepOptions::default().dq, value_parser = options::DQ, allow_hyphen_values = true)]
    dq: f64,
    /// Simulation time per step ΔT (dimensionless; the paper's 1000). The first half is
    /// discarded as transient.
    #[arg(long, default_value_t = SteadyOptions::default().t_run, value_parser = options::TIME, allow_hyphen_values = true)]
    t_run: f64,
    /// Start the down sweep from the end of the up sweep (the paper's order; sequential)
    /// instead of from the emergency opening at q-max (parallel).
    #[arg(long)]
    down_from_up: bool,
    /// Output folder for the files.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    #[command(flatten)]
    run: RunArgs,
    #[command(flatten)]
    shard: ShardArgs,
}

impl Args {
    /// Checks the options against each other (each option's own range is checked when it is parsed).
    fn validate(&self) -> Result<(), CliError> {
        options::order("--q-min", self.q_min, "--q-max", self.q_max)?;
        let steps = (self.q_max - self.q_min) / self.dq;
        if !(1.0..=options::MAX_SWEEP_STEPS).contains(&steps) {
            return Err(CliError::Option(format!(
                "--dq must give 1 to {} steps from --q-min to --q-max, got {} steps",
                options::MAX_SWEEP_STEPS,
                options::shown(steps.floor())
            )));
        }
        Ok(())
    }
}

const UP: RGBColor = RGBColor(30, 80, 200);
const DOWN: RGBColor = RGBColor(210, 40, 40);
const BAND: RGBColor = RGBColor(250, 210, 60);
/// Legend entry of the steps whose simulation failed.
const FAILED_LABEL: &str = "failed step (error in the CSV)";
const FAILED_COLOUR: RGBColor = RGBColor(120, 120, 120);

fn write_csv(path: &Path, s: &Sweep) -> Result<(), CliError> {
    let mut w = csv::Writer::from_path(path).map_err(|e| CliError::io(path, e))?;
    w.write_record([
        "sweep", "q", "class", "settled", "y1_min", "y1_max", "impacts", "period", "maxima",
        "minima", "steps", "rejected", "error",
    ])
    .map_err(|e| CliError::io(path, e))?;
    for (name, pts) in [("up", &s.up), ("down", &s.down)] {
        for p in pts {
            let rec: Vec<String> = match &p.steady {
                Some(st) => {
                    let join = |v: &[f64]| {
                        v.iter()
                            .map(|x| format!("{x:.9e}"))
                            .collect::<Vec<_>>()
                            .join(" ")
                    };
                    vec![
                        name.into(),
                        format!("{:.6}", p.q),
                        st.class.name().into(),
                        st.settled.to_string(),
                        format!("{:.9e}", st.y1_min),
                        format!("{:.9e}", st.y1_max),
                        st.impacts.to_string(),
                        st.period.map(|x| format!("{x:.9e}")).unwrap_or_default(),
                        join(&st.maxima),
                        join(&st.minima),
                        st.stats.steps.to_string(),
                        st.stats.rejected.to_string(),
                        String::new(),
                    ]
                }
                None => vec![
                    name.into(),
                    format!("{:.6}", p.q),
                    String::new(),
                    "false".into(),
                    String::new(),
                    String::new(),
                    String::new(),
                    String::new(),
                    String::new(),
                    String::new(),
                    String::new(),
                    String::new(),
                    p.error.clone().unwrap_or_default(),
                ],
            };
            w.write_record(&rec).map_err(|e| CliError::io(path, e))?;
        }
    }
    w.flush().map_err(|e| CliError::io(path, e))
}

/// The y range of the points of `series` (with 0, the seat), `None` if they have no finite point.
fn data_range(series: &[Series]) -> Option<(f64, f64)> {
    let ys = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .filter(|y| y.is_finite());
    let (lo, hi) = ys.fold((0.0_f64, f64::NEG_INFINITY), |(a, b), y| {
        (a.min(y), b.max(y))
    });
    (hi > lo).then_some((lo, hi))
}

/// The equilibrium (Eq 15) by stability segments: solid where stable, dashed where not.
fn equilibrium_series(s: &Sweep) -> Vec<Series> {
    let mut series = Vec::new();
    // equilibrium by stability segments
    let mut k = 0;
    let mut first_stable = true;
    let mut first_unstable = true;
    while k < s.q.len() {
        let st = s.stable[k];
        let mut j = k;
        while j + 1 < s.q.len() && s.stable[j + 1] == st {
            j += 1;
        }
        let hi = (j + 1).min(s.q.len() - 1);
        let points: Vec<(f64, f64)> = (k..=hi).map(|i| (s.q[i], s.equilibrium[i])).collect();
        let label = match (st, first_stable, first_unstable) {
            (true, true, _) => "equilibrium (Eq 15), stable",
            (false, _, true) => "equilibrium, unstable",
            _ => "",
        };
        if st {
            first_stable = false;
        } else {
            first_unstable = false;
        }
        series.push(Series {
            label: label.into(),
            points,
            color: RGBColor(0, 0, 0),
            style: if st { Style::Line } else { Style::Dashed },
        });
        k = j + 1;
    }
    series
}

/// The bifurcation diagram figure: the equilibrium (solid where stable, dashed where not), the
/// minima (dots) and maxima (circles) of both sweeps, Hopf points, grazing, bistable bands and
/// any continuation branches supplied.
pub fn diagram(s: &Sweep, branches: &[CycleSeries]) -> Diagram {
    let mut series = equilibrium_series(s);
    for (name, pts, c) in [("up", &s.up, UP), ("down", &s.down, DOWN)] {
        let mut mins = Vec::new();
        let mut maxs = Vec::new();
        for p in pts.iter() {
            if let Some(st) = &p.steady {
                mins.extend(st.minima.iter().map(|v| (p.q, *v)));
                maxs.extend(st.maxima.iter().map(|v| (p.q, *v)));
            }
        }
        series.push(Series {
            label: format!("y1 minima, sweep {name}"),
            points: mins,
            color: c,
            style: Style::Dots,
        });
        series.push(Series {
            label: format!("y1 maxima, sweep {name}"),
            points: maxs,
            color: c,
            style: Style::Circles,
        });
    }
    // the sweep's own data set the y range: a collocation branch that ignores the seat (its lift
    // goes far below zero and high above the impacting attractors) is clipped to it
    let y_range = (!branches.is_empty())
        .then(|| data_range(&series))
        .flatten();
    for b in branches {
        let cyan = RGBColor(0, 170, 170);
        series.extend(branch_series(
            &b.points
                .iter()
                .map(|p| BranchPoint {
                    x: p.q,
                    y1_min: p.y1_min,
                    y1_max: p.y1_max,
                    stable: p.stable,
                })
                .collect::<Vec<_>>(),
            &b.label,
            (cyan, cyan),
        ));
    }
    let hopf: Vec<(f64, f64)> = s
        .hopf
        .iter()
        .filter_map(|h| {
            let point = ValvePoint::from_vector([s.zeta, s.delta, s.beta, h.q]).ok()?;
            Some((h.q, equilibrium_lift(&point)))
        })
        .collect();
    if !hopf.is_empty() {
        series.push(Series {
            label: "Hopf point (closed form, Eq 19)".into(),
            points: hopf,
            color: RGBColor(0, 140, 0),
            style: Style::Crosses,
        });
    }
    // failed steps are data: marked at the equilibrium lift of their q
    let failed: Vec<(f64, f64)> =
        s.up.iter()
            .zip(&s.equilibrium)
            .chain(s.down.iter().zip(&s.equilibrium))
            .filter(|(p, _)| p.steady.is_none())
            .map(|(p, y)| (p.q, *y))
            .collect();
    if !failed.is_empty() {
        series.push(Series {
            label: FAILED_LABEL.into(),
            points: failed,
            color: FAILED_COLOUR,
            style: Style::Crosses,
        });
    }
    let graz: Vec<(f64, f64)> = [s.grazing_up, s.grazing_down]
        .iter()
        .flatten()
        .map(|g| (g.q, 0.0))
        .collect();
    if !graz.is_empty() {
        series.push(Series {
            label: "grazing (from the sweep)".into(),
            points: graz,
            color: RGBColor(230, 120, 0),
            style: Style::Crosses,
        });
    }
    let half = 0.5 * (s.q.get(1).copied().unwrap_or(0.2) - s.q[0]);
    let bands = s
        .bistable
        .iter()
        .enumerate()
        .map(|(i, b)| {
            (
                b.q_min - half,
                b.q_max + half,
                BAND,
                if i == 0 {
                    "sweeps disagree (bistable)".to_string()
                } else {
                    String::new()
                },
            )
        })
        .collect();
    Diagram {
        title: format!(
            "Bifurcation diagram, ζ = {}, β = {}, δ = {}",
            sig4(s.zeta),
            sig4(s.beta),
            sig4(s.delta)
        ),
        x_desc: "dimensionless flow rate q [-]".into(),
        y_desc: "valve lift y1 [-]".into(),
        series,
        bands,
        y_range,
    }
}

/// Writes the sweep's CSV, JSON, PNG and SVG under `dir` with the stem `name`; returns the file
/// list.
pub fn write_sweep(
    dir: &Path,
    name: &str,
    s: &Sweep,
    branches: &[CycleSeries],
) -> Result<Vec<String>, CliError> {
    ensure_dir(dir)?;
    write_csv(&file(dir, name, "csv"), s)?;
    write_json(&file(dir, name, "json"), &sweep_json(s))?;
    diagram(s, branches).save(&file(dir, name, "png"), &file(dir, name, "svg"))?;
    Ok(["csv", "json", "png", "svg"]
        .iter()
        .map(|e| file(dir, name, e).display().to_string())
        .collect())
}

/// The file stem of a sweep.
pub fn stem(zeta: f64, beta: f64) -> String {
    format!("sweep_zeta_{}_beta_{}", sig4(zeta), sig4(beta))
}

/// The sweep options of the arguments.
fn options(a: &Args) -> SweepOptions {
    SweepOptions {
        q_min: a.q_min,
        q_max: a.q_max,
        dq: a.dq,
        down_start: if a.down_from_up {
            DownStart::UpSweepEnd
        } else {
            DownStart::Emergency
        },
        steady: SteadyOptions {
            t_run: a.t_run,
            ..SteadyOptions::default()
        },
        ..SweepOptions::default()
    }
}

/// Runs the command: one sweep at `--beta B`, or a family over `--beta A:B:N`.
pub fn run(ctx: &Context, a: Args) -> Result<String, CliError> {
    a.validate()?;
    if a.beta.contains(':') {
        return run_family(ctx, &a);
    }
    let beta: f64 = a
        .beta
        .trim()
        .parse()
        .map_err(|_| AnalysisError::InvalidRange {
            name: "--beta".into(),
            reason: format!("expected a number B or an axis A:B:N, got `{}`", a.beta),
        })?;
    if a.shard.shard()?.n > 1 {
        return Err(AnalysisError::InvalidRange {
            name: "--shard".into(),
            reason: "a single sweep is sequential; shard a family `--beta A:B:N`".into(),
        }
        .into());
    }
    run_one(ctx, &a, beta)
}

/// One sweep at β.
fn run_one(ctx: &Context, a: &Args, beta: f64) -> Result<String, CliError> {
    let delta = ctx.delta(None)?;
    let o = options(a);
    let name = stem(a.zeta, beta);
    let ckpt = checkpoint_path(&a.out, &name, Shard::WHOLE);
    let ctl = a.run.control(ckpt.clone())?;
    ensure_dir(&a.out)?;
    let run = {
        let bar = Bar::new("sweep up and down");
        // the sweep's point starts at q_min (q runs over the grid of `o`)
        let point = ValvePoint::new(ValveValues {
            zeta: a.zeta,
            delta,
            beta,
            q: a.q_min,
        })?;
        sweep_checkpointed(&point, &o, &name, &ctl, &bar)?
    };
    let s = match run {
        SweepRun::Complete(s) => *s,
        SweepRun::Stopped { done, owned } => {
            return Ok(stopped_reply(ctx.format, done, owned, &ckpt))
        }
    };
    CliError::unless_some_succeeded("sweep", s.up.len() + s.down.len(), s.failures, || {
        s.up.iter().chain(&s.down).find_map(|p| p.error.clone())
    })?;
    // The smooth-cycle branch from continuation, overlaid where it exists.
    let branch = super::cycles::default_branch(a.zeta, beta, delta, a.q_min, a.q_max);
    let branches: Vec<CycleSeries> = branch.as_ref().ok().cloned().into_iter().collect();
    let files = write_sweep(&a.out, &name, &s, &branches)?;
    let mut v = sweep_json(&s);
    if let Value::Object(m) = &mut v {
        m.insert("files".into(), json!(files));
        m.insert(
            "cycle_branch".into(),
            match &branch {
                Ok(b) => json!({"points": b.points.len()}),
                Err(e) => json!({"error": e.to_string()}),
            },
        );
    }
    let title = format!(
        "Sweep at ζ = {}, β = {}, δ = {delta}: bistable {:?}, Hopf {:?}; files {}",
        a.zeta,
        beta,
        s.bistable
            .iter()
            .map(|b| (b.q_min, b.q_max))
            .collect::<Vec<_>>(),
        s.hopf.iter().map(|h| h.q).collect::<Vec<_>>(),
        files.join(", ")
    );
    if ctx.format == crate::output::Format::Json {
        return Ok(render(&v, ctx.format, &title));
    }
    // table / CSV: one row per q with both sweeps
    let rows: Vec<Value> =
        s.up.iter()
            .zip(&s.down)
            .map(|(u, d)| {
                let f = |p: &SweepPoint| {
                    p.steady.as_ref().map(|st| {
                        (
                            st.class.name(),
                            st.y1_min,
                            st.y1_max,
                            st.impacts,
                            st.settled,
                        )
                    })
                };
                let (uu, dd) = (f(u), f(d));
                json!({
                    "q": (u.q * 1e6).round() / 1e6,
                    "up_class": uu.map(|x| x.0).unwrap_or("failed"),
                    "up_y1_min": uu.map(|x| x.1), "up_y1_max": uu.map(|x| x.2),
                    "up_impacts": uu.map(|x| x.3), "up_settled": uu.map(|x| x.4),
                    "down_class": dd.map(|x| x.0).unwrap_or("failed"),
                    "down_y1_min": dd.map(|x| x.1), "down_y1_max": dd.map(|x| x.2),
                    "down_impacts": dd.map(|x| x.3), "down_settled": dd.map(|x| x.4),
                })
            })
            .collect();
    if ctx.format == crate::output::Format::Table {
        let csv_file = files
            .iter()
            .find(|f| f.ends_with(".csv"))
            .map(String::as_str);
        return Ok(crate::table::commands::sweep::page(
            format!(
                "Sweep up and down in q ∈ [{}, {}] at ζ = {}, β = {}, δ = {delta} (long simulations, Section 4.3)",
                a.q_min, a.q_max, a.zeta, a.beta
            ),
            &v,
            &rows,
            csv_file,
        )
        .render());
    }
    Ok(render(&json!(rows), ctx.format, &title))
}

/// Writes the files of every sweep of a complete family (a run's or merged shards'), each as
/// `prv sweep --beta B` writes them (with its collocation branch overlaid where it exists), one
/// sweep at a time; returns per β its bistable ranges, Hopf points and files.
pub fn write_family_indexed(dir: &Path, index: &Index) -> Result<Value, CliError> {
    let sweeps = family_sweeps(index)?;
    let g = *sweeps.grid();
    let mut out = Vec::new();
    for s in sweeps {
        let s = s?;
        let branch = super::cycles::default_branch(g.zeta, s.beta, g.delta, g.q_min, g.q_max);
        let branches: Vec<CycleSeries> = branch.ok().into_iter().collect();
        let files = write_sweep(dir, &stem(g.zeta, s.beta), &s, &branches)?;
        out.push(json!({
            "beta": s.beta,
            "bistable": s.bistable.iter().map(|b| json!({"q_min": b.q_min, "q_max": b.q_max}))
                .collect::<Vec<_>>(),
            "hopf": s.hopf.iter().map(|h| h.q).collect::<Vec<_>>(),
            "failures": s.failures,
            "files": files,
        }));
    }
    Ok(object([
        ("zeta", json!(g.zeta)),
        ("delta", json!(g.delta)),
        ("beta", json!(g.beta)),
        ("sweeps", json!(out)),
    ]))
}

/// The file stem of a family's checkpoint.
fn family_stem(zeta: f64, beta: &Axis) -> String {
    format!(
        "sweeps_zeta_{zeta}_beta_{}_{}_{}",
        beta.min, beta.max, beta.n
    )
}

/// A family of sweeps over `--beta A:B:N` (or the shard of it).
fn run_family(ctx: &Context, a: &Args) -> Result<String, CliError> {
    let delta = ctx.delta(None)?;
    let beta = Axis::parse("--beta", &a.beta, false)?;
    let o = options(a);
    let shard = a.shard.shard()?;
    let name = family_stem(a.zeta, &beta);
    let ckpt = checkpoint_path(&a.out, &name, shard);
    let ctl = a.run.control(ckpt.clone())?;
    ensure_dir(&a.out)?;
    let point = ValvePoint::new(ValveValues {
        zeta: a.zeta,
        delta,
        beta: beta.min,
        q: a.q_min,
    })?;
    let run = {
        let bar = Bar::new("sweeps up and down, one per β");
        sweep_family_checkpointed(&point, &beta, &o, &name, shard, &ctl, &bar)?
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
    let mut v = write_family_indexed(&a.out, &index)?;
    if let Value::Object(m) = &mut v {
        m.insert("checkpoint".into(), json!(ckpt.display().to_string()));
    }
    let title = format!("{} sweeps at ζ = {}, δ = {delta}", beta.n, a.zeta);
    Ok(render(&v, ctx.format, &title))
}

#[cfg(test)]
mod tests {
    use super::*;
    use prv_analysis::steady_state;
    use prv_model::VesselValve;

    #[test]
    fn failed_steps_are_marked_with_a_legend_entry() {
        let (zeta, delta, beta) = (0.39, 3.0, 6.0);
        let o = SteadyOptions {
            t_run: 50.0,
            ..SteadyOptions::default()
        };
        let model = o.model().unwrap();
        let q = vec![5.0, 5.2, 5.4];
        let ok = |q: f64| SweepPoint {
            q,
            steady: Some(
                steady_state(
                    &model,
                    &[zeta, delta, beta, q],
                    VesselValve::emergency_opening(delta),
                    &o,
                )
                .unwrap(),
            ),
            error: None,
        };
        let fail = |q: f64| SweepPoint {
            q,
            steady: None,
            error: Some("step budget exhausted".into()),
        };
        let mut s = Sweep {
            zeta,
            beta,
            delta,
            equilibrium: q
                .iter()
                .map(|&x| {
                    equilibrium_lift(&ValvePoint::from_vector([zeta, delta, beta, x]).unwrap())
                })
                .collect(),
            stable: vec![false; 3],
            up: vec![ok(5.0), fail(5.2), ok(5.4)],
            down: vec![ok(5.0), ok(5.2), fail(5.4)],
            q,
            bistable: Vec::new(),
            unconfirmed: Vec::new(),
            hopf: Vec::new(),
            grazing_up: None,
            grazing_down: None,
            failures: 2,
            down_start: DownStart::Emergency,
        };
        let d = diagram(&s, &[]);
        let marked: Vec<&Series> = d
            .series
            .iter()
            .filter(|x| x.label == FAILED_LABEL)
            .collect();
        assert_eq!(marked.len(), 1);
        assert_eq!(
            marked[0].points,
            vec![(5.2, s.equilibrium[1]), (5.4, s.equilibrium[2])]
        );
        let root = tempfile::tempdir().unwrap();
        let dir = root.path();
        let (png, svg) = (dir.join("s.png"), dir.join("s.svg"));
        d.save(&png, &svg).unwrap();
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(text.contains(FAILED_LABEL), "legend entry in the SVG");
        assert!(text.contains("#787878"), "the failed colour is drawn");
        // without failures: no entry
        s.up[1] = ok(5.2);
        s.down[2] = ok(5.4);
        assert!(diagram(&s, &[])
            .series
            .iter()
            .all(|x| x.label != FAILED_LABEL));
    }
}
