//! The class of one point of the pipe emergency-opening map at a chosen tolerance, method and
//! early end: the map's run (`steady_state_pipe` with `SteadyOptions::pipe_emergency_map()`,
//! the report's pipe τ = 0.26352313834736496, φ = 48.43163589146981) with its rtol, method,
//! confirmation window and its start replaced, for checking the map's classes against full
//! windows at tighter tolerances (BENCHMARKS.md, "The pipe map's early ends"):
//!
//! ```sh
//! cargo build --release --example pipe_point_class
//! target/release/examples/pipe_point_class 2.4166666666666665 8.791666666666666 3e-11 dop853 none none
//! ```
//!
//! Arguments: q, β, rtol (default 1e-8, the map's), method `dop853` (default) or `dopri5`,
//! the confirmation window `w` and the start of the sliding window (defaults 100 and 100, the
//! map's; `none`: no early end, no sliding window), the depth of an impact's breaking points
//! (default 100, the map's; `none`: the integrator's, order + 1 of the method). Prints q, β,
//! rtol, the method, the class, the accepted and rejected steps, how the run ended and the
//! returns per period (0: none).

use prv::analysis::steady::{pipe_emergency_history, steady_state_pipe, SteadyOptions};
use prv::integrate::Method;
use prv::model::VesselValvePipe;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let num = |i: usize, default: f64| {
        args.get(i)
            .map(|s| s.parse().expect("numbers: q beta [rtol]"))
            .unwrap_or(default)
    };
    let (q, beta, rtol) = (
        num(0, 5.291666666666667),
        num(1, 8.791666666666666),
        num(2, 1e-8),
    );
    let method = match args.get(3).map(String::as_str) {
        Some("dopri5") => Method::Dopri5,
        None | Some("dop853") => Method::Dop853,
        Some(other) => panic!("method {other}: dop853 or dopri5"),
    };
    let window = |i: usize, default: Option<f64>| match args.get(i).map(String::as_str) {
        None => default,
        Some("none") => None,
        Some(s) => Some(s.parse().expect("a time or `none`")),
    };
    let map = SteadyOptions::pipe_emergency_map();
    let opts = SteadyOptions {
        rtol,
        method,
        confirm_window: window(4, map.confirm_window),
        confirm_from: window(5, map.confirm_from),
        reset_break_levels: match args.get(6).map(String::as_str) {
            None => map.reset_break_levels,
            Some("none") => None,
            Some(s) => Some(s.parse().expect("a depth or `none`")),
        },
        ..map
    };
    let p = [
        0.3905412910307948,
        3.0,
        beta,
        q,
        0.26352313834736496,
        48.43163589146981,
    ];
    let s = steady_state_pipe(
        &VesselValvePipe::default(),
        &p,
        &pipe_emergency_history(3.0),
        &opts,
    )
    .expect("the run");
    println!(
        "{q} {beta} {rtol:e} {method:?} {:?} {} {} {:?} {}",
        s.class,
        s.stats.steps,
        s.stats.rejected,
        s.ended,
        s.returns_per_period.unwrap_or(0)
    );
}
