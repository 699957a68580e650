//! One point of the pipe emergency-opening map (the DDAE of Eqs 34–37 with impacts, from the
//! valve closed at the set pressure with the pipe at rest), integrated as the map does it
//! (`SteadyOptions::emergency_map()`: DOP853, rtol 3e-8, atol 1e-11, no stored trajectory), for
//! deterministic instruction counts of the delayed step (BENCHMARKS.md, "The pipe emergency map:
//! the delayed step"):
//!
//! ```sh
//! cargo build --release --example pipe_point_work
//! valgrind --tool=cachegrind --cache-sim=no --cachegrind-out-file=/dev/null \
//!     target/release/examples/pipe_point_work 5.291666666666667 8.791666666666666
//! ```
//!
//! Arguments: q, β, optionally the run time (default 1000), τ (default 0.25) and φ (default
//! 48.2); ζ = 0.3905412910307948 and δ = 3 as the built-in valve. Prints the solver's statistics
//! and the final state (which a pure efficiency change must leave bit for bit as they are).

use prv::analysis::steady::{pipe_emergency_history, SteadyOptions};
use prv::integrate::{
    solve_hybrid_ddae, DdaeDims, DelayIvp, EventOptions, NoObserver, SolverOptions, Storage,
};
use prv::model::valve::point::{PipeValues, ValveValues};
use prv::model::{PipePoint, ValvePoint, VesselValvePipe};

fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().expect("numbers: q beta [t_run tau phi]"))
        .collect();
    let arg = |i: usize, default: f64| args.get(i).copied().unwrap_or(default);
    let (q, beta) = (arg(0, 5.291666666666667), arg(1, 8.791666666666666));
    let (t_run, tau, phi) = (arg(2, 1000.0), arg(3, 0.25), arg(4, 48.2));
    let map = SteadyOptions::emergency_map();
    let valve = ValvePoint::new(ValveValues {
        zeta: 0.3905412910307948,
        delta: 3.0,
        beta,
        q,
    })
    .expect("valve point");
    let pipe = PipeValues {
        tau,
        phi,
        stiffness: None,
    };
    let p = VesselValvePipe::parameters(&PipePoint::new(valve, pipe).expect("pipe point"))
        .expect("parameters");
    let history = pipe_emergency_history(3.0);
    let opts = SolverOptions {
        storage: Storage::None,
        max_steps: map.max_steps,
        ..SolverOptions::with(map.method, map.rtol, map.atol)
    };
    let model = VesselValvePipe::default();
    let tr = solve_hybrid_ddae(
        &DelayIvp::new(&model, &p, &history, (0.0, t_run)),
        DdaeDims {
            differential: 3,
            algebraic: 1,
        },
        &opts,
        &EventOptions::default(),
        &mut NoObserver,
    )
    .expect("the run");
    println!("{:?}", tr.stats);
    println!("x_final {:?}", tr.x_final);
}
