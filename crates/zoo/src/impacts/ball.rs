//! The bouncing ball: on a fixed floor (with the accumulation of impacts and a resting mode),
//! and on a vibrating table (period-one orbits and the exact impact map).

use prv_model::{Crossing, EventSpec, Hybrid, HybridVectorField, Parameterised};

/// Bouncing ball (y, v), p = [g, e]: mode 0 flight with the impact event y falling, reset
/// v ← −e v; mode 1 rest (accumulation limit), no events.
#[derive(Debug, Clone, Copy)]
pub struct BouncingBall;
const FLOOR_EVENTS: [EventSpec; 1] = [EventSpec {
    name: "impact",
    direction: Crossing::Falling,
}];
impl Parameterised for BouncingBall {
    fn parameter_names(&self) -> &[&'static str] {
        &["g", "e"]
    }
}
impl Hybrid for BouncingBall {
    fn modes(&self) -> &[&'static str] {
        &["flight", "rest"]
    }
    fn initial_mode(&self, _x: &[f64], _xd: &[f64], _p: &[f64]) -> usize {
        0
    }
    fn events(&self, mode: usize) -> &[EventSpec] {
        if mode == 0 {
            &FLOOR_EVENTS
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
impl HybridVectorField for BouncingBall {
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

impl BouncingBall {
    /// Dropped from rest at height `y0`: the time of the first impact `t₁ = √(2y₀/g)` and the
    /// accumulation time of the impacts `t∞ = t₁ + 2g t₁ e / (g(1 − e))` (a geometric series of
    /// flights of ratio e).
    pub fn accumulation_time(g: f64, e: f64, y0: f64) -> f64 {
        let t1 = (2.0 * y0 / g).sqrt();
        t1 + 2.0 * g * t1 * e / (g * (1.0 - e))
    }
}

/// Bouncing ball on a table s(t) = A sin θ, θ' = ω; state (x, v, θ), p = [g, e, A, ω]; impact
/// when x − A sin θ falls through 0; v⁺ = (1 + e) A ω cos θ − e v⁻, θ⁺ = θ − 2π (a period-1
/// orbit spans one forcing period).
#[derive(Debug, Clone, Copy)]
pub struct VibratingTableBall;
const TABLE_EVENTS: [EventSpec; 1] = [EventSpec {
    name: "impact",
    direction: Crossing::Falling,
}];
impl Parameterised for VibratingTableBall {
    fn parameter_names(&self) -> &[&'static str] {
        &["g", "e", "A", "omega"]
    }
}
impl Hybrid for VibratingTableBall {
    fn modes(&self) -> &[&'static str] {
        &["flight"]
    }
    fn initial_mode(&self, _: &[f64], _: &[f64], _: &[f64]) -> usize {
        0
    }
    fn events(&self, _: usize) -> &[EventSpec] {
        &TABLE_EVENTS
    }
    fn event_value(&self, _: usize, _: usize, x: &[f64], _: &[f64], p: &[f64]) -> f64 {
        x[0] - p[2] * x[2].sin()
    }
    fn reset(&self, _: usize, _: usize, x: &mut [f64], _: &[f64], p: &[f64]) -> usize {
        x[1] = (1.0 + p[1]) * p[2] * p[3] * x[2].cos() - p[1] * x[1];
        // the phase lives on a circle: one forcing period per impact is wrapped back
        x[2] -= 2.0 * std::f64::consts::PI;
        0
    }
}
impl HybridVectorField for VibratingTableBall {
    fn dim(&self) -> usize {
        3
    }
    fn mode_rhs(&self, _: usize, x: &[f64], p: &[f64], dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = -p[0];
        dx[2] = p[3];
    }
}

impl VibratingTableBall {
    /// The period-one orbit with sin θ₀ < 0 (the stable one for small A): impact phase θ₀ and
    /// take-off speed v⁺, from `v⁺ = gT/2` and `cos θ₀ = gT(1 − e) / (2(1 + e) A ω)`,
    /// `T = 2π/ω`.
    pub fn period_one_orbit(p: &[f64]) -> (f64, f64) {
        let t = 2.0 * std::f64::consts::PI / p[3];
        let c = p[0] * t * (1.0 - p[1]) / (2.0 * (1.0 + p[1]) * p[2] * p[3]);
        (-c.acos(), p[0] * t / 2.0)
    }

    /// The exact next-impact map of the ball in (θ, v⁺) from (θ, v⁺): the flight is a parabola and
    /// the impact time solves A sin θ + v τ − g τ²/2 = A sin(θ + ωτ) (Newton from `tau0`).
    pub fn next_impact(p: &[f64], th: f64, v: f64, tau0: f64) -> (f64, f64) {
        let (g, e, a, w) = (p[0], p[1], p[2], p[3]);
        let mut tau = tau0;
        for _ in 0..60 {
            let f = a * th.sin() + v * tau - 0.5 * g * tau * tau - a * (th + w * tau).sin();
            let df = v - g * tau - a * w * (th + w * tau).cos();
            let d = f / df;
            tau -= d;
            if d.abs() < 1e-15 {
                break;
            }
        }
        let th1 = th + w * tau;
        let vm = v - g * tau;
        (th1, (1.0 + e) * a * w * th1.cos() - e * vm)
    }
}
