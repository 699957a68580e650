//! The early ends of the emergency-opening map's runs (`SteadyOptions::emergency_map`: rule 2
//! confirmed on the analysis window, on the sliding window before it, and the certificate of
//! rest) against the same integration without any early end: the same class, the same
//! settled flag and the same period at every point, on the acceptance test's grid and on a
//! 10 × 10 grid over the whole map (BENCHMARKS.md compares the whole 50 × 50 map).

use prv_analysis::steady::{RunEnd, SteadyOptions};
use prv_analysis::*;
use prv_model::ValvePoint;
use std::collections::HashSet;

const ZETA: f64 = 0.39;
const DELTA: f64 = 3.0;

/// The map's options without their early ends: every run covers its whole window.
fn full_runs() -> MapOptions {
    MapOptions {
        steady: SteadyOptions {
            confirm_window: None,
            confirm_from: None,
            rest_certificate: false,
            ..SteadyOptions::emergency_map()
        },
        pipe: None,
    }
}

/// Compares the map with early ends against full runs point by point; returns the early ends
/// seen.
fn same_classes(q: &Axis, beta: &Axis, pipe: Option<safety::PipeParameters>) -> HashSet<RunEnd> {
    let point = ValvePoint::from_vector([ZETA, DELTA, 1.0, 1.0]).unwrap();
    let early = MapOptions {
        pipe,
        ..MapOptions::default()
    };
    let full = MapOptions {
        pipe,
        ..full_runs()
    };
    let a = emergency_map(&point, q, beta, &early, &NoProgress).unwrap();
    let b = emergency_map(&point, q, beta, &full, &NoProgress).unwrap();
    let mut ends = HashSet::new();
    let (mut steps_a, mut steps_b) = (0, 0);
    for (pa, pb) in a.points.iter().zip(&b.points) {
        let (sa, sb) = (pa.steady.as_ref().unwrap(), pb.steady.as_ref().unwrap());
        let at = format!("q = {}, beta = {}", pa.q, pa.beta);
        assert_eq!(pa.class, pb.class, "{at}");
        assert_eq!(pa.safe, pb.safe, "{at}");
        assert_eq!(sa.settled, sb.settled, "{at}");
        assert_eq!(sa.returns_per_period, sb.returns_per_period, "{at}");
        if let (Some(x), Some(y)) = (sa.period, sb.period) {
            assert!((x - y).abs() < 1e-5 * y, "{at}: period {x} vs {y}");
        }
        assert_eq!(sb.ended, RunEnd::Complete);
        ends.insert(sa.ended);
        steps_a += sa.stats.steps;
        steps_b += sb.stats.steps;
    }
    assert!(steps_a < steps_b, "{steps_a} vs {steps_b} steps");
    ends
}

#[test]
fn early_ends_keep_every_class_on_the_acceptance_grid() {
    let q = Axis::new("q", 2.0, 8.0, 5, false).unwrap();
    let b = Axis::new("beta", 0.4, 12.0, 5, true).unwrap();
    let ends = same_classes(&q, &b, None);
    for e in [
        RunEnd::ConfirmedBeforeWindow,
        RunEnd::RestCertified,
        RunEnd::Complete,
    ] {
        assert!(ends.contains(&e), "{e:?} not exercised: {ends:?}");
    }
}

#[test]
fn early_ends_keep_every_class_on_a_grid_over_the_whole_map() {
    let q = Axis::new("q", 0.5, 12.0, 10, false).unwrap();
    let b = Axis::new("beta", 0.1, 15.0, 10, false).unwrap();
    let ends = same_classes(&q, &b, None);
    assert!(ends.contains(&RunEnd::ConfirmedBeforeWindow), "{ends:?}");
    assert!(ends.contains(&RunEnd::RestCertified), "{ends:?}");
}
