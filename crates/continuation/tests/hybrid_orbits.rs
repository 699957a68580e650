//! Impacting periodic orbits: the multi-segment BVP, saltation monodromy and continuation,
//! checked against closed forms (bouncing ball on a vibrating table) and against the event-aware
//! integrator (`solve_hybrid`): long simulation and a finite-difference Poincaré map.

use prv_continuation::{
    continue_hybrid_orbits, ContinuationSettings, HybridOrbit, HybridOrbitOptions,
    HybridOrbitProblem, HybridSpecialKind, SegmentSpec,
};
use prv_integrate::{
    solve_hybrid, EventKind, EventOptions, Ivp, Method, NoObserver, SolverOptions,
};
use prv_model::ValvePoint;
use prv_model::VesselValve;
use prv_zoo::{ImpactOscillator, VibratingTableBall};

#[test]
fn bouncing_ball_period_one_orbit_and_multipliers_match_the_closed_form() {
    let p = [9.81, 0.5, 0.1, 2.0 * std::f64::consts::PI * 5.0];
    let t = 2.0 * std::f64::consts::PI / p[3];
    // closed form: v⁺ = gT/2, cos θ0 = gT(1 − e) / (2(1 + e) A ω); the orbit with sin θ0 < 0
    // (the stable one for these values)
    let (th0, v0) = VibratingTableBall::period_one_orbit(&p);
    let guess = HybridOrbit {
        segments: vec![SegmentSpec { mode: 0, event: 0 }],
        starts: vec![p[2] * th0.sin() + 1e-3, v0 * 1.01, th0 + 0.01],
        durations: vec![t * 0.99],
    };
    let opts = HybridOrbitOptions {
        steps: 200,
        ..Default::default()
    };
    let problem = HybridOrbitProblem::new(
        &VibratingTableBall,
        &p,
        "A",
        &[SegmentSpec { mode: 0, event: 0 }],
        opts,
    )
    .unwrap();
    let settings = ContinuationSettings::default();
    let (_, pt) = problem.correct(&guess, p[2], &settings).unwrap();
    let x0 = &pt.orbit.starts;
    assert!((pt.period - t).abs() < 1e-12, "{}", pt.period);
    assert!((x0[1] - v0).abs() < 1e-10, "{} {v0}", x0[1]);
    assert!((x0[2] - th0).abs() < 1e-10, "{} {th0}", x0[2]);
    assert!((x0[0] - p[2] * th0.sin()).abs() < 1e-12);
    assert!(pt.residual < 1e-11 && pt.event_residual < 1e-11);
    assert!(
        pt.trivial_multiplier_error < 1e-9,
        "{}",
        pt.trivial_multiplier_error
    );
    // independent: Jacobian of the exact impact map by central differences
    let d = 1e-6;
    let mut jfd = [0.0; 4];
    for k in 0..2 {
        let (mut a, mut b) = ([th0, v0], [th0, v0]);
        a[k] += d;
        b[k] -= d;
        let (pa, pb) = (
            VibratingTableBall::next_impact(&p, a[0], a[1], t),
            VibratingTableBall::next_impact(&p, b[0], b[1], t),
        );
        jfd[k] = (pa.0 - pb.0) / (2.0 * d);
        jfd[2 + k] = (pa.1 - pb.1) / (2.0 * d);
    }
    let tr = jfd[0] + jfd[3];
    let det = jfd[0] * jfd[3] - jfd[1] * jfd[2];
    let (mu, k, _) = problem
        .multipliers(&problem.pack(&pt.orbit, p[2]).unwrap())
        .unwrap();
    let nt: Vec<_> = mu
        .iter()
        .enumerate()
        .filter(|(j, _)| *j != k)
        .map(|(_, z)| *z)
        .collect();
    let (s, pr) = (nt[0] + nt[1], nt[0] * nt[1]);
    assert!((s.re - tr).abs() < 1e-7 && s.im.abs() < 1e-7, "{s} vs {tr}");
    assert!(
        (pr.re - det).abs() < 1e-7 && pr.im.abs() < 1e-7,
        "{pr} vs {det}"
    );
}

// ---------------------------------------------------------------------------------------------
// The valve.

fn tight() -> SolverOptions {
    SolverOptions::with(Method::Dop853, 1e-12, 1e-13)
}

/// The settled emergency-opening chatter at (ζ, β, q) and its last two impacts.
fn settled_orbit(p: &[f64; 4], t_end: f64) -> (HybridOrbit, prv_integrate::Trajectory) {
    let v = VesselValve::default();
    let tr = solve_hybrid(
        &Ivp::new(&v, p, &VesselValve::emergency_opening(p[1]), (0.0, t_end)),
        &tight(),
        &EventOptions::default(),
        &mut NoObserver,
    )
    .unwrap();
    let imp: Vec<_> = tr
        .events
        .iter()
        .filter(|e| e.name == "impact" && e.kind == EventKind::Crossing)
        .cloned()
        .collect();
    assert!(imp.len() > 3);
    let orbit = HybridOrbit::from_events(&imp[imp.len() - 2..]).unwrap();
    (orbit, tr)
}

/// The post-impact-to-post-impact map (y2⁺, y3) ↦ (y2⁺, y3) by `solve_hybrid`.
fn poincare(p: &[f64; 4], y2: f64, y3: f64, t_max: f64) -> [f64; 2] {
    let tr = solve_hybrid(
        &Ivp::new(&VesselValve::default(), p, &[0.0, y2, y3], (0.0, t_max)).with_mode(Some(0)),
        &tight(),
        &EventOptions::default(),
        &mut NoObserver,
    )
    .unwrap();
    let e = tr.events.iter().find(|e| e.name == "impact").unwrap();
    [e.x_after[1], e.x_after[2]]
}

#[test]
fn valve_period_one_chatter_matches_simulation_and_fd_poincare_multipliers() {
    let p = VesselValve::parameters(&ValvePoint::from_vector([0.39, 3.0, 3.0, 5.0]).unwrap());
    let (guess, tr) = settled_orbit(&p, 150.0);
    let v = VesselValve::default();
    let seg = guess.segments.clone();
    let problem =
        HybridOrbitProblem::new(&v, &p, "q", &seg, HybridOrbitOptions::default()).unwrap();
    let (_, pt) = problem
        .correct(&guess, 5.0, &ContinuationSettings::default())
        .unwrap();
    assert_eq!(pt.events_per_period, 1);
    assert!(pt.residual < 1e-10 && pt.event_residual < 1e-10);
    assert!(
        pt.trivial_multiplier_error < 1e-8,
        "{}",
        pt.trivial_multiplier_error
    );
    // the simulated last period (settled: the simulation converged onto the stable orbit)
    let imp: Vec<_> = tr.events.iter().filter(|e| e.name == "impact").collect();
    let n = imp.len();
    let t_sim = imp[n - 1].t - imp[n - 2].t;
    assert!((pt.period - t_sim).abs() < 1e-6, "{} vs {t_sim}", pt.period);
    assert!(
        (pt.event_rates[0] - imp[n - 1].x_before[1]).abs() < 1e-6,
        "impact velocity {} vs {}",
        pt.event_rates[0],
        imp[n - 1].x_before[1]
    );
    // y1max of the simulation by dense output, refined by golden section
    let (mut a, mut b) = (imp[n - 2].t, imp[n - 1].t);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let y1 = |t: f64| tr.at(t).unwrap()[0];
    for _ in 0..200 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if y1(c) > y1(d) {
            b = d
        } else {
            a = c
        }
    }
    let y1max_sim = y1(0.5 * (a + b));
    assert!(
        (pt.event_maxima[0] - y1max_sim).abs() < 1e-6,
        "{} vs {y1max_sim}",
        pt.event_maxima[0]
    );
    assert!((y1max_sim - 5.6576).abs() < 1e-4, "{y1max_sim}");
    // stability against the FD Jacobian of the Poincaré map from solve_hybrid
    let x0 = &pt.orbit.starts;
    let d = 1e-5;
    let mut j = [0.0; 4];
    for k in 0..2 {
        let (mut a, mut b) = ([x0[1], x0[2]], [x0[1], x0[2]]);
        a[k] += d;
        b[k] -= d;
        let (pa, pb) = (
            poincare(&p, a[0], a[1], 2.0 * pt.period),
            poincare(&p, b[0], b[1], 2.0 * pt.period),
        );
        j[k] = (pa[0] - pb[0]) / (2.0 * d);
        j[2 + k] = (pa[1] - pb[1]) / (2.0 * d);
    }
    let (tr2, det) = (j[0] + j[3], j[0] * j[3] - j[1] * j[2]);
    let u = problem.pack(&pt.orbit, 5.0).unwrap();
    let (mu, k, _) = problem.multipliers(&u).unwrap();
    let nt: Vec<_> = mu
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != k)
        .map(|(_, z)| *z)
        .collect();
    let (s, pr) = (nt[0] + nt[1], nt[0] * nt[1]);
    assert!(
        (s.re - tr2).abs() < 1e-6 && s.im.abs() < 1e-6,
        "trace {s} vs {tr2}"
    );
    assert!(
        (pr.re - det).abs() < 1e-6 && pr.im.abs() < 1e-6,
        "det {pr} vs {det}"
    );
    assert!(pt.stable());
}

#[test]
fn valve_chatter_branch_in_q_keeps_one_impact_and_small_residuals() {
    let p = VesselValve::parameters(&ValvePoint::from_vector([0.39, 3.0, 3.0, 5.0]).unwrap());
    let (guess, _) = settled_orbit(&p, 150.0);
    let settings = ContinuationSettings {
        ds: 0.05,
        ds_max: 0.2,
        max_steps: 15,
        newton_tol: 1e-10,
        bounds: vec![(4.0, 6.0)],
        ..Default::default()
    };
    let br = continue_hybrid_orbits(
        &VesselValve::default(),
        &p,
        &guess,
        "q",
        &settings,
        &HybridOrbitOptions::default(),
    )
    .unwrap();
    assert!(br.points.len() > 3);
    for pt in &br.points {
        assert_eq!(pt.events_per_period, 1);
        assert!(pt.residual < 1e-9 && pt.event_residual < 1e-9);
        assert!(pt.trivial_multiplier_error < 1e-7);
        assert!(pt.event_rates[0] < 0.0);
    }
    // independent check at the last point: simulate from its start and compare the period
    let last = br.points.last().unwrap();
    let mut pq = p;
    pq[3] = last.parameter;
    let x0 = &last.orbit.starts;
    let tr = solve_hybrid(
        &Ivp::new(&VesselValve::default(), &pq, x0, (0.0, 1.5 * last.period)).with_mode(Some(0)),
        &tight(),
        &EventOptions::default(),
        &mut NoObserver,
    )
    .unwrap();
    let e = tr.events.iter().find(|e| e.name == "impact").unwrap();
    assert!(
        (e.t - last.period).abs() < 1e-6,
        "{} vs {}",
        e.t,
        last.period
    );
    let _ = HybridSpecialKind::Fold;
}

/// Impacts (crossings) of a simulation from the start of a branch point, over `periods` periods.
fn impacts_from(p: &[f64; 4], x0: &[f64], t_end: f64) -> Vec<prv_integrate::EventRecord> {
    solve_hybrid(
        &Ivp::new(&VesselValve::default(), p, x0, (0.0, t_end)).with_mode(Some(0)),
        &tight(),
        &EventOptions::default(),
        &mut NoObserver,
    )
    .unwrap()
    .events
    .into_iter()
    .filter(|e| e.name == "impact")
    .collect()
}

#[test]
fn valve_beta6_branch_grazing_and_period_doubling_are_located_and_confirmed_by_simulation() {
    let p = VesselValve::parameters(&ValvePoint::from_vector([0.39, 3.0, 6.0, 5.0]).unwrap());
    let (guess, _) = settled_orbit(&p, 150.0);
    let opts = HybridOrbitOptions {
        steps: 1000,
        ..Default::default()
    };
    let run = |ds: f64, bound: (f64, f64), steps: usize| {
        let s = ContinuationSettings {
            ds,
            ds_max: 0.1,
            max_steps: steps,
            newton_tol: 1e-9,
            bounds: vec![bound],
            ..Default::default()
        };
        continue_hybrid_orbits(&VesselValve::default(), &p, &guess, "q", &s, &opts).unwrap()
    };
    // down: the interior minimum of y1 touches the seat (grazing)
    let down = run(-0.05, (4.0, 6.0), 40);
    let g = down
        .special
        .iter()
        .find(|s| s.kind == HybridSpecialKind::Grazing)
        .expect("grazing");
    let qg = g.point.parameter;
    assert!(g.point.interior_minima[0].abs() < 1e-6);
    // simulation: above the grazing point the orbit has one impact per period, below it a new
    // low-velocity impact appears near the interior minimum
    for (dq, extra) in [(0.02, false), (-0.02, true)] {
        let pt = down
            .points
            .iter()
            .min_by(|a, b| {
                (a.parameter - qg - dq)
                    .abs()
                    .total_cmp(&(b.parameter - qg - dq).abs())
            })
            .unwrap();
        let mut pq = p;
        pq[3] = pt.parameter;
        let imp = impacts_from(&pq, &pt.orbit.starts, 0.999 * pt.period);
        assert_eq!(!imp.is_empty(), extra, "q = {} dq = {dq}", pt.parameter);
    }
    // up: period doubling, a multiplier through −1
    let up = run(0.05, (4.0, 6.5), 100);
    let pd = up
        .special
        .iter()
        .find(|s| s.kind == HybridSpecialKind::PeriodDoubling)
        .expect("period doubling");
    let m = pd
        .point
        .multipliers
        .iter()
        .map(|z| (z + 1.0).norm())
        .fold(f64::INFINITY, f64::min);
    assert!(m < 1e-6, "{m}");
    assert!(up
        .points
        .iter()
        .all(|pt| pt.stable() == (pt.parameter < pd.point.parameter)));
    // simulation from the orbit: below the PD point perturbations decay, above they grow
    for (dq, decays) in [(-0.1, true), (0.1, false)] {
        let pt = up
            .points
            .iter()
            .min_by(|a, b| {
                (a.parameter - pd.point.parameter - dq)
                    .abs()
                    .total_cmp(&(b.parameter - pd.point.parameter - dq).abs())
            })
            .unwrap();
        let mut pq = p;
        pq[3] = pt.parameter;
        let mut x0 = pt.orbit.starts.clone();
        x0[1] += 1e-4;
        let imp = impacts_from(&pq, &x0, 20.5 * pt.period);
        let first = (imp[0].x_before[1] - pt.event_rates[0]).abs();
        let last = (imp[imp.len() - 1].x_before[1] - pt.event_rates[0]).abs();
        assert_eq!(
            last < first,
            decays,
            "q = {}: {first} -> {last}",
            pt.parameter
        );
    }
}

#[test]
fn valve_beta6_period_doubling_branch_switch_gives_period_two_orbits_confirmed_by_simulation() {
    let p = VesselValve::parameters(&ValvePoint::from_vector([0.39, 3.0, 6.0, 5.0]).unwrap());
    let (guess, _) = settled_orbit(&p, 150.0);
    let opts = HybridOrbitOptions {
        steps: 1000,
        ..Default::default()
    };
    let s = ContinuationSettings {
        ds: 0.05,
        ds_max: 0.1,
        max_steps: 100,
        newton_tol: 1e-9,
        bounds: vec![(4.0, 6.5)],
        ..Default::default()
    };
    let v = VesselValve::default();
    let up = continue_hybrid_orbits(&v, &p, &guess, "q", &s, &opts).unwrap();
    let pd = up
        .special
        .iter()
        .find(|s| s.kind == HybridSpecialKind::PeriodDoubling)
        .unwrap();
    let s2 = ContinuationSettings {
        ds: 0.02,
        ds_max: 0.05,
        max_steps: 30,
        ..s.clone()
    };
    let db = prv_continuation::continue_from_period_doubling(&v, &p, "q", &pd.point, &s2, &opts)
        .unwrap();
    assert!(db.points.len() > 20);
    let last = db.points.last().unwrap();
    assert_eq!(last.events_per_period, 2);
    // a genuine period-2 orbit: the two impacts differ, the period is near twice the PD period
    assert!((last.event_rates[0] - last.event_rates[1]).abs() > 0.5);
    assert!((last.period - 2.0 * pd.point.period).abs() < 0.05);
    for pt in &db.points {
        assert!(pt.residual < 1e-9 && pt.trivial_multiplier_error < 1e-7);
    }
    // subcritical: the period-2 orbits lie below the PD point and are unstable
    assert!(db
        .points
        .iter()
        .all(|pt| pt.parameter < pd.point.parameter + 1e-9));
    assert!(!last.stable());
    // the event-aware integrator from the orbit's start reproduces both impacts
    let mut pq = p;
    pq[3] = last.parameter;
    let imp = impacts_from(&pq, &last.orbit.starts[..3], 1.01 * last.period);
    assert!(imp.len() >= 2, "{} impacts", imp.len());
    let t0 = last.orbit.durations[0];
    assert!((imp[0].t - t0).abs() < 1e-6, "{} vs {t0}", imp[0].t);
    assert!(
        (imp[1].t - last.period).abs() < 1e-6,
        "{} vs {}",
        imp[1].t,
        last.period
    );
    assert!((imp[0].x_before[1] - last.event_rates[0]).abs() < 1e-6);
    assert!((imp[1].x_before[1] - last.event_rates[1]).abs() < 1e-6);
}

#[test]
fn impact_oscillator_one_impact_orbit_and_multipliers_match_the_closed_form_to_1e_8() {
    let p = [0.1, 0.8, 1.0, 0.8];
    let t = 2.0 * std::f64::consts::PI / p[1];
    let seg = [SegmentSpec { mode: 0, event: 0 }];
    let mut checked = 0;
    for (phi, v) in ImpactOscillator::one_impact_orbits(&p) {
        // physical: approaching impact, free flight below the stop
        let physical = v > 0.0
            && (1..1000).all(|k| ImpactOscillator::lift(&p, phi, v, t * k as f64 / 1000.0) < p[2]);
        if !physical {
            continue;
        }
        let exact = [p[2], -p[3] * v, phi.cos(), phi.sin()];
        // closed-form multipliers: block-triangular monodromy (the saltation matrix
        // S = [[−e, 0], [(a⁺ + e a⁻)/V, −e]] on (x, v), identity on (c, s)):
        // eig(S Φ_h(T)) ∪ {1, e^{−2T}}
        let c = phi.cos();
        let (am, ap) = (-2.0 * p[0] * v - p[2] + c, 2.0 * p[0] * p[3] * v - p[2] + c);
        let s = [-p[3], 0.0, (ap + p[3] * am) / v, -p[3]];
        let ph = ImpactOscillator::free_fundamental(p[0], t);
        let m = [
            s[0] * ph[0] + s[1] * ph[2],
            s[0] * ph[1] + s[1] * ph[3],
            s[2] * ph[0] + s[3] * ph[2],
            s[2] * ph[1] + s[3] * ph[3],
        ];
        let (tr, det) = (m[0] + m[3], m[0] * m[3] - m[1] * m[2]);
        let disc = num_complex::Complex64::new(tr * tr - 4.0 * det, 0.0).sqrt();
        let mut want = [
            num_complex::Complex64::new(1.0, 0.0),
            num_complex::Complex64::new((-2.0 * t).exp(), 0.0),
            (tr + disc) / 2.0,
            (tr - disc) / 2.0,
        ];
        want.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
        let mut errors = Vec::new();
        for steps in [2000, 4000] {
            let opts = HybridOrbitOptions {
                steps,
                ..Default::default()
            };
            let problem =
                HybridOrbitProblem::new(&ImpactOscillator, &p, "sigma", &seg, opts).unwrap();
            let guess = HybridOrbit {
                segments: seg.to_vec(),
                starts: vec![
                    exact[0] + 1e-3,
                    exact[1] * 1.01,
                    (phi + 0.01).cos(),
                    (phi + 0.01).sin(),
                ],
                durations: vec![t * 0.999],
            };
            let (_, pt) = problem
                .correct(&guess, p[2], &ContinuationSettings::default())
                .unwrap();
            let x0 = &pt.orbit.starts;
            let orbit_err = (0..4)
                .map(|i| (x0[i] - exact[i]).abs())
                .fold((pt.period - t).abs(), f64::max);
            let mu_err = pt
                .multipliers
                .iter()
                .zip(&want)
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max);
            eprintln!(
                "phi {phi:.6} V {v:.6}, {steps} RK4 steps: orbit error {orbit_err:.2e}, multiplier error {mu_err:.2e}, trivial {:.2e}; multipliers {:?}",
                pt.trivial_multiplier_error, pt.multipliers
            );
            assert!(orbit_err < 1e-8, "{orbit_err}");
            assert!(mu_err < 1e-8, "{mu_err}");
            assert!(pt.trivial_multiplier_error < 1e-8);
            errors.push(orbit_err);
        }
        // RK4: halving the step divides the error by 2⁴ (≥ 10 allowed for rounding)
        assert!(errors[0] / errors[1] > 10.0, "{errors:?}");
        checked += 1;
    }
    assert!(checked >= 1, "no physical one-impact orbit at {p:?}");
}
