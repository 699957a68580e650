//! The vessel–valve–pipe system (Section 5): stability charts in (τ, β) (Fig 8) and in (q, β)
//! for growing τ (Fig 9) from the closed form (Eqs 39, 56) and from the computed characteristic
//! roots, and the Hopf points in β with their first Lyapunov coefficients, for the DDAE
//! (Eqs 34–37) and the artificial-stiffness DDE (Eqs 40–43).
//!
//! The root computations are generic ([`prv_continuation::delay_roots`],
//! [`prv_continuation::delay_hopf`]); this module only builds the valve's linearisation families
//! and composes the answers.

use crate::axis::Axis;
use crate::error::AnalysisError;
use prv_continuation::delay_hopf::{
    first_lyapunov, hopf_points, DdaeDerivatives, DdeDerivatives, HopfOptions, HopfPoint,
    LyapunovCoefficient,
};
use prv_continuation::delay_roots::{
    characteristic_roots, DelayError, LinearDelaySystem, Spectrum,
};
use prv_model::closed_form::pipe::PipeLinearisation;
use prv_model::{VesselValvePipe, VesselValvePipeStiff};
use rayon::prelude::*;
use serde::Serialize;

/// The fixed parameters of a pipe case: flow rate q, damping ζ, pipe parameter φ, set pressure δ.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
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
    /// The closed-form linearisation (equilibrium, Eqs 39 and 56).
    pub fn linearisation(&self) -> Result<PipeLinearisation, AnalysisError> {
        Ok(PipeLinearisation::new(
            self.q, self.zeta, self.delta, self.phi,
        )?)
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
        Ok(match stiffness {
            None => {
                VesselValvePipe::parameters(self.zeta, self.delta, beta, self.q, tau, self.phi)?
                    .to_vec()
            }
            Some(s) => VesselValvePipeStiff::parameters(
                self.zeta, self.delta, beta, self.q, tau, self.phi, s,
            )?
            .to_vec(),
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

fn family_error(beta: f64, e: AnalysisError) -> DelayError {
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
) -> Result<Vec<(HopfPoint, LyapunovCoefficient, PipeHopf)>, AnalysisError> {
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

/// A stability chart over (τ, β): `counts[j * tau.len() + i]` is the number of unstable roots at
/// `(tau[i], beta[j])` (`None`: an unstable neutral chain).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PipeChart {
    /// The case.
    pub case: PipeCase,
    /// τ values (x axis).
    pub tau: Vec<f64>,
    /// β values (y axis).
    pub beta: Vec<f64>,
    /// Unstable-root counts, row by row in β.
    pub counts: Vec<Option<usize>>,
    /// The closed-form boundaries at each τ: `[β_cr(τ; ω₁), β_cr(τ; ω₂)]`.
    pub boundaries: Vec<[Option<f64>; 2]>,
    /// The frequencies ω₁, ω₂ of Eq 39.
    pub omegas: [f64; 2],
}

/// The Fig 8 chart: unstable-root counts of the DDAE on the grid and the closed-form boundaries.
pub fn pipe_chart(
    case: &PipeCase,
    tau: &Axis,
    beta: &Axis,
    opts: &HopfOptions,
) -> Result<PipeChart, AnalysisError> {
    let taus = tau.values();
    let betas = beta.values();
    let rows: Result<Vec<Vec<Option<usize>>>, AnalysisError> = betas
        .par_iter()
        .map(|&b| {
            taus.iter()
                .map(|&t| Ok(pipe_spectrum(case, b, t, None, opts)?.unstable_count))
                .collect()
        })
        .collect();
    let boundaries = taus
        .iter()
        .map(|&t| closed_form_boundaries(case, t))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(PipeChart {
        case: *case,
        counts: rows?.concat(),
        tau: taus,
        beta: betas,
        boundaries,
        omegas: case.linearisation()?.critical_frequencies()?,
    })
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

/// The Fig 9 boundaries in (q, β) at delay τ, from the closed form and from the roots.
pub fn pipe_q_boundaries(
    zeta: f64,
    phi: f64,
    delta: f64,
    tau: f64,
    q: &Axis,
    beta_grid: &[f64],
    opts: &HopfOptions,
) -> Result<Vec<QBoundary>, AnalysisError> {
    q.values()
        .par_iter()
        .map(|&qq| {
            let case = PipeCase {
                q: qq,
                zeta,
                phi,
                delta,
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
