//! Explicit embedded Runge–Kutta pairs with continuous extensions.
//!
//! * [`crate::Method::Dopri5`] — Dormand–Prince 5(4), FSAL, with Shampine's/Hairer's 4th-order dense
//!   output (Hairer–Nørsett–Wanner I, Sec. II.4–II.6, Table 5.2 and Eq. (6.12); code `dopri5.f`).
//! * [`crate::Method::Dop853`] — Dormand–Prince 8(5,3) with the 3rd/5th-order combined error estimate
//!   and the 7th-order dense output using three extra stages (Hairer–Nørsett–Wanner I,
//!   Sec. II.10; code `dop853.f`).

mod fixed;
mod wide;

use super::d8;
use super::{scale, Stages};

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

impl Stages {
    /// `ytmp = y + h Σ_j a_j k_j`, skipping zero coefficients (any dimension; small ones have
    /// the fixed-size kernels of `fixed`).
    #[inline(always)]
    fn combo(&mut self, y: &[f64], h: f64, a: &[f64]) {
        let n = self.n;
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

    pub(super) fn step_dp5<F, E>(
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

    pub(super) fn step_dp8<F, E>(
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
        if e5s == 0.0 && e3s == 0.0 {
            return Ok(0.0);
        }
        let den = e5s + 0.01 * e3s;
        Ok(h.abs() * e5s / (den * n as f64).sqrt())
    }

    /// The 4th-order continuous extension of Dormand–Prince 5(4) (HNW I, Eq. II.6.12 with
    /// Shampine's choice; `dopri5.f` CONTD5).
    pub(super) fn dense_dp5(&self, y: &[f64], h: f64, out: &mut [f64]) {
        let n = self.n;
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

    /// The 7th-order continuous extension of DOP853 (HNW I, Sec. II.10; `dop853.f` CONTD8),
    /// with its three extra stages.
    pub(super) fn dense_dp8<F, E>(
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
        Ok(())
    }
}
