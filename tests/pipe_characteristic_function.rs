//! The derived characteristic function of the vessel–valve–pipe DDAE and of its
//! artificial-stiffness DDE against the determinant of the characteristic matrix built from the
//! models' analytic linearisation, and the printed Eqs 39 and 56.

use nalgebra::Matrix4;
use num_complex::Complex64;
use prv::model::closed_form::pipe::PipeLinearisation;
use prv::model::closed_form::vessel_valve::beta_boundaries;
use prv::model::{DelayAlgebraicSystem, DelayVectorField, VesselValvePipe, VesselValvePipeStiff};
use prv_model::valve::point::PipeValues;
use prv_model::PipePoint;
use prv_model::ValvePoint;

const ZETA: f64 = 0.39;
const DELTA: f64 = 3.0;
const PHI: f64 = 48.2;

/// det(λE − A0 − A1 e^{−λτ}) with E = diag(1, 1, 1, e4) from stacked Jacobian blocks.
fn char_det(blocks: &[f64; 32], lambda: Complex64, tau: f64, e4: f64) -> Complex64 {
    let e = (-lambda * tau).exp();
    let m = Matrix4::from_fn(|r, c| {
        let diag = if r == c {
            if r == 3 {
                e4
            } else {
                1.0
            }
        } else {
            0.0
        };
        lambda * diag - blocks[r * 4 + c] - blocks[16 + r * 4 + c] * e
    });
    m.determinant()
}

/// The pipe point at (β, q, τ) with this file's ζ, δ and φ (no artificial stiffness).
fn pipe_point(beta: f64, q: f64, tau: f64) -> PipePoint {
    let valve = ValvePoint::from_vector([ZETA, DELTA, beta, q]).unwrap();
    let pipe = PipeValues {
        tau,
        phi: PHI,
        stiffness: None,
    };
    PipePoint::new(valve, pipe).unwrap()
}

fn ddae_blocks(q: f64, beta: f64, tau: f64) -> [f64; 32] {
    let lin = PipeLinearisation::new(&pipe_point(1.0, q, 0.0)).unwrap();
    let e = lin.equilibrium;
    let w = [e.valve.y1, 0.0, e.valve.y3, e.f];
    let p = VesselValvePipe::parameters(&pipe_point(beta, q, tau)).unwrap();
    let mut b = [0.0; 32];
    VesselValvePipe::default().delay_jacobians(&w, &w, &p, &mut b);
    b
}

#[test]
fn boundary_of_eq56_is_a_root_of_the_characteristic_function_on_a_tau_grid() {
    let mut checked = 0;
    for q in [3.0, 5.0, 10.0] {
        let lin = PipeLinearisation::new(&pipe_point(1.0, q, 0.0)).unwrap();
        let omegas = lin.critical_frequencies().unwrap();
        for k in 0..=40 {
            let tau = 0.05 * k as f64;
            for &w in &omegas {
                let Ok(beta) = lin.beta_critical(tau, w) else {
                    continue;
                };
                let lam = Complex64::new(0.0, w);
                let (a, b, _) = lin.characteristic_parts(lam, tau, None);
                let d = a + beta * b;
                checked += 1;
                if beta <= 0.0 {
                    // a branch of Eq 56 without physical meaning (β must be positive)
                    continue;
                }
                assert!(
                    d.norm() < 1e-12 * (a.norm() + (beta * b).norm()),
                    "q={q} tau={tau} w={w} beta={beta} Δ={d}"
                );
                if tau > 0.0 {
                    // independent: the characteristic matrix of the model's analytic linearisation
                    let det = char_det(&ddae_blocks(q, beta, tau), lam, tau, 0.0);
                    let scale =
                        char_det(&ddae_blocks(q, beta, tau), Complex64::new(0.3, w), tau, 0.0)
                            .norm();
                    assert!(
                        det.norm() < 1e-10 * scale,
                        "q={q} tau={tau} det={det} scale={scale}"
                    );
                }
            }
        }
    }
    assert!(checked > 200, "only {checked} boundary points checked");
}

#[test]
fn derived_function_is_proportional_to_the_characteristic_determinant() {
    // Δ(λ) and det(λE − A0 − A1 e^{−λτ}) have the same zeros: their ratio is independent of λ.
    let (q, beta, tau) = (5.0, 7.0, 0.4);
    let lin = PipeLinearisation::new(&pipe_point(1.0, q, 0.0)).unwrap();
    let blocks = ddae_blocks(q, beta, tau);
    let lams = [
        Complex64::new(0.1, 0.7),
        Complex64::new(-0.5, 2.3),
        Complex64::new(1.2, -0.4),
        Complex64::new(0.0, 5.0),
    ];
    let ratios: Vec<Complex64> = lams
        .iter()
        .map(|&l| char_det(&blocks, l, tau, 0.0) / lin.characteristic_function(l, beta, tau, None))
        .collect();
    for r in &ratios {
        assert!(
            (r - ratios[0]).norm() < 1e-10 * ratios[0].norm(),
            "{ratios:?}"
        );
    }
    // the same for the artificial-stiffness DDE with its own (S-dependent) linearisation
    let stiffness = 250.0;
    let e = lin.equilibrium;
    let x = [e.valve.y1, 0.0, e.valve.y3, e.f];
    let p = [ZETA, DELTA, beta, q, tau, PHI, stiffness];
    let mut sb = [0.0; 32];
    VesselValvePipeStiff::default().delay_jacobians(&x, &x, &p, &mut sb);
    let ratios: Vec<Complex64> = lams
        .iter()
        .map(|&l| {
            char_det(&sb, l, tau, 1.0) / lin.characteristic_function(l, beta, tau, Some(stiffness))
        })
        .collect();
    for r in &ratios {
        assert!(
            (r - ratios[0]).norm() < 1e-10 * ratios[0].norm(),
            "{ratios:?}"
        );
    }
}

#[test]
fn without_delay_the_pipe_boundary_is_the_vessel_valve_contour() {
    for q in [3.0, 5.0, 10.0] {
        let lin = PipeLinearisation::new(&pipe_point(1.0, q, 0.0)).unwrap();
        let [w1, w2] = lin.critical_frequencies().unwrap();
        let (lo, hi) = beta_boundaries(&ValvePoint::from_vector([ZETA, DELTA, 1.0, q]).unwrap())
            .unwrap()
            .unwrap();
        assert!((lin.beta_critical(0.0, w1).unwrap() - lo).abs() < 1e-10 * lo);
        assert!((lin.beta_critical(0.0, w2).unwrap() - hi).abs() < 1e-10 * hi);
    }
    // q = 5: the paper's β ≈ 0.41 is 0.40785
    let lin = PipeLinearisation::new(&pipe_point(1.0, 5.0, 0.0)).unwrap();
    let b = lin
        .beta_critical(0.0, lin.critical_frequencies().unwrap()[0])
        .unwrap();
    assert!((b - 0.407849).abs() < 1e-6, "{b}");
}

#[test]
fn stiff_model_converges_to_the_ddae_at_first_order() {
    // The root of Δ_S near iω₁ moves towards that of Δ like 1/S (checked on |Δ_S(iω₁; β_cr)|).
    let (q, tau) = (3.0, 0.25);
    let lin = PipeLinearisation::new(&pipe_point(1.0, q, 0.0)).unwrap();
    let w = lin.critical_frequencies().unwrap()[0];
    let beta = lin.beta_critical(tau, w).unwrap();
    let lam = Complex64::new(0.0, w);
    let r: Vec<f64> = [1e2, 1e3, 1e4]
        .iter()
        .map(|&s| lin.characteristic_function(lam, beta, tau, Some(s)).norm())
        .collect();
    assert!(
        (r[0] / r[1] - 10.0).abs() < 0.5 && (r[1] / r[2] - 10.0).abs() < 0.05,
        "{r:?}"
    );
}
