//! Closed forms of the vessel–valve system, Eqs 15–20.
//!
//! With the abbreviations `s = √y3*` and `b = β y1* / (2√y3*)` the Jacobian (Eq 17) has the
//! characteristic polynomial (Eq 18)
//! `P(λ) = λ³ + (2ζ + b) λ² + (2ζ b + 1) λ + (b + β s)`,
//! whose second Hurwitz determinant is (Eq 19) `H₂ = 4ζ²b + 2ζ(1 + b²) − βs`. `H₂ = 0` is a
//! quadratic in ζ with one positive root, ζ_min (Eq 20). On `H₂ = 0` the polynomial factors as
//! `(λ² + ω²)(λ + a₂)` with `ω² = 2ζb + 1`: the critical frequency, and the third root `−a₂`.
//! All four were re-derived and agree with the paper's printed forms; the code evaluates them in
//! forms free of cancellation.

use crate::error::ModelError;
use crate::valve::point::ValvePoint;
use num_complex::Complex64;

/// An equilibrium `(y1*, y2*, y3*)` of the vessel–valve system (Eq 15).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Equilibrium {
    /// Valve lift y1*.
    pub y1: f64,
    /// Valve velocity y2* (always 0).
    pub y2: f64,
    /// Vessel pressure y3* = y1* + δ.
    pub y3: f64,
}

/// The unique positive root y1* of `y1³ + δ y1² − q² = 0` (Eq 15) at the point's q and δ (ζ and
/// β do not enter).
///
/// `g(y) = y²(y + δ) − q²` is increasing and convex on y > 0, so Newton's method started above the
/// root converges monotonically. The start `min(q/√δ, q^{2/3})` is above the root (each term of
/// `y²(y + δ)` alone reaches q² there) and within a factor of 1.4 of it, so a handful of steps
/// reach machine precision for any q and δ; there is no subtraction of nearly equal terms.
pub fn equilibrium_lift(point: &ValvePoint) -> f64 {
    let (q, delta) = (point.q(), point.delta());
    let mut y = (q / delta.sqrt()).min(q.cbrt() * q.cbrt());
    for _ in 0..100 {
        // g(y)/g'(y) with g = y²(y + δ) − q², g' = y(3y + 2δ); written as a difference of
        // y²(y+δ) and q² evaluated once, scaled by y.
        let g = y * y * (y + delta) - q * q;
        let dg = y * (3.0 * y + 2.0 * delta);
        let step = g / dg;
        let next = y - step;
        if next.is_nan() || next <= 0.0 || next >= y {
            break;
        }
        y = next;
        if step <= 2.0 * f64::EPSILON * y {
            break;
        }
    }
    y
}

/// The equilibrium of Eq 15: `(y1*, 0, y1* + δ)` at the point's q and δ.
pub fn equilibrium(point: &ValvePoint) -> Result<Equilibrium, ModelError> {
    let (q, delta) = (point.q(), point.delta());
    let y1 = equilibrium_lift(point);
    if !((y1 + delta).is_finite() && y1 > 0.0) {
        return Err(ModelError::NoSolution {
            quantity: "the equilibrium",
            reason: format!(
                "y1* = {y1}, y3* = y1* + delta leave the floating-point range at q = {q}, \
                 delta = {delta}"
            ),
        });
    }
    Ok(Equilibrium {
        y1,
        y2: 0.0,
        y3: y1 + delta,
    })
}

/// The parameters of the linearised vessel–valve system, validated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linearisation {
    /// The equilibrium.
    pub equilibrium: Equilibrium,
    /// System stiffness β.
    pub beta: f64,
    /// `b = β y1* / (2√y3*)`, the pressure–flow coupling of Eq 17.
    pub b: f64,
    /// `√y3*`.
    pub s: f64,
}

impl Linearisation {
    /// Linearises at the equilibrium of the point's flow rate q, stiffness β and set pressure δ
    /// (the damping ratio is an argument of the methods).
    pub fn new(point: &ValvePoint) -> Result<Self, ModelError> {
        let beta = point.beta();
        let equilibrium = equilibrium(point)?;
        let s = equilibrium.y3.sqrt();
        Ok(Linearisation {
            equilibrium,
            beta,
            b: beta * equilibrium.y1 / (2.0 * s),
            s,
        })
    }

    /// The Jacobian of Eq 17 at damping ratio ζ (row-major 3 × 3).
    pub fn jacobian(&self, zeta: f64) -> [[f64; 3]; 3] {
        [
            [0.0, 1.0, 0.0],
            [-1.0, -2.0 * zeta, 1.0],
            [-self.beta * self.s, 0.0, -self.b],
        ]
    }

    /// The coefficients `[a₂, a₁, a₀]` of the monic characteristic polynomial of Eq 18.
    pub fn characteristic_polynomial(&self, zeta: f64) -> [f64; 3] {
        [
            2.0 * zeta + self.b,
            2.0 * zeta * self.b + 1.0,
            self.b + self.beta * self.s,
        ]
    }

    /// The second Hurwitz determinant `H₂ = a₂a₁ − a₀` of Eq 19.
    pub fn hurwitz_h2(&self, zeta: f64) -> f64 {
        4.0 * zeta * zeta * self.b + 2.0 * zeta * (1.0 + self.b * self.b) - self.beta * self.s
    }

    /// ζ_min, the positive root of `H₂(ζ) = 0` (Eq 20), in the rationalised form
    /// `ζ_min = β√y3* / ((1 + b²) + √((1 + b²)² + 2β²y1*))`, equal to Eq 20 but without its
    /// cancellation for small β.
    pub fn zeta_min(&self) -> f64 {
        let a = 1.0 + self.b * self.b;
        let c = 2.0 * self.beta * self.beta * self.equilibrium.y1;
        self.beta * self.s / (a + (a * a + c).sqrt())
    }

    /// The critical angular frequency ω (dimensionless) at ζ = ζ_min: `ω² = 2ζ_min b + 1`.
    pub fn critical_frequency(&self) -> f64 {
        (2.0 * self.zeta_min() * self.b + 1.0).sqrt()
    }

    /// The three eigenvalues of the Jacobian (roots of Eq 18): the real root first.
    pub fn eigenvalues(&self, zeta: f64) -> [Complex64; 3] {
        super::cubic::roots(self.characteristic_polynomial(zeta))
    }
}

/// The result of a linear stability analysis of the open-valve equilibrium.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearStability {
    /// The equilibrium analysed.
    pub equilibrium: Equilibrium,
    /// The eigenvalues of the Jacobian (Eq 17), real root first.
    pub eigenvalues: [Complex64; 3],
    /// The second Hurwitz determinant (Eq 19).
    pub h2: f64,
    /// The minimal damping ratio (Eq 20).
    pub zeta_min: f64,
    /// The critical frequency at ζ_min (dimensionless, multiply by ω_n for rad/s).
    pub omega: f64,
    /// Whether the equilibrium is asymptotically stable (H₂ > 0; all coefficients are positive).
    pub stable: bool,
}

/// Linear stability of the vessel–valve equilibrium at the point (ζ, δ, β, q): Eqs 15–20.
pub fn linear_stability(point: &ValvePoint) -> Result<LinearStability, ModelError> {
    let zeta = point.zeta();
    let lin = Linearisation::new(point)?;
    let h2 = lin.hurwitz_h2(zeta);
    let s = LinearStability {
        equilibrium: lin.equilibrium,
        eigenvalues: lin.eigenvalues(zeta),
        h2,
        zeta_min: lin.zeta_min(),
        omega: lin.critical_frequency(),
        stable: h2 > 0.0,
    };
    let finite = [s.h2, s.zeta_min, s.omega]
        .into_iter()
        .chain(s.eigenvalues.iter().flat_map(|l| [l.re, l.im]))
        .all(f64::is_finite);
    if !finite {
        return Err(out_of_range("the linear stability", point));
    }
    Ok(s)
}

fn out_of_range(quantity: &'static str, point: &ValvePoint) -> ModelError {
    let (q, beta, delta) = (point.q(), point.beta(), point.delta());
    ModelError::NoSolution {
        quantity,
        reason: format!(
            "it leaves the floating-point range at q = {q}, beta = {beta}, delta = {delta}"
        ),
    }
}

/// ζ_min(q, β) of Eq 20 at the point's q, β and set pressure δ (the point's ζ is not used: ζ_min
/// is the damping ratio at which the point would be critical).
pub fn zeta_min(point: &ValvePoint) -> Result<f64, ModelError> {
    let z = Linearisation::new(point)?.zeta_min();
    if !z.is_finite() {
        return Err(out_of_range("zeta_min", point));
    }
    Ok(z)
}

/// The stability boundaries in β at the point's q, ζ and δ: the roots of `H₂(β) = 0` (the point's
/// β is not used: β is the unknown).
///
/// With `c = y1*/(2√y3*)` and `s = √y3*`, b = βc and Eq 19 is the quadratic
/// `2ζc² β² + (4ζ²c − s) β + 2ζ = 0`. When it has real positive roots `β₁ ≤ β₂`, the equilibrium
/// is stable for `β < β₁` (the large-vessel domain S_V∞) and for `β > β₂` (the small-vessel domain
/// S_V0) and unstable between; otherwise (ζ = 0, or past the turning point of the boundary) the
/// result is `None` and the equilibrium is stable for all β when ζ > 0, unstable for all β when
/// ζ = 0. The roots are computed without cancellation (`β₁β₂ = 1/c²`). These are the Hopf curves
/// of the (q, β) plane, the contours ζ_min(q, β) = ζ of Fig 3.
pub fn beta_boundaries(point: &ValvePoint) -> Result<Option<(f64, f64)>, ModelError> {
    let (q, zeta, delta) = (point.q(), point.zeta(), point.delta());
    let e = equilibrium(point)?;
    if zeta == 0.0 {
        return Ok(None);
    }
    let s = e.y3.sqrt();
    let c = e.y1 / (2.0 * s);
    let lin = s - 4.0 * zeta * zeta * c;
    if lin <= 0.0 {
        return Ok(None);
    }
    let disc = lin * lin - 16.0 * zeta * zeta * c * c;
    if disc < 0.0 {
        return Ok(None);
    }
    let upper = (lin + disc.sqrt()) / (4.0 * zeta * c * c);
    let lower = 1.0 / (c * c * upper);
    if !(upper.is_finite() && lower.is_finite() && lower > 0.0) {
        return Err(ModelError::NoSolution {
            quantity: "the stability boundaries in beta",
            reason: format!(
                "they lie outside the floating-point range at q = {q}, zeta = {zeta}, \
                 delta = {delta} (got {lower}, {upper})"
            ),
        });
    }
    Ok(Some((lower, upper)))
}

/// The flow rate at which the stability boundary ζ_min(q, β) = ζ turns back in the (q, β) plane
/// (the two roots of [`beta_boundaries`] merge), or `None` when it never turns; at the point's ζ
/// and δ (its q and β are not used).
///
/// The roots merge where `s − 4ζ²c = 4ζc`, i.e. `y3* = 2ζ(1 + ζ) y1*`, so at
/// `y1* = δ / (2ζ(1 + ζ) − 1)` and `q = y1*√(y1* + δ)`. This exists only for
/// `2ζ(1 + ζ) > 1`, i.e. `ζ > (√3 − 1)/2 ≈ 0.366`: for less damping the stable domains S_V∞ and
/// S_V0 are separated for every q (the paper places the turning point of the ζ = 0.2 boundary
/// beyond q = 100; in fact there is none). Above it (q larger) the equilibrium is stable for
/// every β.
pub fn boundary_turning_point(point: &ValvePoint) -> Result<Option<f64>, ModelError> {
    let (zeta, delta) = (point.zeta(), point.delta());
    let k = 2.0 * zeta * (1.0 + zeta) - 1.0;
    if k <= 0.0 {
        return Ok(None);
    }
    let y1 = delta / k;
    let q = y1 * (y1 + delta).sqrt();
    if !q.is_finite() {
        return Err(ModelError::NoSolution {
            quantity: "the turning point of the stability boundary",
            reason: format!("q = {q} at zeta = {zeta}, delta = {delta}"),
        });
    }
    Ok(Some(q))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(zeta: f64, delta: f64, beta: f64, q: f64) -> ValvePoint {
        ValvePoint::from_vector([zeta, delta, beta, q]).unwrap()
    }

    #[test]
    fn equilibrium_is_accurate_at_extreme_flow_rates() {
        for &q in &[1e-6, 1e-3, 1.0, 5.0, 1e3, 1e6] {
            for &d in &[0.1, 3.0, 100.0] {
                let y = equilibrium_lift(&at(0.39, d, 1.0, q));
                let r = (y * y * (y + d) - q * q) / (q * q);
                assert!(r.abs() < 1e-14, "q={q} d={d} y={y} r={r}");
            }
        }
    }

    #[test]
    fn eq20_printed_form_agrees_with_rationalised_form() {
        for &(q, beta) in &[(5.0, 0.41), (1.0, 12.0), (20.0, 3.0)] {
            let lin = Linearisation::new(&at(0.39, 3.0, beta, q)).unwrap();
            let (y1, y3) = (lin.equilibrium.y1, lin.equilibrium.y3);
            let t = 2.0 + beta * beta * y1 * y1 / (2.0 * y3);
            let printed =
                y3.sqrt() / (4.0 * beta * y1) * (-t + (t * t + 8.0 * beta * beta * y1).sqrt());
            assert!((printed - lin.zeta_min()).abs() < 1e-12 * printed);
            assert!(lin.hurwitz_h2(lin.zeta_min()).abs() < 1e-12);
        }
    }

    #[test]
    fn beta_boundaries_lie_on_the_zeta_contour() {
        for &(q, zeta) in &[(5.0, 0.39), (1.0, 0.2), (2.0, 0.6), (5.0, 0.05)] {
            let (lo, hi) = beta_boundaries(&at(zeta, 3.0, 1.0, q)).unwrap().unwrap();
            assert!(lo < hi);
            for beta in [lo, hi] {
                let z = zeta_min(&at(zeta, 3.0, beta, q)).unwrap();
                assert!((z - zeta).abs() < 1e-12, "q={q} beta={beta} z={z}");
            }
        }
        assert_eq!(beta_boundaries(&at(0.0, 3.0, 1.0, 5.0)).unwrap(), None);
        // past the turning point of the ζ = 0.6 boundary: stable for every β
        assert_eq!(beta_boundaries(&at(0.6, 3.0, 1.0, 50.0)).unwrap(), None);
    }

    #[test]
    fn invalid_input_is_a_typed_error() {
        let point = |v: [f64; 4]| ValvePoint::from_vector(v);
        assert!(
            matches!(point([0.39, 3.0, 1.0, -1.0]), Err(ModelError::InvalidParameter { ref name, .. }) if name == "q")
        );
        assert!(point([0.39, 3.0, 1.0, f64::NAN]).is_err());
        assert!(point([-0.1, 3.0, 1.0, 1.0]).is_err());
        assert!(point([0.39, 3.0, 0.0, 1.0]).is_err());
    }
}
