//! The landmarks of the three valve cycle branches of `prv cycles --zeta 0.39 --beta B --q-max 12
//! --ntst 50 --ncol 4` (the branches timed against AUTO-07p in BENCHMARKS.md): the fold of cycles
//! at β = 6 and the grazing points at β = 12, 6 and 0.41 stay where they were before the
//! collocation engine was sped up (values recorded from `419168f`, to 1e-8), and the fold agrees
//! with AUTO-07p's LP on the same discretisation (NTST 50, NCOL 4, IAD 3: q = 7.9464855861).

use prv_analysis::cycles::{valve_cycles, CyclesOptions};

fn report(beta: f64) -> prv_analysis::cycles::CyclesReport {
    valve_cycles(&CyclesOptions {
        beta,
        ..Default::default()
    })
    .expect("cycle branch")
}

#[test]
fn fold_and_grazing_points_keep_their_values() {
    // (β, grazing q before the speed-ups)
    let cases = [
        (12.0, 6.201089598636025),
        (6.0, 8.78622995202243),
        (0.41, 5.943438442470979),
    ];
    for (beta, grazing) in cases {
        let r = report(beta);
        assert_eq!(r.grazing.len(), 1, "β = {beta}: {:?}", r.grazing);
        assert!(
            (r.grazing[0].q - grazing).abs() < 1e-8,
            "β = {beta}: grazing at q = {} (was {grazing})",
            r.grazing[0].q
        );
        if beta == 6.0 {
            assert_eq!(r.folds.len(), 1);
            let q = r.folds[0].q;
            assert!((q - 7.946485586113917).abs() < 1e-8, "fold at q = {q}");
            // AUTO-07p's LP, printed to 11 digits
            assert!((q - 7.9464855861).abs() < 1e-9, "fold at q = {q}");
        } else {
            assert!(r.folds.is_empty(), "β = {beta}: {:?}", r.folds);
        }
    }
}
