//! Hopf points of the vessel–valve equilibrium in the flow rate q at fixed ζ, β from the closed
//! form (Eqs 19–20), and the local cycle amplitude they predict with a Lyapunov coefficient
//! (Eq 21). The Hopf points with their normal forms by continuation are in
//! [`crate::hopf_continuation`].

use crate::error::AnalysisError;
use prv_model::closed_form::vessel_valve::Linearisation;
use prv_model::valve::ValveParameter;
use prv_model::ValvePoint;
use serde::Serialize;

/// A Hopf point of the equilibrium on the q axis: `ζ_min(q_cr, β) = ζ` (Eqs 19–20).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ClosedFormHopfPoint {
    /// Critical flow rate q_cr.
    pub q: f64,
    /// Critical angular frequency ω (dimensionless).
    pub omega: f64,
    /// `d Re λ / dq` of the critical pair at q_cr (central difference of the closed-form
    /// eigenvalues), the numerator of Eq 21.
    pub re_lambda_prime: f64,
    /// Whether the equilibrium is stable just below q_cr (and unstable above).
    pub stable_below: bool,
}

/// `ζ − ζ_min(q, β)` at the point moved to `q`.
fn margin(point: &ValvePoint, q: f64) -> Result<f64, AnalysisError> {
    let at_q = point.with(ValveParameter::Q, q)?;
    Ok(at_q.zeta() - Linearisation::new(&at_q)?.zeta_min())
}

/// The real part of the critical pair at the point moved to `q`.
fn critical_re(point: &ValvePoint, q: f64) -> Result<f64, AnalysisError> {
    let at_q = point.with(ValveParameter::Q, q)?;
    let ev = Linearisation::new(&at_q)?.eigenvalues(at_q.zeta());
    // the complex pair: the eigenvalues with the largest imaginary part
    let pair = ev
        .iter()
        .max_by(|a, b| a.im.abs().total_cmp(&b.im.abs()))
        .copied()
        .ok_or_else(|| AnalysisError::NoRoot {
            what: "critical eigenvalue".into(),
            reason: "no eigenvalues".into(),
        })?;
    Ok(pair.re)
}

/// The Hopf points in `q_range` = `[q_lo, q_hi]` at the point's β, ζ and δ (its q is not used):
/// sign changes of `ζ − ζ_min(q, β)` on a logarithmic scan of 4000 points, each refined by
/// bisection to 1e-14 relative.
pub fn hopf_points_in_q(
    point: &ValvePoint,
    q_range: (f64, f64),
) -> Result<Vec<ClosedFormHopfPoint>, AnalysisError> {
    let (q_lo, q_hi) = q_range;
    let (zeta, delta, beta) = (point.zeta(), point.delta(), point.beta());
    if !(q_lo > 0.0 && q_hi > q_lo && q_hi.is_finite()) {
        return Err(AnalysisError::InvalidRange {
            name: "q".into(),
            reason: format!("need 0 < q_lo < q_hi, got {q_lo}:{q_hi}"),
        });
    }
    let n = 4000;
    let grid: Vec<f64> = (0..=n)
        .map(|i| (q_lo.ln() + (q_hi.ln() - q_lo.ln()) * i as f64 / n as f64).exp())
        .collect();
    let mut out = Vec::new();
    let mut m_prev = margin(point, grid[0])?;
    for w in grid.windows(2) {
        let m = margin(point, w[1])?;
        if (m_prev > 0.0) != (m > 0.0) {
            let (mut a, mut b) = (w[0], w[1]);
            let ma = m_prev;
            for _ in 0..200 {
                let c = 0.5 * (a + b);
                if (b - a) <= 1e-14 * c {
                    break;
                }
                let mc = margin(point, c)?;
                if (mc > 0.0) == (ma > 0.0) {
                    a = c;
                } else {
                    b = c;
                }
            }
            let q = 0.5 * (a + b);
            let h = 1e-5 * q;
            let dre = (critical_re(point, q + h)? - critical_re(point, q - h)?) / (2.0 * h);
            let omega =
                Linearisation::new(&point.with(ValveParameter::Q, q)?)?.critical_frequency();
            if !(q.is_finite() && omega.is_finite() && dre.is_finite()) {
                return Err(AnalysisError::NoRoot {
                    what: format!("the Hopf point near q = {q}"),
                    reason: format!(
                        "omega = {omega}, d Re lambda / dq = {dre} leave the floating-point \
                         range at beta = {beta}, zeta = {zeta}, delta = {delta}"
                    ),
                });
            }
            out.push(ClosedFormHopfPoint {
                q,
                omega,
                re_lambda_prime: dre,
                stable_below: ma > 0.0,
            });
        }
        m_prev = m;
    }
    Ok(out)
}

/// The local prediction of Eq 21, `r(q) = √(−Re λ'(q_cr) (q − q_cr) / Δ)`, from a Hopf point and
/// the Poincaré–Lyapunov coefficient Δ of the normal form (supplied by continuation engine I).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HopfPrediction {
    /// The Hopf point.
    pub hopf: ClosedFormHopfPoint,
    /// Δ (> 0 subcritical, < 0 supercritical).
    pub lyapunov: f64,
}

impl HopfPrediction {
    /// The radius at q, where the cycle exists (`None` on the other side).
    pub fn radius(&self, q: f64) -> Option<f64> {
        let v = -self.hopf.re_lambda_prime * (q - self.hopf.q) / self.lyapunov;
        (v.is_finite() && v >= 0.0).then(|| v.sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use prv_model::closed_form::vessel_valve::{beta_boundaries, zeta_min};

    fn at(beta: f64, q: f64) -> ValvePoint {
        ValvePoint::from_vector([0.39, 3.0, beta, q]).unwrap()
    }

    #[test]
    fn hopf_points_lie_on_the_closed_form_boundary() {
        // β = 0.40785 is the lower boundary β₁(q = 5) at ζ = 0.39 (Fig 5): the Hopf point is q ≈ 5
        let (b1, _) = beta_boundaries(&at(1.0, 5.0)).unwrap().unwrap();
        assert!((b1 - 0.40785).abs() < 1e-4, "{b1}");
        let h = hopf_points_in_q(&at(b1, 1.0), (0.05, 30.0)).unwrap();
        assert_eq!(h.len(), 1, "{h:?}");
        assert!((h[0].q - 5.0).abs() < 1e-10, "{h:?}");
        assert!(h[0].stable_below && h[0].re_lambda_prime > 0.0);
        for beta in [6.0, 12.0] {
            let h = hopf_points_in_q(&at(beta, 1.0), (0.05, 30.0)).unwrap();
            assert!(!h.is_empty());
            for p in &h {
                assert!((zeta_min(&at(beta, p.q)).unwrap() - 0.39).abs() < 1e-12);
                // the critical pair crosses the imaginary axis there
                let lo = critical_re(&at(beta, 1.0), p.q * (1.0 - 1e-4)).unwrap();
                let hi = critical_re(&at(beta, 1.0), p.q * (1.0 + 1e-4)).unwrap();
                assert!(lo * hi < 0.0 && (hi - lo) * p.re_lambda_prime > 0.0);
                assert_eq!(p.stable_below, lo < 0.0);
            }
        }
        let pred = HopfPrediction {
            hopf: h[0],
            lyapunov: -1.0,
        };
        assert_eq!(pred.radius(4.0), None);
        assert!(pred.radius(5.5).unwrap() > 0.0);
    }
}
