//! The collocation mesh and the periodic orbit it carries: piecewise polynomials of degree m on
//! NTST intervals of [0, 1] (values at the equidistant nodes of each interval, Lagrange basis of
//! [`crate::cycles::tables::lagrange`]), evaluation, minimum of a function along the orbit, and
//! the equidistribution of the error density (de Boor's mesh selection, as AUTO's `ADAPT`).

use super::tables::{lagrange, lagrange_values, newton_cotes};
use crate::core::error::ContinuationError;

/// The largest NCOL a [`Mesh`] admits (its smallest is 2).
pub const MAX_NCOL: usize = 7;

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
        if ntst < 1 || !(2..=MAX_NCOL).contains(&ncol) {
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

    /// The quadrature weights ω_p of the representation points, `∫₀¹ f(t) dt ≈ Σ_p ω_p f(t_p)`:
    /// on each interval the closed Newton–Cotes rule of its m + 1 nodes times `h_j`
    /// ([`crate::cycles::tables::newton_cotes`]), a mesh point shared by two intervals taking
    /// both parts (AUTO-07p's `RINTG` / `RNRMSQ`). Exact for piecewise polynomials of degree m
    /// (m + 1 for even m).
    pub fn quadrature_weights(&self) -> Vec<f64> {
        let m = self.ncol;
        let nc = newton_cotes(m);
        let mut w = vec![0.0; self.points()];
        for j in 0..self.ntst {
            let h = self.h(j);
            for (l, c) in nc.iter().enumerate() {
                w[j * m + l] += h * c;
            }
        }
        w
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
        self.combine(t, false, out);
    }

    /// The derivative `dx/dt` of the collocation polynomial in the phase t ∈ [0, 1] (taken
    /// modulo 1; the right-hand derivative at a mesh point); divide by the period for the
    /// derivative in real time.
    pub fn derivative(&self, t: f64, out: &mut [f64]) {
        self.combine(t, true, out);
    }

    /// The Lagrange combination of the interval's representation points at `t` (modulo 1): the
    /// value, or with `derivative` the derivative in t.
    fn combine(&self, t: f64, derivative: bool, out: &mut [f64]) {
        let t = t.rem_euclid(1.0);
        let m = self.mesh.ncol;
        let j = self.interval_of(t);
        let h = self.mesh.h(j);
        let s = (t - self.mesh.t[j]) / h;
        let mut val = [0.0; 8];
        let mut der = [0.0; 8];
        let (weights, scale) = if derivative {
            lagrange(m, s, &mut val, &mut der);
            (&der, 1.0 / h)
        } else {
            lagrange_values(m, s, &mut val);
            (&val, 1.0)
        };
        let n = self.dim;
        out[..n].iter_mut().for_each(|o| *o = 0.0);
        for (l, v) in weights.iter().enumerate().take(m + 1) {
            let x = self.point(j * m + l);
            for i in 0..n {
                out[i] += v * scale * x[i];
            }
        }
    }

    /// The same orbit represented on another mesh (by evaluating the polynomials).
    pub fn remesh(&self, mesh: Mesh) -> PeriodicOrbit {
        self.remesh_shifted(mesh, 0.0)
    }

    /// The orbit started `shift` later in its period, `x'(t) = x(t + shift)` (t modulo 1),
    /// represented on `mesh` (by evaluating the polynomials).
    pub fn remesh_shifted(&self, mesh: Mesh, shift: f64) -> PeriodicOrbit {
        let n = self.dim;
        let mut buf = vec![0.0; n];
        PeriodicOrbit::from_fn(mesh, n, self.period, |t, out| {
            self.eval(t + shift, &mut buf);
            out.copy_from_slice(&buf);
        })
    }

    /// The minimum over the orbit of `g(x(t))` and where it is attained: the smallest value at
    /// the representation points `t_j + (l/m) h_j` brackets it within one node spacing on either
    /// side, and Brent's minimisation (parabolic interpolation safeguarded by golden sections,
    /// `brent_minimum`) locates it there to 1e-10 in t.
    pub fn minimum<G: Fn(&[f64]) -> f64 + ?Sized>(&self, g: &G) -> (f64, f64) {
        let n = self.dim;
        let m = self.mesh.ncol;
        let (mut kb, mut gb) = (0, f64::INFINITY);
        for k in 0..self.mesh.ntst * m {
            let v = g(self.point(k));
            if v < gb {
                gb = v;
                kb = k;
            }
        }
        let (j, l) = (kb / m, kb % m);
        let tb = self.mesh.time(kb);
        // the neighbouring nodes: one spacing of interval j after, of the interval before (for
        // the first node of an interval) or of j before
        let after = self.mesh.h(j) / m as f64;
        let before = if l == 0 {
            self.mesh.h((j + self.mesh.ntst - 1) % self.mesh.ntst) / m as f64
        } else {
            after
        };
        let mut x = vec![0.0; n];
        let mut f = |t: f64| {
            self.eval(t, &mut x);
            g(&x)
        };
        let (t, v) = brent_minimum(&mut f, tb - before, tb + after, (tb, gb), 2.5e-11);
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

/// Brent's minimisation without derivatives (Brent, *Algorithms for Minimization without
/// Derivatives*, 1973, ch. 5, `localmin`) of f on `[a, b]` from the interior point `start`
/// (its value included): parabolic interpolation through the three best points, golden sections
/// where a parabolic step is not acceptable; stops when the point is known within
/// `2·tol + ε|x|` (the bracket is then at most `4 tol` wide). Returns the point and its value.
fn brent_minimum<F: FnMut(f64) -> f64>(
    f: &mut F,
    a: f64,
    b: f64,
    start: (f64, f64),
    tol: f64,
) -> (f64, f64) {
    // the golden-section ratio (3 − √5)/2
    let cgold = 0.5 * (3.0 - 5f64.sqrt());
    let (mut a, mut b) = (a, b);
    let (mut x, mut fx) = start;
    let (mut w, mut fw, mut v, mut fv) = (x, fx, x, fx);
    let (mut d, mut e) = (0.0_f64, 0.0_f64);
    for _ in 0..100 {
        let xm = 0.5 * (a + b);
        let tol1 = f64::EPSILON * x.abs() + tol;
        let tol2 = 2.0 * tol1;
        if (x - xm).abs() <= tol2 - 0.5 * (b - a) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol1 {
            // the parabola through (x, fx), (w, fw), (v, fv)
            let r = (x - w) * (fx - fv);
            let q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            let mut q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            let etemp = e;
            if p.abs() < (0.5 * q * etemp).abs() && p > q * (a - x) && p < q * (b - x) {
                e = d;
                d = p / q;
                let u = x + d;
                if u - a < tol2 || b - u < tol2 {
                    d = tol1.copysign(xm - x);
                }
                golden = false;
            }
        }
        if golden {
            e = if x >= xm { a - x } else { b - x };
            d = cgold * e;
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else {
            x + tol1.copysign(d)
        };
        let fu = f(u);
        if fu <= fx {
            if u >= x {
                a = x;
            } else {
                b = x;
            }
            (v, fv, w, fw, x, fx) = (w, fw, x, fx, u, fu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, fv, w, fw) = (w, fw, u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    (x, fx)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quadrature_weights_integrate_piecewise_polynomials_on_a_graded_mesh() {
        let mesh = Mesh::new(vec![0.0, 0.1, 0.15, 0.5, 0.9, 1.0], 4).unwrap();
        let w = mesh.quadrature_weights();
        // t⁵ is a polynomial of degree m + 1 = 5 on every interval: Boole's rule is exact
        let q: f64 = w
            .iter()
            .enumerate()
            .map(|(p, w)| w * mesh.time(p).powi(5))
            .sum();
        assert!((q - 1.0 / 6.0).abs() < 1e-15, "∫t⁵ = {q}");
        // a mesh point shared by two intervals carries both parts: 7/90 (h_0 + h_1) at t = 0.1
        assert!((w[4] - 7.0 / 90.0 * (0.1 + 0.05)).abs() < 1e-15);
    }

    #[test]
    fn brent_finds_an_asymmetric_minimum_to_its_tolerance() {
        // f(t) = e^t − 2t has its minimum at t = ln 2, f = 2 − 2 ln 2
        let mut calls = 0;
        let mut f = |t: f64| {
            calls += 1;
            t.exp() - 2.0 * t
        };
        let (t, v) = brent_minimum(&mut f, 0.0, 2.0, (1.5, 1.5f64.exp() - 3.0), 2.5e-11);
        // values alone place a quadratic minimum only to √(ε f/f'') ≈ 1e-8 (f = 0.61, f'' = 2)
        assert!((t - 2f64.ln()).abs() < 5e-8, "t = {t}");
        assert!((v - (2.0 - 2.0 * 2f64.ln())).abs() < 1e-15);
        assert!(calls < 40, "{calls} evaluations");
    }

    #[test]
    fn orbit_minimum_agrees_with_dense_sampling() {
        // a non-uniform mesh carrying x(t) = (cos 2πt + 0.3 sin 4πt, sin 2πt); the minimum of
        // x₁ and of a nonlinear g against 10⁶ evaluations of the collocation polynomial
        let t: Vec<f64> = (0..=20).map(|j| (j as f64 / 20.0).powf(1.3)).collect();
        let mesh = Mesh::new(t, 4).unwrap();
        let tau = std::f64::consts::TAU;
        let orbit = PeriodicOrbit::from_fn(mesh, 2, 1.0, |t, x| {
            x[0] = (tau * t).cos() + 0.3 * (2.0 * tau * t).sin();
            x[1] = (tau * t).sin();
        });
        let g1 = |x: &[f64]| x[0];
        let g2 = |x: &[f64]| (x[0] - 0.2).powi(2) + x[1];
        for g in [&g1 as &dyn Fn(&[f64]) -> f64, &g2] {
            let (v, tm) = orbit.minimum(g);
            let mut x = [0.0; 2];
            let (mut best, mut tbest) = (f64::INFINITY, 0.0);
            for i in 0..1_000_000 {
                let s = i as f64 / 1e6;
                orbit.eval(s, &mut x);
                if g(&x) < best {
                    best = g(&x);
                    tbest = s;
                }
            }
            assert!(v <= best + 1e-13 && v > best - 1e-11, "{v} vs {best}");
            assert!((tm - tbest).abs() < 2e-6, "{tm} vs {tbest}");
        }
    }
}
