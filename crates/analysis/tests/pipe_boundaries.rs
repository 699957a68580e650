//! Fig 9: the pipe DDAE's stability boundaries in (q, β) for several delays — the closed form
//! (Eq 56 at the frequencies of Eq 39) against the Hopf points located from the computed roots,
//! and the unstable-root counts on either side of each closed-form boundary.

use prv_analysis::pipe_boundaries::pipe_boundaries_in_q;
use prv_analysis::{AnalysisError, Axis};
use prv_continuation::delay::hopf::HopfOptions;
use prv_continuation::delay::roots::RootOptions;
use prv_model::valve::point::PipeValues;
use prv_model::{PipePoint, ValvePoint};

const ZETA: f64 = 0.39;
const PHI: f64 = 48.2;
const DELTA: f64 = 3.0;

fn opts() -> HopfOptions {
    HopfOptions {
        roots: RootOptions {
            nodes: 24,
            ..RootOptions::default()
        },
        ..HopfOptions::default()
    }
}

/// The point the boundary scans start from: this file's ζ, δ and φ; β, q and τ are the scanned
/// coordinates, so their values here are placeholders.
fn scan_point() -> PipePoint {
    let valve = ValvePoint::from_vector([ZETA, DELTA, 1.0, 1.0]).unwrap();
    let pipe = PipeValues {
        tau: 0.0,
        phi: PHI,
        stiffness: None,
    };
    PipePoint::new(valve, pipe).unwrap()
}

#[test]
fn closed_form_boundaries_agree_with_the_roots_and_the_counts_change_across_them() {
    // q = 3, 4, …, 10 (contains 3, 5 and 10), β on a geometric grid 0.2 … 293
    let q = Axis::new("q", 3.0, 10.0, 8, false).unwrap();
    let beta = Axis::new("beta", 0.2, 293.0, 41, true).unwrap();
    let taus = [0.1, 0.25, 0.5];
    let r = pipe_boundaries_in_q(&scan_point(), &taus, &q, &beta, &opts()).unwrap();
    assert_eq!(r.delays.len(), 3);
    assert_eq!(r.unmatched, 0);
    let mut checked = 0;
    for d in &r.delays {
        for qq in [3.0, 5.0, 10.0] {
            let pts: Vec<_> = d.points.iter().filter(|p| p.q == qq).collect();
            assert!(!pts.is_empty(), "tau={} q={qq}: no boundary", d.tau);
            for p in pts {
                let b = p.beta_from_roots.expect("located from the roots");
                assert!(
                    (b - p.beta).abs() <= 1e-8 * p.beta,
                    "tau={} q={qq}: {} vs {b}",
                    d.tau,
                    p.beta
                );
                assert!((p.omega_from_roots.unwrap() - p.omega).abs() <= 1e-8 * p.omega);
                let (lo, hi) = (p.count_below.unwrap(), p.count_above.unwrap());
                // a root pair crosses in the direction of the crossing speed
                let step = if p.crossing_speed.unwrap() > 0.0 {
                    2
                } else {
                    -2
                };
                assert_eq!(hi as i64 - lo as i64, step, "tau={} q={qq}: {p:?}", d.tau);
                checked += 1;
            }
            // stable below the lowest boundary (the circled 0 of Fig 9)
            let first = d.regions.iter().find(|c| c.q == qq).unwrap();
            assert_eq!(first.unstable_count, Some(0));
        }
    }
    assert!(checked >= 9, "{checked}");
    assert!(r.max_relative_difference.unwrap() <= 1e-8);
    // the boundaries shift with τ: the ω₁ boundary at q = 5 moves
    let b1 = |k: usize| {
        r.delays[k]
            .points
            .iter()
            .find(|p| p.q == 5.0 && p.branch == 1)
            .unwrap()
            .beta
    };
    assert!((b1(0) - b1(2)).abs() > 1e-3 * b1(0));
}

#[test]
fn the_zero_delay_gives_the_vessel_valve_boundaries_and_counts() {
    let q = Axis::new("q", 3.0, 10.0, 8, false).unwrap();
    let beta = Axis::new("beta", 0.2, 293.0, 41, true).unwrap();
    let r = pipe_boundaries_in_q(&scan_point(), &[0.0], &q, &beta, &opts()).unwrap();
    for p in &r.delays[0].points {
        let (lo, hi) = prv_model::closed_form::vessel_valve::beta_boundaries(
            &ValvePoint::from_vector([ZETA, DELTA, 1.0, p.q]).unwrap(),
        )
        .unwrap()
        .unwrap();
        assert!(
            (p.beta - lo).abs() < 1e-9 * lo || (p.beta - hi).abs() < 1e-9 * hi,
            "{p:?}"
        );
        assert!(p.beta_from_roots.is_none());
        assert_ne!(p.count_below, p.count_above, "{p:?}");
    }
}

#[test]
fn bad_input_names_the_field() {
    let q = Axis::new("q", 3.0, 10.0, 3, false).unwrap();
    let beta = Axis::new("beta", 0.2, 50.0, 5, false).unwrap();
    let e = pipe_boundaries_in_q(&scan_point(), &[-0.1], &q, &beta, &opts()).unwrap_err();
    assert!(
        matches!(&e, AnalysisError::InvalidOption { name, .. } if name == "tau"),
        "{e}"
    );
    let e = pipe_boundaries_in_q(&scan_point(), &[], &q, &beta, &opts()).unwrap_err();
    assert!(e.to_string().contains("tau"), "{e}");
    let q0 = Axis::new("q", 0.0, 10.0, 3, false).unwrap();
    let e = pipe_boundaries_in_q(&scan_point(), &[0.1], &q0, &beta, &opts()).unwrap_err();
    assert!(e.to_string().contains("q"), "{e}");
}

/// Fig 8's panels (q = 3, 5, 10): along every τ column of the (τ, β) chart the unstable-root
/// count is constant between the closed-form boundaries β_cr(τ; ω₁,₂) of Eq 56 and changes by
/// exactly 2 across each of them.
#[test]
fn fig8_panel_counts_change_by_two_across_each_closed_form_boundary() {
    use prv_analysis::pipe::{
        closed_form_boundaries, pipe_chart, PipeCase, PipeChartGrid, RootCount,
    };
    let mut crossings = 0;
    for q in [3.0, 5.0, 10.0] {
        let grid = PipeChartGrid {
            case: PipeCase {
                q,
                zeta: ZETA,
                phi: PHI,
                delta: DELTA,
            },
            tau: Axis::new("tau", 0.05, 1.55, 4, false).unwrap(),
            beta: Axis::new("beta", 0.3, 80.0, 14, true).unwrap(),
        };
        let points = pipe_chart(&grid, &RootOptions::default()).unwrap();
        let (taus, betas) = (grid.tau.values(), grid.beta.values());
        for (i, &tau) in taus.iter().enumerate() {
            let bounds: Vec<f64> = closed_form_boundaries(&grid.case, tau)
                .unwrap()
                .into_iter()
                .flatten()
                .collect();
            let count = |j: usize| match &points[j * taus.len() + i].roots {
                RootCount::Counted { unstable_roots } => *unstable_roots as i64,
                other => panic!("q = {q}, τ = {tau}, β = {}: {other:?}", betas[j]),
            };
            for j in 0..betas.len() - 1 {
                let between = bounds
                    .iter()
                    .filter(|b| betas[j] < **b && **b < betas[j + 1])
                    .count();
                let change = (count(j + 1) - count(j)).abs();
                match between {
                    0 => assert_eq!(change, 0, "q = {q}, τ = {tau}, β = {}", betas[j]),
                    1 => {
                        assert_eq!(change, 2, "q = {q}, τ = {tau}, β = {}", betas[j]);
                        crossings += 1;
                    }
                    // both boundaries in one cell: the count changes by 0 or 4
                    _ => assert!(change % 2 == 0, "q = {q}, τ = {tau}"),
                }
            }
            // stable at the smallest stiffness (the large-vessel domain)
            assert_eq!(count(0), 0, "q = {q}, τ = {tau}");
        }
    }
    assert!(crossings >= 6, "{crossings} boundaries crossed");
}
