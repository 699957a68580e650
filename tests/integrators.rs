//! Cross-crate paper case (Section 4.1): the valve's emergency opening integrated with the
//! impact law of Eqs 22–24 through the `prv` facade.

use prv::integrate::{
    solve_hybrid, EventKind, EventOptions, Ivp, Method, NoObserver, SolverOptions, Storage,
};
use prv::model::VesselValve;
use prv_model::ValvePoint;

#[test]
fn emergency_opening_obeys_the_impact_law_and_locks_onto_the_chatter_period() {
    let m = VesselValve::default();
    let e = m.seat.restitution;
    let p = VesselValve::parameters(&ValvePoint::from_vector([0.39, 3.0, 3.0, 5.0]).unwrap());
    let opts = SolverOptions {
        storage: Storage::None,
        ..SolverOptions::with(Method::Dop853, 1e-10, 1e-12)
    };
    let tr = solve_hybrid(
        &Ivp::new(&m, &p, &VesselValve::emergency_opening(3.0), (0.0, 300.0)),
        &opts,
        &EventOptions::default(),
        &mut NoObserver,
    )
    .unwrap();
    let impacts: Vec<_> = tr
        .events
        .iter()
        .filter(|r| r.name == "impact" && r.kind == EventKind::Crossing)
        .collect();
    assert!(impacts.len() > 80);
    for r in &impacts {
        // Eq 22–24: y1 = 0 at impact, y2+ = −e y2−, y3 continuous
        assert!(r.x_before[0].abs() < 1e-9);
        assert_eq!(r.x_after[0], 0.0);
        assert!((r.x_after[1] + e * r.x_before[1]).abs() < 1e-15);
        assert_eq!(r.x_after[2], r.x_before[2]);
    }
    // the period of the chatter orbit; it also matches the rtol 1e-8/1e-11 runs of
    // prv-integrate's tests (3.42325210…)
    let k = impacts.len();
    let period = impacts[k - 1].t - impacts[k - 2].t;
    assert!((period - 3.423_252_108).abs() < 1e-8, "{period}");
}
