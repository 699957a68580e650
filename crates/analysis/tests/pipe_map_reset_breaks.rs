//! The pipe emergency map's breaking points of an impact (`SteadyOptions::pipe_emergency_map`
//! hits the echoes `t_e + kτ`, k ≤ 100, of an impact's kink in the pipe flow as step ends;
//! before, k ≤ 9, the integrator's default) against full windows at rtol 3e-11 with the
//! integrator's default depth, computed here, at points of the report's 25 × 25 pipe map (the
//! built-in valve's pipe, τ = 0.26352313834736496, φ = 48.43163589146981): chatter that the
//! map's rule with the default depth draws irregular (the steps across the echoes not hit
//! carry the integration error that keeps the returns from repeating to `period_rtol`), which
//! the deeper breaking points confirm early, with the reference's returns per period
//! (BENCHMARKS.md, "The pipe map's breaking points of impacts").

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
