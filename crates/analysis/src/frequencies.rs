//! The critical vibration frequencies against the flow rate (Fig 7): ω₁ < ω₂ of Eq 39, which do
//! not depend on the pipe (τ, φ) nor on β, and the frequencies of the Hopf points of the
//! vessel–valve ODE (Eqs 11–13) on the contour ζ_min(q, β) = ζ, each checked against the other.
//!
//! At flow rate q the contour has two points, the lower and upper stability boundaries
//! β₁(q) ≤ β₂(q) of Eq 19 ([`beta_boundaries`]). At each, the Hopf point of the ODE is located in
//! q at that fixed β from the closed-form scan [`hopf_points_in_q`] (which finds q_cr = q again
//! and the frequency `ω² = 2ζ_min b + 1` of the cubic Eq 18); the paper's Fig 7 plots these as
//! dots on the curves of Eq 39. The lower boundary carries ω₁, the upper ω₂.

use crate::axis::Axis;
use crate::error::AnalysisError;
use crate::hopf_closed_form::hopf_points_in_q;
use prv_model::closed_form::pipe::critical_frequencies as eq39;
use prv_model::closed_form::vessel_valve::beta_boundaries;
use prv_model::valve::ValveParameter;
use prv_model::ValvePoint;
use serde::Serialize;

/// The relative half-width of the q window in which the Hopf point of a contour point is located.
const HOPF_WINDOW: f64 = 1e-3;

/// A Hopf point of the vessel–valve ODE on the contour ζ_min(q, β) = ζ.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ContourHopfPoint {
    /// The boundary stiffness β at which the Hopf point lies (Eq 19 solved for β).
    pub beta: f64,
    /// The Hopf point's flow rate, located in q at that β (equal to the row's q).
    pub q_hopf: f64,
    /// Its angular frequency ω (dimensionless), from the characteristic polynomial (Eq 18).
    pub omega: f64,
    /// |ω − ω_i| with ω_i of Eq 39 (i = 1 on the lower boundary, 2 on the upper); `None` where
    /// Eq 39 has no real root.
    pub difference: Option<f64>,
}

/// The frequencies at one flow rate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FrequencyRow {
    /// Flow rate q.
    pub q: f64,
    /// ω₁ of Eq 39 (`None` where Eq 39 has no real root: past the contour's turning point).
    pub omega_1: Option<f64>,
    /// ω₂ of Eq 39.
    pub omega_2: Option<f64>,
    /// The Hopf point on the lower boundary β₁(q) (frequency ω₁).
    pub hopf_lower: Option<ContourHopfPoint>,
    /// The Hopf point on the upper boundary β₂(q) (frequency ω₂).
    pub hopf_upper: Option<ContourHopfPoint>,
}

impl FrequencyRow {
    /// The larger of the two Hopf points' differences from Eq 39 (`None` without Hopf points).
    pub fn max_difference(&self) -> Option<f64> {
        [self.hopf_lower, self.hopf_upper]
            .into_iter()
            .flatten()
            .filter_map(|h| h.difference)
            .reduce(f64::max)
    }
}

/// The Hopf point of the ODE at the fixed stiffness `beta` nearest to `q` (within
/// ±[`HOPF_WINDOW`] relative), compared with `omega_eq39`.
fn contour_hopf(
    point: &ValvePoint,
    q: f64,
    beta: f64,
    omega_eq39: Option<f64>,
) -> Result<Option<ContourHopfPoint>, AnalysisError> {
    let at_beta = point.with(ValveParameter::Beta, beta)?;
    let found = hopf_points_in_q(&at_beta, (q * (1.0 - HOPF_WINDOW), q * (1.0 + HOPF_WINDOW)))?;
    let nearest = found
        .into_iter()
        .min_by(|a, b| (a.q - q).abs().total_cmp(&(b.q - q).abs()));
    Ok(nearest.map(|h| ContourHopfPoint {
        beta,
        q_hopf: h.q,
        omega: h.omega,
        difference: omega_eq39.map(|w| (h.omega - w).abs()),
    }))
}

/// One row: Eq 39 at q and the Hopf points on both boundaries of the contour at the point's ζ.
fn frequency_row(point: &ValvePoint, q: f64) -> Result<FrequencyRow, AnalysisError> {
    let at_q = point.with(ValveParameter::Q, q)?;
    let omegas = eq39(&at_q).ok();
    let (w1, w2) = (omegas.map(|w| w[0]), omegas.map(|w| w[1]));
    let (hopf_lower, hopf_upper) = match beta_boundaries(&at_q)? {
        Some((lower, upper)) => (
            contour_hopf(point, q, lower, w1)?,
            contour_hopf(point, q, upper, w2)?,
        ),
        None => (None, None),
    };
    Ok(FrequencyRow {
        q,
        omega_1: w1,
        omega_2: w2,
        hopf_lower,
        hopf_upper,
    })
}

/// The critical frequencies of Eq 39 and of the ODE's Hopf points on the contour
/// ζ_min(q, β) = ζ for every q of the axis, at the point's ζ and δ (its q and β are not used).
pub fn critical_frequencies(
    point: &ValvePoint,
    q: &Axis,
) -> Result<Vec<FrequencyRow>, AnalysisError> {
    q.values()
        .into_iter()
        .map(|qq| frequency_row(point, qq))
        .collect()
}
