//! Fig 7: the critical frequencies of Eq 39 against an independent evaluation of the printed
//! formula, and against the frequencies of the vessel–valve ODE's Hopf points on the contour
//! ζ_min(q, β) = ζ (lower boundary ω₁, upper boundary ω₂).

use prv_analysis::frequencies::critical_frequencies;
use prv_analysis::Axis;
use prv_model::closed_form::vessel_valve::boundary_turning_point;
use prv_model::ValvePoint;

const DELTA: f64 = 3.0;

fn point(zeta: f64) -> ValvePoint {
    ValvePoint::from_vector([zeta, DELTA, 1.0, 1.0]).unwrap()
}

/// The equilibrium lift y1* of Eq 15, `y1² (y1 + δ) = q²`, by bisection (independent of the
/// model's solver).
fn lift(q: f64) -> f64 {
    let (mut lo, mut hi) = (0.0_f64, q.max(1.0));
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid * mid * (mid + DELTA) < q * q {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Eq 39 exactly as printed: `ω₁,₂ = √(a ∓ √(a² − (2δ/y1* + 3)))`, `a = 2 − 2ζ² + δ/y1*`.
fn eq39_as_printed(zeta: f64, q: f64) -> (f64, f64) {
    let r = DELTA / lift(q);
    let a = 2.0 - 2.0 * zeta * zeta + r;
    let root = (a * a - (2.0 * r + 3.0)).sqrt();
    ((a - root).sqrt(), (a + root).sqrt())
}

#[test]
fn frequencies_agree_with_the_printed_eq39() {
    for zeta in [0.2, 0.39, 0.6] {
        let q = Axis::new("q", 0.25, 20.0, 80, false).unwrap();
        // ζ = 0.6: the contour turns back at q ≈ 8.2, and Eq 39 has no real root beyond
        let turn = boundary_turning_point(&point(zeta)).unwrap();
        for row in critical_frequencies(&point(zeta), &q).unwrap() {
            if turn.is_some_and(|t| row.q > t) {
                assert!(row.omega_1.is_none() && row.omega_2.is_none(), "{row:?}");
                continue;
            }
            let (w1, w2) = eq39_as_printed(zeta, row.q);
            let (c1, c2) = (row.omega_1.unwrap(), row.omega_2.unwrap());
            assert!(
                (c1 - w1).abs() < 1e-12,
                "ζ = {zeta}, q = {}: ω₁ {c1} vs {w1}",
                row.q
            );
            assert!(
                (c2 - w2).abs() < 1e-12,
                "ζ = {zeta}, q = {}: ω₂ {c2} vs {w2}",
                row.q
            );
            assert!(c1 < c2);
        }
    }
}

#[test]
fn hopf_points_on_the_zeta_contour_have_the_eq39_frequencies() {
    let q = Axis::new("q", 0.25, 20.0, 80, false).unwrap();
    let rows = critical_frequencies(&point(0.39), &q).unwrap();
    for row in &rows {
        let lower = row.hopf_lower.expect("a Hopf point on the lower boundary");
        let upper = row.hopf_upper.expect("a Hopf point on the upper boundary");
        assert!(lower.beta < upper.beta);
        for (h, w) in [(lower, row.omega_1.unwrap()), (upper, row.omega_2.unwrap())] {
            // the Hopf point located in q at the boundary's β is the row's q again
            assert!((h.q_hopf - row.q).abs() < 1e-10 * row.q, "{row:?}");
            assert!(
                (h.omega - w).abs() < 1e-9,
                "q = {}: {} vs {w}",
                row.q,
                h.omega
            );
            assert_eq!(h.difference, Some((h.omega - w).abs()));
        }
        assert!(row.max_difference().unwrap() < 1e-9);
    }
}

#[test]
fn past_the_turning_point_there_is_neither_a_contour_nor_an_eq39_frequency() {
    let turn = boundary_turning_point(&point(0.39)).unwrap().unwrap();
    let q = Axis::new("q", 0.5 * turn, 2.0 * turn, 5, false).unwrap();
    let rows = critical_frequencies(&point(0.39), &q).unwrap();
    for row in &rows {
        let below = row.q < turn;
        assert_eq!(row.hopf_lower.is_some(), below, "{row:?}");
        assert_eq!(row.hopf_upper.is_some(), below, "{row:?}");
        assert_eq!(row.omega_1.is_some(), below, "{row:?}");
    }
}
