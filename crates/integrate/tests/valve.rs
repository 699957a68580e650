//! The paper's valve (Section 4.1, Eqs 11–13 with the impact law 22–24): emergency opening
//! y = (0, 0, δ) into a chatter orbit.

use prv_integrate::*;
use prv_model::ValvePoint;
use prv_model::VesselValve;

fn run(
    beta: f64,
    rtol: f64,
    atol: f64,
    method: Method,
    t_end: f64,
    storage: Storage,
) -> Trajectory {
    let m = VesselValve::default();
    let p = VesselValve::parameters(&ValvePoint::from_vector([0.39, 3.0, beta, 5.0]).unwrap());
    let x0 = VesselValve::emergency_opening(3.0);
    let opts = SolverOptions {
        storage,
        ..SolverOptions::with(method, rtol, atol)
    };
    solve_hybrid(
        &Ivp::new(&m, &p, &x0, (0.0, t_end)),
        &opts,
        &EventOptions::default(),
        &mut NoObserver,
    )
    .unwrap()
}

/// Maximum of y1 on [a, b] from the dense output: a fine scan, then golden-section refinement.
fn max_y1(tr: &Trajectory, a: f64, b: f64) -> f64 {
    let n = 2000;
    let mut best = (a, f64::NEG_INFINITY);
    for k in 0..=n {
        let t = a + (b - a) * k as f64 / n as f64;
        let y = tr.at(t).unwrap()[0];
        if y > best.1 {
            best = (t, y);
        }
    }
    let dt = (b - a) / n as f64;
    let (mut lo, mut hi) = ((best.0 - dt).max(a), (best.0 + dt).min(b));
    let f = |t: f64| tr.at(t).unwrap()[0];
    for _ in 0..100 {
        let c = hi - 0.618 * (hi - lo);
        let d = lo + 0.618 * (hi - lo);
        if f(c) > f(d) {
            hi = d;
        } else {
            lo = c;
        }
    }
    f(0.5 * (lo + hi))
}

struct Orbit {
    period: f64,
    impacts_per_period: f64,
    y1_max: f64,
    impact_velocity: f64,
}

fn chatter_orbit(rtol: f64, atol: f64, method: Method) -> Orbit {
    let t_end = 400.0;
    let tr = run(3.0, rtol, atol, method, t_end, Storage::Dense);
    let imp: Vec<&EventRecord> = tr.events.iter().filter(|e| e.name == "impact").collect();
    let k = imp.len();
    let period = imp[k - 1].t - imp[k - 2].t;
    // the orbit has converged: the last periods agree
    let prev = imp[k - 2].t - imp[k - 3].t;
    assert!(
        (period - prev).abs() < 1e-8 * period,
        "not yet periodic: {period} vs {prev}"
    );
    let window = 10.0 * period;
    let in_window = imp
        .iter()
        .filter(|e| e.t > imp[k - 1].t - window + 0.5 * period)
        .count();
    Orbit {
        period,
        impacts_per_period: in_window as f64 / 10.0,
        y1_max: max_y1(&tr, imp[k - 2].t, imp[k - 1].t),
        impact_velocity: imp[k - 1].x_before[1],
    }
}

#[test]
fn emergency_opening_settles_on_a_periodic_chatter_orbit_independent_of_tolerance() {
    for method in [Method::Dopri5, Method::Dop853] {
        let a = chatter_orbit(1e-8, 1e-10, method);
        let b = chatter_orbit(1e-11, 1e-13, method);
        eprintln!(
            "{method:?}: period {} {} y1max {} {} v {} {}",
            a.period, b.period, a.y1_max, b.y1_max, a.impact_velocity, b.impact_velocity
        );
        assert_eq!(a.impacts_per_period, b.impacts_per_period, "{method:?}");
        assert_eq!(a.impacts_per_period, 1.0);
        assert!(
            (a.period - b.period).abs() < 1e-7 * b.period,
            "{method:?}: {} {}",
            a.period,
            b.period
        );
        assert!(
            (a.y1_max - b.y1_max).abs() < 1e-7 * b.y1_max,
            "{method:?}: {} {}",
            a.y1_max,
            b.y1_max
        );
        assert!(
            (a.impact_velocity - b.impact_velocity).abs() < 1e-7,
            "{method:?}"
        );
        assert!(
            a.y1_max > 1.0 && a.impact_velocity < -1.0,
            "a large-amplitude chatter, not a grazing orbit"
        );
    }
    // the two methods agree with each other at the tight tolerance
    let a = chatter_orbit(1e-11, 1e-13, Method::Dopri5);
    let b = chatter_orbit(1e-11, 1e-13, Method::Dop853);
    assert!((a.y1_max - b.y1_max).abs() < 1e-8 * b.y1_max);
    assert!((a.period - b.period).abs() < 1e-8 * b.period);
}

#[test]
fn chaotic_chatter_at_beta_12_agrees_only_in_statistics() {
    // At β = 12 the chatter is chaotic: trajectories at two tolerances separate, so only
    // statistics over a long window can be compared.
    let t_end = 4000.0;
    let a = run(12.0, 1e-8, 1e-10, Method::Dopri5, t_end, Storage::None);
    let b = run(12.0, 1e-11, 1e-13, Method::Dopri5, t_end, Storage::None);
    let stats = |tr: &Trajectory| {
        let imp: Vec<&EventRecord> = tr
            .events
            .iter()
            .filter(|e| e.name == "impact" && e.t > 200.0)
            .collect();
        let rate = imp.len() as f64 / (t_end - 200.0);
        let v = imp.iter().map(|e| -e.x_before[1]).sum::<f64>() / imp.len() as f64;
        (rate, v, imp.len())
    };
    let (ra, va, na) = stats(&a);
    let (rb, vb, nb) = stats(&b);
    eprintln!("beta 12: rates {ra} {rb}, speeds {va} {vb}, impacts {na} {nb}");
    assert!(na > 300 && nb > 300);
    // pointwise the runs disagree (chaos) …
    let ta: Vec<f64> = a.events.iter().map(|e| e.t).collect();
    let tb: Vec<f64> = b.events.iter().map(|e| e.t).collect();
    let late_a = ta.iter().rev().take(5).copied().collect::<Vec<_>>();
    let late_b = tb.iter().rev().take(5).copied().collect::<Vec<_>>();
    assert!(
        late_a
            .iter()
            .zip(&late_b)
            .any(|(x, y)| (x - y).abs() > 1e-3),
        "expected divergence"
    );
    // … but the impact rate and the mean impact speed agree statistically (about 3 standard
    // errors of a mean over several hundred impacts)
    assert!((ra - rb).abs() < 0.1 * rb, "rates {ra} {rb}");
    assert!((va - vb).abs() < 0.1 * vb, "speeds {va} {vb}");
}

/// A disc dropped onto its seat below the set pressure chatters with shrinking rebounds; the
/// accumulation rule ends the Zeno sequence, the seated mode holds (y1 = y2 = 0, y3' = βq) and
/// the disc re-opens exactly when y3 reaches δ: t_reopen = t_∞ + (δ − y3(t_∞))/(βq).
#[test]
fn chatter_accumulates_then_seated_then_reopens_on_time() {
    let m = VesselValve::default();
    // slow pressure rise (βq = 0.1): the net force at the seat stays negative during the chatter
    let (beta, q, delta) = (1.0, 0.1, 3.0);
    let p = VesselValve::parameters(&ValvePoint::from_vector([0.39, delta, beta, q]).unwrap());
    let x0 = [0.5, 0.0, 2.0];
    for method in [Method::Dopri5, Method::Dop853] {
        let opts = SolverOptions::with(method, 1e-10, 1e-12);
        let tr = solve_hybrid(
            &Ivp::new(&m, &p, &x0, (0.0, 30.0)),
            &opts,
            &EventOptions::default(),
            &mut NoObserver,
        )
        .unwrap();
        let acc: Vec<&EventRecord> = tr
            .events
            .iter()
            .filter(|e| e.kind == EventKind::Accumulation)
            .collect();
        assert_eq!(acc.len(), 1, "{method:?}: {:?}", tr.stats);
        let a = acc[0];
        assert_eq!(a.mode_after, 1, "seated");
        assert_eq!(&a.x_after[..2], &[0.0, 0.0]);
        let impacts = tr
            .events
            .iter()
            .filter(|e| e.name == "impact" && e.t < a.t)
            .count();
        assert!(impacts > 20, "a Zeno sequence: {impacts} impacts");
        // most of the late rebounds are shorter than a step: found by the dip test only
        assert!(tr.stats.dips_found > impacts as u64 / 2, "{:?}", tr.stats);
        let reopen: Vec<&EventRecord> = tr.events.iter().filter(|e| e.name == "reopen").collect();
        assert_eq!(reopen.len(), 1);
        let expected = a.t + (delta - a.x_after[2]) / (beta * q);
        assert!(
            (reopen[0].t - expected).abs() < 1e-10,
            "{method:?}: reopen {} vs {expected}",
            reopen[0].t
        );
        assert_eq!(reopen[0].mode_after, 0);
        // after re-opening the disc lifts off: no immediate re-impact
        assert!(tr.x_final[0] > 0.0, "{:?}", tr.x_final);
    }
}

/// The event test left out on the steps where the lift provably stays above the seat
/// (`Hybrid::event_component`) changes nothing: the same steps, impacts, accumulations and
/// final state, bit for bit, as the solve that tests every step.
mod skipped_event_tests {
    use prv_integrate::*;
    use prv_model::{EventSpec, Hybrid, HybridVectorField, Parameterised, ValvePoint, VesselValve};

    /// The valve with its event functions as opaque ones (no `event_component`).
    struct Opaque(VesselValve);

    impl Parameterised for Opaque {
        fn parameter_names(&self) -> &[&'static str] {
            self.0.parameter_names()
        }
    }

    impl Hybrid for Opaque {
        fn modes(&self) -> &[&'static str] {
            self.0.modes()
        }
        fn initial_mode(&self, x: &[f64], xd: &[f64], p: &[f64]) -> usize {
            self.0.initial_mode(x, xd, p)
        }
        fn events(&self, mode: usize) -> &[EventSpec] {
            self.0.events(mode)
        }
        fn event_value(&self, mode: usize, e: usize, x: &[f64], xd: &[f64], p: &[f64]) -> f64 {
            self.0.event_value(mode, e, x, xd, p)
        }
        fn reset(&self, mode: usize, e: usize, x: &mut [f64], xd: &[f64], p: &[f64]) -> usize {
            self.0.reset(mode, e, x, xd, p)
        }
        fn accumulation(
            &self,
            mode: usize,
            e: usize,
            x: &mut [f64],
            xd: &[f64],
            p: &[f64],
        ) -> Option<usize> {
            self.0.accumulation(mode, e, x, xd, p)
        }
    }

    impl HybridVectorField for Opaque {
        fn dim(&self) -> usize {
            HybridVectorField::dim(&self.0)
        }
        fn mode_rhs(&self, mode: usize, x: &[f64], p: &[f64], dx: &mut [f64]) {
            self.0.mode_rhs(mode, x, p, dx)
        }
    }

    fn solve<F: HybridVectorField>(f: &F, beta: f64, method: Method) -> Trajectory {
        let p = VesselValve::parameters(&ValvePoint::from_vector([0.39, 3.0, beta, 5.0]).unwrap());
        let x0 = VesselValve::emergency_opening(3.0);
        let opts = SolverOptions {
            storage: Storage::Steps,
            ..SolverOptions::with(method, 3e-8, 1e-11)
        };
        let ivp = Ivp::new(f, &p, &x0, (0.0, 300.0));
        solve_hybrid(&ivp, &opts, &EventOptions::default(), &mut NoObserver).unwrap()
    }

    #[test]
    fn leaving_out_the_event_test_where_the_lift_keeps_its_side_changes_nothing() {
        // β = 3: chatter with accumulations (seatings) and re-openings; β = 12: impacts only
        for (beta, method) in [(3.0, Method::Dop853), (12.0, Method::Dopri5)] {
            let level = solve(&VesselValve::default(), beta, method);
            let opaque = solve(&Opaque(VesselValve::default()), beta, method);
            assert_eq!(opaque.stats.event_tests_skipped, 0);
            let s = level.stats;
            assert!(
                s.event_tests_skipped > s.accepted / 2 && s.events > 20,
                "β = {beta}: {s:?}"
            );
            assert_eq!(level.times, opaque.times, "β = {beta}");
            assert_eq!(level.states, opaque.states, "β = {beta}");
            assert_eq!(level.events, opaque.events, "β = {beta}");
            assert_eq!(level.x_final, opaque.x_final, "β = {beta}");
            let same = Stats {
                event_tests_skipped: 0,
                ..s
            };
            assert_eq!(same, opaque.stats, "β = {beta}");
        }
    }
}
