//! The pipe emergency map's classes against a tighter run (issue 16 item 5): at points of the
//! report's 25 × 25 pipe map (the built-in valve's pipe, τ = 0.26352313834736496,
//! φ = 48.43163589146981) where the map's tolerance once drew a class that rtol 3e-11 runs do
//! not confirm, the map's rule (`SteadyOptions::emergency_map`, rtol 3e-8) now gives the class
//! of an rtol 3e-11 run of the same rule, computed here. Before the stored algebraic state was
//! made C¹ the first four points were drawn irregular and the last one an oscillation
//! (BENCHMARKS.md, "The pipe map with a C¹ stored algebraic state").

use prv_analysis::steady::{pipe_emergency_history, steady_state_pipe, SteadyClass, SteadyOptions};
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

fn class_at(q: f64, beta: f64, rtol: f64) -> SteadyClass {
    let opts = SteadyOptions {
        rtol,
        ..SteadyOptions::emergency_map()
    };
    steady_state_pipe(
        &VesselValvePipe::default(),
        &params(q, beta),
        &pipe_emergency_history(3.0),
        &opts,
    )
    .expect("the run")
    .class
}

#[test]
fn the_pipe_maps_tolerance_gives_the_class_of_a_tighter_run() {
    let map_rtol = SteadyOptions::emergency_map().rtol;
    for (q, beta, class) in [
        (2.416666666666667, 8.170833333333334, SteadyClass::Chatter),
        (0.5, 11.895833333333334, SteadyClass::Chatter),
        (3.375, 10.654166666666667, SteadyClass::Chatter),
        (
            6.729166666666667,
            8.170833333333334,
            SteadyClass::Oscillation,
        ),
        (3.375, 0.7208333333333333, SteadyClass::Equilibrium),
    ] {
        let tight = class_at(q, beta, 3e-11);
        assert_eq!(tight, class, "q = {q}, β = {beta}: the rtol 3e-11 run");
        assert_eq!(
            class_at(q, beta, map_rtol),
            tight,
            "q = {q}, β = {beta}: the map's rtol {map_rtol:e} against rtol 3e-11"
        );
    }
}
