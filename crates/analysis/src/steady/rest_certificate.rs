//! A proof that a run of the vessel–valve model has come to rest: a quadratic Lyapunov function
//! of the linearisation (Eq 17) with a bound on the nonlinear remainder of Eq 13.
//!
//! With `u = x − x*` the vector field is `u' = A u + R(u)`, `A` the Jacobian of Eq 17 and
//! `R = (0, 0, R₃)` the remainder of the flow term `β(q − y1 √y3)` of Eq 13:
//!
//! `R₃ = −β [ y1* (√(y3* + u3) − s − u3/(2s)) + u1 (√(y3* + u3) − s) ]`, `s = √y3*`.
//!
//! Taylor's theorem on `√·` gives, on a ball `|u| ≤ r` with `y3 ≥ m = y3* − r`,
//! `|R(u)| ≤ K |u|²` with `K = β (y1* / (8 m^{3/2}) + 1 / (4 √m))` (using `|u1 u3| ≤ |u|²/2`).
//!
//! When the equilibrium is linearly stable (Eq 19), the Lyapunov equation `AᵀP + PA = −I` has a
//! symmetric positive definite solution `P` (Lyapunov's theorem), and `V(u) = uᵀPu` satisfies
//! `V' = −|u|² + 2uᵀP R(u) ≤ −|u|² (1 − 2 λ_max(P) K |u|)`. Take
//! `r = min(rest_tol/2, y1*/2, y3*/2, 1/(4 λ_max K))` (so that `m ≥ y3*/2` may be used in `K`;
//! half of `rest_tol` leaves the integration error, ≲ atol, a margin of five orders):
//! on the ball `V' ≤ −|u|²/2 < 0`. The level set `{V ≤ c}` with `c = λ_min(P) r²` lies in the
//! ball, so a state in free flight with `V(u) ≤ c` stays in it for all later time: within
//! `r < rest_tol` of `x*`, with `y1 ≥ y1*/2 > 0` (no impact), converging to `x*`. Rule 1 of the
//! classification (no impact, within `rest_tol` in the whole window) then holds on every window
//! that starts after that time, and on one that started before if it held there so far.

use prv_model::closed_form::vessel_valve::Linearisation;
use prv_model::ValvePoint;

/// The certificate of rest at one valve point: `P`, the level `c` and the equilibrium.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RestCertificate {
    x_eq: [f64; 3],
    p: [[f64; 3]; 3],
    level: f64,
    radius: f64,
}

impl RestCertificate {
    /// The certificate at the point for the rest tolerance, or `None` when the equilibrium is
    /// not linearly stable (no positive definite solution of the Lyapunov equation) or `P` is
    /// too ill-conditioned for its eigenvalues to be trusted.
    pub(crate) fn new(point: &ValvePoint, rest_tol: f64) -> Option<Self> {
        let lin = Linearisation::new(point).ok()?;
        let eq = lin.equilibrium;
        let p = lyapunov(&lin.jacobian(point.zeta()))?;
        let [l_min, _, l_max] = symmetric_eigenvalues(&p);
        if !(l_min > 1e-10 * l_max && l_max.is_finite()) {
            return None;
        }
        let m = 0.5 * eq.y3;
        let k = lin.beta * (eq.y1 / (8.0 * m * m.sqrt()) + 0.25 / m.sqrt());
        let radius = (0.5 * rest_tol)
            .min(0.5 * eq.y1)
            .min(0.5 * eq.y3)
            .min(0.25 / (l_max * k));
        let level = l_min * radius * radius;
        (level > 0.0 && level.is_finite()).then_some(RestCertificate {
            x_eq: [eq.y1, eq.y2, eq.y3],
            p,
            level,
            radius,
        })
    }

    /// `V(x − x*) = (x − x*)ᵀ P (x − x*)`.
    pub(crate) fn lyapunov_value(&self, x: &[f64]) -> f64 {
        let u = [
            x[0] - self.x_eq[0],
            x[1] - self.x_eq[1],
            x[2] - self.x_eq[2],
        ];
        (0..3)
            .map(|i| u[i] * (0..3).map(|j| self.p[i][j] * u[j]).sum::<f64>())
            .sum()
    }

    /// Whether a free-flight state at `x` is certified to stay within the radius of `x*` for
    /// all later time.
    pub(crate) fn holds(&self, x: &[f64]) -> bool {
        self.lyapunov_value(x) <= self.level
    }

    /// The radius `r ≤ rest_tol` of the ball the certified states never leave.
    #[cfg(test)]
    fn radius(&self) -> f64 {
        self.radius
    }
}

/// The symmetric solution of `AᵀP + PA = −I` (6 unknowns `P_ij`, i ≤ j), by Gaussian
/// elimination with partial pivoting; `None` if the system is singular (A has eigenvalues
/// `λ_i + λ_j = 0`).
fn lyapunov(a: &[[f64; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    const PAIRS: [(usize, usize); 6] = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];
    let unknown = |i: usize, j: usize| {
        let (i, j) = (i.min(j), i.max(j));
        PAIRS.iter().position(|&pq| pq == (i, j)).unwrap_or(0)
    };
    let mut m = [[0.0; 7]; 6];
    for (row, &(i, j)) in PAIRS.iter().enumerate() {
        // (AᵀP + PA)_ij = Σ_k A_ki P_kj + Σ_k P_ik A_kj
        for k in 0..3 {
            m[row][unknown(k, j)] += a[k][i];
            m[row][unknown(i, k)] += a[k][j];
        }
        m[row][6] = if i == j { -1.0 } else { 0.0 };
    }
    for col in 0..6 {
        let piv = (col..6).max_by(|&r, &s| m[r][col].abs().total_cmp(&m[s][col].abs()))?;
        if !(m[piv][col].abs() > 0.0) {
            return None;
        }
        m.swap(col, piv);
        let pivot_row = m[col];
        for row in m.iter_mut().skip(col + 1) {
            let f = row[col] / pivot_row[col];
            for (x, p) in row[col..].iter_mut().zip(&pivot_row[col..]) {
                *x -= f * p;
            }
        }
    }
    let mut sol = [0.0; 6];
    for r in (0..6).rev() {
        let s: f64 = (r + 1..6).map(|c| m[r][c] * sol[c]).sum();
        sol[r] = (m[r][6] - s) / m[r][r];
    }
    let mut p = [[0.0; 3]; 3];
    for (k, &(i, j)) in PAIRS.iter().enumerate() {
        p[i][j] = sol[k];
        p[j][i] = sol[k];
    }
    p.iter().flatten().all(|v| v.is_finite()).then_some(p)
}

/// The eigenvalues of a symmetric 3 × 3 matrix in ascending order (the trigonometric solution
/// of the characteristic cubic, Smith 1961).
fn symmetric_eigenvalues(p: &[[f64; 3]; 3]) -> [f64; 3] {
    let off = p[0][1].powi(2) + p[0][2].powi(2) + p[1][2].powi(2);
    let mean = (p[0][0] + p[1][1] + p[2][2]) / 3.0;
    let diag = (0..3).map(|i| (p[i][i] - mean).powi(2)).sum::<f64>();
    let scale = ((diag + 2.0 * off) / 6.0).sqrt();
    if !(scale > 0.0) {
        return [mean; 3];
    }
    let b: Vec<f64> = (0..3)
        .flat_map(|i| (0..3).map(move |j| (i, j)))
        .map(|(i, j)| (p[i][j] - if i == j { mean } else { 0.0 }) / scale)
        .collect();
    let det = b[0] * (b[4] * b[8] - b[5] * b[7]) - b[1] * (b[3] * b[8] - b[5] * b[6])
        + b[2] * (b[3] * b[7] - b[4] * b[6]);
    let phi = (0.5 * det).clamp(-1.0, 1.0).acos() / 3.0;
    let two_pi_3 = 2.0 * std::f64::consts::PI / 3.0;
    let largest = mean + 2.0 * scale * phi.cos();
    let smallest = mean + 2.0 * scale * (phi + two_pi_3).cos();
    [smallest, 3.0 * mean - largest - smallest, largest]
}

#[cfg(test)]
mod tests {
    use super::*;
    use prv_integrate::{solve_hybrid, EventOptions, Ivp, Method, NoObserver, SolverOptions};
    use prv_model::closed_form::vessel_valve::linear_stability;
    use prv_model::VesselValve;

    #[test]
    fn lyapunov_solution_and_eigenvalues_against_their_definitions() {
        let point = ValvePoint::from_vector([0.39, 3.0, 12.0, 8.0]).unwrap();
        let lin = Linearisation::new(&point).unwrap();
        let a = lin.jacobian(0.39);
        let p = lyapunov(&a).unwrap();
        for i in 0..3 {
            for j in 0..3 {
                let lhs: f64 = (0..3).map(|k| a[k][i] * p[k][j] + p[i][k] * a[k][j]).sum();
                let want = if i == j { -1.0 } else { 0.0 };
                assert!((lhs - want).abs() < 1e-12, "({i},{j}): {lhs}");
            }
        }
        // the eigenvalues: trace, and det(P − λI) = 0 at each
        let ev = symmetric_eigenvalues(&p);
        let trace = p[0][0] + p[1][1] + p[2][2];
        assert!((ev.iter().sum::<f64>() - trace).abs() < 1e-12 * trace.abs());
        for l in ev {
            let q = |i: usize, j: usize| p[i][j] - if i == j { l } else { 0.0 };
            let det = q(0, 0) * (q(1, 1) * q(2, 2) - q(1, 2) * q(2, 1))
                - q(0, 1) * (q(1, 0) * q(2, 2) - q(1, 2) * q(2, 0))
                + q(0, 2) * (q(1, 0) * q(2, 1) - q(1, 1) * q(2, 0));
            assert!(det.abs() < 1e-9 * ev[2].powi(3), "{l}: {det}");
        }
        assert!(ev[0] > 0.0 && ev[0] <= ev[1] && ev[1] <= ev[2]);
    }

    #[test]
    fn certified_states_stay_within_the_radius_in_a_direct_simulation() {
        let m = VesselValve::default();
        for (beta, q) in [(12.0, 8.0), (0.4, 2.0), (6.0, 11.0), (15.0, 12.0)] {
            let point = ValvePoint::from_vector([0.39, 3.0, beta, q]).unwrap();
            assert!(linear_stability(&point).unwrap().stable);
            let cert = RestCertificate::new(&point, 1e-6).unwrap();
            // states just inside the boundary V = c along each coordinate and a mixed direction
            for dir in [
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
                [1.0, -1.0, 1.0],
            ] {
                let unit = cert.lyapunov_value(&[
                    cert.x_eq[0] + dir[0],
                    cert.x_eq[1] + dir[1],
                    cert.x_eq[2] + dir[2],
                ]);
                let scale = (0.999 * cert.level / unit).sqrt();
                let x0: Vec<f64> = (0..3).map(|i| cert.x_eq[i] + scale * dir[i]).collect();
                assert!(cert.holds(&x0));
                let opts = SolverOptions::with(Method::Dop853, 1e-13, 1e-18);
                let p = VesselValve::parameters(&point);
                let tr = solve_hybrid(
                    &Ivp::new(&m, &p, &x0, (0.0, 200.0)),
                    &opts,
                    &EventOptions::default(),
                    &mut NoObserver,
                )
                .unwrap();
                assert!(tr.events.is_empty());
                let dense = tr.dense.as_ref().unwrap();
                let mut x = [0.0; 3];
                let mut v_prev = f64::INFINITY;
                for k in 0..=2000 {
                    dense.eval(0.1 * k as f64, &mut x).unwrap();
                    let d = (0..3)
                        .map(|i| (x[i] - cert.x_eq[i]).powi(2))
                        .sum::<f64>()
                        .sqrt();
                    assert!(d <= cert.radius(), "beta {beta} q {q}: {d}");
                    // V decreases (while u is far above the integration error)
                    let v = cert.lyapunov_value(&x);
                    if d > 1e-8 {
                        assert!(v <= v_prev * (1.0 + 1e-4), "V grows: {v} > {v_prev}");
                    }
                    v_prev = v;
                }
            }
        }
    }

    #[test]
    fn no_certificate_at_an_unstable_equilibrium() {
        // β = 12, q = 4 at ζ = 0.39 is below the Hopf point: linearly unstable
        let point = ValvePoint::from_vector([0.39, 3.0, 12.0, 4.0]).unwrap();
        assert!(!linear_stability(&point).unwrap().stable);
        assert!(RestCertificate::new(&point, 1e-6).is_none());
    }
}
