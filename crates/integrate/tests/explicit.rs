//! Explicit pairs: convergence orders, dense output, statistics, streaming, errors.

mod common;
use common::*;
use prv_integrate::*;
use prv_zoo::{HarmonicOscillator as Oscillator, TriangularLinear as Linear};

fn fixed(method: Method, h: f64) -> SolverOptions {
    SolverOptions {
        method,
        h0: Some(h),
        fixed_step: true,
        ..Default::default()
    }
}

fn oscillator_errors(method: Method, ns: &[usize], t_end: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut hs = Vec::new();
    let mut errs = Vec::new();
    let mut dense_errs = Vec::new();
    for &n in ns {
        let h = t_end / n as f64;
        let tr = solve_ode(
            &Oscillator,
            &[1.0],
            &[1.0, 0.0],
            (0.0, t_end),
            &fixed(method, h),
        )
        .unwrap();
        assert_eq!(tr.stats.accepted as usize, n);
        let e =
            ((tr.x_final[0] - t_end.cos()).powi(2) + (tr.x_final[1] + t_end.sin()).powi(2)).sqrt();
        // dense output at step midpoints
        let mut de: f64 = 0.0;
        for k in 0..n {
            let t = (k as f64 + 0.37) * h;
            let x = tr.at(t).unwrap();
            de = de.max((x[0] - t.cos()).abs()).max((x[1] + t.sin()).abs());
        }
        hs.push(h);
        errs.push(e);
        dense_errs.push(de);
    }
    (hs, errs, dense_errs)
}

#[test]
fn dopri5_converges_with_order_5_on_the_oscillator() {
    let (hs, errs, dense) = oscillator_errors(Method::Dopri5, &[40, 80, 160, 320], 10.0);
    let p = fitted_order(&hs, &errs);
    eprintln!(
        "dopri5: order {p}, dense {}, errors {errs:?}",
        fitted_order(&hs, &dense)
    );
    assert!((p - 5.0).abs() <= 0.3, "fitted order {p}, errors {errs:?}");
    // the continuous extension is 4th order locally (error O(h^5)), globally O(h^5) too
    let pd = fitted_order(&hs, &dense);
    assert!(pd >= 4.7, "dense-output order {pd}, errors {dense:?}");
}

#[test]
fn dop853_converges_with_order_8_on_the_oscillator() {
    let (hs, errs, dense) = oscillator_errors(Method::Dop853, &[20, 28, 40, 56], 10.0);
    let p = fitted_order(&hs, &errs);
    eprintln!(
        "dop853: order {p}, dense {}, errors {errs:?}",
        fitted_order(&hs, &dense)
    );
    assert!((p - 8.0).abs() <= 0.3, "fitted order {p}, errors {errs:?}");
    let pd = fitted_order(&hs, &dense);
    assert!(pd >= 7.7, "dense-output order {pd}, errors {dense:?}");
}

#[test]
fn both_pairs_converge_with_nominal_order_on_a_linear_system() {
    for (method, ns, nominal) in [
        (Method::Dopri5, [20usize, 40, 80, 160], 5.0),
        (Method::Dop853, [10, 14, 20, 28], 8.0),
    ] {
        let mut hs = Vec::new();
        let mut errs = Vec::new();
        for n in ns {
            let h = 4.0 / n as f64;
            let tr = solve_ode(&Linear, &[], &[1.0, 1.0], (0.0, 4.0), &fixed(method, h)).unwrap();
            let ex = Linear::exact(4.0, [1.0, 1.0]);
            hs.push(h);
            errs.push(
                (tr.x_final[0] - ex[0])
                    .abs()
                    .max((tr.x_final[1] - ex[1]).abs()),
            );
        }
        let p = fitted_order(&hs, &errs);
        eprintln!("{method:?} linear: order {p}, errors {errs:?}");
        assert!(
            (p - nominal).abs() <= 0.3,
            "{method:?}: fitted order {p}, errors {errs:?}"
        );
    }
}

#[test]
fn adaptive_error_follows_the_tolerance_and_statistics_add_up() {
    for method in [Method::Dopri5, Method::Dop853] {
        let mut prev = f64::INFINITY;
        for tol in [1e-5, 1e-8, 1e-11] {
            let opts = SolverOptions {
                storage: Storage::None,
                ..SolverOptions::with(method, tol, tol)
            };
            let tr = solve_ode(&Oscillator, &[2.0], &[1.0, 0.0], (0.0, 20.0), &opts).unwrap();
            let e = (tr.x_final[0] - 40f64.cos()).abs();
            assert!(e < 200.0 * tol, "{method:?} tol {tol}: error {e}");
            assert!(e < prev);
            prev = e;
            let s = tr.stats;
            // FSAL: 6 (resp. 12) new evaluations per attempted step, plus the first f and the
            // initial-step probe; no dense output requested
            let per = if method == Method::Dopri5 { 6 } else { 12 };
            assert_eq!(s.rhs_evals, per * (s.accepted + s.rejected) + 2, "{s:?}");
            assert!(tr.times.is_empty() && tr.dense.is_none());
        }
    }
}

#[test]
fn dense_output_matches_the_exact_solution_everywhere() {
    let opts = SolverOptions::with(Method::Dop853, 1e-12, 1e-12);
    let tr = solve_ode(&Oscillator, &[1.0], &[1.0, 0.0], (0.0, 30.0), &opts).unwrap();
    for k in 0..=3000 {
        let t = k as f64 * 0.01;
        let x = tr.at(t).unwrap();
        assert!((x[0] - t.cos()).abs() < 1e-10, "t={t}");
    }
    assert!(tr.at(30.5).is_err());
}

#[test]
fn observer_streams_every_accepted_step() {
    let mut count = 0u64;
    let mut last_t = 0.0;
    let mut ok = true;
    let mut obs = |s: &StepView<'_>| {
        count += 1;
        ok &= s.t0 == last_t && s.t1 > s.t0;
        last_t = s.t1;
        // continuous extension available to the observer
        let mut y = [0.0; 2];
        s.eval(0.5 * (s.t0 + s.t1), &mut y);
        ok &= (y[0] - (0.5 * (s.t0 + s.t1)).cos()).abs() < 1e-6;
        Control::Continue
    };
    let opts = SolverOptions {
        storage: Storage::None,
        ..SolverOptions::with(Method::Dopri5, 1e-9, 1e-9)
    };
    let tr = solve_ode_observed(
        &Oscillator,
        &[1.0],
        &[1.0, 0.0],
        (0.0, 10.0),
        &opts,
        &mut obs,
    )
    .unwrap();
    assert!(ok);
    assert_eq!(count, tr.stats.accepted);
    assert_eq!(last_t, 10.0);
}

#[test]
fn observer_can_stop_the_solve() {
    let mut obs = |s: &StepView<'_>| {
        if s.t1 > 1.0 {
            Control::Stop
        } else {
            Control::Continue
        }
    };
    let tr = solve_ode_observed(
        &Oscillator,
        &[1.0],
        &[1.0, 0.0],
        (0.0, 10.0),
        &SolverOptions::default(),
        &mut obs,
    )
    .unwrap();
    assert_eq!(tr.termination, Termination::ObserverStop);
    assert!(tr.t_final > 1.0 && tr.t_final < 10.0);
}

/// x' = x², blowing up at t = 1 from x(0) = 1.
struct BlowUp;
impl prv_model::Parameterised for BlowUp {
    fn parameter_names(&self) -> &[&'static str] {
        &[]
    }
}
impl prv_model::VectorField for BlowUp {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, x: &[f64], _p: &[f64], dx: &mut [f64]) {
        dx[0] = x[0] * x[0];
    }
}

#[test]
fn blow_up_and_bad_input_are_typed_errors() {
    let e = solve_ode(&BlowUp, &[], &[1.0], (0.0, 2.0), &SolverOptions::default()).unwrap_err();
    match e {
        IntegrateError::StepSizeTooSmall { t, .. } | IntegrateError::NonFinite { t, .. } => {
            assert!((t - 1.0).abs() < 1e-3, "{e}")
        }
        other => panic!("unexpected {other}"),
    }
    let bad = SolverOptions {
        rtol: -1.0,
        ..Default::default()
    };
    assert!(matches!(
        solve_ode(&Oscillator, &[1.0], &[1.0, 0.0], (0.0, 1.0), &bad),
        Err(IntegrateError::InvalidInput { name: "rtol", .. })
    ));
    assert!(matches!(
        solve_ode(
            &Oscillator,
            &[1.0],
            &[f64::NAN, 0.0],
            (0.0, 1.0),
            &SolverOptions::default()
        ),
        Err(IntegrateError::NonFinite { .. })
    ));
    let few = SolverOptions {
        max_steps: 5,
        ..Default::default()
    };
    assert!(matches!(
        solve_ode(&Oscillator, &[1.0], &[1.0, 0.0], (0.0, 100.0), &few),
        Err(IntegrateError::MaxStepsReached { max_steps: 5, .. })
    ));
}
