//! Property test: over wide ranges of (ζ, β), every Hopf point found by continuing the valve's
//! equilibria in q agrees with the closed form (roots of ζ_min(q, β) = ζ, Eq 20) to 1e-9, and
//! none is missed.

use proptest::prelude::*;
use prv_continuation::{continue_equilibria, ContinuationSettings};
use prv_model::closed_form::vessel_valve::{equilibrium, zeta_min};
use prv_model::ValvePoint;
use prv_model::VesselValve;

const DELTA: f64 = 3.0;

fn closed_form_roots(zeta: f64, beta: f64, q_lo: f64, q_hi: f64) -> Vec<f64> {
    let g = |q: f64| {
        zeta_min(&ValvePoint::from_vector([zeta, DELTA, beta, q]).unwrap()).unwrap() - zeta
    };
    let n = 4000;
    let mut roots = Vec::new();
    for k in 0..n {
        let (mut a, mut b) = (
            q_lo + (q_hi - q_lo) * k as f64 / n as f64,
            q_lo + (q_hi - q_lo) * (k + 1) as f64 / n as f64,
        );
        if g(a).signum() == g(b).signum() {
            continue;
        }
        for _ in 0..200 {
            let m = 0.5 * (a + b);
            if m <= a || m >= b {
                break;
            }
            if g(m).signum() == g(a).signum() {
                a = m;
            } else {
                b = m;
            }
        }
        roots.push(0.5 * (a + b));
    }
    roots
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]
    #[test]
    fn hopf_points_in_q_match_eq_20(zeta in 0.05f64..0.42, log_beta in (0.1f64).ln()..(40.0f64).ln()) {
        let beta = log_beta.exp();
        let (q_lo, q_hi) = (0.5, 40.0);
        let e = equilibrium(&ValvePoint::from_vector([zeta, DELTA, beta, q_lo]).unwrap()).unwrap();
        let p = VesselValve::parameters(&ValvePoint::from_vector([zeta, DELTA, beta, q_lo]).unwrap());
        let settings = ContinuationSettings { ds: 0.05, ds_max: 0.5, max_steps: 4000, bounds: vec![(q_lo, q_hi)], ..Default::default() };
        let branch = continue_equilibria(&VesselValve::default(), &[e.y1, e.y2, e.y3], &p, "q", &settings).unwrap();
        let found: Vec<f64> = branch.hopf_points().map(|h| h.point.parameter).collect();
        let exact = closed_form_roots(zeta, beta, q_lo, q_hi);
        prop_assert_eq!(found.len(), exact.len(), "ζ = {}, β = {}: {:?} vs {:?}", zeta, beta, found, exact);
        for (f, x) in found.iter().zip(&exact) {
            prop_assert!((f - x).abs() < 1e-9 * x.max(1.0), "ζ = {}, β = {}: {} vs {}", zeta, beta, f, x);
        }
        for h in branch.hopf_points() {
            prop_assert!(h.l1().is_some());
        }
    }
}
