//! The linearly implicit Rosenbrock 2(3) pair of Shampine & Reichelt (MATLAB's `ode23s`;
//! built on Wolfbrandt's W-method, Hairer–Wanner II, Sec. IV.7): L-stable, with its
//! 2nd-order continuous extension. The Jacobian is formed by forward differences once per step
//! and the W-matrix `I − γhJ` is LU-factorised once per step.

use super::{scale, Stages};

/// d = 1/(2 + √2) of the Rosenbrock 2(3) pair.
const ROS_D: f64 = 0.292_893_218_813_452_5;
/// e32 = 6 + √2.
const ROS_E32: f64 = 7.414_213_562_373_095;

/// LU factorisation with partial pivoting in place (row-major n × n); `false` when a pivot
/// vanishes or is not finite (the step is then rejected).
fn lu_factor(a: &mut [f64], piv: &mut [usize], n: usize) -> bool {
    let scale = a.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    for c in 0..n {
        let mut p = c;
        for r in c + 1..n {
            if a[r * n + c].abs() > a[p * n + c].abs() {
                p = r;
            }
        }
        let pv = a[p * n + c];
        if !(pv.abs() > f64::EPSILON * scale * n as f64) || !pv.is_finite() {
            return false;
        }
        piv[c] = p;
        if p != c {
            for j in 0..n {
                a.swap(p * n + j, c * n + j);
            }
        }
        for r in c + 1..n {
            let fac = a[r * n + c] / a[c * n + c];
            a[r * n + c] = fac;
            for j in c + 1..n {
                a[r * n + j] -= fac * a[c * n + j];
            }
        }
    }
    true
}

/// Solves with the factors of [`lu_factor`], `b` overwritten by the solution.
fn lu_solve(a: &[f64], piv: &[usize], n: usize, b: &mut [f64]) {
    for c in 0..n {
        b.swap(c, piv[c]);
    }
    for i in 0..n {
        let mut s = b[i];
        for j in 0..i {
            s -= a[i * n + j] * b[j];
        }
        b[i] = s;
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for j in i + 1..n {
            s -= a[i * n + j] * b[j];
        }
        b[i] = s / a[i * n + i];
    }
}

impl Stages {
    /// One step of the Rosenbrock 2(3) pair (Shampine & Reichelt 1997, Eqs. (5)–(6)):
    ///
    /// ```text
    /// W = I − h d J,  d = 1/(2 + √2),  e32 = 6 + √2,  T ≈ ∂f/∂t
    /// W k1 = F0 + h d T
    /// F1 = f(t + h/2, y + h k1/2);     W (k2 − k1) = F1 − k1
    /// y1 = y + h k2;  F2 = f(t + h, y1)
    /// W k3 = F2 − e32 (k2 − F1) − 2 (k1 − F0) + h d T
    /// err = h (k1 − 2 k2 + k3)/6
    /// ```
    ///
    /// Slots: 0 = F0, 1 = k1, 2 = F1, 3 = k2, 4 = F2 (FSAL), 5 = k3, 6 = scratch.
    pub(super) fn step_ros23<F, E>(
        &mut self,
        f: &mut F,
        t: f64,
        y: &[f64],
        h: f64,
        rtol: f64,
        atol: f64,
    ) -> Result<f64, E>
    where
        F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), E>,
    {
        let n = self.n;
        let d = ROS_D;
        // forward-difference Jacobian (column j) and time derivative, into jac and slot 6
        for j in 0..n {
            self.ytmp.copy_from_slice(y);
            let del = f64::EPSILON.sqrt() * y[j].abs().max(1e-5);
            self.ytmp[j] += del;
            self.eval_stage(f, t, 6)?;
            for i in 0..n {
                self.jac[i * n + j] = (self.k[6 * n + i] - self.k[i]) / del;
            }
        }
        let del_t = (f64::EPSILON * t.abs().max(1.0)).sqrt() * 1e-2;
        self.ytmp.copy_from_slice(y);
        self.eval_stage(f, t + del_t, 6)?;
        for i in 0..n {
            self.k[6 * n + i] = (self.k[6 * n + i] - self.k[i]) / del_t;
        }
        self.jacobians += 1;
        // W = I − h d J, factorised in place
        for i in 0..n {
            for j in 0..n {
                self.jac[i * n + j] *= -h * d;
            }
            self.jac[i * n + i] += 1.0;
        }
        if !lu_factor(&mut self.jac, &mut self.piv, n) {
            return Ok(f64::INFINITY);
        }
        // k1
        for i in 0..n {
            self.k[n + i] = self.k[i] + h * d * self.k[6 * n + i];
        }
        lu_solve(&self.jac, &self.piv, n, &mut self.k[n..2 * n]);
        // F1
        for i in 0..n {
            self.ytmp[i] = y[i] + 0.5 * h * self.k[n + i];
        }
        self.eval_stage(f, t + 0.5 * h, 2)?;
        // k2
        for i in 0..n {
            self.k[3 * n + i] = self.k[2 * n + i] - self.k[n + i];
        }
        lu_solve(&self.jac, &self.piv, n, &mut self.k[3 * n..4 * n]);
        for i in 0..n {
            self.k[3 * n + i] += self.k[n + i];
            self.ynew[i] = y[i] + h * self.k[3 * n + i];
        }
        self.ytmp.copy_from_slice(&self.ynew);
        self.eval_stage(f, t + h, 4)?;
        // k3
        for i in 0..n {
            let k = &self.k;
            self.k[5 * n + i] =
                k[4 * n + i] - ROS_E32 * (k[3 * n + i] - k[2 * n + i]) - 2.0 * (k[n + i] - k[i])
                    + h * d * k[6 * n + i];
        }
        lu_solve(&self.jac, &self.piv, n, &mut self.k[5 * n..6 * n]);
        let mut sum = 0.0;
        for i in 0..n {
            let k = &self.k;
            let e = h / 6.0 * (k[n + i] - 2.0 * k[3 * n + i] + k[5 * n + i]);
            let r = e / scale(atol, rtol, y[i], self.ynew[i]);
            sum += r * r;
        }
        Ok((sum / n as f64).sqrt())
    }

    /// The pair's own continuous extension (Shampine & Reichelt, Eq. (7)),
    /// `y(t + θh) = y + θ(h k2 + (1 − θ) h (k1 − k2)/(1 − 2d))`; it uses the W-filtered stages,
    /// not f-values, so it stays bounded on stiff components (a Hermite interpolant of f-values
    /// would amplify their errors by hS).
    pub(super) fn dense_ros23(&self, h: f64, out: &mut [f64]) {
        let n = self.n;
        let k = &self.k;
        for i in 0..n {
            out[i] = h * k[3 * n + i];
            out[n + i] = h * (k[n + i] - k[3 * n + i]) / (1.0 - 2.0 * ROS_D);
        }
    }
}
