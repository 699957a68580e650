//! The state a whole run would have ended in, after an early end
//! ([`SteadyOptions::hand_on_end_state`](super::SteadyOptions::hand_on_end_state)).
//!
//! A sweep starts each point from the end state of the point before it, so an early end that
//! hands on the state at the time it stopped changes where the next point starts (in phase
//! along a periodic motion, or by the remaining decay at rest). Once the class is decided at
//! time `t_c` of a run that would have lasted to `t_end`:
//!
//! * **periodic** (chatter or oscillation, period `P` confirmed): on the attracting orbit the
//!   state at `t_end` is the state at `t_c + ((t_end − t_c) mod P)`, so only that remaining
//!   phase (less than one period) is integrated. Its difference from the whole run's end
//!   state is the phase error `N δP` over the `N = ⌊(t_end − t_c)/P⌋` skipped periods (`δP` the
//!   error of the measured period, from the located return times) plus the part of the
//!   transverse transient that the whole run would still have damped, both bounded by the
//!   tolerance the period was confirmed to;
//! * **rest** (rule 1, by the certificate or repeated returns at rest): with `u = x − x*` the
//!   linear flow of Eq 17, `u(t_end) = exp(A (t_end − t_c)) u(t_c)`, whose difference from the
//!   nonlinear flow is bounded by `K |u|² / λ` (the remainder of
//!   `steady::rest_certificate`; `|u| ≤ rest_tol`), far below the integration tolerance.

use prv_integrate::{solve_hybrid, EventOptions, Ivp, NoObserver, SolverOptions, Stats};
use prv_model::closed_form::vessel_valve::Linearisation;
use prv_model::{ModelError, ValvePoint, VesselValve};

/// The remaining phase `(t_end − t_c) mod P` of a periodic motion decided at `t_c` (0 when
/// the run reached its end).
pub(super) fn remaining_phase(t_c: f64, t_end: f64, period: f64) -> f64 {
    let r = (t_end - t_c).max(0.0);
    r - (r / period).floor() * period
}

/// Integrates the model from `(t_c, x, mode)` over the remaining phase `dt` (less than a
/// period) with the run's solver options: the state and mode the whole run would have ended
/// in on the periodic orbit, with the integrator's work.
pub(super) fn periodic_end_state(
    model: &VesselValve,
    p: &[f64; 4],
    start: ([f64; 3], usize, f64),
    dt: f64,
    so: &SolverOptions,
) -> Result<([f64; 3], usize, Stats), prv_integrate::IntegrateError> {
    let (x, mode, t_c) = start;
    if !(dt > 0.0) {
        return Ok((x, mode, Stats::default()));
    }
    let tr = solve_hybrid(
        &Ivp::new(model, p, &x, (t_c, t_c + dt)).with_mode(Some(mode)),
        so,
        &EventOptions::default(),
        &mut NoObserver,
    )?;
    let x1 = [tr.x_final[0], tr.x_final[1], tr.x_final[2]];
    Ok((x1, tr.mode_final, tr.stats))
}

/// The state of a run at rest `dt` after `x`: `x* + exp(A dt)(x − x*)` with `A` the Jacobian
/// of Eq 17 at the point.
pub(super) fn rest_end_state(
    point: &ValvePoint,
    x: [f64; 3],
    dt: f64,
) -> Result<[f64; 3], ModelError> {
    let lin = Linearisation::new(point)?;
    let eq = lin.equilibrium;
    let x_eq = [eq.y1, eq.y2, eq.y3];
    let e = expm(&lin.jacobian(point.zeta()), dt.max(0.0));
    let u: [f64; 3] = std::array::from_fn(|i| x[i] - x_eq[i]);
    Ok(std::array::from_fn(|i| {
        x_eq[i] + (0..3).map(|j| e[i][j] * u[j]).sum::<f64>()
    }))
}

type M3 = [[f64; 3]; 3];

fn mul(a: &M3, b: &M3) -> M3 {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

/// `exp(A t)` by scaling and squaring: `exp(B)^(2^s)` with `B = A t / 2^s`, `‖B‖∞ ≤ 1/2`, and
/// the Taylor series of `exp(B)` to degree 18 (remainder below `0.5¹⁹/19! < 1e-22`).
fn expm(a: &M3, t: f64) -> M3 {
    let norm = a
        .iter()
        .map(|r| r.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
        * t;
    let s = if norm > 0.5 {
        (norm / 0.5).log2().ceil() as i32
    } else {
        0
    };
    let scale = t / 2f64.powi(s);
    let b: M3 = std::array::from_fn(|i| std::array::from_fn(|j| a[i][j] * scale));
    let identity: M3 = std::array::from_fn(|i| std::array::from_fn(|j| f64::from(i == j)));
    let mut sum = identity;
    let mut term = identity;
    for k in 1..=18 {
        // term = B^k / k!
        term = mul(&term, &b);
        for (row, srow) in term.iter_mut().zip(sum.iter_mut()) {
            for (tv, v) in row.iter_mut().zip(srow.iter_mut()) {
                *tv /= f64::from(k);
                *v += *tv;
            }
        }
    }
    for _ in 0..s {
        sum = mul(&sum, &sum);
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `exp(A t)` of a rotation–decay block against its closed form
    /// `e^{−at} [[cos ωt, sin ωt], [−sin ωt, cos ωt]]`, and of a diagonal entry `e^{−ct}`.
    #[test]
    fn expm_matches_the_closed_form_of_a_damped_rotation() {
        let (a, w, c, t) = (0.3, 1.7, 0.05, 37.0);
        let m = [[-a, w, 0.0], [-w, -a, 0.0], [0.0, 0.0, -c]];
        let e = expm(&m, t);
        let d = (-a * t).exp();
        let want = [
            [d * (w * t).cos(), d * (w * t).sin(), 0.0],
            [-d * (w * t).sin(), d * (w * t).cos(), 0.0],
            [0.0, 0.0, (-c * t).exp()],
        ];
        for i in 0..3 {
            for j in 0..3 {
                assert!((e[i][j] - want[i][j]).abs() < 1e-13, "{i}{j}: {e:?}");
            }
        }
    }

    #[test]
    fn remaining_phase_is_the_time_to_the_end_modulo_the_period() {
        assert!((remaining_phase(100.0, 1000.0, 7.0) - 900.0 % 7.0).abs() < 1e-12);
        assert_eq!(remaining_phase(1000.0, 1000.0, 7.0), 0.0);
    }
}
