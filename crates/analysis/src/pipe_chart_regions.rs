//! The Fig 8 chart of the pipe DDAE (Eqs 34–37) with the spectra spent where the count can
//! change: each τ column of the (τ, β) grid is cut into stretches of β by the closed-form
//! boundaries of Eq 56, and a stretch is filled from the spectra at its two end cells when they
//! agree.
//!
//! At fixed τ a root pair crosses the imaginary axis only at a frequency ω₁ or ω₂ of Eq 39
//! (delay-independent), and at frequency ω_i only at `β = β_cr(τ; ω_i)` of Eq 56 (the crossing
//! condition is linear in β). Between consecutive boundaries of a column the number of roots in
//! the open right half-plane is therefore constant, as long as no root enters from infinity
//! (the neutral chain of the DDAE stays in the left half-plane) and none leaves the disk the
//! spectral discretisation resolves (radius `trust · N / τ`). The ends of a stretch are its
//! cells nearest the boundaries (where a near-critical root is most likely to be classified
//! differently) and are computed; the cells between them get the ends' count only when both
//! ends give the same [`RootCount`], and are computed one by one otherwise (a failed end, a
//! disagreement, a stretch of one or two cells, a cell exactly on a boundary). The test
//! `filled_charts_equal_the_spectra_cell_by_cell` compares the result with a spectrum at every
//! cell on the report's three Fig 8 panels.

use crate::error::AnalysisError;
use crate::pipe::{
    closed_form_boundaries, validate_chart_grid, PipeCase, PipeChartGrid, PipeChartPoint, RootCount,
};
use prv_continuation::delay::hopf::HopfOptions;
use prv_continuation::delay::roots::RootOptions;
use rayon::prelude::*;

/// A (τ, β) chart filled between the closed-form boundaries.
#[derive(Debug, Clone, PartialEq)]
pub struct FilledChart {
    /// The points in grid order (point `j * tau.n + i` at `(tau[i], beta[j])`), as
    /// [`crate::pipe::pipe_chart`] gives them.
    pub points: Vec<PipeChartPoint>,
    /// Spectra computed (at most the number of points).
    pub spectra: usize,
}

/// The unstable-root count of the DDAE at every point of the chart (see the module docs), in
/// parallel over the τ columns. Bad input is an error before any point, as in
/// [`crate::pipe::pipe_chart`].
pub fn pipe_chart_by_regions(
    grid: &PipeChartGrid,
    opts: &RootOptions,
) -> Result<FilledChart, AnalysisError> {
    validate_chart_grid(grid)?;
    let (taus, betas) = (grid.tau.values(), grid.beta.values());
    let hopf = HopfOptions {
        roots: opts.clone(),
        ..HopfOptions::default()
    };
    let columns: Vec<(Vec<PipeChartPoint>, usize)> = taus
        .par_iter()
        .map(|&tau| column(&grid.case, tau, &betas, &hopf))
        .collect();
    let spectra = columns.iter().map(|c| c.1).sum();
    let mut points = Vec::with_capacity(taus.len() * betas.len());
    for j in 0..betas.len() {
        points.extend(columns.iter().map(|c| c.0[j].clone()));
    }
    Ok(FilledChart { points, spectra })
}

/// One τ column: its points in β order and the number of spectra computed.
fn column(
    case: &PipeCase,
    tau: f64,
    betas: &[f64],
    opts: &HopfOptions,
) -> (Vec<PipeChartPoint>, usize) {
    let at = |beta: f64| PipeChartPoint::compute(case, tau, beta, opts);
    let mut points = Vec::with_capacity(betas.len());
    let mut spectra = 0;
    for (first, last) in stretches(betas, &closed_form_boundaries(case, tau)) {
        let start = at(betas[first]);
        spectra += 1;
        if last == first {
            points.push(start);
            continue;
        }
        let end = at(betas[last]);
        spectra += 1;
        let fill = last > first + 1 && start.roots == end.roots && counted(&start);
        points.push(start);
        for &beta in &betas[first + 1..last] {
            points.push(if fill {
                PipeChartPoint {
                    tau,
                    beta,
                    roots: end.roots.clone(),
                }
            } else {
                spectra += 1;
                at(beta)
            });
        }
        points.push(end);
    }
    (points, spectra)
}

/// Whether a point holds a count (finite or an unstable neutral chain), not a failure.
fn counted(p: &PipeChartPoint) -> bool {
    !matches!(p.roots, RootCount::Failed(_))
}

/// The stretches `(first, last)` of grid indices of `betas` (increasing) between consecutive
/// boundaries: a stretch ends where a boundary lies between two cells; a cell exactly on a
/// boundary is a stretch of its own; without the boundaries (an error of the closed form) every
/// cell is its own stretch.
fn stretches(
    betas: &[f64],
    boundaries: &Result<[Option<f64>; 2], AnalysisError>,
) -> Vec<(usize, usize)> {
    let bounds: Vec<f64> = match boundaries {
        Ok(b) => b.iter().flatten().copied().collect(),
        Err(_) => return (0..betas.len()).map(|j| (j, j)).collect(),
    };
    let on = |j: usize| bounds.contains(&betas[j]);
    let below = |j: usize| bounds.iter().filter(|b| **b < betas[j]).count();
    let mut out: Vec<(usize, usize)> = Vec::new();
    for j in 0..betas.len() {
        match out.last_mut() {
            Some(s) if !on(j) && !on(s.1) && below(j) == below(s.1) => s.1 = j,
            _ => out.push((j, j)),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stretches_break_at_every_boundary_and_isolate_cells_on_one() {
        let betas = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        assert_eq!(stretches(&betas, &Ok([None, None])), vec![(0, 5)]);
        assert_eq!(
            stretches(&betas, &Ok([Some(2.5), Some(0.5)])),
            vec![(0, 1), (2, 5)]
        );
        assert_eq!(
            stretches(&betas, &Ok([Some(4.5), Some(2.5)])),
            vec![(0, 1), (2, 3), (4, 5)]
        );
        assert_eq!(
            stretches(&betas, &Ok([Some(3.0), None])),
            vec![(0, 1), (2, 2), (3, 5)]
        );
        let failed = Err(AnalysisError::InvalidRange {
            name: "x".into(),
            reason: "y".into(),
        });
        assert_eq!(
            stretches(&betas[..3], &failed),
            vec![(0, 0), (1, 1), (2, 2)]
        );
    }
}
