//! The two options of the valve cycle branch that change where its points and its grazing point
//! fall: the arclength in AUTO-07p's norm (`integral_arclength`) and the grazing point located
//! again on its own equidistributed mesh (`relocate_grazing`). Checked against AUTO-07p's run of
//! the same branches (NTST 50, NCOL 4, IAD 3, DSMAX 0.2: 293 points at β = 12, 206 at β = 6, the
//! fold LP at q = 7.9464855861) and against each other (two step histories).

use prv_analysis::cycles::{valve_cycles, CyclesOptions, CyclesReport};

fn report(beta: f64, integral_arclength: bool, relocate_grazing: bool) -> CyclesReport {
    valve_cycles(&CyclesOptions {
        beta,
        integral_arclength,
        relocate_grazing,
        ..Default::default()
    })
    .expect("cycle branch")
}

#[test]
fn the_integral_norm_takes_no_more_points_than_auto_and_keeps_the_fold() {
    // (β, AUTO-07p's points from the Hopf point to q = 12)
    for (beta, auto_points) in [(12.0, 293), (6.0, 206)] {
        let mean = report(beta, false, false);
        let integral = report(beta, true, false);
        let n = integral.points.len();
        assert!(
            n <= auto_points && n < mean.points.len(),
            "β = {beta}: {n} points (AUTO {auto_points}, node mean {})",
            mean.points.len()
        );
        // the fold is superconvergent: the step history does not move it
        let folds: Vec<f64> = integral.folds.iter().map(|f| f.q).collect();
        if beta == 6.0 {
            assert_eq!(folds.len(), 1);
            assert!(
                (folds[0] - 7.9464855861).abs() < 1e-9,
                "fold at q = {}",
                folds[0]
            );
            assert!((folds[0] - mean.folds[0].q).abs() < 1e-12);
        } else {
            assert!(folds.is_empty(), "{folds:?}");
        }
        assert_eq!(integral.grazing.len(), 1);
    }
}

#[test]
fn a_relocated_grazing_point_does_not_depend_on_the_step_history() {
    for beta in [12.0, 6.0] {
        let plain = [report(beta, false, false), report(beta, true, false)];
        let moved = [report(beta, false, true), report(beta, true, true)];
        let q = |r: &CyclesReport| {
            assert_eq!(r.grazing.len(), 1, "β = {beta}");
            r.grazing[0].q
        };
        // the two step histories leave different meshes at the grazing point (6.6e-9 apart at
        // β = 6, 2.1e-8 at β = 12); on the grazing orbit's own mesh, started at its minimum,
        // they agree to 1.6e-12 (1.7e-9 when the minimum was not a mesh point)
        let before = (q(&plain[0]) - q(&plain[1])).abs();
        let after = (q(&moved[0]) - q(&moved[1])).abs();
        assert!(before > 5e-9, "β = {beta}: histories {before:e} apart");
        assert!(
            after < 1e-10 && after < 0.3 * before,
            "β = {beta}: {after:e} (before {before:e})"
        );
    }
}
