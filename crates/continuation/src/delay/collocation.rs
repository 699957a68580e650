//! Periodic orbits of constant-delay DDEs and DDAEs by orthogonal collocation, and their Floquet
//! multipliers from a discretised monodromy operator.
//!
//! # The boundary-value problem (Engelborghs, Luzyanina, in 't Hout & Roose, *SIAM J. Sci.
//! Comput.* 22 (2000) 1593; DDE-BIFTOOL's `psol`)
//!
//! A periodic orbit of `E w'(t) = F(w(t), w(t − τ_1), …, w(t − τ_m), α)`, `E = diag(I_n, 0)` (a
//! DDE when there are no algebraic components, the semi-explicit DDAE `x' = f`, `0 = g` of
//! [`prv_model::DelayAlgebraicSystem`] otherwise) is rescaled to `t ∈ [0, 1]`, period T, with
//! `w(t − τ_k)` read from the orbit itself at `(t − τ_k/T) mod 1`. w is a continuous piecewise
//! polynomial of degree m on the mesh `0 = t₀ < … < t_N = 1`, represented by its values at the
//! equidistant nodes `t_j + (l/m) h_j` (as in [`crate::cycles::problem`]); the delayed state is the
//! same piecewise polynomial evaluated at the delayed time. The equations are
//!
//! ```text
//! h_j⁻¹ Σ_l L_l'(ζ_k) x_{j,l} − T f(w(z_{jk}), w(z_{jk} − τ/T), α) = 0   (Gauss points z_{jk}, k = 1..m)
//! g(w_{j,l}, w(t_{jl} − τ/T), α) = 0                                    (nodes l = 1..m)
//! w_{N,0} − w_{0,0} = 0,        ∫₀¹ w(t) · ŵ'(t) dt = 0               (periodicity, phase)
//! ```
//!
//! The differential components are collocated at the m Gauss–Legendre points of each interval;
//! the algebraic (renewal) equations are imposed at the representation nodes themselves (l = 1..m;
//! l = 0 is the previous interval's l = m), so that the algebraic components interpolate the
//! exact solution of `g = 0` at the nodes. (Collocating g at the Gauss points with a continuous
//! algebraic component would leave a mode propagating by the factor `P_m(−1)/P_m(1) = (−1)^m`
//! per interval, which makes the periodic system singular when `mN` is even.)
//!
//! The Jacobian is sparse: each row couples the unknowns of its own interval and those of the
//! intervals containing the delayed times, plus T and α. The bordered Newton systems of the
//! continuation are solved by faer's sparse LU, with the relative residual of the solution
//! checked.
//!
//! # Floquet multipliers
//!
//! See the `floquet` submodule: the discretised monodromy operator, its trivial mode and the
//! deflated multipliers.

use crate::core::error::ContinuationError;
use crate::cycles::tables::{gauss_legendre, lagrange};
use crate::cycles::{CycleCollocation, GrazingFn, Mesh, PeriodicOrbit};
use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};
use faer::Mat;
use num_complex::Complex64;
use prv_model::{DelayAlgebraicSystem, DelayVectorField, ModelError, Parameterised};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

mod floquet;
mod monodromy;
pub mod moving_breaks;
mod sweep;
pub use floquet::DeflatedFloquet;
pub use monodromy::{DominantMultipliers, MonodromyFactors, SubspaceIteration};
pub(crate) use sweep::SweepFactors;

/// Largest accepted relative residual `‖Ax − b‖∞ / (‖A‖∞ ‖x‖∞ + ‖b‖∞)` of a sparse solve.
const SOLVE_RESIDUAL_MAX: f64 = 1e-9;

/// Entries of the multiplier cache.
const CACHE_SIZE: usize = 8;

/// A constant-delay system `E w' = F(w, w(t − τ_1), …, α)` with `E = diag(I_n, 0_{d−n})`: the
/// common view of a DDE ([`Dde`]) and a semi-explicit DDAE ([`Ddae`]) used by the collocation.
pub trait DelayedSystem: Sync {
    /// Total dimension d.
    fn dim(&self) -> usize;
    /// Number n of differential components (the first n).
    fn differential_dim(&self) -> usize;
    /// Number of delays.
    fn n_delays(&self) -> usize;
    /// The delays at parameters p.
    fn delays(&self, p: &[f64], out: &mut [f64]);
    /// Parameter names.
    fn parameter_names(&self) -> &[&'static str];
    /// `F = (f, g)` at `(w, wd)`.
    fn eval(&self, w: &[f64], wd: &[f64], p: &[f64], out: &mut [f64]);
    /// Stacked Jacobians `[∂F/∂w, ∂F/∂w(t − τ_1), …]`, row-major d × d blocks.
    fn jacobians(&self, w: &[f64], wd: &[f64], p: &[f64], out: &mut [f64]);
    /// `∂F/∂p` (d × n_p, row-major).
    fn param_jacobian(&self, w: &[f64], wd: &[f64], p: &[f64], out: &mut [f64]);

    /// Index of a named parameter.
    fn parameter_index(&self, name: &str) -> Result<usize, ModelError> {
        let names = self.parameter_names();
        names
            .iter()
            .position(|n| *n == name)
            .ok_or_else(|| ModelError::UnknownParameter {
                name: name.to_string(),
                known: names.join(", "),
            })
    }
}

/// A [`DelayVectorField`] seen as a [`DelayedSystem`] (no algebraic components).
#[derive(Debug, Clone, Copy)]
pub struct Dde<'a, S: ?Sized>(pub &'a S);

/// A [`DelayAlgebraicSystem`] seen as a [`DelayedSystem`].
#[derive(Debug, Clone, Copy)]
pub struct Ddae<'a, S: ?Sized>(pub &'a S);

impl<S: DelayVectorField + ?Sized> DelayedSystem for Dde<'_, S> {
    fn dim(&self) -> usize {
        DelayVectorField::dim(self.0)
    }
    fn differential_dim(&self) -> usize {
        DelayVectorField::dim(self.0)
    }
    fn n_delays(&self) -> usize {
        self.0.n_delays()
    }
    fn delays(&self, p: &[f64], out: &mut [f64]) {
        self.0.delays(p, out)
    }
    fn parameter_names(&self) -> &[&'static str] {
        Parameterised::parameter_names(self.0)
    }
    fn eval(&self, w: &[f64], wd: &[f64], p: &[f64], out: &mut [f64]) {
        self.0.rhs(w, wd, p, out)
    }
    fn jacobians(&self, w: &[f64], wd: &[f64], p: &[f64], out: &mut [f64]) {
        DelayVectorField::delay_jacobians(self.0, w, wd, p, out)
    }
    fn param_jacobian(&self, w: &[f64], wd: &[f64], p: &[f64], out: &mut [f64]) {
        DelayVectorField::param_jacobian(self.0, w, wd, p, out)
    }
}

impl<S: DelayAlgebraicSystem + ?Sized> DelayedSystem for Ddae<'_, S> {
    fn dim(&self) -> usize {
        self.0.dim_differential() + self.0.dim_algebraic()
    }
    fn differential_dim(&self) -> usize {
        self.0.dim_differential()
    }
    fn n_delays(&self) -> usize {
        self.0.n_delays()
    }
    fn delays(&self, p: &[f64], out: &mut [f64]) {
        self.0.delays(p, out)
    }
    fn parameter_names(&self) -> &[&'static str] {
        Parameterised::parameter_names(self.0)
    }
    fn eval(&self, w: &[f64], wd: &[f64], p: &[f64], out: &mut [f64]) {
        self.0.joint_residual(w, wd, p, out)
    }
    fn jacobians(&self, w: &[f64], wd: &[f64], p: &[f64], out: &mut [f64]) {
        DelayAlgebraicSystem::delay_jacobians(self.0, w, wd, p, out)
    }
    fn param_jacobian(&self, w: &[f64], wd: &[f64], p: &[f64], out: &mut [f64]) {
        DelayAlgebraicSystem::param_jacobian(self.0, w, wd, p, out)
    }
}

/// Where the differential equations are collocated in each interval.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CollocationNodes {
    /// The m Gauss–Legendre points (order 2m at the mesh points; A-stable, `R(∞) = (−1)^m`).
    #[default]
    Gauss,
    /// The m right Radau (Radau IIA) points, the last one at the interval's end (order 2m − 1;
    /// L-stable, `R(∞) = 0`). For stiff components (the artificial-stiffness model at large S
    /// with `S h T ≫ 1`): Gauss collocation propagates such a component to the interval's end by
    /// extrapolating from the interior points, which the delayed coupling compounds into spurious
    /// multipliers of enormous modulus; Radau collocation satisfies the equation at the end.
    Radau,
}

/// The m right Radau points on [0, 1]: the zeros of `P_m(2x − 1) − P_{m−1}(2x − 1)` (Hairer &
/// Wanner, *Solving ODEs II*, §IV.5), by a sign-change scan and bisection; the last is 1.
pub fn radau_nodes(m: usize) -> Vec<f64> {
    let f = |x: f64| {
        let y = 2.0 * x - 1.0;
        let (mut p0, mut p1) = (1.0, y);
        if m == 1 {
            return p1 - p0;
        }
        for j in 2..=m {
            let p2 = ((2 * j - 1) as f64 * y * p1 - (j - 1) as f64 * p0) / j as f64;
            p0 = p1;
            p1 = p2;
        }
        p1 - p0
    };
    let mut out = Vec::with_capacity(m);
    let grid = 4000 * m;
    let mut a = 0.0;
    let mut fa = f(a);
    for i in 1..grid {
        let b = i as f64 / grid as f64;
        let fb = f(b);
        if fa * fb < 0.0 {
            let (mut lo, mut hi, mut flo) = (a, b, fa);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                let fm = f(mid);
                if fm * flo <= 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                    flo = fm;
                }
            }
            out.push(0.5 * (lo + hi));
        }
        a = b;
        fa = fb;
    }
    out.push(1.0);
    out
}

/// Dense LU with partial pivoting of a small row-major block, solving many right-hand sides in
/// place (the interval blocks of the sweeps; no allocation per solve).
struct BlockLu {
    n: usize,
    a: Vec<f64>,
    piv: Vec<usize>,
}

impl BlockLu {
    /// Factorises `a` (n × n); `None` if a pivot falls below 1e-14 of the largest.
    fn new(mut a: Vec<f64>, n: usize) -> Option<Self> {
        let mut piv = vec![0; n];
        let mut scale = 0.0_f64;
        for c in 0..n {
            let (mut p, mut best) = (c, 0.0);
            for r in c..n {
                let v = a[r * n + c].abs();
                if v > best {
                    best = v;
                    p = r;
                }
            }
            scale = scale.max(best);
            if !best.is_finite() || best <= 1e-14 * scale || best == 0.0 {
                return None;
            }
            piv[c] = p;
            if p != c {
                for k in 0..n {
                    a.swap(c * n + k, p * n + k);
                }
            }
            let d = a[c * n + c];
            for r in c + 1..n {
                let f = a[r * n + c] / d;
                if f != 0.0 {
                    a[r * n + c] = f;
                    for k in c + 1..n {
                        a[r * n + k] -= f * a[c * n + k];
                    }
                } else {
                    a[r * n + c] = 0.0;
                }
            }
        }
        Some(BlockLu { n, a, piv })
    }

    /// Solves in place for the `w` columns of the row-major `n × w` array `b`.
    fn solve_many(&self, b: &mut [f64], w: usize) {
        let n = self.n;
        // the row interchanges in order (the stored multipliers are in the final row order)
        for c in 0..n {
            let p = self.piv[c];
            if p != c {
                for k in 0..w {
                    b.swap(c * w + k, p * w + k);
                }
            }
        }
        for c in 0..n {
            for r in c + 1..n {
                let f = self.a[r * n + c];
                if f != 0.0 {
                    let (top, bot) = b.split_at_mut(r * w);
                    let src = &top[c * w..(c + 1) * w];
                    for (o, x) in bot[..w].iter_mut().zip(src) {
                        *o -= f * x;
                    }
                }
            }
        }
        for c in (0..n).rev() {
            let d = self.a[c * n + c];
            for k in 0..w {
                b[c * w + k] /= d;
            }
            for r in 0..c {
                let f = self.a[r * n + c];
                if f != 0.0 {
                    let (top, bot) = b.split_at_mut(c * w);
                    let src = &bot[..w];
                    for (o, x) in top[r * w..(r + 1) * w].iter_mut().zip(src) {
                        *o -= f * x;
                    }
                }
            }
        }
    }
}

/// `‖Ax − b‖∞ / (‖A‖∞ ‖x‖∞ + ‖b‖∞)` for A given by triplets.
fn relative_residual(trip: &[Triplet<usize, usize, f64>], x: &[f64], b: &[f64]) -> f64 {
    let n = b.len();
    let mut res: Vec<f64> = b.iter().map(|v| -v).collect();
    let mut rowsum = vec![0.0; n];
    for t in trip {
        res[t.row] += t.val * x[t.col];
        rowsum[t.row] += t.val.abs();
    }
    let an = rowsum.iter().fold(0.0_f64, |a, v| a.max(*v));
    let xn = x.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    let bn = b.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    let rn = res.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    let rel = rn / (an * xn + bn).max(f64::MIN_POSITIVE);
    if rel.is_finite() {
        rel
    } else {
        f64::INFINITY
    }
}

/// One coefficient of a linearised collocation row: the unknown at representation point `point`
/// (component `comp`) of the period `shift` periods away (0: the orbit itself, −1: the period
/// before, for the monodromy's history).
#[derive(Debug, Clone, Copy)]
struct Entry {
    row: usize,
    shift: i64,
    point: usize,
    comp: usize,
    value: f64,
}

/// Where a group of collocation rows sits: interval j, collocation index k (the rows at the
/// collocation point `z_{jk}` or at node k + 1), its length h, differential or algebraic rows,
/// the own state interpolated (at the collocation point) or a node value, and the own basis
/// values `L_l(ζ_k)`.
struct RowSite<'a> {
    j: usize,
    k: usize,
    h: f64,
    differential: bool,
    interpolated: bool,
    own: &'a [f64],
}

/// The delays τ_q at u, their α-derivatives and the period T.
struct Delays<'a> {
    tau: &'a [f64],
    dtau: &'a [f64],
    period: f64,
}

/// The work arrays of the row visit: own state w, delayed states and their derivatives, the
/// right-hand side and its Jacobians (state blocks and parameters), Lagrange values and
/// derivatives, and per delay (shift, interval, basis values).
struct VisitScratch {
    w: Vec<f64>,
    wd: Vec<f64>,
    dwd: Vec<f64>,
    f: Vec<f64>,
    jac: Vec<f64>,
    fp: Vec<f64>,
    val: Vec<f64>,
    der: Vec<f64>,
    dl: Vec<(i64, usize, Vec<f64>)>,
}

impl VisitScratch {
    /// Scratch for dimension d, nd delays, np parameters and degree m.
    fn new(d: usize, nd: usize, np: usize, m: usize) -> Self {
        VisitScratch {
            w: vec![0.0; d],
            wd: vec![0.0; d * nd],
            dwd: vec![0.0; d * nd],
            f: vec![0.0; d],
            jac: vec![0.0; d * d * (1 + nd)],
            fp: vec![0.0; d * np],
            val: vec![0.0; m + 1],
            der: vec![0.0; m + 1],
            dl: vec![(0, 0, vec![0.0; m + 1]); nd],
        }
    }
}

/// The residual of one row and its derivatives in T and α.
#[derive(Debug, Clone, Copy, Default)]
struct RowValue {
    value: f64,
    d_period: f64,
    d_param: f64,
}

/// The periodic boundary-value problem of a [`DelayedSystem`] in one free parameter, as a
/// [`crate::ContinuationProblem`] with a sparse bordered solve.
///
/// Unknowns `u = (c·w_0, …, c·w_{Nm}, T, α)`, `c = 1/sqrt(Nm + 1)` (as [`crate::CycleProblem`]).
/// Test functions: `LPC` (the α-component of the unit tangent), `PD`, `NS` (as in
/// [`crate::CycleProblem`], on the non-trivial multipliers of the monodromy operator) and `GR`
/// (`min_t g(w(t))`) if a grazing function is given.
pub struct DelayCycleProblem<'a, S: ?Sized> {
    sys: &'a S,
    params: Vec<f64>,
    index: usize,
    d: usize,
    n: usize,
    mesh: Mesh,
    /// Gauss basis values L_l(ζ_k) (the phase integral).
    lag: Vec<f64>,
    /// Collocation nodes c_k and the basis values and derivatives there.
    cnodes: Vec<f64>,
    clag: Vec<f64>,
    cdlag: Vec<f64>,
    /// Where the differential equations are collocated; with Radau nodes the algebraic
    /// equations are imposed at the collocation points instead of the Gauss nodes.
    nodes: CollocationNodes,
    /// Scale of the collocation rows of each component (fixed per problem): the S-model's
    /// pressure rows carry a factor S that would otherwise dominate the Newton tolerance.
    row_scale: Vec<f64>,
    weights: Vec<f64>,
    scale: f64,
    phase_ref: Vec<f64>,
    grazing: Option<GrazingFn<'a>>,
    cache: Mutex<Vec<CachedMultipliers>>,
    factorisations: AtomicUsize,
}

/// A point u with its multipliers and the index of the trivial one.
type CachedMultipliers = (Vec<f64>, Vec<Complex64>, usize);

impl<'a, S: DelayedSystem + ?Sized> DelayCycleProblem<'a, S> {
    /// The problem on the mesh of `reference` (also the phase reference), parameters `params`,
    /// free parameter `index`.
    pub fn new(
        sys: &'a S,
        params: &[f64],
        index: usize,
        reference: &PeriodicOrbit,
        grazing: Option<GrazingFn<'a>>,
        nodes: CollocationNodes,
    ) -> Result<Self, ContinuationError> {
        let np = sys.parameter_names().len();
        if params.len() != np {
            return Err(ModelError::ParameterLength {
                expected: np,
                got: params.len(),
            }
            .into());
        }
        let d = sys.dim();
        let n = sys.differential_dim();
        if index >= np || reference.dim != d || n > d || sys.n_delays() == 0 {
            return Err(ContinuationError::InvalidInput(format!(
                "parameter index {index} of {np}, orbit dimension {} (system {d}, {n} \
                 differential), {} delays",
                reference.dim,
                sys.n_delays()
            )));
        }
        let mesh = reference.mesh.clone();
        let m = mesh.ncol;
        let (gauss, weights) = gauss_legendre(m);
        let basis = |pts: &[f64]| {
            let mut v = vec![0.0; m * (m + 1)];
            let mut dv = vec![0.0; m * (m + 1)];
            for (k, &x) in pts.iter().enumerate() {
                lagrange(
                    m,
                    x,
                    &mut v[k * (m + 1)..(k + 1) * (m + 1)],
                    &mut dv[k * (m + 1)..(k + 1) * (m + 1)],
                );
            }
            (v, dv)
        };
        let (lag, dlag) = basis(&gauss);
        let cnodes = match nodes {
            CollocationNodes::Gauss => gauss,
            CollocationNodes::Radau => radau_nodes(m),
        };
        let (clag, cdlag) = basis(&cnodes);
        let scale = 1.0 / (mesh.points() as f64).sqrt();
        let mut pr = DelayCycleProblem {
            sys,
            params: params.to_vec(),
            index,
            d,
            n,
            mesh,
            lag,
            cnodes,
            clag,
            cdlag,
            nodes,
            row_scale: vec![1.0; d],
            weights,
            scale,
            phase_ref: Vec::new(),
            grazing,
            cache: Mutex::new(Vec::new()),
            factorisations: AtomicUsize::new(0),
        };
        let vals = &reference.values;
        let (nt, mm) = (pr.mesh.ntst, pr.mesh.ncol);
        let mut pref = vec![0.0; nt * mm * d];
        for j in 0..nt {
            let h = pr.mesh.h(j);
            for k in 0..mm {
                for l in 0..=mm {
                    let c = dlag[k * (mm + 1) + l] / h;
                    for i in 0..d {
                        pref[(j * mm + k) * d + i] += c * vals[(j * mm + l) * d + i];
                    }
                }
            }
        }
        pr.phase_ref = pref;
        // row scales of the differential rows: σ_min/σ_i with σ_i = max(1, T Σ_j |∂f_i/∂(w, w_τ)_j|)
        // at the reference's first point, so that a row with an outlying factor (the S-model's
        // pressure row, ∝ S) is brought to the level of the others; algebraic rows keep scale 1
        let nd = sys.n_delays();
        let w0 = reference.point(0);
        let wd0: Vec<f64> = (0..nd).flat_map(|_| w0.iter().copied()).collect();
        let mut jac = vec![0.0; d * d * (1 + nd)];
        sys.jacobians(w0, &wd0, params, &mut jac);
        let sigma: Vec<f64> = (0..n)
            .map(|i| {
                let sum: f64 = (0..=nd)
                    .map(|b| {
                        jac[b * d * d + i * d..b * d * d + (i + 1) * d]
                            .iter()
                            .map(|v| v.abs())
                            .sum::<f64>()
                    })
                    .sum();
                let s = (reference.period * sum).max(1.0);
                if s.is_finite() {
                    s
                } else {
                    1.0
                }
            })
            .collect();
        let smin = sigma.iter().fold(f64::INFINITY, |a, b| a.min(*b));
        pr.row_scale = (0..d)
            .map(|i| if i < n { smin / sigma[i] } else { 1.0 })
            .collect();
        Ok(pr)
    }

    /// The mesh.
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    /// Sparse LU factorisations so far (the dominant cost).
    pub fn factorisations(&self) -> usize {
        self.factorisations.load(Ordering::Relaxed)
    }

    /// Index of T in u.
    pub fn period_component(&self) -> usize {
        self.mesh.points() * self.d
    }

    /// Number of unknowns.
    pub fn unknowns(&self) -> usize {
        self.period_component() + 2
    }

    /// The free parameter's index.
    pub fn index(&self) -> usize {
        self.index
    }

    /// The unknowns of an orbit on this problem's mesh at parameter α.
    pub fn pack(&self, orbit: &PeriodicOrbit, alpha: f64) -> Result<Vec<f64>, ContinuationError> {
        orbit.to_unknowns(&self.mesh, self.d, self.scale, alpha)
    }

    /// The orbit of the unknowns u.
    pub fn unpack(&self, u: &[f64]) -> PeriodicOrbit {
        PeriodicOrbit::from_unknowns(&self.mesh, self.d, self.scale, u)
    }

    /// The full parameter vector at u.
    pub fn params_at(&self, u: &[f64]) -> Vec<f64> {
        let mut p = self.params.clone();
        p[self.index] = u[self.period_component() + 1];
        p
    }

    /// The interval and local coordinate of `s ∈ [0, 1]`.
    fn locate(&self, s: f64) -> (usize, f64) {
        let t = &self.mesh.t;
        let nt = self.mesh.ntst;
        let j = match t.binary_search_by(|v| v.total_cmp(&s)) {
            Ok(j) => j.min(nt - 1),
            Err(j) => j.saturating_sub(1).min(nt - 1),
        };
        (j, (s - t[j]) / self.mesh.h(j))
    }

    /// Visits every collocation row at u: its value and T-, α-derivatives (`rows`), and, if
    /// `entries` is given, the coefficients of its state unknowns (unscaled values). Delayed
    /// times before 0 are reported with a negative `shift` when `periodic` is false (the
    /// monodromy's history), and wrapped into [0, 1) otherwise.
    fn visit(
        &self,
        u: &[f64],
        periodic: bool,
        rows: &mut [RowValue],
        mut entries: Option<&mut Vec<Entry>>,
    ) -> Result<(), ContinuationError> {
        let (nt, m, d, n) = (self.mesh.ntst, self.mesh.ncol, self.d, self.n);
        let nx = self.period_component();
        let period = u[nx];
        if !(period.is_finite() && period > 0.0) {
            return Err(ContinuationError::NonFinite {
                quantity: "period",
                at: vec![period],
            });
        }
        let p = self.params_at(u);
        let (tau, dtau) = self.delays_with_derivative(&p)?;
        let delays = Delays {
            tau: &tau,
            dtau: &dtau,
            period,
        };
        let mut sc = VisitScratch::new(d, tau.len(), p.len(), m);
        for j in 0..nt {
            let h = self.mesh.h(j);
            for k in 0..m {
                // the differential rows at the Gauss point z_{jk}, the algebraic ones at node k+1
                let z = self.mesh.t[j] + h * self.cnodes[k];
                let own = &self.clag[k * (m + 1)..(k + 1) * (m + 1)];
                let tn = self.mesh.t[j] + h * (k + 1) as f64 / m as f64;
                for pass in 0..2 {
                    // pass 0: differential rows (collocation point); pass 1: algebraic rows (node
                    // k + 1, or the collocation point for Radau)
                    if (pass == 0 && n == 0) || (pass == 1 && n == d) {
                        continue;
                    }
                    let interpolated = pass == 0 || self.nodes == CollocationNodes::Radau;
                    let site = RowSite {
                        j,
                        k,
                        h,
                        differential: pass == 0,
                        interpolated,
                        own,
                    };
                    self.own_state(u, &site, &mut sc.w);
                    let t0 = if interpolated { z } else { tn };
                    self.delayed_states(u, t0, &delays, periodic, &mut sc);
                    self.sys.eval(&sc.w, &sc.wd, &p, &mut sc.f);
                    self.sys.jacobians(&sc.w, &sc.wd, &p, &mut sc.jac);
                    self.sys.param_jacobian(&sc.w, &sc.wd, &p, &mut sc.fp);
                    let (ilo, ihi) = if pass == 0 { (0, n) } else { (n, d) };
                    for i in ilo..ihi {
                        let row = (j * m + k) * d + i;
                        rows[row] = self.row_value(u, &site, i, &delays, &sc);
                        if let Some(ent) = entries.as_deref_mut() {
                            self.row_entries(&site, (row, i), period, &sc, ent);
                        }
                    }
                }
            }
        }
        self.scale_rows(u, rows, entries)
    }

    /// The delays τ_k at p and dτ_k/dα by a central difference of the delays (exact for delays
    /// linear in α); the delays must be positive.
    fn delays_with_derivative(&self, p: &[f64]) -> Result<(Vec<f64>, Vec<f64>), ContinuationError> {
        let nd = self.sys.n_delays();
        let mut tau = vec![0.0; nd];
        self.sys.delays(p, &mut tau);
        let mut dtau = vec![0.0; nd];
        let h = 1e-6 * p[self.index].abs().max(1.0);
        let (mut pp, mut pm) = (p.to_vec(), p.to_vec());
        pp[self.index] += h;
        pm[self.index] -= h;
        let (mut tp, mut tm) = (vec![0.0; nd], vec![0.0; nd]);
        self.sys.delays(&pp, &mut tp);
        self.sys.delays(&pm, &mut tm);
        for k in 0..nd {
            dtau[k] = (tp[k] - tm[k]) / (2.0 * h);
        }
        if tau.iter().any(|t| !(t.is_finite() && *t > 0.0)) {
            return Err(ContinuationError::InvalidInput(format!(
                "delays must be positive: {tau:?}"
            )));
        }
        Ok((tau, dtau))
    }

    /// The own state w at the rows' site: interpolated at the collocation point, or the node
    /// value `w_{j, k+1}`.
    fn own_state(&self, u: &[f64], site: &RowSite<'_>, w: &mut [f64]) {
        let (m, d) = (self.mesh.ncol, self.d);
        let c = 1.0 / self.scale;
        let (j, k) = (site.j, site.k);
        if site.interpolated {
            w.iter_mut().for_each(|x| *x = 0.0);
            for (l, b) in site.own.iter().enumerate() {
                for i in 0..d {
                    w[i] += b * c * u[(j * m + l) * d + i];
                }
            }
        } else {
            let pt = j * m + k + 1;
            for i in 0..d {
                w[i] = c * u[pt * d + i];
            }
        }
    }

    /// The delayed states `w(s_q)` and their derivatives at `s_q = t0 − τ_q/T` (wrapped into
    /// [0, 1) by the shift ⌊s_q⌋), with the interval and basis values of each (the shift kept
    /// unless `periodic`), into `sc.wd`, `sc.dwd`, `sc.dl`.
    fn delayed_states(
        &self,
        u: &[f64],
        t0: f64,
        delays: &Delays<'_>,
        periodic: bool,
        sc: &mut VisitScratch,
    ) {
        let (m, d) = (self.mesh.ncol, self.d);
        let c = 1.0 / self.scale;
        for q in 0..delays.tau.len() {
            let s = t0 - delays.tau[q] / delays.period;
            let shift = s.floor() as i64;
            let sm = s - shift as f64;
            let (jj, sig) = self.locate(sm.clamp(0.0, 1.0));
            lagrange(m, sig, &mut sc.val, &mut sc.der);
            let hj = self.mesh.h(jj);
            for i in 0..d {
                let (mut a, mut b) = (0.0, 0.0);
                for l in 0..=m {
                    let x = c * u[(jj * m + l) * d + i];
                    a += sc.val[l] * x;
                    b += sc.der[l] * x / hj;
                }
                sc.wd[q * d + i] = a;
                sc.dwd[q * d + i] = b;
            }
            sc.dl[q] = (if periodic { 0 } else { shift }, jj, sc.val.clone());
        }
    }

    /// The value of row component i at the site and its T- and α-derivatives, with the
    /// delayed-time terms `∂w(s_q)/∂T = w'(s_q) τ_q/T²`, `∂w(s_q)/∂α = −w'(s_q) τ_q'/T`:
    /// `h⁻¹ Σ L_l' c u_l − T f_i` for a differential row, `f_i` for an algebraic one.
    fn row_value(
        &self,
        u: &[f64],
        site: &RowSite<'_>,
        i: usize,
        delays: &Delays<'_>,
        sc: &VisitScratch,
    ) -> RowValue {
        let (m, d) = (self.mesh.ncol, self.d);
        let c = 1.0 / self.scale;
        let (j, k, period) = (site.j, site.k, delays.period);
        let np = sc.fp.len() / d;
        let (mut dt, mut da) = (0.0, 0.0);
        for q in 0..delays.tau.len() {
            let blk = &sc.jac[(1 + q) * d * d + i * d..(1 + q) * d * d + (i + 1) * d];
            let s: f64 = (0..d).map(|i2| blk[i2] * sc.dwd[q * d + i2]).sum();
            dt += s * delays.tau[q] / (period * period);
            da -= s * delays.dtau[q] / period;
        }
        let fpi = sc.fp[i * np + self.index];
        if site.differential {
            let mut dx = 0.0;
            for l in 0..=m {
                dx += self.cdlag[k * (m + 1) + l] * c * u[(j * m + l) * d + i];
            }
            RowValue {
                value: dx / site.h - period * sc.f[i],
                d_period: -sc.f[i] - period * dt,
                d_param: -period * (fpi + da),
            }
        } else {
            RowValue {
                value: sc.f[i],
                d_period: dt,
                d_param: fpi + da,
            }
        }
    }

    /// The coefficients of the state unknowns in row `row` (component i at the site): the own
    /// state (derivative and Jacobian terms of a differential row, the Jacobian of an algebraic
    /// one) and the delayed states (`−T` times for a differential row).
    fn row_entries(
        &self,
        site: &RowSite<'_>,
        (row, i): (usize, usize),
        period: f64,
        sc: &VisitScratch,
        ent: &mut Vec<Entry>,
    ) {
        let (m, d) = (self.mesh.ncol, self.d);
        let (j, k, h) = (site.j, site.k, site.h);
        let jac = &sc.jac;
        let fac = if site.differential { -period } else { 1.0 };
        if site.differential {
            for (l, ow) in site.own.iter().enumerate() {
                ent.push(Entry {
                    row,
                    shift: 0,
                    point: j * m + l,
                    comp: i,
                    value: self.cdlag[k * (m + 1) + l] / h,
                });
                for i2 in 0..d {
                    let a = jac[i * d + i2];
                    if a != 0.0 {
                        ent.push(Entry {
                            row,
                            shift: 0,
                            point: j * m + l,
                            comp: i2,
                            value: fac * ow * a,
                        });
                    }
                }
            }
        } else if site.interpolated {
            for (l, b) in site.own.iter().enumerate() {
                for i2 in 0..d {
                    let a = jac[i * d + i2];
                    if a != 0.0 {
                        ent.push(Entry {
                            row,
                            shift: 0,
                            point: j * m + l,
                            comp: i2,
                            value: b * a,
                        });
                    }
                }
            }
        } else {
            for i2 in 0..d {
                let a = jac[i * d + i2];
                if a != 0.0 {
                    ent.push(Entry {
                        row,
                        shift: 0,
                        point: j * m + k + 1,
                        comp: i2,
                        value: a,
                    });
                }
            }
        }
        for (q, (shift, jj, bas)) in sc.dl.iter().enumerate() {
            let blk = &jac[(1 + q) * d * d + i * d..(1 + q) * d * d + (i + 1) * d];
            for (i2, &a) in blk.iter().enumerate() {
                if a == 0.0 {
                    continue;
                }
                for (l, b) in bas.iter().enumerate() {
                    ent.push(Entry {
                        row,
                        shift: *shift,
                        point: jj * m + l,
                        comp: i2,
                        value: fac * b * a,
                    });
                }
            }
        }
    }

    /// Scales the rows (values, derivatives and entries) by the row scale of their component and
    /// checks the residual is finite.
    fn scale_rows(
        &self,
        u: &[f64],
        rows: &mut [RowValue],
        entries: Option<&mut Vec<Entry>>,
    ) -> Result<(), ContinuationError> {
        let d = self.d;
        for (r, rv) in rows.iter_mut().enumerate() {
            let sc = self.row_scale[r % d];
            rv.value *= sc;
            rv.d_period *= sc;
            rv.d_param *= sc;
        }
        if let Some(ent) = entries {
            for e in ent.iter_mut() {
                e.value *= self.row_scale[e.row % d];
            }
        }
        if rows.iter().any(|r| !r.value.is_finite()) {
            return Err(ContinuationError::NonFinite {
                quantity: "collocation residual",
                at: u.iter().take(8).copied().collect(),
            });
        }
        Ok(())
    }

    /// Number of collocation rows `N m d`.
    fn collocation_rows(&self) -> usize {
        self.mesh.ntst * self.mesh.ncol * self.d
    }

    /// The phase row (derivative of the phase condition in u).
    fn phase_row(&self) -> Vec<f64> {
        let (nt, m, d) = (self.mesh.ntst, self.mesh.ncol, self.d);
        let mut row = vec![0.0; self.unknowns()];
        for j in 0..nt {
            let h = self.mesh.h(j);
            for k in 0..m {
                let wk = h * self.weights[k];
                for l in 0..=m {
                    let cf = wk * self.lag[k * (m + 1) + l] / self.scale;
                    for i in 0..d {
                        row[(j * m + l) * d + i] += cf * self.phase_ref[(j * m + k) * d + i];
                    }
                }
            }
        }
        row
    }

    /// The sparse Jacobian `G_u` (with the extra rows `extra`, each a dense row) as triplets.
    fn triplets(
        &self,
        u: &[f64],
        extra: &[&[f64]],
    ) -> Result<Vec<Triplet<usize, usize, f64>>, ContinuationError> {
        let nc = self.collocation_rows();
        let mut rows = vec![RowValue::default(); nc];
        let mut ent = Vec::with_capacity(nc * 12 * (self.mesh.ncol + 1));
        self.visit(u, true, &mut rows, Some(&mut ent))?;
        let nx = self.period_component();
        let (d, c) = (self.d, 1.0 / self.scale);
        let mut t: Vec<Triplet<usize, usize, f64>> = ent
            .iter()
            .map(|e| Triplet::new(e.row, e.point * d + e.comp, e.value * c))
            .collect();
        for (r, rv) in rows.iter().enumerate() {
            t.push(Triplet::new(r, nx, rv.d_period));
            t.push(Triplet::new(r, nx + 1, rv.d_param));
        }
        let xn = nx - d;
        for i in 0..d {
            t.push(Triplet::new(nc + i, xn + i, c));
            t.push(Triplet::new(nc + i, i, -c));
        }
        let phase = self.phase_row();
        let dense = std::iter::once(phase.as_slice()).chain(extra.iter().copied());
        for (r, row) in (nc + d..).zip(dense) {
            for (col, &v) in row.iter().enumerate() {
                if v != 0.0 {
                    t.push(Triplet::new(r, col, v));
                }
            }
        }
        Ok(t)
    }

    /// Solves `[G_u(u); borderᵀ] x = rhs` by sparse LU, checking the residual.
    fn sparse_solve(
        &self,
        u: &[f64],
        border: &[f64],
        rhs: &[f64],
    ) -> Result<Vec<f64>, ContinuationError> {
        Ok(self.sparse_solve_many(u, border, &[rhs])?.remove(0))
    }

    /// Solves `[G_u(u); borderᵀ] x_i = rhs_i` for every right-hand side with one factorisation
    /// (the forward sweep carries the extra columns at little cost), checking each residual.
    pub(crate) fn sparse_solve_many(
        &self,
        u: &[f64],
        border: &[f64],
        rhs: &[&[f64]],
    ) -> Result<Vec<Vec<f64>>, ContinuationError> {
        Ok(self.factor_and_solve_many(u, border, rhs)?.0)
    }

    /// [`Self::sparse_solve_many`], with the forward sweep's factorisation when the sweep
    /// solved the system (for later solves with the same matrix, [`SweepFactors::solve`]).
    pub(crate) fn factor_and_solve_many(
        &self,
        u: &[f64],
        border: &[f64],
        rhs: &[&[f64]],
    ) -> Result<(Vec<Vec<f64>>, Option<SweepFactors>), ContinuationError> {
        let nu = self.unknowns();
        if border.len() != nu || rhs.iter().any(|r| r.len() != nu) {
            return Err(ContinuationError::InvalidInput(format!(
                "bordered system of size {nu}: border {}, rhs {:?}",
                border.len(),
                rhs.iter().map(|r| r.len()).collect::<Vec<_>>()
            )));
        }
        let trip = self.triplets(u, &[border])?;
        if trip.iter().any(|t| !t.val.is_finite()) {
            return Err(ContinuationError::NonFinite {
                quantity: "collocation Jacobian",
                at: u.iter().take(8).copied().collect(),
            });
        }
        self.factorisations.fetch_add(1, Ordering::Relaxed);
        let accurate = |sols: &[Vec<f64>]| {
            sols.iter()
                .zip(rhs)
                .all(|(x, b)| relative_residual(&trip, x, b) <= SOLVE_RESIDUAL_MAX)
        };
        if let Some(factors) = self.sweep_factor(u, &trip) {
            if let Some(sols) = factors.solve(rhs) {
                if accurate(&sols) {
                    return Ok((sols, Some(factors)));
                }
            }
        }
        let a = SparseColMat::<usize, f64>::try_new_from_triplets(nu, nu, &trip)
            .map_err(|e| ContinuationError::InvalidInput(format!("sparse Jacobian: {e:?}")))?;
        let singular = |r: f64| ContinuationError::SingularMatrix {
            what: "sparse bordered collocation Jacobian",
            size: nu,
            pivot_ratio: r,
        };
        let lu = a.sp_lu().map_err(|_| singular(0.0))?;
        let b = Mat::from_fn(nu, rhs.len(), |i, c| rhs[c][i]);
        let x = lu.solve(&b);
        let sols: Vec<Vec<f64>> = (0..rhs.len())
            .map(|c| (0..nu).map(|i| x[(i, c)]).collect())
            .collect();
        for (x, b) in sols.iter().zip(rhs) {
            let rel = relative_residual(&trip, x, b);
            if !rel.is_finite() || rel > SOLVE_RESIDUAL_MAX {
                return Err(singular(rel));
            }
        }
        Ok((sols, None))
    }
}

impl<S: DelayedSystem + ?Sized> CycleCollocation for DelayCycleProblem<'_, S> {
    fn with_reference(&self, reference: &PeriodicOrbit) -> Result<Self, ContinuationError> {
        DelayCycleProblem::new(
            self.sys,
            &self.params,
            self.index,
            reference,
            self.grazing,
            self.nodes,
        )
    }

    fn pack_orbit(&self, orbit: &PeriodicOrbit, alpha: f64) -> Result<Vec<f64>, ContinuationError> {
        self.pack(orbit, alpha)
    }

    fn unpack_orbit(&self, u: &[f64]) -> PeriodicOrbit {
        self.unpack(u)
    }

    fn orbit_mesh(&self) -> &Mesh {
        self.mesh()
    }

    fn period_index(&self) -> usize {
        self.period_component()
    }

    fn floquet(&self, u: &[f64]) -> Result<(Vec<Complex64>, usize), ContinuationError> {
        self.multipliers(u)
    }

    fn grazing_fn(&self) -> Option<GrazingFn<'_>> {
        self.grazing
    }

    fn work(&self) -> usize {
        self.factorisations()
    }

    fn collocation_residual(&self, u: &[f64], out: &mut [f64]) -> Result<(), ContinuationError> {
        let nc = self.collocation_rows();
        let mut rows = vec![RowValue::default(); nc];
        self.visit(u, true, &mut rows, None)?;
        for (o, r) in out.iter_mut().zip(&rows) {
            *o = r.value;
        }
        let (d, nx) = (self.d, self.period_component());
        let xn = nx - d;
        for i in 0..d {
            out[nc + i] = (u[xn + i] - u[i]) / self.scale;
        }
        out[nc + d] = self
            .phase_row()
            .iter()
            .zip(&u[..nx])
            .map(|(a, b)| a * b)
            .sum();
        Ok(())
    }

    fn collocation_jacobian(&self, u: &[f64], out: &mut [f64]) -> Result<(), ContinuationError> {
        let nu = self.unknowns();
        out.iter_mut().for_each(|o| *o = 0.0);
        for t in self.triplets(u, &[])? {
            out[t.row * nu + t.col] += t.val;
        }
        Ok(())
    }

    fn structured_solve(
        &self,
        v: &[f64],
        border: &[f64],
        rhs: &[f64],
    ) -> Result<Vec<f64>, ContinuationError> {
        self.sparse_solve(v, border, rhs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn radau_nodes_are_the_radau_iia_abscissae() {
        // Hairer & Wanner II, Table IV.5.6 (m = 3) and the m = 2 scheme (1/3, 1)
        let n2 = radau_nodes(2);
        assert!((n2[0] - 1.0 / 3.0).abs() < 1e-14 && n2[1] == 1.0);
        let n3 = radau_nodes(3);
        let s6 = 6f64.sqrt();
        for (a, b) in n3.iter().zip([(4.0 - s6) / 10.0, (4.0 + s6) / 10.0, 1.0]) {
            assert!((a - b).abs() < 1e-14, "{n3:?}");
        }
        for m in 2..=7 {
            assert_eq!(radau_nodes(m).len(), m);
        }
    }

    #[test]
    fn block_lu_solves_with_pivoting() {
        let a = vec![0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0];
        let lu = BlockLu::new(a.clone(), 3).unwrap();
        // two right-hand sides: A x = b for x = (1, 2, 3) and (−1, 0, 4)
        let xs = [[1.0, 2.0, 3.0], [-1.0, 0.0, 4.0]];
        let mut b = vec![0.0; 6];
        for r in 0..3 {
            for (c, x) in xs.iter().enumerate() {
                b[r * 2 + c] = (0..3).map(|k| a[r * 3 + k] * x[k]).sum();
            }
        }
        lu.solve_many(&mut b, 2);
        for r in 0..3 {
            for (c, x) in xs.iter().enumerate() {
                assert!((b[r * 2 + c] - x[r]).abs() < 1e-14);
            }
        }
        assert!(BlockLu::new(vec![1.0, 2.0, 2.0, 4.0], 2).is_none());
    }
}
