//! Integrator benchmarks (see BENCHMARKS.md, section "Integrators").
//!
//! Run: `cargo bench --bench integrators -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, Criterion};
use prv::integrate::{
    solve_hybrid, solve_hybrid_ddae, solve_hybrid_dde, solve_ode, DdaeDims, DelayIvp, EventOptions,
    Ivp, Method, NoObserver, SolverOptions, Storage,
};
use prv::model::closed_form::pipe::pipe_equilibrium;
use prv::model::{VectorField, VesselValve, VesselValvePipe, VesselValvePipeStiff};
use prv_model::valve::point::PipeValues;
use prv_model::PipePoint;
use prv_model::ValvePoint;
use std::hint::black_box;
use std::sync::Once;

const P_VALVE: [f64; 4] = [0.39, 3.0, 3.0, 5.0];
const T_VALVE: f64 = 100.0;
/// The first free flight of the emergency opening ends with the impact at t ≈ 3.865: the smooth
/// part of the problem is [0, 3.8].
const T_SMOOTH: f64 = 3.8;
const RTOL: f64 = 1e-8;
const ATOL: f64 = 1e-10;

fn valve_opts(method: Method, storage: Storage) -> SolverOptions {
    SolverOptions {
        storage,
        ..SolverOptions::with(method, RTOL, ATOL)
    }
}

static REPORT: Once = Once::new();

/// Prints evaluation counts and accuracies once (they are deterministic).
fn report() {
    REPORT.call_once(|| {
        let m = VesselValve::default();
        let x0 = VesselValve::emergency_opening(3.0);
        for method in [Method::Dopri5, Method::Dop853] {
            let tr = solve_hybrid(
                &Ivp::new(&m, &P_VALVE, &x0, (0.0, T_VALVE)),
                &valve_opts(method, Storage::None),
                &EventOptions::default(),
                &mut NoObserver,
            )
            .unwrap();
            eprintln!(
                "[prv] valve with impacts {method:?}: {:?}, impacts {}",
                tr.stats,
                tr.events.len()
            );
        }
        let reference = solve_ode(
            &m,
            &P_VALVE,
            &x0,
            (0.0, T_SMOOTH),
            &valve_opts(Method::Dop853, Storage::None).tap(|o| {
                o.rtol = 1e-13;
                o.atol = 1e-15;
            }),
        )
        .unwrap()
        .x_final;
        for method in [Method::Dopri5, Method::Dop853] {
            let tr = solve_ode(
                &m,
                &P_VALVE,
                &x0,
                (0.0, T_SMOOTH),
                &valve_opts(method, Storage::Steps),
            )
            .unwrap();
            let err = tr
                .x_final
                .iter()
                .zip(&reference)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            eprintln!(
                "[prv] smooth valve {method:?}: {:?}, end error {err:e}",
                tr.stats
            );
        }
        let (e5, n5) = ode_solvers_smooth(false);
        let (e8, n8) = ode_solvers_smooth(true);
        let err5 = e5
            .iter()
            .zip(&reference)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let err8 = e8
            .iter()
            .zip(&reference)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        eprintln!("[ode_solvers] smooth valve Dopri5: {n5} evaluations, end error {err5:e}");
        eprintln!("[ode_solvers] smooth valve Dop853: {n8} evaluations, end error {err8:e}");
    });
}

trait Tap: Sized {
    fn tap(mut self, f: impl FnOnce(&mut Self)) -> Self {
        f(&mut self);
        self
    }
}
impl Tap for SolverOptions {}

struct OsValve;
impl ode_solvers::System<f64, ode_solvers::Vector3<f64>> for OsValve {
    fn system(&self, _t: f64, y: &ode_solvers::Vector3<f64>, dy: &mut ode_solvers::Vector3<f64>) {
        let mut d = [0.0; 3];
        VesselValve::default().rhs(y.as_slice(), &P_VALVE, &mut d);
        dy.copy_from_slice(&d);
    }
}

/// The smooth valve (no seat) with ode_solvers; returns the end state and the evaluation count.
fn ode_solvers_smooth(dop853: bool) -> (Vec<f64>, u32) {
    let y0 = ode_solvers::Vector3::new(0.0, 0.0, 3.0);
    if dop853 {
        // Hairer's defaults (as in `Dop853::new`), sparse output: one stored point per step
        let mut s = ode_solvers::Dop853::from_param(
            OsValve,
            0.0,
            T_SMOOTH,
            T_SMOOTH,
            y0,
            RTOL,
            ATOL,
            0.9,
            0.0,
            0.333,
            6.0,
            T_SMOOTH,
            0.0,
            100_000,
            1000,
            ode_solvers::OutputType::Sparse,
        );
        let st = s.integrate().unwrap();
        (s.y_out().last().unwrap().as_slice().to_vec(), st.num_eval)
    } else {
        let mut s = ode_solvers::Dopri5::from_param(
            OsValve,
            0.0,
            T_SMOOTH,
            T_SMOOTH,
            y0,
            RTOL,
            ATOL,
            0.9,
            0.04,
            0.2,
            10.0,
            T_SMOOTH,
            0.0,
            100_000,
            1000,
            ode_solvers::OutputType::Sparse,
        );
        let st = s.integrate().unwrap();
        (s.y_out().last().unwrap().as_slice().to_vec(), st.num_eval)
    }
}

fn bench_valve(c: &mut Criterion) {
    report();
    let m = VesselValve::default();
    let x0 = VesselValve::emergency_opening(3.0);
    let mut g = c.benchmark_group("valve_emergency_opening_T100");
    for method in [Method::Dopri5, Method::Dop853] {
        let opts = valve_opts(method, Storage::None);
        g.bench_function(format!("prv_{method:?}_impacts"), |b| {
            b.iter(|| {
                solve_hybrid(
                    &Ivp::new(&m, black_box(&P_VALVE), &x0, (0.0, T_VALVE)),
                    &opts,
                    &EventOptions::default(),
                    &mut NoObserver,
                )
                .unwrap()
            })
        });
    }
    g.finish();

    let mut g = c.benchmark_group("valve_smooth_first_flight");
    for method in [Method::Dopri5, Method::Dop853] {
        let opts = valve_opts(method, Storage::Steps);
        g.bench_function(format!("prv_{method:?}"), |b| {
            b.iter(|| solve_ode(&m, black_box(&P_VALVE), &x0, (0.0, T_SMOOTH), &opts).unwrap())
        });
    }
    g.bench_function("ode_solvers_Dopri5", |b| {
        b.iter(|| ode_solvers_smooth(false))
    });
    g.bench_function("ode_solvers_Dop853", |b| {
        b.iter(|| ode_solvers_smooth(true))
    });
    g.finish();

    c.bench_function("valve_rhs_bare_call", |b| {
        let x = [1.2, -0.3, 4.1];
        let mut dx = [0.0; 3];
        b.iter(|| {
            m.rhs(black_box(&x), black_box(&P_VALVE), &mut dx);
            black_box(dx[2])
        })
    });
}

fn pipe_history(t: f64, out: &mut [f64]) {
    let e = pipe_equilibrium(
        &PipePoint::new(
            ValvePoint::from_vector([0.0, 3.0, 1.0, 3.0]).unwrap(),
            PipeValues {
                tau: 0.0,
                phi: 48.2,
                stiffness: None,
            },
        )
        .unwrap(),
    )
    .unwrap();
    let y1 = if t < 0.0 {
        e.valve.y1
    } else {
        1.1 * e.valve.y1
    };
    out.copy_from_slice(&[y1, 0.0, e.valve.y3, e.f]);
}

fn bench_pipe(c: &mut Criterion) {
    let mut g = c.benchmark_group("pipe_T500");
    g.sample_size(10);
    let p = VesselValvePipe::parameters(
        &PipePoint::new(
            ValvePoint::from_vector([0.39, 3.0, 7.0, 3.0]).unwrap(),
            PipeValues {
                tau: 0.25,
                phi: 48.2,
                stiffness: None,
            },
        )
        .unwrap(),
    )
    .unwrap();
    let opts = valve_opts(Method::Dopri5, Storage::None);
    let tr = solve_hybrid_ddae(
        &DelayIvp::new(&VesselValvePipe::default(), &p, &pipe_history, (0.0, 500.0)),
        DdaeDims {
            differential: 3,
            algebraic: 1,
        },
        &opts,
        &EventOptions::default(),
        &mut NoObserver,
    )
    .unwrap();
    eprintln!(
        "[prv] DDAE T=500: {:?}, events {}",
        tr.stats,
        tr.events.len()
    );
    g.bench_function("ddae_dopri5", |b| {
        b.iter(|| {
            solve_hybrid_ddae(
                &DelayIvp::new(
                    &VesselValvePipe::default(),
                    black_box(&p),
                    &pipe_history,
                    (0.0, 500.0),
                ),
                DdaeDims {
                    differential: 3,
                    algebraic: 1,
                },
                &opts,
                &EventOptions::default(),
                &mut NoObserver,
            )
            .unwrap()
        })
    });
    g.finish();
    // The stiff DDE over T = 500 takes about a minute per solve with either method (see
    // BENCHMARKS.md), far too long for criterion: the group below times T = 5.
    let mut g = c.benchmark_group("pipe_stiff_dde_S1e4_T5");
    g.sample_size(10);
    let ps = VesselValvePipeStiff::parameters(
        &PipePoint::new(
            ValvePoint::from_vector([0.39, 3.0, 7.0, 3.0]).unwrap(),
            PipeValues {
                tau: 0.25,
                phi: 48.2,
                stiffness: Some(1e4),
            },
        )
        .unwrap(),
    )
    .unwrap();
    for (method, rtol) in [(Method::Dopri5, RTOL), (Method::Rosenbrock23, 1e-6)] {
        let o = SolverOptions {
            storage: Storage::None,
            ..SolverOptions::with(method, rtol, rtol * 1e-2)
        };
        let tr = solve_hybrid_dde(
            &DelayIvp::new(
                &VesselValvePipeStiff::default(),
                &ps,
                &pipe_history,
                (0.0, 5.0),
            ),
            &o,
            &EventOptions::default(),
            &mut NoObserver,
        )
        .unwrap();
        eprintln!(
            "[prv] stiff DDE S=1e4 T=5 {method:?} rtol {rtol:e}: {:?}",
            tr.stats
        );
        g.bench_function(format!("{method:?}_rtol{rtol:e}"), |b| {
            b.iter(|| {
                solve_hybrid_dde(
                    &DelayIvp::new(
                        &VesselValvePipeStiff::default(),
                        black_box(&ps),
                        &pipe_history,
                        (0.0, 5.0),
                    ),
                    &o,
                    &EventOptions::default(),
                    &mut NoObserver,
                )
                .unwrap()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench_valve, bench_pipe);
criterion_main!(benches);
