//! Hyper-dual numbers: k infinitesimals ε_i with ε_i² = 0, coefficients indexed by subsets (bit
//! masks). Evaluating f at `x + Σ ε_i u_i` gives every mixed directional derivative exactly (to
//! rounding): the coefficient of ε₁⋯ε_k is `D^k f(x)[u₁, …, u_k]`.
#![allow(dead_code)]

use std::ops::{Add, Mul, Sub};

/// A hyper-dual number with k infinitesimals: coefficients indexed by subsets (bit masks).
#[derive(Clone, Debug)]
pub struct Hd {
    pub c: Vec<f64>,
}

impl Hd {
    pub fn constant(k: usize, v: f64) -> Hd {
        let mut c = vec![0.0; 1 << k];
        c[0] = v;
        Hd { c }
    }
}

impl Add for Hd {
    type Output = Hd;
    fn add(mut self, o: Hd) -> Hd {
        self.c.iter_mut().zip(&o.c).for_each(|(a, b)| *a += b);
        self
    }
}
impl Sub for Hd {
    type Output = Hd;
    fn sub(mut self, o: Hd) -> Hd {
        self.c.iter_mut().zip(&o.c).for_each(|(a, b)| *a -= b);
        self
    }
}
impl Mul for Hd {
    type Output = Hd;
    fn mul(self, o: Hd) -> Hd {
        let n = self.c.len();
        let mut c = vec![0.0; n];
        for (s, cs) in c.iter_mut().enumerate() {
            // sum over subsets t of s
            let mut t = s;
            loop {
                *cs += self.c[t] * o.c[s & !t];
                if t == 0 {
                    break;
                }
                t = (t - 1) & s;
            }
        }
        Hd { c }
    }
}
pub fn sc(v: f64, x: &Hd) -> Hd {
    Hd {
        c: x.c.iter().map(|a| a * v).collect(),
    }
}

impl Hd {
    /// `sqrt` by its Taylor series around the real part: with `a = c₀` and the nilpotent part n
    /// (n^{k+1} = 0), `√(a + n) = Σ_j binom(1/2, j) a^{1/2 − j} n^j`.
    pub fn sqrt(&self) -> Hd {
        let k = self.c.len().trailing_zeros() as usize;
        let a = self.c[0];
        let mut n = self.clone();
        n.c[0] = 0.0;
        let mut out = Hd::constant(k, a.sqrt());
        let mut pow = Hd::constant(k, 1.0);
        let mut binom = 1.0;
        for j in 1..=k {
            pow = pow * n.clone();
            binom *= (0.5 - (j as f64 - 1.0)) / j as f64;
            out = out + sc(binom * a.powf(0.5 - j as f64), &pow);
        }
        out
    }
}

/// The top coefficient of `f(x + Σ ε_i dirs_i)` for a field written in hyper-dual arithmetic.
pub fn derivative_of<F: Fn(&[Hd]) -> Vec<Hd>>(f: F, x: &[f64], dirs: &[&[f64]], out: &mut [f64]) {
    let k = dirs.len();
    let top = (1usize << k) - 1;
    let y: Vec<Hd> = (0..x.len())
        .map(|j| {
            let mut h = Hd::constant(k, x[j]);
            for (i, d) in dirs.iter().enumerate() {
                h.c[1 << i] = d[j];
            }
            h
        })
        .collect();
    for (o, v) in out.iter_mut().zip(f(&y)) {
        *o = v.c[top];
    }
}
