//! The report's three paper sweeps (refined, as `prv report` runs them: Figs 5, 6a, 6b at
//! ζ = 0.39, δ = 3, ΔT = 1000) under one steady-state rule, point by point:
//! `RAYON_NUM_THREADS=1 cargo run --release -p prv-analysis --example sweep_rules -- RULE`.
//! RULE is `default` (the sweeps' `SteadyOptions::default()`: Dopri5 rtol 1e-9, whole window),
//! `tight` (the same at rtol 1e-11, atol 1e-13: the reference), `dopri-rest` (the default with
//! the certificate of rest), `dopri-window` (also the early end in the analysis window),
//! `map-dopri` (the default integration with all of the map's early ends), `dop853` (the map's
//! DOP853 at rtol 3e-8 over the whole window), `dop853-1e-9` (DOP853 at the default rtol),
//! `dop853-rest`, `dop853-window` (the map's integration with some of its early ends), `map`
//! (`SteadyOptions::emergency_map()`) or `map-1e-9` (the same at rtol 1e-9); any RULE with the suffix `+hand-on` (e.g.
//! `map-dopri+hand-on`) also hands on the whole run's end state after an early end
//! (`SteadyOptions::hand_on_end_state`), and `RULE@T` runs it at ΔT = T (e.g. `tight@300`, the
//! golden report test's run length). Prints per case one JSON line with the CPU time, the
//! integrator steps and the bistable ranges, then one line per point (class, lift extrema,
//! period, steps, how the run ended) for a comparison (BENCHMARKS.md, "The report's sweeps
//! under the map's rule"). With a second argument `verdict` it runs the verdict's sweep of the
//! example valve instead (its β and q, the report's step and refinement), the case `verdict`.

use prv_analysis::*;
use prv_integrate::Method;
use prv_model::closed_form::vessel_valve::beta_boundaries;
use prv_model::ValvePoint;

/// The process's user + system CPU time [s] (fields 14 and 15 of `/proc/self/stat`, Linux).
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap();
    let after = &stat[stat.rfind(')').unwrap() + 2..];
    let f: Vec<&str> = after.split_whitespace().collect();
    (f[11].parse::<f64>().unwrap() + f[12].parse::<f64>().unwrap()) / 100.0
}

fn main() {
    let rule = std::env::args().nth(1).unwrap_or_else(|| "default".into());
    let (name, t_run) = match rule.split_once('@') {
        Some((name, t)) => (name, t.parse::<f64>().expect("RULE@T_RUN")),
        None => (rule.as_str(), SteadyOptions::default().t_run),
    };
    let (base, hand_on) = match name.strip_suffix("+hand-on") {
        Some(base) => (base, true),
        None => (name, false),
    };
    let steady = match base {
        "default" => SteadyOptions::default(),
        "map" => SteadyOptions::emergency_map(),
        "map-dopri" => SteadyOptions {
            confirm_window: Some(100.0),
            confirm_from: Some(100.0),
            rest_certificate: true,
            ..SteadyOptions::default()
        },
        "dop853" => SteadyOptions {
            confirm_window: None,
            confirm_from: None,
            rest_certificate: false,
            ..SteadyOptions::emergency_map()
        },
        "dopri-window" => SteadyOptions {
            confirm_window: Some(100.0),
            rest_certificate: true,
            ..SteadyOptions::default()
        },
        "dopri-rest" => SteadyOptions {
            rest_certificate: true,
            ..SteadyOptions::default()
        },
        "dop853-1e-9" => SteadyOptions {
            method: Method::Dop853,
            ..SteadyOptions::default()
        },
        "dop853-1e-10" => SteadyOptions {
            method: Method::Dop853,
            rtol: 1e-10,
            ..SteadyOptions::default()
        },
        "map-1e-9" => SteadyOptions {
            rtol: 1e-9,
            ..SteadyOptions::emergency_map()
        },
        "dop853-rest" => SteadyOptions {
            confirm_window: None,
            confirm_from: None,
            ..SteadyOptions::emergency_map()
        },
        "dop853-window" => SteadyOptions {
            confirm_from: None,
            ..SteadyOptions::emergency_map()
        },
        "tight" => SteadyOptions {
            rtol: 1e-11,
            atol: 1e-13,
            ..SteadyOptions::default()
        },
        other => panic!("unknown rule {other}"),
    };
    let steady = SteadyOptions {
        hand_on_end_state: hand_on || steady.hand_on_end_state,
        t_run,
        ..steady
    };
    let plan = ReportPlan::default();
    if std::env::args().nth(2).as_deref() == Some("verdict") {
        return verdict_sweep(&rule, steady, &plan);
    }
    for case in &plan.paper_cases {
        let beta = match case.stiffness {
            PaperStiffness::Fixed(b) => b,
            PaperStiffness::LowerBoundaryAt { q, fallback } => {
                beta_boundaries(&ValvePoint::from_vector([0.39, 3.0, 1.0, q]).unwrap())
                    .unwrap()
                    .map(|b| b.0)
                    .unwrap_or(fallback)
            }
        };
        let o = SweepOptions {
            q_min: case.q_min,
            q_max: case.q_max,
            dq: plan.paper_sweep_dq,
            steady: steady.clone(),
            ..SweepOptions::default()
        };
        let p = ValvePoint::from_vector([0.39, 3.0, beta, case.q_min]).unwrap();
        let c0 = cpu_seconds();
        let s = refined_sweep(&p, &o, &plan.sweep_refinement, &NoProgress).unwrap();
        let cpu = cpu_seconds() - c0;
        let (steps, bi) = steps_and_ranges(&s);
        println!(
            "{}",
            serde_json::json!({"case": case.id, "rule": rule, "cpu": cpu, "steps": steps,
                "points": s.q.len(), "bistable": bi, "unconfirmed": s.unconfirmed,
                "grazing_up": s.grazing_up.map(|g| g.q)})
        );
        print_points(case.id.as_str(), &s);
    }
}

/// The verdict's sweep of the example valve as the report runs it (its β and q, the report's
/// coarse step and refinement) under the rule: the same lines, with the case `verdict`.
fn verdict_sweep(rule: &str, steady: SteadyOptions, plan: &ReportPlan) {
    let valve = prv_model::PhysicalValve::example();
    let mut o = VerdictOptions::for_valve(&valve);
    o.sweep.dq = plan.valve_sweep_dq;
    o.sweep.steady = SteadyOptions {
        restitution: valve.restitution,
        ..steady
    };
    o.refinement = Some(plan.sweep_refinement.clone());
    let point = valve.dimensionless().unwrap().valve_point().unwrap();
    let c0 = cpu_seconds();
    let v = verdict::verdict(&point, &o, &NoProgress).unwrap();
    let cpu = cpu_seconds() - c0;
    let s = &v.sweep;
    let (steps, bi) = steps_and_ranges(s);
    println!(
        "{}",
        serde_json::json!({"case": "verdict", "rule": rule, "cpu": cpu, "steps": steps,
            "points": s.q.len(), "bistable": bi, "safe": v.safe,
            "reasons": format!("{:?}", v.reasons)})
    );
    print_points("verdict", s);
}

/// One JSON line per point of both branches.
/// The integrator steps of both branches of a sweep and its bistable ranges `(q_min, q_max)`.
fn steps_and_ranges(s: &Sweep) -> (u64, Vec<(f64, f64)>) {
    let steps =
        s.up.iter()
            .chain(&s.down)
            .filter_map(|p| p.steady.as_ref())
            .map(|s| s.stats.steps)
            .sum();
    let ranges = s.bistable.iter().map(|b| (b.q_min, b.q_max)).collect();
    (steps, ranges)
}

fn print_points(case: &str, s: &Sweep) {
    for (branch, pts) in [("up", &s.up), ("down", &s.down)] {
        for pt in pts.iter() {
            let Some(x) = pt.steady.as_ref() else {
                continue;
            };
            println!(
                "{}",
                serde_json::json!({"case": case, "branch": branch, "q": pt.q,
                    "class": x.class.name(), "settled": x.settled, "y1_min": x.y1_min,
                    "y1_max": x.y1_max, "period": x.period, "impacts": x.impacts,
                    "steps": x.stats.steps, "runs": x.stats.runs,
                    "ended": format!("{:?}", x.ended), "trend": format!("{:?}", x.trend)})
            );
        }
    }
}
