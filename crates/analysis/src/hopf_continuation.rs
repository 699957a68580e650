//! Hopf answers for the vessel–valve system by continuation (Section 4 of the paper): the Hopf
//! points along q at
//! fixed (ζ, β) with their type and amplitude coefficient, the Bautin points on a ζ contour, and
//! the Hopf-type map of Fig 4 (the sign of l1 over a (q, β) mesh at ζ = ζ_min(q, β)).
//!
//! Composition only: the numerics are `prv-continuation`'s (equilibrium continuation, Kuznetsov's
//! l1/l2, Hopf-curve continuation); the closed forms of `prv-model` give the starting points.

use crate::progress::{NoProgress, Progress};
use crate::AnalysisError;
use prv_continuation::{
    continue_equilibria, continue_hopf_curve, first_lyapunov, ContinuationError,
    ContinuationSettings, HopfKind,
};
use prv_model::closed_form::vessel_valve::{beta_boundaries, equilibrium, zeta_min};
use prv_model::valve::ValveParameter;
use prv_model::{ValvePoint, VesselValve};
use rayon::prelude::*;
use serde::Serialize;

/// One Hopf point of the valve along q (a record of `prv hopf`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HopfRecord {
    /// Critical flow rate q_cr.
    pub q: f64,
    /// Critical frequency ω (dimensionless).
    pub omega: f64,
    /// First Lyapunov coefficient (Kuznetsov normalisation, ⟨q, q⟩ = 1).
    pub l1: f64,
    /// "subcritical" or "supercritical" (or "degenerate").
    pub kind: String,
    /// κ in r ≈ κ sqrt(|q − q_cr|) (Eq 21 with its square root).
    pub amplitude_coefficient: f64,
}

/// One Bautin point of a ζ contour (a record of `prv bautin`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BautinRecord {
    /// Flow rate q.
    pub q: f64,
    /// Stiffness β.
    pub beta: f64,
    /// Critical frequency ω.
    pub omega: f64,
    /// Second Lyapunov coefficient.
    pub l2: f64,
}

/// The Hopf points of the valve at the point's ζ, δ, β for q in `q_range` = [q_min, q_max] (the
/// point's q is not used), by continuation of the equilibria in q from q_min.
pub fn hopf_points(
    point: &ValvePoint,
    q_range: (f64, f64),
) -> Result<Vec<HopfRecord>, ContinuationError> {
    let (q_min, q_max) = q_range;
    let valve = VesselValve::default();
    let start = point.with(ValveParameter::Q, q_min)?;
    let p = VesselValve::parameters(&start);
    let e = equilibrium(&start)?;
    let settings = ContinuationSettings {
        ds: 0.05,
        ds_max: (q_max - q_min).abs().max(1e-3) / 50.0,
        max_steps: 5000,
        bounds: vec![(q_min, q_max)],
        ..Default::default()
    };
    let branch = continue_equilibria(&valve, &[e.y1, e.y2, e.y3], &p, "q", &settings)?;
    branch
        .hopf_points()
        .map(|h| {
            let a = h.analysis.as_ref().map_err(Clone::clone)?;
            Ok(HopfRecord {
                q: h.point.parameter,
                omega: h.omega,
                l1: a.normal_form.l1,
                kind: a.normal_form.kind.as_str().to_string(),
                amplitude_coefficient: a.amplitude_coefficient,
            })
        })
        .collect()
}

/// A flow rate of the window `q_window` where the contour ζ_min(q, β) = ζ (Eq 20) has its lower
/// boundary in β (a start for the Hopf curve of [`bautin_points`]): the first of 201 geometrically
/// spaced q, q_k = q_a (q_b / q_a)^(k/200). `prv bautin` and the Python `prv.bautin_points` start
/// there.
pub fn contour_start(zeta: f64, delta: f64, q_window: (f64, f64)) -> Result<f64, AnalysisError> {
    let n = 200;
    for k in 0..=n {
        let q = q_window.0 * (q_window.1 / q_window.0).powf(k as f64 / n as f64);
        // β is the boundary's unknown: the point's β is not used
        if beta_boundaries(&ValvePoint::from_vector([zeta, delta, 1.0, q])?)?.is_some() {
            return Ok(q);
        }
    }
    Err(AnalysisError::InvalidRange {
        name: "--q-window".into(),
        reason: format!("the contour ζ_min(q, β) = {zeta} does not cross it"),
    })
}

/// The Bautin points on the contour ζ_min(q, β) = ζ at the point's ζ and δ, by continuing the Hopf
/// curve in (q, β) in both directions from both of its boundaries (lower and upper β) at the
/// point's q (`q_start`; its β is not used) — or, if they are not
/// both in `beta_range` there, at the first of 200 log-spaced q in `q_range` where they are —
/// within
/// q ∈ q_range, β ∈ beta_range. The contour need not be closed, hence the four runs; points found
/// twice are merged.
pub fn bautin_points(
    point: &ValvePoint,
    q_range: (f64, f64),
    beta_range: (f64, f64),
) -> Result<Vec<BautinRecord>, ContinuationError> {
    let (zeta, q_start) = (point.zeta(), point.q());
    let valve = VesselValve::default();
    // seed: q_start if the contour has both boundaries inside beta_range there, else the first of
    // 200 log-spaced q in q_range where it does, else the first where it has one
    let in_beta = |b: f64| (beta_range.0..=beta_range.1).contains(&b);
    let (a, b) = (q_range.0.max(1e-6).ln(), q_range.1.ln());
    let mut candidates = vec![q_start];
    candidates.extend((0..200).map(|k| (a + (b - a) * k as f64 / 199.0).exp()));
    let mut both = None;
    let mut one = None;
    for &q in candidates
        .iter()
        .filter(|q| (q_range.0..=q_range.1).contains(*q))
    {
        if let Some((lo, hi)) = beta_boundaries(&point.with(ValveParameter::Q, q)?)? {
            if in_beta(lo) && in_beta(hi) {
                both = Some((q, (lo, hi)));
                break;
            }
            if one.is_none() && (in_beta(lo) || in_beta(hi)) {
                one = Some((q, (lo, hi)));
            }
        }
    }
    let (q0, (lo, hi)) = both.or(one).ok_or_else(|| {
        ContinuationError::InvalidInput(format!(
            "the ζ = {zeta} contour has no Hopf point in {q_range:?} × {beta_range:?}"
        ))
    })?;
    let seed = point.with(ValveParameter::Q, q0)?;
    let e = equilibrium(&seed)?;
    let mut out: Vec<BautinRecord> = Vec::new();
    for beta in [lo, hi] {
        if !in_beta(beta) {
            continue;
        }
        let p = VesselValve::parameters(&seed.with(ValveParameter::Beta, beta)?);
        for ds in [0.05, -0.05] {
            let settings = ContinuationSettings {
                ds,
                ds_max: 5.0,
                max_steps: 5000,
                bounds: vec![q_range, beta_range],
                ..Default::default()
            };
            let curve =
                continue_hopf_curve(&valve, &[e.y1, e.y2, e.y3], &p, ["q", "beta"], &settings)?;
            for b in curve.bautin_points() {
                let l2 = b.second.as_ref().map_err(Clone::clone)?.l2;
                let (q, beta) = (b.point.params[0], b.point.params[1]);
                if !out
                    .iter()
                    .any(|o| (o.q - q).abs() <= 1e-7 * q && (o.beta - beta).abs() <= 1e-7 * beta)
                {
                    out.push(BautinRecord {
                        q,
                        beta,
                        omega: b.point.omega,
                        l2,
                    });
                }
            }
        }
    }
    out.sort_by(|a, b| a.q.total_cmp(&b.q));
    Ok(out)
}

/// The Hopf-type map of Fig 4 on a (q, β) mesh.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HopfTypeMap {
    /// Mesh in q.
    pub q: Vec<f64>,
    /// Mesh in β.
    pub beta: Vec<f64>,
    /// ζ_min(q, β), row-major `[iβ * q.len() + iq]`.
    pub zeta_min: Vec<f64>,
    /// l1 at the Hopf point (q, β, ζ_min), same layout (NaN where it failed).
    pub l1: Vec<f64>,
    /// ω at the Hopf point, same layout.
    pub omega: Vec<f64>,
}

impl HopfTypeMap {
    /// The type at mesh point (iq, iβ).
    pub fn kind(&self, iq: usize, ib: usize) -> Option<HopfKind> {
        let l1 = self.l1[ib * self.q.len() + iq];
        l1.is_finite().then(|| HopfKind::from_l1(l1, 0.0))
    }
}

/// `(ζ_min, l1, ω)` at the Hopf point (q, β, ζ_min(q, β)) of the valve at the point's q, β and
/// set pressure δ (the point's ζ is replaced by ζ_min).
pub fn hopf_type_at(point: &ValvePoint) -> Result<(f64, f64, f64), ContinuationError> {
    let z = zeta_min(point)?;
    let e = equilibrium(point)?;
    let p = VesselValve::parameters(&point.with(ValveParameter::Zeta, z)?);
    let nf = first_lyapunov(&VesselValve::default(), &[e.y1, e.y2, e.y3], &p)?;
    Ok((z, nf.l1, nf.eig.omega))
}

/// The Hopf-type map over `nq × nβ` points of `[q₀, q₁] × [β₀, β₁]` (uniform), rows in parallel.
pub fn hopf_type_map(
    q_range: (f64, f64),
    beta_range: (f64, f64),
    nq: usize,
    nb: usize,
    delta: f64,
) -> HopfTypeMap {
    hopf_type_map_watched(q_range, beta_range, (nq, nb), delta, &NoProgress)
}

/// [`hopf_type_map`] on `(nq, nβ)` points reporting one unit of `progress` per β row done
/// (announced: nβ).
pub fn hopf_type_map_watched(
    q_range: (f64, f64),
    beta_range: (f64, f64),
    (nq, nb): (usize, usize),
    delta: f64,
    progress: &dyn Progress,
) -> HopfTypeMap {
    let lin = |(a, b): (f64, f64), n: usize, i: usize| {
        if n <= 1 {
            a
        } else {
            a + (b - a) * i as f64 / (n - 1) as f64
        }
    };
    let q: Vec<f64> = (0..nq).map(|i| lin(q_range, nq, i)).collect();
    let beta: Vec<f64> = (0..nb).map(|i| lin(beta_range, nb, i)).collect();
    progress.add_total(nb as u64);
    let rows: Vec<Vec<(f64, f64, f64)>> = beta
        .par_iter()
        .map(|&b| {
            let row = q
                .iter()
                .map(|&qq| {
                    ValvePoint::from_vector([0.0, delta, b, qq])
                        .map_err(ContinuationError::from)
                        .and_then(|point| hopf_type_at(&point))
                        .unwrap_or((f64::NAN, f64::NAN, f64::NAN))
                })
                .collect();
            progress.advance(1);
            row
        })
        .collect();
    let flat: Vec<(f64, f64, f64)> = rows.into_iter().flatten().collect();
    HopfTypeMap {
        q,
        beta,
        zeta_min: flat.iter().map(|t| t.0).collect(),
        l1: flat.iter().map(|t| t.1).collect(),
        omega: flat.iter().map(|t| t.2).collect(),
    }
}

/// One point of the Bautin line (a record of `prv bautin-line`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BautinLineRecord {
    /// Damping ratio ζ (= ζ_min(q, β) on the line).
    pub zeta: f64,
    /// Flow rate q.
    pub q: f64,
    /// Stiffness β.
    pub beta: f64,
    /// Critical frequency ω.
    pub omega: f64,
    /// Second Lyapunov coefficient.
    pub l2: f64,
}

/// The Bautin line in (q, β, ζ) for ζ in [ζ₀, ζ₁]: the GH point of the contour at `zeta_seed`
/// (∈ [ζ₀, ζ₁], found by [`bautin_points`]) continued in three parameters both ways, sorted by ζ.
pub fn bautin_line(
    zeta_range: (f64, f64),
    zeta_seed: f64,
    delta: f64,
    q_range: (f64, f64),
    beta_range: (f64, f64),
) -> Result<Vec<BautinLineRecord>, ContinuationError> {
    let valve = VesselValve::default();
    // the contour of ζ = zeta_seed from q = 5 (the seed's β is not used)
    let seed_point = ValvePoint::from_vector([zeta_seed, delta, 1.0, 5.0])?;
    let seeds = bautin_points(&seed_point, q_range, beta_range)?;
    let mut out: Vec<BautinLineRecord> = Vec::new();
    for s in seeds {
        let at_seed = seed_point
            .with(ValveParameter::Q, s.q)?
            .with(ValveParameter::Beta, s.beta)?;
        let e = equilibrium(&at_seed)?;
        let p = VesselValve::parameters(&at_seed);
        for ds in [0.01, -0.01] {
            let settings = ContinuationSettings {
                ds,
                ds_max: 0.2,
                max_steps: 2000,
                bounds: vec![zeta_range, q_range, beta_range],
                ..Default::default()
            };
            let line = prv_continuation::continue_bautin_curve(
                &valve,
                &[e.y1, e.y2, e.y3],
                &p,
                ["zeta", "q", "beta"],
                &settings,
            )?;
            let skip = usize::from(ds < 0.0); // the seed appears in both directions
            out.extend(line.points.iter().skip(skip).map(|pt| BautinLineRecord {
                zeta: pt.params[0],
                q: pt.params[1],
                beta: pt.params[2],
                omega: pt.omega,
                l2: pt.l2,
            }));
        }
    }
    out.sort_by(|a, b| a.zeta.total_cmp(&b.zeta));
    Ok(out)
}
