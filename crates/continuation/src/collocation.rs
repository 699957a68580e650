//! Periodic orbits by orthogonal collocation: the boundary-value problem, its condensed Newton
//! solve, Floquet multipliers and mesh equidistribution.
//!
//! # Discretisation (Ascher–Mattheij–Russell 1995, §5.6; Doedel, *AUTO-07p manual* and *Lecture
//! notes on numerical analysis of nonlinear equations*, §4)
//!
//! A periodic orbit of `x' = f(x, α)` with period T is rescaled to `x' = T f(x, α)` on `[0, 1]`
//! with `x(0) = x(1)`. The interval is divided by the mesh `0 = t₀ < … < t_N = 1` (N = NTST) and
//! on each `[t_j, t_{j+1}]` (length `h_j`) x is a polynomial of degree m (m = NCOL), represented by
//! its values `x_{j,l}` at the equidistant nodes `t_j + (l/m) h_j`, `l = 0..m`, with Lagrange
//! basis `L_l`; `x_{j,m} = x_{j+1,0}`. The collocation equations at the m Gauss–Legendre points
//! `z_{j,k} = t_j + ζ_k h_j` are
//!
//! ```text
//! h_j⁻¹ Σ_l L_l'(ζ_k) x_{j,l} − T f(Σ_l L_l(ζ_k) x_{j,l}, α) = 0,    k = 1..m,
//! x_{N,0} − x_{0,0} = 0                                              (periodicity),
//! ∫₀¹ x(t) · x̂'(t) dt = 0                                           (integral phase condition),
//! ```
//!
//! x̂ being a reference orbit (the previous point of the branch). The integral is evaluated by the
//! m-point Gauss rule of each interval, which is exact for `x · x̂'` (degree 2m − 1). At the mesh
//! points the error is `O(h^{2m})` (superconvergence, de Boor–Swartz 1973).
//!
//! # Unknowns and scaling
//!
//! `u = (c·x_{0,0}, …, c·x_{0,m−1}, c·x_{1,0}, …, c·x_{N,0}, T, α)` with `c = 1/sqrt(N m + 1)`,
//! so that the Euclidean norm of the state part of a tangent approximates the L² norm
//! `(∫|x|² dt)^{1/2}` used by AUTO's pseudo-arclength equation, and the period and the parameter
//! keep unit weight.
//!
//! # Condensation (Doedel's "condensation of parameters")
//!
//! The bordered Newton matrix `[G_u; dense rows]` has, for each interval, an `mn × ((m+1)n + 2)`
//! block coupling `x_{j,0}`, the `(m−1)n` interior unknowns, `x_{j+1,0}`, T and α. Gaussian
//! elimination with partial pivoting inside each block eliminates the interior unknowns and
//! leaves n condensed rows `Â_j x_j + B̂_j x_{j+1} + Ĉ_j (T, α) = r̂_j`. These are then eliminated
//! one mesh point after another (pivoting over the stacked 2n rows, as AUTO's `reduce`), leaving
//! `P x_0 + Q x_N + R (T, α) = s`, which with periodicity and the two dense rows (phase condition,
//! arclength) is a `(2n + 2)`-square system solved by a checked faer LU. The dense rows are
//! reduced along with every pivot. Cost and memory are linear in NTST.
//!
//! # Floquet multipliers
//!
//! For the homogeneous linearised collocation system the reduced relation reads
//! `P δx_0 + Q δx_N = 0`, so the discrete monodromy matrix is `M = −Q⁻¹ P` (AUTO's
//! `FLOWKM`, Fairgrieve–Jepson 1991 in its simplest form). Its eigenvalues are the Floquet
//! multipliers; one of them is 1 (the trivial multiplier), and its computed distance from 1 is a
//! diagnostic of the discretisation.

use crate::error::ContinuationError;
use crate::linalg::{eigenvalues, Lu};
use crate::palc::ContinuationProblem;
use num_complex::Complex64;
use prv_model::VectorField;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// Smallest admissible pivot (relative to the largest entry of its block) in the condensation.
const BLOCK_PIVOT_MIN: f64 = 1e-14;

/// Entries of the monodromy cache (a segment of steps plus location trials).
const CACHE_SIZE: usize = 8;

/// Gauss–Legendre nodes and weights on [0, 1] (weights summing to 1).
///
/// Nodes by Newton's method on the Legendre polynomial `P_m` from Tricomi's initial guesses
/// `cos(π(k − 1/4)/(m + 1/2))`; weights `2/((1 − x²) P_m'(x)²)` mapped to [0, 1].
pub fn gauss_legendre(m: usize) -> (Vec<f64>, Vec<f64>) {
    let mut nodes = Vec::with_capacity(m);
    let mut weights = Vec::with_capacity(m);
    for k in 1..=m {
        let mut x = (std::f64::consts::PI * (k as f64 - 0.25) / (m as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            // P_m(x), P_m'(x) by the three-term recurrence
            let (mut p0, mut p1) = (1.0, x);
            for j in 2..=m {
                let p2 = ((2 * j - 1) as f64 * x * p1 - (j - 1) as f64 * p0) / j as f64;
                p0 = p1;
                p1 = p2;
            }
            let pm = if m == 0 { 1.0 } else { p1 };
            let pm1 = if m == 1 { 1.0 } else { p0 };
            dp = m as f64 * (x * pm - pm1) / (x * x - 1.0);
            let dx = pm / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        nodes.push(0.5 * (1.0 - x));
        weights.push(1.0 / ((1.0 - x * x) * dp * dp));
    }
    // ascending order
    nodes.reverse();
    weights.reverse();
    (nodes, weights)
}

/// Values and derivatives at `s` of the Lagrange basis on the m + 1 equidistant nodes `l/m`.
pub fn lagrange(m: usize, s: f64, val: &mut [f64], der: &mut [f64]) {
    let tau = |l: usize| l as f64 / m as f64;
    for l in 0..=m {
        let mut v = 1.0;
        let mut d = 0.0;
        for i in 0..=m {
            if i == l {
                continue;
            }
            let den = tau(l) - tau(i);
            // product rule: d(v·(s−τ_i)/den) = d·(s−τ_i)/den + v/den
            d = d * (s - tau(i)) / den + v / den;
            v *= (s - tau(i)) / den;
        }
        val[l] = v;
        der[l] = d;
    }
}

/// A collocation mesh: NTST intervals on [0, 1], NCOL Gauss points per interval.
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    /// Number of intervals (NTST ≥ 1).
    pub ntst: usize,
    /// Collocation points per interval (NCOL, 2 ≤ NCOL ≤ 7).
    pub ncol: usize,
    /// The ntst + 1 interval boundaries, from 0 to 1.
    pub t: Vec<f64>,
}

impl Mesh {
    /// The uniform mesh.
    pub fn uniform(ntst: usize, ncol: usize) -> Result<Self, ContinuationError> {
        let t = (0..=ntst).map(|j| j as f64 / ntst.max(1) as f64).collect();
        Mesh::new(t, ncol)
    }

    /// A mesh with the given boundaries (strictly increasing from 0 to 1).
    pub fn new(t: Vec<f64>, ncol: usize) -> Result<Self, ContinuationError> {
        let ntst = t.len().saturating_sub(1);
        if ntst < 1 || !(2..=7).contains(&ncol) {
            return Err(ContinuationError::InvalidInput(format!(
                "collocation mesh needs NTST ≥ 1 and 2 ≤ NCOL ≤ 7 (got {ntst}, {ncol})"
            )));
        }
        if t[0] != 0.0
            || t[ntst] != 1.0
            || t.windows(2)
                .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
        {
            return Err(ContinuationError::InvalidInput(
                "mesh boundaries must increase strictly from 0 to 1".into(),
            ));
        }
        Ok(Mesh { ntst, ncol, t })
    }

    /// Length of interval j.
    pub fn h(&self, j: usize) -> f64 {
        self.t[j + 1] - self.t[j]
    }

    /// Number of representation points `ntst·ncol + 1`.
    pub fn points(&self) -> usize {
        self.ntst * self.ncol + 1
    }

    /// The time of representation point `j·ncol + l`.
    pub fn time(&self, point: usize) -> f64 {
        let (j, l) = (point / self.ncol, point % self.ncol);
        if j >= self.ntst {
            1.0
        } else {
            self.t[j] + self.h(j) * l as f64 / self.ncol as f64
        }
    }
}

/// A periodic orbit in the collocation representation: values at the points `t_j + (l/m)h_j`.
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodicOrbit {
    /// The mesh.
    pub mesh: Mesh,
    /// State dimension n.
    pub dim: usize,
    /// Values, point-major: `values[(j·m + l)·n + i]`, `ntst·m + 1` points (the last equals the
    /// first for a converged orbit).
    pub values: Vec<f64>,
    /// The period T.
    pub period: f64,
}

impl PeriodicOrbit {
    /// The continuation unknowns `(c·x, T, α)` of the orbit, which must be on `mesh` with `dim`
    /// components (the layout of the cycle problems: mesh values scaled by `c`, period, parameter).
    pub(crate) fn to_unknowns(
        &self,
        mesh: &Mesh,
        dim: usize,
        c: f64,
        alpha: f64,
    ) -> Result<Vec<f64>, ContinuationError> {
        if self.mesh != *mesh || self.dim != dim {
            return Err(ContinuationError::InvalidInput(
                "orbit is not on the problem's mesh".into(),
            ));
        }
        let mut u: Vec<f64> = self.values.iter().map(|v| v * c).collect();
        u.push(self.period);
        u.push(alpha);
        Ok(u)
    }

    /// The orbit of the unknowns `u = (c·x, T, α)` on `mesh` with `dim` components.
    pub(crate) fn from_unknowns(mesh: &Mesh, dim: usize, c: f64, u: &[f64]) -> PeriodicOrbit {
        let nx = mesh.points() * dim;
        PeriodicOrbit {
            mesh: mesh.clone(),
            dim,
            values: u[..nx].iter().map(|v| v / c).collect(),
            period: u[nx],
        }
    }

    /// Samples `x(t)` (t ∈ [0, 1], one period) at the points of `mesh`.
    pub fn from_fn<F: FnMut(f64, &mut [f64])>(
        mesh: Mesh,
        dim: usize,
        period: f64,
        mut x: F,
    ) -> Self {
        let np = mesh.points();
        let mut values = vec![0.0; np * dim];
        for k in 0..np {
            x(mesh.time(k), &mut values[k * dim..(k + 1) * dim]);
        }
        PeriodicOrbit {
            mesh,
            dim,
            values,
            period,
        }
    }

    /// The state at representation point k.
    pub fn point(&self, k: usize) -> &[f64] {
        &self.values[k * self.dim..(k + 1) * self.dim]
    }

    fn interval_of(&self, t: f64) -> usize {
        let tt = &self.mesh.t;
        match tt.binary_search_by(|v| v.total_cmp(&t)) {
            Ok(j) => j.min(self.mesh.ntst - 1),
            Err(j) => j.saturating_sub(1).min(self.mesh.ntst - 1),
        }
    }

    /// Evaluates the collocation polynomial at `t` (taken modulo 1).
    pub fn eval(&self, t: f64, out: &mut [f64]) {
        let t = t.rem_euclid(1.0);
        let m = self.mesh.ncol;
        let j = self.interval_of(t);
        let s = (t - self.mesh.t[j]) / self.mesh.h(j);
        let mut val = [0.0; 8];
        let mut der = [0.0; 8];
        lagrange(m, s, &mut val, &mut der);
        let n = self.dim;
        out[..n].iter_mut().for_each(|o| *o = 0.0);
        for (l, v) in val.iter().enumerate().take(m + 1) {
            let x = self.point(j * m + l);
            for i in 0..n {
                out[i] += v * x[i];
            }
        }
    }

    /// The same orbit represented on another mesh (by evaluating the polynomials).
    pub fn remesh(&self, mesh: Mesh) -> PeriodicOrbit {
        let n = self.dim;
        let mut buf = vec![0.0; n];
        PeriodicOrbit::from_fn(mesh, n, self.period, |t, out| {
            self.eval(t, &mut buf);
            out.copy_from_slice(&buf);
        })
    }

    /// The minimum over the orbit of `g(x(t))` and where it is attained: sampled at `4m + 1`
    /// points per interval, then refined by golden-section search around the smallest sample.
    pub fn minimum<G: Fn(&[f64]) -> f64 + ?Sized>(&self, g: &G) -> (f64, f64) {
        let n = self.dim;
        let m = self.mesh.ncol;
        let mut x = vec![0.0; n];
        let per = 4 * m;
        // the basis at the sample points, shared by all intervals
        let mut basis = vec![0.0; per * (m + 1)];
        let mut der = [0.0; 8];
        for i in 0..per {
            lagrange(
                m,
                i as f64 / per as f64,
                &mut basis[i * (m + 1)..(i + 1) * (m + 1)],
                &mut der,
            );
        }
        let (mut tb, mut gb) = (0.0, f64::INFINITY);
        let mut dtb = 0.0;
        for j in 0..self.mesh.ntst {
            let h = self.mesh.h(j);
            let vals = &self.values[j * m * n..((j + 1) * m + 1) * n];
            for i in 0..per {
                x.iter_mut().for_each(|v| *v = 0.0);
                for (l, b) in basis[i * (m + 1)..(i + 1) * (m + 1)].iter().enumerate() {
                    for (xk, v) in x.iter_mut().zip(&vals[l * n..(l + 1) * n]) {
                        *xk += b * v;
                    }
                }
                let v = g(&x);
                if v < gb {
                    gb = v;
                    tb = self.mesh.t[j] + h * i as f64 / per as f64;
                    dtb = h / per as f64;
                }
            }
        }
        let mut f = |t: f64| {
            self.eval(t, &mut x);
            g(&x)
        };
        let (mut a, mut b) = (tb - dtb, tb + dtb);
        let r = 0.5 * (5f64.sqrt() - 1.0);
        let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
        let (mut fc, mut fd) = (f(c), f(d));
        for _ in 0..80 {
            if (b - a).abs() < 1e-10 {
                break;
            }
            if fc < fd {
                b = d;
                d = c;
                fd = fc;
                c = b - r * (b - a);
                fc = f(c);
            } else {
                a = c;
                c = d;
                fc = fd;
                d = a + r * (b - a);
                fd = f(d);
            }
        }
        let (t, v) = if fc < fd { (c, fc) } else { (d, fd) };
        if v < gb {
            (v, t.rem_euclid(1.0))
        } else {
            (gb, tb)
        }
    }

    /// The m-th derivative (constant on each interval) of the polynomial on interval j, with
    /// respect to t ∈ [0, 1]: `m^m Δ^m x / h_j^m` (Δ the forward difference over the nodes).
    fn mth_derivative(&self, j: usize, out: &mut [f64]) {
        let m = self.mesh.ncol;
        let n = self.dim;
        out[..n].iter_mut().for_each(|o| *o = 0.0);
        let mut binom = 1.0;
        for l in 0..=m {
            let sign = if (m - l) % 2 == 0 { 1.0 } else { -1.0 };
            let x = self.point(j * m + l);
            for i in 0..n {
                out[i] += sign * binom * x[i];
            }
            binom = binom * (m - l) as f64 / (l + 1) as f64;
        }
        let f = (m as f64 / self.mesh.h(j)).powi(m as i32);
        out[..n].iter_mut().for_each(|o| *o *= f);
    }

    /// The equidistribution density of Russell–Christiansen (1978) as used by AUTO: with `D_j`
    /// the m-th derivative on interval j, `w_j = 2 (D_j − D_{j−1})/(h_{j−1} + h_j)` approximates
    /// `x^{(m+1)}` at mesh point j (periodically), and `φ_j = (|w_j|^{1/(m+1)} +
    /// |w_{j+1}|^{1/(m+1)})/2` on interval j. The local error of the collocation solution inside
    /// interval j is proportional to `(h_j φ_j)^{m+1}` (the factor being the constant of the
    /// collocation remainder, ≲ 1e-3 for m ≥ 3); at mesh points it is `O(h^{2m})`.
    pub fn error_density(&self) -> Vec<f64> {
        let (nt, m, n) = (self.mesh.ntst, self.mesh.ncol, self.dim);
        let mut d = vec![0.0; nt * n];
        for j in 0..nt {
            self.mth_derivative(j, &mut d[j * n..(j + 1) * n]);
        }
        let w: Vec<f64> = (0..nt)
            .map(|j| {
                let jm = (j + nt - 1) % nt;
                let hh = self.mesh.h(j) + self.mesh.h(jm);
                let s: f64 = (0..n)
                    .map(|i| (2.0 * (d[j * n + i] - d[jm * n + i]) / hh).powi(2))
                    .sum();
                s.sqrt().powf(1.0 / (m as f64 + 1.0))
            })
            .collect();
        (0..nt).map(|j| 0.5 * (w[j] + w[(j + 1) % nt])).collect()
    }

    /// How far the mesh is from equidistribution: `max_j (h_j φ_j) / mean_j (h_j φ_j) − 1`.
    pub fn equidistribution_defect(&self) -> f64 {
        let e: Vec<f64> = self
            .error_density()
            .iter()
            .enumerate()
            .map(|(j, p)| self.mesh.h(j) * p)
            .collect();
        let mean = e.iter().sum::<f64>() / e.len() as f64;
        if mean > 0.0 {
            e.iter().fold(0.0_f64, |a, b| a.max(*b)) / mean - 1.0
        } else {
            0.0
        }
    }

    /// The mesh error indicator `max_j (h_j φ_j)^{m+1}` (see [`PeriodicOrbit::error_density`]):
    /// proportional to the largest local error between mesh points, with t ∈ [0, 1] (so it
    /// scales with T^{m+1} in physical time).
    pub fn mesh_error(&self) -> f64 {
        let m = self.mesh.ncol as i32;
        self.error_density()
            .iter()
            .enumerate()
            .map(|(j, p)| (self.mesh.h(j) * p).powi(m + 1))
            .fold(0.0, f64::max)
    }

    /// A new mesh of `ntst` intervals equidistributing `∫ φ dt` (AUTO's `ADAPT`): the boundaries
    /// are placed where the cumulative integral of the piecewise-constant density reaches
    /// `k/ntst` of its total. A floor of 1e-3 of the mean density keeps intervals bounded where
    /// the orbit is (nearly) polynomial.
    pub fn equidistributed_mesh(&self, ntst: usize) -> Result<Mesh, ContinuationError> {
        let phi = self.error_density();
        let nt = self.mesh.ntst;
        let mean = phi
            .iter()
            .enumerate()
            .map(|(j, p)| p * self.mesh.h(j))
            .sum::<f64>();
        if !mean.is_finite() {
            return Err(ContinuationError::NonFinite {
                quantity: "mesh density",
                at: phi,
            });
        }
        let floor = 1e-3 * mean.max(f64::MIN_POSITIVE);
        let dens: Vec<f64> = phi.iter().map(|p| p + floor).collect();
        let mut cum = vec![0.0; nt + 1];
        for j in 0..nt {
            cum[j + 1] = cum[j] + dens[j] * self.mesh.h(j);
        }
        let total = cum[nt];
        let mut t = vec![0.0; ntst + 1];
        let mut j = 0;
        for (k, tk) in t.iter_mut().enumerate().take(ntst).skip(1) {
            let target = total * k as f64 / ntst as f64;
            while j + 1 < nt && cum[j + 1] < target {
                j += 1;
            }
            *tk = self.mesh.t[j] + (target - cum[j]) / dens[j];
        }
        t[ntst] = 1.0;
        Mesh::new(t, self.mesh.ncol)
    }
}

/// One eliminated block of the condensation: a dense `rows × (cols + 1)` array (last column is the
/// right-hand side) whose first `k` columns have been eliminated; `glob` maps columns to unknowns.
#[derive(Debug, Clone)]
struct Block {
    rows: usize,
    k: usize,
    glob: Vec<usize>,
    a: Vec<f64>,
}

impl Block {
    fn width(&self) -> usize {
        self.glob.len() + 1
    }

    /// Gaussian elimination with partial pivoting of the first k columns; every pivot is also
    /// applied to the dense rows (full-length rows indexed by unknown) and their right-hand sides.
    fn eliminate(
        &mut self,
        dense: &mut [Vec<f64>],
        drhs: &mut [f64],
        what: &'static str,
    ) -> Result<(), ContinuationError> {
        let w = self.width();
        let nc = self.glob.len();
        // largest pivot so far: a pivot below BLOCK_PIVOT_MIN times it is singular (the pivot
        // ratio test of `linalg::Lu`)
        let mut scale = 0.0_f64;
        for c in 0..self.k {
            let (mut piv, mut best) = (c, 0.0);
            for r in c..self.rows {
                let v = self.a[r * w + c].abs();
                if v > best {
                    best = v;
                    piv = r;
                }
            }
            if !best.is_finite() {
                return Err(ContinuationError::NonFinite {
                    quantity: "collocation Jacobian",
                    at: Vec::new(),
                });
            }
            scale = scale.max(best);
            if best.partial_cmp(&(BLOCK_PIVOT_MIN * scale)) != Some(std::cmp::Ordering::Greater) {
                return Err(ContinuationError::SingularMatrix {
                    what,
                    size: self.rows,
                    pivot_ratio: if scale > 0.0 { best / scale } else { 0.0 },
                });
            }
            if piv != c {
                for cc in 0..w {
                    self.a.swap(c * w + cc, piv * w + cc);
                }
            }
            let (top, rest) = self.a.split_at_mut((c + 1) * w);
            let prow = &top[c * w + c..(c + 1) * w];
            let pc = prow[0];
            for row in rest.chunks_exact_mut(w) {
                let f = row[c] / pc;
                if f != 0.0 {
                    for (x, p) in row[c..].iter_mut().zip(prow) {
                        *x -= f * p;
                    }
                }
            }
            let gl = &self.glob[c..];
            for (d, dr) in dense.iter_mut().zip(drhs.iter_mut()) {
                let f = d[gl[0]] / pc;
                if f != 0.0 {
                    for (&g, p) in gl.iter().zip(prow) {
                        d[g] -= f * p;
                    }
                    *dr -= f * prow[nc - c];
                }
            }
        }
        Ok(())
    }

    /// Back-substitution for the eliminated unknowns, given the others in `sol`.
    fn back_substitute(&self, sol: &mut [f64]) {
        let w = self.width();
        let nc = self.glob.len();
        for i in (0..self.k).rev() {
            let mut s = self.a[i * w + nc];
            for cc in i + 1..nc {
                s -= self.a[i * w + cc] * sol[self.glob[cc]];
            }
            sol[self.glob[i]] = s / self.a[i * w + i];
        }
    }

    /// The remaining (non-pivot) rows from column `from` on, including the right-hand side.
    fn remaining(&self, from: usize) -> Vec<f64> {
        let w = self.width();
        let mut out = Vec::with_capacity((self.rows - self.k) * (w - from));
        for r in self.k..self.rows {
            out.extend_from_slice(&self.a[r * w + from..(r + 1) * w]);
        }
        out
    }
}

/// The result of a condensation: the eliminated blocks and the final relation
/// `P x_0 + Q x_N + R (T, α) = s` (n rows, columns `[P | Q | R | s]`).
struct Condensed {
    intervals: Vec<Block>,
    chain: Vec<Block>,
    relation: Vec<f64>,
}

/// The periodic boundary-value problem of a [`VectorField`] in one free parameter, as a
/// [`ContinuationProblem`] with a condensed bordered solve.
///
/// Test functions (Kuznetsov, *Elements*, §10.3.2; Doedel's AUTO notes):
/// * `LPC`: the α-component of the unit tangent (a fold of cycles);
/// * `PD`: `Re Π (μ_i + 1)` over the non-trivial multipliers (a multiplier through −1);
/// * `NS`: `Re Π_{i<j} (μ_i μ_j − 1)` over the non-trivial multipliers (a complex pair through
///   the unit circle; zeros that are real pairs `μ, 1/μ` — neutral saddle cycles — are rejected);
/// * `GR` (if a function g is given): `min_t g(x(t))`, zero where the orbit grazes `g = 0`.
pub struct CycleProblem<'a, M: ?Sized> {
    model: &'a M,
    params: Vec<f64>,
    index: usize,
    n: usize,
    mesh: Mesh,
    /// L_l(ζ_k) at `k·(m+1) + l`.
    lag: Vec<f64>,
    /// L_l'(ζ_k) at `k·(m+1) + l`.
    dlag: Vec<f64>,
    weights: Vec<f64>,
    scale: f64,
    /// x̂'(z_{j,k}) of the reference orbit at `(j·m + k)·n + i`.
    phase_ref: Vec<f64>,
    grazing: Option<GrazingFn<'a>>,
    /// The last few monodromy factors `[P | Q]` (n × 2n) and multipliers, keyed by the point u:
    /// the tangent solve at an accepted point, its test functions and its report share one
    /// condensation.
    cache: Mutex<Vec<MonodromyCache>>,
    condensations: AtomicUsize,
}

#[derive(Debug, Clone)]
struct MonodromyCache {
    u: Vec<f64>,
    pq: Vec<f64>,
    multipliers: Option<(Vec<Complex64>, usize)>,
}

/// A grazing function `g(x)`: the orbit grazes where `min_t g(x(t)) = 0`.
pub type GrazingFn<'a> = &'a (dyn Fn(&[f64]) -> f64 + Sync);

impl<'a, M: VectorField + ?Sized> CycleProblem<'a, M> {
    /// The problem on the mesh of `reference` (which also serves as the phase reference) with the
    /// parameters `params` and free parameter `index`.
    pub fn new(
        model: &'a M,
        params: &[f64],
        index: usize,
        reference: &PeriodicOrbit,
        grazing: Option<GrazingFn<'a>>,
    ) -> Result<Self, ContinuationError> {
        model.check_parameters(params)?;
        let n = model.dim();
        if index >= params.len() || reference.dim != n {
            return Err(ContinuationError::InvalidInput(format!(
                "parameter index {index} of {} or orbit dimension {} ≠ {n}",
                params.len(),
                reference.dim
            )));
        }
        let mesh = reference.mesh.clone();
        let m = mesh.ncol;
        let (nodes, weights) = gauss_legendre(m);
        let mut lag = vec![0.0; m * (m + 1)];
        let mut dlag = vec![0.0; m * (m + 1)];
        for k in 0..m {
            lagrange(
                m,
                nodes[k],
                &mut lag[k * (m + 1)..(k + 1) * (m + 1)],
                &mut dlag[k * (m + 1)..(k + 1) * (m + 1)],
            );
        }
        let scale = 1.0 / ((mesh.points()) as f64).sqrt();
        let mut pr = CycleProblem {
            model,
            params: params.to_vec(),
            index,
            n,
            mesh,
            lag,
            dlag,
            weights,
            scale,
            phase_ref: Vec::new(),
            grazing,
            cache: Mutex::new(Vec::new()),
            condensations: AtomicUsize::new(0),
        };
        pr.phase_ref = pr.derivative_at_gauss(&reference.values);
        Ok(pr)
    }

    /// The mesh.
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    /// Number of condensations (Jacobian assemblies with block elimination) so far.
    pub fn condensations(&self) -> usize {
        self.condensations.load(Ordering::Relaxed)
    }

    /// The free parameter's index.
    pub fn index(&self) -> usize {
        self.index
    }

    /// Index of T in u.
    pub fn period_component(&self) -> usize {
        self.mesh.points() * self.n
    }

    /// Number of unknowns.
    pub fn unknowns(&self) -> usize {
        self.mesh.points() * self.n + 2
    }

    /// The unknown vector of an orbit (on this problem's mesh) at parameter α.
    pub fn pack(&self, orbit: &PeriodicOrbit, alpha: f64) -> Result<Vec<f64>, ContinuationError> {
        orbit.to_unknowns(&self.mesh, self.n, self.scale, alpha)
    }

    /// The orbit of the unknowns u.
    pub fn unpack(&self, u: &[f64]) -> PeriodicOrbit {
        PeriodicOrbit::from_unknowns(&self.mesh, self.n, self.scale, u)
    }

    /// The state scale c of the unknowns.
    pub fn state_scale(&self) -> f64 {
        self.scale
    }

    /// The full parameter vector at u.
    pub fn params_at(&self, u: &[f64]) -> Vec<f64> {
        let mut p = self.params.clone();
        p[self.index] = u[self.period_component() + 1];
        p
    }

    /// x'(z_{j,k}) for unscaled values.
    fn derivative_at_gauss(&self, values: &[f64]) -> Vec<f64> {
        let (nt, m, n) = (self.mesh.ntst, self.mesh.ncol, self.n);
        let mut out = vec![0.0; nt * m * n];
        for j in 0..nt {
            let h = self.mesh.h(j);
            for k in 0..m {
                for l in 0..=m {
                    let d = self.dlag[k * (m + 1) + l] / h;
                    for i in 0..n {
                        out[(j * m + k) * n + i] += d * values[(j * m + l) * n + i];
                    }
                }
            }
        }
        out
    }

    /// x(z_{j,k}) (unscaled) from u.
    fn state_at_gauss(&self, u: &[f64], j: usize, k: usize, out: &mut [f64]) {
        let (m, n) = (self.mesh.ncol, self.n);
        out[..n].iter_mut().for_each(|o| *o = 0.0);
        for l in 0..=m {
            let c = self.lag[k * (m + 1) + l] / self.scale;
            for i in 0..n {
                out[i] += c * u[(j * m + l) * n + i];
            }
        }
    }

    /// The derivative of the phase condition with respect to u (length m + 1... the unknowns).
    fn phase_row(&self) -> Vec<f64> {
        let (nt, m, n) = (self.mesh.ntst, self.mesh.ncol, self.n);
        let mut row = vec![0.0; self.unknowns()];
        for j in 0..nt {
            let h = self.mesh.h(j);
            for k in 0..m {
                let wk = h * self.weights[k];
                for l in 0..=m {
                    let c = wk * self.lag[k * (m + 1) + l] / self.scale;
                    for i in 0..n {
                        row[(j * m + l) * n + i] += c * self.phase_ref[(j * m + k) * n + i];
                    }
                }
            }
        }
        row
    }

    /// Builds the interval blocks of the Jacobian with right-hand side `rhs` (the collocation
    /// rows of the bordered system) and condenses them and the chain, reducing `dense`.
    fn condense(
        &self,
        u: &[f64],
        rhs: &[f64],
        dense: &mut [Vec<f64>],
        drhs: &mut [f64],
    ) -> Result<Condensed, ContinuationError> {
        self.condensations.fetch_add(1, Ordering::Relaxed);
        let (nt, m, n) = (self.mesh.ntst, self.mesh.ncol, self.n);
        let nx = self.period_component();
        let (it, ip) = (nx, nx + 1);
        let np = self.params.len();
        let p = self.params_at(u);
        let period = u[it];
        let ki = (m - 1) * n;
        let ncols = (m + 1) * n + 2;
        let w = ncols + 1;
        let mut x = vec![0.0; n];
        let mut f = vec![0.0; n];
        let mut a = vec![0.0; n * n];
        let mut fp = vec![0.0; n * np];
        let mut intervals = Vec::with_capacity(nt);
        let mut condensed: Vec<Vec<f64>> = Vec::with_capacity(nt);
        for j in 0..nt {
            let h = self.mesh.h(j);
            // columns: interior points 1..m−1, then x_{j,0}, x_{j+1,0}, T, α
            let mut glob = Vec::with_capacity(ncols);
            for l in 1..m {
                glob.extend((0..n).map(|i| (j * m + l) * n + i));
            }
            glob.extend((0..n).map(|i| j * m * n + i));
            glob.extend((0..n).map(|i| (j + 1) * m * n + i));
            glob.push(it);
            glob.push(ip);
            let col_of = |l: usize, i: usize| -> usize {
                if l == 0 {
                    ki + i
                } else if l == m {
                    ki + n + i
                } else {
                    (l - 1) * n + i
                }
            };
            let mut blk = vec![0.0; m * n * w];
            for k in 0..m {
                self.state_at_gauss(u, j, k, &mut x);
                self.model.rhs(&x, &p, &mut f);
                self.model.jacobian(&x, &p, &mut a);
                self.model.param_jacobian(&x, &p, &mut fp);
                for i in 0..n {
                    let r = k * n + i;
                    let row = &mut blk[r * w..(r + 1) * w];
                    for l in 0..=m {
                        let dl = self.dlag[k * (m + 1) + l] / (h * self.scale);
                        let ll = period * self.lag[k * (m + 1) + l] / self.scale;
                        row[col_of(l, i)] += dl;
                        for i2 in 0..n {
                            row[col_of(l, i2)] -= ll * a[i * n + i2];
                        }
                    }
                    row[ncols - 2] = -f[i];
                    row[ncols - 1] = -period * fp[i * np + self.index];
                    row[ncols] = rhs[(j * m + k) * n + i];
                }
            }
            let mut b = Block {
                rows: m * n,
                k: ki,
                glob,
                a: blk,
            };
            b.eliminate(dense, drhs, "collocation block")?;
            condensed.push(b.remaining(ki));
            intervals.push(b);
        }
        // chain: relation [x_0 | x_j | T α | rhs], n rows of width 2n + 3
        let cw = 2 * n + 3;
        let mut relation = condensed[0].clone();
        let mut chain = Vec::with_capacity(nt.saturating_sub(1));
        for (j, cj) in condensed.iter().enumerate().skip(1) {
            let mut glob = Vec::with_capacity(3 * n + 2);
            glob.extend((0..n).map(|i| j * m * n + i));
            glob.extend(0..n);
            glob.extend((0..n).map(|i| (j + 1) * m * n + i));
            glob.push(it);
            glob.push(ip);
            let bw = 3 * n + 3;
            let mut blk = vec![0.0; 2 * n * bw];
            for r in 0..n {
                let rel = &relation[r * cw..(r + 1) * cw];
                let row = &mut blk[r * bw..(r + 1) * bw];
                row[..n].copy_from_slice(&rel[n..2 * n]);
                row[n..2 * n].copy_from_slice(&rel[..n]);
                row[3 * n..].copy_from_slice(&rel[2 * n..]);
                let c = &cj[r * cw..(r + 1) * cw];
                let row = &mut blk[(n + r) * bw..(n + r + 1) * bw];
                row[..n].copy_from_slice(&c[..n]);
                row[2 * n..3 * n].copy_from_slice(&c[n..2 * n]);
                row[3 * n..].copy_from_slice(&c[2 * n..]);
            }
            let mut b = Block {
                rows: 2 * n,
                k: n,
                glob,
                a: blk,
            };
            b.eliminate(dense, drhs, "condensed collocation chain")?;
            relation = b.remaining(n);
            chain.push(b);
        }
        Ok(Condensed {
            intervals,
            chain,
            relation,
        })
    }

    /// Solves the bordered Newton system `[G_u(u); phase row; borderᵀ] x = rhs` by condensation.
    fn condensed_solve(
        &self,
        u: &[f64],
        border: &[f64],
        rhs: &[f64],
    ) -> Result<Vec<f64>, ContinuationError> {
        let n = self.n;
        let nx = self.period_component();
        let nu = nx + 2;
        if border.len() != nu || rhs.len() != nu {
            return Err(ContinuationError::InvalidInput(format!(
                "bordered system of size {nu}: border {}, rhs {}",
                border.len(),
                rhs.len()
            )));
        }
        let mut dense = vec![self.phase_row(), border.to_vec()];
        let mut drhs = vec![rhs[nx], rhs[nx + 1]];
        let c = self.condense(u, rhs, &mut dense, &mut drhs)?;
        self.store(u, &c);
        // final (2n + 2) system in [x_0, x_N, T, α]
        let nf = 2 * n + 2;
        let xn = nx - n;
        let glob: Vec<usize> = (0..n).chain(xn..nx).chain([nx, nx + 1]).collect();
        let mut a = vec![0.0; nf * nf];
        let mut b = vec![0.0; nf];
        let cw = 2 * n + 3;
        for r in 0..n {
            a[r * nf..(r + 1) * nf].copy_from_slice(&c.relation[r * cw..r * cw + nf]);
            b[r] = c.relation[r * cw + nf];
            let pr = n + r;
            a[pr * nf + r] = -1.0 / self.scale;
            a[pr * nf + n + r] = 1.0 / self.scale;
            b[pr] = rhs[xn + r];
        }
        for (q, (d, dr)) in dense.iter().zip(&drhs).enumerate() {
            let row = 2 * n + q;
            for (cc, &g) in glob.iter().enumerate() {
                a[row * nf + cc] = d[g];
            }
            b[row] = *dr;
        }
        let y = Lu::new(&a, nf, "reduced collocation system")?.solve(&b);
        let mut sol = vec![0.0; nu];
        for (cc, &g) in glob.iter().enumerate() {
            sol[g] = y[cc];
        }
        for blk in c.chain.iter().rev() {
            blk.back_substitute(&mut sol);
        }
        for blk in &c.intervals {
            blk.back_substitute(&mut sol);
        }
        if sol.iter().any(|v| !v.is_finite()) {
            return Err(ContinuationError::NonFinite {
                quantity: "Newton step",
                at: u.iter().take(8).copied().collect(),
            });
        }
        Ok(sol)
    }

    fn store(&self, u: &[f64], c: &Condensed) {
        let n = self.n;
        let cw = 2 * n + 3;
        let pq: Vec<f64> = (0..n)
            .flat_map(|r| c.relation[r * cw..r * cw + 2 * n].iter().copied())
            .collect();
        if let Ok(mut g) = self.cache.lock() {
            if g.len() >= CACHE_SIZE {
                g.remove(0);
            }
            g.push(MonodromyCache {
                u: u.to_vec(),
                pq,
                multipliers: None,
            });
        }
    }

    fn cached(&self, u: &[f64]) -> Option<MonodromyCache> {
        let g = self.cache.lock().ok()?;
        g.iter().rev().find(|c| c.u == u).cloned()
    }

    /// The discrete monodromy matrix `M = −Q⁻¹P` (n × n, row-major) at u.
    pub fn monodromy(&self, u: &[f64]) -> Result<Vec<f64>, ContinuationError> {
        let n = self.n;
        let pq = match self.cached(u) {
            Some(c) => c.pq,
            None => {
                let rhs = vec![0.0; self.unknowns()];
                let c = self.condense(u, &rhs, &mut [], &mut [])?;
                self.store(u, &c);
                self.cached(u).map(|c| c.pq).unwrap_or_default()
            }
        };
        if pq.len() != 2 * n * n {
            return Err(ContinuationError::InvalidInput("monodromy cache".into()));
        }
        let q: Vec<f64> = (0..n)
            .flat_map(|r| pq[r * 2 * n + n..(r + 1) * 2 * n].iter().copied())
            .collect();
        let lu = Lu::new(&q, n, "monodromy factor Q")?;
        let mut m = vec![0.0; n * n];
        for col in 0..n {
            let pc: Vec<f64> = (0..n).map(|r| -pq[r * 2 * n + col]).collect();
            let x = lu.solve(&pc);
            for r in 0..n {
                m[r * n + col] = x[r];
            }
        }
        Ok(m)
    }

    /// The Floquet multipliers at u, sorted by decreasing modulus, with the index of the trivial
    /// one (the closest to 1).
    pub fn multipliers(&self, u: &[f64]) -> Result<(Vec<Complex64>, usize), ContinuationError> {
        if let Some(mu) = self.cached(u).and_then(|c| c.multipliers) {
            return Ok(mu);
        }
        let m = self.monodromy(u)?;
        let mut ev = eigenvalues(&m, self.n)?;
        ev.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
        let trivial = ev
            .iter()
            .enumerate()
            .min_by(|a, b| (a.1 - 1.0).norm().total_cmp(&(b.1 - 1.0).norm()))
            .map_or(0, |(i, _)| i);
        if let Ok(mut g) = self.cache.lock() {
            if let Some(c) = g.iter_mut().rev().find(|c| c.u == u) {
                c.multipliers = Some((ev.clone(), trivial));
            }
        }
        Ok((ev, trivial))
    }
}

/// The non-trivial multipliers.
pub(crate) fn nontrivial(ev: &[Complex64], trivial: usize) -> Vec<Complex64> {
    ev.iter()
        .enumerate()
        .filter(|(i, _)| *i != trivial)
        .map(|(_, z)| *z)
        .collect()
}

/// The period-doubling test function of the non-trivial multipliers, `Re ∏ (μᵢ + 1)` (zero
/// where a multiplier passes through −1).
pub(crate) fn period_doubling_test(nz: &[Complex64]) -> f64 {
    nz.iter()
        .fold(Complex64::new(1.0, 0.0), |acc, z| acc * (z + 1.0))
        .re
}

/// The Neimark–Sacker test function, `Re ∏_{i<j} (μᵢ μⱼ − 1)` (zero where a pair's product
/// is 1, i.e. a complex pair on the unit circle — or a neutral saddle, see
/// [`has_unit_circle_pair`]).
pub(crate) fn neimark_sacker_test(nz: &[Complex64]) -> f64 {
    let mut ns = Complex64::new(1.0, 0.0);
    for i in 0..nz.len() {
        for j in i + 1..nz.len() {
            ns *= nz[i] * nz[j] - 1.0;
        }
    }
    ns.re
}

/// Whether a zero of [`neimark_sacker_test`] is a Neimark–Sacker point: a complex pair of
/// non-trivial multipliers on the unit circle (not a real neutral saddle μ₁μ₂ = 1).
pub(crate) fn has_unit_circle_pair(nz: &[Complex64]) -> bool {
    nz.iter()
        .any(|z| z.im.abs() > 1e-8 && (z.norm() - 1.0).abs() < 1e-4)
}

/// A collocation discretisation of periodic orbits with the period and one parameter free
/// ([`CycleProblem`], [`crate::DelayCycleProblem`]): what the shared cycle test functions and the
/// segmented branch driver of [`crate::periodic`] need of it.
pub(crate) trait CycleCollocation: ContinuationProblem + Sized {
    /// The same problem (system, parameters, free parameter, grazing function, nodes) on the mesh
    /// of `reference`, which becomes the phase reference.
    fn with_reference(&self, reference: &PeriodicOrbit) -> Result<Self, ContinuationError>;

    /// The unknowns of an orbit on this problem's mesh at parameter α.
    fn pack_orbit(&self, orbit: &PeriodicOrbit, alpha: f64) -> Result<Vec<f64>, ContinuationError>;

    /// The orbit of the unknowns u.
    fn unpack_orbit(&self, u: &[f64]) -> PeriodicOrbit;

    /// The mesh.
    fn orbit_mesh(&self) -> &Mesh;

    /// Index of T in u (α follows it).
    fn period_index(&self) -> usize;

    /// The Floquet multipliers at u by decreasing modulus and the index of the trivial one.
    fn floquet(&self, u: &[f64]) -> Result<(Vec<Complex64>, usize), ContinuationError>;

    /// The grazing function, if any.
    fn grazing_fn(&self) -> Option<GrazingFn<'_>>;

    /// The dominant linear-algebra work so far (condensations, sparse factorisations).
    fn work(&self) -> usize;
}

/// The names of the cycle test functions: `LPC`, `PD`, `NS`, and `GR` with a grazing function.
pub(crate) fn cycle_test_names<P: CycleCollocation>(pr: &P) -> Vec<&'static str> {
    let mut v = vec!["LPC", "PD", "NS"];
    if pr.grazing_fn().is_some() {
        v.push("GR");
    }
    v
}

/// The cycle test functions at u with unit tangent t (see [`CycleProblem`]): the α-component
/// of t, [`period_doubling_test`] and [`neimark_sacker_test`] of the non-trivial multipliers and
/// `min_t g(x(t))` with a grazing function g.
pub(crate) fn cycle_test_functions<P: CycleCollocation>(
    pr: &P,
    u: &[f64],
    t: &[f64],
    out: &mut [f64],
) -> Result<(), ContinuationError> {
    out[0] = t[pr.period_index() + 1];
    let (ev, tr) = pr.floquet(u)?;
    let nz = nontrivial(&ev, tr);
    out[1] = period_doubling_test(&nz);
    out[2] = neimark_sacker_test(&nz);
    if let Some(g) = pr.grazing_fn() {
        out[3] = pr.unpack_orbit(u).minimum(g).0;
    }
    if out.iter().any(|v| !v.is_finite()) {
        return Err(ContinuationError::NonFinite {
            quantity: "cycle test function",
            at: out.to_vec(),
        });
    }
    Ok(())
}

/// Whether a located zero of cycle test function k at u is genuine: a zero of `NS` needs a
/// complex pair of non-trivial multipliers on the unit circle ([`has_unit_circle_pair`]).
pub(crate) fn cycle_accept_zero<P: CycleCollocation>(pr: &P, k: usize, u: &[f64]) -> bool {
    if k != 2 {
        return true;
    }
    match pr.floquet(u) {
        Ok((ev, tr)) => has_unit_circle_pair(&nontrivial(&ev, tr)),
        Err(_) => false,
    }
}

/// The [`ContinuationProblem`] methods shared by the cycle problems ([`CycleProblem`],
/// [`crate::DelayCycleProblem`]), for their `impl ContinuationProblem` blocks: `equations`
/// (collocation, periodicity and phase rows), the free components `(α, T)`, the cycle test
/// functions ([`cycle_test_names`], [`cycle_test_functions`], [`cycle_accept_zero`]) and the
/// bordered solve by the problem's structured solver `$solve(v, border, rhs)`.
macro_rules! cycle_problem_methods {
    ($solve:ident) => {
        fn equations(&self) -> usize {
            self.period_component() + 1
        }

        fn parameter_components(&self) -> Vec<usize> {
            let nx = self.period_component();
            vec![nx + 1, nx]
        }

        fn test_names(&self) -> Vec<&'static str> {
            $crate::collocation::cycle_test_names(self)
        }

        fn test_functions(
            &self,
            u: &[f64],
            t: &[f64],
            out: &mut [f64],
        ) -> Result<(), $crate::error::ContinuationError> {
            $crate::collocation::cycle_test_functions(self, u, t, out)
        }

        fn accept_zero(&self, k: usize, u: &[f64], _t: &[f64]) -> bool {
            $crate::collocation::cycle_accept_zero(self, k, u)
        }

        fn solve_bordered(
            &self,
            v: &[f64],
            border: &[f64],
            rhs: &[f64],
        ) -> Option<Result<Vec<f64>, $crate::error::ContinuationError>> {
            Some(self.$solve(v, border, rhs))
        }
    };
}
pub(crate) use cycle_problem_methods;

/// The [`CycleCollocation`] methods that a cycle problem has as inherent methods (`pack`,
/// `unpack`, `mesh`, `period_component`, `multipliers`) and a field (`grazing`), for its
/// `impl CycleCollocation` block; `$work` names its work counter (`condensations`,
/// `factorisations`).
macro_rules! cycle_collocation_accessors {
    ($work:ident) => {
        fn pack_orbit(
            &self,
            orbit: &$crate::collocation::PeriodicOrbit,
            alpha: f64,
        ) -> Result<Vec<f64>, $crate::error::ContinuationError> {
            self.pack(orbit, alpha)
        }

        fn unpack_orbit(&self, u: &[f64]) -> $crate::collocation::PeriodicOrbit {
            self.unpack(u)
        }

        fn orbit_mesh(&self) -> &$crate::collocation::Mesh {
            self.mesh()
        }

        fn period_index(&self) -> usize {
            self.period_component()
        }

        fn floquet(
            &self,
            u: &[f64],
        ) -> Result<(Vec<::num_complex::Complex64>, usize), $crate::error::ContinuationError> {
            self.multipliers(u)
        }

        fn grazing_fn(&self) -> Option<$crate::collocation::GrazingFn<'_>> {
            self.grazing
        }

        fn work(&self) -> usize {
            self.$work()
        }
    };
}
pub(crate) use cycle_collocation_accessors;

impl<M: VectorField + ?Sized> ContinuationProblem for CycleProblem<'_, M> {
    cycle_problem_methods!(condensed_solve);

    fn residual(&self, u: &[f64], out: &mut [f64]) -> Result<(), ContinuationError> {
        let (nt, m, n) = (self.mesh.ntst, self.mesh.ncol, self.n);
        let nx = self.period_component();
        let p = self.params_at(u);
        let period = u[nx];
        let mut x = vec![0.0; n];
        let mut f = vec![0.0; n];
        let mut phase = 0.0;
        for j in 0..nt {
            let h = self.mesh.h(j);
            for k in 0..m {
                self.state_at_gauss(u, j, k, &mut x);
                self.model.rhs(&x, &p, &mut f);
                let r = (j * m + k) * n;
                for i in 0..n {
                    let mut d = 0.0;
                    for l in 0..=m {
                        d += self.dlag[k * (m + 1) + l] * u[(j * m + l) * n + i];
                    }
                    out[r + i] = d / (h * self.scale) - period * f[i];
                    phase += h * self.weights[k] * x[i] * self.phase_ref[r + i];
                }
            }
        }
        let xn = nx - n;
        for i in 0..n {
            out[xn + i] = (u[xn + i] - u[i]) / self.scale;
        }
        out[nx] = phase;
        Ok(())
    }

    fn jacobian(&self, u: &[f64], out: &mut [f64]) -> Result<(), ContinuationError> {
        // dense assembly (for small problems and tests; the driver uses `solve_bordered`)
        let (nt, m, n) = (self.mesh.ntst, self.mesh.ncol, self.n);
        let nx = self.period_component();
        let nu = nx + 2;
        let np = self.params.len();
        let p = self.params_at(u);
        let period = u[nx];
        out.iter_mut().for_each(|o| *o = 0.0);
        let mut x = vec![0.0; n];
        let mut f = vec![0.0; n];
        let mut a = vec![0.0; n * n];
        let mut fp = vec![0.0; n * np];
        for j in 0..nt {
            let h = self.mesh.h(j);
            for k in 0..m {
                self.state_at_gauss(u, j, k, &mut x);
                self.model.rhs(&x, &p, &mut f);
                self.model.jacobian(&x, &p, &mut a);
                self.model.param_jacobian(&x, &p, &mut fp);
                for i in 0..n {
                    let r = (j * m + k) * n + i;
                    for l in 0..=m {
                        let dl = self.dlag[k * (m + 1) + l] / (h * self.scale);
                        let ll = period * self.lag[k * (m + 1) + l] / self.scale;
                        out[r * nu + (j * m + l) * n + i] += dl;
                        for i2 in 0..n {
                            out[r * nu + (j * m + l) * n + i2] -= ll * a[i * n + i2];
                        }
                    }
                    out[r * nu + nx] = -f[i];
                    out[r * nu + nx + 1] = -period * fp[i * np + self.index];
                }
            }
        }
        let xn = nx - n;
        for i in 0..n {
            out[(xn + i) * nu + xn + i] = 1.0 / self.scale;
            out[(xn + i) * nu + i] = -1.0 / self.scale;
        }
        out[nx * nu..(nx + 1) * nu].copy_from_slice(&self.phase_row());
        Ok(())
    }
}

impl<M: VectorField + ?Sized> CycleCollocation for CycleProblem<'_, M> {
    fn with_reference(&self, reference: &PeriodicOrbit) -> Result<Self, ContinuationError> {
        CycleProblem::new(
            self.model,
            &self.params,
            self.index,
            reference,
            self.grazing,
        )
    }

    cycle_collocation_accessors!(condensations);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_integrates_degree_2m_minus_1() {
        for m in 1..=7 {
            let (x, w) = gauss_legendre(m);
            for d in 0..2 * m {
                let q: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(d as i32)).sum();
                assert!(
                    (q - 1.0 / (d as f64 + 1.0)).abs() < 1e-14,
                    "m = {m}, d = {d}"
                );
            }
            let d = 2 * m;
            let q: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(d as i32)).sum();
            // the Gauss error (m!)⁴/((2m+1)((2m)!)²) is 5.6e-9 at m = 7
            let e = (1..=m).map(|k| k as f64).product::<f64>().powi(4)
                / ((2 * m + 1) as f64 * (1..=2 * m).map(|k| k as f64).product::<f64>().powi(2));
            assert!(
                ((1.0 / (d as f64 + 1.0) - q) / e - 1.0).abs() < 1e-4,
                "m = {m}: error {} vs {e}",
                1.0 / (d as f64 + 1.0) - q
            );
        }
    }

    #[test]
    fn lagrange_basis_is_cardinal_and_differentiates_polynomials() {
        let m = 5;
        let (mut v, mut d) = (vec![0.0; m + 1], vec![0.0; m + 1]);
        for l in 0..=m {
            lagrange(m, l as f64 / m as f64, &mut v, &mut d);
            for (i, vi) in v.iter().enumerate() {
                assert!((vi - if i == l { 1.0 } else { 0.0 }).abs() < 1e-13);
            }
        }
        // p(s) = s^5 − 2 s²: derivative at s = 0.3
        let s = 0.3;
        lagrange(m, s, &mut v, &mut d);
        let p = |s: f64| s.powi(5) - 2.0 * s * s;
        let dp: f64 = (0..=m).map(|l| d[l] * p(l as f64 / m as f64)).sum();
        assert!((dp - (5.0 * s.powi(4) - 4.0 * s)).abs() < 1e-12);
    }
}
