//! The linear stability boundaries of the vessel–valve–pipe DDAE (Eqs 34–37) in the (q, β) plane
//! for several delays τ (Fig 9), each point both from the closed form and from the computed
//! characteristic roots.
//!
//! * **Closed form.** At fixed τ and q a root pair crosses the imaginary axis only at the
//!   delay-independent frequencies ω₁ < ω₂ of Eq 39, at `β = β_cr(τ; ω_i)` of Eq 56
//!   ([`closed_form_boundaries`]). As τ grows the two curves `q ↦ β_cr(τ; ω_i)` shift.
//! * **From the roots.** The Hopf points in β of the DDAE's computed spectrum
//!   ([`prv_continuation::delay::hopf::hopf_points`]: roots tracked along the β grid, each sign
//!   change of Re λ located by regula falsi on a Newton-converged root), matched to the closed-form
//!   point of the same frequency.
//! * **Unstable-root counts** (the circled numbers of Fig 9) from the computed spectrum
//!   ([`pipe_spectrum`]) at the geometric mid-points between consecutive closed-form boundaries,
//!   so that each closed-form boundary has the count just below and just above it.
//!
//! At τ = 0 the pipe disappears (`D = 2`, `χ = 2P` with P of Eq 18): the boundaries are those of
//! the vessel–valve system, the counts are those of the roots of Eq 18, and there is no delayed
//! spectrum to locate them from (`beta_from_roots` is absent).
//!
//! A (τ, q) pair that fails (no real frequency of Eq 39 at that q, a root computation that did
//! not converge) does not stop the others: it is recorded with its error in
//! [`QBetaBoundaries::failures`].

use crate::axis::Axis;
use crate::error::AnalysisError;
use crate::pipe::{closed_form_boundaries, family_error, pipe_spectrum, PipeCase};
use crate::progress::{NoProgress, Progress};
use prv_continuation::delay::hopf::{hopf_points, HopfOptions};
use prv_model::closed_form::vessel_valve::Linearisation;
use prv_model::PipePoint;
use rayon::prelude::*;
use serde::Serialize;

/// One closed-form boundary point `β_cr(τ; ω_i)` (Eq 56 at ω_i of Eq 39) at flow rate q, with the
/// matching Hopf point located from the computed roots and the root counts on either side.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct QBetaBoundaryPoint {
    /// Delay τ.
    pub tau: f64,
    /// Flow rate q.
    pub q: f64,
    /// 1 for ω₁ (the smaller frequency of Eq 39), 2 for ω₂.
    pub branch: usize,
    /// The crossing frequency ω_i of Eq 39.
    pub omega: f64,
    /// β_cr(τ; ω_i) of Eq 56.
    pub beta: f64,
    /// The Hopf point of the computed spectrum at this boundary (same frequency to 1e-6, nearest
    /// in β); `None` at τ = 0 or if the roots show no crossing there.
    pub beta_from_roots: Option<f64>,
    /// Its frequency Im λ.
    pub omega_from_roots: Option<f64>,
    /// Its crossing speed Re dλ/dβ.
    pub crossing_speed: Option<f64>,
    /// `|β_from_roots − β| / β`.
    pub relative_difference: Option<f64>,
    /// Unstable roots just below the boundary (`None`: an unstable neutral chain).
    pub count_below: Option<usize>,
    /// Unstable roots just above the boundary.
    pub count_above: Option<usize>,
}

/// A β interval between consecutive closed-form boundaries (or the window's ends) at (τ, q), with
/// its unstable-root count.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CountRegion {
    /// Delay τ.
    pub tau: f64,
    /// Flow rate q.
    pub q: f64,
    /// Lower end.
    pub beta_min: f64,
    /// Upper end.
    pub beta_max: f64,
    /// The probe `√(β_min β_max)`.
    pub probe: f64,
    /// Unstable roots at the probe (`None`: an unstable neutral chain).
    pub unstable_count: Option<usize>,
}

/// The boundaries at one delay.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DelayBoundaries {
    /// Delay τ.
    pub tau: f64,
    /// The closed-form boundary points inside the β window, by q, then by β.
    pub points: Vec<QBetaBoundaryPoint>,
    /// The counted regions, by q, then by β.
    pub regions: Vec<CountRegion>,
}

impl DelayBoundaries {
    /// The curve `q ↦ β_cr(τ; ω_branch)` as `(q, β)` pieces, split where it leaves the window.
    pub fn curve(&self, branch: usize, q: &[f64]) -> Vec<Vec<(f64, f64)>> {
        let mut pieces: Vec<Vec<(f64, f64)>> = Vec::new();
        let mut cur: Vec<(f64, f64)> = Vec::new();
        for &qq in q {
            match self.points.iter().find(|p| p.q == qq && p.branch == branch) {
                Some(p) => cur.push((p.q, p.beta)),
                None if !cur.is_empty() => pieces.push(std::mem::take(&mut cur)),
                None => {}
            }
        }
        if !cur.is_empty() {
            pieces.push(cur);
        }
        pieces
    }
}

/// The Fig 9 boundaries over a q axis for several delays.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QBetaBoundaries {
    /// Damping ratio ζ.
    pub zeta: f64,
    /// Pipe parameter φ (Eq 38).
    pub phi: f64,
    /// Set pressure δ.
    pub delta: f64,
    /// The q values.
    pub q: Vec<f64>,
    /// The β window (and grid of the root tracking).
    pub beta: Vec<f64>,
    /// One entry per delay, in the order given.
    pub delays: Vec<DelayBoundaries>,
    /// The largest `relative_difference` over all located points.
    pub max_relative_difference: Option<f64>,
    /// Closed-form points without a located Hopf point (τ > 0 only).
    pub unmatched: usize,
    /// The (τ, q) pairs whose boundaries could not be computed (e.g. no real frequency of
    /// Eq 39 at that q), in grid order (τ, then q); the other pairs are in `delays`.
    pub failures: Vec<BoundaryFailure>,
}

/// A (τ, q) pair of [`pipe_boundaries_in_q`] that failed, with its error.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoundaryFailure {
    /// Delay τ.
    pub tau: f64,
    /// Flow rate q.
    pub q: f64,
    /// The error, in words.
    pub error: String,
}

/// Unstable-root count at (q, β, τ): the DDAE's computed spectrum for τ > 0, the roots of Eq 18
/// at τ = 0.
fn unstable_count(
    case: &PipeCase,
    beta: f64,
    tau: f64,
    opts: &HopfOptions,
) -> Result<Option<usize>, AnalysisError> {
    if tau == 0.0 {
        let lin = Linearisation::new(case.point(beta, tau, None)?.valve())?;
        return Ok(Some(
            lin.eigenvalues(case.zeta)
                .iter()
                .filter(|l| l.re > opts.roots.zero_tol * l.norm().max(1.0))
                .count(),
        ));
    }
    Ok(pipe_spectrum(case, beta, tau, None, opts)?.unstable_count)
}

/// The boundaries and counts at one (τ, q).
fn boundaries_at(
    case: &PipeCase,
    tau: f64,
    beta: &[f64],
    opts: &HopfOptions,
) -> Result<(Vec<QBetaBoundaryPoint>, Vec<CountRegion>), AnalysisError> {
    let omegas = case.linearisation()?.critical_frequencies()?;
    let (lo, hi) = (beta[0], beta[beta.len() - 1]);
    let closed = closed_form_boundaries(case, tau)?;
    let mut inside: Vec<(usize, f64)> = closed
        .iter()
        .enumerate()
        .filter_map(|(i, b)| b.filter(|b| *b > lo && *b < hi).map(|b| (i, b)))
        .collect();
    inside.sort_by(|x, y| x.1.total_cmp(&y.1));
    let located = if tau > 0.0 {
        let family = |b: f64| {
            case.linear_system(b, tau, None)
                .map_err(|e| family_error(b, e))
        };
        hopf_points(&family, beta, opts)?
    } else {
        Vec::new()
    };
    let mut edges = vec![lo];
    edges.extend(inside.iter().map(|x| x.1));
    edges.push(hi);
    let regions = edges
        .windows(2)
        .map(|e| {
            let probe = (e[0] * e[1]).sqrt();
            Ok(CountRegion {
                tau,
                q: case.q,
                beta_min: e[0],
                beta_max: e[1],
                probe,
                unstable_count: unstable_count(case, probe, tau, opts)?,
            })
        })
        .collect::<Result<Vec<_>, AnalysisError>>()?;
    let points = inside
        .iter()
        .enumerate()
        .map(|(k, &(i, b))| {
            let om = omegas[i];
            let hit = located
                .iter()
                .filter(|h| (h.omega - om).abs() <= 1e-6 * om)
                .min_by(|x, y| (x.parameter - b).abs().total_cmp(&(y.parameter - b).abs()));
            QBetaBoundaryPoint {
                tau,
                q: case.q,
                branch: i + 1,
                omega: om,
                beta: b,
                beta_from_roots: hit.map(|h| h.parameter),
                omega_from_roots: hit.map(|h| h.omega),
                crossing_speed: hit.map(|h| h.crossing_speed),
                relative_difference: hit.map(|h| (h.parameter - b).abs() / b),
                count_below: regions[k].unstable_count,
                count_above: regions[k + 1].unstable_count,
            }
        })
        .collect();
    Ok((points, regions))
}

/// The stability boundaries of the DDAE in (q, β) for each delay of `taus` (Fig 9): the
/// closed-form points β_cr(τ; ω₁,₂) of Eq 56 at the frequencies of Eq 39 inside the β window,
/// each with the Hopf point located from the computed roots on the `beta` grid and the
/// unstable-root counts on either side (see the module docs). At the point's ζ, φ and δ (its q,
/// β and τ are not used: they run over `q`, `beta` and `taus`).
pub fn pipe_boundaries_in_q(
    point: &PipePoint,
    taus: &[f64],
    q: &Axis,
    beta: &Axis,
    opts: &HopfOptions,
) -> Result<QBetaBoundaries, AnalysisError> {
    pipe_boundaries_in_q_watched(point, taus, q, beta, opts, &NoProgress)
}

/// [`pipe_boundaries_in_q`] reporting one unit of `progress` per (τ, q) pair done.
pub fn pipe_boundaries_in_q_watched(
    point: &PipePoint,
    taus: &[f64],
    q: &Axis,
    beta: &Axis,
    opts: &HopfOptions,
    progress: &dyn Progress,
) -> Result<QBetaBoundaries, AnalysisError> {
    if taus.is_empty() {
        return Err(AnalysisError::InvalidRange {
            name: "tau".into(),
            reason: "needs at least one delay".into(),
        });
    }
    if let Some(&t) = taus.iter().find(|t| !(t.is_finite() && **t >= 0.0)) {
        return Err(AnalysisError::InvalidOption {
            name: "tau".into(),
            value: t,
            requirement: "must be finite and >= 0".into(),
        });
    }
    if !(q.min > 0.0) {
        return Err(AnalysisError::InvalidOption {
            name: "q".into(),
            value: q.min,
            requirement: "the lower bound must be > 0".into(),
        });
    }
    if !(beta.min > 0.0) {
        return Err(AnalysisError::InvalidOption {
            name: "beta".into(),
            value: beta.min,
            requirement: "the lower bound must be > 0".into(),
        });
    }
    let (zeta, phi, delta) = (point.valve().zeta(), point.phi(), point.valve().delta());
    let qs = q.values();
    let betas = beta.values();
    let jobs: Vec<(f64, f64)> = taus
        .iter()
        .flat_map(|&t| qs.iter().map(move |&qq| (t, qq)))
        .collect();
    progress.add_total(jobs.len() as u64);
    let results = jobs
        .par_iter()
        .map(|&(t, qq)| {
            let case = PipeCase {
                q: qq,
                zeta,
                phi,
                delta,
            };
            let done = boundaries_at(&case, t, &betas, opts);
            progress.advance(1);
            done
        })
        .collect::<Vec<_>>();
    let mut delays: Vec<DelayBoundaries> = taus
        .iter()
        .map(|&t| DelayBoundaries {
            tau: t,
            points: Vec::new(),
            regions: Vec::new(),
        })
        .collect();
    let mut failures = Vec::new();
    for (k, result) in results.into_iter().enumerate() {
        match result {
            Ok((points, regions)) => {
                let d = &mut delays[k / qs.len()];
                d.points.extend(points);
                d.regions.extend(regions);
            }
            Err(e) => failures.push(BoundaryFailure {
                tau: jobs[k].0,
                q: jobs[k].1,
                error: e.to_string(),
            }),
        }
    }
    let all = || delays.iter().flat_map(|d| d.points.iter());
    let max_relative_difference = all()
        .filter_map(|p| p.relative_difference)
        .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))));
    let unmatched = all()
        .filter(|p| p.tau > 0.0 && p.beta_from_roots.is_none())
        .count();
    Ok(QBetaBoundaries {
        zeta,
        phi,
        delta,
        q: qs,
        beta: betas,
        delays,
        max_relative_difference,
        unmatched,
        failures,
    })
}
