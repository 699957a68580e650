//! The report's Figs 8 and 9 use the commands' spectral resolution
//! (`PaperFigurePlan::spectrum_nodes`, 24 Chebyshev intervals): a convergence check against the
//! finer discretisation of 40 intervals on the figures' own parameter ranges, with the same
//! unstable-root counts at every point.

use prv_analysis::pipe::{pipe_chart, PipeCase, PipeChartGrid};
use prv_analysis::pipe_boundaries::pipe_boundaries_in_q;
use prv_analysis::{Axis, GridSpan, PaperFigurePlan};
use prv_continuation::delay::hopf::HopfOptions;
use prv_continuation::delay::roots::RootOptions;
use prv_model::valve::point::PipeValues;
use prv_model::{PipePoint, ValvePoint};

const DELTA: f64 = 3.0;
const FINER: usize = 40;

/// Every other point of a plan axis (its ends kept): the chart's range at a test's cost.
fn thinned(span: &GridSpan, log: bool) -> Axis {
    Axis::new("axis", span.min, span.max, span.points.div_ceil(2), log).unwrap()
}

fn roots(nodes: usize) -> RootOptions {
    RootOptions {
        nodes,
        ..RootOptions::default()
    }
}

#[test]
fn fig8_root_counts_at_the_plan_resolution_equal_the_finer_ones() {
    let plan = PaperFigurePlan::default();
    assert!(plan.spectrum_nodes < FINER);
    for &q in &plan.fig8_q_values {
        let grid = PipeChartGrid {
            case: PipeCase {
                q,
                zeta: plan.zeta,
                phi: plan.phi,
                delta: DELTA,
            },
            tau: thinned(&plan.fig8_tau, false),
            beta: thinned(&plan.fig8_beta, false),
        };
        let coarse = pipe_chart(&grid, &roots(plan.spectrum_nodes)).unwrap();
        let fine = pipe_chart(&grid, &roots(FINER)).unwrap();
        assert_eq!(coarse.len(), fine.len());
        let mut unstable = 0;
        for (a, b) in coarse.iter().zip(&fine) {
            assert_eq!(a.roots, b.roots, "q = {q}, τ = {}, β = {}", a.tau, a.beta);
            unstable += usize::from(!matches!(
                a.roots,
                prv_analysis::pipe::RootCount::Counted { unstable_roots: 0 }
            ));
        }
        // the chart has both stable and unstable points: the comparison is not vacuous
        assert!(
            unstable > 0 && unstable < coarse.len(),
            "q = {q}: {unstable}"
        );
    }
}

#[test]
fn fig9_region_counts_at_the_plan_resolution_equal_the_finer_ones() {
    let plan = PaperFigurePlan::default();
    let (q, beta) = (thinned(&plan.fig9_q, false), thinned(&plan.fig9_beta, true));
    let pipe = PipeValues {
        tau: 0.0,
        phi: plan.phi,
        stiffness: None,
    };
    let point = PipePoint::new(
        ValvePoint::from_vector([plan.zeta, DELTA, beta.min, q.min]).unwrap(),
        pipe,
    )
    .unwrap();
    let run = |nodes| {
        let opts = HopfOptions {
            roots: roots(nodes),
            ..HopfOptions::default()
        };
        pipe_boundaries_in_q(&point, &plan.fig9_taus, &q, &beta, &opts).unwrap()
    };
    let (coarse, fine) = (run(plan.spectrum_nodes), run(FINER));
    assert_eq!(coarse.delays.len(), fine.delays.len());
    for (a, b) in coarse.delays.iter().zip(&fine.delays) {
        assert_eq!(a.regions.len(), b.regions.len(), "τ = {}", a.tau);
        assert!(!a.regions.is_empty());
        for (ra, rb) in a.regions.iter().zip(&b.regions) {
            assert_eq!(ra.unstable_count, rb.unstable_count, "{ra:?} {rb:?}");
            assert!((ra.beta_min - rb.beta_min).abs() <= 1e-6 * rb.beta_min.max(1.0));
        }
    }
}
