//! The predicted cycle amplitude near a supercritical Hopf point of the valve (Eq 21 with its
//! square root) against direct simulation (classical RK4) of the smooth model.

use prv_continuation::{continue_equilibria, ContinuationSettings, HopfKind};
use prv_model::closed_form::vessel_valve::equilibrium;
use prv_model::ValvePoint;
use prv_model::{VectorField, VesselValve};

fn rk4(m: &VesselValve, x: &mut [f64; 3], p: &[f64], h: f64) {
    let (mut k1, mut k2, mut k3, mut k4) = ([0.0; 3], [0.0; 3], [0.0; 3], [0.0; 3]);
    let add =
        |a: &[f64; 3], k: &[f64; 3], s: f64| [a[0] + s * k[0], a[1] + s * k[1], a[2] + s * k[2]];
    m.rhs(x, p, &mut k1);
    m.rhs(&add(x, &k1, h / 2.0), p, &mut k2);
    m.rhs(&add(x, &k2, h / 2.0), p, &mut k3);
    m.rhs(&add(x, &k3, h), p, &mut k4);
    for i in 0..3 {
        x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
}

#[test]
fn predicted_amplitude_matches_simulation_near_the_hopf_point() {
    let valve = VesselValve::default();
    let (zeta, delta, beta) = (0.39, 3.0, 0.40785);
    let e = equilibrium(&ValvePoint::from_vector([zeta, delta, beta, 4.0]).unwrap()).unwrap();
    let p0 = VesselValve::parameters(&ValvePoint::from_vector([zeta, delta, beta, 4.0]).unwrap());
    let settings = ContinuationSettings {
        ds: 0.05,
        ds_max: 0.2,
        max_steps: 200,
        bounds: vec![(3.0, 6.0)],
        ..Default::default()
    };
    let branch = continue_equilibria(&valve, &[e.y1, e.y2, e.y3], &p0, "q", &settings).unwrap();
    let h = branch.hopf_points().next().unwrap();
    let a = h.analysis.as_ref().unwrap();
    assert_eq!(a.normal_form.kind, HopfKind::Supercritical);
    let q_cr = h.point.parameter;
    let q1 = a.normal_form.eig.q[0].norm();
    let mu1 = a.eigenvalue_derivative.re;
    let mut errors = Vec::new();
    for dq in [0.02, 0.005] {
        let q = q_cr + a.cycle_side * dq;
        let r = a.amplitude_coefficient * dq.sqrt();
        let predicted = 2.0 * r * q1; // amplitude of y1
        let p = VesselValve::parameters(&ValvePoint::from_vector([zeta, delta, beta, q]).unwrap());
        let eq = equilibrium(&ValvePoint::from_vector([zeta, delta, beta, q]).unwrap()).unwrap();
        // start off the cycle (1.5× the predicted amplitude, so that a partly relaxed run cannot
        // look like agreement) and relax for 12 time constants 1/(2μ) of the amplitude
        let mut x = [eq.y1 + 1.5 * predicted, 0.0, eq.y3];
        let dt = 0.02;
        let relax = (12.0 / (2.0 * mu1.abs() * dq)).max(200.0);
        let period = 2.0 * std::f64::consts::PI / h.omega;
        for _ in 0..(relax / dt) as usize {
            rk4(&valve, &mut x, &p, dt);
        }
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for _ in 0..(3.0 * period / dt) as usize {
            rk4(&valve, &mut x, &p, dt);
            lo = lo.min(x[0]);
            hi = hi.max(x[0]);
        }
        let simulated = 0.5 * (hi - lo);
        let rel = (simulated - predicted).abs() / simulated;
        errors.push(rel);
    }
    // measured: 4.7e-4 at Δq = 0.02 and 1.2e-4 at Δq = 0.005 — the relative error of the
    // half peak-to-peak amplitude is O(Δq) (the O(r²) mean shift cancels in max − min)
    assert!(errors[1] < 3e-4, "{errors:?}");
    assert!(errors[1] < 0.4 * errors[0], "{errors:?}");
}
