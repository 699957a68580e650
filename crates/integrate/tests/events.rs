//! Events: location accuracy, directions, actions, the dip test, the bouncing ball and Zeno.

use prv_integrate::*;
use prv_model::{Crossing, EventSpec};
use prv_zoo::{BouncingBall as Ball, HarmonicOscillator as Oscillator, Parabola};

#[test]
fn stop_event_is_located_to_1e_12() {
    // x = cos t falls through 0 at π/2
    let g = |_t: f64, x: &[f64]| x[0];
    let evs = [UserEvent {
        spec: EventSpec {
            name: "zero",
            direction: Crossing::Falling,
        },
        action: EventAction::Stop,
        g: &g,
    }];
    for method in [Method::Dopri5, Method::Dop853] {
        let opts = SolverOptions::with(method, 1e-12, 1e-14);
        let tr = solve_ode_with_events(
            &Ivp::new(&Oscillator, &[1.0], &[1.0, 0.0], (0.0, 10.0)),
            &opts,
            &evs,
            &EventOptions::default(),
            &mut NoObserver,
        )
        .unwrap();
        assert_eq!(tr.termination, Termination::EventStop);
        assert_eq!(tr.events.len(), 1);
        assert!(
            (tr.t_final - std::f64::consts::FRAC_PI_2).abs() < 1e-12,
            "{method:?} {}",
            tr.t_final
        );
    }
}

#[test]
fn directions_and_record_action() {
    // x = cos t: falling zeros at π/2 + 2kπ, rising at 3π/2 + 2kπ
    let g = |_t: f64, x: &[f64]| x[0];
    let mk = |d| UserEvent {
        spec: EventSpec {
            name: "zero",
            direction: d,
        },
        action: EventAction::Record,
        g: &g,
    };
    let opts = SolverOptions::with(Method::Dop853, 1e-12, 1e-14);
    let pi = std::f64::consts::PI;
    for (dir, first, count) in [
        (Crossing::Falling, pi / 2.0, 3),
        (Crossing::Rising, 1.5 * pi, 3),
        (Crossing::Either, pi / 2.0, 6),
    ] {
        let tr = solve_ode_with_events(
            &Ivp::new(&Oscillator, &[1.0], &[1.0, 0.0], (0.0, 6.0 * pi)),
            &opts,
            &[mk(dir)],
            &EventOptions::default(),
            &mut NoObserver,
        )
        .unwrap();
        assert_eq!(tr.termination, Termination::Completed);
        assert_eq!(tr.events.len(), count, "{dir:?}");
        assert!((tr.events[0].t - first).abs() < 1e-11);
        let step = if dir == Crossing::Either {
            pi
        } else {
            2.0 * pi
        };
        for (k, e) in tr.events.iter().enumerate() {
            assert!(
                (e.t - (first + k as f64 * step)).abs() < 1e-11,
                "{dir:?} {k} {}",
                e.t
            );
        }
        // the solution is not disturbed by recording
        assert!((tr.x_final[0] - (6.0 * pi).cos()).abs() < 1e-10);
    }
}

#[test]
fn shallow_dip_inside_one_step_is_detected() {
    // y = (t − 1)² − ε: both ends of a long step are positive, the dip below zero lasts 2√ε.
    // The solution is a polynomial, so even at a loose tolerance the steps are long.
    let eps = 1e-6;
    let g = |_t: f64, x: &[f64]| x[1];
    let evs = [UserEvent {
        spec: EventSpec {
            name: "dip",
            direction: Crossing::Falling,
        },
        action: EventAction::Record,
        g: &g,
    }];
    let opts = SolverOptions {
        h0: Some(0.8),
        ..SolverOptions::with(Method::Dopri5, 1e-3, 1e-3)
    };
    let tr = solve_ode_with_events(
        &Ivp::new(&Parabola, &[], &[0.0, 1.0 - eps], (0.0, 3.0)),
        &opts,
        &evs,
        &EventOptions::default(),
        &mut NoObserver,
    )
    .unwrap();
    assert_eq!(tr.events.len(), 1, "{:?}", tr.events);
    let e = &tr.events[0];
    assert!((e.t - (1.0 - eps.sqrt())).abs() < 1e-12, "{}", e.t);
    // the step that contained the dip had both ends above zero: only the dip test finds it
    assert!(e.shallow, "expected the dip test to find it");
    assert_eq!(tr.stats.dips_found, 1);
    // few steps: the dip is inside a step much longer than the excursion
    assert!(tr.stats.accepted < 10, "{:?}", tr.stats);
    // a shallower dip (depth 1e-8) with a single sample interval per step: found by the
    // one-sided slope test at the step ends
    let tr2 = solve_ode_with_events(
        &Ivp::new(&Parabola, &[], &[0.0, 1.0 - 1e-8], (0.0, 3.0)),
        &opts,
        &evs,
        &EventOptions {
            samples: 1,
            ..Default::default()
        },
        &mut NoObserver,
    )
    .unwrap();
    assert_eq!(tr2.events.len(), 1);
    // the root is ill-conditioned (slope 2e-4): allow the round-off of y (~1e-16) over the slope
    assert!(
        (tr2.events[0].t - (1.0 - 1e-4)).abs() < 1e-12 + 1e-15 / 2e-4,
        "{}",
        tr2.events[0].t
    );
    assert!(tr2.events[0].shallow);
}

fn ball_closed_form(g: f64, e: f64, y0: f64) -> (Vec<f64>, Vec<f64>, f64) {
    let t1 = (2.0 * y0 / g).sqrt();
    let v1 = g * t1;
    let mut ts = vec![t1];
    let mut vs = vec![v1];
    for k in 1..60 {
        let v = vs[k - 1] * e;
        ts.push(ts[k - 1] + 2.0 * v / g);
        vs.push(v);
    }
    let t_inf = t1 + 2.0 * v1 * e / (g * (1.0 - e));
    (ts, vs, t_inf)
}

#[test]
fn bouncing_ball_matches_the_closed_form_and_comes_to_rest() {
    let (g, e, y0) = (9.81, 0.8, 1.0);
    let (ts, vs, t_inf) = ball_closed_form(g, e, y0);
    for method in [Method::Dopri5, Method::Dop853] {
        let opts = SolverOptions::with(method, 1e-10, 1e-12);
        let tr = solve_hybrid(
            &Ivp::new(&Ball, &[g, e], &[y0, 0.0], (0.0, 5.0)),
            &opts,
            &EventOptions::default(),
            &mut NoObserver,
        )
        .unwrap();
        let impacts: Vec<_> = tr
            .events
            .iter()
            .filter(|r| r.kind == EventKind::Crossing)
            .collect();
        assert!(impacts.len() > 40, "{}", impacts.len());
        for (k, r) in impacts.iter().take(40).enumerate() {
            assert!(
                (r.t - ts[k]).abs() < 1e-10,
                "{method:?} impact {k}: {} vs {}",
                r.t,
                ts[k]
            );
            assert!(
                (r.x_before[1] + vs[k]).abs() < 1e-10 * vs[0],
                "{method:?} impact {k} velocity"
            );
            assert!((r.x_after[1] - e * vs[k]).abs() < 1e-10 * vs[0]);
        }
        let acc: Vec<_> = tr
            .events
            .iter()
            .filter(|r| r.kind == EventKind::Accumulation)
            .collect();
        assert_eq!(acc.len(), 1);
        assert!(
            (acc[0].t - t_inf).abs() < 1e-10,
            "{method:?}: accumulation {} vs {}",
            acc[0].t,
            t_inf
        );
        assert_eq!(tr.mode_final, 1);
        assert_eq!(tr.x_final, vec![0.0, 0.0]);
        assert_eq!(tr.t_final, 5.0);
        assert_eq!(tr.stats.accumulations, 1);
        // the dense solution is continuous in y and piecewise exact
        let t = 0.5 * (ts[2] + ts[3]);
        let y = tr.at(t).unwrap();
        let exact = vs[2] * e * (t - ts[2]) - 0.5 * g * (t - ts[2]).powi(2);
        assert!((y[0] - exact).abs() < 1e-10);
    }
}

#[test]
fn zeno_without_an_accumulation_rule_is_a_typed_error() {
    // A ball whose model declines to accumulate.
    struct NoRest;
    impl prv_model::Parameterised for NoRest {
        fn parameter_names(&self) -> &[&'static str] {
            &["g", "e"]
        }
    }
    impl prv_model::Hybrid for NoRest {
        fn modes(&self) -> &[&'static str] {
            &["flight"]
        }
        fn initial_mode(&self, _: &[f64], _: &[f64], _: &[f64]) -> usize {
            0
        }
        fn events(&self, m: usize) -> &[EventSpec] {
            prv_model::Hybrid::events(&Ball, m)
        }
        fn event_value(&self, m: usize, k: usize, x: &[f64], xd: &[f64], p: &[f64]) -> f64 {
            Ball.event_value(m, k, x, xd, p)
        }
        fn reset(&self, m: usize, k: usize, x: &mut [f64], xd: &[f64], p: &[f64]) -> usize {
            Ball.reset(m, k, x, xd, p)
        }
    }
    impl prv_model::HybridVectorField for NoRest {
        fn dim(&self) -> usize {
            2
        }
        fn mode_rhs(&self, m: usize, x: &[f64], p: &[f64], dx: &mut [f64]) {
            Ball.mode_rhs(m, x, p, dx)
        }
    }
    let opts = SolverOptions::with(Method::Dopri5, 1e-10, 1e-12);
    let err = solve_hybrid(
        &Ivp::new(&NoRest, &[9.81, 0.8], &[1.0, 0.0], (0.0, 5.0)),
        &opts,
        &EventOptions::default(),
        &mut NoObserver,
    )
    .unwrap_err();
    let (_, _, t_inf) = ball_closed_form(9.81, 0.8, 1.0);
    match err {
        IntegrateError::Zeno { t, event, .. } => {
            assert_eq!(event, "impact");
            assert!((t - t_inf).abs() < 1e-9);
        }
        other => panic!("unexpected {other}"),
    }
}
