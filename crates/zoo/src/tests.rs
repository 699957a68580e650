//! The closed forms against the models they describe.

use super::*;
use num_complex::Complex64 as C;
use prv_model::VectorField;
use std::f64::consts::PI;

fn rhs<M: VectorField>(m: &M, x: &[f64], p: &[f64]) -> Vec<f64> {
    let mut dx = vec![0.0; m.dim()];
    m.rhs(x, p, &mut dx);
    dx
}

#[test]
fn closed_form_equilibria_are_equilibria() {
    for x in FoldNormalForm::equilibria(2.0) {
        assert!(rhs(&FoldNormalForm, &[x], &[2.0])[0].abs() < 1e-15);
    }
    for x in Transcritical::equilibria(0.7) {
        assert!(rhs(&Transcritical, &x, &[0.7])
            .iter()
            .all(|v| v.abs() < 1e-15));
    }
}

#[test]
fn hopf_and_bautin_cycles_turn_at_their_closed_form_speed() {
    let p = [0.3, 1.3, -1.0, 0.4];
    let r = HopfNormalFormField::cycle_radius_squared(&p).sqrt();
    let dx = rhs(&HopfNormalFormField, &[r, 0.0], &p);
    assert!(dx[0].abs() < 1e-15, "radial speed {}", dx[0]);
    assert!((dx[1] / r - 2.0 * PI / HopfNormalFormField::cycle_period(&p)).abs() < 1e-14);
    assert!(
        (HopfNormalFormField::cycle_multiplier(&p)
            - (-2.0 * 0.3 * HopfNormalFormField::cycle_period(&p)).exp())
        .abs()
            < 1e-15
    );
    let q = [-0.25, 1.0, 1.0, 0.3, -1.0, -0.2];
    let (beta1, r2) = Bautin::cycle_fold(&q);
    assert!((beta1 + 0.25).abs() < 1e-15 && (r2 - 0.5).abs() < 1e-15);
    let dx = rhs(&Bautin, &[r2.sqrt(), 0.0], &q);
    assert!(dx[0].abs() < 1e-15);
    assert!((dx[1] / r2.sqrt() - 2.0 * PI / Bautin::cycle_period(&q, r2)).abs() < 1e-14);
}

#[test]
fn delay_closed_forms_solve_their_equations() {
    for (a, tau) in [(1.0, 1.0), (2.0, 0.5)] {
        for k in -3..=3 {
            let l = LinearDelay::root(a, tau, k);
            assert!(
                (l + a * (-l * tau).exp()).norm() < 1e-12,
                "a = {a}, k = {k}"
            );
        }
        let l = C::new(0.0, PI / (2.0 * tau));
        assert!((l + LinearDelay::hopf_a(tau) * (-l * tau).exp()).norm() < 1e-14);
    }
    assert!((Growth::RATE - (-Growth::RATE).exp()).abs() < 1e-15);
    // Wright's linearisation λ = −α e^{−λ} at the Hopf point
    let l = C::new(0.0, Wright::HOPF_OMEGA);
    assert!((l + Wright::HOPF_ALPHA * (-l).exp()).norm() < 1e-15);
}

#[test]
fn exact_solutions_solve_their_odes() {
    let h = 1e-6;
    for t in [0.3, 1.7] {
        let x0 = [1.0, 2.0];
        let (a, b) = (
            TriangularLinear::exact(t + h, x0),
            TriangularLinear::exact(t - h, x0),
        );
        let dx = rhs(&TriangularLinear, &TriangularLinear::exact(t, x0), &[]);
        for i in 0..2 {
            assert!(((a[i] - b[i]) / (2.0 * h) - dx[i]).abs() < 1e-8);
        }
        let (a, b) = (
            HarmonicOscillator::exact(2.0, t + h),
            HarmonicOscillator::exact(2.0, t - h),
        );
        let dx = rhs(
            &HarmonicOscillator,
            &HarmonicOscillator::exact(2.0, t),
            &[2.0],
        );
        assert!(((a[1] - b[1]) / (2.0 * h) - dx[1]).abs() < 1e-7);
        let (a, b) = (Parabola::exact(t + h, 0.5), Parabola::exact(t - h, 0.5));
        let dx = rhs(&Parabola, &Parabola::exact(t, 0.5), &[]);
        assert!(((a[1] - b[1]) / (2.0 * h) - dx[1]).abs() < 1e-8);
    }
}

#[test]
fn impact_closed_forms_are_consistent() {
    // the vibrating table's period-one orbit is a fixed point of its exact impact map
    let p = [9.81, 0.5, 0.1, 2.0 * PI * 5.0];
    let (th0, v0) = VibratingTableBall::period_one_orbit(&p);
    let (th1, v1) = VibratingTableBall::next_impact(&p, th0, v0, 2.0 * PI / p[3]);
    assert!((th1 - 2.0 * PI - th0).abs() < 1e-10 && (v1 - v0).abs() < 1e-10);
    // the stop oscillator's orbits return to the stop after one forcing period
    let q = [0.1, 0.8, 1.0, 0.8];
    let t = 2.0 * PI / q[1];
    for (phi, v) in ImpactOscillator::one_impact_orbits(&q) {
        assert!((ImpactOscillator::lift(&q, phi, v, t) - q[2]).abs() < 1e-10);
    }
    let s = [0.8, 0.5, 1.0];
    assert!((StickingStop::period(&s) - 7.5f64.sqrt() * 2.6).abs() < 1e-14);
    assert!(
        (BouncingBall::accumulation_time(9.81, 0.5, 1.0) - 3.0 * (2.0 / 9.81f64).sqrt()).abs()
            < 1e-14
    );
}
