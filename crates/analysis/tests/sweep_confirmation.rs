//! A sweep's bistable range needs two attractors that a longer run confirms: at the built-in
//! valve's β the up and down sweeps both end in irregular (chaotic) chatter at q ≈ 9.215 with
//! different sampled lift extremes, which made a one-point "bistable" range; continued for
//! 4 ΔT from their final states the two runs are one attractor, so the point is listed as
//! unconfirmed and no range contains it.

use prv_analysis::sweep::same_attractor;
use prv_analysis::{steady_state, verdict, NoProgress, SteadyClass, SteadyOptions, VerdictOptions};
use prv_model::PhysicalValve;

#[test]
fn a_one_point_range_of_chaotic_chatter_on_both_sweeps_is_not_bistable() {
    let valve = PhysicalValve::example();
    let point = valve.dimensionless().unwrap().valve_point().unwrap();
    let o = VerdictOptions::for_valve(&valve);
    let v = verdict(&point, &o, &NoProgress).unwrap();
    let sw = &v.sweep;
    let q = *sw
        .unconfirmed
        .iter()
        .find(|q| (*q - 9.2151).abs() < 1e-3)
        .unwrap_or_else(|| panic!("{:?} {:?}", sw.unconfirmed, sw.bistable));
    assert!(sw
        .bistable
        .iter()
        .all(|r| q < r.q_min - 1e-9 || q > r.q_max + 1e-9));
    let i = sw.q.iter().position(|x| (x - q).abs() < 1e-12).unwrap();
    let (up, down) = (
        sw.up[i].steady.as_ref().unwrap(),
        sw.down[i].steady.as_ref().unwrap(),
    );
    assert_eq!(
        (up.class, down.class),
        (SteadyClass::Irregular, SteadyClass::Irregular)
    );
    let (rtol, atol) = (o.sweep.agree_rtol, o.sweep.agree_atol);
    assert!(
        !same_attractor(up, down, rtol, atol),
        "the sweeps disagree at ΔT"
    );
    // the longer runs from both final states: one attractor
    let long = SteadyOptions {
        t_run: o.sweep.steady.t_run * o.sweep.confirm_factor,
        ..o.sweep.steady.clone()
    };
    let model = long.model().unwrap();
    let p = [point.zeta(), point.delta(), point.beta(), q];
    let a = steady_state(&model, &p, up.final_state, &long).unwrap();
    let b = steady_state(&model, &p, down.final_state, &long).unwrap();
    assert!(same_attractor(&a, &b, rtol, atol), "{a:?} {b:?}");
}
