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
    PIPE_MAP_RESET_BREAK_LEVELS,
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
    // (q, β, the class of the rtol 3e-11 window, whether the map's run ends early)
    let cases = [
        (0.9791666666666667, 7.55, SteadyClass::Chatter, true),
        (
            0.9791666666666667,
            8.170833333333334,
            SteadyClass::Chatter,
            true,
        ),
        (0.5, 14.379166666666666, SteadyClass::Chatter, true),
        (1.4583333333333335, 7.55, SteadyClass::Irregular, false),
        (
            2.8958333333333335,
            0.7208333333333333,
            SteadyClass::Oscillation,
            false,
        ),
        (3.375, 0.7208333333333333, SteadyClass::Equilibrium, false),
        (0.5, 0.1, SteadyClass::Equilibrium, false),
    ];
    for (q, beta, class, ends_early) in cases {
        let tight = run(q, beta, &full_tight);
        let at = format!("q = {q}, β = {beta}");
        assert_eq!(tight.class, class, "{at}: the rtol 3e-11 window");
        let s = run(q, beta, &map);
        assert_eq!(s.class, tight.class, "{at}: the map's rule");
        assert_eq!(
            s.ended != RunEnd::Complete,
            ends_early,
            "{at}: {:?}",
            s.ended
        );
        if class == SteadyClass::Chatter {
            assert_eq!(
                s.returns_per_period, tight.returns_per_period,
                "{at}: the period's returns"
            );
            assert!(s.window < tight.window, "{at}: {}", s.window);
        }
    }
}

/// The pipe emergency map's breaking points of an impact (`SteadyOptions::pipe_emergency_map`
/// hits the echoes `t_e + kτ`, k ≤ 100, of an impact's kink in the pipe flow as step ends;
/// before, k ≤ 9, the integrator's default) against full windows at rtol 3e-11 with the
/// integrator's default depth, computed here, at points of the report's 25 × 25 pipe map (the
/// built-in valve's pipe, τ = 0.26352313834736496, φ = 48.43163589146981): chatter that the
/// map's rule with the default depth draws irregular (the steps across the echoes not hit
/// carry the integration error that keeps the returns from repeating to `period_rtol`), which
/// the deeper breaking points confirm early, with the reference's returns per period
/// (BENCHMARKS.md, "The pipe map's breaking points of impacts").
#[test]
fn deeper_breaking_points_of_impacts_give_the_chatter_of_full_windows_at_rtol_3e_11() {
    let map = SteadyOptions::pipe_emergency_map();
    assert_eq!(map.reset_break_levels, Some(PIPE_MAP_RESET_BREAK_LEVELS));
    let default_depth = SteadyOptions {
        reset_break_levels: None,
        ..map.clone()
    };
    let full_tight = SteadyOptions {
        rtol: 3e-11,
        confirm_window: None,
        confirm_from: None,
        ..default_depth.clone()
    };
    // (q, β, how the map's run ends): chatter in the rtol 3e-11 window
    let cases = [
        (10.5625, 10.654166666666667, RunEnd::ConfirmedBeforeWindow),
        (9.125, 10.654166666666667, RunEnd::ConfirmedBeforeWindow),
        (
            11.520833333333334,
            10.654166666666667,
            RunEnd::ConfirmedInWindow,
        ),
    ];
    let mut periodic = 0;
    for (q, beta, end) in cases {
        let at = format!("q = {q}, β = {beta}");
        let tight = run(q, beta, &full_tight);
        assert_eq!(
            tight.class,
            SteadyClass::Chatter,
            "{at}: the rtol 3e-11 window"
        );
        let shallow = run(q, beta, &default_depth);
        assert_eq!(
            shallow.class,
            SteadyClass::Irregular,
            "{at}: the default depth"
        );
        let s = run(q, beta, &map);
        assert_eq!(s.class, SteadyClass::Chatter, "{at}: the map's rule");
        assert_eq!(s.ended, end, "{at}");
        // a reference that settles on a period has the map's returns per period (not all
        // three do: a chatter still drifting at the window's end is chatter by its impacts,
        // rule 4, without a period)
        if tight.returns_per_period.is_some() {
            assert_eq!(
                s.returns_per_period, tight.returns_per_period,
                "{at}: the period's returns"
            );
            periodic += 1;
        }
    }
    assert!(periodic >= 1, "{periodic}");
}
