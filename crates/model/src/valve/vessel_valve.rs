//! The vessel–valve model: Eqs 11–13, impacts by Eqs 22–24, the seated mode.

use super::flow::{signed_sqrt, signed_sqrt_d1, signed_sqrt_d2, signed_sqrt_d3};
use super::point::ValvePoint;
use super::seat::{SeatContact, FREE_EVENTS, SEATED_EVENTS};
use super::{FREE, MODE_NAMES, SEATED};
use crate::error::ModelError;
use crate::system::hybrid::{EventSpec, Hybrid, HybridVectorField};
use crate::system::{Parameterised, VectorField};

/// The vessel–valve system, state `(y1, y2, y3)` = (lift, velocity, vessel pressure):
///
/// ```text
/// y1' = y2                                   (11)
/// y2' = −2ζ y2 − (y1 + δ) + y3               (12)
/// y3' = β (q − y1 s(y3))                     (13)
/// ```
///
/// with the parameter vector `p = [ζ, δ, β, q]` ([`VesselValve::ZETA`] …) and `s` the signed
/// root of [`super::signed_sqrt`] (backflow for a negative pressure, which for q ≥ 0 the vessel
/// never reaches: at y3 = 0, y3' = βq ≥ 0). As a smooth [`VectorField`] it ignores the seat (the
/// continuation of smooth cycles does so); as a [`Hybrid`] system it has the free and seated
/// modes of [`super`]. Derivatives are analytic.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VesselValve {
    /// The seat contact law.
    pub seat: SeatContact,
}

/// Parameter names of [`VesselValve`].
const NAMES: [&str; 4] = ["zeta", "delta", "beta", "q"];

impl VesselValve {
    /// Index of ζ in the parameter vector.
    pub const ZETA: usize = 0;
    /// Index of δ.
    pub const DELTA: usize = 1;
    /// Index of β.
    pub const BETA: usize = 2;
    /// Index of q.
    pub const Q: usize = 3;

    /// A vessel–valve model with the given seat law.
    pub fn new(seat: SeatContact) -> Result<Self, ModelError> {
        seat.validate()?;
        Ok(VesselValve { seat })
    }

    /// The parameter vector `[ζ, δ, β, q]` of a (validated) valve point.
    pub fn parameters(point: &ValvePoint) -> [f64; 4] {
        point.to_vector()
    }

    /// The emergency-opening initial state `(0, 0, δ)`: closed valve, vessel at the set pressure.
    pub fn emergency_opening(delta: f64) -> [f64; 3] {
        [0.0, 0.0, delta]
    }

    /// The event of `mode` as a level crossing `(i, c)` of `x_i − c`: free flight ends at the
    /// impact `y1 = 0`, the seated phase at the re-opening `y3 = δ` (Eqs 22–24).
    #[inline(always)]
    fn level_crossing(mode: usize, p: &[f64]) -> (usize, f64) {
        if mode == SEATED {
            (2, p[Self::DELTA])
        } else {
            (0, 0.0)
        }
    }
}

impl Parameterised for VesselValve {
    fn parameter_names(&self) -> &[&'static str] {
        &NAMES
    }
}

impl VectorField for VesselValve {
    fn dim(&self) -> usize {
        3
    }

    #[inline]
    fn rhs(&self, x: &[f64], p: &[f64], dx: &mut [f64]) {
        let (zeta, delta, beta, q) = (p[0], p[1], p[2], p[3]);
        dx[0] = x[1];
        dx[1] = -2.0 * zeta * x[1] - (x[0] + delta) + x[2];
        dx[2] = beta * (q - x[0] * signed_sqrt(x[2]));
    }

    fn jacobian(&self, x: &[f64], p: &[f64], jac: &mut [f64]) {
        let (zeta, beta) = (p[0], p[2]);
        jac[..9].copy_from_slice(&[
            0.0,
            1.0,
            0.0,
            -1.0,
            -2.0 * zeta,
            1.0,
            -beta * signed_sqrt(x[2]),
            0.0,
            -beta * x[0] * signed_sqrt_d1(x[2]),
        ]);
    }

    fn param_jacobian(&self, x: &[f64], p: &[f64], jac: &mut [f64]) {
        let (beta, q) = (p[2], p[3]);
        // columns: ζ, δ, β, q
        jac[..12].copy_from_slice(&[
            0.0,
            0.0,
            0.0,
            0.0,
            -2.0 * x[1],
            -1.0,
            0.0,
            0.0,
            0.0,
            0.0,
            q - x[0] * signed_sqrt(x[2]),
            beta,
        ]);
    }

    fn second_derivative(&self, x: &[f64], p: &[f64], u: &[f64], v: &[f64], out: &mut [f64]) {
        let beta = p[2];
        out[0] = 0.0;
        out[1] = 0.0;
        out[2] = -beta
            * (signed_sqrt_d1(x[2]) * (u[0] * v[2] + u[2] * v[0])
                + x[0] * signed_sqrt_d2(x[2]) * u[2] * v[2]);
    }

    fn third_derivative(
        &self,
        x: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
        w: &[f64],
        out: &mut [f64],
    ) {
        let beta = p[2];
        out[0] = 0.0;
        out[1] = 0.0;
        out[2] = -beta
            * (signed_sqrt_d2(x[2])
                * (u[0] * v[2] * w[2] + u[2] * v[0] * w[2] + u[2] * v[2] * w[0])
                + x[0] * signed_sqrt_d3(x[2]) * u[2] * v[2] * w[2]);
    }
}

impl Hybrid for VesselValve {
    fn modes(&self) -> &[&'static str] {
        &MODE_NAMES
    }

    fn initial_mode(&self, x: &[f64], _xd: &[f64], p: &[f64]) -> usize {
        SeatContact::mode_of(x, x[2] - p[1], p[2] * p[3])
    }

    fn events(&self, mode: usize) -> &[EventSpec] {
        if mode == SEATED {
            &SEATED_EVENTS
        } else {
            &FREE_EVENTS
        }
    }

    /// `x_i − c` of the mode's level crossing: one definition for the value and the
    /// component, so the integrator's bound on the component is a bound on this value.
    fn event_value(&self, mode: usize, _event: usize, x: &[f64], _xd: &[f64], p: &[f64]) -> f64 {
        let (i, c) = Self::level_crossing(mode, p);
        x[i] - c
    }

    fn event_component(&self, mode: usize, _event: usize, p: &[f64]) -> Option<(usize, f64)> {
        Some(Self::level_crossing(mode, p))
    }

    fn reset(&self, mode: usize, _event: usize, x: &mut [f64], _xd: &[f64], p: &[f64]) -> usize {
        if mode == SEATED {
            FREE
        } else {
            self.seat.impact(x, x[2] - p[1])
        }
    }

    /// The identity at re-opening; at an impact `diag(0, −e, 1)`, or `diag(0, 0, 1)` when the
    /// impact sticks (`y2⁺ = 0` whatever `y2⁻`).
    fn reset_jacobian(
        &self,
        mode: usize,
        _event: usize,
        x: &[f64],
        _xd: &[f64],
        p: &[f64],
        jac: &mut [f64],
    ) {
        jac[..9].copy_from_slice(&[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
        if mode == FREE {
            let mut y = [x[0], x[1], x[2]];
            let sticks = self.seat.impact(&mut y, x[2] - p[1]) == SEATED;
            jac[0] = 0.0;
            jac[4] = if sticks { 0.0 } else { -self.seat.restitution };
        }
    }

    fn accumulation(
        &self,
        mode: usize,
        _event: usize,
        x: &mut [f64],
        _xd: &[f64],
        p: &[f64],
    ) -> Option<usize> {
        (mode == FREE).then(|| SeatContact::accumulate(x, x[2] - p[1]))
    }
}

impl HybridVectorField for VesselValve {
    fn dim(&self) -> usize {
        3
    }

    // inlined into the integrator's stage kernels, where the slice lengths are known
    #[inline(always)]
    fn mode_rhs(&self, mode: usize, x: &[f64], p: &[f64], dx: &mut [f64]) {
        if mode == SEATED {
            dx[0] = 0.0;
            dx[1] = 0.0;
            dx[2] = p[2] * p[3];
        } else {
            self.rhs(x, p, dx);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::finite_difference;

    const P: [f64; 4] = [0.39, 3.0, 12.0, 5.0];
    const X: [f64; 3] = [1.7, -0.4, 4.2];

    #[test]
    fn analytic_derivatives_match_finite_differences() {
        let m = VesselValve::default();
        let mut ja = [0.0; 9];
        let mut jf = [0.0; 9];
        m.jacobian(&X, &P, &mut ja);
        finite_difference::jacobian(|y, o| m.rhs(y, &P, o), &X, &mut jf);
        for (a, b) in ja.iter().zip(jf) {
            assert!((a - b).abs() < 1e-8);
        }
        let mut pa = [0.0; 12];
        let mut pf = [0.0; 12];
        m.param_jacobian(&X, &P, &mut pa);
        finite_difference::jacobian(|q, o| m.rhs(&X, q, o), &P, &mut pf);
        for (a, b) in pa.iter().zip(pf) {
            assert!((a - b).abs() < 1e-8);
        }
        let (u, v, w) = ([0.3, -1.0, 0.8], [1.1, 0.2, -0.5], [-0.7, 0.4, 0.9]);
        let (mut ba, mut bf, mut ca, mut cf) = ([0.0; 3], [0.0; 3], [0.0; 3], [0.0; 3]);
        m.second_derivative(&X, &P, &u, &v, &mut ba);
        finite_difference::second_derivative(|y, o| m.rhs(y, &P, o), &X, &u, &v, &mut bf);
        m.third_derivative(&X, &P, &u, &v, &w, &mut ca);
        finite_difference::third_derivative(|y, o| m.rhs(y, &P, o), &X, &u, &v, &w, &mut cf);
        for k in 0..3 {
            assert!((ba[k] - bf[k]).abs() < 1e-6, "{ba:?} {bf:?}");
            assert!((ca[k] - cf[k]).abs() < 1e-5, "{ca:?} {cf:?}");
        }
    }

    #[test]
    fn impact_law_and_seated_mode() {
        let m = VesselValve::default();
        let p = [0.39, 3.0, 3.0, 5.0];
        let mut x = [0.0, -2.0, 3.5];
        assert_eq!(m.reset(FREE, 0, &mut x, &[], &p), FREE);
        assert_eq!(x, [0.0, 1.8, 3.5]);
        // accumulation below the set pressure: the disc rests on the seat
        let mut y = [1e-17, -1e-12, 2.0];
        assert_eq!(m.accumulation(FREE, 0, &mut y, &[], &p), Some(SEATED));
        assert_eq!(y, [0.0, 0.0, 2.0]);
        let mut dx = [0.0; 3];
        m.mode_rhs(SEATED, &y, &p, &mut dx);
        assert_eq!(dx, [0.0, 0.0, 15.0]);
        // re-opening when y3 reaches δ
        assert_eq!(m.event_value(SEATED, 0, &[0.0, 0.0, 3.0], &[], &p), 0.0);
        assert_eq!(m.reset(SEATED, 0, &mut y, &[], &p), FREE);
        // emergency opening starts in free flight (pressure at the set point and rising)
        assert_eq!(
            m.initial_mode(&VesselValve::emergency_opening(3.0), &[], &p),
            FREE
        );
        assert_eq!(m.initial_mode(&[0.0, 0.0, 1.0], &[], &p), SEATED);
    }

    #[test]
    fn negative_pressure_gives_backflow_not_nan() {
        let m = VesselValve::default();
        let mut dx = [0.0; 3];
        m.rhs(&[1.0, 0.0, -4.0], &P, &mut dx);
        assert!(dx.iter().all(|v| v.is_finite()));
        assert!((dx[2] - 12.0 * (5.0 + 2.0)).abs() < 1e-12);
    }
}
