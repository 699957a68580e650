//! The report's Fig 8 panels filled between the closed-form boundaries
//! (`pipe_chart_regions::pipe_chart_by_regions`) against a spectrum at every cell
//! (`pipe::pipe_chart`, the independent method): the same count, neutral chain or failure at
//! every one of the 3 × 24 × 24 cells of the plan's grid, from fewer spectra.

use prv_analysis::pipe::{pipe_chart, PipeCase, PipeChartGrid, RootCount};
use prv_analysis::pipe_chart_regions::pipe_chart_by_regions;
use prv_analysis::{Axis, PaperFigurePlan};
use prv_continuation::delay::roots::RootOptions;

const DELTA: f64 = 3.0;

#[test]
fn filled_charts_equal_the_spectra_cell_by_cell() {
    let plan = PaperFigurePlan::default();
    let (t, b) = (&plan.fig8_tau, &plan.fig8_beta);
    let tau = Axis::new("tau", t.min, t.max, t.points, false).unwrap();
    let beta = Axis::new("beta", b.min, b.max, b.points, false).unwrap();
    let roots = RootOptions {
        nodes: plan.spectrum_nodes,
        ..RootOptions::default()
    };
    for &q in &plan.fig8_q_values {
        let grid = PipeChartGrid {
            case: PipeCase {
                q,
                zeta: plan.zeta,
                phi: plan.phi,
                delta: DELTA,
            },
            tau,
            beta,
        };
        let every = pipe_chart(&grid, &roots).unwrap();
        let filled = pipe_chart_by_regions(&grid, &roots).unwrap();
        assert_eq!(every, filled.points, "q = {q}");
        // the filling is exercised: at most a third of the cells get a spectrum
        assert!(
            3 * filled.spectra <= every.len(),
            "q = {q}: {} spectra",
            filled.spectra
        );
        // and the panel is not one region: stable and unstable cells, several counts
        let mut counts: Vec<&RootCount> = every.iter().map(|p| &p.roots).collect();
        counts.sort_by_key(|c| format!("{c:?}"));
        counts.dedup();
        assert!(counts.len() >= 2, "q = {q}: {counts:?}");
        assert!(
            counts.contains(&&RootCount::Counted { unstable_roots: 0 }),
            "q = {q}"
        );
    }
}
