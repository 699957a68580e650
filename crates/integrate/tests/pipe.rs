//! The pipe models: the exact DDAE (Eqs 34–37) against the artificial-stiffness DDE
//! (Eqs 40–43), which must converge to it like 1/S.

use prv_integrate::*;
use prv_model::closed_form::pipe::pipe_equilibrium;
use prv_model::valve::point::PipeValues;
use prv_model::PipePoint;
use prv_model::ValvePoint;
use prv_model::{VesselValvePipe, VesselValvePipeStiff};

const ZETA: f64 = 0.39;
const DELTA: f64 = 3.0;
const BETA: f64 = 7.0;
const Q: f64 = 3.0;
const TAU: f64 = 0.25;
const PHI: f64 = 48.2;

/// Equilibrium history for t < 0, the valve lift perturbed by 10 % at t = 0.
/// The pipe point at (ζ, β, τ, S) with this file's δ, q and φ.
fn pipe_point(zeta: f64, beta: f64, tau: f64, stiffness: Option<f64>) -> PipePoint {
    let valve = ValvePoint::from_vector([zeta, DELTA, beta, Q]).unwrap();
    let pipe = PipeValues {
        tau,
        phi: PHI,
        stiffness,
    };
    PipePoint::new(valve, pipe).unwrap()
}

fn history(t: f64, out: &mut [f64]) {
    let e = pipe_equilibrium(&pipe_point(0.0, 1.0, 0.0, None)).unwrap();
    let y1 = if t < 0.0 {
        e.valve.y1
    } else {
        1.1 * e.valve.y1
    };
    out.copy_from_slice(&[y1, 0.0, e.valve.y3, e.f]);
}

fn ddae(t_end: f64, rtol: f64) -> Trajectory {
    let p = VesselValvePipe::parameters(&pipe_point(ZETA, BETA, TAU, None)).unwrap();
    let opts = SolverOptions::with(Method::Dopri5, rtol, rtol * 1e-2);
    solve_hybrid_ddae(
        &DelayIvp::new(&VesselValvePipe::default(), &p, &history, (0.0, t_end)),
        DdaeDims {
            differential: 3,
            algebraic: 1,
        },
        &opts,
        &EventOptions::default(),
        &mut NoObserver,
    )
    .unwrap()
}

fn stiff(s: f64, t_end: f64, rtol: f64) -> Trajectory {
    let p = VesselValvePipeStiff::parameters(&pipe_point(ZETA, BETA, TAU, Some(s))).unwrap();
    let opts = SolverOptions::with(Method::Dopri5, rtol, rtol * 1e-2);
    solve_hybrid_dde(
        &DelayIvp::new(&VesselValvePipeStiff::default(), &p, &history, (0.0, t_end)),
        &opts,
        &EventOptions::default(),
        &mut NoObserver,
    )
    .unwrap()
}

#[test]
fn ddae_is_consistent_and_converges_in_the_tolerance() {
    let a = ddae(5.0, 1e-7);
    let b = ddae(5.0, 1e-10);
    let p = VesselValvePipe::parameters(&pipe_point(ZETA, BETA, TAU, None)).unwrap();
    let mut worst: f64 = 0.0;
    // sample off the breaking points kτ, where z has (neutral) jumps
    for k in 0..500 {
        let t = k as f64 * 0.01 + 0.003;
        let (wa, wb) = (a.at(t).unwrap(), b.at(t).unwrap());
        worst = worst.max((wa[0] - wb[0]).abs());
        // the renewal equation (37) holds along the dense solution, with f(T − τ) from the
        // solution (or the history)
        if t > TAU + 0.005 {
            let wd = b.at(t - TAU).unwrap();
            let mut r = [0.0];
            prv_model::DelayAlgebraicSystem::algebraic(
                &VesselValvePipe::default(),
                &wb,
                &wd,
                &p,
                &mut r,
            );
            assert!(
                r[0].abs() < 1e-6 * (1.0 + wb[3].abs()),
                "t = {t}: residual {}",
                r[0]
            );
        }
    }
    eprintln!("DDAE tolerance difference {worst:e}; stats {:?}", b.stats);
    assert!(worst < 1e-6, "{worst}");
    assert!(b.stats.algebraic_solves > 0);
}

#[test]
fn stiff_dde_converges_to_the_ddae_like_one_over_s() {
    let t_end = 5.0;
    let exact = ddae(t_end, 1e-10);
    let mut ss = Vec::new();
    let mut diffs = Vec::new();
    for s in [1e2, 1e3, 1e4] {
        let tr = stiff(s, t_end, 1e-10);
        let mut worst: f64 = 0.0;
        for k in 0..=1000 {
            let t = k as f64 * t_end / 1000.0;
            let (a, b) = (tr.at(t).unwrap(), exact.at(t).unwrap());
            worst = worst.max((a[0] - b[0]).abs());
        }
        eprintln!(
            "S = {s:e}: max |y1_DDE − y1_DDAE| = {worst:e}, {:?}",
            tr.stats
        );
        ss.push(s);
        diffs.push(worst);
    }
    let slope1 = (diffs[1] / diffs[0]).log10();
    let slope2 = (diffs[2] / diffs[1]).log10();
    assert!(
        (slope1 + 1.0).abs() < 0.3 && (slope2 + 1.0).abs() < 0.3,
        "slopes {slope1} {slope2}: {diffs:?}"
    );
}

fn closed_history(t: f64, out: &mut [f64]) {
    // the closed valve with the vessel at the set pressure, quiescent pipe
    let _ = t;
    out.copy_from_slice(&[0.0, 0.0, DELTA, 0.0]);
}

/// Emergency opening of the pipe valve at q = 1: the disc hits the seat repeatedly. Both models
/// handle the impacts (and never produce NaN), and their impact times agree to O(1/S).
#[test]
fn pipe_models_with_impacts_agree_to_order_one_over_s() {
    let q = 1.0;
    let t_end = 40.0;
    let p = VesselValvePipe::parameters(
        &PipePoint::new(
            ValvePoint::from_vector([ZETA, DELTA, BETA, q]).unwrap(),
            PipeValues {
                tau: TAU,
                phi: PHI,
                stiffness: None,
            },
        )
        .unwrap(),
    )
    .unwrap();
    let opts = SolverOptions {
        storage: Storage::Steps,
        ..SolverOptions::with(Method::Dopri5, 1e-9, 1e-11)
    };
    let exact = solve_hybrid_ddae(
        &DelayIvp::new(
            &VesselValvePipe::default(),
            &p,
            &closed_history,
            (0.0, t_end),
        ),
        DdaeDims {
            differential: 3,
            algebraic: 1,
        },
        &opts,
        &EventOptions::default(),
        &mut NoObserver,
    )
    .unwrap();
    let ti: Vec<f64> = exact
        .events
        .iter()
        .filter(|e| e.name == "impact")
        .map(|e| e.t)
        .collect();
    assert!(ti.len() >= 3, "{:?}", exact.events);
    assert!(exact.states.iter().all(|v| v.is_finite()));
    let mut prev = f64::INFINITY;
    for s in [1e2, 1e3] {
        let ps = VesselValvePipeStiff::parameters(
            &PipePoint::new(
                ValvePoint::from_vector([ZETA, DELTA, BETA, q]).unwrap(),
                PipeValues {
                    tau: TAU,
                    phi: PHI,
                    stiffness: Some(s),
                },
            )
            .unwrap(),
        )
        .unwrap();
        let tr = solve_hybrid_dde(
            &DelayIvp::new(
                &VesselValvePipeStiff::default(),
                &ps,
                &closed_history,
                (0.0, t_end),
            ),
            &opts,
            &EventOptions::default(),
            &mut NoObserver,
        )
        .unwrap();
        let ts: Vec<f64> = tr
            .events
            .iter()
            .filter(|e| e.name == "impact")
            .map(|e| e.t)
            .collect();
        assert_eq!(ts.len(), ti.len(), "S = {s}");
        let d = ts
            .iter()
            .zip(&ti)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        eprintln!("S = {s:e}: impact times differ by {d:e}");
        assert!(d < 50.0 / s, "S = {s}: {d}");
        assert!(d < prev / 5.0);
        prev = d;
    }
}
