//! The valve's period-1 impacting family at ζ = 0.39, β = 12 (reached by continuation in β from
//! β = 6, where the emergency opening settles on it) against direct simulation.

use prv_analysis::impacting::{impacting_orbits, ImpactingOptions};
use prv_integrate::{
    solve_hybrid, EventKind, EventOptions, Ivp, Method, NoObserver, SolverOptions,
};
use prv_model::ValvePoint;
use prv_model::VesselValve;

#[test]
fn beta12_period_one_family_stable_between_grazing_and_pd_matches_simulation() {
    let o = ImpactingOptions {
        beta_start: Some(6.0),
        q_start: 5.0,
        q_range: (2.5, 5.5),
        doublings: 0,
        ..Default::default()
    };
    let r = impacting_orbits(
        &ValvePoint::from_vector([0.39, 3.0, 12.0, 1.0]).unwrap(),
        &o,
    )
    .unwrap();
    assert!((r.hopf_q[0] - 4.5244).abs() < 1e-4, "{:?}", r.hopf_q);
    let f = &r.families[0];
    let graz = f.special.iter().find(|s| s.kind == "grazing").unwrap().q;
    let pd = f
        .special
        .iter()
        .find(|s| s.kind == "period_doubling")
        .unwrap()
        .q;
    assert!(graz < pd && pd < r.hopf_q[0], "{graz} {pd}");
    for pt in &f.points {
        if pt.q > graz + 1e-3 && pt.q < pd - 1e-3 {
            assert!(pt.stable && pt.physical, "q = {}", pt.q);
        }
        assert!(
            pt.residual < 1e-8,
            "residual {} at q = {}",
            pt.residual,
            pt.q
        );
    }
    // no stable period-1 orbit coexists with the stable equilibrium
    assert!(r.bistable.is_empty());
    // the stable orbit at q = 4 is the attractor of the emergency opening at β = 12 itself
    let pt = f
        .points
        .iter()
        .min_by(|a, b| (a.q - 4.0).abs().total_cmp(&(b.q - 4.0).abs()))
        .unwrap();
    let p = VesselValve::parameters(&ValvePoint::from_vector([0.39, 3.0, 12.0, pt.q]).unwrap());
    let tr = solve_hybrid(
        &Ivp::new(
            &VesselValve::default(),
            &p,
            &VesselValve::emergency_opening(3.0),
            (0.0, 400.0),
        ),
        &SolverOptions::with(Method::Dop853, 1e-12, 1e-13),
        &EventOptions::default(),
        &mut NoObserver,
    )
    .unwrap();
    let imp: Vec<_> = tr
        .events
        .iter()
        .filter(|e| e.kind == EventKind::Crossing)
        .collect();
    let n = imp.len();
    let period = imp[n - 1].t - imp[n - 2].t;
    assert!(
        (period - pt.period).abs() < 1e-6,
        "{period} vs {}",
        pt.period
    );
    assert!((imp[n - 1].x_before[1] - pt.impact_velocities[0]).abs() < 1e-6);
}

/// β = 6: the period-1 family is stable from its grazing point to its period doubling; the
/// brute-force up sweep (`prv_analysis::sweep`, Δq = 0.2) finds that one-impact chatter, with
/// the same period and largest lift, exactly below the located PD point and irregular motion
/// above it.
#[test]
fn beta6_period_one_stability_range_agrees_with_the_up_sweep_within_its_step() {
    use prv_analysis::{sweep, NoProgress, SteadyClass, SweepOptions};
    let r = impacting_orbits(
        &ValvePoint::from_vector([0.39, 3.0, 6.0, 1.0]).unwrap(),
        &ImpactingOptions {
            q_range: (3.5, 7.0),
            doublings: 0,
            ..Default::default()
        },
    )
    .unwrap();
    let f = &r.families[0];
    let find = |k: &str| f.special.iter().find(|s| s.kind == k).unwrap().q;
    let (graz, pd) = (find("grazing"), find("period_doubling"));
    assert!(
        (graz - 4.1904).abs() < 1e-3 && (pd - 6.1709).abs() < 1e-3,
        "{graz} {pd}"
    );
    let o = SweepOptions {
        q_min: 5.2,
        q_max: 6.6,
        ..Default::default()
    };
    let sw = sweep(
        &ValvePoint::from_vector([0.39, 3.0, 6.0, 1.0]).unwrap(),
        &o,
        &NoProgress,
    )
    .unwrap();
    for pt in &sw.up {
        let st = pt.steady.as_ref().unwrap();
        if pt.q < pd {
            assert_eq!(st.class, SteadyClass::Chatter, "q = {}", pt.q);
            let c = f
                .points
                .iter()
                .min_by(|a, b| (a.q - pt.q).abs().total_cmp(&(b.q - pt.q).abs()))
                .unwrap();
            assert!(c.stable && c.physical);
            // the branch point nearest to the sweep's q (steps ≤ 0.1 in the scaled norm)
            let slope = 0.2; // dT/dq on this branch is about 0.19
            assert!(
                (st.period.unwrap() - c.period).abs() <= slope * (c.q - pt.q).abs() + 1e-3,
                "q = {}: sweep T = {:?}, branch T = {} at q = {}",
                pt.q,
                st.period,
                c.period,
                c.q
            );
        } else {
            assert_eq!(st.class, SteadyClass::Irregular, "q = {}", pt.q);
        }
    }
}

/// β = 12 from the period-1 orbit of the emergency opening at q = 4 down to q = 0.5: the
/// orbit's vessel pressure gets small and `∂y3'/∂y3 = −βy1/(2√y3)` stiff; with the step count
/// doubled until `h‖f_x‖∞ ≤ 1` the trivial multiplier stays at 1 to 1e-8 (it was ~1e-4 at
/// q ≈ 0.5–0.7 with a fixed 1000 steps, RK4 near its stability limit).
#[test]
fn beta12_trivial_multiplier_is_one_to_1e_8_down_to_q_one_half() {
    let o = ImpactingOptions {
        q_start: 4.0,
        q_range: (0.5, 4.2),
        doublings: 0,
        ..Default::default()
    };
    let r = impacting_orbits(
        &ValvePoint::from_vector([0.39, 3.0, 12.0, 1.0]).unwrap(),
        &o,
    )
    .unwrap();
    let f = &r.families[0];
    assert!(f.points.first().unwrap().q < 0.5 + 1e-9);
    for pt in &f.points {
        assert!(
            pt.trivial_multiplier_error < 1e-8,
            "{} at q = {}",
            pt.trivial_multiplier_error,
            pt.q
        );
    }
}

/// The one-impact family started at the smooth branch's grazing point (collocation) and, as an
/// independent check, a point of that family 0.3 below grazing continued back up with the
/// zero-impact-velocity test function: the located point is the collocation grazing q to 1e-6.
#[test]
fn one_impact_family_starts_at_the_smooth_branchs_grazing_point() {
    use prv_analysis::impacting::one_impact_family_from_grazing;
    use prv_continuation::{continue_hybrid_orbits, ContinuationSettings, HybridSpecialKind};
    for (beta, near) in [(12.0, None), (6.0, Some(8.11))] {
        let o = ImpactingOptions {
            q_range: (0.5, 10.0),
            max_steps: 40,
            ..Default::default()
        };
        let (q_g, f) = one_impact_family_from_grazing(
            &ValvePoint::from_vector([0.39, 3.0, beta, 1.0]).unwrap(),
            near,
            &o,
        )
        .unwrap();
        let start = f
            .points
            .iter()
            .min_by(|a, b| (a.q - q_g).abs().total_cmp(&(b.q - q_g).abs()))
            .unwrap();
        assert!((start.q - q_g).abs() < 1e-12);
        assert!(start.impact_velocities[0].abs() < 1e-6, "{start:?}");
        // the physical side (approaching impacts) lies below grazing for both β
        let below = f
            .points
            .iter()
            .min_by(|a, b| {
                (a.q - (q_g - 0.3))
                    .abs()
                    .total_cmp(&(b.q - (q_g - 0.3)).abs())
            })
            .unwrap();
        assert!(below.physical && below.impact_velocities[0] < -0.1);
        let p =
            VesselValve::parameters(&ValvePoint::from_vector([0.39, 3.0, beta, below.q]).unwrap());
        let (q_b, orbit) = (below.q, below.orbit.clone());
        let br = continue_hybrid_orbits(
            &VesselValve::default(),
            &p,
            &orbit,
            "q",
            &ContinuationSettings {
                ds: 0.02,
                ds_max: 0.05,
                max_steps: 100,
                newton_tol: 1e-11,
                bounds: vec![(q_b - 0.1, q_g + 0.1)],
                ..Default::default()
            },
            &o.orbit,
        )
        .unwrap();
        let z = br
            .special
            .iter()
            .find(|s| s.kind == HybridSpecialKind::ZeroImpactVelocity)
            .expect("zero impact velocity located");
        eprintln!(
            "beta {beta}: collocation grazing {q_g}, hybrid zero impact velocity {}",
            z.point.parameter
        );
        assert!((z.point.parameter - q_g).abs() < 1e-6);
    }
}

/// One period simulated from the lift-off state (0, 0, δ) at q: the time of the first
/// re-opening, the impact velocities before it and the time spent seated.
fn lift_off_period(seat: prv_model::SeatContact, q: f64, t_end: f64) -> (f64, Vec<f64>, f64) {
    let tr = solve_hybrid(
        &Ivp::new(
            &VesselValve::new(seat).unwrap(),
            &[0.39, 3.0, 12.0, q],
            &VesselValve::emergency_opening(3.0),
            (0.0, t_end),
        ),
        &SolverOptions::with(Method::Dop853, 1e-12, 1e-13),
        &EventOptions::default(),
        &mut NoObserver,
    )
    .unwrap();
    let k = tr.events.iter().position(|e| e.name == "reopen").unwrap();
    let ev = &tr.events[..=k];
    let stick = ev.iter().position(|e| e.mode_after == 1).unwrap();
    (
        ev[k].t,
        ev.iter()
            .filter(|e| e.name == "impact")
            .map(|e| e.x_before[1])
            .collect(),
        ev[k].t - ev[stick].t,
    )
}

#[test]
fn seated_families_plastic_seat_and_chatter_ending_on_the_seat() {
    use prv_model::SeatContact;
    let cases = [
        (SeatContact::new(0.0).unwrap(), 0.5, (0.2, 1.2), 2, 1),
        (
            SeatContact {
                restitution: 0.9,
                stick_velocity: 0.3,
            },
            0.1,
            (0.05, 0.15),
            5,
            4,
        ),
    ];
    for (seat, q_start, q_range, max_events, impacts) in cases {
        let o = ImpactingOptions {
            seat,
            q_start,
            q_range,
            max_events,
            doublings: 0,
            ..Default::default()
        };
        let r = impacting_orbits(
            &ValvePoint::from_vector([0.39, 3.0, 12.0, 1.0]).unwrap(),
            &o,
        )
        .unwrap();
        assert_eq!(r.restitution, seat.restitution);
        let f = &r.families[0];
        assert!(
            f.seated && f.impacts == impacts,
            "{} {}",
            f.seated,
            f.impacts
        );
        let physical: Vec<_> = f.points.iter().filter(|p| p.physical).collect();
        assert!(physical.len() > 5);
        // the event-aware flow is discontinuous where a rebound e|v| equals the stick velocity
        // (the signature changes there): compare with a margin
        let margin = |v: &[f64]| {
            v.iter()
                .map(|r| (seat.restitution * r.abs() - seat.stick_velocity).abs())
                .fold(f64::INFINITY, f64::min)
        };
        for pt in physical
            .iter()
            .step_by(5)
            .filter(|p| seat.restitution == 0.0 || margin(&p.impact_velocities) > 1e-3)
        {
            assert!(pt.seated && pt.seated_duration > 0.0 && pt.stable);
            assert_eq!(pt.multiplier_moduli, vec![0.0, 0.0]);
            assert!(pt.trivial_multiplier_error < 1e-8);
            let (period, v, seated) = lift_off_period(seat, pt.q, 1.5 * pt.period);
            assert!((period - pt.period).abs() < 1e-8, "q = {}", pt.q);
            assert!((seated - pt.seated_duration).abs() < 1e-8, "q = {}", pt.q);
            assert_eq!(v.len(), pt.impact_velocities.len());
            for (a, b) in v.iter().zip(&pt.impact_velocities) {
                assert!((a - b).abs() < 1e-6, "q = {}: {a} vs {b}", pt.q);
            }
        }
        let json = serde_json::to_value(&r).unwrap();
        assert_eq!(json["families"][0]["seated"], true);
        assert!(json["families"][0]["points"][0]["seated_duration"].is_number());
    }
}

/// With the default start (no `beta_start`, `q_start` = 5) the families start by themselves:
/// at β = 12 the emergency opening at q = 5 ends in chaotic chatter, so the start is found by
/// the scan of q; at β = 6 and 3 it settles at q = 5; at β = 0.41 it never impacts and the
/// report says so. Each start is a stable physical point of its family whose period is the one
/// the steady-state rule measures on a direct simulation of the emergency opening.
#[test]
fn the_default_start_is_found_by_a_scan_of_q_or_reported_missing() {
    use prv_analysis::impacting::start::start_flow_rates;
    use prv_analysis::{steady_state, SteadyClass, SteadyOptions};
    let o = ImpactingOptions {
        max_steps: 12,
        doublings: 0,
        ..Default::default()
    };
    let tried = start_flow_rates(&o);
    assert_eq!(&tried[..3], &[5.0, 4.5, 5.5]);
    for (beta, scanned) in [(12.0, true), (6.0, false), (3.0, false)] {
        let point = ValvePoint::from_vector([0.39, 3.0, beta, 5.0]).unwrap();
        let r = impacting_orbits(&point, &o).unwrap();
        let q = r.start_q.unwrap();
        assert!(r.no_orbit.is_none() && tried.contains(&q));
        assert_eq!(q != o.q_start, scanned, "β = {beta}: start at q = {q}");
        let f = &r.families[0];
        let start = f.points.iter().find(|p| (p.q - q).abs() < 1e-12).unwrap();
        assert!(
            start.stable && start.physical && start.impacts == 1,
            "{start:?}"
        );
        let steady_opts = SteadyOptions::default();
        let s = steady_state(
            &steady_opts.model().unwrap(),
            &VesselValve::parameters(&point.with(prv_model::valve::ValveParameter::Q, q).unwrap()),
            VesselValve::emergency_opening(3.0),
            &steady_opts,
        )
        .unwrap();
        assert_eq!(s.class, SteadyClass::Chatter, "β = {beta}");
        let period = s.period.unwrap();
        assert!(
            (period - start.period).abs() < 1e-3 * period,
            "β = {beta}: {period} vs {}",
            start.period
        );
    }
    let r = impacting_orbits(
        &ValvePoint::from_vector([0.39, 3.0, 0.41, 5.0]).unwrap(),
        &o,
    )
    .unwrap();
    assert!(r.families.is_empty() && r.start_q.is_none());
    assert!(r
        .no_orbit
        .unwrap()
        .starts_with("no impacting orbit found for ζ = 0.39, β = 0.41"));
}
