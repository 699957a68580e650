//! Fixed-size kernels of the explicit pairs for small dimensions `N` (const generics): the
//! state and the stage derivatives of one step live in stack arrays of `L ≥ N` lanes (the
//! lanes beyond `N` stay zero: `L = 4` for `N = 3` fills one 256-bit vector in the AVX2 copies
//! of `wide`), so the stage sums, the error norm and the continuous extension are unrolled
//! loops without bounds checks or length dispatch, and the right-hand side is called on the
//! first `N` lanes. The arithmetic of every lane `i < N` is that of the general-dimension code
//! of `erk` operation by operation (same order, no fused multiply-adds), so all of them give
//! identical results; `Stages` picks a kernel once per step.

use super::super::{d8, scale, Stages};
use super::{
    A21, A31, A32, A41, A42, A43, A51, A52, A53, A54, A61, A62, A63, A64, A65, A71, A73, A74, A75,
    A76, C2, C3, C4, C5, D1, D3, D4, D5, D6, D7, E1, E3, E4, E5, E6, E7,
};

/// The first `N` values of `s` in an array of `L ≥ N` lanes (the others zero).
#[inline(always)]
fn load<const N: usize, const L: usize>(s: &[f64]) -> [f64; L] {
    let mut a = [0.0; L];
    a[..N].copy_from_slice(&s[..N]);
    a
}

/// The stage argument `y + h Σ_j a_j k_j` (zero coefficients skipped, terms in stage order).
#[inline(always)]
fn combo<const L: usize>(y: &[f64; L], k: &[[f64; L]], h: f64, a: &[f64]) -> [f64; L] {
    let mut acc = *y;
    for (kj, aj) in k.iter().zip(a) {
        if *aj != 0.0 {
            let ha = h * aj;
            for i in 0..L {
                acc[i] += ha * kj[i];
            }
        }
    }
    acc
}

/// The stages `k[0..S]` of `Stages::k` (`N` values each) as arrays of `L` lanes (`S` ≤ the
/// method's storage).
#[inline(always)]
fn load_stages<const N: usize, const L: usize, const S: usize>(flat: &[f64]) -> [[f64; L]; S] {
    let mut k = [[0.0; L]; S];
    for (s, ks) in k.iter_mut().enumerate() {
        *ks = load::<N, L>(&flat[s * N..]);
    }
    k
}

/// Writes the first `N` lanes of the stages `k[from..]` back into `Stages::k`.
#[inline(always)]
fn store_stages<const N: usize, const L: usize>(k: &[[f64; L]], from: usize, flat: &mut [f64]) {
    for (s, ks) in k.iter().enumerate().skip(from) {
        flat[s * N..(s + 1) * N].copy_from_slice(&ks[..N]);
    }
}

impl Stages {
    /// One Dormand–Prince 5(4) step in dimension `N` on `L` lanes; as `step_dp5`.
    #[inline(always)]
    pub(in crate::methods) fn step_dp5_fixed<const N: usize, const L: usize, F, E>(
        &mut self,
        f: &mut F,
        t: f64,
        y: &[f64],
        h: f64,
        (rtol, atol): (f64, f64),
    ) -> Result<f64, E>
    where
        F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), E>,
    {
        let y0: [f64; L] = load::<N, L>(y);
        let mut k = [[0.0; L]; 7];
        k[0] = load::<N, L>(&self.k);
        // stages 2 to 7 (HNW I, Table II.5.2), unrolled so that the coefficients are constants
        let yt = combo(&y0, &k[..1], h, &[A21]);
        f(t + C2 * h, &yt[..N], &mut k[1][..N])?;
        let yt = combo(&y0, &k[..2], h, &[A31, A32]);
        f(t + C3 * h, &yt[..N], &mut k[2][..N])?;
        let yt = combo(&y0, &k[..3], h, &[A41, A42, A43]);
        f(t + C4 * h, &yt[..N], &mut k[3][..N])?;
        let yt = combo(&y0, &k[..4], h, &[A51, A52, A53, A54]);
        f(t + C5 * h, &yt[..N], &mut k[4][..N])?;
        let yt = combo(&y0, &k[..5], h, &[A61, A62, A63, A64, A65]);
        f(t + h, &yt[..N], &mut k[5][..N])?;
        let ynew = combo(&y0, &k[..6], h, &[A71, 0.0, A73, A74, A75, A76]);
        f(t + h, &ynew[..N], &mut k[6][..N])?;
        self.evals += 6;
        store_stages::<N, L>(&k, 1, &mut self.k);
        self.ynew[..N].copy_from_slice(&ynew[..N]);
        let mut sum = 0.0;
        for i in 0..N {
            let e = h
                * (E1 * k[0][i]
                    + E3 * k[2][i]
                    + E4 * k[3][i]
                    + E5 * k[4][i]
                    + E6 * k[5][i]
                    + E7 * k[6][i]);
            let r = e / scale(atol, rtol, y0[i], ynew[i]);
            sum += r * r;
        }
        Ok((sum / N as f64).sqrt())
    }

    /// One DOP853 step in dimension `N` on `L` lanes; as `step_dp8`.
    #[inline(always)]
    pub(in crate::methods) fn step_dp8_fixed<const N: usize, const L: usize, F, E>(
        &mut self,
        f: &mut F,
        t: f64,
        y: &[f64],
        h: f64,
        (rtol, atol): (f64, f64),
    ) -> Result<f64, E>
    where
        F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), E>,
    {
        let y0: [f64; L] = load::<N, L>(y);
        let mut k = [[0.0; L]; d8::N_STAGES + 1];
        k[0] = load::<N, L>(&self.k);
        // stages 2 to 12, unrolled so that the coefficients are constants
        macro_rules! stage {
            ($($s:literal)*) => {$(
                let yt = combo(&y0, &k[..$s], h, &d8::A[$s][..$s]);
                f(t + d8::C[$s] * h, &yt[..N], &mut k[$s][..N])?;
            )*};
        }
        stage!(1 2 3 4 5 6 7 8 9 10 11);
        let ynew = combo(&y0, &k[..d8::N_STAGES], h, &d8::B);
        f(t + h, &ynew[..N], &mut k[d8::N_STAGES][..N])?;
        self.evals += d8::N_STAGES as u64;
        store_stages::<N, L>(&k, 1, &mut self.k);
        self.ynew[..N].copy_from_slice(&ynew[..N]);
        let mut e5 = [0.0; L];
        let mut e3 = [0.0; L];
        // unrolled over the stages, so that the stages without a weight are skipped at
        // compile time
        macro_rules! error_terms {
            ($($j:literal)*) => {$(
                if d8::E5[$j] != 0.0 || d8::E3[$j] != 0.0 {
                    for i in 0..L {
                        e5[i] += d8::E5[$j] * k[$j][i];
                        e3[i] += d8::E3[$j] * k[$j][i];
                    }
                }
            )*};
        }
        error_terms!(0 1 2 3 4 5 6 7 8 9 10 11 12);
        let (mut e5s, mut e3s) = (0.0, 0.0);
        for i in 0..N {
            let sk = scale(atol, rtol, y0[i], ynew[i]);
            e5s += (e5[i] / sk) * (e5[i] / sk);
            e3s += (e3[i] / sk) * (e3[i] / sk);
        }
        if e5s == 0.0 && e3s == 0.0 {
            return Ok(0.0);
        }
        let den = e5s + 0.01 * e3s;
        Ok(h.abs() * e5s / (den * N as f64).sqrt())
    }

    /// The continuous extension of the last Dormand–Prince 5(4) step in dimension `N` on `L`
    /// lanes; as `dense_dp5`.
    #[inline(always)]
    pub(in crate::methods) fn dense_dp5_fixed<const N: usize, const L: usize>(
        &self,
        y: &[f64],
        h: f64,
        out: &mut [f64],
    ) {
        let y0: [f64; L] = load::<N, L>(y);
        let ynew: [f64; L] = load::<N, L>(&self.ynew);
        let k: [[f64; L]; 7] = load_stages::<N, L, 7>(&self.k);
        let mut g = [[0.0; L]; 4];
        for i in 0..L {
            let dy = ynew[i] - y0[i];
            let bspl = h * k[0][i] - dy;
            g[0][i] = dy;
            g[1][i] = bspl;
            g[2][i] = dy - h * k[6][i] - bspl;
            g[3][i] = h
                * (D1 * k[0][i]
                    + D3 * k[2][i]
                    + D4 * k[3][i]
                    + D5 * k[4][i]
                    + D6 * k[5][i]
                    + D7 * k[6][i]);
        }
        store_stages::<N, L>(&g, 0, out);
    }

    /// The continuous extension of the last DOP853 step in dimension `N` on `L` lanes with its
    /// three extra stages; as `dense_dp8`.
    #[inline(always)]
    pub(in crate::methods) fn dense_dp8_fixed<const N: usize, const L: usize, F, E>(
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
        let y0: [f64; L] = load::<N, L>(y);
        let ynew: [f64; L] = load::<N, L>(&self.ynew);
        let mut k: [[f64; L]; d8::N_STAGES_EXTENDED] =
            load_stages::<N, L, { d8::N_STAGES_EXTENDED }>(&self.k);
        // the extra stages 14 to 16, unrolled
        macro_rules! stage {
            ($($s:literal)*) => {$(
                self.evals += 1;
                let yt = combo(&y0, &k[..$s], h, &d8::A[$s][..$s]);
                f(t + d8::C[$s] * h, &yt[..N], &mut k[$s][..N])?;
            )*};
        }
        stage!(13 14 15);
        store_stages::<N, L>(&k, d8::N_STAGES + 1, &mut self.k);
        let fs = d8::N_STAGES;
        let mut g = [[0.0; L]; 7];
        for i in 0..L {
            let dy = ynew[i] - y0[i];
            g[0][i] = dy;
            g[1][i] = h * k[0][i] - dy;
            g[2][i] = 2.0 * dy - h * (k[fs][i] + k[0][i]);
            g[3][i] = h * dense_row::<L, 0>(&k, i);
            g[4][i] = h * dense_row::<L, 1>(&k, i);
            g[5][i] = h * dense_row::<L, 2>(&k, i);
            g[6][i] = h * dense_row::<L, 3>(&k, i);
        }
        store_stages::<N, L>(&g, 0, out);
        Ok(())
    }
}

/// `Σ_j d_{Rj} k_j[i]` of the DOP853 continuous extension (`dop853.f` CONTD8), unrolled so
/// that the stages with `d_{Rj} = 0` are skipped at compile time; in stage order, so the sum
/// is that of the general code (the skipped terms are exact zeros, which leave a sum
/// unchanged).
#[inline(always)]
fn dense_row<const L: usize, const R: usize>(
    k: &[[f64; L]; d8::N_STAGES_EXTENDED],
    i: usize,
) -> f64 {
    let mut acc = 0.0;
    macro_rules! terms {
        ($($j:literal)*) => {$(
            if d8::D[R][$j] != 0.0 {
                acc += d8::D[R][$j] * k[$j][i];
            }
        )*};
    }
    terms!(0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15);
    acc
}

#[cfg(test)]
mod tests {
    use super::super::super::Method;
    use super::*;
    use crate::dense::eval_terms;

    /// A nonlinear, non-autonomous field in any dimension (each component couples to the next).
    fn field(t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), ()> {
        let n = y.len();
        for i in 0..n {
            dy[i] = (y[(i + 1) % n]).sin() - 0.3 * y[i] * y[i] + 0.1 * t * (i as f64 + 1.0);
        }
        Ok(())
    }

    fn start(method: Method, n: usize) -> (Stages, Vec<f64>) {
        let y: Vec<f64> = (0..n).map(|i| 0.4 + 0.37 * i as f64).collect();
        let mut s = Stages::new(method, n);
        s.init(&mut |t, y: &[f64], dy: &mut [f64]| field(t, y, dy), 0.2, &y)
            .unwrap();
        (s, y)
    }

    /// Which copy of a kernel a comparison runs.
    #[derive(Clone, Copy, Debug)]
    enum Kernel {
        /// `fixed` on `L` lanes.
        Lanes,
        /// What `Stages::step` and `Stages::dense` pick (the AVX2 copy of `wide` for N = 3
        /// where the processor has it).
        Dispatched,
    }

    /// The fixed-size kernel of dimension `N` on `L` lanes (or the dispatched one) and the
    /// general code give the same step, error, stages and continuous extension, bit for bit.
    fn same_as_general<const N: usize, const L: usize>(method: Method, kernel: Kernel) {
        let (t, h, tol) = (0.2, 0.37, (1e-6, 1e-9));
        let (mut fixed, y) = start(method, N);
        let mut general = fixed.clone();
        let mut f = |t, y: &[f64], dy: &mut [f64]| field(t, y, dy);
        let m = method.dense_terms();
        let (mut out_f, mut out_g) = (vec![0.0; m * N], vec![0.0; m * N]);
        let (ef, eg) = match (method, kernel) {
            (_, Kernel::Dispatched) => {
                let ef = fixed.step(&mut f, t, &y, h, tol.0, tol.1).unwrap();
                fixed.dense(&mut f, t, &y, h, &mut out_f).unwrap();
                let eg = match method {
                    Method::Dopri5 => general.step_dp5(&mut f, t, &y, h, tol.0, tol.1),
                    _ => general.step_dp8(&mut f, t, &y, h, tol.0, tol.1),
                }
                .unwrap();
                match method {
                    Method::Dopri5 => general.dense_dp5(&y, h, &mut out_g),
                    _ => general.dense_dp8(&mut f, t, &y, h, &mut out_g).unwrap(),
                }
                (ef, eg)
            }
            (Method::Dopri5, Kernel::Lanes) => {
                let ef = fixed
                    .step_dp5_fixed::<N, L, _, _>(&mut f, t, &y, h, tol)
                    .unwrap();
                let eg = general.step_dp5(&mut f, t, &y, h, tol.0, tol.1).unwrap();
                fixed.dense_dp5_fixed::<N, L>(&y, h, &mut out_f);
                general.dense_dp5(&y, h, &mut out_g);
                (ef, eg)
            }
            (_, Kernel::Lanes) => {
                let ef = fixed
                    .step_dp8_fixed::<N, L, _, _>(&mut f, t, &y, h, tol)
                    .unwrap();
                let eg = general.step_dp8(&mut f, t, &y, h, tol.0, tol.1).unwrap();
                fixed
                    .dense_dp8_fixed::<N, L, _, _>(&mut f, t, &y, h, &mut out_f)
                    .unwrap();
                general.dense_dp8(&mut f, t, &y, h, &mut out_g).unwrap();
                (ef, eg)
            }
        };
        assert!(
            ef > 0.0 && ef.to_bits() == eg.to_bits(),
            "{method:?} N={N} L={L} {kernel:?}: {ef} {eg}"
        );
        let case = format!("{method:?} N={N} L={L} {kernel:?}");
        assert_eq!(fixed.ynew, general.ynew, "{case}");
        assert_eq!(fixed.k, general.k, "{case}");
        assert_eq!(fixed.evals, general.evals, "{case}");
        assert_eq!(out_f, out_g, "{case}");
        // the interpolant: fixed-size evaluation against the general loop (dimension N + 5
        // has no fixed kernel) on the same data, and its end value is the step's end
        let mut seg = y.clone();
        seg.extend_from_slice(&out_f);
        for theta in [0.0, 0.3, 0.71, 1.0] {
            let mut v = vec![0.0; N];
            eval_terms(&seg, N, m, theta, &mut v);
            let mut wide = vec![0.0; (m + 1) * (N + 5)];
            for j in 0..=m {
                wide[j * (N + 5)..j * (N + 5) + N].copy_from_slice(&seg[j * N..(j + 1) * N]);
            }
            let mut w = vec![0.0; N + 5];
            eval_terms(&wide, N + 5, m, theta, &mut w);
            assert_eq!(v[..], w[..N], "{method:?} N={N} θ={theta}");
        }
        let mut end = vec![0.0; N];
        eval_terms(&seg, N, m, 1.0, &mut end);
        for (a, b) in end.iter().zip(&fixed.ynew) {
            assert!((a - b).abs() <= 1e-15 * b.abs().max(1.0));
        }
    }

    #[test]
    fn fixed_size_kernels_agree_with_the_general_code_bit_for_bit() {
        for method in [Method::Dopri5, Method::Dop853] {
            same_as_general::<1, 1>(method, Kernel::Lanes);
            same_as_general::<2, 2>(method, Kernel::Lanes);
            same_as_general::<3, 3>(method, Kernel::Lanes);
            same_as_general::<4, 4>(method, Kernel::Lanes);
        }
    }

    /// The kernels on more lanes than the dimension (the padded lanes of `wide`) and the
    /// dispatched copies (`wide`'s AVX2 copy for N = 3 where the processor has it) give the
    /// general code's results bit for bit.
    #[test]
    fn wide_kernels_agree_with_the_general_code_bit_for_bit() {
        for method in [Method::Dopri5, Method::Dop853] {
            same_as_general::<1, 4>(method, Kernel::Lanes);
            same_as_general::<2, 4>(method, Kernel::Lanes);
            same_as_general::<3, 4>(method, Kernel::Lanes);
            same_as_general::<1, 1>(method, Kernel::Dispatched);
            same_as_general::<2, 2>(method, Kernel::Dispatched);
            same_as_general::<3, 3>(method, Kernel::Dispatched);
            same_as_general::<4, 4>(method, Kernel::Dispatched);
        }
    }
}
