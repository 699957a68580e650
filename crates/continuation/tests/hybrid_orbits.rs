//! Impacting periodic orbits: the multi-segment BVP, saltation monodromy and continuation,
//! checked against closed forms (bouncing ball on a vibrating table) and against the event-aware
//! integrator (`solve_hybrid`): long simulation and a finite-difference Poincaré map.

use prv_continuation::{
    continue_hybrid_orbits, ContinuationSettings, HybridOrbit, HybridOrbitOptions,
    HybridOrbitProblem, HybridSpecialKind, SegmentSpec,
};
use prv_integrate::{solve_hybrid, EventKind, EventOptions, Method, NoObserver, SolverOptions};
use prv_model::ValvePoint;
use prv_model::{Crossing, EventSpec, Hybrid, HybridVectorField, Parameterised, VesselValve};

// ---------------------------------------------------------------------------------------------
// Bouncing ball on a table s(t) = A sin θ, θ' = ω; state (x, v, θ); impact when x − A sin θ
// falls through 0; v⁺ = (1 + e) A ω cos θ − e v⁻, θ⁺ = θ − 2π (a period-1 orbit spans one
// forcing period).

struct Ball;
const BALL_EVENTS: [EventSpec; 1] = [EventSpec {
    name: "impact",
    direction: Crossing::Falling,
}];
// p = [g, e, A, omega]
impl Parameterised for Ball {
    fn parameter_names(&self) -> &[&'static str] {
        &["g", "e", "A", "omega"]
    }
}
impl Hybrid for Ball {
    fn modes(&self) -> &[&'static str] {
        &["flight"]
    }
    fn initial_mode(&self, _: &[f64], _: &[f64], _: &[f64]) -> usize {
        0
    }
    fn events(&self, _: usize) -> &[EventSpec] {
        &BALL_EVENTS
    }
    fn event_value(&self, _: usize, _: usize, x: &[f64], _: &[f64], p: &[f64]) -> f64 {
        x[0] - p[2] * x[2].sin()
    }
    fn reset(&self, _: usize, _: usize, x: &mut [f64], _: &[f64], p: &[f64]) -> usize {
        x[1] = (1.0 + p[1]) * p[2] * p[3] * x[2].cos() - p[1] * x[1];
        // the phase lives on a circle: one forcing period per impact is wrapped back
        x[2] -= 2.0 * std::f64::consts::PI;
        0
    }
}
impl HybridVectorField for Ball {
    fn dim(&self) -> usize {
        3
    }
    fn mode_rhs(&self, _: usize, x: &[f64], p: &[f64], dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = -p[0];
        dx[2] = p[3];
    }
}

/// The exact next-impact map of the ball in (θ, v⁺) from (θ, v⁺): the flight is a parabola and
/// the impact time solves A sin θ + v τ − g τ²/2 = A sin(θ + ωτ) (Newton from `tau0`).
fn ball_map(p: &[f64], th: f64, v: f64, tau0: f64) -> (f64, f64) {
    let (g, e, a, w) = (p[0], p[1], p[2], p[3]);
    let mut tau = tau0;
    for _ in 0..60 {
        let f = a * th.sin() + v * tau - 0.5 * g * tau * tau - a * (th + w * tau).sin();
        let df = v - g * tau - a * w * (th + w * tau).cos();
        let d = f / df;
        tau -= d;
        if d.abs() < 1e-15 {
            break;
        }
    }
    let th1 = th + w * tau;
    let vm = v - g * tau;
    (th1, (1.0 + e) * a * w * th1.cos() - e * vm)
}

#[test]
fn bouncing_ball_period_one_orbit_and_multipliers_match_the_closed_form() {
    let p = [9.81, 0.5, 0.1, 2.0 * std::f64::consts::PI * 5.0];
    let t = 2.0 * std::f64::consts::PI / p[3];
    // closed form: v⁺ = gT/2, cos θ0 = gT(1 − e) / (2(1 + e) A ω); the orbit with sin θ0 < 0
    // (the stable one for these values)
    let c = p[0] * t * (1.0 - p[1]) / (2.0 * (1.0 + p[1]) * p[2] * p[3]);
    let th0 = -c.acos();
    let v0 = p[0] * t / 2.0;
    let guess = HybridOrbit {
        segments: vec![SegmentSpec { mode: 0, event: 0 }],
        starts: vec![p[2] * th0.sin() + 1e-3, v0 * 1.01, th0 + 0.01],
        durations: vec![t * 0.99],
    };
    let opts = HybridOrbitOptions {
        steps: 200,
        ..Default::default()
    };
    let problem =
        HybridOrbitProblem::new(&Ball, &p, "A", &[SegmentSpec { mode: 0, event: 0 }], opts)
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
        let (pa, pb) = (ball_map(&p, a[0], a[1], t), ball_map(&p, b[0], b[1], t));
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
        &v,
        p,
        &VesselValve::emergency_opening(p[1]),
        None,
        (0.0, t_end),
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
        &VesselValve::default(),
        p,
        &[0.0, y2, y3],
        Some(0),
        (0.0, t_max),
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
        &VesselValve::default(),
        &pq,
        x0,
        Some(0),
        (0.0, 1.5 * last.period),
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
        &VesselValve::default(),
        p,
        x0,
        Some(0),
        (0.0, t_end),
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

// ---------------------------------------------------------------------------------------------
// Harmonically forced linear oscillator against a rigid stop (Shaw 1985, Peterka 1974):
// x'' + 2ξx' + x = cos(ωt), x ≤ σ, impact when σ − x falls through 0, v⁺ = −e v⁻. Autonomous with
// the forcing (c, s) = (cos ωt, sin ωt) generated by c' = −ωs + c(1 − c² − s²),
// s' = ωc + s(1 − c² − s²): the unit circle is an attracting invariant circle (radial multiplier
// e^{−2T} per period), on which the (x, v) flow is linear.

struct StopOscillator;
const STOP_EVENTS: [EventSpec; 1] = [EventSpec {
    name: "impact",
    direction: Crossing::Falling,
}];
// p = [xi, omega, sigma, e]
impl Parameterised for StopOscillator {
    fn parameter_names(&self) -> &[&'static str] {
        &["xi", "omega", "sigma", "e"]
    }
}
impl Hybrid for StopOscillator {
    fn modes(&self) -> &[&'static str] {
        &["flight"]
    }
    fn initial_mode(&self, _: &[f64], _: &[f64], _: &[f64]) -> usize {
        0
    }
    fn events(&self, _: usize) -> &[EventSpec] {
        &STOP_EVENTS
    }
    fn event_value(&self, _: usize, _: usize, x: &[f64], _: &[f64], p: &[f64]) -> f64 {
        p[2] - x[0]
    }
    fn reset(&self, _: usize, _: usize, x: &mut [f64], _: &[f64], p: &[f64]) -> usize {
        x[0] = p[2];
        x[1] *= -p[3];
        0
    }
    fn reset_jacobian(&self, _: usize, _: usize, _: &[f64], _: &[f64], p: &[f64], jac: &mut [f64]) {
        jac[..16].iter_mut().for_each(|v| *v = 0.0);
        jac[5] = -p[3];
        jac[10] = 1.0;
        jac[15] = 1.0;
    }
}
impl HybridVectorField for StopOscillator {
    fn dim(&self) -> usize {
        4
    }
    fn mode_rhs(&self, _: usize, x: &[f64], p: &[f64], dx: &mut [f64]) {
        let (xi, w) = (p[0], p[1]);
        let g = 1.0 - x[2] * x[2] - x[3] * x[3];
        dx[0] = x[1];
        dx[1] = -2.0 * xi * x[1] - x[0] + x[2];
        dx[2] = -w * x[3] + x[2] * g;
        dx[3] = w * x[2] + x[3] * g;
    }
    fn mode_jacobian(&self, _: usize, x: &[f64], p: &[f64], jac: &mut [f64]) {
        let (xi, w) = (p[0], p[1]);
        let (c, s) = (x[2], x[3]);
        let g = 1.0 - c * c - s * s;
        jac[..16].copy_from_slice(&[
            0.0,
            1.0,
            0.0,
            0.0,
            -1.0,
            -2.0 * xi,
            1.0,
            0.0,
            0.0,
            0.0,
            g - 2.0 * c * c,
            -w - 2.0 * c * s,
            0.0,
            0.0,
            w - 2.0 * c * s,
            g - 2.0 * s * s,
        ]);
    }
}

/// The closed-form period-1 one-impact orbits of [`StopOscillator`]: `(φ, V)` with the impact at
/// forcing phase φ, pre-impact velocity V > 0, period T = 2π/ω. With the forced response
/// `x_p = A cos(ωt + φ) + B sin(ωt + φ)` (A = (1 − ω²)/D, B = 2ξω/D, D = (1 − ω²)² + (2ξω)²),
/// `P = x_p(0)`, `Q = x_p'(0)`, and the free response's fundamental matrix `Φ_h(T)`, periodicity
/// `Φ_h (σ − P, −eV − Q) = (σ − P, V − Q)` gives `eV + Q = k(σ − P)`, `k = (Φ11 − 1)/Φ12`, and
/// `(σ − P) α = −(1 + 1/e) Q` with `α = Φ21 − k(Φ22 + 1/e)`: `a cos φ + b sin φ = ασ`,
/// `a = αA − (1 + 1/e)ωB`, `b = αB + (1 + 1/e)ωA`, so `φ = atan2(b, a) ± acos(ασ/√(a² + b²))`.
fn stop_orbits(p: &[f64]) -> Vec<(f64, f64)> {
    let (xi, w, sigma, e) = (p[0], p[1], p[2], p[3]);
    let t = 2.0 * std::f64::consts::PI / w;
    let d = (1.0 - w * w).powi(2) + (2.0 * xi * w).powi(2);
    let (a_, b_) = ((1.0 - w * w) / d, 2.0 * xi * w / d);
    let ph = free_fundamental(xi, t);
    let k = (ph[0] - 1.0) / ph[1];
    let alpha = ph[2] - k * (ph[3] + 1.0 / e);
    let be = 1.0 + 1.0 / e;
    let (a, b) = (alpha * a_ - be * w * b_, alpha * b_ + be * w * a_);
    let r = a.hypot(b);
    let mut out = Vec::new();
    for sign in [1.0, -1.0] {
        let phi = b.atan2(a) + sign * (alpha * sigma / r).acos();
        let pp = a_ * phi.cos() + b_ * phi.sin();
        let qq = w * (b_ * phi.cos() - a_ * phi.sin());
        let v = (k * (sigma - pp) - qq) / e;
        out.push((phi, v));
    }
    out
}

/// `Φ_h(t)` of `x'' + 2ξx' + x = 0` (row-major), ξ < 1.
fn free_fundamental(xi: f64, t: f64) -> [f64; 4] {
    let wd = (1.0 - xi * xi).sqrt();
    let (c, s, d) = ((wd * t).cos(), (wd * t).sin(), (-xi * t).exp());
    [
        d * (c + xi / wd * s),
        d * s / wd,
        -d * s / wd,
        d * (c - xi / wd * s),
    ]
}

/// The exact lift `x(t)` of the closed-form orbit (φ, V) at time t after the impact.
fn stop_lift(p: &[f64], phi: f64, v: f64, t: f64) -> f64 {
    let (xi, w, sigma, e) = (p[0], p[1], p[2], p[3]);
    let d = (1.0 - w * w).powi(2) + (2.0 * xi * w).powi(2);
    let (a_, b_) = ((1.0 - w * w) / d, 2.0 * xi * w / d);
    let xp = |t: f64| a_ * (w * t + phi).cos() + b_ * (w * t + phi).sin();
    let (u0, w0) = (
        sigma - xp(0.0),
        -e * v - w * (b_ * phi.cos() - a_ * phi.sin()),
    );
    let ph = free_fundamental(xi, t);
    xp(t) + ph[0] * u0 + ph[1] * w0
}

#[test]
fn impact_oscillator_one_impact_orbit_and_multipliers_match_the_closed_form_to_1e_8() {
    let p = [0.1, 0.8, 1.0, 0.8];
    let t = 2.0 * std::f64::consts::PI / p[1];
    let seg = [SegmentSpec { mode: 0, event: 0 }];
    let mut checked = 0;
    for (phi, v) in stop_orbits(&p) {
        // physical: approaching impact, free flight below the stop
        let physical =
            v > 0.0 && (1..1000).all(|k| stop_lift(&p, phi, v, t * k as f64 / 1000.0) < p[2]);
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
        let ph = free_fundamental(p[0], t);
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
                HybridOrbitProblem::new(&StopOscillator, &p, "sigma", &seg, opts).unwrap();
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
