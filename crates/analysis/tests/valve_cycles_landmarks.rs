//! The landmarks of the three valve cycle branches of `prv cycles --zeta 0.39 --beta B --q-max 12
//! --ntst 50 --ncol 4` (the branches timed against AUTO-07p in BENCHMARKS.md): the fold of cycles
//! at β = 6 and the grazing points at β = 12, 6 and 0.41.
//!
//! The default run (AUTO's integral arclength, the grazing point relocated on its own mesh with
//! the orbit started at its minimum) is compared with the converged values: the same branches at
//! NTST 200, NCOL 5 (BENCHMARKS.md, "Continuation II against AUTO-07p, fifth round", the table of
//! NTST 50–400 at NCOL 4 and 5). There the grazing values of every NTST ≥ 100 and both degrees lie
//! within 6e-12 (β = 12), 9e-12 (β = 6) and 5e-11 (β = 0.41) of each other, the fold's within
//! 4e-12, and the NTST 50 default within 5e-11 of them: the tolerance is the 1e-8
//! tightened to 1e-9 (20 times the largest NTST 50 difference). The fold also agrees with
//! AUTO-07p's LP on the same discretisation (NTST 50, NCOL 4, IAD 3: q = 7.9464855861).
//!
//! The branch as it was computed before the sixth session (the mean of |Δx|² as the arclength,
//! the grazing point where the branch crossed it) keeps the values recorded from `419168f` to
//! 1e-8; those read the collocation polynomial between mesh points on a mesh of the step history,
//! and are 4.0e-8 (β = 12), 3.5e-8 (β = 6) and 9.3e-10 (β = 0.41) from the converged values.

use prv_analysis::cycles::{valve_cycles, CyclesOptions, CyclesReport};

/// The converged values: grazing at NTST 200, NCOL 5 (β, q), and the fold at β = 6 there.
const CONVERGED_GRAZING: [(f64, f64); 3] = [
    (12.0, 6.2010895585109),
    (6.0, 8.7862299173972),
    (0.41, 5.9434384424042),
];
const CONVERGED_FOLD: f64 = 7.9464855861124;

/// The NTST 50 default against the converged values (the 1e-8, tightened by the table).
const TOLERANCE: f64 = 1e-9;

fn report(o: CyclesOptions) -> CyclesReport {
    valve_cycles(&o).expect("cycle branch")
}

fn fold_at_beta_6(r: &CyclesReport, beta: f64) -> Option<f64> {
    if beta == 6.0 {
        assert_eq!(r.folds.len(), 1);
        Some(r.folds[0].q)
    } else {
        assert!(r.folds.is_empty(), "β = {beta}: {:?}", r.folds);
        None
    }
}

#[test]
fn fold_and_grazing_points_agree_with_the_converged_values() {
    for (beta, grazing) in CONVERGED_GRAZING {
        let r = report(CyclesOptions {
            beta,
            ..Default::default()
        });
        assert_eq!(r.grazing.len(), 1, "β = {beta}: {:?}", r.grazing);
        let q = r.grazing[0].q;
        assert!(
            (q - grazing).abs() < TOLERANCE,
            "β = {beta}: grazing at q = {q} (converged {grazing})"
        );
        if let Some(q) = fold_at_beta_6(&r, beta) {
            assert!((q - CONVERGED_FOLD).abs() < TOLERANCE, "fold at q = {q}");
            // AUTO-07p's LP, printed to 11 digits
            assert!((q - 7.9464855861).abs() < 1e-9, "fold at q = {q}");
        }
    }
}

/// The converged reference is what the code converges to: at β = 12 (the branch with the
/// largest mesh error) NTST 100 and 200 at NCOL 5 agree with each other and with it to 1e-11.
#[test]
fn the_converged_grazing_value_is_that_of_the_fine_meshes() {
    let (beta, grazing) = CONVERGED_GRAZING[0];
    let q = |ntst| {
        let r = report(CyclesOptions {
            beta,
            ntst,
            ncol: 5,
            ..Default::default()
        });
        assert_eq!(r.grazing.len(), 1);
        r.grazing[0].q
    };
    let (q100, q200) = (q(100), q(200));
    assert!((q100 - q200).abs() < 1e-11, "NTST 100: {q100}, 200: {q200}");
    assert!((q200 - grazing).abs() < 1e-11, "NTST 200: {q200}");
}

#[test]
fn the_branch_as_crossed_keeps_its_recorded_values() {
    // (β, grazing q recorded from 419168f, before the speed-ups)
    let cases = [
        (12.0, 6.201089598636025),
        (6.0, 8.78622995202243),
        (0.41, 5.943438442470979),
    ];
    for (beta, grazing) in cases {
        let r = report(CyclesOptions {
            beta,
            integral_arclength: false,
            relocate_grazing: false,
            ..Default::default()
        });
        assert_eq!(r.grazing.len(), 1, "β = {beta}: {:?}", r.grazing);
        assert!(
            (r.grazing[0].q - grazing).abs() < 1e-8,
            "β = {beta}: grazing at q = {} (was {grazing})",
            r.grazing[0].q
        );
        if let Some(q) = fold_at_beta_6(&r, beta) {
            assert!((q - 7.946485586113917).abs() < 1e-8, "fold at q = {q}");
            assert!((q - 7.9464855861).abs() < 1e-9, "fold at q = {q}");
        }
    }
}
