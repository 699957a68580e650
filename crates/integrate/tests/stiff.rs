//! The stiff Rosenbrock 2(3) pair: order, a stiff scalar problem, the artificial-stiffness DDE at
//! large S against the exact DDAE.

mod common;
use common::*;
use prv_integrate::*;
use prv_model::closed_form::pipe::pipe_equilibrium;
use prv_model::valve::point::PipeValues;
use prv_model::{PipePoint, ValvePoint};
use prv_model::{VesselValvePipe, VesselValvePipeStiff};
use prv_zoo::{HarmonicOscillator as Oscillator, ProtheroRobinson};

#[test]
fn rosenbrock23_converges_with_order_2() {
    let mut hs = Vec::new();
    let mut errs = Vec::new();
    for n in [100usize, 200, 400, 800] {
        let h = 10.0 / n as f64;
        let opts = SolverOptions {
            h0: Some(h),
            fixed_step: true,
            ..SolverOptions::with(Method::Rosenbrock23, 1e-6, 1e-6)
        };
        let tr = solve_ode(&Oscillator, &[1.0], &[1.0, 0.0], (0.0, 10.0), &opts).unwrap();
        hs.push(h);
        errs.push(
            ((tr.x_final[0] - 10f64.cos()).powi(2) + (tr.x_final[1] + 10f64.sin()).powi(2)).sqrt(),
        );
    }
    let p = fitted_order(&hs, &errs);
    eprintln!("Rosenbrock23 order {p}: {errs:?}");
    assert!((p - 2.0).abs() <= 0.3, "{p} {errs:?}");
}

#[test]
fn stiff_problem_takes_few_steps_and_is_accurate() {
    let lambda = 1e6;
    let opts = SolverOptions::with(Method::Rosenbrock23, 1e-6, 1e-8);
    let tr = solve_ode(
        &ProtheroRobinson,
        &[lambda],
        &[0.0, 1.0],
        (0.0, 10.0),
        &opts,
    )
    .unwrap();
    assert!(
        (tr.x_final[1] - 10f64.cos()).abs() < 1e-5,
        "{}",
        tr.x_final[1]
    );
    // λ-independent cost (5.4e3 steps at λ = 1e6, the same at 1e8), far below the ~λT/3.3 = 3e6
    // steps of an explicit pair
    assert!(tr.stats.accepted < 10_000, "{:?}", tr.stats);
    assert_eq!(tr.stats.jacobians, tr.stats.accepted + tr.stats.rejected);
    // an explicit pair needs ~λ·T/3.3 steps: compare (with a step cap so the test stays short)
    let ex = SolverOptions {
        max_steps: 200_000,
        storage: Storage::None,
        ..SolverOptions::with(Method::Dopri5, 1e-6, 1e-8)
    };
    let r = solve_ode(&ProtheroRobinson, &[lambda], &[0.0, 1.0], (0.0, 10.0), &ex);
    assert!(
        matches!(r, Err(IntegrateError::MaxStepsReached { .. })),
        "explicit should be stability bound"
    );
}

fn history(t: f64, out: &mut [f64]) {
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

#[test]
fn stiff_dde_at_large_s_converges_to_the_ddae() {
    let t_end = 5.0;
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
    let exact = solve_hybrid_ddae(
        &DelayIvp::new(&VesselValvePipe::default(), &p, &history, (0.0, t_end)),
        DdaeDims {
            differential: 3,
            algebraic: 1,
        },
        &SolverOptions::with(Method::Dopri5, 1e-11, 1e-13),
        &EventOptions::default(),
        &mut NoObserver,
    )
    .unwrap();
    let mut diffs = Vec::new();
    let mut steps = Vec::new();
    for s in [1e3, 1e4, 1e5, 1e6] {
        let ps = VesselValvePipeStiff::parameters(
            &PipePoint::new(
                ValvePoint::from_vector([0.39, 3.0, 7.0, 3.0]).unwrap(),
                PipeValues {
                    tau: 0.25,
                    phi: 48.2,
                    stiffness: Some(s),
                },
            )
            .unwrap(),
        )
        .unwrap();
        let opts = SolverOptions::with(Method::Rosenbrock23, 1e-6, 1e-8);
        let tr = solve_hybrid_dde(
            &DelayIvp::new(
                &VesselValvePipeStiff::default(),
                &ps,
                &history,
                (0.0, t_end),
            ),
            &opts,
            &EventOptions::default(),
            &mut NoObserver,
        )
        .unwrap();
        let mut worst: f64 = 0.0;
        for k in 0..=1000 {
            let t = k as f64 * t_end / 1000.0;
            worst = worst.max((tr.at(t).unwrap()[0] - exact.at(t).unwrap()[0]).abs());
        }
        eprintln!("Rosenbrock23 S = {s:e}: diff {worst:e}, {:?}", tr.stats);
        steps.push(tr.stats.accepted + tr.stats.rejected);
        diffs.push(worst);
    }
    // the cost grows far slower than S (measured: ×11 for S ×1000; an explicit pair grows ∝ S,
    // 3.2e5 attempted steps at S = 1e4 on this interval, ~3e7 at S = 1e6)
    assert!(steps[3] < 30 * steps[0] && steps[1] < 100_000, "{steps:?}");
    // the 1/S law (3.13e-5 at S = 1e3, measured with the explicit pair in tests/pipe.rs) …
    assert!((diffs[0] - 3.13e-5).abs() < 0.2 * 3.13e-5, "{diffs:?}");
    // … until the integration error at rtol 1e-6 (y1 ≈ 1.5) takes over
    assert!(diffs[1] < 0.3 * diffs[0] && diffs[3] < 1e-5, "{diffs:?}");
}
