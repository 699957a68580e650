//! Invariants over wide parameter ranges (proptest).

use proptest::prelude::*;
use prv_integrate::*;
use prv_model::{Crossing, EventSpec};
use prv_zoo::{BouncingBall as Ball, HarmonicOscillator as Oscillator};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// The first falling zero of cos(ωt) is located at π/(2ω) for any ω, tolerance and method,
    /// and the dense output is continuous across step boundaries.
    #[test]
    fn event_time_and_dense_continuity(omega in 0.3f64..5.0, tol_exp in 7i32..12, dop853 in any::<bool>()) {
        let tol = 10f64.powi(-tol_exp);
        let method = if dop853 { Method::Dop853 } else { Method::Dopri5 };
        let g = |_t: f64, x: &[f64]| x[0];
        let evs = [UserEvent { spec: EventSpec { name: "zero", direction: Crossing::Falling }, action: EventAction::Record, g: &g }];
        let opts = SolverOptions::with(method, tol, tol * 1e-2);
        let tr = solve_ode_with_events(&Ivp::new(&Oscillator, &[omega], &[1.0, 0.0], (0.0, 3.0 / omega)), &opts, &evs, &EventOptions::default(), &mut NoObserver).unwrap();
        prop_assert_eq!(tr.events.len(), 1);
        let exact = std::f64::consts::FRAC_PI_2 / omega;
        // the location error is the integration error over the slope ω, plus 1e-12
        prop_assert!((tr.events[0].t - exact).abs() < 1e-12 + 100.0 * tol / omega, "{} vs {}", tr.events[0].t, exact);
        let d = tr.dense.as_ref().unwrap();
        let mut a = [0.0; 2];
        for (t0, _, _) in d.steps().skip(1) {
            // left and right limits agree at every step start (no jumps in a smooth solve)
            d.eval(t0, &mut a).unwrap();
            let b = tr.at(t0 - 1e-13).unwrap();
            prop_assert!((a[0] - b[0]).abs() < 1e-9);
        }
    }

    /// The bouncing ball: for any restitution and drop height, the accumulation happens at the
    /// closed-form time and the ball rests afterwards.
    #[test]
    fn ball_accumulation_time(e in 0.3f64..0.9, y0 in 0.1f64..5.0) {
        let g = 9.81;
        let t1 = (2.0 * y0 / g).sqrt();
        let t_inf = t1 + 2.0 * g * t1 * e / (g * (1.0 - e));
        let opts = SolverOptions::with(Method::Dopri5, 1e-10, 1e-12);
        let tr = solve_hybrid(&Ivp::new(&Ball, &[g, e], &[y0, 0.0], (0.0, t_inf + 1.0)), &opts, &EventOptions::default(), &mut NoObserver).unwrap();
        let acc = tr.events.iter().find(|r| r.kind == EventKind::Accumulation).unwrap();
        prop_assert!((acc.t - t_inf).abs() < 1e-9 * t_inf.max(1.0), "{} vs {}", acc.t, t_inf);
        prop_assert_eq!(tr.mode_final, 1);
        prop_assert_eq!(tr.t_final, t_inf + 1.0);
    }
}
