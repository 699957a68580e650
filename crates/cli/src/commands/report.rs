//! `prv report [--config valve.toml] [--out DIR]`: the main job. One self-contained HTML page
//! (inline SVG, no network) with the stability charts (Figs 2b, 3), the bifurcation diagrams
//! (Figs 5–6: the valve's own and the paper's three cases, with the bistable ranges assembled
//! from continuation), the pipe DDAE's cycle branches of Fig 10, the emergency-opening map and the
//! verdict table; every figure also as PNG and SVG, the data as CSV and JSON.

use super::chart::{stability_chart, zeta_min_chart};
use super::safety_map::write_map;
use super::sweep::{stem, write_sweep};
use super::verdict::{options as verdict_options, pipe_rows, remedy_line, verdict_json};
use super::{ensure_dir, file, write_json, Bar, Context};
use crate::error::CliError;
use crate::options;
use crate::output::{object, render};
use crate::plot::{Diagram, Series, Style};
use prv_analysis::bistability::{bistability, BistabilityOptions, BistabilityReport};
use prv_analysis::pipe::PipeCase;
use prv_analysis::pipe_cycles::{pipe_cycles, PipeCycleOptions, PipeCycleReport, REFINED_DEGREE};
use prv_analysis::verdict::{valve_verdict, ValveVerdict};
use prv_analysis::{
    emergency_map, refined_sweep, Axis, GridSpan, MapOptions, PaperCase, PaperStiffness,
    ReportPlan, SteadyOptions, Sweep, SweepOptions, Trend,
};
use prv_model::closed_form::vessel_valve::beta_boundaries;
use prv_model::valve::point::PipeValues;
use prv_model::PipePoint;
use prv_model::ValvePoint;
use prv_model::{Dimensionless, PhysicalValve};
use serde_json::{json, Value};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Arguments of `prv report`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Valve description (TOML, SI units). Default: the built-in valve (the paper's case).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Output folder of the page, figures and data.
    #[arg(long, default_value = "report")]
    out: PathBuf,
    /// Simulation time per sweep step and map point (dimensionless; the paper's 1000).
    #[arg(long, default_value_t = ReportPlan::default().t_run, value_parser = options::TIME, allow_hyphen_values = true)]
    t_run: f64,
    /// Points per axis of the emergency-opening map.
    #[arg(long, default_value_t = ReportPlan::default().map_points, value_parser = options::MAP_POINTS, allow_hyphen_values = true)]
    map_points: usize,
    /// Leave out the paper's three reference sweeps (Figs 5, 6a, 6b at ζ = 0.39).
    #[arg(long)]
    no_paper_cases: bool,
    /// Leave out the downstream-pipe figures even if the valve has a pipe.
    #[arg(long)]
    no_pipe: bool,
    /// Print the wall time of every section to standard error when done.
    #[arg(long)]
    timings: bool,
    /// Run the sections one after another instead of side by side; with `--timings` each
    /// section's CPU time is printed too (what it costs alone, rayon's threads included).
    #[arg(long)]
    sequential: bool,
    /// Leave out the paper's valve-independent figures (Figs 2a, 4, 7, 8, 9).
    #[arg(long)]
    no_paper_figures: bool,
    /// Verify Fig 10's cycles on which the valve flow reverses (q = 10: 48 cycles) on meshes
    /// aligned to the zeros of the pressure drop, with their stability from that
    /// discretisation (≈ 60 s of CPU more on one thread).
    #[arg(long)]
    verify_flow_reversal: bool,
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The SVG file's markup without the XML declaration, for inlining.
fn inline_svg(path: &Path) -> Result<String, CliError> {
    let text = std::fs::read_to_string(path).map_err(|e| CliError::io(path, e))?;
    let start = text.find("<svg").unwrap_or(0);
    Ok(text[start..].to_string())
}

/// One figure of the page: its id (the link target), caption, file stem (`stem.png`,
/// `stem.svg`) and data files.
pub struct Figure {
    /// The element id (`fig2a`, …).
    pub id: String,
    /// The caption, in the paper's terms.
    pub caption: String,
    /// The stem of the figure's files.
    pub stem: String,
    /// Extensions of data files with the same stem (`csv`, `json`).
    pub data: Vec<String>,
    /// Further data files by name (e.g. one CSV per panel).
    pub extra: Vec<String>,
}

/// The page's order of the figure ids (the paper's order, then the valve's own figures); ids
/// not listed follow in the order they were made.
const PAGE_ORDER: [&str; 16] = [
    "fig2a",
    "fig2b",
    "fig3",
    "fig4",
    "sweep-valve",
    "fig5",
    "fig6a",
    "fig6b",
    "fig7",
    "fig8",
    "fig9",
    "fig10-q3",
    "fig10-q10",
    "map-emergency",
    "pipe-boundaries",
    "map-emergency-pipe",
];

fn fmt_opt(v: Option<f64>, unit: &str) -> String {
    v.map_or("—".to_string(), |x| format!("{x:.4e} {unit}"))
}

fn sweep_caption(s: &Sweep, what: &str) -> String {
    let bi: Vec<String> = s
        .bistable
        .iter()
        .map(|b| format!("[{:.2}, {:.2}]", b.q_min, b.q_max))
        .collect();
    let hopf: Vec<String> = s.hopf.iter().map(|h| format!("{:.4}", h.q)).collect();
    format!(
        "{what}: ζ = {}, β = {}, {}. Dots: minima, circles: maxima of the lift in the steady \
         part (blue: sweep up, red: sweep down). Hopf points (closed form): {}. Bistable q \
         ranges (sweeps disagree, ends ± the local step): {}. Grazing (up sweep): {}.",
        crate::output::sig4(s.zeta),
        crate::output::sig4(s.beta),
        grid_words(&s.q),
        if hopf.is_empty() {
            "none".into()
        } else {
            hopf.join(", ")
        },
        if bi.is_empty() {
            "none".into()
        } else {
            bi.join(", ")
        },
        s.grazing_up
            .map_or("none".to_string(), |g| format!("q ≈ {:.3}", g.q)),
    )
}

/// The sweep's q grid in words: its step, or its fine and coarse steps when it is refined.
fn grid_words(q: &[f64]) -> String {
    let steps: Vec<f64> = q.windows(2).map(|w| w[1] - w[0]).collect();
    let fine = steps.iter().copied().fold(f64::INFINITY, f64::min);
    let coarse = steps.iter().copied().fold(0.0, f64::max);
    if coarse - fine < 1e-9 * coarse {
        format!("Δq = {} ({} points)", crate::output::sig4(fine), q.len())
    } else {
        format!(
            "Δq = {} around every Hopf point and wherever the coarse sweep changes (bistable \
             ranges, jumps), {} elsewhere ({} points)",
            crate::output::sig4(fine),
            crate::output::sig4(coarse),
            q.len()
        )
    }
}

/// The bistable ranges assembled from continuation, for a caption: each range with the mechanism
/// of its ends (Hopf point, fold of cycles, boundary crisis of the impacting attractor, …).
fn continuation_ranges_caption(
    r: &Result<BistabilityReport, prv_analysis::AnalysisError>,
) -> String {
    match r {
        Ok(b) if b.ranges.is_empty() => "Bistable ranges from continuation: none.".into(),
        Ok(b) => {
            let mechanism = |m| {
                serde_json::to_value(m)
                    .ok()
                    .and_then(|v| v.as_str().map(|s| s.replace('_', " ")))
                    .unwrap_or_default()
            };
            let spans: Vec<String> = b
                .ranges
                .iter()
                .map(|g| {
                    format!(
                        "[{:.4} ({}), {:.4} ({})]",
                        g.q_min,
                        mechanism(g.lower),
                        g.q_max,
                        mechanism(g.upper)
                    )
                })
                .collect();
            format!(
                "Bistable ranges from continuation (prv bistability): {}.",
                spans.join(", ")
            )
        }
        Err(e) => format!("Bistable ranges from continuation: not computed ({e})."),
    }
}

/// What the sections need (each section adds its figures to a list of its own).
struct Sections<'a> {
    dir: &'a Path,
    valve: &'a PhysicalValve,
    d: Dimensionless,
    delta: f64,
    /// What to compute: cases, meshes and grids.
    plan: ReportPlan,
    /// Steady-state options of the sweeps (the defaults, at the valve's restitution).
    steady: SteadyOptions,
    /// Steady-state options of the emergency-opening maps ([`SteadyOptions::emergency_map`]).
    map_steady: SteadyOptions,
    /// Steady-state options of the pipe emergency-opening map
    /// ([`SteadyOptions::pipe_emergency_map`]).
    pipe_map_steady: SteadyOptions,
}

/// A grid span as an axis of the parameter named `name` (used in errors).
fn axis(name: &str, span: &GridSpan) -> Result<Axis, CliError> {
    Ok(Axis::new(name, span.min, span.max, span.points, false)?)
}

/// A section's name, its wall time and the process's CPU time over it \[s\] (the section's own
/// CPU time when the sections run one after another).
type Timing = (&'static str, f64, Option<f64>);

/// `f()` and the time it took, named `name` (the report's `--timings`).
fn timed<T>(name: &'static str, f: impl FnOnce() -> T) -> (T, Timing) {
    let (start, cpu) = (std::time::Instant::now(), process_cpu_seconds());
    let out = f();
    let used = process_cpu_seconds().zip(cpu).map(|(b, a)| b - a);
    (out, (name, start.elapsed().as_secs_f64(), used))
}

/// The user + system CPU time of the whole process so far \[s\]: fields 14 and 15 of
/// `/proc/self/stat` in clock ticks of 10 ms (Linux; `None` elsewhere).
fn process_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // the command name (field 2) is in parentheses and may contain spaces
    let after = &stat[stat.rfind(')')? + 2..];
    let fields: Vec<&str> = after.split_whitespace().collect();
    let ticks = |k: usize| fields.get(k - 3)?.parse::<f64>().ok();
    Some((ticks(14)? + ticks(15)?) / 100.0)
}

/// `--timings`: every section's wall time to standard error, and its CPU time when the sections
/// ran one after another (side by side the process's CPU time is shared by all of them).
fn print_timings(times: &[Timing], sequential: bool) {
    for (name, wall, cpu) in times {
        match cpu.filter(|_| sequential) {
            Some(cpu) => eprintln!("report section {name}: {wall:.2} s wall, {cpu:.2} s CPU"),
            None => eprintln!("report section {name}: {wall:.2} s wall"),
        }
    }
}

/// A section of the page: run at once (`--sequential`) or on a thread of its own.
enum Task<'scope, T> {
    Done(T),
    Running(std::thread::ScopedJoinHandle<'scope, T>),
}

impl<'scope, T: Send + 'scope> Task<'scope, T> {
    fn start<'env, F>(
        scope: &'scope std::thread::Scope<'scope, 'env>,
        sequential: bool,
        f: F,
    ) -> Self
    where
        F: FnOnce() -> T + Send + 'scope,
    {
        if sequential {
            Task::Done(f())
        } else {
            Task::Running(scope.spawn(f))
        }
    }

    /// The section's result (a panic in its thread goes on in the caller).
    fn finish(self) -> T {
        match self {
            Task::Done(t) => t,
            Task::Running(h) => h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)),
        }
    }
}

/// The report's sections: the plan at the command's `--t-run` and `--map-points`, and the
/// steady-state options of the sweeps and maps at the valve's restitution.
fn sections<'a>(
    a: &'a Args,
    valve: &'a PhysicalValve,
    delta: f64,
) -> Result<Sections<'a>, CliError> {
    let with_valve = |o: SteadyOptions| SteadyOptions {
        t_run: a.t_run,
        restitution: valve.restitution,
        ..o
    };
    Ok(Sections {
        dir: &a.out,
        valve,
        d: valve.dimensionless()?,
        delta,
        plan: ReportPlan {
            t_run: a.t_run,
            map_points: a.map_points,
            fig10: prv_analysis::report_plan::Fig10Plan {
                verify_flow_reversal: a.verify_flow_reversal,
                ..ReportPlan::default().fig10
            },
            ..ReportPlan::default()
        },
        steady: with_valve(SteadyOptions::default()),
        map_steady: with_valve(SteadyOptions::emergency_map()),
        pipe_map_steady: with_valve(SteadyOptions::pipe_emergency_map()),
    })
}

/// Runs the command: one function per section of the page, in the page's order.
pub fn run(ctx: &Context, a: Args) -> Result<String, CliError> {
    // `--delta` is applied to the valve: one δ in every section
    let valve = ctx.valve(a.config.as_deref())?;
    let delta = valve.dimensionless()?.delta;
    ensure_dir(&a.out)?;
    let source = a
        .config
        .as_ref()
        .map_or("the built-in default valve".to_string(), |p| {
            p.display().to_string()
        });
    let r = sections(&a, &valve, delta)?;
    // the sections are independent: they run side by side (the sweeps and maps are parallel
    // inside; the Fig 10 continuation is serial), each adding its figures to a list of its own,
    // and the lists are joined in the page's order
    let n = r.plan.map_size();
    let (mut f_charts, mut f_verdict) = (Vec::new(), Vec::new());
    let (mut f_paper, mut f_fig10, mut f_maps) = (Vec::new(), Vec::new(), Vec::new());
    let seq = a.sequential;
    let (charts, computed, paper, fig10, maps, f_figures) = std::thread::scope(|s| {
        // the longest serial chain first (Fig 10's branches, each on a thread pool of its own),
        // then the longest sections, so that the short ones fill the cores at the end
        let fig10 = Task::start(s, seq, || {
            timed("fig10", || {
                if a.no_paper_cases {
                    Ok(Vec::new())
                } else {
                    fig10_cycles(&r, seq, &mut f_fig10)
                }
            })
        });
        let maps = Task::start(s, seq, || {
            timed("maps", || {
                emergency_map_section(&r, n, &mut f_maps).and_then(|m| {
                    let p = if a.no_pipe {
                        Value::Null
                    } else {
                        pipe_sections(&r, &mut f_maps)?
                    };
                    Ok((m, p))
                })
            })
        });
        let paper = Task::start(s, seq, || {
            timed("paper cases", || {
                if a.no_paper_cases {
                    Ok(Vec::new())
                } else {
                    paper_cases(&r, &mut f_paper)
                }
            })
        });
        let paper_figures = Task::start(s, seq, || {
            timed("paper figures", || {
                if a.no_paper_figures {
                    Ok(Vec::new())
                } else {
                    paper_figures(&r)
                }
            })
        });
        let verdict = Task::start(s, seq, || {
            timed("verdict", || verdict_section(&r, &mut f_verdict))
        });
        let charts = timed("charts", || linear_charts(&r, &mut f_charts));
        (
            charts,
            verdict.finish(),
            paper.finish(),
            fig10.finish(),
            maps.finish(),
            paper_figures.finish(),
        )
    });
    let times = [charts.1, computed.1, paper.1, fig10.1, maps.1, f_figures.1];
    charts.0?;
    let (computed, paper, fig10) = (computed.0?, paper.0?, fig10.0?);
    let (map_summary, pipe_summary) = maps.0?;
    let mut figures = f_charts;
    figures.extend(
        f_verdict
            .into_iter()
            .chain(f_paper)
            .chain(f_fig10)
            .chain(f_maps)
            .chain(f_figures.0?),
    );
    let rank = |f: &Figure| {
        PAGE_ORDER
            .iter()
            .position(|id| *id == f.id)
            .unwrap_or(PAGE_ORDER.len())
    };
    figures.sort_by_key(rank);
    let (page, vj) = write_page(&r, &figures, &source, &computed, map_summary)?;
    let v = &computed.verdict;
    let out = object([
        ("report", json!(page.display().to_string())),
        ("safe", json!(v.safe)),
        ("reasons", json!(v.reasons)),
        ("safe_as_specified", json!(computed.assessment.safe)),
        ("sentence", json!(computed.assessment.sentence)),
        ("figures", json!(figures.len())),
        ("paper_cases", json!(paper)),
        ("fig10_cases", json!(fig10)),
        ("pipe_map_summary", pipe_summary),
        ("verdict", vj),
    ]);
    if a.timings {
        print_timings(&times, seq);
    }
    // what `--format json` prints, also beside the page (the table run keeps it too)
    let summary = file(&a.out, "summary", "json");
    write_json(&summary, &out)?;
    if ctx.format == crate::output::Format::Table {
        let written = std::fs::read_dir(&a.out).map_or(0, |d| d.count());
        return Ok(crate::table::commands::report::page(&out, &summary, written).render());
    }
    Ok(render(
        &out,
        ctx.format,
        &format!("Report written to {}", page.display()),
    ))
}

/// The paper's figures that do not depend on the valve (Figs 2a, 4, 7, 8, 9), one function each
/// ([`super::report_paper`]).
fn paper_figures(r: &Sections) -> Result<Vec<Figure>, CliError> {
    let (plan, delta, dir) = (&r.plan.paper_figures, r.delta, r.dir);
    let _bar = Bar::new("paper figures 2a, 4, 7, 8, 9");
    Ok(vec![
        super::report_paper::fig2a(plan, delta, dir)?,
        super::report_paper::fig4(plan, delta, dir)?,
        super::report_paper::fig7(plan, delta, dir)?,
        super::report_paper::fig8(plan, delta, dir)?,
        super::report_paper::fig9(plan, delta, dir)?,
    ])
}

/// The linear stability charts (closed forms): ζ_min (Eq 20, Fig 3) and the stability map at the
/// valve's ζ (Fig 2b).
fn linear_charts(r: &Sections, figures: &mut Vec<Figure>) -> Result<(), CliError> {
    let (dir, delta, d) = (r.dir, r.delta, r.d);
    let q_axis = axis("--q", &r.plan.chart_q)?;
    let b_axis = axis("--beta", &r.plan.chart_beta)?;
    let mut contours = r.plan.zeta_contours.clone();
    contours.push(d.zeta);
    zeta_min_chart(&q_axis, &b_axis, delta, &contours, dir, Some(r.valve))?;
    figures.push(Figure {
        id: "fig3".into(),
        caption: format!(
            "Minimal damping ratio ζ_min(q, β) (Eq 20, Fig 3), δ = {delta}, with the contours \
             ζ = {} (and the valve's ζ = {:.4} if distinct); the valve's point is circled.",
            r.plan
                .zeta_contours
                .iter()
                .map(f64::to_string)
                .collect::<Vec<_>>()
                .join(", "),
            d.zeta
        ),
        stem: "zeta_min".into(),
        data: vec!["csv".into()],
        extra: Vec::new(),
    });
    let st = stability_chart(&q_axis, &b_axis, d.zeta, delta, dir, Some(r.valve))?;
    figures.push(Figure {
        id: "fig2b".into(),
        caption: format!(
            "Linear stability at the valve's damping ζ = {:.4} (Fig 2b): green stable, red \
             unstable.",
            d.zeta
        ),
        stem: st["chart"].as_str().unwrap_or("stability").to_string(),
        data: vec!["csv".into()],
        extra: Vec::new(),
    });
    Ok(())
}

/// The verdict at the valve's parameters (with its sweep's bifurcation diagram).
fn verdict_section(r: &Sections, figures: &mut Vec<Figure>) -> Result<ValveVerdict, CliError> {
    let dir = r.dir;
    let mut o = verdict_options(r.valve, r.plan.t_run, r.plan.valve_sweep_dq);
    o.refinement = Some(r.plan.sweep_refinement.clone());
    let computed = {
        let bar = Bar::new("verdict: sweep + opening");
        valve_verdict(r.valve, &o, &bar)?
    };
    write_sweep(dir, "sweep_valve", &computed.verdict.sweep, &[])?;
    figures.push(Figure {
        id: "sweep-valve".into(),
        caption: sweep_caption(
            &computed.verdict.sweep,
            "Bifurcation diagram at the valve's parameters",
        ),
        stem: "sweep_valve".into(),
        data: vec!["csv".into(), "json".into()],
        extra: Vec::new(),
    });
    Ok(computed)
}

/// A paper case's system stiffness β at ζ and δ.
fn paper_beta(stiffness: PaperStiffness, zeta: f64, delta: f64) -> Result<f64, CliError> {
    Ok(match stiffness {
        PaperStiffness::Fixed(beta) => beta,
        // the lower boundary at q (the point's β is the unknown)
        PaperStiffness::LowerBoundaryAt { q, fallback } => {
            beta_boundaries(&ValvePoint::from_vector([zeta, delta, 1.0, q])?)?
                .map(|b| b.0)
                .unwrap_or(fallback)
        }
    })
}

/// The paper's reference sweeps (Figs 5, 6a, 6b) with the collocation branches, the cases side
/// by side (each sweep's two branches are sequential chains of steps: three cases keep both
/// cores busy).
fn paper_cases(r: &Sections, figures: &mut Vec<Figure>) -> Result<Vec<Value>, CliError> {
    let results: Vec<Result<(Figure, Value), CliError>> = std::thread::scope(|s| {
        let running: Vec<_> = r
            .plan
            .paper_cases
            .iter()
            .map(|case| s.spawn(move || paper_case(r, case)))
            .collect();
        running
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
            .collect()
    });
    let mut paper = Vec::new();
    for result in results {
        let (figure, summary) = result?;
        figures.push(figure);
        paper.push(summary);
    }
    Ok(paper)
}

/// One of the paper's reference sweeps on the refined q grid, with its collocation branch and
/// the bistable ranges from continuation: its figure and its JSON summary.
fn paper_case(r: &Sections, case: &PaperCase) -> Result<(Figure, Value), CliError> {
    let (dir, delta, zeta) = (r.dir, r.delta, r.plan.paper_zeta);
    let floor = r.plan.continuation_q_floor;
    let (label, q_min, q_max) = (&case.label, case.q_min, case.q_max);
    let beta = paper_beta(case.stiffness, zeta, delta)?;
    let o = SweepOptions {
        q_min,
        q_max,
        dq: r.plan.paper_sweep_dq,
        steady: r.steady.clone(),
        ..SweepOptions::default()
    };
    let point = ValvePoint::from_vector([zeta, delta, beta, q_min])?;
    let s = {
        let bar = Bar::new(&format!("sweep β = {:.3}", beta));
        refined_sweep(&point, &o, &r.plan.sweep_refinement, &bar)?
    };
    let name = stem(zeta, beta);
    // the smooth-cycle branch by collocation, as the paper overlays it (Figs 5–6)
    let branches: Vec<_> =
        super::cycles::default_branch(zeta, beta, delta, q_min.max(floor), q_max)
            .ok()
            .into_iter()
            .collect();
    write_sweep(dir, &name, &s, &branches)?;
    let ranges = bistability(
        &point,
        &BistabilityOptions {
            q_min: q_min.max(floor),
            q_max,
            ..BistabilityOptions::default()
        },
    );
    let figure = Figure {
        id: case.id.clone(),
        caption: format!(
            "{} {}",
            sweep_caption(&s, &format!("The paper's {label}")),
            continuation_ranges_caption(&ranges)
        ),
        stem: name,
        data: vec!["csv".into(), "json".into()],
        extra: Vec::new(),
    };
    let summary = json!({"case": label, "beta": beta,
        "bistable": s.bistable.iter().map(|b| json!({"q_min": b.q_min, "q_max": b.q_max})).collect::<Vec<_>>(),
        "hopf_q": s.hopf.iter().map(|h| h.q).collect::<Vec<_>>(),
        "grazing_up": s.grazing_up.map(|g| g.q),
        "bistable_from_continuation": ranges.as_ref().ok().map(|b| json!(b.ranges)),
        "bistability_error": ranges.as_ref().err().map(|e| e.to_string())});
    Ok((figure, summary))
}

/// The Fig 10 branches at the plan's flow rates, in their order: one after the other on
/// rayon's global pool (`sequential`), or side by side, each on a one-thread pool of its own
/// (the report's longest serial chains: on the global pool their parallel Floquet checks would
/// queue behind the maps' points, so that Fig 10 finished last and set the report's wall time;
/// the results do not depend on the pool).
fn fig10_branches(
    r: &Sections,
    o: &PipeCycleOptions,
    sequential: bool,
) -> Vec<Result<PipeCycleReport, CliError>> {
    let plan = &r.plan.fig10;
    let branch = |q: f64| {
        let case = PipeCase {
            q,
            zeta: plan.zeta,
            phi: plan.phi,
            delta: r.delta,
        };
        let _bar = Bar::new(&format!("Fig 10 cycles q = {q}"));
        pipe_cycles(&case, o).map_err(CliError::from)
    };
    if sequential {
        return plan.q_values.iter().map(|&q| branch(q)).collect();
    }
    std::thread::scope(|s| {
        let running: Vec<_> = plan
            .q_values
            .iter()
            .map(|&q| s.spawn(move || on_own_thread_pool(|| branch(q))))
            .collect();
        running
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
            .collect()
    })
}

/// `f()` on a rayon pool of one thread of its own (on the global pool if that pool cannot be
/// built): its parallel parts then never wait for other sections' jobs in the global pool.
fn on_own_thread_pool<T: Send>(f: impl FnOnce() -> T + Send) -> T {
    match rayon::ThreadPoolBuilder::new().num_threads(1).build() {
        Ok(pool) => pool.install(f),
        Err(_) => f(),
    }
}

/// The paper's Fig 10: limit-cycle branches in β of the pipe DDAE (Eqs 34–37) at the plan's
/// τ, ζ, φ (0.25, 0.39, 48.2), from the supercritical Hopf point at q = 3 and the subcritical one
/// at q = 10 (with its fold close to the Hopf point), by collocation of the DDAE itself, verified:
/// a cycle whose eigen-residual of the trivial mode exceeds the plan's check is recomputed at
/// degree [`REFINED_DEGREE`] and then on locally refined meshes (at most the plan's
/// `refinement_rounds`) unless the valve flow reverses on its orbit, and each fold located again
/// on doubled meshes until it stays put.
fn fig10_cycles(
    r: &Sections,
    sequential: bool,
    figures: &mut Vec<Figure>,
) -> Result<Vec<Value>, CliError> {
    let (dir, plan) = (r.dir, &r.plan.fig10);
    let (zeta, tau, phi, ntst) = (plan.zeta, plan.tau, plan.phi, plan.ntst);
    let check = plan.trivial_multiplier_check;
    let o = PipeCycleOptions {
        tau,
        ntst,
        refinement: Some(prv_continuation::MeshRefinement {
            tolerance: check,
            max_rounds: plan.refinement_rounds,
            fold_max_ntst: plan.fold_max_ntst,
            raise_degree: Some(REFINED_DEGREE),
            ..Default::default()
        }),
        flow_reversal: plan
            .verify_flow_reversal
            .then(prv_analysis::pipe_flow_reversal_branch::branch_flow_reversal_refinement),
        ..PipeCycleOptions::default()
    };
    let mut cases = Vec::new();
    for (&q, branch) in plan.q_values.iter().zip(fig10_branches(r, &o, sequential)) {
        let branch = branch?;
        let name = format!("fig10_pipe_cycles_q_{q}");
        write_json(&file(dir, &name, "json"), &json!(branch))?;
        super::pipe_cycles::diagram(&branch)
            .save(&file(dir, &name, "png"), &file(dir, &name, "svg"))?;
        let d = &branch.diagnostics;
        let listed = |v: &[prv_analysis::pipe_cycles::PipeSpecialRecord]| {
            let s: Vec<String> = v.iter().map(|f| format!("{:.7}", f.beta)).collect();
            if s.is_empty() {
                "none".to_string()
            } else {
                s.join(", ")
            }
        };
        figures.push(Figure {
            id: format!("fig10-q{q}"),
            caption: format!(
                "The paper's Fig 10 (q = {q}): limit cycles of the pipe DDAE in β at τ = {tau}, \
                 ζ = {zeta}, φ = {phi} by collocation (NTST {ntst}, degree {}), lift min/max \
                 (solid stable, dashed unstable). {} Hopf point β = {:.8}, ω = {:.6}, l1 = {:.4e}; \
                 folds of cycles at β = {} (each located again on meshes of 2, 4, … times NTST \
                 intervals, up to {}, until it moves by at most {:.0e}); grazing at β = {}. \
                 Checked at every point: the residual ‖Mv − v‖/‖v‖ of the monodromy operator M \
                 on the orbit's derivative v (the trivial Floquet mode), at most {check:e} \
                 (largest {:.1e}); the stability from the multipliers of M deflated by v. A point \
                 above the check is recomputed at degree {REFINED_DEGREE} on the same intervals, \
                 then on locally refined meshes (at most {} rounds, up to NTST {}): {} of {} \
                 points were recomputed. {} {} of {} points are not verified: {} of them with \
                 flow reversal, {} other. (The eigenvalue nearest 1, ill-conditioned near a fold, \
                 is off 1 by up to {:.1e}.)",
                o.ncol,
                branch.hopf.kind,
                branch.hopf.beta,
                branch.hopf.omega,
                branch.hopf.l1,
                listed(&branch.folds),
                plan.fold_max_ntst,
                prv_continuation::MeshRefinement::default().fold_tolerance,
                listed(&branch.grazing),
                d.max_eigen_residual,
                plan.refinement_rounds,
                d.max_ntst,
                d.refined_points,
                branch.points.len(),
                flow_reversal_sentence(d),
                d.unverified_points,
                branch.points.len(),
                d.unverified_points - d.unverified_smooth_points,
                d.unverified_smooth_points,
                d.max_trivial_multiplier_error,
            ),
            stem: name,
            data: vec!["json".into()],
            extra: Vec::new(),
        });
        cases.push(json!({"q": q, "tau": tau, "hopf_beta": branch.hopf.beta,
            "kind": branch.hopf.kind, "l1": branch.hopf.l1,
            "folds": branch.folds.iter().map(|f| f.beta).collect::<Vec<_>>(),
            "grazing": branch.grazing.iter().map(|g| g.beta).collect::<Vec<_>>(),
            "unverified_points": d.unverified_points,
            "trivial_multiplier_over_check": d.trivial_multiplier_over_tolerance,
            "max_eigen_residual": d.max_eigen_residual,
            "max_trivial_multiplier_error": d.max_trivial_multiplier_error,
            "refined_points": d.refined_points, "max_ntst": d.max_ntst,
            "max_ncol": d.max_ncol, "flow_reversal_points": d.flow_reversal_points,
            "flow_reversal_recomputed": d.flow_reversal_recomputed,
            "unverified_smooth_points": d.unverified_smooth_points}));
    }
    Ok(cases)
}

/// What Fig 10's caption says of the cycles on which the valve flow reverses: how many there
/// are and whether they were recomputed on meshes aligned to the zeros of the pressure drop
/// ([`PipeCycleOptions::flow_reversal`]).
fn flow_reversal_sentence(d: &prv_analysis::pipe_cycles::PipeCycleDiagnostics) -> String {
    let why = "the pressure drop across the valve, the signed root's argument, changes sign, and \
               the solved valve flow has a jump of its second derivative at each zero of the \
               pressure drop that the renewal equation copies every τ";
    match (d.flow_reversal_points, d.flow_reversal_recomputed) {
        (0, _) => "The valve flow does not reverse on any point.".to_string(),
        (n, 0) => format!(
            "On {n} points the valve flow reverses ({why}); such a cycle passes the check only on \
             a mesh with these breaks as mesh points (the zeros as unknowns of the collocation, \
             ≈ 1 000 intervals of degree 7 per cycle, `prv report --verify-flow-reversal`), \
             which this report did not compute, so they are not refined."
        ),
        (n, r) => format!(
            "{r} points on whose branch orbit the valve flow reverses ({why}) were recomputed \
             in turn with the zeros of the pressure drop as unknowns of the collocation, on \
             meshes of degree 7 with a boundary at every zero and at its delay copies, and drawn \
             with their check and their stability from that discretisation (the dominant \
             multipliers of its monodromy operator by subspace iteration); on {n} of the \
             recomputed orbits the pressure drop still changes sign."
        ),
    }
}

/// The emergency-opening map at the valve's ζ on an `n × n` grid; returns its class counts.
fn emergency_map_section(
    r: &Sections,
    n: usize,
    figures: &mut Vec<Figure>,
) -> Result<Value, CliError> {
    let (dir, delta, d) = (r.dir, r.delta, r.d);
    let (q, beta) = (r.plan.map_q, r.plan.map_beta);
    let mq = Axis::new("--q", q.min, q.max, n, false)?;
    let mb = Axis::new("--beta", beta.min, beta.max, n, false)?;
    let map = {
        let bar = Bar::new("emergency-opening map");
        emergency_map(
            &ValvePoint::from_vector([d.zeta, delta, mb.min, mq.min])?,
            &mq,
            &mb,
            &MapOptions {
                steady: r.map_steady.clone(),
                pipe: None,
            },
            &bar,
        )?
    };
    let map_v = write_map(
        dir,
        "safety_map",
        &map,
        false,
        Some((
            d.q,
            d.beta,
            format!("valve (q = {:.3}, β = {:.3})", d.q, d.beta),
        )),
        true,
    )?;
    figures.push(Figure {
        id: "map-emergency".into(),
        caption: format!(
            "Steady state after the emergency opening y = (0, 0, δ) at ζ = {:.4} on a {n} × {n} \
             grid, with the linear stability boundary. Safe on the map: a stable equilibrium \
             that the opening reaches.",
            d.zeta
        ),
        stem: "safety_map".into(),
        data: vec!["csv".into(), "json".into()],
        extra: Vec::new(),
    });
    Ok(map_v["summary"].clone())
}

/// The downstream pipe (Section 5): the boundaries of Eq 56 (Figs 8–9) and the pipe's
/// emergency-opening map, when the valve has a pipe (its class counts; null without a pipe).
fn pipe_sections(r: &Sections, figures: &mut Vec<Figure>) -> Result<Value, CliError> {
    let (Some(tau_v), Some(phi_v)) = (r.d.tau, r.d.phi) else {
        return Ok(Value::Null);
    };
    pipe_boundaries_figure(r, tau_v, phi_v, figures)?;
    pipe_map_figure(r, tau_v, phi_v, figures)
}

/// The stability boundaries of Eq 56 over τ (Figs 8–9) for the plan's flow rates and the
/// valve's, with the valve's (τ, β) marked.
fn pipe_boundaries_figure(
    r: &Sections,
    tau_v: f64,
    phi_v: f64,
    figures: &mut Vec<Figure>,
) -> Result<(), CliError> {
    let (dir, delta, d) = (r.dir, r.delta, r.d);
    let bp = &r.plan.pipe_boundaries;
    let taus = Axis::new(
        "--tau",
        0.0,
        (2.0 * tau_v).max(bp.tau_max_floor),
        bp.tau_points,
        false,
    )?;
    let colours = [
        plotters::style::RGBColor(30, 80, 200),
        plotters::style::RGBColor(210, 40, 40),
        plotters::style::RGBColor(0, 140, 0),
        plotters::style::RGBColor(120, 60, 160),
    ];
    let mut series = Vec::new();
    let mut qs = bp.q_values.clone();
    if qs.iter().all(|x| (x - d.q).abs() > bp.distinct_rtol * x) {
        qs.push(d.q);
    }
    for (k, qq) in qs.into_iter().enumerate() {
        // τ runs over the axis and β is the boundary's unknown: the point's τ and β are not used
        let pipe = PipeValues {
            tau: 0.0,
            phi: phi_v,
            stiffness: None,
        };
        let point = PipePoint::new(ValvePoint::from_vector([d.zeta, delta, 1.0, qq])?, pipe)?;
        let pts = prv_analysis::pipe_boundaries(&point, &taus)?;
        for (which, style) in [(0, Style::Line), (1, Style::Dashed)] {
            let mut seg: Vec<(f64, f64)> = Vec::new();
            let mut first = true;
            let mut flush = |seg: &mut Vec<(f64, f64)>, series: &mut Vec<Series>| {
                if seg.len() > 1 {
                    series.push(Series {
                        label: if first {
                            format!(
                                "q = {}, β_cr(τ; ω{})",
                                crate::output::sig4(qq),
                                if which == 0 { "₁" } else { "₂" }
                            )
                        } else {
                            String::new()
                        },
                        points: std::mem::take(seg),
                        color: colours[k],
                        style,
                    });
                    first = false;
                }
                seg.clear();
            };
            for p in &pts {
                let b = if which == 0 {
                    p.beta_omega1
                } else {
                    p.beta_omega2
                };
                match b.filter(|b| *b <= bp.beta_max) {
                    Some(b) => {
                        if seg
                            .last()
                            .is_some_and(|l: &(f64, f64)| (l.1 - b).abs() > bp.beta_jump)
                        {
                            flush(&mut seg, &mut series);
                        }
                        seg.push((p.tau, b));
                    }
                    None => flush(&mut seg, &mut series),
                }
            }
            flush(&mut seg, &mut series);
        }
    }
    series.push(Series {
        label: format!("valve (τ = {tau_v:.3}, β = {:.3})", d.beta),
        points: vec![(tau_v, d.beta)],
        color: plotters::style::RGBColor(0, 0, 0),
        style: Style::Crosses,
    });
    Diagram {
        title: format!(
            "Stability boundaries with the downstream pipe (Eq 56), ζ = {:.4}, φ = {:.1}",
            d.zeta, phi_v
        ),
        x_desc: "dimensionless delay τ = 2 l ω_n / a [-]".into(),
        y_desc: "dimensionless stiffness β [-]".into(),
        series,
        bands: Vec::new(),
        y_range: None,
    }
    .save(
        &file(dir, "pipe_boundaries", "png"),
        &file(dir, "pipe_boundaries", "svg"),
    )?;
    figures.push(Figure {
        id: "pipe-boundaries".into(),
        caption: format!(
            "Stability boundaries β_cr(τ; ω₁) (solid) and β_cr(τ; ω₂) (dashed) of the \
             vessel–valve–pipe system (Eq 56 at the frequencies of Eq 39; the boundary \
             curves of Figs 8–9), ζ = {:.4}, φ = {:.1}. The DDAE's root counts between the \
             boundaries at the valve's β give the stable pipe lengths of the verdict table.",
            d.zeta, phi_v
        ),
        stem: "pipe_boundaries".into(),
        data: Vec::new(),
        extra: Vec::new(),
    });
    Ok(())
}

/// The emergency-opening map with the valve's downstream pipe (the DDAE of Eqs 34–37 with
/// impacts); returns its class counts.
fn pipe_map_figure(
    r: &Sections,
    tau_v: f64,
    phi_v: f64,
    figures: &mut Vec<Figure>,
) -> Result<Value, CliError> {
    let (dir, delta, d) = (r.dir, r.delta, r.d);
    let np = r.plan.pipe_map_size();
    let (q, beta) = (r.plan.map_q, r.plan.map_beta);
    let pq = Axis::new("--q", q.min, q.max, np, false)?;
    let pb = Axis::new("--beta", beta.min, beta.max, np, false)?;
    let pmap = {
        let bar = Bar::new("pipe emergency map");
        emergency_map(
            &ValvePoint::from_vector([d.zeta, delta, pb.min, pq.min])?,
            &pq,
            &pb,
            &MapOptions {
                steady: r.pipe_map_steady.clone(),
                pipe: Some(prv_analysis::safety::PipeParameters {
                    tau: tau_v,
                    phi: phi_v,
                }),
            },
            &bar,
        )?
    };
    let pv = write_map(
        dir,
        "safety_map_pipe",
        &pmap,
        false,
        Some((
            d.q,
            d.beta,
            format!("valve (q = {:.3}, β = {:.3})", d.q, d.beta),
        )),
        false,
    )?;
    let summary = pv["summary"].clone();
    figures.push(Figure {
        id: "map-emergency-pipe".into(),
        caption: format!(
            "Emergency opening with the valve's downstream pipe (τ = {tau_v:.3}, φ = \
             {phi_v:.1}; valve closed at the set pressure, pipe at rest), {np} × {np} grid, \
             DDAE of Eqs 34–37 with impacts. Failed points (grey) are simulations the DDAE \
             solver could not complete; they are listed in the CSV with their error. The \
             runs are at rtol 1e-8 with the echoes of every impact's kink in the pipe flow \
             (up to 100 delays later) hit as step ends, and a chatter whose period is \
             confirmed over 100 time units ends its run. The classes are not fully converged \
             in the tolerance: for the built-in valve, full runs at rtol 3e-11 confirm the \
             class at 307 of the 315 points checked (those not at rest; before the deeper \
             echoes 278, full runs at rtol 3e-8 187); 6 points drawn irregular are chatter \
             there and 2 drawn chatter are irregular there (BENCHMARKS.md, “the pipe map's \
             breaking points of impacts”), so read irregular here as chatter or irregular."
        ),
        stem: "safety_map_pipe".into(),
        data: vec!["csv".into(), "json".into()],
        extra: Vec::new(),
    });
    Ok(summary)
}

/// The verdict JSON and the page: the verdict table, then every figure inline.
fn write_page(
    r: &Sections,
    figures: &[Figure],
    source: &str,
    computed: &ValveVerdict,
    map_summary: Value,
) -> Result<(PathBuf, Value), CliError> {
    let dir = r.dir;
    let vj = verdict_json(computed);
    write_json(&file(dir, "verdict", "json"), &vj)?;
    let mut h = page_head(source);
    verdict_html(&mut h, computed);
    h.push_str(
        "<p>Safe means: the equilibrium is stable, the emergency opening (valve closed, vessel at \
         the set pressure) reaches it, and the up and down sweeps of the flow rate agree at the \
         valve's q (no coexisting attractor). The bifurcation diagrams overlay the \
         smooth-cycle branch from collocation (solid stable, dashed unstable).</p>\n",
    );
    let s = map_summary;
    let _ = writeln!(
        h,
        "<p>Emergency-opening map: {} equilibrium, {} oscillation, {} chatter, {} irregular, \
         {} failed, {} safe points.</p>",
        s["equilibrium"], s["oscillation"], s["chatter"], s["irregular"], s["failed"], s["safe"]
    );
    h.push_str("<h2>Figures</h2>\n");
    for f in figures {
        figure_html(&mut h, dir, f)?;
    }
    h.push_str("<p>Data: <a href=\"verdict.json\">verdict.json</a>.</p></body></html>\n");
    let page = file(dir, "report", "html");
    std::fs::write(&page, h).map_err(|e| CliError::io(&page, e))?;
    Ok((page, vj))
}

/// The page's head (title, style) and its heading with the valve's source.
fn page_head(source: &str) -> String {
    let mut h = String::new();
    let _ = writeln!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <title>prv report: {}</title>\
         <style>body{{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}}\
         table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #bbb;padding:4px 10px;text-align:left}}\
         figure{{margin:2em 0}}figure svg{{max-width:100%;height:auto;border:1px solid #ddd}}\
         .safe{{color:#070;font-weight:bold}}.unsafe{{color:#b00;font-weight:bold}}</style></head><body>",
        esc(source)
    );
    let _ = writeln!(
        h,
        "<h1>Pressure relief valve report</h1><p>Valve: {}. Reference: Kadar &amp; Stepan, \
         <i>Nonlinear dynamics and safety aspects of pressure relief valves</i>; equation and \
         figure numbers are the paper's.</p>",
        esc(source)
    );
    h
}

/// The verdict's sentence, reasons and checked remedies, and the verdict table (the valve's
/// parameters, the emergency opening, the bistable ranges and the SI margins).
fn verdict_html(h: &mut String, r: &ValveVerdict) {
    let (v, margins, pipe_lengths) = (&r.verdict, &r.si, r.pipe.as_ref());
    let a = &r.assessment;
    let verdict_word = if a.safe { "SAFE" } else { "UNSAFE" };
    let _ = writeln!(
        h,
        "<h2>Verdict</h2><p id=\"verdict\" class=\"{}\">{verdict_word}: {}</p>",
        if a.safe { "safe" } else { "unsafe" },
        esc(&a.sentence)
    );
    let list = |h: &mut String, id: &str, items: &[String]| {
        let _ = write!(h, "<ul id=\"{id}\">");
        for i in items {
            let _ = write!(h, "<li>{}</li>", esc(i));
        }
        h.push_str("</ul>\n");
    };
    list(h, "verdict-reasons", &a.reasons);
    if !a.remedies.is_empty() {
        h.push_str(
            "<p>To make it safe (each checked by recomputing the verdict with it applied):</p>",
        );
        let lines: Vec<String> = a.remedies.iter().map(remedy_line).collect();
        list(h, "verdict-remedies", &lines);
    }
    let notes: Vec<String> = a.not_applicable.iter().chain(&a.caveats).cloned().collect();
    list(h, "verdict-notes", &notes);
    h.push_str("<table id=\"verdict-table\">");
    let em = v.emergency.as_ref();
    let mut rows: Vec<(String, String)> = vec![
        ("damping ratio ζ".into(), format!("{:.4}", v.zeta)),
        ("set pressure δ".into(), format!("{:.4}", v.delta)),
        ("system stiffness β".into(), format!("{:.4}", v.beta)),
        ("flow rate q".into(), format!("{:.4}", v.q)),
        (
            "minimal damping ratio ζ_min (Eq 20)".into(),
            format!("{:.4}", v.zeta_min),
        ),
        (
            "equilibrium linearly stable".into(),
            v.linearly_stable.to_string(),
        ),
        (
            "emergency opening ends in".into(),
            em.map_or("simulation failed".into(), |s| {
                format!(
                    "{}{} (y1 from {:.4} to {:.4}, {} impacts per period/window)",
                    s.class.name(),
                    match s.trend {
                        Trend::Decaying { .. } => " (decaying transient)",
                        Trend::Drifting { .. } => " (still drifting at the end of the run)",
                        _ => "",
                    },
                    s.y1_min,
                    s.y1_max,
                    s.impacts
                )
            }),
        ),
        (
            "q in a bistable range of the sweep".into(),
            v.bistable_at_q.to_string(),
        ),
        (
            "bistable q ranges at the valve's β".into(),
            if v.sweep.bistable.is_empty() {
                "none".into()
            } else {
                v.sweep
                    .bistable
                    .iter()
                    .map(|b| format!("[{:.2}, {:.2}]", b.q_min, b.q_max))
                    .collect::<Vec<_>>()
                    .join(", ")
            },
        ),
        (
            "damping coefficient c".into(),
            format!("{:.4} N·s/m", margins.damping),
        ),
        (
            "damping coefficient for ζ_min, c_min = 2 m ω_n ζ_min".into(),
            format!("{:.4} N·s/m", margins.damping_min),
        ),
        (
            "vessel volume V".into(),
            format!("{:.4e} m³", margins.vessel_volume),
        ),
        (
            "linearly stable for vessels V ≥ (large-vessel domain S_V∞)".into(),
            fmt_opt(margins.volume_stable_above, "m³"),
        ),
        (
            "linearly stable for vessels V ≤ (small-vessel domain S_V0; usually bistable)".into(),
            fmt_opt(margins.volume_stable_below, "m³"),
        ),
        (
            "inlet flow Q_in".into(),
            format!("{:.4e} m³/s", margins.inlet_flow),
        ),
    ];
    if let Some(p) = pipe_lengths {
        rows.extend(pipe_rows(p));
    }
    for (k, val) in rows {
        let _ = writeln!(h, "<tr><th>{}</th><td>{}</td></tr>", esc(&k), esc(&val));
    }
    h.push_str("</table>\n");
}

/// One figure: its SVG inline, the caption and the links to the PNG, SVG and data files.
fn figure_html(h: &mut String, dir: &Path, f: &Figure) -> Result<(), CliError> {
    let svg = inline_svg(&file(dir, &f.stem, "svg"))?;
    let mut links = vec![
        format!("<a href=\"{0}.png\">PNG</a>", f.stem),
        format!("<a href=\"{0}.svg\">SVG</a>", f.stem),
    ];
    for e in &f.data {
        links.push(format!(
            "<a href=\"{0}.{1}\">{2}</a>",
            f.stem,
            e,
            e.to_uppercase()
        ));
    }
    for name in &f.extra {
        links.push(format!("<a href=\"{0}\">{0}</a>", esc(name)));
    }
    let _ = writeln!(
        h,
        "<figure id=\"{}\" class=\"figure\">{svg}<figcaption>{} ({})</figcaption></figure>",
        f.id,
        esc(&f.caption),
        links.join(", ")
    );
    Ok(())
}
