//! The integrator cases of `benches/integrators.rs` (the valve's first free flight and the
//! emergency opening with impacts, prv against `ode_solvers` 0.6.2), one case repeated, for
//! deterministic instruction counts (BENCHMARKS.md, "Integrators"):
//!
//! ```sh
//! cargo build --release --example integrator_instructions
//! valgrind --tool=cachegrind --cache-sim=no --cachegrind-out-file=/dev/null \
//!     target/release/examples/integrator_instructions prv-dopri5-smooth 1000
//! ```
//!
//! Cases: `prv-dopri5-smooth`, `prv-dop853-smooth`, `ode_solvers-dopri5-smooth`,
//! `ode_solvers-dop853-smooth`, `prv-dopri5-impacts`, `prv-dop853-impacts`, `rhs` (the bare
//! right-hand side), `none` (the process without a case, to subtract). Prints the evaluation
//! count of one solve; the instructions of one evaluation are
//! `(Ir(case, N) − Ir(none)) / (N · evaluations)`.

use prv::integrate::{
    solve_hybrid, solve_ode, EventOptions, Ivp, Method, NoObserver, SolverOptions, Storage,
};
use prv::model::{VectorField, VesselValve};
use std::hint::black_box;

const P_VALVE: [f64; 4] = [0.39, 3.0, 3.0, 5.0];
const T_VALVE: f64 = 100.0;
const T_SMOOTH: f64 = 3.8;
const RTOL: f64 = 1e-8;
const ATOL: f64 = 1e-10;

struct OsValve;
impl ode_solvers::System<f64, ode_solvers::Vector3<f64>> for OsValve {
    fn system(&self, _t: f64, y: &ode_solvers::Vector3<f64>, dy: &mut ode_solvers::Vector3<f64>) {
        let mut d = [0.0; 3];
        VesselValve::default().rhs(y.as_slice(), &P_VALVE, &mut d);
        dy.copy_from_slice(&d);
    }
}

/// The smooth valve with ode_solvers as in the benchmark; returns the evaluation count.
fn ode_solvers_smooth(dop853: bool) -> u64 {
    let y0 = ode_solvers::Vector3::new(0.0, 0.0, 3.0);
    let out = ode_solvers::OutputType::Sparse;
    let st = if dop853 {
        let mut s = ode_solvers::Dop853::from_param(
            OsValve, 0.0, T_SMOOTH, T_SMOOTH, y0, RTOL, ATOL, 0.9, 0.0, 0.333, 6.0, T_SMOOTH, 0.0,
            100_000, 1000, out,
        );
        s.integrate().unwrap()
    } else {
        let mut s = ode_solvers::Dopri5::from_param(
            OsValve, 0.0, T_SMOOTH, T_SMOOTH, y0, RTOL, ATOL, 0.9, 0.04, 0.2, 10.0, T_SMOOTH, 0.0,
            100_000, 1000, out,
        );
        s.integrate().unwrap()
    };
    st.num_eval as u64
}

fn opts(method: Method, storage: Storage) -> SolverOptions {
    SolverOptions {
        storage,
        ..SolverOptions::with(method, RTOL, ATOL)
    }
}

fn prv_smooth(method: Method) -> u64 {
    let m = VesselValve::default();
    let x0 = VesselValve::emergency_opening(3.0);
    let o = opts(method, Storage::Steps);
    let tr = solve_ode(&m, black_box(&P_VALVE), &x0, (0.0, T_SMOOTH), &o).unwrap();
    tr.stats.rhs_evals
}

fn prv_impacts(method: Method) -> u64 {
    let m = VesselValve::default();
    let x0 = VesselValve::emergency_opening(3.0);
    let o = opts(method, Storage::None);
    let ivp = Ivp::new(&m, black_box(&P_VALVE), &x0, (0.0, T_VALVE));
    let tr = solve_hybrid(&ivp, &o, &EventOptions::default(), &mut NoObserver).unwrap();
    tr.stats.rhs_evals
}

fn bare_rhs() -> u64 {
    let m = VesselValve::default();
    let mut dx = [0.0; 3];
    m.rhs(black_box(&[1.2, -0.3, 4.1]), black_box(&P_VALVE), &mut dx);
    black_box(dx[2]);
    1
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let case = args.get(1).map(String::as_str).unwrap_or("none");
    let reps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let run: fn() -> u64 = match case {
        "prv-dopri5-smooth" => || prv_smooth(Method::Dopri5),
        "prv-dop853-smooth" => || prv_smooth(Method::Dop853),
        "ode_solvers-dopri5-smooth" => || ode_solvers_smooth(false),
        "ode_solvers-dop853-smooth" => || ode_solvers_smooth(true),
        "prv-dopri5-impacts" => || prv_impacts(Method::Dopri5),
        "prv-dop853-impacts" => || prv_impacts(Method::Dop853),
        "rhs" => bare_rhs,
        "none" => || 0,
        other => {
            eprintln!("unknown case {other}");
            std::process::exit(2);
        }
    };
    let mut evals = 0;
    for _ in 0..reps {
        evals = black_box(run());
    }
    println!("{case}: {evals} evaluations per solve, {reps} solves");
}
