//! DDE solver: y'(t) = −y(t − 1) with history 1 against the exact piecewise polynomial.

use prv_integrate::*;
use prv_zoo::{Growth, LinearDelay};

/// Exact solution of y' = −y(t − 1), y = 1 on [−1, 0]: on [k−1, k],
/// y(t) = Σ_{j=0}^{k} (−1)^j (t − (j − 1))^j / j!.
fn exact(t: f64) -> f64 {
    let k = t.floor().max(0.0) as i32 + 1;
    let mut s = 0.0;
    let mut fact = 1.0;
    for j in 0..=k {
        if j > 0 {
            fact *= j as f64;
        }
        let base = t - (j as f64 - 1.0);
        if base > 0.0 || j == 0 {
            s += (-1f64).powi(j) * base.powi(j) / fact;
        }
    }
    s
}

#[test]
fn exact_solution_formula_is_right() {
    assert_eq!(exact(0.0), 1.0);
    assert!((exact(0.5) - 0.5).abs() < 1e-15);
    assert!((exact(1.0) - 0.0).abs() < 1e-15);
    // on [1, 2]: 1 − t + (t − 1)²/2
    assert!((exact(1.5) - (1.0 - 1.5 + 0.125)).abs() < 1e-15);
    // derivative check: y'(t) = −y(t − 1) by central differences
    for t in [0.3, 1.7, 2.2, 3.9, 4.6] {
        let d = (exact(t + 1e-6) - exact(t - 1e-6)) / 2e-6;
        assert!((d + exact(t - 1.0)).abs() < 1e-8);
    }
}

#[test]
fn method_of_steps_matches_the_piecewise_polynomial_to_1e_9() {
    let hist = |_t: f64, out: &mut [f64]| out[0] = 1.0;
    for method in [Method::Dopri5, Method::Dop853] {
        let opts = SolverOptions::with(method, 1e-10, 1e-12);
        let tr = solve_dde(
            &LinearDelay,
            &[1.0, 1.0],
            &hist,
            (0.0, 5.0),
            &opts,
            &mut NoObserver,
        )
        .unwrap();
        let mut worst: f64 = 0.0;
        for k in 0..=5000 {
            let t = k as f64 * 1e-3;
            let y = tr.at(t).unwrap()[0];
            worst = worst.max((y - exact(t)).abs());
        }
        eprintln!("{method:?}: max error {worst:e}, {:?}", tr.stats);
        assert!(worst < 1e-9, "{method:?}: {worst}");
        // the breaking points 1, 2, 3, 4 are step ends
        for bp in [1.0, 2.0, 3.0, 4.0] {
            assert!(
                tr.times.iter().any(|t| (*t - bp).abs() < 1e-14),
                "{bp} not a step end"
            );
        }
    }
}

#[test]
fn breaking_points_make_the_error_small_even_at_loose_tolerance() {
    // without hitting t = 1, 2, … the low-order jumps would spoil the order; with them the
    // error follows the tolerance
    let hist = |_t: f64, out: &mut [f64]| out[0] = 1.0;
    for tol in [1e-4, 1e-6, 1e-8] {
        let opts = SolverOptions::with(Method::Dopri5, tol, tol);
        let tr = solve_dde(
            &LinearDelay,
            &[1.0, 1.0],
            &hist,
            (0.0, 5.0),
            &opts,
            &mut NoObserver,
        )
        .unwrap();
        let e = (tr.x_final[0] - exact(5.0)).abs();
        assert!(e < 10.0 * tol, "tol {tol}: {e}");
    }
}

#[test]
fn streaming_dde_keeps_only_the_delay_window() {
    let hist = |_t: f64, out: &mut [f64]| out[0] = 1.0;
    let opts = SolverOptions {
        storage: Storage::None,
        h_max: 0.01,
        ..SolverOptions::with(Method::Dopri5, 1e-8, 1e-10)
    };
    let mut steps = 0u64;
    let mut obs = |_s: &StepView<'_>| {
        steps += 1;
        Control::Continue
    };
    let tr = solve_dde(
        &LinearDelay,
        &[1.0, 1.0],
        &hist,
        (0.0, 30.0),
        &opts,
        &mut obs,
    )
    .unwrap();
    assert!(tr.dense.is_none() && tr.times.is_empty());
    assert_eq!(steps, tr.stats.accepted);
    // same answer as the stored run
    let full = solve_dde(
        &LinearDelay,
        &[1.0, 1.0],
        &hist,
        (0.0, 30.0),
        &SolverOptions {
            storage: Storage::Dense,
            ..opts.clone()
        },
        &mut NoObserver,
    )
    .unwrap();
    assert_eq!(tr.x_final, full.x_final);
}

#[test]
fn continuous_runge_kutta_keeps_the_nominal_order_on_a_dde() {
    const OMEGA: f64 = Growth::RATE; // Lambert W(1)
    assert!((OMEGA - (-OMEGA).exp()).abs() < 1e-15);
    let hist = |t: f64, out: &mut [f64]| out[0] = (OMEGA * t).exp();
    for (method, ns, nominal) in [
        (Method::Dopri5, [4usize, 8, 16, 32], 5.0),
        (Method::Dop853, [1, 2, 3, 4], 8.0),
    ] {
        let mut hs = Vec::new();
        let mut errs = Vec::new();
        for n in ns {
            let h = 1.0 / n as f64;
            let opts = SolverOptions {
                h0: Some(h),
                fixed_step: true,
                ..SolverOptions::with(method, 1e-6, 1e-6)
            };
            let tr = solve_dde(&Growth, &[], &hist, (0.0, 6.0), &opts, &mut NoObserver).unwrap();
            hs.push(h);
            errs.push((tr.x_final[0] - (6.0 * OMEGA).exp()).abs());
        }
        let xs: Vec<f64> = hs.iter().map(|h| h.ln()).collect();
        let ys: Vec<f64> = errs.iter().map(|e| e.ln()).collect();
        let mx = xs.iter().sum::<f64>() / 4.0;
        let my = ys.iter().sum::<f64>() / 4.0;
        let p = xs
            .iter()
            .zip(&ys)
            .map(|(x, y)| (x - mx) * (y - my))
            .sum::<f64>()
            / xs.iter().map(|x| (x - mx).powi(2)).sum::<f64>();
        eprintln!("{method:?} DDE order {p}, errors {errs:?}");
        assert!(
            (p - nominal).abs() <= 0.3,
            "{method:?}: fitted order {p}, {errs:?}"
        );
    }
}
