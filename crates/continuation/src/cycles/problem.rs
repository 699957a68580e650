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
//! so that the Euclidean norm of the state part of a tangent is the mean of `|x|²` over the
//! representation points, an approximation of the L² norm `(∫|x|² dt)^{1/2}` of AUTO's
//! pseudo-arclength equation, and the period and the parameter keep unit weight (the default).
//! [`CycleProblem::with_integral_arclength`] measures the arclength in AUTO's norm itself: the
//! inner product whose state part is the quadrature of `∫₀¹ Δx · ẋ₀ dt` over the representation
//! points (Newton–Cotes weights times `h_j`, as AUTO's `RINTG`/`RNRMSQ`),
//! `ds² = ∫|Δx|² dt + ΔT² + Δα²` ([`crate::ContinuationProblem::arclength_weights`]); on an
//! adapted mesh the nodes clustered where the orbit turns fast then carry their share of the
//! interval, not one node's each.
//!
//! # Floquet multipliers
//!
//! For the homogeneous linearised collocation system the reduced relation reads
//! `P δx_0 + Q δx_N = 0`, so the discrete monodromy matrix is `M = −Q⁻¹ P` (AUTO's
//! `FLOWKM`, Fairgrieve–Jepson 1991 in its simplest form). Its eigenvalues are the Floquet
//! multipliers; one of them is 1 (the trivial multiplier), and its computed distance from 1 is a
//! diagnostic of the discretisation.

use super::condensation::{ChainLayout, Condensation};
use super::orbit::{Mesh, PeriodicOrbit, MAX_NCOL};
use super::tables::{gauss_legendre, lagrange};
use super::test_functions::CycleCollocation;
use crate::core::error::ContinuationError;
use crate::core::linalg::{floquet_multipliers, Lu};
use num_complex::Complex64;
use prv_model::VectorField;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// Entries of the monodromy cache (a segment of steps plus location trials).
const CACHE_SIZE: usize = 8;

/// The periodic boundary-value problem of a [`VectorField`] in one free parameter, as a
/// [`crate::ContinuationProblem`] (through [`CycleCollocation`]) with a condensed bordered solve.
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
    /// L_l(ζ_k)/c at `k·(m+1) + l` (the weights of x(z_{j,k}) in the scaled unknowns).
    lag_unscaled: Vec<f64>,
    weights: Vec<f64>,
    scale: f64,
    /// x̂'(z_{j,k}) of the reference orbit at `(j·m + k)·n + i`.
    phase_ref: Vec<f64>,
    /// The derivative of the phase condition with respect to u (fixed by the mesh and the
    /// reference).
    phase_row: Vec<f64>,
    /// The weights of the arclength inner product, one per unknown: `ω_p / c²` for the n
    /// components of representation point p ([`Mesh::quadrature_weights`]), 1 for T and α.
    arclength_weights: Vec<f64>,
    /// Measure the arclength with `arclength_weights` (else: the Euclidean norm of u).
    integral_arclength: bool,
    /// The condensation workspace, sized once for the mesh and reused by every solve.
    workspace: Mutex<Condensation>,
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

/// The state dimension n and the collocation points per interval m (NCOL) of a problem.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Dims {
    n: usize,
    m: usize,
}

/// The vessel–valve system (n = 3) at NCOL 4, whose assembly runs in a copy with these sizes
/// as constants.
const VALVE_NCOL4: Dims = Dims { n: 3, m: 4 };

/// A bordered right-hand side to condense at the point u: the collocation rows' values `rhs`
/// and the dense rows (full-length, indexed by unknown) with their right-hand sides `drhs`.
struct BorderedSystem<'a> {
    u: &'a [f64],
    rhs: &'a [f64],
    dense: &'a mut [Vec<f64>],
    drhs: &'a mut [f64],
}

/// The weights of the arclength inner product of the unknowns `u = (c·x, T, α)` on `mesh`:
/// `ω_p / c²` for each of the n components of representation point p, so that the state part
/// of `⟨a, a⟩` is the quadrature `Σ_p ω_p |x_p|² ≈ ∫₀¹ |x(t)|² dt` ([`Mesh::quadrature_weights`],
/// AUTO-07p's `RNRMSQ` with `THU = 1`), and 1 for T and α.
fn arclength_weights(mesh: &Mesh, n: usize, c: f64) -> Vec<f64> {
    let mut w: Vec<f64> = mesh
        .quadrature_weights()
        .iter()
        .flat_map(|&omega| std::iter::repeat_n(omega / (c * c), n))
        .collect();
    w.extend([1.0, 1.0]);
    w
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
        Self::with_workspace(model, params, index, reference, grazing, None)
    }

    /// [`CycleProblem::new`] reusing the condensation workspace `spare` (of a problem about to be
    /// dropped) if it has this mesh's sizes; its factors are marked incomplete.
    fn with_workspace(
        model: &'a M,
        params: &[f64],
        index: usize,
        reference: &PeriodicOrbit,
        grazing: Option<GrazingFn<'a>>,
        spare: Option<Condensation>,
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
        let lag_unscaled = lag.iter().map(|l| l / scale).collect();
        let arclength = arclength_weights(&mesh, n, scale);
        let layout = ChainLayout {
            n,
            ncol: m,
            period: mesh.points() * n,
        };
        let workspace = match spare {
            Some(mut ws) if ws.fits(layout, mesh.ntst) => {
                ws.factors.complete = false;
                ws
            }
            _ => Condensation::new(layout, mesh.ntst),
        };
        let workspace = Mutex::new(workspace);
        let mut pr = CycleProblem {
            model,
            params: params.to_vec(),
            index,
            n,
            mesh,
            lag,
            dlag,
            lag_unscaled,
            weights,
            scale,
            phase_ref: Vec::new(),
            phase_row: Vec::new(),
            arclength_weights: arclength,
            integral_arclength: false,
            workspace,
            grazing,
            cache: Mutex::new(Vec::new()),
            condensations: AtomicUsize::new(0),
        };
        pr.phase_ref = pr.derivative_at_gauss(&reference.values);
        pr.phase_row = pr.phase_row();
        Ok(pr)
    }

    /// The same problem measuring the arclength as the quadrature `∫₀¹|Δx|² dt + ΔT² + Δα²`
    /// (`on`, AUTO's norm) or as the Euclidean norm of the unknowns, whose state part is the
    /// mean of `|Δx|²` over the representation points (`!on`, the default).
    pub fn with_integral_arclength(mut self, on: bool) -> Self {
        self.integral_arclength = on;
        self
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
    #[inline(always)]
    fn state_at_gauss(&self, dims: Dims, u: &[f64], j: usize, k: usize, out: &mut [f64]) {
        let Dims { n, m } = dims;
        out[..n].iter_mut().for_each(|o| *o = 0.0);
        let weights = &self.lag_unscaled[k * (m + 1)..(k + 1) * (m + 1)];
        let nodes = &u[j * m * n..(j * m + m + 1) * n];
        for (&c, node) in weights.iter().zip(nodes.chunks_exact(n)) {
            for (o, v) in out[..n].iter_mut().zip(node) {
                *o += c * v;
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
    /// rows of the bordered system) in the workspace `ws` and condenses them and the chain,
    /// reducing `dense`.
    fn condense(
        &self,
        u: &[f64],
        rhs: &[f64],
        ws: &mut Condensation,
        dense: &mut [Vec<f64>],
        drhs: &mut [f64],
    ) -> Result<(), ContinuationError> {
        self.condensations.fetch_add(1, Ordering::Relaxed);
        ws.factors.complete = false;
        let system = BorderedSystem {
            u,
            rhs,
            dense,
            drhs,
        };
        match self.dims() {
            VALVE_NCOL4 => self.condense_dims(VALVE_NCOL4, system, ws),
            dims => self.condense_dims(dims, system, ws),
        }
    }

    /// The state dimension and NCOL.
    fn dims(&self) -> Dims {
        Dims {
            n: self.n,
            m: self.mesh.ncol,
        }
    }

    /// [`CycleProblem::condense`] for the dimensions `dims` (a constant in the copy for
    /// [`VALVE_NCOL4`], whose loops over components and nodes then have known trip counts).
    #[inline(always)]
    fn condense_dims(
        &self,
        dims: Dims,
        system: BorderedSystem<'_>,
        ws: &mut Condensation,
    ) -> Result<(), ContinuationError> {
        let BorderedSystem {
            u,
            rhs,
            dense,
            drhs,
        } = system;
        let Dims { n, m } = dims;
        let nt = self.mesh.ntst;
        let np = self.params.len();
        let p = self.params_at(u);
        let period = u[self.period_component()];
        let ki = (m - 1) * n;
        let ncols = (m + 1) * n + 2;
        let w = ncols + 1;
        // the block column of node l of an interval: interior points 1..m−1, then x_{j,0},
        // x_{j+1,0}
        let mut col_of = [0; MAX_NCOL + 1];
        for (l, c) in col_of.iter_mut().enumerate().take(m + 1) {
            *c = if l == 0 {
                ki
            } else if l == m {
                ki + n
            } else {
                (l - 1) * n
            };
        }
        // per Gauss point: L_l'(ζ_k)/(h_j c) and T L_l(ζ_k)/c (the latter the same in every
        // interval)
        let mut dls = [0.0; MAX_NCOL + 1];
        let mut lls = [[0.0; MAX_NCOL + 1]; MAX_NCOL];
        for (k, lk) in lls.iter_mut().enumerate().take(m) {
            for (l, ll) in lk.iter_mut().enumerate().take(m + 1) {
                *ll = period * self.lag[k * (m + 1) + l] / self.scale;
            }
        }
        let mut x = vec![0.0; n];
        let mut f = vec![0.0; n];
        let mut a = vec![0.0; n * n];
        let mut fp = vec![0.0; n * np];
        for j in 0..nt {
            let h = self.mesh.h(j);
            // every entry of the collocation rows is written below: no clearing
            let blk = &mut ws.intervals[j].a[..m * n * w];
            for k in 0..m {
                self.state_at_gauss(dims, u, j, k, &mut x);
                self.model.rhs(&x, &p, &mut f);
                self.model.jacobian(&x, &p, &mut a);
                self.model.param_jacobian(&x, &p, &mut fp);
                let dlag = &self.dlag[k * (m + 1)..(k + 1) * (m + 1)];
                for (dl, d) in dls.iter_mut().zip(dlag) {
                    *dl = d / (h * self.scale);
                }
                for i in 0..n {
                    let r = k * n + i;
                    let row = &mut blk[r * w..(r + 1) * w];
                    let ai = &a[i * n..(i + 1) * n];
                    let nodes = col_of.iter().zip(&dls).zip(&lls[k]).take(m + 1);
                    for ((&c0, &dl), &ll) in nodes {
                        // δ_{ii'} L_l'/(h c) − (T L_l/c) A_{ii'}, as (0 + δ dl) − ll·a on a
                        // cleared row
                        for (i2, (v, &aij)) in row[c0..c0 + n].iter_mut().zip(ai).enumerate() {
                            let diagonal = if i2 == i { 0.0 + dl } else { 0.0 };
                            *v = diagonal - ll * aij;
                        }
                    }
                    row[ncols - 2] = -f[i];
                    row[ncols - 1] = -period * fp[i * np + self.index];
                    row[ncols] = rhs[(j * m + k) * n + i];
                }
            }
            ws.eliminate_interval(j, dense, drhs)?;
        }
        ws.reduce_chain(dense, drhs)
    }

    /// Solves the bordered Newton system `[G_u(u); phase row; borderᵀ] x = rhs` by condensation,
    /// keeping the factors for [`CycleProblem::chord_solve`].
    fn condensed_solve(
        &self,
        u: &[f64],
        border: &[f64],
        rhs: &[f64],
    ) -> Result<Vec<f64>, ContinuationError> {
        let n = self.n;
        let nx = self.period_component();
        self.check_bordered(border, rhs)?;
        let mut guard = self
            .workspace
            .lock()
            .map_err(|_| ContinuationError::InvalidInput("condensation workspace".into()))?;
        let c = &mut *guard;
        let mut dense = std::mem::take(&mut c.dense);
        dense[0].copy_from_slice(&self.phase_row);
        dense[1].copy_from_slice(border);
        let mut drhs = [rhs[nx], rhs[nx + 1]];
        let condensed = self.condense(u, rhs, c, &mut dense, &mut drhs);
        c.dense = dense;
        condensed?;
        self.store(u, &c.relation);
        // final (2n + 2) system in [x_0, x_N, T, α]
        let nf = 2 * n + 2;
        let cw = 2 * n + 3;
        c.chain_rhs.clear();
        c.chain_rhs.extend((0..n).map(|r| c.relation[r * cw + nf]));
        let a = &mut c.factors.last;
        a.clear();
        a.resize(nf * nf, 0.0);
        for r in 0..n {
            a[r * nf..(r + 1) * nf].copy_from_slice(&c.relation[r * cw..r * cw + nf]);
            let pr = n + r;
            a[pr * nf + r] = -1.0 / self.scale;
            a[pr * nf + n + r] = 1.0 / self.scale;
        }
        for (q, d) in c.dense.iter().enumerate() {
            let row = 2 * n + q;
            for (cc, g) in self.final_unknowns().enumerate() {
                a[row * nf + cc] = d[g];
            }
        }
        let lu = Lu::new(&c.factors.last, nf, "reduced collocation system")?;
        let sol = self.final_solve(c, &lu, &c.chain_rhs, rhs, &drhs, u)?;
        let f = &mut c.factors;
        f.last_lu = Some(lu);
        f.u.clear();
        f.u.extend_from_slice(u);
        f.border.clear();
        f.border.extend_from_slice(border);
        f.complete = true;
        Ok(sol)
    }

    /// A chord step: the bordered system at `v` with border `border` solved for a new
    /// right-hand side `rhs` with the factors kept by the last [`CycleProblem::condensed_solve`]
    /// (no assembly, no elimination: [`Condensation::forward`] and the back-substitution).
    /// `None` if the factors kept are not those of `(v, border)`. The solution is bit for bit
    /// that of a condensation at `(v, border)` with this right-hand side.
    fn chord_solve(
        &self,
        v: &[f64],
        border: &[f64],
        rhs: &[f64],
    ) -> Option<Result<Vec<f64>, ContinuationError>> {
        let nx = self.period_component();
        if let Err(e) = self.check_bordered(border, rhs) {
            return Some(Err(e));
        }
        let mut guard = self.workspace.lock().ok()?;
        let c = &mut *guard;
        if !c.factors.are_at(v, border) {
            return None;
        }
        let mut drhs = [rhs[nx], rhs[nx + 1]];
        c.forward(&rhs[..nx - self.n], &mut drhs);
        let lu = c.factors.last_lu.as_ref()?;
        Some(self.final_solve(c, lu, &c.chain_rhs, rhs, &drhs, v))
    }

    /// The lengths of a bordered system of this problem.
    fn check_bordered(&self, border: &[f64], rhs: &[f64]) -> Result<(), ContinuationError> {
        let nu = self.period_component() + 2;
        if border.len() != nu || rhs.len() != nu {
            return Err(ContinuationError::InvalidInput(format!(
                "bordered system of size {nu}: border {}, rhs {}",
                border.len(),
                rhs.len()
            )));
        }
        Ok(())
    }

    /// The unknowns `[x_0, x_N, T, α]` of the final system.
    fn final_unknowns(&self) -> impl Iterator<Item = usize> {
        let (n, nx) = (self.n, self.period_component());
        (0..n).chain(nx - n..nx).chain([nx, nx + 1])
    }

    /// Solves the final system `a y = b` with the LU factorisation `lu` of a (b: the relation's
    /// right-hand side `s`, the periodicity rows of `rhs`, the reduced dense rows `drhs`; a
    /// chord step reuses the factorisation of its condensation) and back-substitutes through
    /// the chain and the intervals of the condensation `c`.
    fn final_solve(
        &self,
        c: &Condensation,
        lu: &Lu<f64>,
        s: &[f64],
        rhs: &[f64],
        drhs: &[f64],
        u: &[f64],
    ) -> Result<Vec<f64>, ContinuationError> {
        let n = self.n;
        let nx = self.period_component();
        let b: Vec<f64> = s
            .iter()
            .chain(&rhs[nx - n..nx])
            .chain(drhs)
            .copied()
            .collect();
        let y = lu.solve(&b);
        let mut sol = vec![0.0; nx + 2];
        for (g, &y) in self.final_unknowns().zip(&y) {
            sol[g] = y;
        }
        c.back_substitute(&mut sol);
        if sol.iter().any(|v| !v.is_finite()) {
            return Err(ContinuationError::NonFinite {
                quantity: "Newton step",
                at: u.iter().take(8).copied().collect(),
            });
        }
        Ok(sol)
    }

    /// `G(u)` for the dimensions `dims` (see [`CycleProblem::condense_dims`]).
    #[inline(always)]
    fn residual_dims(&self, dims: Dims, u: &[f64], out: &mut [f64]) {
        let Dims { n, m } = dims;
        let nt = self.mesh.ntst;
        let nx = self.period_component();
        let p = self.params_at(u);
        let period = u[nx];
        let mut x = vec![0.0; n];
        let mut f = vec![0.0; n];
        let mut d = vec![0.0; n];
        let mut phase = 0.0;
        for j in 0..nt {
            let h = self.mesh.h(j);
            for k in 0..m {
                self.state_at_gauss(dims, u, j, k, &mut x);
                self.model.rhs(&x, &p, &mut f);
                let r = (j * m + k) * n;
                // Σ_l L_l'(ζ_k) x_{j,l}, summed in the order of l
                let nodes = &u[j * m * n..(j * m + m + 1) * n];
                let dlag = &self.dlag[k * (m + 1)..(k + 1) * (m + 1)];
                d.iter_mut().for_each(|v| *v = 0.0);
                for (node, dl) in nodes.chunks_exact(n).zip(dlag) {
                    for (di, v) in d.iter_mut().zip(node) {
                        *di += dl * v;
                    }
                }
                let wk = h * self.weights[k];
                let rows = out[r..r + n].iter_mut().zip(&self.phase_ref[r..r + n]);
                for (i, (o, pr)) in rows.enumerate() {
                    *o = d[i] / (h * self.scale) - period * f[i];
                    phase += wk * x[i] * pr;
                }
            }
        }
        let xn = nx - n;
        for i in 0..n {
            out[xn + i] = (u[xn + i] - u[i]) / self.scale;
        }
        out[nx] = phase;
    }

    /// Keeps the monodromy factors `[P | Q]` of the final relation `[P | Q | R | s]` at u.
    fn store(&self, u: &[f64], relation: &[f64]) {
        let n = self.n;
        let cw = 2 * n + 3;
        if let Ok(mut g) = self.cache.lock() {
            // the oldest entry's buffers are reused for the new one
            let mut entry = if g.len() >= CACHE_SIZE {
                g.remove(0)
            } else {
                MonodromyCache {
                    u: Vec::with_capacity(u.len()),
                    pq: Vec::with_capacity(2 * n * n),
                    multipliers: None,
                }
            };
            entry.u.clear();
            entry.u.extend_from_slice(u);
            entry.pq.clear();
            for r in 0..n {
                entry
                    .pq
                    .extend_from_slice(&relation[r * cw..r * cw + 2 * n]);
            }
            entry.multipliers = None;
            g.push(entry);
        }
    }

    /// `read` of the newest cache entry at u, if any.
    fn cached<T>(&self, u: &[f64], read: impl FnOnce(&MonodromyCache) -> T) -> Option<T> {
        let g = self.cache.lock().ok()?;
        g.iter().rev().find(|c| c.u == u).map(read)
    }

    /// The discrete monodromy matrix `M = −Q⁻¹P` (n × n, row-major) at u.
    pub fn monodromy(&self, u: &[f64]) -> Result<Vec<f64>, ContinuationError> {
        let n = self.n;
        let pq = match self.cached(u, |c| c.pq.clone()) {
            Some(pq) => pq,
            None => {
                let rhs = vec![0.0; self.unknowns()];
                let mut guard = self.workspace.lock().map_err(|_| {
                    ContinuationError::InvalidInput("condensation workspace".into())
                })?;
                let c = &mut *guard;
                self.condense(u, &rhs, c, &mut [], &mut [])?;
                self.store(u, &c.relation);
                self.cached(u, |c| c.pq.clone()).unwrap_or_default()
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
        if let Some(mu) = self.cached(u, |c| c.multipliers.clone()).flatten() {
            return Ok(mu);
        }
        let m = self.monodromy(u)?;
        let (ev, trivial) = floquet_multipliers(&m, self.n)?;
        if let Ok(mut g) = self.cache.lock() {
            if let Some(c) = g.iter_mut().rev().find(|c| c.u == u) {
                c.multipliers = Some((ev.clone(), trivial));
            }
        }
        Ok((ev, trivial))
    }
}

impl<M: VectorField + ?Sized> CycleCollocation for CycleProblem<'_, M> {
    fn with_reference(&self, reference: &PeriodicOrbit) -> Result<Self, ContinuationError> {
        Ok(CycleProblem::new(
            self.model,
            &self.params,
            self.index,
            reference,
            self.grazing,
        )?
        .with_integral_arclength(self.integral_arclength))
    }

    fn into_reference(self, reference: &PeriodicOrbit) -> Result<Self, ContinuationError> {
        let integral_arclength = self.integral_arclength;
        let (model, index, grazing) = (self.model, self.index, self.grazing);
        let spare = self.workspace.into_inner().ok();
        Ok(
            CycleProblem::with_workspace(model, &self.params, index, reference, grazing, spare)?
                .with_integral_arclength(integral_arclength),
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

    fn cycle_arclength_weights(&self) -> Option<&[f64]> {
        self.integral_arclength
            .then_some(&self.arclength_weights[..])
    }

    fn work(&self) -> usize {
        self.condensations()
    }

    fn collocation_residual(&self, u: &[f64], out: &mut [f64]) -> Result<(), ContinuationError> {
        match self.dims() {
            VALVE_NCOL4 => self.residual_dims(VALVE_NCOL4, u, out),
            dims => self.residual_dims(dims, u, out),
        }
        Ok(())
    }

    fn collocation_jacobian(&self, u: &[f64], out: &mut [f64]) -> Result<(), ContinuationError> {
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
                self.state_at_gauss(self.dims(), u, j, k, &mut x);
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
        out[nx * nu..(nx + 1) * nu].copy_from_slice(&self.phase_row);
        Ok(())
    }

    fn structured_solve(
        &self,
        v: &[f64],
        border: &[f64],
        rhs: &[f64],
    ) -> Result<Vec<f64>, ContinuationError> {
        self.condensed_solve(v, border, rhs)
    }

    fn structured_resolve(
        &self,
        v: &[f64],
        border: &[f64],
        rhs: &[f64],
    ) -> Option<Result<Vec<f64>, ContinuationError>> {
        self.chord_solve(v, border, rhs)
    }
}
