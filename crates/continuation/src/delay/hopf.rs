//! Hopf points of constant-delay DDEs and DDAEs in one parameter, and their first Lyapunov
//! coefficient in the characteristic-matrix formulation.
//!
//! # Hopf points
//! The system is given as a family `β ↦ E w' = A_0(β) w + Σ A_k(β) w(t − τ_k)` (the
//! linearisation at the equilibrium for parameter β, e.g. the pipe models in β, whose equilibrium
//! does not depend on β). The spectrum is computed at the points of a grid
//! ([`characteristic_roots`]; every `spectrum_every` points, with a check of the unstable-root
//! count); every root with `Im λ > 0` and `Re λ ≥ −track_depth` is tracked
//! to the next grid point by Newton continuation with step control, and each sign change of
//! `Re λ(β)` is located by the Illinois variant of regula falsi on `Re λ(β) = 0`, each evaluation
//! a converged Newton solve for λ(β). The result carries ω = Im λ, the eigenvectors and the
//! crossing speed `Re dλ/dβ = −Re p ∂_βΔ q / (p Δ' q)`.
//!
//! # First Lyapunov coefficient
//! For `E w' = L w_t + ½ B(w_t, w_t) + ⅙ C(w_t, w_t, w_t) + …`, where B and C are the second and
//! third derivatives of the right-hand side in the joint argument `(w(0), w(−τ_1), …)`, let
//! `Δ(iω) q = 0`, `p Δ(iω) = 0`, `p Δ'(iω) q = 1` and write `Q = (q, q e^{−iωτ_1}, …)` for the
//! joint argument of the eigenfunction `θ ↦ q e^{iωθ}`. Then (Janssens, *The normal form of
//! delay differential equations*, MSc thesis, Utrecht 2010; Bosschaert, Janssens & Kuznetsov,
//! SIAM J. Appl. Dyn. Syst. 19 (2020) 252; the formulation of DDE-BIFTOOL's normal-form
//! extension)
//!
//! ```text
//! h20 = Δ(2iω)^{−1} B(Q, Q),          H20 = (h20, h20 e^{−2iωτ_1}, …)
//! h11 = Δ(0)^{−1} B(Q, Q̄),            H11 = (h11, h11, …)
//! c1  = ½ p [C(Q, Q, Q̄) + B(Q̄, H20) + 2 B(Q, H11)],        l1 = Re c1 / ω.
//! ```
//!
//! For an ODE (`Δ(λ) = λI − A`) this is Kuznetsov's formula (*Elements of Applied Bifurcation
//! Theory*, Eq. 3.20). The same expressions with a singular E (a DDAE) are the limit `S → ∞` of
//! the DDE `E_S w' = F(w_t)`, `E_S = diag(I, 1/S)` (the artificial-stiffness model), so the
//! DDAE's l1 is the limit of the S-model's at rate O(1/S). `l1 < 0`: supercritical.

use crate::core::linalg::SmallLu;
use crate::delay::roots::{
    characteristic_roots, refine_root, DelayError, LinearDelaySystem, RootOptions, Spectrum,
};
use faer::c64;
use prv_model::{DelayAlgebraicSystem, DelayVectorField};

/// Second and third derivatives of the right-hand side at an equilibrium, in the joint argument
/// `(w(0), w(−τ_1), …, w(−τ_m))` (length `d(1 + m)`), real directions.
pub trait DelayDerivatives {
    /// State dimension d.
    fn dim(&self) -> usize;
    /// `out = B(u, v)` (length d).
    fn second(&self, u: &[f64], v: &[f64], out: &mut [f64]);
    /// `out = C(u, v, w)` (length d).
    fn third(&self, u: &[f64], v: &[f64], w: &[f64], out: &mut [f64]);
}

/// The derivatives of a DDE at the equilibrium `x` (all delayed states equal to x).
#[derive(Debug, Clone)]
pub struct DdeDerivatives<'a, S: ?Sized> {
    sys: &'a S,
    x: Vec<f64>,
    xd: Vec<f64>,
    p: Vec<f64>,
}

impl<'a, S: DelayVectorField + ?Sized> DdeDerivatives<'a, S> {
    /// At the equilibrium `x` for parameters `p`.
    pub fn new(sys: &'a S, x: &[f64], p: &[f64]) -> Self {
        let m = sys.n_delays();
        DdeDerivatives {
            sys,
            x: x.to_vec(),
            xd: (0..m).flat_map(|_| x.iter().copied()).collect(),
            p: p.to_vec(),
        }
    }
}

impl<S: DelayVectorField + ?Sized> DelayDerivatives for DdeDerivatives<'_, S> {
    fn dim(&self) -> usize {
        self.sys.dim()
    }
    fn second(&self, u: &[f64], v: &[f64], out: &mut [f64]) {
        self.sys
            .second_derivative(&self.x, &self.xd, &self.p, u, v, out)
    }
    fn third(&self, u: &[f64], v: &[f64], w: &[f64], out: &mut [f64]) {
        self.sys
            .third_derivative(&self.x, &self.xd, &self.p, [u, v, w], out)
    }
}

/// The derivatives of `F = (f, g)` of a DDAE at the equilibrium `w`.
#[derive(Debug, Clone)]
pub struct DdaeDerivatives<'a, S: ?Sized> {
    sys: &'a S,
    w: Vec<f64>,
    wd: Vec<f64>,
    p: Vec<f64>,
}

impl<'a, S: DelayAlgebraicSystem + ?Sized> DdaeDerivatives<'a, S> {
    /// At the equilibrium `w = (x, z)` for parameters `p`.
    pub fn new(sys: &'a S, w: &[f64], p: &[f64]) -> Self {
        let m = sys.n_delays();
        DdaeDerivatives {
            sys,
            w: w.to_vec(),
            wd: (0..m).flat_map(|_| w.iter().copied()).collect(),
            p: p.to_vec(),
        }
    }
}

impl<S: DelayAlgebraicSystem + ?Sized> DelayDerivatives for DdaeDerivatives<'_, S> {
    fn dim(&self) -> usize {
        self.sys.dim_differential() + self.sys.dim_algebraic()
    }
    fn second(&self, u: &[f64], v: &[f64], out: &mut [f64]) {
        self.sys
            .second_derivative(&self.w, &self.wd, &self.p, u, v, out)
    }
    fn third(&self, u: &[f64], v: &[f64], s: &[f64], out: &mut [f64]) {
        self.sys
            .third_derivative(&self.w, &self.wd, &self.p, [u, v, s], out)
    }
}

fn split(z: &[c64]) -> (Vec<f64>, Vec<f64>) {
    (
        z.iter().map(|v| v.re).collect(),
        z.iter().map(|v| v.im).collect(),
    )
}

/// `B(u, v)` for complex directions by bilinearity.
fn complex_second(nl: &dyn DelayDerivatives, u: &[c64], v: &[c64]) -> Vec<c64> {
    let d = nl.dim();
    let (ur, ui) = split(u);
    let (vr, vi) = split(v);
    let mut t = vec![0.0; d];
    let mut out = vec![c64::new(0.0, 0.0); d];
    for (a, b, f) in [
        (&ur, &vr, c64::new(1.0, 0.0)),
        (&ui, &vi, c64::new(-1.0, 0.0)),
        (&ur, &vi, c64::new(0.0, 1.0)),
        (&ui, &vr, c64::new(0.0, 1.0)),
    ] {
        nl.second(a, b, &mut t);
        for (o, x) in out.iter_mut().zip(&t) {
            *o += f * *x;
        }
    }
    out
}

/// `C(u, v, w)` for complex directions by trilinearity.
fn complex_third(nl: &dyn DelayDerivatives, u: &[c64], v: &[c64], w: &[c64]) -> Vec<c64> {
    let d = nl.dim();
    let parts = [split(u), split(v), split(w)];
    let mut t = vec![0.0; d];
    let mut out = vec![c64::new(0.0, 0.0); d];
    for bits in 0..8u32 {
        let pick = |k: usize| {
            if bits & (1 << k) == 0 {
                &parts[k].0
            } else {
                &parts[k].1
            }
        };
        let n_im = bits.count_ones();
        let f = match n_im % 4 {
            0 => c64::new(1.0, 0.0),
            1 => c64::new(0.0, 1.0),
            2 => c64::new(-1.0, 0.0),
            _ => c64::new(0.0, -1.0),
        };
        nl.third(pick(0), pick(1), pick(2), &mut t);
        for (o, x) in out.iter_mut().zip(&t) {
            *o += f * *x;
        }
    }
    out
}

/// The joint argument `(v, v e^{−λτ_1}, …)` of `θ ↦ v e^{λθ}`.
fn joint(v: &[c64], lambda: c64, delays: &[f64]) -> Vec<c64> {
    let mut out = v.to_vec();
    for &tau in delays {
        let e = (-lambda * tau).exp();
        out.extend(v.iter().map(|x| x * e));
    }
    out
}

fn matvec(a: &[c64], x: &[c64], d: usize) -> Vec<c64> {
    (0..d)
        .map(|i| (0..d).map(|j| a[i * d + j] * x[j]).sum())
        .collect()
}

fn vecmat(y: &[c64], a: &[c64], d: usize) -> Vec<c64> {
    (0..d)
        .map(|j| (0..d).map(|i| y[i] * a[i * d + j]).sum())
        .collect()
}

fn norm(x: &[c64]) -> f64 {
    x.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt()
}

/// Right and left null vectors of `Δ(iω)` with `‖q‖ = 1` (largest component real positive) and
/// `p Δ'(iω) q = 1`.
#[derive(Debug, Clone, PartialEq)]
pub struct DelayHopfEigenvectors {
    /// Right null vector q.
    pub q: Vec<c64>,
    /// Left null vector p (a row vector, no conjugation).
    pub p: Vec<c64>,
    /// `‖Δ(iω) q‖ / ‖Δ(iω)‖`-type relative residual of q.
    pub residual_q: f64,
    /// The same for p.
    pub residual_p: f64,
}

/// The eigenvectors at a root `λ` of the characteristic equation (by inverse iteration).
pub fn eigenvectors(
    sys: &LinearDelaySystem,
    lambda: c64,
) -> Result<DelayHopfEigenvectors, DelayError> {
    let d = sys.dim();
    let delta = sys.characteristic_matrix(lambda);
    let scale = delta
        .iter()
        .fold(0.0_f64, |a, v| a.max(v.norm()))
        .max(1e-300);
    let mut lu = SmallLu::factor(delta.clone(), d);
    lu.regularise();
    let mut q: Vec<c64> = (0..d)
        .map(|i| c64::new(1.0 + 0.1 * i as f64, 0.05 * i as f64))
        .collect();
    let mut p = q.clone();
    for _ in 0..3 {
        lu.solve(&mut q);
        let n = norm(&q);
        q.iter_mut().for_each(|v| *v /= n);
        lu.solve_transpose(&mut p);
        let n = norm(&p);
        p.iter_mut().for_each(|v| *v /= n);
    }
    if !q
        .iter()
        .chain(&p)
        .all(|v| v.re.is_finite() && v.im.is_finite())
    {
        return Err(DelayError::NonFinite {
            what: "Hopf eigenvectors",
        });
    }
    // phase: largest component of q real positive
    let big = q
        .iter()
        .copied()
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .unwrap_or(c64::new(1.0, 0.0));
    let ph = big.conj() / big.norm();
    q.iter_mut().for_each(|v| *v *= ph);
    let residual_q = norm(&matvec(&delta, &q, d)) / scale;
    let residual_p = norm(&vecmat(&p, &delta, d)) / scale;
    let dp = sys.characteristic_derivative(lambda);
    let s: c64 = vecmat(&p, &dp, d).iter().zip(&q).map(|(a, b)| a * b).sum();
    if s.norm() <= 1e-14 * norm(&p) * norm(&q) * dp.iter().fold(0.0_f64, |a, v| a.max(v.norm())) {
        return Err(DelayError::Singular {
            what: "p Δ'(λ) q (the root is not simple)",
            pivot_ratio: s.norm(),
        });
    }
    p.iter_mut().for_each(|v| *v /= s);
    Ok(DelayHopfEigenvectors {
        q,
        p,
        residual_q,
        residual_p,
    })
}

/// The first Lyapunov coefficient with its ingredients.
#[derive(Debug, Clone, PartialEq)]
pub struct LyapunovCoefficient {
    /// `c1` of the normal form `z' = iωz + c1 z|z|²` (for `p Δ' q = 1`).
    pub c1: c64,
    /// `l1 = Re c1 / ω`.
    pub l1: f64,
    /// The eigenvectors used.
    pub vectors: DelayHopfEigenvectors,
    /// Pivot ratio of Δ(0) (small: close to a fold–Hopf point).
    pub pivot_ratio_0: f64,
    /// Pivot ratio of Δ(2iω) (small: close to a 1:2 resonance).
    pub pivot_ratio_2: f64,
}

/// The first Lyapunov coefficient of the Hopf point at `λ = iω` (see the module docs).
pub fn first_lyapunov(
    sys: &LinearDelaySystem,
    omega: f64,
    nl: &dyn DelayDerivatives,
) -> Result<LyapunovCoefficient, DelayError> {
    let d = sys.dim();
    if nl.dim() != d {
        return Err(DelayError::Dimension {
            what: "derivatives",
            expected: d,
            got: nl.dim(),
        });
    }
    if !(omega.is_finite() && omega > 0.0) {
        return Err(DelayError::InvalidOption {
            name: "omega",
            reason: format!("{omega} is not positive"),
        });
    }
    let iw = c64::new(0.0, omega);
    let vectors = eigenvectors(sys, iw)?;
    let tau = sys.delays();
    let qj = joint(&vectors.q, iw, tau);
    let qbj: Vec<c64> = qj.iter().map(|v| v.conj()).collect();

    let solve = |lambda: c64, rhs: Vec<c64>, what: &'static str| {
        let lu = SmallLu::factor(sys.characteristic_matrix(lambda), d);
        let ratio = if lu.max_pivot > 0.0 {
            lu.min_pivot / lu.max_pivot
        } else {
            0.0
        };
        if ratio <= 1e-13 {
            return Err(DelayError::Singular {
                what,
                pivot_ratio: ratio,
            });
        }
        let mut x = rhs;
        lu.solve(&mut x);
        Ok((x, ratio))
    };
    let b20 = complex_second(nl, &qj, &qj);
    let (h20, r2) = solve(iw * 2.0, b20, "Δ(2iω) (1:2 resonance)")?;
    let b11 = complex_second(nl, &qj, &qbj);
    let (h11, r0) = solve(c64::new(0.0, 0.0), b11, "Δ(0) (a zero root)")?;
    let h20j = joint(&h20, iw * 2.0, tau);
    let h11j = joint(&h11, c64::new(0.0, 0.0), tau);
    let c = complex_third(nl, &qj, &qj, &qbj);
    let b1 = complex_second(nl, &qbj, &h20j);
    let b2 = complex_second(nl, &qj, &h11j);
    let c1: c64 = vectors
        .p
        .iter()
        .enumerate()
        .map(|(i, pi)| pi * (c[i] + b1[i] + 2.0 * b2[i]))
        .sum::<c64>()
        * 0.5;
    if !(c1.re.is_finite() && c1.im.is_finite()) {
        return Err(DelayError::NonFinite {
            what: "first Lyapunov coefficient",
        });
    }
    Ok(LyapunovCoefficient {
        c1,
        l1: c1.re / omega,
        vectors,
        pivot_ratio_0: r0,
        pivot_ratio_2: r2,
    })
}

/// Options of [`hopf_points`].
#[derive(Debug, Clone, PartialEq)]
pub struct HopfOptions {
    /// Options of the spectra at the grid points.
    pub roots: RootOptions,
    /// Roots with `Re λ ≥ −track_depth` at a grid point are tracked to the next one.
    pub track_depth: f64,
    /// Largest relative deviation `|λ − λ_pred| / max(1, |λ|)` accepted in one tracking step.
    pub track_tol: f64,
    /// Minimum tracking step as a fraction of the grid interval.
    pub min_substep: f64,
    /// Tolerance on the located parameter, relative to `max(1, |β|)`.
    pub parameter_tol: f64,
    /// Relative step of the central difference of Δ in the parameter.
    pub fd_step: f64,
    /// A full spectrum is computed every `spectrum_every` grid points (and at the last one);
    /// in between, the tracked roots are carried on by Newton continuation. At each spectrum
    /// the unstable-root count is checked against the located crossings (±2 each); on a
    /// mismatch the segment is redone with a spectrum at every grid point. 1: a spectrum at
    /// every grid point (the most conservative: it also sees a root that enters the tracked
    /// window and leaves the right half-plane again between two spectra, unseen by the count).
    /// Default 8: the tracked roots' crossings are located at every grid point all the same, and a
    /// spectrum costs ≈ 20× a tracking step (BENCHMARKS.md).
    pub spectrum_every: usize,
}

impl Default for HopfOptions {
    fn default() -> Self {
        HopfOptions {
            roots: RootOptions::default(),
            track_depth: 1.0,
            track_tol: 0.05,
            min_substep: 1e-6,
            parameter_tol: 1e-13,
            fd_step: 1e-6,
            spectrum_every: 8,
        }
    }
}

/// A located Hopf point.
#[derive(Debug, Clone, PartialEq)]
pub struct DelayHopfPoint {
    /// The parameter value.
    pub parameter: f64,
    /// The frequency ω.
    pub omega: f64,
    /// `|Re λ|` left at the located parameter.
    pub residual_re: f64,
    /// `Re dλ/dβ`: positive where the pair enters the right half-plane with growing β.
    pub crossing_speed: f64,
    /// Function evaluations (Newton solves) used by the location.
    pub evaluations: usize,
    /// The eigenvectors at the Hopf point.
    pub vectors: DelayHopfEigenvectors,
}

/// A family of linearisations in one parameter.
pub type Family<'a> = dyn Fn(f64) -> Result<LinearDelaySystem, DelayError> + 'a;

/// Tracks the root `lambda` of the family from `from` to `to` by Newton continuation with step
/// control. Returns the root at `to`.
pub fn track_root(
    family: &Family<'_>,
    lambda: c64,
    from: f64,
    to: f64,
    opts: &HopfOptions,
) -> Result<c64, DelayError> {
    let ro = &opts.roots;
    let total = to - from;
    let mut b = from;
    let mut lam = lambda;
    let mut slope = c64::new(0.0, 0.0);
    let mut h = total;
    while (to - b) * total.signum() > 0.0 {
        if h.abs() > (to - b).abs() {
            h = to - b;
        }
        let pred = lam + slope * h;
        let sys = family(b + h)?;
        let ok = refine_root(&sys, pred, ro.newton_tol, ro.max_newton)
            .ok()
            .filter(|r| (r.lambda - pred).norm() <= opts.track_tol * r.lambda.norm().max(1.0));
        match ok {
            Some(r) => {
                slope = (r.lambda - lam) / h;
                lam = r.lambda;
                b += h;
                h *= 1.5;
            }
            None => {
                h *= 0.5;
                if h.abs() < opts.min_substep * total.abs() {
                    return Err(DelayError::NewtonFailed {
                        what: "root tracking",
                        iterations: 0,
                        last_step: h,
                    });
                }
            }
        }
    }
    Ok(lam)
}

/// Locates `Re λ(β) = 0` between `a` (root `la`) and `b` (root `lb`), `Re la · Re lb < 0`.
fn locate(
    family: &Family<'_>,
    (a, la): (f64, c64),
    (b, lb): (f64, c64),
    opts: &HopfOptions,
) -> Result<(f64, c64, usize), DelayError> {
    let ro = &opts.roots;
    let (mut a, mut la, mut b, mut lb) = (a, la, b, lb);
    if la.re * lb.re > 0.0 {
        return Err(DelayError::NoCrossing { a, b });
    }
    let mut side = 0;
    let (mut fa, mut fb) = (la.re, lb.re);
    let mut evals = 0;
    for _ in 0..200 {
        if (b - a).abs() <= opts.parameter_tol * a.abs().max(1.0) {
            break;
        }
        let mut c = b - fb * (b - a) / (fb - fa);
        if !c.is_finite() || c <= a.min(b) || c >= a.max(b) {
            c = 0.5 * (a + b);
        }
        // start from the nearer end
        let start = if (c - a).abs() < (c - b).abs() {
            la + (lb - la) * ((c - a) / (b - a))
        } else {
            lb + (la - lb) * ((c - b) / (a - b))
        };
        let sys = family(c)?;
        let r = refine_root(&sys, start, ro.newton_tol, ro.max_newton)?;
        evals += 1;
        let fc = r.lambda.re;
        if fc == 0.0 {
            return Ok((c, r.lambda, evals));
        }
        if fc * fb < 0.0 {
            a = b;
            la = lb;
            fa = fb;
            b = c;
            lb = r.lambda;
            fb = fc;
            side = 0;
        } else {
            b = c;
            lb = r.lambda;
            fb = fc;
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        }
    }
    let (x, l) = if fa.abs() < fb.abs() {
        (a, la)
    } else {
        (b, lb)
    };
    Ok((x, l, evals))
}

/// The Hopf point near `(parameter, lambda)` with eigenvectors and crossing speed.
fn finish(
    family: &Family<'_>,
    parameter: f64,
    lambda: c64,
    evaluations: usize,
    opts: &HopfOptions,
) -> Result<DelayHopfPoint, DelayError> {
    let sys = family(parameter)?;
    let iw = c64::new(0.0, lambda.im);
    let vectors = eigenvectors(&sys, iw)?;
    let h = opts.fd_step * parameter.abs().max(1.0);
    let dp = family(parameter + h)?.characteristic_matrix(lambda);
    let dm = family(parameter - h)?.characteristic_matrix(lambda);
    let d = sys.dim();
    let db: Vec<c64> = dp
        .iter()
        .zip(&dm)
        .map(|(x, y)| (x - y) / (2.0 * h))
        .collect();
    let s: c64 = vecmat(&vectors.p, &db, d)
        .iter()
        .zip(&vectors.q)
        .map(|(a, b)| a * b)
        .sum();
    Ok(DelayHopfPoint {
        parameter,
        omega: lambda.im,
        residual_re: lambda.re.abs(),
        crossing_speed: -s.re,
        evaluations,
        vectors,
    })
}

/// All Hopf points of the family on the grid's range (see the module docs), sorted by parameter.
pub fn hopf_points(
    family: &Family<'_>,
    grid: &[f64],
    opts: &HopfOptions,
) -> Result<Vec<DelayHopfPoint>, DelayError> {
    if grid.len() < 2
        || grid
            .windows(2)
            .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
    {
        return Err(DelayError::InvalidOption {
            name: "grid",
            reason: "at least two strictly increasing values".into(),
        });
    }
    if opts.spectrum_every == 0 {
        return Err(DelayError::InvalidOption {
            name: "spectrum_every",
            reason: "must be at least 1".into(),
        });
    }
    let tracked_set = |spec: &Spectrum| -> Vec<c64> {
        spec.roots
            .iter()
            .map(|r| r.lambda)
            .filter(|l| l.im > 0.0 && l.re >= -opts.track_depth)
            .collect()
    };
    let mut out: Vec<DelayHopfPoint> = Vec::new();
    let mut spec = characteristic_roots(&family(grid[0])?, &opts.roots)?;
    let mut tracked = tracked_set(&spec);
    let mut count = spec.unstable_count;
    let mut seg_start = 0;
    let mut seg_points: Vec<DelayHopfPoint> = Vec::new();
    let mut net: i64 = 0;
    let last = grid.len() - 1;
    for i in 0..last {
        let (a, b) = (grid[i], grid[i + 1]);
        let mut next: Vec<c64> = Vec::with_capacity(tracked.len());
        for &l in &tracked {
            let lb = track_root(family, l, a, b, opts)?;
            if l.re * lb.re < 0.0 || lb.re == 0.0 {
                let (beta, lam, evals) = locate(family, (a, l), (b, lb), opts)?;
                let hp = finish(family, beta, lam, evals, opts)?;
                net += if hp.crossing_speed > 0.0 { 2 } else { -2 };
                seg_points.push(hp);
            }
            let sc = lb.norm().max(1.0);
            if lb.im > 0.0 && !next.iter().any(|x| (x - lb).norm() <= 1e-8 * sc) {
                next.push(lb);
            }
        }
        tracked = next;
        if (i + 1 - seg_start) % opts.spectrum_every == 0 || i + 1 == last {
            spec = characteristic_roots(&family(b)?, &opts.roots)?;
            let consistent = match (count, spec.unstable_count) {
                (Some(c0), Some(c1)) => c1 as i64 == c0 as i64 + net,
                _ => true,
            };
            if !consistent && opts.spectrum_every > 1 {
                // a root entered the tracked window unseen: redo the segment with a spectrum at
                // every grid point
                let fine = HopfOptions {
                    spectrum_every: 1,
                    ..opts.clone()
                };
                seg_points = hopf_points(family, &grid[seg_start..=i + 1], &fine)?;
            }
            for hp in seg_points.drain(..) {
                let dup = out.iter().any(|o| {
                    (o.parameter - hp.parameter).abs() <= 1e-9 * hp.parameter.abs().max(1.0)
                        && (o.omega - hp.omega).abs() <= 1e-9 * hp.omega.abs().max(1.0)
                });
                if !dup {
                    out.push(hp);
                }
            }
            tracked = tracked_set(&spec);
            count = spec.unstable_count;
            net = 0;
            seg_start = i + 1;
        }
    }
    out.sort_by(|x, y| x.parameter.total_cmp(&y.parameter));
    Ok(out)
}
