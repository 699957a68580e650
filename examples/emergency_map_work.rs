//! The work of an emergency-opening map point by point: class, settled, integrator steps,
//! right-hand-side evaluations, the analysis window, how the run ended, the returns per period, rejected attempts and events, as CSV on standard
//! output, for the
//! map's options with the early ends switched on and off (BENCHMARKS.md, "emergency map").
//!
//! `cargo run --release --example emergency_map_work -- N VARIANT` with N points per axis on
//! q ∈ [0.5, 12] × β ∈ [0.1, 15] at ζ = 0.39, and VARIANT one of
//! `map` (the map's options), `full` (the same integration without any early end),
//! `map@T` (the map's options with the sliding confirmation from t = T), `map~W` (with
//! confirmation windows W long),
//! `window` (the early end of the analysis window only), `tight` (the acceptance test's
//! reference: Dopri5 at rtol 1e-11, atol 1e-13, whole window); optional third and fourth
//! arguments override rtol and atol (`-` keeps them), a fifth `pipe` maps the DDAE with the
//! built-in valve's pipe (τ = 0.2635, φ = 48.43).

use prv::analysis::safety::PipeParameters;
use prv::analysis::steady::SteadyOptions;
use prv::analysis::{emergency_map, Axis, MapOptions, NoProgress};
use prv::model::ValvePoint;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(20);
    let variant = args.get(2).map(String::as_str).unwrap_or("map");
    let map = SteadyOptions::emergency_map();
    let steady = match variant {
        "map" => map,
        v if v.starts_with("map@") => SteadyOptions {
            confirm_from: v[4..].parse().ok(),
            ..map
        },
        v if v.starts_with("map~") => SteadyOptions {
            confirm_window: v[4..].parse().ok(),
            ..map
        },
        "full" => SteadyOptions {
            confirm_window: None,
            confirm_from: None,
            rest_certificate: false,
            ..map
        },
        "window" => SteadyOptions {
            confirm_from: None,
            rest_certificate: false,
            ..map
        },
        "tight" => SteadyOptions {
            rtol: 1e-11,
            atol: 1e-13,
            ..SteadyOptions::default()
        },
        other => {
            eprintln!("unknown variant {other}");
            std::process::exit(2);
        }
    };
    let steady = match args.get(3).and_then(|s| s.parse::<f64>().ok()) {
        Some(rtol) => SteadyOptions { rtol, ..steady },
        None => steady,
    };
    let steady = match args.get(4).and_then(|s| s.parse::<f64>().ok()) {
        Some(atol) => SteadyOptions { atol, ..steady },
        None => steady,
    };
    // an optional sixth argument: the controller's PI exponent β
    let steady = match args.get(6).and_then(|s| s.parse::<f64>().ok()) {
        Some(beta) => SteadyOptions {
            pi_beta: Some(beta),
            ..steady
        },
        None => steady,
    };
    let q = Axis::new("q", 0.5, 12.0, n, false).expect("q axis");
    let beta = Axis::new("beta", 0.1, 15.0, n, false).expect("beta axis");
    let point = ValvePoint::from_vector([0.39, 3.0, 1.0, 1.0]).expect("point");
    // an optional fifth argument `pipe`: the DDAE with the built-in valve's pipe
    let pipe = (args.get(5).map(String::as_str) == Some("pipe")).then_some(PipeParameters {
        tau: 0.26352313834736496,
        phi: 48.43163589146981,
    });
    let opts = MapOptions { steady, pipe };
    let m = emergency_map(&point, &q, &beta, &opts, &NoProgress).expect("map");
    println!(
        "q,beta,class,settled,steps,rhs_evals,window,runs,ended,returns_per_period,rejected,events"
    );
    for p in &m.points {
        let s = p.steady.as_ref().expect("steady state");
        println!(
            "{},{},{},{},{},{},{},{},{:?},{},{},{}",
            p.q,
            p.beta,
            s.class.name(),
            s.settled,
            s.stats.steps,
            s.stats.rhs_evals,
            s.window,
            s.stats.runs,
            s.ended,
            s.returns_per_period.unwrap_or(0),
            s.stats.rejected,
            s.stats.events
        );
    }
}
