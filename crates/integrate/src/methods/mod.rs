//! The integration methods and their shared stage machinery.
//!
//! * [`erk`] — the explicit embedded Runge–Kutta pairs: Dormand–Prince 5(4) and DOP853
//!   (Hairer–Nørsett–Wanner I, Sec. II.4–II.6 and II.10).
//! * [`rosenbrock`] — the linearly implicit (stiff) Rosenbrock 2(3) pair of Shampine & Reichelt.
//! * [`rk4`] — the classical RK4 with a fixed step and the variational equation (the
//!   segments of multiple shooting for hybrid periodic orbits).
//! * `Stages` — the stage storage of one method with the calls the stepper makes: the FSAL
//!   start value, one attempted step with its error norm, the continuous extension of an
//!   accepted step, and Hairer's starting step size.
//!
//! The step-size controller is the PI controller of Hairer–Nørsett–Wanner I, Sec. II.4 (and
//! Hairer–Wanner II, Sec. IV.2), `h_new = h · fac · err^{-α} · err_old^{β}`; its constants per
//! method are `Method::controller` and `Method::alpha`.

/// Runs `$fixed` with the const `$N` equal to the dimension `$n` when a fixed-size kernel
/// exists for it (1 to 4), `$general` otherwise.
macro_rules! by_dim {
    ($n:expr, $N:ident => $fixed:expr, _ => $general:expr) => {
        match $n {
            1 => {
                const $N: usize = 1;
                $fixed
            }
            2 => {
                const $N: usize = 2;
                $fixed
            }
            3 => {
                const $N: usize = 3;
                $fixed
            }
            4 => {
                const $N: usize = 4;
                $fixed
            }
            _ => $general,
        }
    };
}
pub(crate) use by_dim;

mod dop853_coeffs;
pub mod erk;
pub mod rk4;
pub mod rosenbrock;

use dop853_coeffs as d8;

/// The Runge–Kutta pair (explicit, or linearly implicit for stiff problems).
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

/// The stage machinery of one pair (explicit, or the linearly implicit Rosenbrock pair). `k`
/// holds the stage derivatives back to back; `k[0..n]` is `f(t, y)` at the start of the next
/// step (FSAL).
#[derive(Debug, Clone)]
pub(crate) struct Stages {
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

impl Stages {
    pub fn new(method: Method, n: usize) -> Self {
        Stages {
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
        let tol = (rtol, atol);
        let err = match self.method {
            Method::Dopri5 => {
                by_dim!(self.n, N => self.step_dp5_n::<N, F, E>(f, t, y, h, tol)?,
                _ => self.step_dp5(f, t, y, h, rtol, atol)?)
            }
            Method::Dop853 => {
                by_dim!(self.n, N => self.step_dp8_n::<N, F, E>(f, t, y, h, tol)?,
                _ => self.step_dp8(f, t, y, h, rtol, atol)?)
            }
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

    #[inline(always)]
    fn eval_stage<F, E>(&mut self, f: &mut F, t: f64, s: usize) -> Result<(), E>
    where
        F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), E>,
    {
        let n = self.n;
        self.evals += 1;
        f(t, &self.ytmp, &mut self.k[s * n..(s + 1) * n])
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
        match self.method {
            Method::Dopri5 => by_dim!(self.n, N => self.dense_dp5_n::<N>(y, h, out),
                _ => self.dense_dp5(y, h, out)),
            Method::Rosenbrock23 => self.dense_ros23(h, out),
            Method::Dop853 => {
                by_dim!(self.n, N => self.dense_dp8_n::<N, F, E>(f, t, y, h, out)?,
                _ => self.dense_dp8(f, t, y, h, out)?)
            }
        }
        Ok(())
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
