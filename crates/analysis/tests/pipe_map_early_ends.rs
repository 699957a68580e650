//! The pipe emergency map's rule (`SteadyOptions::pipe_emergency_map`: rtol 1e-8, a period of
//! a motion with impacts confirmed over 100 time units ends the run) against full windows at
//! rtol 3e-11 computed here, at points of the report's 25 × 25 pipe map (the built-in valve's
//! pipe, τ = 0.26352313834736496, φ = 48.43163589146981): chatter that full windows at the
//! previous map tolerance (rtol 3e-8) draw irregular, confirmed early in and before the
//! analysis window; an irregular point where the early end must not fire; an oscillation (full
//! windows at rtol 3e-8 draw it at rest) and two equilibria, which the rule never ends early
//! (BENCHMARKS.md, "The pipe map's early ends").

use prv_analysis::steady::{
    pipe_emergency_history, steady_state_pipe, RunEnd, SteadyClass, SteadyOptions, SteadyState,
};
use prv_model::VesselValvePipe;

/// `[ζ, δ, β, q, τ, φ]` of the report's pipe map at (q, β).
fn params(q: f64, beta: f64) -> [f64; 6] {
    [
        0.3905412910307948,
        3.0,
        beta,
        q,
        0.26352313834736496,
        48.43163589146981,
    ]
}

fn run(q: f64, beta: f64, opts: &SteadyOptions) -> SteadyState {
    steady_state_pipe(
        &VesselValvePipe::default(),
        &params(q, beta),
        &pipe_emergency_history(3.0),
        opts,
    )
    .expect("the run")
}

#[test]
fn the_pipe_maps_early_ends_give_the_class_of_full_windows_at_rtol_3e_11() {
    let map = SteadyOptions::pipe_emergency_map();
    let full_tight = SteadyOptions {
        rtol: 3e-11,
        confirm_window: None,
        confirm_from: None,
        ..map.clone()
    };
    let early = |e: RunEnd| e != RunEnd::Complete;
    let complete = |e: RunEnd| e == RunEnd::Complete;
    type EndTest = fn(RunEnd) -> bool;
    let cases: [(f64, f64, SteadyClass, EndTest, &str); 7] = [
        (0.9791666666666667, 7.55, SteadyClass::Chatter, early, "early"),
        (0.9791666666666667, 8.170833333333334, SteadyClass::Chatter, early, "early"),
        (0.5, 14.379166666666666, SteadyClass::Chatter, early, "early"),
        (1.4583333333333335, 7.55, SteadyClass::Irregular, complete, "complete"),
        (2.8958333333333335, 0.7208333333333333, SteadyClass::Oscillation, complete, "complete"),
        (3.375, 0.7208333333333333, SteadyClass::Equilibrium, complete, "complete"),
        (0.5, 0.1, SteadyClass::Equilibrium, complete, "complete"),
    ];
    for (q, beta, class, end_ok, end_name) in cases {
        let tight = run(q, beta, &full_tight);
        assert_eq!(tight.class, class, "q = {q}, β = {beta}: the rtol 3e-11 window");
        let s = run(q, beta, &map);
        assert_eq!(s.class, tight.class, "q = {q}, β = {beta}: the map's rule");
        assert!(
            end_ok(s.ended),
            "q = {q}, β = {beta}: the run ended {:?}, expected {end_name}",
            s.ended
        );
        if class == SteadyClass::Chatter {
            assert_eq!(
                s.returns_per_period, tight.returns_per_period,
                "q = {q}, β = {beta}: the period's returns"
            );
            assert!(s.window < tight.window, "q = {q}, β = {beta}: {}", s.window);
        }
    }
}
