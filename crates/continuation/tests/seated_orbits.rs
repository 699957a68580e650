//! Impacting orbits with a seated (rest) phase: an impact that sticks maps into the seated mode,
//! the re-opening event maps back to free flight. Checked against the event-aware integrator
//! (`solve_hybrid` from the lift-off state (0, 0, δ)) and a finite-difference monodromy of its
//! flow, and on a non-valve system with a sticking phase whose orbit is known in closed form.

use prv_continuation::core::linalg::eigenvalues;
use prv_continuation::{
    continue_hybrid_orbits, ContinuationSettings, HybridBranch, HybridOrbit, HybridOrbitOptions,
    HybridOrbitPoint, HybridOrbitProblem, HybridSpecialKind,
};
use prv_integrate::{
    solve_hybrid, EventOptions, Ivp, Method, NoObserver, SolverOptions, Trajectory,
};
use prv_model::valve::{FREE, SEATED};
use prv_model::{SeatContact, VesselValve};
use prv_zoo::StickingStop;

const DELTA: f64 = 3.0;

fn tight() -> SolverOptions {
    SolverOptions::with(Method::Dop853, 1e-12, 1e-13)
}

fn simulate(m: &VesselValve, p: &[f64], x0: &[f64], t_end: f64) -> Trajectory {
    solve_hybrid(
        &Ivp::new(m, p, x0, (0.0, t_end)),
        &tight(),
        &EventOptions::default(),
        &mut NoObserver,
    )
    .unwrap()
}

/// The settled orbit from the emergency opening: the events between the last two re-openings.
fn settled(m: &VesselValve, p: &[f64]) -> HybridOrbit {
    let tr = simulate(m, p, &VesselValve::emergency_opening(DELTA), 200.0);
    let reopen: Vec<usize> = (0..tr.events.len())
        .filter(|&k| tr.events[k].name == "reopen")
        .collect();
    assert!(reopen.len() >= 2, "no seated phase: {:?}", tr.events.len());
    let (a, b) = (reopen[reopen.len() - 2], reopen[reopen.len() - 1]);
    HybridOrbit::from_events(&tr.events[a..=b]).unwrap()
}

/// Period, impact velocities and seated duration of one period simulated from the lift-off
/// state (0, 0, δ): up to the first re-opening.
fn direct(m: &VesselValve, p: &[f64], period: f64) -> (f64, Vec<f64>, f64) {
    let tr = simulate(m, p, &VesselValve::emergency_opening(DELTA), 1.5 * period);
    let reopen = tr.events.iter().position(|e| e.name == "reopen").unwrap();
    let ev = &tr.events[..=reopen];
    let v = ev
        .iter()
        .filter(|e| e.name == "impact")
        .map(|e| e.x_before[1])
        .collect();
    let stick = ev.iter().find(|e| e.mode_after == SEATED).unwrap();
    (ev[reopen].t, v, ev[reopen].t - stick.t)
}

/// Eigenvalues (by decreasing modulus) of the finite-difference monodromy of the event-aware
/// flow over one period from the middle of the first free flight.
fn fd_multipliers(m: &VesselValve, p: &[f64], pt: &HybridOrbitPoint) -> Vec<f64> {
    let xm = simulate(m, p, &pt.orbit.starts[..3], 0.5 * pt.orbit.durations[0]).x_final;
    let eps = 1e-5;
    let mut mono = vec![0.0; 9];
    for k in 0..3 {
        let (mut a, mut b) = (xm.clone(), xm.clone());
        a[k] += eps;
        b[k] -= eps;
        let ya = simulate(m, p, &a, pt.period).x_final;
        let yb = simulate(m, p, &b, pt.period).x_final;
        for r in 0..3 {
            mono[r * 3 + k] = (ya[r] - yb[r]) / (2.0 * eps);
        }
    }
    let mut mu: Vec<f64> = eigenvalues(&mono, 3)
        .unwrap()
        .iter()
        .map(|z| z.norm())
        .collect();
    mu.sort_by(|a, b| b.total_cmp(a));
    mu
}

fn branch(m: &VesselValve, p: &[f64], orbit: &HybridOrbit, ds: f64, q: (f64, f64)) -> HybridBranch {
    let s = ContinuationSettings {
        ds,
        ds_max: 0.05,
        max_steps: 40,
        newton_tol: 1e-11,
        bounds: vec![q],
        ..Default::default()
    };
    continue_hybrid_orbits(m, p, orbit, "q", &s, &HybridOrbitOptions::default()).unwrap()
}

/// Checks a branch point against the direct simulation and the finite-difference monodromy.
fn check_point(m: &VesselValve, zeta: f64, beta: f64, pt: &HybridOrbitPoint) {
    let p = [zeta, DELTA, beta, pt.parameter];
    let (period, v, seated) = direct(m, &p, pt.period);
    assert!(
        (period - pt.period).abs() < 1e-8,
        "period {period} vs {}",
        pt.period
    );
    let vb: Vec<f64> = pt
        .orbit
        .segments
        .iter()
        .zip(&pt.event_rates)
        .filter(|(s, _)| s.mode == FREE)
        .map(|(_, r)| *r)
        .collect();
    assert_eq!(v.len(), vb.len(), "impacts {v:?} vs {vb:?}");
    for (a, b) in v.iter().zip(&vb) {
        assert!((a - b).abs() < 1e-6, "impact velocity {a} vs {b}");
    }
    let sb: f64 = pt
        .orbit
        .segments
        .iter()
        .zip(&pt.orbit.durations)
        .filter(|(s, _)| s.mode == SEATED)
        .map(|(_, t)| *t)
        .sum();
    assert!((seated - sb).abs() < 1e-8, "seated {seated} vs {sb}");
    // rank-deficient monodromy: the trivial 1 and n − 1 structural zeros
    assert_eq!(pt.structural_zeros, 2);
    assert!(
        pt.trivial_multiplier_error < 1e-8,
        "{}",
        pt.trivial_multiplier_error
    );
    assert!(
        pt.zero_multiplier_error < 1e-10,
        "{}",
        pt.zero_multiplier_error
    );
    assert!(pt.stable());
    assert_eq!(pt.signature_violation, None);
    let fd = fd_multipliers(m, &p, pt);
    let mut bv: Vec<f64> = pt.multipliers.iter().map(|z| z.norm()).collect();
    bv.sort_by(|a, b| b.total_cmp(a));
    for (a, b) in fd.iter().zip(&bv) {
        assert!(
            (a - b).abs() < 1e-6,
            "q = {}: multipliers {fd:?} vs {bv:?}, rates {:?}",
            pt.parameter,
            pt.event_rates
        );
    }
}

#[test]
fn plastic_seat_orbit_with_seated_phase_continued_in_q() {
    let (zeta, beta) = (0.39, 12.0);
    let m = VesselValve::new(SeatContact::new(0.0).unwrap()).unwrap();
    let p = [zeta, DELTA, beta, 0.5];
    let orbit = settled(&m, &p);
    assert_eq!(orbit.segments.len(), 2);
    let up = branch(&m, &p, &orbit, 0.02, (0.2, 1.5));
    let down = branch(&m, &p, &orbit, -0.02, (0.2, 1.5));
    for br in [&up, &down] {
        assert!(br.points.len() > 5);
        for pt in br.points.iter().step_by(4) {
            if pt.orbit.durations.iter().all(|t| *t > 1e-3) {
                check_point(&m, zeta, beta, pt);
            }
        }
    }
    // the seated phase shrinks to nothing where the impact happens at the re-opening
    // pressure y3 = δ: located as a zero duration, with the simulated impact at y3 = δ there
    let zd = up
        .special
        .iter()
        .find(|s| s.kind == HybridSpecialKind::ZeroDuration)
        .expect("zero seated duration");
    let pz = [zeta, DELTA, beta, zd.point.parameter];
    let tr = simulate(
        &m,
        &pz,
        &VesselValve::emergency_opening(DELTA),
        1.5 * zd.point.period,
    );
    let imp = tr.events.iter().find(|e| e.name == "impact").unwrap();
    assert!((imp.x_before[2] - DELTA).abs() < 1e-6, "{:?}", imp.x_before);
    assert!((imp.t - zd.point.period).abs() < 1e-8);
}

#[test]
fn chatter_ending_on_the_seat_continued_in_q() {
    let (zeta, beta) = (0.39, 12.0);
    let seat = SeatContact {
        restitution: 0.9,
        stick_velocity: 0.3,
    };
    let m = VesselValve::new(seat).unwrap();
    let p = [zeta, DELTA, beta, 0.1];
    let orbit = settled(&m, &p);
    assert_eq!(orbit.segments.len(), 5);
    for ds in [0.005, -0.005] {
        let br = branch(&m, &p, &orbit, ds, (0.05, 0.15));
        let ok: Vec<_> = br
            .points
            .iter()
            .take_while(|pt| pt.signature_violation.is_none())
            .collect();
        // the event-aware flow is discontinuous where a rebound e|v| equals the stick velocity
        // (the signature changes there): check the points with a margin
        let margin = |pt: &HybridOrbitPoint| {
            pt.event_rates[..4]
                .iter()
                .map(|r| (0.9 * r.abs() - 0.3).abs())
                .fold(f64::INFINITY, f64::min)
        };
        let checked = ok.iter().step_by(3).filter(|pt| margin(pt) > 1e-3).count();
        assert!(checked >= 5, "{checked}");
        for pt in ok.iter().step_by(3).filter(|pt| margin(pt) > 1e-3) {
            check_point(&m, zeta, beta, pt);
        }
    }
}

#[test]
fn sticking_stop_orbit_and_multipliers_match_the_closed_form() {
    let (a, b) = (0.8, 0.5);
    let closed = |w: f64| {
        let t1 = (6.0 * w / a).sqrt();
        (t1, a * t1 / b)
    };
    let w0 = 1.0;
    let (t1, ts) = closed(w0);
    // a rough start: the corrector finds the orbit
    let orbit = HybridOrbit {
        segments: vec![
            prv_continuation::SegmentSpec { mode: 0, event: 0 },
            prv_continuation::SegmentSpec { mode: 1, event: 0 },
        ],
        starts: vec![0.0, w0 * 0.9, 1.0, 0.0, 0.0, 1.0 - a * t1 * 1.1],
        durations: vec![t1 * 1.05, ts * 0.95],
    };
    let s = ContinuationSettings {
        ds: 0.05,
        ds_max: 0.1,
        max_steps: 20,
        newton_tol: 1e-12,
        bounds: vec![(0.5, 2.0)],
        ..Default::default()
    };
    let opts = HybridOrbitOptions {
        steps: 50,
        ..Default::default()
    };
    let br = continue_hybrid_orbits(&StickingStop, &[a, b, w0], &orbit, "w", &s, &opts).unwrap();
    assert!(br.points.len() > 10);
    for pt in &br.points {
        let w = pt.parameter;
        let (t1, ts) = closed(w);
        assert!((pt.orbit.durations[0] - t1).abs() < 1e-10, "{pt:?}");
        assert!((pt.orbit.durations[1] - ts).abs() < 1e-10);
        assert!((pt.period - t1 * (1.0 + a / b)).abs() < 1e-10);
        assert!((pt.event_rates[0] + 2.0 * w).abs() < 1e-9);
        assert!((pt.orbit.starts[5] - (1.0 - a * t1)).abs() < 1e-10);
        assert_eq!(pt.structural_zeros, 2);
        assert!(pt.trivial_multiplier_error < 1e-10);
        assert!(pt.multipliers[1..].iter().all(|z| z.norm() == 0.0));
        assert!(pt.stable());
        assert_eq!(pt.signature_violation, None);
    }
    // neither a grazing nor a zero duration on this branch; the rising release is transversal
    assert!(br.special.is_empty(), "{:?}", br.special);
    let problem =
        HybridOrbitProblem::new(&StickingStop, &[a, b, w0], "w", &orbit.segments, opts).unwrap();
    let u = problem.pack(&br.points[0].orbit, w0).unwrap();
    assert_eq!(problem.monodromy_with_deficiency(&u).unwrap().1, 2);
}
