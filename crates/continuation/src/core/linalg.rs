//! Dense linear algebra on top of faer: LU with a singularity check, eigenvalues and
//! eigenvectors, complex solves.
//!
//! faer's LU does not report singularity; [`Lu::new`] inspects the pivots of U and refuses a
//! factorisation whose smallest-to-largest pivot ratio is below [`PIVOT_RATIO_MIN`].

use crate::core::error::ContinuationError;
use faer::linalg::solvers::Solve;
use faer::Mat;
use num_complex::Complex64;

/// Smallest admissible ratio min |u_ii| / max |u_ii| of a factorisation.
pub const PIVOT_RATIO_MIN: f64 = 1e-14;

/// A checked partial-pivoting LU factorisation of a real or complex square matrix.
#[derive(Debug, Clone)]
pub struct Lu<T: faer::traits::ComplexField> {
    lu: faer::linalg::solvers::PartialPivLu<T>,
    n: usize,
}

/// Builds an n × n faer matrix from a row-major slice.
pub fn mat_from_row_major<T: faer::traits::ComplexField + Copy>(
    a: &[T],
    n: usize,
    m: usize,
) -> Mat<T> {
    Mat::from_fn(n, m, |i, j| a[i * m + j])
}

/// Pivot ratio of a factor U.
fn pivot_ratio<T: faer::traits::ComplexField + Copy>(
    u: faer::MatRef<'_, T>,
    abs: impl Fn(T) -> f64,
) -> f64 {
    let n = u.nrows();
    let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
    for i in 0..n {
        let v = abs(u[(i, i)]);
        if !v.is_finite() {
            return 0.0;
        }
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if n == 0 {
        1.0
    } else if hi == 0.0 {
        0.0
    } else {
        lo / hi
    }
}

impl Lu<f64> {
    /// Factorises the n × n row-major matrix `a`; `what` names it in errors.
    pub fn new(a: &[f64], n: usize, what: &'static str) -> Result<Self, ContinuationError> {
        let lu = mat_from_row_major(a, n, n).partial_piv_lu();
        let r = pivot_ratio(lu.U(), f64::abs);
        if r.is_nan() || r < PIVOT_RATIO_MIN {
            return Err(ContinuationError::SingularMatrix {
                what,
                size: n,
                pivot_ratio: r,
            });
        }
        Ok(Lu { lu, n })
    }

    /// Solves `A x = b`, returning x.
    pub fn solve(&self, b: &[f64]) -> Vec<f64> {
        let rhs = Mat::from_fn(self.n, 1, |i, _| b[i]);
        let x = self.lu.solve(&rhs);
        (0..self.n).map(|i| x[(i, 0)]).collect()
    }

    /// The determinant, from the pivots and the permutation parity.
    pub fn determinant(&self) -> f64 {
        let u = self.lu.U();
        let mut d: f64 = (0..self.n).map(|i| u[(i, i)]).product();
        if permutation_is_odd(self.lu.P().arrays().0) {
            d = -d;
        }
        d
    }
}

impl Lu<Complex64> {
    /// Factorises the complex n × n row-major matrix `a`.
    pub fn new_complex(
        a: &[Complex64],
        n: usize,
        what: &'static str,
    ) -> Result<Self, ContinuationError> {
        let lu = mat_from_row_major(a, n, n).partial_piv_lu();
        let r = pivot_ratio(lu.U(), |z: Complex64| z.norm());
        if r.is_nan() || r < PIVOT_RATIO_MIN {
            return Err(ContinuationError::SingularMatrix {
                what,
                size: n,
                pivot_ratio: r,
            });
        }
        Ok(Lu { lu, n })
    }

    /// Solves `A x = b` for complex b.
    pub fn solve_complex(&self, b: &[Complex64]) -> Vec<Complex64> {
        let rhs = Mat::from_fn(self.n, 1, |i, _| b[i]);
        let x = self.lu.solve(&rhs);
        (0..self.n).map(|i| x[(i, 0)]).collect()
    }
}

fn permutation_is_odd(fwd: &[usize]) -> bool {
    let mut seen = vec![false; fwd.len()];
    let mut odd = false;
    for start in 0..fwd.len() {
        if seen[start] {
            continue;
        }
        let mut len = 0;
        let mut j = start;
        while !seen[j] {
            seen[j] = true;
            j = fwd[j];
            len += 1;
        }
        if len % 2 == 0 {
            odd = !odd;
        }
    }
    odd
}

/// The determinant of the real n × n row-major matrix `a` (no singularity check: a test function
/// must pass through zero).
pub fn determinant(a: &[f64], n: usize) -> f64 {
    if n == 0 {
        return 1.0;
    }
    // the product of the LU pivots with the permutation parity (faer's `determinant` returns
    // NaN for an exactly singular matrix)
    let lu = mat_from_row_major(a, n, n).partial_piv_lu();
    let u = lu.U();
    let d: f64 = (0..n).map(|i| u[(i, i)]).product();
    // a zero pivot (an exactly singular matrix) poisons the elimination with 0/0
    if d.is_nan() && a.iter().all(|v| v.is_finite()) {
        return 0.0;
    }
    if permutation_is_odd(lu.P().arrays().0) {
        -d
    } else {
        d
    }
}

/// Solves the real n × n system `A x = b` (row-major A) with a checked LU.
pub fn solve(
    a: &[f64],
    b: &[f64],
    n: usize,
    what: &'static str,
) -> Result<Vec<f64>, ContinuationError> {
    Ok(Lu::new(a, n, what)?.solve(b))
}

/// Solves the complex system `(A − σ I) x = b` for a real row-major A and a complex shift σ.
pub fn solve_shifted(
    a: &[f64],
    n: usize,
    sigma: Complex64,
    b: &[Complex64],
    what: &'static str,
) -> Result<Vec<Complex64>, ContinuationError> {
    let m: Vec<Complex64> = (0..n * n)
        .map(|k| {
            let v = Complex64::new(a[k], 0.0);
            if k / n == k % n {
                v - sigma
            } else {
                v
            }
        })
        .collect();
    Ok(Lu::new_complex(&m, n, what)?.solve_complex(b))
}

/// Eigenvalues of the real n × n row-major matrix `a`, sorted by decreasing real part (ties by
/// decreasing imaginary part).
pub fn eigenvalues(a: &[f64], n: usize) -> Result<Vec<Complex64>, ContinuationError> {
    if n == 0 {
        return Ok(Vec::new());
    }
    if a.iter().any(|v| !v.is_finite()) {
        return Err(ContinuationError::NonFinite {
            quantity: "Jacobian",
            at: a.iter().take(8).copied().collect(),
        });
    }
    let mut ev = mat_from_row_major(a, n, n)
        .eigenvalues()
        .map_err(|_| ContinuationError::EigenFailed { size: n })?;
    ev.sort_by(|x, y| y.re.total_cmp(&x.re).then(y.im.total_cmp(&x.im)));
    Ok(ev)
}

/// The Floquet multipliers of the row-major n × n monodromy matrix `a`: its eigenvalues by
/// decreasing modulus, with the index of the one closest to 1 (the trivial multiplier of an
/// autonomous system).
pub fn floquet_multipliers(
    a: &[f64],
    n: usize,
) -> Result<(Vec<Complex64>, usize), ContinuationError> {
    let mut ev = eigenvalues(a, n)?;
    ev.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
    let trivial = ev
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1 - 1.0).norm().total_cmp(&(b.1 - 1.0).norm()))
        .map_or(0, |(i, _)| i);
    Ok((ev, trivial))
}

/// Eigenvalues and right eigenvectors (columns, unit 2-norm) of a real n × n row-major matrix.
pub fn eigen(
    a: &[f64],
    n: usize,
) -> Result<(Vec<Complex64>, Vec<Vec<Complex64>>), ContinuationError> {
    let e = mat_from_row_major(a, n, n)
        .eigen()
        .map_err(|_| ContinuationError::EigenFailed { size: n })?;
    let s = e.S().column_vector();
    let u = e.U();
    let vals = (0..n).map(|i| s[i]).collect();
    let vecs = (0..n)
        .map(|j| (0..n).map(|i| u[(i, j)]).collect())
        .collect();
    Ok((vals, vecs))
}

/// ∞-norm of a real vector.
pub fn norm_inf(v: &[f64]) -> f64 {
    v.iter().fold(0.0_f64, |m, x| m.max(x.abs()))
}

/// Euclidean norm of a real vector.
pub fn norm2(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Real dot product.
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The Hermitian inner product `⟨p, q⟩ = Σ conj(p_i) q_i` (Kuznetsov's convention).
pub fn cdot(p: &[Complex64], q: &[Complex64]) -> Complex64 {
    p.iter().zip(q).map(|(a, b)| a.conj() * b).sum()
}

/// A small dense complex LU with partial pivoting (Golub–Van Loan Alg. 3.4.1, pivot of largest
/// modulus), for the characteristic matrix `Δ(λ)` of a delayed system (dimension d). Unlike
/// [`Lu`] it has no singularity check: it is used where `Δ(λ)` is driven singular — det Δ for
/// Newton on the characteristic equation, inverse iteration for the Hopf eigenvectors (with
/// [`SmallLu::regularise`]) — and reports the smallest and largest pivot moduli instead. The
/// delayed-Hopf and root outputs depend on its arithmetic, so it is not replaced by faer's LU.
#[derive(Debug, Clone)]
pub(crate) struct SmallLu {
    lu: Vec<faer::c64>,
    perm: Vec<usize>,
    sign: f64,
    n: usize,
    /// Smallest pivot modulus.
    pub(crate) min_pivot: f64,
    /// Largest pivot modulus.
    pub(crate) max_pivot: f64,
}

impl SmallLu {
    pub(crate) fn factor(mut a: Vec<faer::c64>, n: usize) -> Self {
        let mut perm: Vec<usize> = (0..n).collect();
        let mut sign = 1.0;
        let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
        for k in 0..n {
            let (mut piv, mut best) = (k, a[k * n + k].norm());
            for i in k + 1..n {
                let v = a[i * n + k].norm();
                if v > best {
                    best = v;
                    piv = i;
                }
            }
            if piv != k {
                for j in 0..n {
                    a.swap(k * n + j, piv * n + j);
                }
                perm.swap(k, piv);
                sign = -sign;
            }
            lo = lo.min(best);
            hi = hi.max(best);
            let p = a[k * n + k];
            if best == 0.0 {
                continue;
            }
            for i in k + 1..n {
                let f = a[i * n + k] / p;
                a[i * n + k] = f;
                for j in k + 1..n {
                    let t = a[k * n + j];
                    a[i * n + j] -= f * t;
                }
            }
        }
        if n == 0 {
            lo = 1.0;
            hi = 1.0;
        }
        SmallLu {
            lu: a,
            perm,
            sign,
            n,
            min_pivot: lo,
            max_pivot: hi,
        }
    }

    pub(crate) fn det(&self) -> faer::c64 {
        let mut d = faer::c64::new(self.sign, 0.0);
        for k in 0..self.n {
            d *= self.lu[k * self.n + k];
        }
        d
    }

    /// Replaces exactly zero pivots by a tiny value so that inverse iteration can proceed.
    pub(crate) fn regularise(&mut self) {
        let tiny = (self.max_pivot * 1e-300).max(f64::MIN_POSITIVE) * 1e150;
        for k in 0..self.n {
            if self.lu[k * self.n + k].norm() == 0.0 {
                self.lu[k * self.n + k] = faer::c64::new(tiny, 0.0);
            }
        }
        self.min_pivot = self.min_pivot.max(tiny);
    }

    /// Solves `A x = b` in place.
    pub(crate) fn solve(&self, b: &mut [faer::c64]) {
        let n = self.n;
        let mut y: Vec<faer::c64> = self.perm.iter().map(|&p| b[p]).collect();
        for i in 0..n {
            for j in 0..i {
                let t = self.lu[i * n + j] * y[j];
                y[i] -= t;
            }
        }
        for i in (0..n).rev() {
            for j in i + 1..n {
                let t = self.lu[i * n + j] * y[j];
                y[i] -= t;
            }
            y[i] /= self.lu[i * n + i];
        }
        b.copy_from_slice(&y);
    }

    /// Solves `Aᵀ x = b` in place (plain transpose, no conjugation).
    pub(crate) fn solve_transpose(&self, b: &mut [faer::c64]) {
        let n = self.n;
        // A = Pᵀ L U → Aᵀ = Uᵀ Lᵀ P; solve Uᵀ y = b, Lᵀ z = y, x = Pᵀ z
        let mut y = b.to_vec();
        for i in 0..n {
            for j in 0..i {
                let t = self.lu[j * n + i] * y[j];
                y[i] -= t;
            }
            y[i] /= self.lu[i * n + i];
        }
        for i in (0..n).rev() {
            for j in i + 1..n {
                let t = self.lu[j * n + i] * y[j];
                y[i] -= t;
            }
        }
        for (k, &p) in self.perm.iter().enumerate() {
            b[p] = y[k];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lu_solves_and_refuses_singular() {
        let a = [2.0, 1.0, 1.0, 3.0];
        let x = solve(&a, &[3.0, 5.0], 2, "test").unwrap();
        assert!((x[0] - 0.8).abs() < 1e-15 && (x[1] - 1.4).abs() < 1e-15);
        assert!((Lu::new(&a, 2, "t").unwrap().determinant() - 5.0).abs() < 1e-14);
        assert!((determinant(&a, 2) - 5.0).abs() < 1e-14);
        assert_eq!(determinant(&[1.0, 2.0, 2.0, 4.0], 2), 0.0);
        let p = [0.0, 1.0, 1.0, 0.0];
        assert!((Lu::new(&p, 2, "t").unwrap().determinant() + 1.0).abs() < 1e-15);
        let s = [1.0, 2.0, 2.0, 4.0];
        assert!(matches!(
            solve(&s, &[1.0, 1.0], 2, "s"),
            Err(ContinuationError::SingularMatrix { .. })
        ));
    }

    #[test]
    fn eigenvalues_of_a_rotation_and_shifted_solve() {
        let a = [0.0, -2.0, 2.0, 0.0];
        let ev = eigenvalues(&a, 2).unwrap();
        assert!((ev[0] - Complex64::new(0.0, 2.0)).norm() < 1e-14);
        let b = [Complex64::new(1.0, 0.0), Complex64::new(0.0, 1.0)];
        let x = solve_shifted(&a, 2, Complex64::new(0.0, 1.0), &b, "t").unwrap();
        // check (A − iI) x = b
        let r0 = -Complex64::i() * x[0] - 2.0 * x[1] - b[0];
        let r1 = 2.0 * x[0] - Complex64::i() * x[1] - b[1];
        assert!(r0.norm() < 1e-14 && r1.norm() < 1e-14);
    }
}
