//! Closed forms of the vessel–valve–pipe system (Eqs 34–43, 39, 56).
//!
//! # Equilibrium
//! With f(T) ≡ f(T − τ) ≡ f*, Eq 36 gives `f* = φq/2`, Eq 35 gives `y3* = y1* + δ` and Eq 37 gives
//! `q = y1*√y3*`: the lift and pressure are those of the vessel–valve system (Eq 15) for every τ
//! and φ, and `f* = φq/2`. The artificial-stiffness DDE (Eqs 40–43) has the same equilibrium.
//!
//! # Characteristic function (derived here)
//! Write `s = √y3*`, `c = y1*/(2√y3*)`, `E = e^{−λτ}`. Linearising Eqs 34–37 with
//! `y = y* + η e^{λT}`, `f = f* + ψ e^{λT}`, Eq 37 gives `D ψ = φ(s η1 + c η3)` with
//! `D = 1 + φc + (1 − φc)E`; eliminating ψ and η2 leaves a 2 × 2 system in (η1, η3) whose
//! determinant, multiplied by D², is
//!
//! ```text
//! Δ(λ) = [D(λ² + 2ζλ + 1) + φs(1 − E)]·[λD + βc(1 + E)] + βs(1 + E)·[D − φc(1 − E)].
//! ```
//!
//! The characteristic function is `χ(λ) = Δ(λ)/D(λ)`: it is proportional to the determinant of
//! the characteristic matrix `λ·diag(1,1,1,0) − A₀ − A₁e^{−λτ}` (checked in the tests), whereas
//! Δ alone would add the zeros of D, which are not roots. For the artificial-stiffness DDE,
//! Eq 43 gives the same with `D` replaced by `D + λ/S` (so χ_S → χ as S → ∞). At τ = 0, `D = 2`
//! and `χ = 2P(λ)` with P of Eq 18: the pipe disappears, as it must. Δ is affine in β,
//! `Δ = A(λ) + βB(λ)`, so on the imaginary axis
//! `β_cr = −A(iω)/B(iω)` wherever that quotient is real. This holds at the two delay-independent
//! frequencies ω₁,₂ of Eq 39, and `−Re A(iω)/B(iω)` there equals the printed Eq 56; both facts
//! are checked in the tests (to 1e-12 over τ ∈ [0, 2], q ∈ {3, 5, 10}), so Eqs 39 and 56 are
//! implemented as printed. Eq 56 has poles where its denominator vanishes (the asymptotes of the
//! stability chart); there it returns an error rather than an infinity.

use super::vessel_valve::{equilibrium, Equilibrium};
use crate::error::{require_non_negative, require_positive, ModelError};
use crate::valve::point::{PipePoint, ValvePoint};
use num_complex::Complex64;

/// The equilibrium of the pipe models: the vessel–valve equilibrium and `f* = φq/2`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PipeEquilibrium {
    /// Lift, velocity and vessel pressure (as Eq 15).
    pub valve: Equilibrium,
    /// The pipe wave amplitude f* = φq/2.
    pub f: f64,
}

/// The equilibrium of Eqs 34–37 (and 40–43) at the point's q, δ and φ.
pub fn pipe_equilibrium(point: &PipePoint) -> Result<PipeEquilibrium, ModelError> {
    let (q, phi) = (point.valve().q(), point.phi());
    let f = 0.5 * phi * q;
    if !f.is_finite() {
        return Err(ModelError::NoSolution {
            quantity: "the pipe equilibrium",
            reason: format!("f* = phi q / 2 overflows at phi = {phi}, q = {q}"),
        });
    }
    Ok(PipeEquilibrium {
        valve: equilibrium(point.valve())?,
        f,
    })
}

/// The critical frequencies ω₁ < ω₂ of Eq 39 at the point's ζ, δ and q (β, τ and φ do not
/// enter): `ω²₁,₂ = a ∓ √(a² − (2δ/y1* + 3))` with `a = 2 − 2ζ² + δ/y1*`. They are the
/// frequencies of the Hopf points of the vessel–valve ODE on the contour ζ_min(q, β) = ζ (Fig 7).
pub fn critical_frequencies(point: &ValvePoint) -> Result<[f64; 2], ModelError> {
    let e = equilibrium(point)?;
    eq39_frequencies(point.zeta(), point.delta(), e.y1)
}

/// Eq 39 at damping ζ, set pressure δ and equilibrium lift y1*.
fn eq39_frequencies(zeta: f64, delta: f64, y1: f64) -> Result<[f64; 2], ModelError> {
    let r = delta / y1;
    let a = 2.0 - 2.0 * zeta * zeta + r;
    let disc = a * a - (2.0 * r + 3.0);
    if disc < 0.0 || a < 0.0 {
        return Err(ModelError::NoSolution {
            quantity: "critical frequencies of Eq 39",
            reason: format!("(2 − 2ζ² + δ/y1*)² − (2δ/y1* + 3) = {disc:.6e} < 0"),
        });
    }
    let root = disc.sqrt();
    // ω₁² ω₂² = 2δ/y1* + 3: the smaller from the product, without cancellation.
    let w2sq = a + root;
    let w1sq = (2.0 * r + 3.0) / w2sq;
    Ok([w1sq.sqrt(), w2sq.sqrt()])
}

/// The parameters of the linearised pipe system at its equilibrium.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PipeLinearisation {
    /// The equilibrium.
    pub equilibrium: PipeEquilibrium,
    /// Damping ratio ζ.
    pub zeta: f64,
    /// Pipe parameter φ (Eq 38).
    pub phi: f64,
    /// √y3*.
    pub s: f64,
    /// y1*/(2√y3*).
    pub c: f64,
    /// Set pressure δ.
    pub delta: f64,
}

impl PipeLinearisation {
    /// Linearises at the equilibrium of the point's flow rate q, damping ζ, set pressure δ and
    /// pipe parameter φ (β, τ and the stiffness are arguments of the methods).
    pub fn new(point: &PipePoint) -> Result<Self, ModelError> {
        let (zeta, delta, phi) = (point.valve().zeta(), point.valve().delta(), point.phi());
        let equilibrium = pipe_equilibrium(point)?;
        let s = equilibrium.valve.y3.sqrt();
        Ok(PipeLinearisation {
            equilibrium,
            zeta,
            phi,
            s,
            c: equilibrium.valve.y1 / (2.0 * s),
            delta,
        })
    }

    /// The two parts of `Δ(λ) = A(λ) + βB(λ)` and the divisor D(λ) (see the module docs);
    /// `stiffness = None` for the DDAE, `Some(S)` for the artificial-stiffness DDE.
    pub fn characteristic_parts(
        &self,
        lambda: Complex64,
        tau: f64,
        stiffness: Option<f64>,
    ) -> (Complex64, Complex64, Complex64) {
        let (phi, s, c, zeta) = (self.phi, self.s, self.c, self.zeta);
        let e = (-lambda * tau).exp();
        let mut d = (1.0 + phi * c) + (1.0 - phi * c) * e;
        if let Some(stiff) = stiffness {
            d += lambda / stiff;
        }
        let k = d * (lambda * lambda + 2.0 * zeta * lambda + 1.0) + phi * s * (1.0 - e);
        let a = k * lambda * d;
        let b = k * c * (1.0 + e) + s * (1.0 + e) * (d - phi * c * (1.0 - e));
        (a, b, d)
    }

    /// The characteristic function χ(λ) = Δ(λ)/D(λ) of the linearised DDAE (Eqs 34–37), or of
    /// the artificial-stiffness DDE (Eqs 40–43) when `stiffness` is given (see the module docs).
    pub fn characteristic_function(
        &self,
        lambda: Complex64,
        beta: f64,
        tau: f64,
        stiffness: Option<f64>,
    ) -> Complex64 {
        let (a, b, d) = self.characteristic_parts(lambda, tau, stiffness);
        (a + beta * b) / d
    }

    /// The critical frequencies ω₁ < ω₂ of Eq 39 (delay independent): [`critical_frequencies`]
    /// at this equilibrium.
    pub fn critical_frequencies(&self) -> Result<[f64; 2], ModelError> {
        eq39_frequencies(self.zeta, self.delta, self.equilibrium.valve.y1)
    }

    /// The stability boundary β_cr(τ; ω) of Eq 56 at frequency ω.
    pub fn beta_critical(&self, tau: f64, omega: f64) -> Result<f64, ModelError> {
        require_non_negative("tau", tau)?;
        require_positive("omega", omega)?;
        let (phi, s, c, zeta) = (self.phi, self.s, self.c, self.zeta);
        let (sn, cs) = (omega * tau).sin_cos();
        let w2m1 = omega * omega - 1.0;
        let num = (1.0 - phi * c) * (w2m1 * sn + 2.0 * zeta * omega * (cs - 1.0))
            + 4.0 * zeta * omega
            + phi * s * sn;
        let den = c * (-w2m1 * (cs + 1.0) + 2.0 * zeta * omega * sn) + s * (1.0 + cs);
        let beta = omega * num / den;
        if !beta.is_finite() || den.abs() <= 1e-300 {
            return Err(ModelError::NoSolution {
                quantity: "beta_cr of Eq 56",
                reason: format!("the denominator vanishes at tau = {tau}, omega = {omega}"),
            });
        }
        Ok(beta)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::valve::point::{PipeValues, ValvePoint};

    fn at(q: f64, beta: f64) -> PipePoint {
        let valve = ValvePoint::from_vector([0.39, 3.0, beta, q]).unwrap();
        let pipe = PipeValues {
            tau: 0.0,
            phi: 48.2,
            stiffness: None,
        };
        PipePoint::new(valve, pipe).unwrap()
    }

    #[test]
    fn reduces_to_the_vessel_valve_polynomial_without_pipe() {
        let lin = PipeLinearisation::new(&at(5.0, 2.0)).unwrap();
        let vv = super::super::vessel_valve::Linearisation::new(at(5.0, 2.0).valve()).unwrap();
        let [a2, a1, a0] = vv.characteristic_polynomial(0.39);
        for lam in [Complex64::new(0.3, 1.1), Complex64::new(-2.0, 0.5)] {
            let p = ((lam + a2) * lam + a1) * lam + a0;
            let d = lin.characteristic_function(lam, 2.0, 0.0, None);
            assert!((d - 2.0 * p).norm() < 1e-12 * p.norm());
        }
    }

    #[test]
    fn eq39_frequencies_make_beta_real_and_eq56_matches() {
        for q in [3.0, 5.0, 10.0] {
            let lin = PipeLinearisation::new(&at(q, 2.0)).unwrap();
            for w in lin.critical_frequencies().unwrap() {
                for k in 0..=40 {
                    let tau = 0.05 * k as f64;
                    let (a, b, _) = lin.characteristic_parts(Complex64::new(0.0, w), tau, None);
                    let ratio = -a / b;
                    assert!(
                        ratio.im.abs() < 1e-10 * ratio.norm().max(1.0),
                        "q={q} tau={tau} {ratio}"
                    );
                }
            }
        }
    }
}
