//! The vessel–valve–pipe models: the DDAE of Eqs 34–37 and the artificial-stiffness DDE of
//! Eqs 40–43.

use super::flow::{pipe_valve_flow, signed_sqrt, signed_sqrt_d1, signed_sqrt_d2, signed_sqrt_d3};
use super::point::PipePoint;
use super::seat::{SeatContact, FREE_EVENTS, SEATED_EVENTS};
use super::{FREE, MODE_NAMES, SEATED};
use crate::error::{require_positive, ModelError};
use crate::system::delay::{AlgebraicSlopeInput, DelayAlgebraicSystem, DelayVectorField, Delays};
use crate::system::hybrid::{EventSpec, Hybrid, HybridDelayAlgebraic, HybridDelayVectorField};
use crate::system::Parameterised;

const PIPE_NAMES: [&str; 6] = ["zeta", "delta", "beta", "q", "tau", "phi"];
const STIFF_NAMES: [&str; 7] = ["zeta", "delta", "beta", "q", "tau", "phi", "stiffness"];

/// Parameter indices shared by the pipe models.
mod idx {
    pub const ZETA: usize = 0;
    pub const DELTA: usize = 1;
    pub const BETA: usize = 2;
    pub const Q: usize = 3;
    pub const TAU: usize = 4;
    pub const PHI: usize = 5;
    pub const STIFFNESS: usize = 6;
}

/// The parameter vector `[ζ, δ, β, q, τ, φ]` of a pipe point, which the delayed models need with
/// τ > 0 (the point itself admits τ = 0, where the closed forms reduce to the vessel–valve ones).
fn pipe_vector(point: &PipePoint) -> Result<[f64; 6], ModelError> {
    require_positive("tau", point.tau())?;
    Ok(point.to_vector())
}

/// The ODE part shared by Eqs 34–36 and 40–42, with `fd = f(T − τ)`.
#[inline]
fn valve_part(y: &[f64], f: f64, fd: f64, p: &[f64], dx: &mut [f64]) {
    dx[0] = y[1];
    dx[1] = -2.0 * p[idx::ZETA] * y[1] - (y[0] + p[idx::DELTA]) + y[2] - f + fd;
    dx[2] = p[idx::BETA] * (p[idx::Q] - (f + fd) / p[idx::PHI]);
}

/// The net opening force on the disc at the seat: `y3 − y4(0, T) − δ`, with the pipe-inlet
/// pressure `y4(0, T) = f(T) − f(T − τ)` (Eq 32).
#[inline]
fn opening_force(y: &[f64], f: f64, fd: f64, p: &[f64]) -> f64 {
    y[2] - f + fd - p[idx::DELTA]
}

/// Second directional derivative of the valve-flow term `N = φ y1 s(u)`, `u = y3 − f + f(T − τ)`,
/// in the joint argument `(w(T), w(T − τ))` (length 8):
/// `D²N[a, b] = φ (s'(u)(a₁ du_b + b₁ du_a) + y1 s''(u) du_a du_b)`, `du_a = a₃ − a₄ + a₈`.
#[inline]
fn flow_second(w: &[f64], wd: &[f64], phi: f64, a: &[f64], b: &[f64]) -> f64 {
    let u = w[2] - w[3] + wd[3];
    let (da, db) = (a[2] - a[3] + a[7], b[2] - b[3] + b[7]);
    phi * (signed_sqrt_d1(u) * (a[0] * db + b[0] * da) + w[0] * signed_sqrt_d2(u) * da * db)
}

/// Third directional derivative of `N = φ y1 s(u)` (see [`flow_second`]):
/// `D³N[a, b, c] = φ (s''(u)(a₁ du_b du_c + b₁ du_a du_c + c₁ du_a du_b) + y1 s'''(u) du_a du_b du_c)`.
#[inline]
fn flow_third(w: &[f64], wd: &[f64], phi: f64, a: &[f64], b: &[f64], c: &[f64]) -> f64 {
    let u = w[2] - w[3] + wd[3];
    let (da, db, dc) = (a[2] - a[3] + a[7], b[2] - b[3] + b[7], c[2] - c[3] + c[7]);
    phi * (signed_sqrt_d2(u) * (a[0] * db * dc + b[0] * da * dc + c[0] * da * db)
        + w[0] * signed_sqrt_d3(u) * da * db * dc)
}

/// `f'(T)` along a solution of Eq 37 in the free mode, by the implicit function theorem: with
/// `u = y3 − f + f(T − τ)` and `k = φ y1 s'(u)`, differentiating
/// `0 = f + f(T − τ) − φ y1 s(u)` gives
///
/// ```text
/// f' (1 + k) = φ s(u) y1' + k y3' − (1 − k) f'(T − τ),
/// ```
///
/// and at `u = 0` (`s'` infinite, y1 ≠ 0) its limit `f' = y3' + f'(T − τ)` (u stays at 0).
/// `k = 0` when `y1 = 0` (no valve flow).
#[inline]
fn flow_slope(w: &[f64], fd: f64, phi: f64, dx: &[f64], fd_slope: f64) -> f64 {
    let u = w[2] - w[3] + fd;
    let k = if w[0] == 0.0 {
        0.0
    } else {
        phi * w[0] * signed_sqrt_d1(u)
    };
    if k.is_finite() {
        (phi * signed_sqrt(u) * dx[0] + k * dx[2] - (1.0 - k) * fd_slope) / (1.0 + k)
    } else {
        dx[2] + fd_slope
    }
}

/// The vessel–valve–pipe DDAE, Eqs 34–37, with differential states `(y1, y2, y3)`, the
/// algebraic state f(T) (so `w = (y1, y2, y3, f)`), one delay τ, and parameters
/// `p = [ζ, δ, β, q, τ, φ]`:
///
/// ```text
/// y1' = y2                                                 (34)
/// y2' = −2ζ y2 − (y1 + δ) + y3 − f(T) + f(T − τ)           (35)
/// y3' = β (q − (f(T) + f(T − τ))/φ)                        (36)
/// 0   = f(T) + f(T − τ) − φ y1 s(y3 − f(T) + f(T − τ))      (37)
/// ```
///
/// `s` is the signed root ([`super::signed_sqrt`]); Eq 37 is solved in closed form by
/// [`super::pipe_valve_flow`], so it has a real solution for every state. While the valve is
/// seated there is no valve flow and Eq 37 gives `f(T) = −f(T − τ)`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VesselValvePipe {
    /// The seat contact law.
    pub seat: SeatContact,
}

impl VesselValvePipe {
    /// The parameter vector `[ζ, δ, β, q, τ, φ]` of a pipe point with τ > 0 (its stiffness, if
    /// any, is not used).
    pub fn parameters(point: &PipePoint) -> Result<[f64; 6], ModelError> {
        pipe_vector(point)
    }
}

impl Parameterised for VesselValvePipe {
    fn parameter_names(&self) -> &[&'static str] {
        &PIPE_NAMES
    }
}

impl DelayAlgebraicSystem for VesselValvePipe {
    fn dim_differential(&self) -> usize {
        3
    }
    fn dim_algebraic(&self) -> usize {
        1
    }

    // inlined into the integrator's stages (with the solve below)
    #[inline(always)]
    fn differential(&self, w: &[f64], wd: &[f64], p: &[f64], dx: &mut [f64]) {
        valve_part(w, w[3], wd[3], p, dx);
    }

    #[inline]
    fn algebraic(&self, w: &[f64], wd: &[f64], p: &[f64], res: &mut [f64]) {
        let (f, fd) = (w[3], wd[3]);
        res[0] = f + fd - p[idx::PHI] * w[0] * signed_sqrt(w[2] - f + fd);
    }

    /// Solves Eq 37 in closed form ([`pipe_valve_flow`]). Returns the residual divided by
    /// `|∂g/∂f| = 1 + φ y1 s'(u)`: the size of the Newton correction, i.e. the error in f. The raw
    /// residual would carry the rounding of `φ y1 s(u)` amplified by the infinite slope of the
    /// root near `u = 0` and could flag an exact solution as failed.
    #[inline(always)]
    fn solve_algebraic(&self, w: &mut [f64], wd: &[f64], p: &[f64]) -> f64 {
        let fd = wd[3];
        let a = p[idx::PHI] * w[0];
        let g = pipe_valve_flow(a, w[2] + 2.0 * fd);
        w[3] = g - fd;
        // the residual of `algebraic` and the slope `1 + |a s'(u)|` from one root of |u|: the
        // values of `signed_sqrt(u)` and `signed_sqrt_d1(u)` bit for bit
        let u = w[2] - w[3] + fd;
        let root = u.abs().sqrt();
        let s = if u >= 0.0 { root } else { -root };
        let r = w[3] + fd - p[idx::PHI] * w[0] * s;
        let slope = 1.0 + (a * (0.5 / root)).abs();
        if slope.is_finite() {
            r.abs() / slope
        } else {
            0.0
        }
    }

    /// Analytic (the private `flow_slope`: Eq 37 differentiated in t).
    #[inline]
    fn algebraic_slope(
        &self,
        w: &[f64],
        wd: &[f64],
        slopes: AlgebraicSlopeInput<'_>,
        p: &[f64],
        dz: &mut [f64],
    ) {
        dz[0] = flow_slope(w, wd[3], p[idx::PHI], slopes.dx, slopes.wd_slope[3]);
    }

    fn delay_jacobians(&self, w: &[f64], wd: &[f64], p: &[f64], out: &mut [f64]) {
        let (zeta, beta, phi) = (p[idx::ZETA], p[idx::BETA], p[idx::PHI]);
        let u = w[2] - w[3] + wd[3];
        let sq = signed_sqrt(u);
        let ds = phi * w[0] * signed_sqrt_d1(u);
        #[rustfmt::skip]
        let blocks: [f64; 32] = [
            // ∂F/∂w(T)
            0.0, 1.0, 0.0, 0.0,
            -1.0, -2.0 * zeta, 1.0, -1.0,
            0.0, 0.0, 0.0, -beta / phi,
            -phi * sq, 0.0, -ds, 1.0 + ds,
            // ∂F/∂w(T − τ)
            0.0, 0.0, 0.0, 0.0,
            0.0, 0.0, 0.0, 1.0,
            0.0, 0.0, 0.0, -beta / phi,
            0.0, 0.0, 0.0, 1.0 - ds,
        ];
        out[..32].copy_from_slice(&blocks);
    }

    /// Analytic: only Eq 37 is nonlinear, `g = f + f(T − τ) − N`.
    fn second_derivative(
        &self,
        w: &[f64],
        wd: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
        out: &mut [f64],
    ) {
        out[..3].iter_mut().for_each(|o| *o = 0.0);
        out[3] = -flow_second(w, wd, p[idx::PHI], u, v);
    }

    /// Analytic (see `second_derivative`).
    fn third_derivative(
        &self,
        w: &[f64],
        wd: &[f64],
        p: &[f64],
        [u, v, s]: [&[f64]; 3],
        out: &mut [f64],
    ) {
        out[..3].iter_mut().for_each(|o| *o = 0.0);
        out[3] = -flow_third(w, wd, p[idx::PHI], u, v, s);
    }
}

/// The delay and the hybrid structure shared by the pipe models (state `(y1, y2, y3, f)`, history with
/// `f(T − τ)` in slot 3): impacts and the seated mode with the pipe-inlet pressure in the
/// opening force.
macro_rules! impl_pipe_hybrid {
    ($model:ty, $reads_delayed_differential:expr) => {
        impl Delays for $model {
            fn n_delays(&self) -> usize {
                1
            }
            fn delays(&self, p: &[f64], out: &mut [f64]) {
                out[0] = p[idx::TAU];
            }
            fn reads_delayed_differential(&self) -> bool {
                $reads_delayed_differential
            }
        }

        impl Hybrid for $model {
            fn modes(&self) -> &[&'static str] {
                &MODE_NAMES
            }
            fn initial_mode(&self, x: &[f64], xd: &[f64], p: &[f64]) -> usize {
                SeatContact::mode_of(
                    x,
                    opening_force(x, x[3], xd[3], p),
                    p[idx::BETA] * p[idx::Q],
                )
            }
            fn events(&self, mode: usize) -> &[EventSpec] {
                if mode == SEATED {
                    &SEATED_EVENTS
                } else {
                    &FREE_EVENTS
                }
            }
            #[inline]
            fn event_value(
                &self,
                mode: usize,
                _event: usize,
                x: &[f64],
                xd: &[f64],
                p: &[f64],
            ) -> f64 {
                if mode == SEATED {
                    opening_force(x, x[3], xd[3], p)
                } else {
                    x[0]
                }
            }
            /// In free flight the impact event is the lift `y1` crossing 0; the re-opening
            /// (the opening force, with the delayed flow) is no level crossing.
            fn event_component(
                &self,
                mode: usize,
                _event: usize,
                _p: &[f64],
            ) -> Option<(usize, f64)> {
                (mode != SEATED).then_some((0, 0.0))
            }
            fn reset(
                &self,
                mode: usize,
                _event: usize,
                x: &mut [f64],
                xd: &[f64],
                p: &[f64],
            ) -> usize {
                if mode == SEATED {
                    FREE
                } else {
                    let force = opening_force(x, x[3], xd[3], p);
                    self.seat.impact(x, force)
                }
            }
            fn accumulation(
                &self,
                mode: usize,
                _event: usize,
                x: &mut [f64],
                xd: &[f64],
                p: &[f64],
            ) -> Option<usize> {
                (mode == FREE).then(|| {
                    let force = opening_force(x, x[3], xd[3], p);
                    SeatContact::accumulate(x, force)
                })
            }
        }
    };
}

// the DDAE reads only f(T − τ) (slot 3, its algebraic state); the DDE's f is differential
impl_pipe_hybrid!(VesselValvePipe, false);
impl_pipe_hybrid!(VesselValvePipeStiff, true);

impl HybridDelayAlgebraic for VesselValvePipe {
    // the two calls of every stage: inlined into the integrator's right-hand side
    #[inline(always)]
    fn mode_differential(&self, mode: usize, w: &[f64], wd: &[f64], p: &[f64], dx: &mut [f64]) {
        self.differential(w, wd, p, dx);
        if mode == SEATED {
            dx[0] = 0.0;
            dx[1] = 0.0;
        }
    }
    #[inline(always)]
    fn mode_solve_algebraic(&self, mode: usize, w: &mut [f64], wd: &[f64], p: &[f64]) -> f64 {
        if mode == SEATED {
            w[3] = -wd[3];
            0.0
        } else {
            self.solve_algebraic(w, wd, p)
        }
    }
    /// Analytic: seated, `f = −f(T − τ)` so `f' = −f'(T − τ)`; free, the plain system's
    /// [`DelayAlgebraicSystem::algebraic_slope`].
    #[inline]
    fn mode_algebraic_slope(
        &self,
        mode: usize,
        (_n, w, wd): (usize, &[f64], &[f64]),
        slopes: AlgebraicSlopeInput<'_>,
        p: &[f64],
        dz: &mut [f64],
    ) {
        if mode == SEATED {
            dz[0] = -slopes.wd_slope[3];
        } else {
            self.algebraic_slope(w, wd, slopes, p, dz);
        }
    }
}

/// The artificial-stiffness DDE of Eqs 40–43: state `(y1, y2, y3, f)`, one delay τ, parameters
/// `p = [ζ, δ, β, q, τ, φ, S]`; Eqs 40–42 are Eqs 34–36 and
///
/// ```text
/// f' = S (φ y1 s(y3 − f + f(T − τ)) − f(T − τ) − f)         (43)
/// ```
///
/// relaxes f towards the solution of Eq 37 at rate S. Its equilibrium is that of the DDAE.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VesselValvePipeStiff {
    /// The seat contact law.
    pub seat: SeatContact,
}

impl VesselValvePipeStiff {
    /// The parameter vector `[ζ, δ, β, q, τ, φ, S]` of a pipe point with τ > 0 and a stiffness S.
    pub fn parameters(point: &PipePoint) -> Result<[f64; 7], ModelError> {
        let [zeta, delta, beta, q, tau, phi] = pipe_vector(point)?;
        let stiffness = point
            .stiffness()
            .ok_or_else(|| ModelError::InvalidParameter {
                name: "stiffness".to_string(),
                value: f64::NAN,
                requirement: "the artificial-stiffness model needs a stiffness S > 0".to_string(),
            })?;
        Ok([zeta, delta, beta, q, tau, phi, stiffness])
    }
}

impl Parameterised for VesselValvePipeStiff {
    fn parameter_names(&self) -> &[&'static str] {
        &STIFF_NAMES
    }
}

impl DelayVectorField for VesselValvePipeStiff {
    fn dim(&self) -> usize {
        4
    }

    #[inline]
    fn rhs(&self, x: &[f64], xd: &[f64], p: &[f64], dx: &mut [f64]) {
        let (f, fd) = (x[3], xd[3]);
        valve_part(x, f, fd, p, dx);
        dx[3] = p[idx::STIFFNESS] * (p[idx::PHI] * x[0] * signed_sqrt(x[2] - f + fd) - fd - f);
    }

    fn delay_jacobians(&self, x: &[f64], xd: &[f64], p: &[f64], out: &mut [f64]) {
        let (zeta, beta, phi, st) = (p[idx::ZETA], p[idx::BETA], p[idx::PHI], p[idx::STIFFNESS]);
        let u = x[2] - x[3] + xd[3];
        let sq = signed_sqrt(u);
        let ds = phi * x[0] * signed_sqrt_d1(u);
        #[rustfmt::skip]
        let blocks: [f64; 32] = [
            0.0, 1.0, 0.0, 0.0,
            -1.0, -2.0 * zeta, 1.0, -1.0,
            0.0, 0.0, 0.0, -beta / phi,
            st * phi * sq, 0.0, st * ds, -st * (ds + 1.0),
            0.0, 0.0, 0.0, 0.0,
            0.0, 0.0, 0.0, 1.0,
            0.0, 0.0, 0.0, -beta / phi,
            0.0, 0.0, 0.0, st * (ds - 1.0),
        ];
        out[..32].copy_from_slice(&blocks);
    }

    /// Analytic: only Eq 43 is nonlinear, `f' = S (N − f(T − τ) − f)`.
    fn second_derivative(
        &self,
        x: &[f64],
        xd: &[f64],
        p: &[f64],
        u: &[f64],
        v: &[f64],
        out: &mut [f64],
    ) {
        out[..3].iter_mut().for_each(|o| *o = 0.0);
        out[3] = p[idx::STIFFNESS] * flow_second(x, xd, p[idx::PHI], u, v);
    }

    /// Analytic (see `second_derivative`).
    fn third_derivative(
        &self,
        x: &[f64],
        xd: &[f64],
        p: &[f64],
        [u, v, w]: [&[f64]; 3],
        out: &mut [f64],
    ) {
        out[..3].iter_mut().for_each(|o| *o = 0.0);
        out[3] = p[idx::STIFFNESS] * flow_third(x, xd, p[idx::PHI], u, v, w);
    }
}

impl HybridDelayVectorField for VesselValvePipeStiff {
    fn dim(&self) -> usize {
        4
    }
    fn mode_rhs(&self, mode: usize, x: &[f64], xd: &[f64], p: &[f64], dx: &mut [f64]) {
        self.rhs(x, xd, p, dx);
        if mode == SEATED {
            dx[0] = 0.0;
            dx[1] = 0.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::valve::closed_form::pipe::pipe_equilibrium;
    use crate::valve::point::{PipeValues, ValvePoint};

    const P: [f64; 6] = [0.39, 3.0, 7.0, 3.0, 0.25, 48.2];

    #[test]
    fn equilibrium_is_a_fixed_point_of_both_models() {
        let valve = ValvePoint::from_vector([P[0], P[1], P[2], P[3]]).unwrap();
        let pipe = PipeValues {
            tau: P[4],
            phi: P[5],
            stiffness: None,
        };
        let e = pipe_equilibrium(&PipePoint::new(valve, pipe).unwrap()).unwrap();
        let w = [e.valve.y1, 0.0, e.valve.y3, e.f];
        let (mut dx, mut r) = ([0.0; 3], [0.0]);
        let m = VesselValvePipe::default();
        m.differential(&w, &w, &P, &mut dx);
        m.algebraic(&w, &w, &P, &mut r);
        assert!(dx.iter().chain(&r).all(|v| v.abs() < 1e-12), "{dx:?} {r:?}");
        let s = VesselValvePipeStiff::default();
        let ps = [P[0], P[1], P[2], P[3], P[4], P[5], 1e3];
        let mut dy = [0.0; 4];
        s.rhs(&w, &w, &ps, &mut dy);
        assert!(dy.iter().all(|v| v.abs() < 1e-9), "{dy:?}");
    }

    #[test]
    fn analytic_jacobians_match_finite_differences() {
        let w = [1.3, 0.2, 4.1, 60.0];
        let wd = [1.0, -0.1, 4.0, 58.0];
        let m = VesselValvePipe::default();
        let mut a = [0.0; 32];
        let mut b = [0.0; 32];
        m.delay_jacobians(&w, &wd, &P, &mut a);
        let joint: Vec<f64> = w.iter().chain(&wd).copied().collect();
        let mut full = vec![0.0; 32];
        crate::system::finite_difference::jacobian(
            |y, o| m.joint_residual(&y[..4], &y[4..], &P, o),
            &joint,
            &mut full,
        );
        crate::system::delay::split_blocks(&full, 4, 4, 2, &mut b);
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() < 1e-6 * x.abs().max(1.0), "{a:?}\n{b:?}");
        }
        let s = VesselValvePipeStiff::default();
        let ps = [P[0], P[1], P[2], P[3], P[4], P[5], 100.0];
        s.delay_jacobians(&w, &wd, &ps, &mut a);
        crate::system::finite_difference::jacobian(
            |y, o| s.rhs(&y[..4], &y[4..], &ps, o),
            &joint,
            &mut full,
        );
        crate::system::delay::split_blocks(&full, 4, 4, 2, &mut b);
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() < 1e-6 * x.abs().max(1.0));
        }
    }

    #[test]
    fn parameter_jacobians_match_the_equations() {
        let w = [1.3, 0.2, 4.1, 60.0];
        let wd = [1.0, -0.1, 4.0, 58.0];
        let m = VesselValvePipe::default();
        let mut j = [0.0; 24];
        m.param_jacobian(&w, &wd, &P, &mut j);
        // ∂/∂β of Eq 36 is q − (f + f_τ)/φ; ∂/∂q is β; ∂/∂δ of Eq 35 is −1
        assert!((j[2 * 6 + 2] - (P[3] - (w[3] + wd[3]) / P[5])).abs() < 1e-8);
        assert!((j[2 * 6 + 3] - P[2]).abs() < 1e-8);
        assert!((j[6 + 1] + 1.0).abs() < 1e-8);
        let s = VesselValvePipeStiff::default();
        let ps = [P[0], P[1], P[2], P[3], P[4], P[5], 100.0];
        let mut k = [0.0; 28];
        s.param_jacobian(&w, &wd, &ps, &mut k);
        // ∂f'/∂S = f'/S
        let mut dx = [0.0; 4];
        s.rhs(&w, &wd, &ps, &mut dx);
        assert!((k[3 * 7 + 6] - dx[3] / 100.0).abs() < 1e-6 * dx[3].abs().max(1.0));
    }

    /// The solve's residual (one root of |u| for the residual and its slope) is, bit for bit,
    /// the residual of `algebraic` divided by `1 + |φ y1 s'(u)|`, on both sides of `u = 0`,
    /// at `u = 0` (infinite slope: 0) and with the valve closed (`y1 = 0`).
    #[test]
    fn the_solves_residual_is_the_residual_of_eq_37_over_its_slope_bit_for_bit() {
        let m = VesselValvePipe::default();
        let states = [
            ([1.3, 0.2, 4.1, 0.0], [1.0, -0.1, 4.0, 58.0]),
            ([0.7, -0.4, 2.9, 0.0], [0.6, 0.3, 3.1, -40.0]),
            ([0.0, -0.2, 3.0, 0.0], [0.1, 0.0, 3.0, 5.0]),
            ([0.2, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]),
            ([2.1, 0.5, 0.3, 0.0], [2.0, 0.4, 0.2, 90.0]),
        ];
        let mut signs = (false, false);
        for (w0, wd) in states {
            let mut w = w0;
            let returned = m.solve_algebraic(&mut w, &wd, &P);
            let mut r = [0.0];
            m.algebraic(&w, &wd, &P, &mut r);
            let u = w[2] - w[3] + wd[3];
            let slope = 1.0 + (P[5] * w[0] * signed_sqrt_d1(u)).abs();
            let expected = if slope.is_finite() {
                r[0].abs() / slope
            } else {
                0.0
            };
            assert_eq!(returned.to_bits(), expected.to_bits(), "{w:?}");
            signs = (signs.0 || u > 0.0, signs.1 || u < 0.0);
        }
        assert_eq!(signs, (true, true), "flows in both directions");
    }

    #[test]
    fn analytic_higher_derivatives_match_finite_differences() {
        // a point of unit scale, where the finite-difference steps are small (h = ε^{1/4}, ε^{1/5})
        let w = [1.3, 0.2, 0.9, 0.6];
        let wd = [1.0, -0.1, 0.8, 0.5];
        let u = [0.3, -0.2, 0.5, 0.7, 0.1, 0.0, -0.4, 0.9];
        let v = [-0.6, 0.4, 0.2, -0.3, 0.2, 0.1, 0.3, 0.5];
        let z = [0.2, 0.1, -0.7, 0.4, -0.3, 0.2, 0.1, -0.2];
        let joint: Vec<f64> = w.iter().chain(&wd).copied().collect();
        let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
        let m = VesselValvePipe::default();
        let s = VesselValvePipeStiff::default();
        let ps = [P[0], P[1], P[2], P[3], P[4], P[5], 100.0];
        let fd = |y: &[f64], o: &mut [f64], stiff: bool| {
            if stiff {
                s.rhs(&y[..4], &y[4..], &ps, o)
            } else {
                m.joint_residual(&y[..4], &y[4..], &P, o)
            }
        };
        for stiff in [false, true] {
            if stiff {
                s.second_derivative(&w, &wd, &ps, &u, &v, &mut a);
            } else {
                m.second_derivative(&w, &wd, &P, &u, &v, &mut a);
            }
            crate::system::finite_difference::second_derivative(
                |y, o| fd(y, o, stiff),
                &joint,
                &u,
                &v,
                &mut b,
            );
            for (x, y) in a.iter().zip(&b) {
                assert!((x - y).abs() < 1e-6 * x.abs().max(1.0), "{a:?} {b:?}");
            }
            if stiff {
                s.third_derivative(&w, &wd, &ps, [&u, &v, &z], &mut a);
            } else {
                m.third_derivative(&w, &wd, &P, [&u, &v, &z], &mut a);
            }
            crate::system::finite_difference::third_derivative(
                |y, o| fd(y, o, stiff),
                &joint,
                &u,
                &v,
                &z,
                &mut b,
            );
            for (x, y) in a.iter().zip(&b) {
                assert!((x - y).abs() < 1e-4 * x.abs().max(1.0), "{a:?} {b:?}");
            }
        }
    }

    #[test]
    fn renewal_equation_is_solved_for_any_history() {
        let m = VesselValvePipe::default();
        for fd in [-200.0, -3.0, 0.0, 10.0, 500.0] {
            for y1 in [0.0, 0.5, 3.0] {
                let mut w = [y1, 0.0, 4.0, 0.0];
                let wd = [0.0, 0.0, 0.0, fd];
                let r = m.solve_algebraic(&mut w, &wd, &P);
                assert!(
                    w[3].is_finite() && r <= 1e-12 * (1.0 + w[3].abs() + fd.abs()),
                    "fd={fd} y1={y1} r={r}"
                );
            }
        }
        // seated: no valve flow, f(T) = −f(T − τ)
        let mut w = [0.0, 0.0, 2.0, 5.0];
        m.mode_solve_algebraic(SEATED, &mut w, &[0.0, 0.0, 0.0, 7.0], &P);
        assert_eq!(w[3], -7.0);
    }

    #[test]
    fn analytic_flow_slope_matches_the_difference_of_the_solved_flow() {
        let m = VesselValvePipe::default();
        let fd_slope = |mode: usize,
                        w: &[f64],
                        wd: &[f64],
                        slopes: AlgebraicSlopeInput<'_>,
                        dz: &mut [f64]| {
            crate::system::delay::algebraic_slope_by_differences(
                |ww, wwd| {
                    m.mode_solve_algebraic(mode, ww, wwd, &P);
                },
                3,
                (w, wd),
                slopes,
                dz,
            )
        };
        // free flow in both directions (u > 0 and u < 0), and the seated mode
        for (mode, y1, y3, fd) in [
            (FREE, 0.7, 4.0, 1.5),
            (FREE, 2.0, 1.0, -3.0),
            (FREE, 0.3, -2.0, 0.5),
            (SEATED, 0.0, 2.0, 4.0),
        ] {
            let mut w = [y1, -0.4, y3, 0.0];
            let wd = [0.2, 0.1, 3.5, fd];
            m.mode_solve_algebraic(mode, &mut w, &wd, &P);
            let mut dx = [0.0; 3];
            m.mode_differential(mode, &w, &wd, &P, &mut dx);
            let wd_slope = [0.3, -0.2, 1.1, -2.5];
            let slopes = AlgebraicSlopeInput {
                dx: &dx,
                wd_slope: &wd_slope,
            };
            let (mut a, mut b) = ([0.0], [0.0]);
            m.mode_algebraic_slope(mode, (3, &w, &wd), slopes, &P, &mut a);
            fd_slope(mode, &w, &wd, slopes, &mut b);
            assert!(
                (a[0] - b[0]).abs() <= 1e-7 * (1.0 + a[0].abs()),
                "mode {mode}: analytic {} difference {}",
                a[0],
                b[0]
            );
        }
        // at u = 0 the root's slope is infinite and f' is the limit y3' + f'(T − τ)
        let w = [0.5, 0.0, 1.0, 1.0];
        let wd = [0.0, 0.0, 0.0, 0.0];
        let dx = [0.1, 0.0, 0.7];
        let wd_slope = [0.0, 0.0, 0.0, 0.4];
        let mut a = [0.0];
        let slopes = AlgebraicSlopeInput {
            dx: &dx,
            wd_slope: &wd_slope,
        };
        m.algebraic_slope(&w, &wd, slopes, &P, &mut a);
        assert!((a[0] - 1.1).abs() < 1e-15, "{}", a[0]);
    }
}
