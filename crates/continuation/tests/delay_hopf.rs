//! First Lyapunov coefficients of delayed Hopf points against closed forms: Wright's equation
//! (a delayed nonlinearity; the Kakutani–Markus amplitude) and the Hopf normal form written as a
//! delay system.

use num_complex::Complex64 as C;
use prv_continuation::delay::hopf::{first_lyapunov, hopf_points, DdeDerivatives, HopfOptions};
use prv_continuation::delay::roots::{DelayError, LinearDelaySystem};
use prv_model::{DelayVectorField, Delays, Parameterised};
use prv_zoo::{Wright, WrightDdae, WrightRelaxed};
use std::f64::consts::PI;

#[test]
fn wright_equation_hopf_point_and_amplitude() {
    let family = |a: f64| LinearDelaySystem::from_dde(&Wright, &[0.0], &[a]);
    let grid: Vec<f64> = (0..=10).map(|k| 1.0 + 0.1 * k as f64).collect();
    let hopf = hopf_points(&family, &grid, &HopfOptions::default()).unwrap();
    assert_eq!(hopf.len(), 1, "{hopf:?}");
    let h = &hopf[0];
    assert!((h.parameter - PI / 2.0).abs() < 1e-12, "{}", h.parameter);
    assert!((h.omega - PI / 2.0).abs() < 1e-12, "{}", h.omega);
    // dλ/dα = −e^{−λ}/(1 − α e^{−λ}) at λ = iπ/2, α = π/2: Re = (π/2)/(1 + π²/4)
    let speed = (PI / 2.0) / (1.0 + PI * PI / 4.0);
    assert!(
        (h.crossing_speed - speed).abs() < 1e-8,
        "{} vs {speed}",
        h.crossing_speed
    );
    let sys = family(h.parameter).unwrap();
    let nl = DdeDerivatives::new(&Wright, &[0.0], &[h.parameter]);
    let ly = first_lyapunov(&sys, h.omega, &nl).unwrap();
    // Kakutani & Markus (1958): at α = π/2 + ε the orbit is x ≈ √(40ε/(3π − 2)) cos(πt/2).
    // Normal form: x = z q + c.c., |z|² = Re λ' ε / (−Re c1), so amplitude² = 4|q|²Re λ' ε/(−Re c1).
    let q = ly.vectors.q[0].norm();
    let predicted = 4.0 * q * q * speed / (-ly.c1.re);
    let exact = 40.0 / (3.0 * PI - 2.0);
    eprintln!(
        "Wright: c1 = {}, l1 = {}, amplitude²/ε {predicted} vs {exact}",
        ly.c1, ly.l1
    );
    assert!(ly.l1 < 0.0);
    assert!(
        (predicted - exact).abs() < 1e-10 * exact,
        "{predicted} vs {exact}"
    );
}

/// The Hopf normal form in Cartesian coordinates, `x' = μx − ωy + r²(ax − by)`,
/// `y' = ωx + μy + r²(bx + ay)`, posed as a system with two (unused) delays: the ODE case of the
/// characteristic-matrix formula, against the closed-form normal form.
struct Polar {
    omega: f64,
    a: f64,
    b: f64,
}
impl Parameterised for Polar {
    fn parameter_names(&self) -> &[&'static str] {
        &["mu"]
    }
}
impl Delays for Polar {
    fn n_delays(&self) -> usize {
        2
    }
    fn delays(&self, _p: &[f64], out: &mut [f64]) {
        out[0] = 0.3;
        out[1] = 0.7;
    }
}
impl DelayVectorField for Polar {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, x: &[f64], _xd: &[f64], p: &[f64], dx: &mut [f64]) {
        let r2 = x[0] * x[0] + x[1] * x[1];
        dx[0] = p[0] * x[0] - self.omega * x[1] + r2 * (self.a * x[0] - self.b * x[1]);
        dx[1] = self.omega * x[0] + p[0] * x[1] + r2 * (self.b * x[0] + self.a * x[1]);
    }
}

#[test]
fn hopf_normal_form_as_a_delay_system() {
    for (a, b) in [(-1.3, 0.4), (0.7, -2.0)] {
        let sys = Polar { omega: 1.7, a, b };
        let lin = LinearDelaySystem::from_dde(&sys, &[0.0, 0.0], &[0.0]).unwrap();
        let nl = DdeDerivatives::new(&sys, &[0.0, 0.0], &[0.0]);
        let ly = first_lyapunov(&lin, 1.7, &nl).unwrap();
        // ζ = x + iy obeys ζ' = (μ + iω)ζ + (a + ib)|ζ|²ζ, so the x-amplitude² is −μ/a, while the
        // normal form predicts 4|q1|² μ/(−Re c1) (Re λ' = 1): Re c1 = 4|q1|² a.
        let q1 = ly.vectors.q[0].norm();
        let expect = 4.0 * q1 * q1 * a;
        // finite-difference derivatives (the trait defaults): about 1e-6 relative
        assert!(
            (ly.c1.re - expect).abs() < 1e-5 * expect.abs(),
            "{} vs {expect}",
            ly.c1.re
        );
        assert_eq!(ly.l1 < 0.0, a < 0.0);
    }
}

#[test]
fn lyapunov_rejects_a_non_root() {
    let lin = LinearDelaySystem::from_dde(&Wright, &[0.0], &[1.0]).unwrap();
    let nl = DdeDerivatives::new(&Wright, &[0.0], &[1.0]);
    let r = first_lyapunov(&lin, -1.0, &nl);
    assert!(matches!(r, Err(DelayError::InvalidOption { .. })));
    let _ = C::new(0.0, 0.0);
}

#[test]
fn ddae_lyapunov_coefficient_and_its_relaxation_limit() {
    use prv_continuation::delay::hopf::DdaeDerivatives;
    let grid: Vec<f64> = (0..=10).map(|k| 1.0 + 0.1 * k as f64).collect();
    let fam = |a: f64| LinearDelaySystem::from_ddae(&WrightDdae, &[0.0, 0.0], &[a]);
    let h = hopf_points(&fam, &grid, &HopfOptions::default()).unwrap();
    assert_eq!(h.len(), 1);
    let (a0, w0) = (h[0].parameter, h[0].omega);
    assert!((a0 - PI / 2.0).abs() < 1e-12 && (w0 - PI / 2.0).abs() < 1e-12);
    let sys = fam(a0).unwrap();
    let ly = first_lyapunov(
        &sys,
        w0,
        &DdaeDerivatives::new(&WrightDdae, &[0.0, 0.0], &[a0]),
    )
    .unwrap();
    let speed = (PI / 2.0) / (1.0 + PI * PI / 4.0);
    assert!((h[0].crossing_speed - speed).abs() < 1e-8);
    let qx = ly.vectors.q[0].norm();
    let amp = 4.0 * qx * qx * speed / (-ly.c1.re);
    assert!((amp - 40.0 / (3.0 * PI - 2.0)).abs() < 1e-9 * amp, "{amp}");
    // the relaxed DDE (finite-difference derivatives, the trait defaults; exact here up to
    // rounding since the stiff row is linear), in the asymptotic range S = 1e2 … 1e4
    let invariant = |s: f64| {
        let m = WrightRelaxed { s };
        let fam = |a: f64| LinearDelaySystem::from_dde(&m, &[0.0, 0.0], &[a]);
        let h = hopf_points(&fam, &grid, &HopfOptions::default()).unwrap();
        let (a, w) = (h[0].parameter, h[0].omega);
        let ly = first_lyapunov(
            &fam(a).unwrap(),
            w,
            &DdeDerivatives::new(&m, &[0.0, 0.0], &[a]),
        )
        .unwrap();
        let qx = ly.vectors.q[0].norm();
        (a, 4.0 * qx * qx * h[0].crossing_speed / (-ly.c1.re))
    };
    let (e1, e2) = {
        let (a1, i1) = invariant(100.0);
        let (a2, i2) = invariant(1000.0);
        let (a3, i3) = invariant(10000.0);
        assert!(((a1 - a0) / (a2 - a0) - 10.0).abs() < 1.5, "{a1} {a2} {a0}");
        assert!(((a2 - a0) / (a3 - a0) - 10.0).abs() < 1.5, "{a2} {a3} {a0}");
        ((i1 - amp) / (i2 - amp), (i2 - amp) / (i3 - amp))
    };
    assert!(
        (e1 - 10.0).abs() < 1.5 && (e2 - 10.0).abs() < 1.5,
        "{e1} {e2}"
    );
}
