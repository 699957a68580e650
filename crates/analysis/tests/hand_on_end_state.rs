//! The end state an early end hands on (`SteadyOptions::hand_on_end_state`, with the map's
//! early ends at the default integration) against the end state of the whole run at
//! the same integration (`SteadyOptions::default`, every run to its end), at chatter,
//! oscillation and rest points; without the hand-on the early end's state is far from it.

use prv_analysis::steady::{steady_state, RunEnd, SteadyOptions, SteadyState};

const ZETA: f64 = 0.39;
const DELTA: f64 = 3.0;

/// The largest componentwise difference of two states.
fn dist(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    (0..3).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max)
}

/// The whole run, the early end with the hand-on and the early end without it, from `x0` at
/// `(β, q)`; the early runs end as `ended`, and the hand-on changes only the state handed on
/// (and the integrator's work), not the class, period or extrema (at rest the lift reported
/// is the final one: the state handed on).
fn runs(beta: f64, q: f64, x0: [f64; 3], ended: RunEnd) -> [SteadyState; 3] {
    let whole = SteadyOptions::default();
    let raw = SteadyOptions {
        confirm_window: Some(100.0),
        confirm_from: Some(100.0),
        rest_certificate: true,
        ..SteadyOptions::default()
    };
    let hand_on = SteadyOptions {
        hand_on_end_state: true,
        ..raw.clone()
    };
    let model = whole.model().unwrap();
    let p = [ZETA, DELTA, beta, q];
    let [w, h, r] = [whole, hand_on, raw].map(|o| steady_state(&model, &p, x0, &o).unwrap());
    let at = format!("β = {beta}, q = {q}");
    assert_eq!(w.ended, RunEnd::Complete, "{at}");
    assert_eq!((h.ended, r.ended), (ended, ended), "{at}");
    assert_eq!(h.class, w.class, "{at}");
    assert_eq!((h.class, h.period), (r.class, r.period), "{at}");
    if ended == RunEnd::RestCertified {
        assert_eq!((h.y1_min, h.y1_max), (h.final_state[0], h.final_state[0]));
    } else {
        assert_eq!(
            (h.y1_min, h.y1_max, &h.maxima, &h.minima),
            (r.y1_min, r.y1_max, &r.maxima, &r.minima),
            "{at}"
        );
    }
    assert!(h.stats.steps < w.stats.steps, "{at}: {:?}", h.stats);
    [w, h, r]
}

/// A periodic motion decided early: once its returns repeat to the matching tolerance
/// `tol = period_atol + period_rtol · R` (R the returns' size, here the lift's range over a
/// period), the state lies within `tol` of the attracting orbit, whose transverse deviation
/// the whole run damps; integrating the remaining phase `(t_end − t_c) mod P` leaves the phase
/// error of the skipped periods (the last period's located return times) and that deviation,
/// so the handed-on state is within `tol` of the whole run's end state. The early end's own
/// state is a different phase of the orbit: off by far more than `tol`.
#[test]
fn a_periodic_motion_hands_on_the_whole_runs_end_state_to_the_matching_tolerance() {
    let o = SteadyOptions::default();
    let cases = [
        // Fig 6a's β: period-1 chatter, confirmed on the sliding window
        (12.0, 3.0, [0.0, 0.0, DELTA], RunEnd::ConfirmedBeforeWindow),
        // a chatter of two returns per period
        (12.0, 4.0, [4.5, 0.0, 7.5], RunEnd::ConfirmedBeforeWindow),
        // Fig 6b's β
        (6.0, 4.0, [0.0, 0.0, DELTA], RunEnd::ConfirmedBeforeWindow),
        // Fig 5's β above its Hopf point: the impact-free oscillation
        (0.40785, 6.0, [0.0, 0.0, DELTA], RunEnd::ConfirmedInWindow),
    ];
    for (beta, q, x0, ended) in cases {
        let [w, h, r] = runs(beta, q, x0, ended);
        let tol = o.period_atol + o.period_rtol * (w.y1_max - w.y1_min);
        let (handed, raw) = (
            dist(&h.final_state, &w.final_state),
            dist(&r.final_state, &w.final_state),
        );
        eprintln!("β = {beta}, q = {q}: handed on {handed:e}, own {raw:e}, tol {tol:e}");
        assert!(
            handed <= tol,
            "β = {beta}, q = {q}: handed on {handed:e} off the whole run (tol {tol:e})"
        );
        assert!(
            raw > 100.0 * tol,
            "β = {beta}, q = {q}: the early end's own state is only {raw:e} off"
        );
        assert_eq!(h.final_mode, w.final_mode, "β = {beta}, q = {q}");
    }
}

/// Rest certified at `t_c`: the whole run's state decays by the linear flow onto the numerical
/// equilibrium, with integration noise of order `atol`; the hand-on's `x* + exp(A Δt)(x − x*)`
/// (nonlinear remainder `K |x − x*|²` ≈ 1e-13 at `rest_tol / 2`) is within `100 · atol` of the
/// whole run's end state and of a tight run's (rtol 1e-11, atol 1e-13), where the certified
/// state itself is still off by more than that.
#[test]
fn a_certified_rest_hands_on_the_whole_runs_end_state_to_the_integration_noise() {
    let o = SteadyOptions::default();
    let tight = SteadyOptions {
        rtol: 1e-11,
        atol: 1e-13,
        ..SteadyOptions::default()
    };
    let model = o.model().unwrap();
    for (beta, q, x0) in [
        (12.0, 7.0, [3.0, 0.0, 6.0]),
        (6.0, 9.5, [3.0, 0.0, 6.0]),
        (12.0, 10.0, [4.0, 0.0, 7.0]),
    ] {
        let [w, h, r] = runs(beta, q, x0, RunEnd::RestCertified);
        let t = steady_state(&model, &[ZETA, DELTA, beta, q], x0, &tight).unwrap();
        let bound = 100.0 * o.atol;
        let at = format!("β = {beta}, q = {q}");
        assert!(
            dist(&h.final_state, &w.final_state) <= bound,
            "{at}: {h:?} {w:?}"
        );
        assert!(
            dist(&h.final_state, &t.final_state) <= bound,
            "{at}: {h:?} {t:?}"
        );
        assert!(dist(&r.final_state, &w.final_state) > bound, "{at}: {r:?}");
    }
}
