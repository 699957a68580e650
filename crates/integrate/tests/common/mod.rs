//! Test models with exact solutions (shared by the integration tests).
#![allow(dead_code)]

use prv_model::{Crossing, EventSpec, Hybrid, HybridVectorField, Parameterised, VectorField};

/// x'' = −ω² x as (x, v); exact: x = cos ωt, v = −ω sin ωt from (1, 0).
pub struct Oscillator;
impl Parameterised for Oscillator {
    fn parameter_names(&self) -> &[&'static str] {
        &["omega"]
    }
}
impl VectorField for Oscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, x: &[f64], p: &[f64], dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = -p[0] * p[0] * x[0];
    }
}

/// x1' = −x1/2 + x2, x2' = −2 x2 (upper triangular linear system).
pub struct Linear;
impl Parameterised for Linear {
    fn parameter_names(&self) -> &[&'static str] {
        &[]
    }
}
impl VectorField for Linear {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, x: &[f64], _p: &[f64], dx: &mut [f64]) {
        dx[0] = -0.5 * x[0] + x[1];
        dx[1] = -2.0 * x[1];
    }
}

pub fn linear_exact(t: f64, x0: [f64; 2]) -> [f64; 2] {
    let c = x0[1] / 1.5;
    [
        (x0[0] + c) * (-0.5 * t).exp() - c * (-2.0 * t).exp(),
        x0[1] * (-2.0 * t).exp(),
    ]
}

/// (s, y) with s' = 1, y' = 2(s − 1): y(t) = (t − 1)² + y(0) − 1 (a parabola with a shallow dip).
pub struct Parabola;
impl Parameterised for Parabola {
    fn parameter_names(&self) -> &[&'static str] {
        &[]
    }
}
impl VectorField for Parabola {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, x: &[f64], _p: &[f64], dx: &mut [f64]) {
        dx[0] = 1.0;
        dx[1] = 2.0 * (x[0] - 1.0);
    }
}

/// Bouncing ball (y, v), p = [g, e]: mode 0 flight with the impact event y falling, reset
/// v ← −e v; mode 1 rest (accumulation limit), no events.
pub struct Ball;
const BALL_EVENTS: [EventSpec; 1] = [EventSpec {
    name: "impact",
    direction: Crossing::Falling,
}];
impl Parameterised for Ball {
    fn parameter_names(&self) -> &[&'static str] {
        &["g", "e"]
    }
}
impl Hybrid for Ball {
    fn modes(&self) -> &[&'static str] {
        &["flight", "rest"]
    }
    fn initial_mode(&self, _x: &[f64], _xd: &[f64], _p: &[f64]) -> usize {
        0
    }
    fn events(&self, mode: usize) -> &[EventSpec] {
        if mode == 0 {
            &BALL_EVENTS
        } else {
            &[]
        }
    }
    fn event_value(&self, _mode: usize, _event: usize, x: &[f64], _xd: &[f64], _p: &[f64]) -> f64 {
        x[0]
    }
    fn reset(&self, _mode: usize, _event: usize, x: &mut [f64], _xd: &[f64], p: &[f64]) -> usize {
        x[0] = 0.0;
        x[1] *= -p[1];
        0
    }
    fn accumulation(
        &self,
        _mode: usize,
        _event: usize,
        x: &mut [f64],
        _xd: &[f64],
        _p: &[f64],
    ) -> Option<usize> {
        x[0] = 0.0;
        x[1] = 0.0;
        Some(1)
    }
}
impl HybridVectorField for Ball {
    fn dim(&self) -> usize {
        2
    }
    fn mode_rhs(&self, mode: usize, x: &[f64], p: &[f64], dx: &mut [f64]) {
        if mode == 0 {
            dx[0] = x[1];
            dx[1] = -p[0];
        } else {
            dx[0] = 0.0;
            dx[1] = 0.0;
        }
    }
}

/// Least-squares slope of log(err) against log(h).
pub fn fitted_order(hs: &[f64], errs: &[f64]) -> f64 {
    let xs: Vec<f64> = hs.iter().map(|h| h.ln()).collect();
    let ys: Vec<f64> = errs.iter().map(|e| e.ln()).collect();
    let n = xs.len() as f64;
    let mx = xs.iter().sum::<f64>() / n;
    let my = ys.iter().sum::<f64>() / n;
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx).powi(2)).sum();
    sxy / sxx
}
