//! The kernels of `fixed` for a 3-dimensional system in the widest vector code the processor
//! runs: on 4 lanes (the fourth zero) and compiled for AVX2 where the processor has it, so a
//! stage sum takes one 256-bit multiplication and addition per term instead of SSE2's two and
//! a shuffle; chosen at run time. AVX2 without FMA rounds each lane as SSE2 does and the padded
//! lane never reaches the first three, so the result does not depend on the copy
//! (`wide_kernels_agree_with_the_general_code_bit_for_bit`). Every other dimension, and a
//! processor without AVX2, takes `fixed` on `N` lanes.

use super::super::Stages;

/// Whether the AVX2 copies run here.
#[inline(always)]
fn avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

impl Stages {
    /// One Dormand–Prince 5(4) step in dimension `N` (`step_dp5_fixed`), in AVX2 for `N = 3`
    /// where the processor has it.
    #[inline(always)]
    pub(in crate::methods) fn step_dp5_n<const N: usize, F, E>(
        &mut self,
        f: &mut F,
        t: f64,
        y: &[f64],
        h: f64,
        tol: (f64, f64),
    ) -> Result<f64, E>
    where
        F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), E>,
    {
        #[cfg(target_arch = "x86_64")]
        if N == 3 && avx2() {
            // SAFETY: the processor supports AVX2, checked just above.
            return unsafe { self.step_dp5_avx2(f, t, y, h, tol) };
        }
        self.step_dp5_fixed::<N, N, F, E>(f, t, y, h, tol)
    }

    /// One DOP853 step in dimension `N` (`step_dp8_fixed`), in AVX2 for `N = 3` where the
    /// processor has it.
    #[inline(always)]
    pub(in crate::methods) fn step_dp8_n<const N: usize, F, E>(
        &mut self,
        f: &mut F,
        t: f64,
        y: &[f64],
        h: f64,
        tol: (f64, f64),
    ) -> Result<f64, E>
    where
        F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), E>,
    {
        #[cfg(target_arch = "x86_64")]
        if N == 3 && avx2() {
            // SAFETY: the processor supports AVX2, checked just above.
            return unsafe { self.step_dp8_avx2(f, t, y, h, tol) };
        }
        self.step_dp8_fixed::<N, N, F, E>(f, t, y, h, tol)
    }

    /// The continuous extension of the last Dormand–Prince 5(4) step in dimension `N`
    /// (`dense_dp5_fixed`), in AVX2 for `N = 3` where the processor has it.
    #[inline(always)]
    pub(in crate::methods) fn dense_dp5_n<const N: usize>(
        &self,
        y: &[f64],
        h: f64,
        out: &mut [f64],
    ) {
        #[cfg(target_arch = "x86_64")]
        if N == 3 && avx2() {
            // SAFETY: the processor supports AVX2, checked just above.
            return unsafe { self.dense_dp5_avx2(y, h, out) };
        }
        self.dense_dp5_fixed::<N, N>(y, h, out)
    }

    /// The continuous extension of the last DOP853 step in dimension `N` with its three extra
    /// stages (`dense_dp8_fixed`), in AVX2 for `N = 3` where the processor has it.
    #[inline(always)]
    pub(in crate::methods) fn dense_dp8_n<const N: usize, F, E>(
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
        #[cfg(target_arch = "x86_64")]
        if N == 3 && avx2() {
            // SAFETY: the processor supports AVX2, checked just above.
            return unsafe { self.dense_dp8_avx2(f, t, y, h, out) };
        }
        self.dense_dp8_fixed::<N, N, F, E>(f, t, y, h, out)
    }

    /// `step_dp5_fixed` for `N = 3` on 4 lanes, compiled with AVX2 (not FMA).
    ///
    /// # Safety
    /// The processor must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn step_dp5_avx2<F, E>(
        &mut self,
        f: &mut F,
        t: f64,
        y: &[f64],
        h: f64,
        tol: (f64, f64),
    ) -> Result<f64, E>
    where
        F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), E>,
    {
        self.step_dp5_fixed::<3, 4, F, E>(f, t, y, h, tol)
    }

    /// `step_dp8_fixed` for `N = 3` on 4 lanes, compiled with AVX2 (not FMA).
    ///
    /// # Safety
    /// The processor must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn step_dp8_avx2<F, E>(
        &mut self,
        f: &mut F,
        t: f64,
        y: &[f64],
        h: f64,
        tol: (f64, f64),
    ) -> Result<f64, E>
    where
        F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), E>,
    {
        self.step_dp8_fixed::<3, 4, F, E>(f, t, y, h, tol)
    }

    /// `dense_dp5_fixed` for `N = 3` on 4 lanes, compiled with AVX2 (not FMA).
    ///
    /// # Safety
    /// The processor must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn dense_dp5_avx2(&self, y: &[f64], h: f64, out: &mut [f64]) {
        self.dense_dp5_fixed::<3, 4>(y, h, out)
    }

    /// `dense_dp8_fixed` for `N = 3` on 4 lanes, compiled with AVX2 (not FMA).
    ///
    /// # Safety
    /// The processor must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn dense_dp8_avx2<F, E>(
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
        self.dense_dp8_fixed::<3, 4, F, E>(f, t, y, h, out)
    }
}
