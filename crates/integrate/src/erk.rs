//! Explicit embedded Runge–Kutta pairs with continuous extensions.
//!
//! * [`Method::Dopri5`] — Dormand–Prince 5(4), FSAL, with Shampine's/Hairer's 4th-order dense
//!   output (Hairer–Nørsett–Wanner I, Sec. II.4–II.6, Table 5.2 and Eq. (6.12); code `dopri5.f`).
//! * [`Method::Dop853`] — Dormand–Prince 8(5,3) with the 3rd/5th-order combined error estimate
//!   and the 7th-order dense output using three extra stages (Hairer–Nørsett–Wanner I,
//!   Sec. II.10; code `dop853.f`).
//!
//! The step-size controller is the PI controller of Hairer–Nørsett–Wanner I, Sec. II.4 (and
//! Hairer–Wanner II, Sec. IV.2), `h_new = h · fac · err^{-α} · err_old^{β}`.

use crate::dop853_coeffs as d8;

/// The explicit Runge–Kutta pair.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// Dormand–Prince 5(4) with FSAL and 4th-order dense output.
    #[default]
    Dopri5,
    /// Dormand–Prince 8(5,3) with 7th-order dense output.
    Dop853,
    /// Linearly implicit (stiff) Rosenbrock 2(3) pair of Shampine & Reichelt (MATLAB's
    /// `ode23s`; built on Wolfbrandt's W-method, Hairer–Wanner II, Sec. IV.7), L-stable,
    /// with its 2nd-order continuous extension. The Jacobian is formed by forward differences
    /// once per step and the W-matrix `I − γhJ` is LU-factorised once per step.
    Rosenbrock23,
}

impl Method {
    /// Classical order of the propagated solution.
    pub fn order(self) -> usize {
        match self {
            Method::Dopri5 => 5,
            Method::Dop853 => 8,
            Method::Rosenbrock23 => 2,
        }
    }

    /// Number of correction vectors `G_1 … G_m` of the continuous extension (see
    /// [`crate::dense`]).
    pub(crate) fn dense_terms(self) -> usize {
        match self {
            Method::Dopri5 => 4,
            Method::Dop853 => 7,
            Method::Rosenbrock23 => 2,
        }
    }

    fn stages_storage(self) -> usize {
        match self {
            Method::Dopri5 => 7,
            Method::Dop853 => d8::N_STAGES_EXTENDED,
            Method::Rosenbrock23 => 7,
        }
    }

    /// Index of the stage that holds `f(t + h, y_new)` (first-same-as-last).
    fn fsal_index(self) -> usize {
        match self {
            Method::Dopri5 => 6,
            Method::Dop853 => d8::N_STAGES,
            Method::Rosenbrock23 => 4,
        }
    }

    /// Default PI exponent β and the safety/limit factors of Hairer's codes.
    pub(crate) fn controller(self) -> (f64, f64, f64) {
        // (beta, fac_min, fac_max)
        match self {
            Method::Dopri5 => (0.04, 0.2, 10.0),
            Method::Dop853 => (0.0, 0.333, 6.0),
            Method::Rosenbrock23 => (0.0, 0.2, 5.0),
        }
    }

    /// Exponent α of the error in the controller for a given β.
    pub(crate) fn alpha(self, beta: f64) -> f64 {
        match self {
            Method::Dopri5 => 0.2 - 0.75 * beta,
            Method::Dop853 => 0.125 - 0.2 * beta,
            Method::Rosenbrock23 => 1.0 / 3.0 - 0.5 * beta,
        }
    }
}

// Dormand–Prince 5(4) (HNW I, Table II.5.2).
const C2: f64 = 0.2;
const C3: f64 = 0.3;
const C4: f64 = 0.8;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 0.2;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// dense output of dopri5 (HNW I, Eq. II.6.12 with Shampine's choice; `dopri5.f` CONTD5)
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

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

#[inline(always)]
fn combo_fixed<const N: usize>(yt: &mut [f64], y: &[f64], k: &[f64], h: f64, a: &[f64]) {
    let mut acc = [0.0; N];
    acc.copy_from_slice(&y[..N]);
    for (j, aj) in a.iter().enumerate() {
        if *aj != 0.0 {
            let ha = h * aj;
            let kj: &[f64] = &k[j * N..j * N + N];
            for i in 0..N {
                acc[i] += ha * kj[i];
            }
        }
    }
    yt[..N].copy_from_slice(&acc);
}

/// The DOP853 error sums `(Σ (err5_i/sk_i)², Σ (err3_i/sk_i)²)` for a fixed dimension.
#[inline(always)]
fn dp8_err_fixed<const N: usize>(
    k: &[f64],
    y: &[f64],
    ynew: &[f64],
    rtol: f64,
    atol: f64,
) -> (f64, f64) {
    let mut e5 = [0.0; N];
    let mut e3 = [0.0; N];
    for j in 0..=d8::N_STAGES {
        let (c5, c3) = (d8::E5[j], d8::E3[j]);
        if c5 == 0.0 && c3 == 0.0 {
            continue;
        }
        let kj: &[f64] = &k[j * N..j * N + N];
        for i in 0..N {
            e5[i] += c5 * kj[i];
            e3[i] += c3 * kj[i];
        }
    }
    let (mut s5, mut s3) = (0.0, 0.0);
    for i in 0..N {
        let sk = scale(atol, rtol, y[i], ynew[i]);
        s5 += (e5[i] / sk) * (e5[i] / sk);
        s3 += (e3[i] / sk) * (e3[i] / sk);
    }
    (s5, s3)
}

/// The stage machinery of one pair (explicit, or the linearly implicit Rosenbrock pair). `k` holds the stage derivatives back to back;
/// `k[0..n]` is `f(t, y)` at the start of the next step (FSAL).
#[derive(Debug, Clone)]
pub(crate) struct Erk {
    pub method: Method,
    pub n: usize,
    pub k: Vec<f64>,
    ytmp: Vec<f64>,
    pub ynew: Vec<f64>,
    pub evals: u64,
    /// Jacobian evaluations and LU factorisations (Rosenbrock only).
    pub jacobians: u64,
    jac: Vec<f64>,
    piv: Vec<usize>,
}

/// Weighted RMS norm scale `atol + rtol·max(|a|, |b|)`.
#[inline(always)]
fn scale(atol: f64, rtol: f64, a: f64, b: f64) -> f64 {
    atol + rtol * a.abs().max(b.abs())
}

impl Erk {
    pub fn new(method: Method, n: usize) -> Self {
        Erk {
            method,
            n,
            k: vec![0.0; method.stages_storage() * n],
            ytmp: vec![0.0; n],
            ynew: vec![0.0; n],
            evals: 0,
            jacobians: 0,
            jac: if method == Method::Rosenbrock23 {
                vec![0.0; n * n]
            } else {
                Vec::new()
            },
            piv: vec![0; n],
        }
    }

    /// `f(t, y)` into the FSAL slot.
    pub fn init<F, E>(&mut self, f: &mut F, t: f64, y: &[f64]) -> Result<(), E>
    where
        F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), E>,
    {
        self.evals += 1;
        let n = self.n;
        f(t, y, &mut self.k[..n])
    }

    /// Moves `f(t+h, y_new)` into the FSAL slot after an accepted step.
    pub fn accept_fsal(&mut self) {
        let n = self.n;
        let s = self.method.fsal_index();
        self.k.copy_within(s * n..(s + 1) * n, 0);
    }

    /// Attempts a step of size `h` from `(t, y)`; leaves the candidate in `ynew` and returns the
    /// scaled error norm (≤ 1 means acceptable). Non-finite values give `f64::INFINITY`.
    pub fn step<F, E>(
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
        let err = match self.method {
            Method::Dopri5 => self.step_dp5(f, t, y, h, rtol, atol)?,
            Method::Dop853 => self.step_dp8(f, t, y, h, rtol, atol)?,
            Method::Rosenbrock23 => self.step_ros23(f, t, y, h, rtol, atol)?,
        };
        Ok(
            if err.is_finite() && self.ynew.iter().all(|v| v.is_finite()) {
                err
            } else {
                f64::INFINITY
            },
        )
    }

    /// `ytmp = y + h Σ_j a_j k_j`, skipping zero coefficients; small dimensions are dispatched
    /// to fixed-size kernels (unrolled, no bounds checks in the inner loop).
    #[inline(always)]
    fn combo(&mut self, y: &[f64], h: f64, a: &[f64]) {
        let n = self.n;
        match n {
            1 => combo_fixed::<1>(&mut self.ytmp, y, &self.k, h, a),
            2 => combo_fixed::<2>(&mut self.ytmp, y, &self.k, h, a),
            3 => combo_fixed::<3>(&mut self.ytmp, y, &self.k, h, a),
            4 => combo_fixed::<4>(&mut self.ytmp, y, &self.k, h, a),
            _ => {
                let k = &self.k;
                let yt = &mut self.ytmp[..n];
                yt.copy_from_slice(&y[..n]);
                for (j, aj) in a.iter().enumerate() {
                    if *aj != 0.0 {
                        let ha = h * aj;
                        let kj = &k[j * n..(j + 1) * n];
                        for (o, kv) in yt.iter_mut().zip(kj) {
                            *o += ha * kv;
                        }
                    }
                }
            }
        }
    }

    #[inline(always)]
    fn eval_stage<F, E>(&mut self, f: &mut F, t: f64, s: usize) -> Result<(), E>
    where
        F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), E>,
    {
        let n = self.n;
        self.evals += 1;
        f(t, &self.ytmp, &mut self.k[s * n..(s + 1) * n])
    }

    fn step_dp5<F, E>(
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
        self.combo(y, h, &[A21]);
        self.eval_stage(f, t + C2 * h, 1)?;
        self.combo(y, h, &[A31, A32]);
        self.eval_stage(f, t + C3 * h, 2)?;
        self.combo(y, h, &[A41, A42, A43]);
        self.eval_stage(f, t + C4 * h, 3)?;
        self.combo(y, h, &[A51, A52, A53, A54]);
        self.eval_stage(f, t + C5 * h, 4)?;
        self.combo(y, h, &[A61, A62, A63, A64, A65]);
        self.eval_stage(f, t + h, 5)?;
        self.combo(y, h, &[A71, 0.0, A73, A74, A75, A76]);
        self.ynew.copy_from_slice(&self.ytmp);
        self.eval_stage(f, t + h, 6)?;
        let n = self.n;
        let k = &self.k;
        let mut sum = 0.0;
        for i in 0..n {
            let e = h
                * (E1 * k[i]
                    + E3 * k[2 * n + i]
                    + E4 * k[3 * n + i]
                    + E5 * k[4 * n + i]
                    + E6 * k[5 * n + i]
                    + E7 * k[6 * n + i]);
            let r = e / scale(atol, rtol, y[i], self.ynew[i]);
            sum += r * r;
        }
        Ok((sum / n as f64).sqrt())
    }

    fn step_dp8<F, E>(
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
        for s in 1..d8::N_STAGES {
            self.combo(y, h, &d8::A[s][..s]);
            self.eval_stage(f, t + d8::C[s] * h, s)?;
        }
        self.combo(y, h, &d8::B);
        self.ynew.copy_from_slice(&self.ytmp);
        self.eval_stage(f, t + h, d8::N_STAGES)?;
        let n = self.n;
        let k = &self.k;
        let (e5s, e3s) = match n {
            1 => dp8_err_fixed::<1>(k, y, &self.ynew, rtol, atol),
            2 => dp8_err_fixed::<2>(k, y, &self.ynew, rtol, atol),
            3 => dp8_err_fixed::<3>(k, y, &self.ynew, rtol, atol),
            4 => dp8_err_fixed::<4>(k, y, &self.ynew, rtol, atol),
            _ => {
                let (mut e5s, mut e3s) = (0.0, 0.0);
                for i in 0..n {
                    let (mut e5, mut e3) = (0.0, 0.0);
                    for j in 0..=d8::N_STAGES {
                        e5 += d8::E5[j] * k[j * n + i];
                        e3 += d8::E3[j] * k[j * n + i];
                    }
                    let sk = scale(atol, rtol, y[i], self.ynew[i]);
                    e5s += (e5 / sk) * (e5 / sk);
                    e3s += (e3 / sk) * (e3 / sk);
                }
                (e5s, e3s)
            }
        };
        if e5s == 0.0 && e3s == 0.0 {
            return Ok(0.0);
        }
        let den = e5s + 0.01 * e3s;
        Ok(h.abs() * e5s / (den * n as f64).sqrt())
    }

    /// Writes the continuous extension of the last (accepted) step from `(t, y)` with size `h`
    /// into `out = [G_1, …, G_m]` (each of length n); see [`crate::dense::eval_terms`]. DOP853
    /// needs three extra stages here.
    pub fn dense<F, E>(
        &mut self,
        f: &mut F,
        t: f64,
        y: &[f64],
        h: f64,
        out: &mut [f64],
    ) -> Result<(), E>
    where
        F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), E>,
    {
        let n = self.n;
        match self.method {
            Method::Dopri5 => {
                let k = &self.k;
                for i in 0..n {
                    let dy = self.ynew[i] - y[i];
                    let bspl = h * k[i] - dy;
                    out[i] = dy;
                    out[n + i] = bspl;
                    out[2 * n + i] = dy - h * k[6 * n + i] - bspl;
                    out[3 * n + i] = h
                        * (D1 * k[i]
                            + D3 * k[2 * n + i]
                            + D4 * k[3 * n + i]
                            + D5 * k[4 * n + i]
                            + D6 * k[5 * n + i]
                            + D7 * k[6 * n + i]);
                }
            }
            Method::Rosenbrock23 => {
                // the pair's own continuous extension (Shampine & Reichelt, Eq. (7)),
                // y(t + θh) = y + θ(h k2 + (1 − θ) h (k1 − k2)/(1 − 2d)); it uses the
                // W-filtered stages, not f-values, so it stays bounded on stiff components
                // (a Hermite interpolant of f-values would amplify their errors by hS)
                let k = &self.k;
                for i in 0..n {
                    out[i] = h * k[3 * n + i];
                    out[n + i] = h * (k[n + i] - k[3 * n + i]) / (1.0 - 2.0 * ROS_D);
                }
            }
            Method::Dop853 => {
                for s in d8::N_STAGES + 1..d8::N_STAGES_EXTENDED {
                    self.combo(y, h, &d8::A[s][..s]);
                    self.eval_stage(f, t + d8::C[s] * h, s)?;
                }
                let k = &self.k;
                let fs = d8::N_STAGES;
                for i in 0..n {
                    let dy = self.ynew[i] - y[i];
                    out[i] = dy;
                    out[n + i] = h * k[i] - dy;
                    out[2 * n + i] = 2.0 * dy - h * (k[fs * n + i] + k[i]);
                    for r in 0..4 {
                        let mut acc = 0.0;
                        for j in 0..d8::N_STAGES_EXTENDED {
                            acc += d8::D[r][j] * k[j * n + i];
                        }
                        out[(3 + r) * n + i] = h * acc;
                    }
                }
            }
        }
        Ok(())
    }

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
    fn step_ros23<F, E>(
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

    /// Initial step size of Hairer's codes (HNW I, Sec. II.4, "starting step size"). Uses one
    /// extra evaluation; requires `k[0..n] = f(t, y)`.
    pub fn initial_step<F, E>(
        &mut self,
        f: &mut F,
        t: f64,
        y: &[f64],
        h_max: f64,
        rtol: f64,
        atol: f64,
    ) -> Result<f64, E>
    where
        F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), E>,
    {
        let n = self.n;
        let (mut dnf, mut dny) = (0.0, 0.0);
        for i in 0..n {
            let sk = atol + rtol * y[i].abs();
            dnf += (self.k[i] / sk).powi(2);
            dny += (y[i] / sk).powi(2);
        }
        let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
            1e-6
        } else {
            (dny / dnf).sqrt() * 0.01
        };
        h = h.min(h_max);
        for i in 0..n {
            self.ytmp[i] = y[i] + h * self.k[i];
        }
        // use the last stage slot as scratch
        let s = self.method.stages_storage() - 1;
        self.eval_stage(f, t + h, s)?;
        let mut der2 = 0.0;
        for i in 0..n {
            let sk = atol + rtol * y[i].abs();
            der2 += ((self.k[s * n + i] - self.k[i]) / sk).powi(2);
        }
        let der2 = der2.sqrt() / h;
        let der12 = der2.abs().max(dnf.sqrt());
        let h1 = if der12 <= 1e-15 {
            (h * 1e-3).max(1e-6)
        } else {
            (0.01 / der12).powf(1.0 / self.method.order() as f64)
        };
        let h = (100.0 * h).min(h1).min(h_max);
        Ok(if h.is_finite() && h > 0.0 {
            h
        } else {
            1e-6_f64.min(h_max)
        })
    }
}
