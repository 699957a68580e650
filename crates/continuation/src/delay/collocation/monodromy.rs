//! The discretised monodromy operator of a delayed cycle factored once and applied to any number
//! of histories, and its dominant non-trivial multipliers by subspace iteration.
//!
//! [`DelayCycleProblem::propagate_histories`] maps histories to their images under M by a block
//! forward substitution over the period (see the `floquet` module). Its interval blocks and
//! their couplings to earlier points depend on the orbit only, so they are factored once
//! ([`MonodromyFactors`]) and every application is one substitution with the kept LU factors,
//! the same arithmetic as the unfactored propagation.
//!
//! On a cycle of about 1 000 intervals of degree 7 the dense M has ≈ 1 400 rows and its
//! eigenvalues cost a Hessenberg QR of that size; the multipliers that decide stability are the
//! few of largest modulus. Subspace iteration with Rayleigh–Ritz (Saad, *Numerical Methods for
//! Large Eigenvalue Problems*, 2nd ed., SIAM 2011, §5.2; Golub & Van Loan, *Matrix
//! Computations*, 4th ed., §8.2.4 orthogonal iteration) on the operator deflated by the trivial
//! mode v = ẇ, `A = P M P` with `P = I − v̂ v̂ᵀ` (the block A of the Householder deflation of
//! `DeflatedFloquet`, in another basis of the complement of v), converges to the p dominant
//! eigenvalues of A at the rate `|μ_{p+1}| / |μ_i|`: with `Q` an orthonormal basis orthogonal to
//! v, `Y = P M Q`, the Ritz values are the eigenvalues of `H = Qᵀ Y` and the residual
//! `‖Y − Q H‖_F` measures how far span Q is from an invariant subspace of A.

use super::{BlockLu, ContinuationError, DelayCycleProblem, DelayedSystem, Entry, RowValue};
use crate::core::linalg::eigen;
use num_complex::Complex64;

/// One interval of the factored monodromy operator: its first extended point, its couplings to
/// earlier points `(row in the block, extended value index, coefficient)` in the order of the
/// collocation entries, and the LU factors of its block.
struct FactoredInterval {
    first: usize,
    couplings: Vec<(usize, usize, f64)>,
    lu: BlockLu,
}

/// The monodromy operator of one orbit, factored (see the module documentation).
pub struct MonodromyFactors {
    d: usize,
    /// History values (points × d), the dimension of M.
    size: usize,
    /// Extended points (history and period).
    total: usize,
    /// The first point value of the period's last H intervals (the image history).
    out_start: usize,
    /// The intervals of the period in order.
    intervals: Vec<FactoredInterval>,
}

impl MonodromyFactors {
    /// The dimension of M (history values).
    pub fn size(&self) -> usize {
        self.size
    }

    /// `M V` for the k histories in the columns of the row-major `size × k` array `histories`.
    pub fn apply(&self, histories: &[f64], k: usize) -> Result<Vec<f64>, ContinuationError> {
        if histories.len() != self.size * k {
            return Err(ContinuationError::InvalidInput(format!(
                "{} history values for {k} histories of {} values",
                histories.len(),
                self.size
            )));
        }
        let d = self.d;
        let mut x = histories.to_vec();
        x.resize(self.total * d * k, 0.0);
        for FactoredInterval {
            first,
            couplings,
            lu,
        } in &self.intervals
        {
            let bs = lu.n;
            let mut rhs = vec![0.0; bs * k];
            for &(r, pv, value) in couplings {
                let src = &x[pv * k..(pv + 1) * k];
                for (o, s) in rhs[r * k..(r + 1) * k].iter_mut().zip(src) {
                    *o -= value * s;
                }
            }
            lu.solve_many(&mut rhs, k);
            x[first * d * k..(first * d + bs) * k].copy_from_slice(&rhs);
        }
        let out = x[self.out_start * k..(self.out_start + self.size) * k].to_vec();
        if out.iter().any(|v| !v.is_finite()) {
            return Err(ContinuationError::NonFinite {
                quantity: "monodromy operator",
                at: Vec::new(),
            });
        }
        Ok(out)
    }
}

impl<S: DelayedSystem + ?Sized> DelayCycleProblem<'_, S> {
    /// The monodromy operator at u factored for repeated application (see the module
    /// documentation).
    pub fn monodromy_factors(&self, u: &[f64]) -> Result<MonodromyFactors, ContinuationError> {
        let (nt, m, d) = (self.mesh.ntst, self.mesh.ncol, self.d);
        let hcount = self.history_intervals(self.history_length(u));
        let hp = hcount * m + 1;
        let total = (hcount + nt) * m + 1;
        let ext = |shift: i64, point: usize| -> Option<usize> {
            let e = (hcount * m) as i64 + shift * (nt * m) as i64 + point as i64;
            usize::try_from(e).ok().filter(|&e| e < total)
        };
        let nc = self.collocation_rows();
        let mut rows = vec![RowValue::default(); nc];
        let mut ent = Vec::with_capacity(nc * 12 * (m + 1));
        self.visit(u, false, &mut rows, Some(&mut ent))?;
        let bs = m * d;
        let mut ent_by_interval: Vec<Vec<Entry>> = vec![Vec::new(); nt];
        for e in ent {
            ent_by_interval[e.row / bs].push(e);
        }
        let mut intervals = Vec::with_capacity(nt);
        for (j, list) in ent_by_interval.iter().enumerate() {
            let first = ext(0, j * m + 1).expect("own interval is in range");
            let mut a = vec![0.0; bs * bs];
            let mut couplings = Vec::new();
            for e in list {
                let r = e.row - j * bs;
                let pe = ext(e.shift, e.point).ok_or_else(|| {
                    ContinuationError::InvalidInput("delayed time outside the history".into())
                })?;
                if pe >= first && pe < first + m {
                    a[r * bs + (pe - first) * d + e.comp] += e.value;
                } else if pe < first {
                    couplings.push((r, pe * d + e.comp, e.value));
                } else {
                    return Err(ContinuationError::InvalidInput(
                        "a delayed time lies after its collocation point".into(),
                    ));
                }
            }
            let lu = BlockLu::new(a, bs).ok_or(ContinuationError::SingularMatrix {
                what: "monodromy collocation block",
                size: bs,
                pivot_ratio: 0.0,
            })?;
            intervals.push(FactoredInterval {
                first,
                couplings,
                lu,
            });
        }
        Ok(MonodromyFactors {
            d,
            size: hp * d,
            total,
            out_start: nt * m * d,
            intervals,
        })
    }

    /// The trivial-mode eigen-residual and the dominant non-trivial multipliers at u by
    /// subspace iteration ([`DominantMultipliers`], the module documentation), from one
    /// factorisation of M. The eigen-residual is that of
    /// [`DelayCycleProblem::trivial_mode_residual`] to the last bit.
    pub fn dominant_multipliers(
        &self,
        u: &[f64],
        o: &SubspaceIteration,
    ) -> Result<DominantMultipliers, ContinuationError> {
        let factors = self.monodromy_factors(u)?;
        let v = self.trivial_mode(u);
        let mv = factors.apply(&v, 1)?;
        let r2: f64 = mv.iter().zip(&v).map(|(a, b)| (a - b).powi(2)).sum();
        let v2: f64 = v.iter().map(|x| x * x).sum();
        if v2 == 0.0 {
            return Err(ContinuationError::InvalidInput(
                "the orbit is constant: no trivial Floquet mode".into(),
            ));
        }
        let mut iterated = subspace_iteration(&factors, &v, o)?;
        iterated.eigen_residual = (r2 / v2).sqrt();
        iterated.trivial = mv.iter().zip(&v).map(|(a, b)| a * b).sum::<f64>() / v2;
        Ok(iterated)
    }
}

/// Options of the subspace iteration ([`DelayCycleProblem::dominant_multipliers`]). Every
/// default is documented on its field.
#[derive(Debug, Clone, PartialEq)]
pub struct SubspaceIteration {
    /// Vectors p of the iterated basis (besides the trivial mode). Default 4.
    pub vectors: usize,
    /// The Ritz pairs of largest modulus that must converge (a complex pair counts twice; the
    /// conjugate of a converged one converges with it). Default 1 (the multiplier that decides
    /// stability).
    pub required: usize,
    /// A Ritz pair (θ, Q s), ‖s‖ = 1, is converged when `‖P M Q s − θ Q s‖₂` is at most this.
    /// Default 1e-10.
    pub tolerance: f64,
    /// Iterations at most. Default 60.
    pub max_iterations: usize,
}

impl Default for SubspaceIteration {
    fn default() -> Self {
        SubspaceIteration {
            vectors: 4,
            required: 1,
            tolerance: 1e-10,
            max_iterations: 60,
        }
    }
}

/// The result of [`DelayCycleProblem::dominant_multipliers`].
#[derive(Debug, Clone, PartialEq)]
pub struct DominantMultipliers {
    /// `‖M v − v‖₂ / ‖v‖₂` of the trivial mode v = ẇ.
    pub eigen_residual: f64,
    /// The trivial multiplier as the Rayleigh quotient `vᵀ M v / vᵀ v` (within
    /// `eigen_residual` of 1).
    pub trivial: f64,
    /// The Ritz values of the deflated operator by decreasing modulus (the dominant non-trivial
    /// multipliers once converged).
    pub multipliers: Vec<Complex64>,
    /// The residual `‖P M Q s − θ Q s‖₂` of each Ritz pair, in the order of `multipliers`.
    pub residuals: Vec<f64>,
    /// Iterations taken.
    pub iterations: usize,
    /// Whether the `required` dominant Ritz pairs reached the tolerance.
    pub converged: bool,
}

/// Orthonormalises the `p` row-major columns of `x` (`n × p`) against the unit vector `vhat`
/// and each other by modified Gram–Schmidt, twice (Giraud et al., *Numer. Math.* 101 (2005) 87:
/// twice is enough); a column that vanishes is replaced by a fresh deterministic one.
fn orthonormalise(x: &mut [f64], n: usize, p: usize, vhat: &[f64]) {
    for c in 0..p {
        for attempt in 0..3 {
            for _ in 0..2 {
                let proj: f64 = (0..n).map(|i| x[i * p + c] * vhat[i]).sum();
                (0..n).for_each(|i| x[i * p + c] -= proj * vhat[i]);
                for b in 0..c {
                    let proj: f64 = (0..n).map(|i| x[i * p + c] * x[i * p + b]).sum();
                    (0..n).for_each(|i| x[i * p + c] -= proj * x[i * p + b]);
                }
            }
            let norm = (0..n).map(|i| x[i * p + c].powi(2)).sum::<f64>().sqrt();
            if norm > 1e-300 {
                (0..n).for_each(|i| x[i * p + c] /= norm);
                break;
            }
            (0..n).for_each(|i| x[i * p + c] = start_entry(i, c + p * (attempt + 1)));
        }
    }
}

/// Entry i of the deterministic start vector c: `sin(1 + i (c + 1) · 0.7548…)`, the golden
/// ratio's fractional part as a frequency (no seed, no two columns alike).
fn start_entry(i: usize, c: usize) -> f64 {
    (1.0 + i as f64 * (c + 1) as f64 * 0.754_877_666_246_692_7).sin()
}

/// The Ritz values of `H` (p × p) by decreasing modulus with the residuals `‖R s‖₂` of their unit
/// Ritz vectors s, `R = Y − Q H` row-major `n × p`.
fn ritz_pairs(
    h: &[f64],
    r: &[f64],
    n: usize,
    p: usize,
) -> Result<Vec<(Complex64, f64)>, ContinuationError> {
    let (values, vectors) = eigen(h, p)?;
    let mut pairs: Vec<(Complex64, f64)> = values
        .iter()
        .zip(&vectors)
        .map(|(&theta, s)| {
            let r2: f64 = (0..n)
                .map(|i| {
                    (0..p)
                        .map(|b| s[b] * r[i * p + b])
                        .sum::<Complex64>()
                        .norm_sqr()
                })
                .sum();
            (theta, r2.sqrt())
        })
        .collect();
    pairs.sort_by(|a, b| b.0.norm().total_cmp(&a.0.norm()));
    Ok(pairs)
}

/// Subspace iteration with Rayleigh–Ritz on `P M P` (see the module documentation).
fn subspace_iteration(
    factors: &MonodromyFactors,
    v: &[f64],
    o: &SubspaceIteration,
) -> Result<DominantMultipliers, ContinuationError> {
    let (n, p) = (factors.size(), o.vectors.max(1));
    let required = o.required.clamp(1, p);
    let vnorm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let vhat: Vec<f64> = v.iter().map(|x| x / vnorm).collect();
    let mut q: Vec<f64> = (0..n * p).map(|e| start_entry(e / p, e % p)).collect();
    orthonormalise(&mut q, n, p, &vhat);
    let (mut pairs, mut h) = (Vec::new(), vec![0.0; p * p]);
    let (mut iterations, mut converged) = (0, false);
    while iterations < o.max_iterations && !converged {
        iterations += 1;
        let mut y = factors.apply(&q, p)?;
        for c in 0..p {
            let proj: f64 = (0..n).map(|i| y[i * p + c] * vhat[i]).sum();
            (0..n).for_each(|i| y[i * p + c] -= proj * vhat[i]);
        }
        // H = Qᵀ Y and the residual R = Y − Q H
        for a in 0..p {
            for b in 0..p {
                h[a * p + b] = (0..n).map(|i| q[i * p + a] * y[i * p + b]).sum();
            }
        }
        let r: Vec<f64> = (0..n * p)
            .map(|e| {
                let (i, b) = (e / p, e % p);
                y[e] - (0..p).map(|a| q[i * p + a] * h[a * p + b]).sum::<f64>()
            })
            .collect();
        pairs = ritz_pairs(&h, &r, n, p)?;
        converged = pairs[..required].iter().all(|pr| pr.1 <= o.tolerance);
        orthonormalise(&mut y, n, p, &vhat);
        q = y;
    }
    Ok(DominantMultipliers {
        eigen_residual: f64::NAN,
        trivial: f64::NAN,
        multipliers: pairs.iter().map(|pr| pr.0).collect(),
        residuals: pairs.iter().map(|pr| pr.1).collect(),
        iterations,
        converged,
    })
}
