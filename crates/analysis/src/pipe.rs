//! The vessel–valve–pipe system (Section 5): stability charts in (τ, β) (Fig 8) and in (q, β)
//! for growing τ (Fig 9) from the closed form (Eqs 39, 56) and from the computed characteristic
//! roots, and the Hopf points in β with their first Lyapunov coefficients, for the DDAE
//! (Eqs 34–37) and the artificial-stiffness DDE (Eqs 40–43).
//!
//! The root computations are generic ([`prv_continuation::delay::roots`],
//! [`prv_continuation::delay::hopf`]); this module only builds the valve's linearisation families
//! and composes the answers.

use crate::axis::Axis;
use crate::error::AnalysisError;
use crate::progress::Progress;
use crate::runs::{run_grid, GridPoint, Header, Outcome, RunControl, Shard};
use prv_continuation::delay::hopf::{
    first_lyapunov, hopf_points, DdaeDerivatives, DdeDerivatives, DelayHopfPoint, HopfOptions,
    LyapunovCoefficient,
};
use prv_continuation::delay::roots::{
    characteristic_roots, DelayError, LinearDelaySystem, RootOptions, Spectrum,
};
use prv_model::closed_form::pipe::PipeLinearisation;
use prv_model::valve::point::PipeValues;
use prv_model::{PipePoint, ValvePoint, VesselValvePipe, VesselValvePipeStiff};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Chebyshev intervals of the pipe DDAE's spectral discretisation (Eqs 34–37) by default: the
/// spectra of the pipe charts, boundaries and Hopf searches (`prv pipe-chart`, `prv
/// pipe-boundaries`, `prv pipe-hopf`) and [`crate::pipe_cycles::PipeCycleOptions::nodes`].
pub const PIPE_SPECTRUM_NODES: usize = 24;

/// The fixed parameters of a pipe case: flow rate q, damping ζ, pipe parameter φ, set pressure δ.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PipeCase {
    /// Flow rate q.
    pub q: f64,
    /// Damping ratio ζ.
    pub zeta: f64,
    /// Pipe parameter φ (Eq 38).
    pub phi: f64,
    /// Set pressure δ.
    pub delta: f64,
}

impl PipeCase {
    /// The case of a pipe point: its q, ζ, φ and δ (its β, τ and stiffness are the variables of
    /// the case's methods).
    pub fn of(point: &PipePoint) -> PipeCase {
        let valve = point.valve();
        PipeCase {
            q: valve.q(),
            zeta: valve.zeta(),
            phi: point.phi(),
            delta: valve.delta(),
        }
    }

    /// The pipe point of the case at (β, τ) and the stiffness S (`None`: the DDAE), validated.
    pub fn point(
        &self,
        beta: f64,
        tau: f64,
        stiffness: Option<f64>,
    ) -> Result<PipePoint, AnalysisError> {
        let valve = ValvePoint::from_vector([self.zeta, self.delta, beta, self.q])?;
        let pipe = PipeValues {
            tau,
            phi: self.phi,
            stiffness,
        };
        Ok(PipePoint::new(valve, pipe)?)
    }

    /// The closed-form linearisation (equilibrium, Eqs 39 and 56); β and τ do not enter it (they
    /// are arguments of its methods), so the case's point is taken at β = 1, τ = 0.
    pub fn linearisation(&self) -> Result<PipeLinearisation, AnalysisError> {
        Ok(PipeLinearisation::new(&self.point(1.0, 0.0, None)?)?)
    }

    /// The equilibrium `w* = (y1*, 0, y3*, f*)` (independent of β and τ).
    pub fn equilibrium(&self) -> Result<[f64; 4], AnalysisError> {
        let e = self.linearisation()?.equilibrium;
        Ok([e.valve.y1, 0.0, e.valve.y3, e.f])
    }

    /// The model parameters `[ζ, δ, β, q, τ, φ]` (and S appended for the stiff model).
    pub fn parameters(
        &self,
        beta: f64,
        tau: f64,
        stiffness: Option<f64>,
    ) -> Result<Vec<f64>, AnalysisError> {
        let point = self.point(beta, tau, stiffness)?;
        Ok(match stiffness {
            None => VesselValvePipe::parameters(&point)?.to_vec(),
            Some(_) => VesselValvePipeStiff::parameters(&point)?.to_vec(),
        })
    }

    /// The linearisation at the equilibrium for (β, τ): the DDAE (`stiffness = None`) or the
    /// artificial-stiffness DDE.
    pub fn linear_system(
        &self,
        beta: f64,
        tau: f64,
        stiffness: Option<f64>,
    ) -> Result<LinearDelaySystem, AnalysisError> {
        let w = self.equilibrium()?;
        let p = self.parameters(beta, tau, stiffness)?;
        Ok(match stiffness {
            None => LinearDelaySystem::from_ddae(&VesselValvePipe::default(), &w, &p)?,
            Some(_) => LinearDelaySystem::from_dde(&VesselValvePipeStiff::default(), &w, &p)?,
        })
    }
}

pub(crate) fn family_error(beta: f64, e: AnalysisError) -> DelayError {
    match e {
        AnalysisError::Delay(d) => d,
        other => DelayError::Family {
            parameter: beta,
            message: other.to_string(),
        },
    }
}

/// The characteristic roots at (β, τ).
pub fn pipe_spectrum(
    case: &PipeCase,
    beta: f64,
    tau: f64,
    stiffness: Option<f64>,
    opts: &HopfOptions,
) -> Result<Spectrum, AnalysisError> {
    let sys = case.linear_system(beta, tau, stiffness)?;
    Ok(characteristic_roots(&sys, &opts.roots)?)
}

/// A Hopf point of the pipe model in β.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PipeHopf {
    /// Critical stiffness β.
    pub beta: f64,
    /// Frequency ω.
    pub omega: f64,
    /// First Lyapunov coefficient (`< 0` supercritical), for the eigenvector normalised to a unit
    /// lift component (`q_{y1} = 1`), so that the lift amplitude of the bifurcating cycle is
    /// `≈ 2 √(Re λ'·(β − β_cr)/(−ω l1))`. (c1 scales with |q|²: l1 = l1_{‖q‖=1}/|q_{y1}|².)
    pub l1: f64,
    /// l1 for the unit-norm eigenvector ‖q‖₂ = 1 (the generic convention).
    pub l1_unit_norm: f64,
    /// "supercritical", "subcritical" or "degenerate" (|l1| ≤ 1e-9).
    pub kind: &'static str,
    /// Re dλ/dβ at the Hopf point.
    pub crossing_speed: f64,
    /// |Re λ| left at the located β.
    pub residual_re: f64,
    /// Relative residual of the eigenvector, ‖Δ(iω)q‖/‖Δ(iω)‖.
    pub eigenvector_residual: f64,
    /// Number of Chebyshev intervals of the spectra.
    pub nodes: usize,
}

/// The Hopf points in β on `beta_grid` for the DDAE (`stiffness = None`) or the S-model, with
/// their first Lyapunov coefficients.
pub fn pipe_hopf_points(
    case: &PipeCase,
    tau: f64,
    stiffness: Option<f64>,
    beta_grid: &[f64],
    opts: &HopfOptions,
) -> Result<Vec<PipeHopf>, AnalysisError> {
    Ok(
        hopf_points_with_lyapunov(case, tau, stiffness, beta_grid, opts)?
            .into_iter()
            .map(|(_, _, h)| h)
            .collect(),
    )
}

/// [`pipe_hopf_points`] with the located Hopf points and their Lyapunov coefficients (for the
/// unit-norm eigenvector), from which a cycle branch starts.
pub(crate) fn hopf_points_with_lyapunov(
    case: &PipeCase,
    tau: f64,
    stiffness: Option<f64>,
    beta_grid: &[f64],
    opts: &HopfOptions,
) -> Result<Vec<(DelayHopfPoint, LyapunovCoefficient, PipeHopf)>, AnalysisError> {
    let family = |b: f64| {
        case.linear_system(b, tau, stiffness)
            .map_err(|e| family_error(b, e))
    };
    let points = hopf_points(&family, beta_grid, opts)?;
    let w = case.equilibrium()?;
    let mut out = Vec::with_capacity(points.len());
    for h in points {
        let p = case.parameters(h.parameter, tau, stiffness)?;
        let sys = family(h.parameter)?;
        let ly = match stiffness {
            None => {
                let m = VesselValvePipe::default();
                first_lyapunov(&sys, h.omega, &DdaeDerivatives::new(&m, &w, &p))?
            }
            Some(_) => {
                let m = VesselValvePipeStiff::default();
                first_lyapunov(&sys, h.omega, &DdeDerivatives::new(&m, &w, &p))?
            }
        };
        let qy1 = ly.vectors.q[0].norm_sqr();
        if qy1 == 0.0 {
            return Err(AnalysisError::Delay(DelayError::Singular {
                what: "lift component of the Hopf eigenvector",
                pivot_ratio: 0.0,
            }));
        }
        let l1 = ly.l1 / qy1;
        let kind = if l1.abs() <= 1e-9 {
            "degenerate"
        } else if l1 < 0.0 {
            "supercritical"
        } else {
            "subcritical"
        };
        let ph = PipeHopf {
            beta: h.parameter,
            omega: h.omega,
            l1,
            l1_unit_norm: ly.l1,
            kind,
            crossing_speed: h.crossing_speed,
            residual_re: h.residual_re,
            eigenvector_residual: ly.vectors.residual_q,
            nodes: opts.roots.nodes,
        };
        out.push((h, ly, ph));
    }
    Ok(out)
}

/// The closed-form boundaries β_cr(τ; ω₁), β_cr(τ; ω₂) of Eq 56 at τ (None: no positive value).
pub fn closed_form_boundaries(
    case: &PipeCase,
    tau: f64,
) -> Result<[Option<f64>; 2], AnalysisError> {
    let lin = case.linearisation()?;
    let w = lin.critical_frequencies()?;
    let f = |om: f64| lin.beta_critical(tau, om).ok().filter(|b| *b > 0.0);
    Ok([f(w[0]), f(w[1])])
}

/// The grid of a (τ, β) stability chart (Fig 8), as recorded in its checkpoint header: point
/// `j * tau.n + i` is `(tau[i], beta[j])`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PipeChartGrid {
    /// The case.
    pub case: PipeCase,
    /// Delay axis (x, index `i`).
    pub tau: Axis,
    /// Stiffness axis (y, index `j`).
    pub beta: Axis,
}

/// A failed computation recorded as data: the error's kind ([`AnalysisError::kind`]) and
/// message.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct PointFailure {
    /// The kind of error (e.g. `delay.newton_failed`).
    pub kind: String,
    /// The error's message.
    pub message: String,
}

impl From<&AnalysisError> for PointFailure {
    fn from(e: &AnalysisError) -> Self {
        PointFailure {
            kind: e.kind().to_string(),
            message: e.to_string(),
        }
    }
}

/// What the characteristic roots say at one point of a chart.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum RootCount {
    /// Finitely many unstable roots (0: stable).
    Counted {
        /// Roots in the open right half-plane.
        unstable_roots: usize,
    },
    /// An unstable neutral chain: infinitely many unstable roots.
    NeutralChain,
    /// The root computation failed.
    Failed(PointFailure),
}

/// One point of a (τ, β) chart.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PipeChartPoint {
    /// Delay τ.
    pub tau: f64,
    /// Stiffness β.
    pub beta: f64,
    /// The unstable-root count, or the failure.
    pub roots: RootCount,
}

impl PipeChartPoint {
    /// The unstable-root count of the DDAE at (τ, β); a failed root computation is recorded
    /// with its error, not returned.
    pub fn compute(case: &PipeCase, tau: f64, beta: f64, opts: &HopfOptions) -> Self {
        let roots = match pipe_spectrum(case, beta, tau, None, opts) {
            Ok(s) => match s.unstable_count {
                Some(n) => RootCount::Counted { unstable_roots: n },
                None => RootCount::NeutralChain,
            },
            Err(e) => RootCount::Failed(PointFailure::from(&e)),
        };
        PipeChartPoint { tau, beta, roots }
    }
}

/// Every root option that changes a count, as recorded in checkpoint headers.
fn root_options_json(o: &RootOptions) -> serde_json::Value {
    serde_json::json!({
        "nodes": o.nodes,
        "trust": o.trust,
        // as text: the default −∞ has no JSON number
        "min_real": o.min_real.to_string(),
        "newton_tol": o.newton_tol,
        "max_newton": o.max_newton,
        "zero_tol": o.zero_tol,
    })
}

/// The checkpoint header of a (τ, β) chart (command `pipe-chart`): the grid, the root options
/// and the share of the grid.
pub fn pipe_chart_header(
    grid: &PipeChartGrid,
    opts: &RootOptions,
    name: &str,
    shard: Shard,
) -> Header {
    Header::new(
        "pipe-chart",
        name,
        grid.tau.n * grid.beta.n,
        serde_json::to_value(grid).unwrap_or(serde_json::Value::Null),
        serde_json::json!({ "roots": root_options_json(opts) }),
        shard,
    )
}

/// The Fig 8 chart as a checkpointed run: the unstable-root count of the DDAE at each grid
/// point is appended to the checkpoint `ctl.path` as it is done (a failed point with its error
/// kind and message), points already there are skipped when resuming, and the complete chart is
/// a [`crate::runs::Index`] of records of [`PipeChartPoint`] to read back in grid order. Only the
/// points of `shard` are computed (the index of a complete shard `K/N`, N > 1, holds its points
/// only; `runs::merge` of the N shard files gives the whole chart). Bad input (the case, an
/// axis corner outside the model's domain) is an error before any point.
pub fn pipe_chart_checkpointed(
    grid: &PipeChartGrid,
    opts: &RootOptions,
    name: &str,
    shard: Shard,
    ctl: &RunControl,
    progress: &dyn Progress,
) -> Result<Outcome, AnalysisError> {
    validate_chart_grid(grid)?;
    let case = &grid.case;
    let header = pipe_chart_header(grid, opts, name, shard);
    let (taus, betas) = (grid.tau.values(), grid.beta.values());
    let hopf = HopfOptions {
        roots: opts.clone(),
        ..HopfOptions::default()
    };
    let point = |index: usize| {
        let (i, j) = (index % taus.len(), index / taus.len());
        GridPoint {
            index,
            indices: vec![i, j],
            params: serde_json::json!({"tau": taus[i], "beta": betas[j]}),
        }
    };
    let compute = |p: &GridPoint| {
        PipeChartPoint::compute(case, taus[p.indices[0]], betas[p.indices[1]], &hopf)
    };
    let unrepresentable = |p: &GridPoint, reason: String| PipeChartPoint {
        tau: taus[p.indices[0]],
        beta: betas[p.indices[1]],
        roots: RootCount::Failed(PointFailure {
            kind: "non_finite".into(),
            message: format!("non-finite result: {reason}"),
        }),
    };
    Ok(run_grid(
        &header,
        ctl,
        point,
        compute,
        unrepresentable,
        progress,
    )?)
}

/// The errors of a chart's input before any point: the case (its linearisation) and the axis
/// corners (outside the model's domain).
pub(crate) fn validate_chart_grid(grid: &PipeChartGrid) -> Result<(), AnalysisError> {
    grid.case.linearisation()?;
    for (b, t) in [(grid.beta.min, grid.tau.min), (grid.beta.max, grid.tau.max)] {
        grid.case.parameters(b, t, None)?;
    }
    Ok(())
}

/// The Fig 8 chart without a checkpoint (the report's panels): the unstable-root count of the
/// DDAE at every grid point, in grid order (point `j * tau.n + i` at `(tau[i], beta[j])`),
/// computed in parallel; a failed root computation is a [`RootCount::Failed`] point. Bad input
/// is an error before any point, as in [`pipe_chart_checkpointed`].
pub fn pipe_chart(
    grid: &PipeChartGrid,
    opts: &RootOptions,
) -> Result<Vec<PipeChartPoint>, AnalysisError> {
    validate_chart_grid(grid)?;
    let case = &grid.case;
    let (taus, betas) = (grid.tau.values(), grid.beta.values());
    let hopf = HopfOptions {
        roots: opts.clone(),
        ..HopfOptions::default()
    };
    Ok((0..taus.len() * betas.len())
        .into_par_iter()
        .map(|k| PipeChartPoint::compute(case, taus[k % taus.len()], betas[k / taus.len()], &hopf))
        .collect())
}

/// One boundary point in the (q, β) plane at fixed τ (Fig 9): the closed form and the Hopf points
/// located from the roots.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QBoundary {
    /// Flow rate q.
    pub q: f64,
    /// `[β_cr(τ; ω₁), β_cr(τ; ω₂)]` of Eq 56.
    pub closed_form: [Option<f64>; 2],
    /// The Hopf points (β, ω, Re dλ/dβ) located from the DDAE's roots on the β grid.
    pub from_roots: Vec<(f64, f64, f64)>,
    /// The unstable-root count in each β interval between consecutive Hopf points (the circled
    /// numbers of Fig 9): `(β_probe, count)` at the geometric mid-point of each interval, from the
    /// grid's start to its end.
    pub region_counts: Vec<(f64, Option<usize>)>,
}

/// The Fig 9 boundaries in (q, β) at the point's delay τ (and ζ, φ, δ), from the closed form and
/// from the roots; q and β run over `q` and `beta_grid` (the point's q and β are not used).
pub fn pipe_q_boundaries(
    point: &PipePoint,
    q: &Axis,
    beta_grid: &[f64],
    opts: &HopfOptions,
) -> Result<Vec<QBoundary>, AnalysisError> {
    let tau = point.tau();
    q.values()
        .par_iter()
        .map(|&qq| {
            let case = PipeCase {
                q: qq,
                ..PipeCase::of(point)
            };
            let family = |b: f64| {
                case.linear_system(b, tau, None)
                    .map_err(|e| family_error(b, e))
            };
            let pts = hopf_points(&family, beta_grid, opts)?;
            let mut edges = vec![beta_grid[0]];
            edges.extend(pts.iter().map(|h| h.parameter));
            edges.push(beta_grid[beta_grid.len() - 1]);
            let region_counts = edges
                .windows(2)
                .map(|e| {
                    let b = (e[0] * e[1]).sqrt();
                    Ok((b, pipe_spectrum(&case, b, tau, None, opts)?.unstable_count))
                })
                .collect::<Result<Vec<_>, AnalysisError>>()?;
            Ok(QBoundary {
                q: qq,
                closed_form: closed_form_boundaries(&case, tau)?,
                from_roots: pts
                    .iter()
                    .map(|h| (h.parameter, h.omega, h.crossing_speed))
                    .collect(),
                region_counts,
            })
        })
        .collect()
}

/// A delay at which a root pair of the linearised DDAE (Eqs 34–37) crosses the imaginary axis
/// at fixed β: `β_cr(τ; ω_i) = β` (Eq 56) at a frequency ω_i of Eq 39.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CriticalDelay {
    /// The delay τ.
    pub tau: f64,
    /// The crossing frequency ω_i (Eq 39).
    pub omega: f64,
    /// Which frequency: 1 for ω₁ (the smaller), 2 for ω₂.
    pub branch: usize,
}

/// The delays τ ∈ (0, τ_max] at which the equilibrium of the DDAE changes stability at fixed β,
/// in closed form. With `θ = ωτ`, `β·den(θ) − ω·num(θ) = 0` for the numerator and denominator
/// of Eq 56 reads `a sin θ + b cos θ + k = 0` with
///
/// ```text
/// a = 2ζωcβ − ω((1 − φc)(ω² − 1) + φs),
/// b = β(s − c(ω² − 1)) − 2ζω²(1 − φc),
/// k = β(s − c(ω² − 1)) − 2ζω²(1 + φc),
/// ```
///
/// (`s = √y3*`, `c = y1*/(2√y3*)`), so `θ = α ± arccos(−k/R) + 2πn`, `R = √(a² + b²)`,
/// `α = atan2(a, b)`, for ω = ω₁ and ω₂ of Eq 39 (the only crossing frequencies: they are
/// delay-independent). At each ω one of the two families is a common zero of Eq 56's numerator
/// and denominator, `den = 2ζωc sin θ + (s − c(ω² − 1))(1 + cos θ) = 0`, where the equation holds
/// for every β: a removable point of β_cr, not a crossing (the root counts of the DDAE do not
/// change there — tested); those θ are left out. Sorted by τ.
pub fn critical_delays(
    case: &PipeCase,
    beta: f64,
    tau_max: f64,
) -> Result<Vec<CriticalDelay>, AnalysisError> {
    if !(tau_max > 0.0 && tau_max.is_finite()) {
        return Err(AnalysisError::InvalidOption {
            name: "tau_max".into(),
            value: tau_max,
            requirement: "must be finite and > 0".into(),
        });
    }
    let lin = case.linearisation()?;
    let (phi, s, c, zeta) = (lin.phi, lin.s, lin.c, lin.zeta);
    let mut out = Vec::new();
    for (i, &om) in lin.critical_frequencies()?.iter().enumerate() {
        let w2m1 = om * om - 1.0;
        let a = 2.0 * zeta * om * c * beta - om * ((1.0 - phi * c) * w2m1 + phi * s);
        let b = beta * (s - c * w2m1) - 2.0 * zeta * om * om * (1.0 - phi * c);
        let k = beta * (s - c * w2m1) - 2.0 * zeta * om * om * (1.0 + phi * c);
        let r = a.hypot(b);
        if !(r > 0.0) || k.abs() > r {
            continue;
        }
        let alpha = a.atan2(b);
        let gamma = (-k / r).clamp(-1.0, 1.0).acos();
        let den = |th: f64| 2.0 * zeta * om * c * th.sin() + (s - c * w2m1) * (1.0 + th.cos());
        let den_scale = 2.0 * zeta * om * c.abs() + 2.0 * (s - c * w2m1).abs();
        let theta_max = om * tau_max;
        let two_pi = 2.0 * std::f64::consts::PI;
        for base in [alpha - gamma, alpha + gamma] {
            // the first branch value in θ > 0
            let mut theta = base - two_pi * (base / two_pi).floor();
            if theta == 0.0 {
                theta = two_pi;
            }
            if den(theta).abs() <= 1e-8 * den_scale {
                continue; // the removable point of β_cr
            }
            while theta <= theta_max {
                out.push(CriticalDelay {
                    tau: theta / om,
                    omega: om,
                    branch: i + 1,
                });
                theta += two_pi;
            }
            if gamma == 0.0 {
                break; // a double root: count it once
            }
        }
    }
    out.sort_by(|x, y| x.tau.total_cmp(&y.tau));
    Ok(out)
}

/// An interval of delays between consecutive critical delays, with its unstable-root count.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DelayInterval {
    /// Lower end (0 or a critical delay).
    pub tau_min: f64,
    /// Upper end (a critical delay or the searched τ_max).
    pub tau_max: f64,
    /// The delay at which the roots were counted (the mid-point).
    pub probe: f64,
    /// Unstable roots of the DDAE there ([`pipe_spectrum`]; `None`: an unstable neutral chain).
    pub unstable_count: Option<usize>,
}

impl DelayInterval {
    /// No unstable root.
    pub fn stable(&self) -> bool {
        self.unstable_count == Some(0)
    }
}

/// The linear stability of the DDAE's equilibrium over τ ∈ (0, τ_max] at fixed β.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DelayStability {
    /// The case.
    pub case: PipeCase,
    /// Stiffness β.
    pub beta: f64,
    /// The end of the searched delays.
    pub tau_max: f64,
    /// The critical delays ([`critical_delays`]).
    pub critical: Vec<CriticalDelay>,
    /// The intervals between them, from τ = 0 to τ_max, each with its root count.
    pub intervals: Vec<DelayInterval>,
}

impl DelayStability {
    /// The stable delay ranges `(τ_a, τ_b)`: adjacent stable intervals merged.
    pub fn stable_ranges(&self) -> Vec<(f64, f64)> {
        let mut out: Vec<(f64, f64)> = Vec::new();
        for iv in self.intervals.iter().filter(|iv| iv.stable()) {
            match out.last_mut() {
                Some(last) if last.1 == iv.tau_min => last.1 = iv.tau_max,
                _ => out.push((iv.tau_min, iv.tau_max)),
            }
        }
        out
    }
}

/// The critical delays at β ([`critical_delays`], Eq 56 with Eq 39) and the unstable-root count
/// of the DDAE's computed spectrum ([`pipe_spectrum`]) in each interval between them.
pub fn delay_stability(
    case: &PipeCase,
    beta: f64,
    tau_max: f64,
    opts: &HopfOptions,
) -> Result<DelayStability, AnalysisError> {
    let critical = critical_delays(case, beta, tau_max)?;
    let mut edges = vec![0.0];
    edges.extend(critical.iter().map(|c| c.tau));
    edges.push(tau_max);
    edges.dedup_by(|x, y| (*x - *y).abs() <= 1e-12 * y.abs().max(1.0));
    let intervals = edges
        .par_windows(2)
        .map(|e| {
            let probe = 0.5 * (e[0] + e[1]);
            Ok(DelayInterval {
                tau_min: e[0],
                tau_max: e[1],
                probe,
                unstable_count: pipe_spectrum(case, beta, probe, None, opts)?.unstable_count,
            })
        })
        .collect::<Result<Vec<_>, AnalysisError>>()?;
    Ok(DelayStability {
        case: *case,
        beta,
        tau_max,
        critical,
        intervals,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_root_computation_is_a_point_with_its_error() {
        let case = PipeCase {
            q: 3.0,
            zeta: 0.39,
            phi: 48.2,
            delta: 3.0,
        };
        let opts = HopfOptions {
            roots: RootOptions {
                nodes: 16,
                ..RootOptions::default()
            },
            ..HopfOptions::default()
        };
        let p = PipeChartPoint::compute(&case, 0.5, 1.0, &opts);
        assert_eq!(p.roots, RootCount::Counted { unstable_roots: 0 });
        // a point outside the model's domain (τ not finite): recorded, not returned
        let p = PipeChartPoint::compute(&case, f64::NAN, 1.0, &opts);
        let RootCount::Failed(f) = &p.roots else {
            panic!("{p:?}")
        };
        let expected = pipe_spectrum(&case, 1.0, f64::NAN, None, &opts).unwrap_err();
        assert_eq!(f.kind, expected.kind());
        assert_eq!(f.message, expected.to_string());
        // a failed point survives the checkpoint's JSON round trip
        let text = serde_json::to_string(&p.roots).unwrap();
        assert_eq!(serde_json::from_str::<RootCount>(&text).unwrap(), p.roots);
    }
}
