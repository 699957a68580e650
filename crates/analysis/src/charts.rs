//! The linear stability charts of the vessel–valve system: the map of ζ_min(q, β) (Fig 3), the
//! stability chart at fixed ζ (Fig 2b) and its boundary curves.

use crate::axis::Axis;
use crate::error::AnalysisError;
use prv_model::closed_form::pipe::PipeLinearisation;
use prv_model::closed_form::vessel_valve::{beta_boundaries, zeta_min};
use prv_model::error::require_positive;
use prv_model::valve::ValveParameter;
use prv_model::{PipePoint, ValvePoint};
use rayon::prelude::*;
use serde::Serialize;

/// Values on a (q, β) grid: `values[j * q.len() + i]` belongs to `(q[i], beta[j])`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Map2D {
    /// Flow-rate values q (x axis).
    pub q: Vec<f64>,
    /// Stiffness values β (y axis).
    pub beta: Vec<f64>,
    /// The mapped quantity, row by row in β.
    pub values: Vec<f64>,
}

impl Map2D {
    /// The value at `(q[i], beta[j])`.
    pub fn at(&self, i: usize, j: usize) -> f64 {
        self.values[j * self.q.len() + i]
    }

    fn compute<F>(q: &Axis, beta: &Axis, f: F) -> Result<Self, AnalysisError>
    where
        F: Fn(f64, f64) -> Result<f64, AnalysisError> + Sync,
    {
        let qs = q.values();
        let bs = beta.values();
        let rows: Result<Vec<Vec<f64>>, AnalysisError> = bs
            .par_iter()
            .map(|&b| qs.iter().map(|&qq| f(qq, b)).collect())
            .collect();
        Ok(Map2D {
            values: rows?.concat(),
            q: qs,
            beta: bs,
        })
    }
}

/// ζ_min(q, β) (Eq 20) over the grid, at set pressure δ: the Fig 3 map.
pub fn zeta_min_map(q: &Axis, beta: &Axis, delta: f64) -> Result<Map2D, AnalysisError> {
    require_positive("q (lower bound)", q.min)?;
    require_positive("beta (lower bound)", beta.min)?;
    // ζ does not enter ζ_min; the corner point checks δ
    let corner = ValvePoint::from_vector([0.0, delta, beta.min, q.min])?;
    // the model's `zeta_min` is an error where Eq 20 leaves the floating-point range
    Map2D::compute(q, beta, |qq, b| {
        let cell = corner
            .with(ValveParameter::Q, qq)?
            .with(ValveParameter::Beta, b)?;
        Ok(zeta_min(&cell)?)
    })
}

/// The stability margin `ζ − ζ_min(q, β)` over the (q, β) grid at the point's ζ and δ (its q and
/// β are those of the grid): positive where the equilibrium is stable (H₂ > 0), negative where it
/// is unstable (Fig 2b).
pub fn stability_map(point: &ValvePoint, q: &Axis, beta: &Axis) -> Result<Map2D, AnalysisError> {
    let zeta = point.zeta();
    let z = zeta_min_map(q, beta, point.delta())?;
    let values: Vec<f64> = z.values.iter().map(|zm| zeta - zm).collect();
    if let Some(v) = values.iter().find(|v| !v.is_finite()) {
        return Err(AnalysisError::InvalidOption {
            name: "zeta".into(),
            value: zeta,
            requirement: format!("zeta - zeta_min = {v} must be finite"),
        });
    }
    Ok(Map2D { values, ..z })
}

/// A point of the stability boundary at fixed ζ: the two critical stiffnesses at flow rate q
/// (see [`beta_boundaries`]), absent past the turning point of the boundary.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BoundaryPoint {
    /// Flow rate q.
    pub q: f64,
    /// Lower critical stiffness β₁ (upper edge of the large-vessel domain S_V∞).
    pub beta_lower: Option<f64>,
    /// Upper critical stiffness β₂ (lower edge of the small-vessel domain S_V0).
    pub beta_upper: Option<f64>,
}

/// The stability boundary ζ_min(q, β) = ζ at the point's ζ and δ, sampled at the q values of `q`
/// (the point's q and β are not used).
pub fn stability_boundary(
    point: &ValvePoint,
    q: &Axis,
) -> Result<Vec<BoundaryPoint>, AnalysisError> {
    require_positive("q (lower bound)", q.min)?;
    q.values()
        .into_iter()
        .map(|qq| {
            let b = beta_boundaries(&point.with(ValveParameter::Q, qq)?)?;
            Ok(BoundaryPoint {
                q: qq,
                beta_lower: b.map(|x| x.0),
                beta_upper: b.map(|x| x.1),
            })
        })
        .collect()
}

/// A point of the pipe system's stability boundaries (Eq 56, Figs 8–9): the critical
/// stiffnesses `β_cr(τ; ω₁)` and `β_cr(τ; ω₂)` at the delay-independent frequencies of Eq 39
/// (absent where Eq 56 has no finite positive value).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PipeBoundaryPoint {
    /// Delay τ.
    pub tau: f64,
    /// β_cr at ω₁.
    pub beta_omega1: Option<f64>,
    /// β_cr at ω₂.
    pub beta_omega2: Option<f64>,
}

/// The boundaries `β_cr(τ; ω₁,₂)` of Eq 56 over the τ values of `tau` at the point's flow rate
/// q, damping ζ, set pressure δ and pipe parameter φ (its β and τ are not used).
pub fn pipe_boundaries(
    point: &PipePoint,
    tau: &Axis,
) -> Result<Vec<PipeBoundaryPoint>, AnalysisError> {
    let lin = PipeLinearisation::new(point)?;
    let [w1, w2] = lin.critical_frequencies()?;
    let pos = |b: Result<f64, prv_model::ModelError>| b.ok().filter(|v| v.is_finite() && *v > 0.0);
    Ok(tau
        .values()
        .into_iter()
        .map(|t| PipeBoundaryPoint {
            tau: t,
            beta_omega1: pos(lin.beta_critical(t, w1)),
            beta_omega2: pos(lin.beta_critical(t, w2)),
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(zeta: f64, beta: f64, q: f64) -> ValvePoint {
        ValvePoint::from_vector([zeta, 3.0, beta, q]).unwrap()
    }
    use prv_model::closed_form::vessel_valve::zeta_min;

    #[test]
    fn maps_agree_with_pointwise_closed_forms() {
        let q = Axis::new("q", 0.5, 20.0, 7, false).unwrap();
        let b = Axis::new("beta", 0.01, 100.0, 5, true).unwrap();
        let m = zeta_min_map(&q, &b, 3.0).unwrap();
        let s = stability_map(&at(0.39, 1.0, 1.0), &q, &b).unwrap();
        for j in 0..5 {
            for i in 0..7 {
                let z = zeta_min(&at(0.39, m.beta[j], m.q[i])).unwrap();
                assert_eq!(m.at(i, j), z);
                assert_eq!(s.at(i, j) > 0.0, z < 0.39);
            }
        }
        let bd = stability_boundary(&at(0.39, 1.0, 1.0), &q).unwrap();
        for p in bd.iter() {
            if let Some(lo) = p.beta_lower {
                assert!((zeta_min(&at(0.39, lo, p.q)).unwrap() - 0.39).abs() < 1e-12);
            }
        }
        assert!(zeta_min_map(&Axis::new("q", -1.0, 1.0, 3, false).unwrap(), &b, 3.0).is_err());
    }

    #[test]
    fn pipe_boundaries_are_imaginary_axis_roots_and_start_at_the_ode_boundary() {
        use num_complex::Complex64;
        let tau = Axis::new("tau", 0.0, 1.0, 11, false).unwrap();
        let pipe = prv_model::valve::point::PipeValues {
            tau: 0.0,
            phi: 48.2,
            stiffness: None,
        };
        let point = PipePoint::new(at(0.39, 1.0, 5.0), pipe).unwrap();
        let lin = PipeLinearisation::new(&point).unwrap();
        let w = lin.critical_frequencies().unwrap();
        let pts = pipe_boundaries(&point, &tau).unwrap();
        for p in &pts {
            for (b, om) in [(p.beta_omega1, w[0]), (p.beta_omega2, w[1])] {
                if let Some(b) = b {
                    // χ(iω) = 0 on the boundary (Eq 56 is the root of the characteristic function)
                    let (a, bb, _) = lin.characteristic_parts(Complex64::new(0.0, om), p.tau, None);
                    let chi = a + b * bb;
                    assert!(chi.norm() < 1e-9 * (a.norm() + b * bb.norm()), "{p:?}");
                }
            }
        }
        // τ → 0: the two boundaries are those of the vessel–valve system at ζ = 0.39 (Fig 4)
        let (lo, hi) = beta_boundaries(&at(0.39, 1.0, 5.0)).unwrap().unwrap();
        let b0 = [pts[0].beta_omega1.unwrap(), pts[0].beta_omega2.unwrap()];
        let (mn, mx) = (b0[0].min(b0[1]), b0[0].max(b0[1]));
        assert!(
            (mn - lo).abs() < 1e-9 * lo && (mx - hi).abs() < 1e-9 * hi,
            "{b0:?} {lo} {hi}"
        );
    }
}
