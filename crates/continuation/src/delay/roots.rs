//! Characteristic roots of linear constant-delay systems: DDEs and semi-explicit DDAEs with a
//! renewal (difference) part.
//!
//! # The linear problem
//! At an equilibrium, a DDE `x' = f(x, x(t−τ_1), …)` or a DDAE `x' = f(w, w_d)`, `0 = g(w, w_d)`,
//! `w = (x, z)`, linearises to
//!
//! ```text
//! E w'(t) = A_0 w(t) + Σ_k A_k w(t − τ_k),     E = diag(1, …, 1, 0, …, 0),
//! ```
//!
//! with the characteristic matrix `Δ(λ) = λE − A_0 − Σ_k A_k e^{−λτ_k}`; the characteristic roots
//! are the zeros of `det Δ(λ)`.
//!
//! # Method
//! 1. **Pseudospectral discretisation of the infinitesimal generator** (Breda, Maset &
//!    Vermiglio, *SIAM J. Sci. Comput.* 27 (2005) 482; *Stability of Linear Delay Differential
//!    Equations*, Springer 2015): the state `w(t + θ)`, `θ ∈ [−τ_max, 0]`, is represented by its
//!    values at the N + 1 Chebyshev extremal nodes `θ_j = τ_max (cos(jπ/N) − 1)/2`. The rows
//!    `j ≥ 1` differentiate the interpolant (`λ u_j = Σ_l D_jl u_l`), the row `j = 0` imposes the
//!    equation itself, `E λ u_0 = A_0 u_0 + Σ_k A_k Σ_l ℓ_l(−τ_k) u_l` (barycentric Lagrange
//!    weights). For a DDAE the algebraic (renewal) rows of `E` are zero: the discretisation is the
//!    pencil `λ M U = L U` with `M = diag(E, I, …, I)` singular, solved by the real shift-invert
//!    `(L − σM)^{−1} M` whose eigenvalues `μ = 1/(λ − σ)` map the infinite eigenvalues to 0.
//! 2. **Newton refinement** of every candidate inside the trusted region `|λ| ≤ c·N/τ_max` on
//!    `det Δ(λ) = 0`: `λ ← λ − 1/tr(Δ(λ)^{−1} Δ'(λ))`, `Δ'(λ) = E + Σ τ_k A_k e^{−λτ_k}` (since
//!    `(det Δ)'/det Δ = tr(Δ^{−1}Δ')`). The refined roots are exact up to rounding whatever N.
//! 3. **Neutral part.** For `|λ| → ∞` the differential components are `O(1/λ)` relative to the
//!    algebraic ones, so the roots approach those of the difference operator
//!    `G_0 z(t) + Σ G_k z(t − τ_k) = 0` (`G_k` the algebraic–algebraic blocks of `A_k`). For one
//!    delay its roots form chains `λ = (ln|ν| + i(arg ν + 2πk))/τ`, ν the eigenvalues of
//!    `−G_0^{−1} G_1`, whose asymptotic real part `ln ρ(−G_0^{−1}G_1)/τ` is reported. If it is
//!    not negative the system has infinitely many roots in the closed right half-plane and the
//!    count of unstable roots is infinite (`None`). For several delays the bound γ solving
//!    `Σ_k ‖G_0^{−1}G_k‖ e^{−γτ_k} = 1` is reported instead (an upper bound of the chain
//!    abscissae, Hale & Verduyn Lunel, *Introduction to Functional Differential Equations*, §9.3).

use crate::core::linalg::SmallLu;
use faer::linalg::solvers::Solve;
use faer::{c64, Mat};
use prv_model::{DelayAlgebraicSystem, DelayVectorField};
use thiserror::Error;

/// Everything that can go wrong in the delay-root and delayed Hopf computations.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum DelayError {
    /// Inconsistent dimensions of the linear system.
    #[error("dimension mismatch: {what} has length {got}, expected {expected}")]
    Dimension {
        /// What has the wrong length.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Given length.
        got: usize,
    },
    /// A delay is not positive and finite.
    #[error("delay {index} is {value}; delays must be positive and finite")]
    InvalidDelay {
        /// Index of the delay.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A matrix entry or a model output is not finite.
    #[error("non-finite value in {what}")]
    NonFinite {
        /// Where.
        what: &'static str,
    },
    /// An option is out of range.
    #[error("invalid option `{name}`: {reason}")]
    InvalidOption {
        /// Option name.
        name: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// A dense eigenvalue computation failed.
    #[error("eigenvalue computation failed for a {dim} x {dim} matrix")]
    Eigen {
        /// Matrix dimension.
        dim: usize,
    },
    /// A matrix that must be invertible is singular (to working precision).
    #[error("singular matrix in {what} (pivot ratio {pivot_ratio:.3e})")]
    Singular {
        /// Which matrix.
        what: &'static str,
        /// Smallest over largest pivot modulus.
        pivot_ratio: f64,
    },
    /// Newton's method did not converge.
    #[error("Newton did not converge in {what} after {iterations} iterations (last step {last_step:.3e})")]
    NewtonFailed {
        /// Which Newton solve.
        what: &'static str,
        /// Iterations done.
        iterations: usize,
        /// Size of the last step.
        last_step: f64,
    },
    /// No sign change of the real part was found where one was expected.
    #[error("no crossing of the imaginary axis between {a} and {b}")]
    NoCrossing {
        /// Bracket start.
        a: f64,
        /// Bracket end.
        b: f64,
    },
    /// The system family could not be evaluated (message from the caller's model).
    #[error("system evaluation failed at parameter {parameter}: {message}")]
    Family {
        /// Parameter value.
        parameter: f64,
        /// The model's message.
        message: String,
    },
}

/// A linear constant-delay system `E w' = A_0 w + Σ_k A_k w(t − τ_k)` with diagonal `E`.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearDelaySystem {
    dim: usize,
    mass: Vec<f64>,
    delays: Vec<f64>,
    blocks: Vec<f64>,
}

impl LinearDelaySystem {
    /// A linear system of dimension `dim` with diagonal mass `mass` (1 for differential, 0 for
    /// algebraic components; other values scale the derivative), delays `τ_1 … τ_m` and stacked
    /// row-major blocks `[A_0, A_1, …, A_m]`.
    pub fn new(
        dim: usize,
        mass: Vec<f64>,
        delays: Vec<f64>,
        blocks: Vec<f64>,
    ) -> Result<Self, DelayError> {
        if mass.len() != dim {
            return Err(DelayError::Dimension {
                what: "mass",
                expected: dim,
                got: mass.len(),
            });
        }
        let need = dim * dim * (1 + delays.len());
        if blocks.len() != need {
            return Err(DelayError::Dimension {
                what: "blocks",
                expected: need,
                got: blocks.len(),
            });
        }
        for (index, &value) in delays.iter().enumerate() {
            if !(value.is_finite() && value > 0.0) {
                return Err(DelayError::InvalidDelay { index, value });
            }
        }
        if !blocks.iter().chain(&mass).all(|v| v.is_finite()) {
            return Err(DelayError::NonFinite {
                what: "linearisation",
            });
        }
        Ok(LinearDelaySystem {
            dim,
            mass,
            delays,
            blocks,
        })
    }

    /// The linearisation of a DDE at the equilibrium `x` (E = I).
    pub fn from_dde<S: DelayVectorField + ?Sized>(
        sys: &S,
        x: &[f64],
        p: &[f64],
    ) -> Result<Self, DelayError> {
        let n = sys.dim();
        let m = sys.n_delays();
        let (delays, xd, blocks) = linearise_parts(n, m, x, p, |d| sys.delays(p, d))?;
        let mut blocks = blocks;
        sys.delay_jacobians(x, &xd, p, &mut blocks);
        Self::new(n, vec![1.0; n], delays, blocks)
    }

    /// The linearisation of a DDAE at the equilibrium `w = (x, z)` (E = diag(I_n, 0_m)).
    pub fn from_ddae<S: DelayAlgebraicSystem + ?Sized>(
        sys: &S,
        w: &[f64],
        p: &[f64],
    ) -> Result<Self, DelayError> {
        let n = sys.dim_differential();
        let d = n + sys.dim_algebraic();
        let m = sys.n_delays();
        let (delays, wd, blocks) = linearise_parts(d, m, w, p, |o| sys.delays(p, o))?;
        let mut blocks = blocks;
        sys.delay_jacobians(w, &wd, p, &mut blocks);
        let mass = (0..d).map(|i| if i < n { 1.0 } else { 0.0 }).collect();
        Self::new(d, mass, delays, blocks)
    }

    /// State dimension.
    pub fn dim(&self) -> usize {
        self.dim
    }
    /// The diagonal of E.
    pub fn mass(&self) -> &[f64] {
        &self.mass
    }
    /// The delays.
    pub fn delays(&self) -> &[f64] {
        &self.delays
    }
    /// The stacked blocks `[A_0, A_1, …]`.
    pub fn blocks(&self) -> &[f64] {
        &self.blocks
    }
    /// The largest delay.
    pub fn max_delay(&self) -> f64 {
        self.delays.iter().fold(0.0, |a: f64, &b| a.max(b))
    }
    fn block(&self, k: usize) -> &[f64] {
        let s = self.dim * self.dim;
        &self.blocks[k * s..(k + 1) * s]
    }

    /// `Δ(λ) = λE − A_0 − Σ_k A_k e^{−λτ_k}`, row-major.
    pub fn characteristic_matrix(&self, lambda: c64) -> Vec<c64> {
        let d = self.dim;
        let mut out: Vec<c64> = self.block(0).iter().map(|&a| c64::new(-a, 0.0)).collect();
        for i in 0..d {
            out[i * d + i] += lambda * self.mass[i];
        }
        for (k, &tau) in self.delays.iter().enumerate() {
            let e = (-lambda * tau).exp();
            for (o, &a) in out.iter_mut().zip(self.block(k + 1)) {
                *o -= e * a;
            }
        }
        out
    }

    /// `Δ'(λ) = E + Σ_k τ_k A_k e^{−λτ_k}`, row-major.
    pub fn characteristic_derivative(&self, lambda: c64) -> Vec<c64> {
        let d = self.dim;
        let mut out = vec![c64::new(0.0, 0.0); d * d];
        for i in 0..d {
            out[i * d + i] = c64::new(self.mass[i], 0.0);
        }
        for (k, &tau) in self.delays.iter().enumerate() {
            let e = (-lambda * tau).exp() * tau;
            for (o, &a) in out.iter_mut().zip(self.block(k + 1)) {
                *o += e * a;
            }
        }
        out
    }

    /// `det Δ(λ)` and the Newton quotient `tr(Δ(λ)^{−1}Δ'(λ)) = (det Δ)'(λ)/det Δ(λ)`; the
    /// quotient is `None` where Δ(λ) is exactly singular.
    pub fn det_and_log_derivative(&self, lambda: c64) -> (c64, Option<c64>) {
        let lu = SmallLu::factor(self.characteristic_matrix(lambda), self.dim);
        let det = lu.det();
        if lu.min_pivot == 0.0 {
            return (det, None);
        }
        let dp = self.characteristic_derivative(lambda);
        let d = self.dim;
        let mut tr = c64::new(0.0, 0.0);
        let mut col = vec![c64::new(0.0, 0.0); d];
        for j in 0..d {
            for i in 0..d {
                col[i] = dp[i * d + j];
            }
            lu.solve(&mut col);
            tr += col[j];
        }
        (det, Some(tr))
    }

    /// The asymptotic chain of the neutral (renewal) part, if the system has algebraic
    /// components that enter with a delay (see the module docs).
    pub fn neutral_chain(&self) -> Result<Option<NeutralChain>, DelayError> {
        let alg: Vec<usize> = (0..self.dim).filter(|&i| self.mass[i] == 0.0).collect();
        let ma = alg.len();
        if ma == 0 {
            return Ok(None);
        }
        let sub = |k: usize| -> Vec<f64> {
            let b = self.block(k);
            let mut s = Vec::with_capacity(ma * ma);
            for &i in &alg {
                for &j in &alg {
                    s.push(b[i * self.dim + j]);
                }
            }
            s
        };
        let g0 = sub(0);
        let g0m = Mat::<f64>::from_fn(ma, ma, |i, j| g0[i * ma + j]);
        let lu = g0m.partial_piv_lu();
        let ratio = pivot_ratio_real(lu.U());
        if ratio <= 1e-13 {
            return Err(DelayError::Singular {
                what: "the algebraic block G_0 (the DDAE is not of index one)",
                pivot_ratio: ratio,
            });
        }
        // T_k = −G_0^{-1} G_k
        let mut ts = Vec::new();
        for k in 1..=self.delays.len() {
            let gk = sub(k);
            let gkm = Mat::<f64>::from_fn(ma, ma, |i, j| -gk[i * ma + j]);
            let t = lu.solve(&gkm);
            ts.push(t);
        }
        let nonzero: Vec<usize> = (0..ts.len())
            .filter(|&k| (0..ma).any(|i| (0..ma).any(|j| ts[k][(i, j)] != 0.0)))
            .collect();
        if nonzero.is_empty() {
            return Ok(None);
        }
        if nonzero.len() == 1 {
            let k = nonzero[0];
            let tau = self.delays[k];
            let ev = ts[k]
                .eigenvalues()
                .map_err(|_| DelayError::Eigen { dim: ma })?;
            let multipliers: Vec<c64> = ev.into_iter().filter(|v| v.norm() > 0.0).collect();
            let rho = multipliers.iter().fold(0.0_f64, |a, v| a.max(v.norm()));
            if rho == 0.0 {
                return Ok(None);
            }
            return Ok(Some(NeutralChain {
                multipliers,
                delay: Some(tau),
                abscissa: rho.ln() / tau,
                exact: true,
            }));
        }
        // several delays: γ with Σ ‖T_k‖ e^{−γ τ_k} = 1 (a decreasing function of γ)
        let norms: Vec<(f64, f64)> = nonzero
            .iter()
            .map(|&k| {
                let t = &ts[k];
                let nrm = (0..ma)
                    .map(|i| (0..ma).map(|j| t[(i, j)].abs()).sum::<f64>())
                    .fold(0.0, f64::max);
                (nrm, self.delays[k])
            })
            .collect();
        let phi = |g: f64| norms.iter().map(|(n, t)| n * (-g * t).exp()).sum::<f64>() - 1.0;
        let (mut lo, mut hi) = (-1.0_f64, 1.0_f64);
        while phi(lo) < 0.0 {
            lo *= 2.0;
        }
        while phi(hi) > 0.0 {
            hi *= 2.0;
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if phi(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Ok(Some(NeutralChain {
            multipliers: Vec::new(),
            delay: None,
            abscissa: hi,
            exact: false,
        }))
    }
}

type Parts = (Vec<f64>, Vec<f64>, Vec<f64>);

fn linearise_parts(
    d: usize,
    m: usize,
    x: &[f64],
    _p: &[f64],
    delays: impl FnOnce(&mut [f64]),
) -> Result<Parts, DelayError> {
    if x.len() != d {
        return Err(DelayError::Dimension {
            what: "equilibrium",
            expected: d,
            got: x.len(),
        });
    }
    let mut tau = vec![0.0; m];
    delays(&mut tau);
    let xd: Vec<f64> = (0..m).flat_map(|_| x.iter().copied()).collect();
    Ok((tau, xd, vec![0.0; d * d * (1 + m)]))
}

fn pivot_ratio_real(u: faer::MatRef<'_, f64>) -> f64 {
    let n = u.nrows();
    let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
    for i in 0..n {
        let v = u[(i, i)].abs();
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if n == 0 || hi == 0.0 {
        0.0
    } else {
        lo / hi
    }
}

/// The asymptotic root chain(s) of the difference operator of a DDAE.
#[derive(Debug, Clone, PartialEq)]
pub struct NeutralChain {
    /// One delay: the eigenvalues ν of `−G_0^{−1}G_1`; the chains are
    /// `λ = (ln|ν| + i(arg ν + 2πk))/τ`. Empty for several delays.
    pub multipliers: Vec<c64>,
    /// The delay of the chains (one delay only).
    pub delay: Option<f64>,
    /// The asymptotic real part of the rightmost chain (exact for one delay, an upper bound
    /// otherwise).
    pub abscissa: f64,
    /// Whether `abscissa` is exact.
    pub exact: bool,
}

impl NeutralChain {
    /// The k-th root of the chain of multiplier `j` (one delay only).
    pub fn root(&self, j: usize, k: i64) -> Option<c64> {
        let tau = self.delay?;
        let nu = *self.multipliers.get(j)?;
        Some(c64::new(
            nu.norm().ln() / tau,
            (nu.arg() + 2.0 * std::f64::consts::PI * k as f64) / tau,
        ))
    }
}

/// Options of [`characteristic_roots`].
#[derive(Debug, Clone, PartialEq)]
pub struct RootOptions {
    /// Number N of Chebyshev intervals (N + 1 nodes) on `[−τ_max, 0]`.
    pub nodes: usize,
    /// Trusted region `|λ| ≤ trust · N / τ_max`: candidates outside are discarded.
    pub trust: f64,
    /// Candidates with `Re λ` below this are discarded (default −∞: keep all).
    pub min_real: f64,
    /// Newton stops when `|step| ≤ newton_tol · max(1, |λ|)`.
    pub newton_tol: f64,
    /// Maximum Newton iterations per root.
    pub max_newton: usize,
    /// Roots with `|Re λ| ≤ zero_tol · max(1, |λ|)` count as critical, not unstable.
    pub zero_tol: f64,
}

impl Default for RootOptions {
    fn default() -> Self {
        RootOptions {
            nodes: 40,
            trust: 1.0,
            min_real: f64::NEG_INFINITY,
            newton_tol: 1e-14,
            max_newton: 40,
            zero_tol: 1e-10,
        }
    }
}

/// One refined characteristic root.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Root {
    /// The root.
    pub lambda: c64,
    /// The eigenvalue of the discretised generator it was refined from.
    pub discretised: c64,
    /// Newton iterations.
    pub iterations: usize,
    /// Modulus of the last Newton step.
    pub last_step: f64,
}

/// The computed spectrum with diagnostics.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    /// Refined roots in the trusted region, sorted by decreasing real part.
    pub roots: Vec<Root>,
    /// Roots with positive real part (counted with their conjugates); `None` if the neutral
    /// chain is not stable (infinitely many roots with `Re λ ≥ 0`).
    pub unstable_count: Option<usize>,
    /// Roots on the imaginary axis to within `zero_tol`.
    pub critical_count: usize,
    /// The neutral chain, for a DDAE whose algebraic part is delayed.
    pub neutral: Option<NeutralChain>,
    /// Number of Chebyshev intervals N.
    pub nodes: usize,
    /// Dimension of the discretised generator, `d(N + 1)`.
    pub discretisation_dim: usize,
    /// Trusted radius used.
    pub trust_radius: f64,
    /// Candidates inside the trusted region whose Newton refinement failed: spurious eigenvalues
    /// of the discretisation, which lie far in the left half-plane (where `e^{−λτ}` is huge and
    /// `det Δ` has no zero nearby). A failed candidate with `Re λ > −zero_tol` is an error.
    pub failed_refinements: usize,
    /// The largest real part among the failed candidates.
    pub failed_max_re: Option<f64>,
}

impl Spectrum {
    /// The root with the largest real part.
    pub fn rightmost(&self) -> Option<c64> {
        self.roots.first().map(|r| r.lambda)
    }
}

/// Chebyshev extremal nodes on [−τ, 0] (θ_0 = 0, θ_N = −τ) and the differentiation matrix in θ.
fn chebyshev(n: usize, tau: f64) -> (Vec<f64>, Vec<f64>) {
    let pi = std::f64::consts::PI;
    let x: Vec<f64> = (0..=n).map(|j| (pi * j as f64 / n as f64).cos()).collect();
    let c = |j: usize| if j == 0 || j == n { 2.0 } else { 1.0 };
    let np = n + 1;
    let mut dm = vec![0.0; np * np];
    for i in 0..np {
        let mut s = 0.0;
        for j in 0..np {
            if i != j {
                let sign = if (i + j) % 2 == 0 { 1.0 } else { -1.0 };
                let v = c(i) / c(j) * sign / (x[i] - x[j]);
                dm[i * np + j] = v * 2.0 / tau;
                s += v;
            }
        }
        dm[i * np + i] = -s * 2.0 / tau;
    }
    let theta = x.iter().map(|&xi| 0.5 * tau * (xi - 1.0)).collect();
    (theta, dm)
}

/// Barycentric Lagrange weights `ℓ_j(t)` on Chebyshev extremal nodes.
fn lagrange_at(theta: &[f64], t: f64) -> Vec<f64> {
    let n = theta.len() - 1;
    let mut out = vec![0.0; n + 1];
    if let Some(j) = theta
        .iter()
        .position(|&th| (th - t).abs() <= 1e-15 * (1.0 + t.abs()))
    {
        out[j] = 1.0;
        return out;
    }
    let mut s = 0.0;
    for j in 0..=n {
        let w = if j % 2 == 0 { 1.0 } else { -1.0 } * if j == 0 || j == n { 0.5 } else { 1.0 };
        out[j] = w / (t - theta[j]);
        s += out[j];
    }
    out.iter_mut().for_each(|v| *v /= s);
    out
}

/// Newton on `det Δ(λ) = 0` from `start`.
pub fn refine_root(
    sys: &LinearDelaySystem,
    start: c64,
    tol: f64,
    max_iter: usize,
) -> Result<Root, DelayError> {
    let mut lambda = start;
    let mut last = f64::INFINITY;
    for it in 1..=max_iter {
        let (_, q) = sys.det_and_log_derivative(lambda);
        let Some(q) = q else {
            return Ok(Root {
                lambda,
                discretised: start,
                iterations: it,
                last_step: 0.0,
            });
        };
        let step = -1.0 / q;
        if !step.re.is_finite() || !step.im.is_finite() {
            return Err(DelayError::NewtonFailed {
                what: "characteristic root",
                iterations: it,
                last_step: last,
            });
        }
        lambda += step;
        last = step.norm();
        if last <= tol * lambda.norm().max(1.0) {
            return Ok(Root {
                lambda,
                discretised: start,
                iterations: it,
                last_step: last,
            });
        }
    }
    Err(DelayError::NewtonFailed {
        what: "characteristic root",
        iterations: max_iter,
        last_step: last,
    })
}

/// The eigenvalues of the pseudospectral discretisation of the generator (unrefined).
pub fn discretised_eigenvalues(
    sys: &LinearDelaySystem,
    nodes: usize,
) -> Result<Vec<c64>, DelayError> {
    if nodes < 2 {
        return Err(DelayError::InvalidOption {
            name: "nodes",
            reason: format!("{nodes} < 2"),
        });
    }
    let d = sys.dim;
    let n = nodes;
    let np = n + 1;
    let big = d * np;
    let tau = sys.max_delay();
    let mut l = Mat::<f64>::zeros(big, big);
    if sys.delays.is_empty() || tau == 0.0 {
        // no delay: the pencil (E, A_0)
        let a0 = sys.block(0);
        let l0 = Mat::<f64>::from_fn(d, d, |i, j| a0[i * d + j]);
        return pencil_eigenvalues(l0, &sys.mass);
    }
    let (theta, dm) = chebyshev(n, tau);
    let a0 = sys.block(0);
    for i in 0..d {
        for j in 0..d {
            l[(i, j)] += a0[i * d + j];
        }
    }
    for (k, &tk) in sys.delays.iter().enumerate() {
        let w = lagrange_at(&theta, -tk);
        let ak = sys.block(k + 1);
        for (col, &wl) in w.iter().enumerate() {
            if wl == 0.0 {
                continue;
            }
            for i in 0..d {
                for j in 0..d {
                    l[(i, col * d + j)] += wl * ak[i * d + j];
                }
            }
        }
    }
    for r in 1..np {
        for c in 0..np {
            let v = dm[r * np + c];
            for i in 0..d {
                l[(r * d + i, c * d + i)] = v;
            }
        }
    }
    let mut mass = vec![1.0; big];
    mass[..d].copy_from_slice(&sys.mass);
    pencil_eigenvalues(l, &mass)
}

/// Finite eigenvalues of `λ diag(mass) u = L u`.
fn pencil_eigenvalues(l: Mat<f64>, mass: &[f64]) -> Result<Vec<c64>, DelayError> {
    let big = l.nrows();
    if mass.iter().all(|&m| m == 1.0) {
        return l.eigenvalues().map_err(|_| DelayError::Eigen { dim: big });
    }
    // shift-invert: K = (L − σM)^{-1} M, μ = 1/(λ − σ)
    let scale = (0..big)
        .map(|i| (0..big).map(|j| l[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
        .max(1.0);
    let mut best: Option<(f64, Mat<f64>)> = None;
    for sigma_rel in [0.3, -0.55, 1.3] {
        let sigma = sigma_rel * scale.sqrt();
        let shifted = Mat::<f64>::from_fn(big, big, |i, j| {
            l[(i, j)] - if i == j { sigma * mass[i] } else { 0.0 }
        });
        let lu = shifted.partial_piv_lu();
        let ratio = pivot_ratio_real(lu.U());
        if ratio > 1e-12 {
            let mm = Mat::<f64>::from_fn(big, big, |i, j| if i == j { mass[i] } else { 0.0 });
            let k = lu.solve(&mm);
            let mu = k
                .eigenvalues()
                .map_err(|_| DelayError::Eigen { dim: big })?;
            let mmax = mu.iter().fold(0.0_f64, |a, v| a.max(v.norm()));
            let out = mu
                .into_iter()
                .filter(|m| m.norm() > 1e-10 * mmax)
                .map(|m| c64::new(sigma, 0.0) + 1.0 / m)
                .collect();
            return Ok(out);
        }
        if best.as_ref().is_none_or(|(r, _)| ratio > *r) {
            best = Some((ratio, shifted));
        }
    }
    Err(DelayError::Singular {
        what: "the shifted discretised generator",
        pivot_ratio: best.map(|b| b.0).unwrap_or(0.0),
    })
}

/// The characteristic roots in the trusted region, refined by Newton, with the count of roots
/// in the open right half-plane and the neutral chain (see the module docs).
pub fn characteristic_roots(
    sys: &LinearDelaySystem,
    opts: &RootOptions,
) -> Result<Spectrum, DelayError> {
    if !(opts.trust > 0.0 && opts.newton_tol > 0.0 && opts.zero_tol >= 0.0) {
        return Err(DelayError::InvalidOption {
            name: "RootOptions",
            reason: "trust and newton_tol must be positive, zero_tol non-negative".into(),
        });
    }
    let tau = sys.max_delay();
    let cand = discretised_eigenvalues(sys, opts.nodes)?;
    let radius = if tau > 0.0 {
        opts.trust * opts.nodes as f64 / tau
    } else {
        f64::INFINITY
    };
    let mut roots: Vec<Root> = Vec::new();
    let mut failed = 0;
    let mut failed_max_re: Option<f64> = None;
    for &c in &cand {
        if !(c.re.is_finite() && c.im.is_finite()) || c.norm() > radius || c.re < opts.min_real {
            continue;
        }
        if c.im < 0.0 {
            continue; // conjugates are added below
        }
        match refine_root(sys, c, opts.newton_tol, opts.max_newton) {
            Ok(mut r) => {
                if r.lambda.norm() > 1.5 * radius || r.lambda.re < opts.min_real {
                    continue;
                }
                let sc = r.lambda.norm().max(1.0);
                if r.lambda.im.abs() <= 1e-9 * sc {
                    r.lambda.im = 0.0;
                }
                if r.lambda.im < 0.0 {
                    r.lambda = r.lambda.conj();
                }
                let dup = roots
                    .iter()
                    .any(|q| (q.lambda - r.lambda).norm() <= 1e-7 * sc);
                if !dup {
                    roots.push(r);
                }
            }
            Err(e) => {
                if c.re > -opts.zero_tol {
                    // a candidate in the closed right half-plane that is not a root: the count
                    // of unstable roots cannot be trusted
                    return Err(e);
                }
                failed += 1;
                failed_max_re = Some(failed_max_re.map_or(c.re, |m: f64| m.max(c.re)));
            }
        }
    }
    // add conjugates
    let conj: Vec<Root> = roots
        .iter()
        .filter(|r| r.lambda.im != 0.0)
        .map(|r| Root {
            lambda: r.lambda.conj(),
            discretised: r.discretised.conj(),
            ..*r
        })
        .collect();
    roots.extend(conj);
    roots.sort_by(|a, b| {
        b.lambda
            .re
            .total_cmp(&a.lambda.re)
            .then(b.lambda.im.total_cmp(&a.lambda.im))
    });
    let neutral = sys.neutral_chain()?;
    let crit = |r: &Root| r.lambda.re.abs() <= opts.zero_tol * r.lambda.norm().max(1.0);
    let critical_count = roots.iter().filter(|r| crit(r)).count();
    let finite = roots
        .iter()
        .filter(|r| r.lambda.re > 0.0 && !crit(r))
        .count();
    let unstable_count = match &neutral {
        Some(ch) if ch.abscissa >= 0.0 => None,
        _ => Some(finite),
    };
    Ok(Spectrum {
        roots,
        unstable_count,
        critical_count,
        neutral,
        nodes: opts.nodes,
        discretisation_dim: sys.dim * (opts.nodes + 1),
        trust_radius: radius,
        failed_refinements: failed,
        failed_max_re,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_lu_solves_and_transposes() {
        let a = vec![
            c64::new(1.0, 2.0),
            c64::new(0.5, 0.0),
            c64::new(3.0, -1.0),
            c64::new(0.0, 0.1),
            c64::new(2.0, 0.0),
            c64::new(1.0, 1.0),
            c64::new(4.0, 0.0),
            c64::new(-1.0, 0.3),
            c64::new(0.2, 0.0),
        ];
        let lu = SmallLu::factor(a.clone(), 3);
        let x = [c64::new(1.0, 0.0), c64::new(-2.0, 1.0), c64::new(0.3, 0.7)];
        let mut b = vec![c64::new(0.0, 0.0); 3];
        let mut bt = b.clone();
        for i in 0..3 {
            for j in 0..3 {
                b[i] += a[i * 3 + j] * x[j];
                bt[i] += a[j * 3 + i] * x[j];
            }
        }
        lu.solve(&mut b);
        lu.solve_transpose(&mut bt);
        for i in 0..3 {
            assert!((b[i] - x[i]).norm() < 1e-14);
            assert!((bt[i] - x[i]).norm() < 1e-14);
        }
    }

    #[test]
    fn chebyshev_differentiates_exponentials() {
        let (theta, dm) = chebyshev(24, 2.0);
        let np = 25;
        let lam = 1.3;
        for i in 0..np {
            let s: f64 = (0..np)
                .map(|j| dm[i * np + j] * (lam * theta[j]).exp())
                .sum();
            assert!((s - lam * (lam * theta[i]).exp()).abs() < 1e-11);
        }
        let w = lagrange_at(&theta, -0.7);
        let v: f64 = w.iter().zip(&theta).map(|(a, t)| a * (lam * t).exp()).sum();
        assert!((v - (-0.7 * lam).exp()).abs() < 1e-13);
    }
}
