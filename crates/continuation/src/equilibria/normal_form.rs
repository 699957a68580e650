//! Hopf normal forms: the first and second Lyapunov coefficients by the invariant (projection)
//! formulas, and the eigenvalue derivative and cycle amplitude near a Hopf point.
//!
//! At an equilibrium x₀ with Jacobian A having eigenvalues ±iω (ω > 0), let
//! `A q = iω q`, `Aᵀ p = −iω p`, normalised by `⟨q, q⟩ = 1` and `⟨p, q⟩ = 1` with the Hermitian
//! product `⟨p, q⟩ = Σ p̄ᵢ qᵢ`. With the multilinear forms B, C, D, E of the Taylor expansion
//! `f(x₀ + ξ) = Aξ + B(ξ,ξ)/2 + C(ξ,ξ,ξ)/6 + D(ξ,ξ,ξ,ξ)/24 + E(ξ,ξ,ξ,ξ,ξ)/120 + …` the restriction
//! to the centre manifold `ξ = zq + z̄q̄ + Σ h_jk z^j z̄^k/(j!k!)` has the normal form
//! `ż = iωz + G21 z|z|²/2 + G32 z|z|⁴/12 + …` (Kuznetsov, *Elements of Applied Bifurcation
//! Theory*, 3rd ed., §3.5, §8.7.2 and §10.2; Kuznetsov 1999, *SIAM J. Numer. Anal.* 36):
//!
//! ```text
//! h20 = (2iω − A)⁻¹ B(q,q),      h11 = −A⁻¹ B(q,q̄),
//! G21 = ⟨p, C(q,q,q̄) + B(q̄,h20) + 2B(q,h11)⟩,
//! l1  = Re G21 / (2ω)
//!     = (1/2ω) Re[⟨p,C(q,q,q̄)⟩ − 2⟨p,B(q,A⁻¹B(q,q̄))⟩ + ⟨p,B(q̄,(2iω − A)⁻¹B(q,q))⟩].
//! ```
//!
//! l1 < 0: supercritical (a stable cycle), l1 > 0: subcritical. At l1 = 0 (a Bautin point) the
//! second coefficient is `l2 = Re G32 / (12ω)`, with
//!
//! ```text
//! h30 = (3iω − A)⁻¹ [C(q,q,q) + 3B(q,h20)]
//! h21 = (iω − A)^INV [C(q,q,q̄) + B(q̄,h20) + 2B(q,h11) − G21 q]      (⟨p, h21⟩ = 0)
//! h31 = (2iω − A)⁻¹ [D(q,q,q,q̄) + 3C(q,q,h11) + 3C(q,q̄,h20) + 3B(h20,h11) + B(q̄,h30)
//!                    + 3B(q,h21) − 3G21 h20]
//! h22 = −A⁻¹ [D(q,q,q̄,q̄) + 4C(q,q̄,h11) + C(q̄,q̄,h20) + C(q,q,h̄20) + 2B(h11,h11)
//!             + 2B(q,h̄21) + 2B(q̄,h21) + B(h̄20,h20) − 2(G21 + Ḡ21) h11]
//! G32 = ⟨p, E(q,q,q,q̄,q̄) + D(q,q,q,h̄20) + 3D(q,q̄,q̄,h20) + 6D(q,q,q̄,h11) + C(q̄,q̄,h30)
//!          + 3C(q,q,h̄21) + 6C(q,q̄,h21) + 3C(q,h̄20,h20) + 6C(q,h11,h11) + 6C(q̄,h20,h11)
//!          + 2B(q̄,h31) + 3B(q,h22) + B(h̄20,h30) + 3B(h̄21,h20) + 6B(h11,h21)⟩
//! ```
//!
//! (the corrections `−3G21 h20`, `−2(G21 + Ḡ21)h11` come from the cubic normal-form term in the
//! homological equations at z³z̄ and z²z̄²; they do not enter G32 at l1 = 0 except through h31).
//! `(iω − A)^INV` is the bordered inverse that returns the solution orthogonal to p. Complex
//! arguments are handled by multilinearity: a k-linear real form is evaluated on the 2^k
//! combinations of real and imaginary parts.
//!
//! With these normalisations, for `ż = iωz + c₁z|z|² + …` written in `z = x + iy` on the plane
//! (Euclidean coordinates), `q = (1, −i)/√2` and `l1 = 2 Re c₁/ω`, `l2 = 4 Re c₂/ω`.
//!
//! Near a Hopf point at parameter α₀ where the critical eigenvalue is `μ(α) + iω(α)`, the cycle
//! of the truncated normal form `ṙ = μ r + ω l1 r³` has radius
//! `r ≈ sqrt(−μ'(α₀)(α − α₀) / (ω l1))` (Eq 21 of the paper with its square root restored;
//! `ω l1 = Re c₁` is the paper's Δ for this normalisation), and
//! `x(t) ≈ x₀ + 2 r Re(q e^{iωt})`.

use crate::core::error::ContinuationError;
use crate::core::linalg::{cdot, eigen, solve_shifted, Lu};
use num_complex::Complex64;
use prv_model::finite_difference::mixed_derivative;
use prv_model::VectorField;

/// Type of a Hopf bifurcation, from the sign of l1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum HopfKind {
    /// l1 < 0: a stable cycle emerges on the unstable side.
    Supercritical,
    /// l1 > 0: an unstable cycle exists on the stable side.
    Subcritical,
    /// l1 = 0 to working precision (a Bautin point).
    Degenerate,
}

impl HopfKind {
    /// Classifies by the sign of l1; |l1| ≤ `tol` is degenerate.
    pub fn from_l1(l1: f64, tol: f64) -> Self {
        if l1.abs() <= tol {
            HopfKind::Degenerate
        } else if l1 < 0.0 {
            HopfKind::Supercritical
        } else {
            HopfKind::Subcritical
        }
    }

    /// "supercritical", "subcritical" or "degenerate".
    pub fn as_str(&self) -> &'static str {
        match self {
            HopfKind::Supercritical => "supercritical",
            HopfKind::Subcritical => "subcritical",
            HopfKind::Degenerate => "degenerate",
        }
    }
}

/// The critical eigenvectors at a Hopf point.
#[derive(Debug, Clone, PartialEq)]
pub struct HopfEigenvectors {
    /// The frequency ω > 0 (imaginary part of the critical eigenvalue).
    pub omega: f64,
    /// Real part of the critical eigenvalue (≈ 0 at a Hopf point; a diagnostic).
    pub real_part: f64,
    /// `A q = iω q`, ⟨q, q⟩ = 1.
    pub q: Vec<Complex64>,
    /// `Aᵀ p = −iω p`, ⟨p, q⟩ = 1.
    pub p: Vec<Complex64>,
    /// The Jacobian A (row-major).
    pub jacobian: Vec<f64>,
}

/// The first Lyapunov coefficient and its ingredients.
#[derive(Debug, Clone, PartialEq)]
pub struct HopfNormalForm {
    /// Eigenvectors and frequency.
    pub eig: HopfEigenvectors,
    /// G21 (so that `c₁ = G21/2`).
    pub g21: Complex64,
    /// `l1 = Re G21 / (2ω)`.
    pub l1: f64,
    /// Sub- or supercritical.
    pub kind: HopfKind,
    /// h20 = (2iω − A)⁻¹B(q,q).
    pub h20: Vec<Complex64>,
    /// h11 = −A⁻¹B(q,q̄).
    pub h11: Vec<Complex64>,
}

/// Evaluates a real k-linear form on complex arguments by multilinearity.
fn complex_form<F>(n: usize, args: &[&[Complex64]], mut form: F) -> Vec<Complex64>
where
    F: FnMut(&[&[f64]], &mut [f64]),
{
    let k = args.len();
    let parts: Vec<[Vec<f64>; 2]> = args
        .iter()
        .map(|a| {
            [
                a.iter().map(|z| z.re).collect(),
                a.iter().map(|z| z.im).collect(),
            ]
        })
        .collect();
    let mut out = vec![Complex64::new(0.0, 0.0); n];
    let mut buf = vec![0.0; n];
    for mask in 0..(1u32 << k) {
        let imag = mask.count_ones();
        let factor = match imag % 4 {
            0 => Complex64::new(1.0, 0.0),
            1 => Complex64::new(0.0, 1.0),
            2 => Complex64::new(-1.0, 0.0),
            _ => Complex64::new(0.0, -1.0),
        };
        let sel: Vec<&[f64]> = (0..k)
            .map(|j| parts[j][((mask >> j) & 1) as usize].as_slice())
            .collect();
        if sel.iter().all(|v| v.iter().all(|x| *x == 0.0)) {
            continue;
        }
        form(&sel, &mut buf);
        for (o, b) in out.iter_mut().zip(&buf) {
            *o += factor * b;
        }
    }
    out
}

/// `B(u, v)` for complex u, v.
pub fn complex_b<M: VectorField + ?Sized>(
    m: &M,
    x: &[f64],
    p: &[f64],
    u: &[Complex64],
    v: &[Complex64],
) -> Vec<Complex64> {
    complex_form(m.dim(), &[u, v], |a, o| {
        m.second_derivative(x, p, a[0], a[1], o)
    })
}

/// `C(u, v, w)` for complex u, v, w.
pub fn complex_c<M: VectorField + ?Sized>(
    m: &M,
    x: &[f64],
    p: &[f64],
    u: &[Complex64],
    v: &[Complex64],
    w: &[Complex64],
) -> Vec<Complex64> {
    complex_form(m.dim(), &[u, v, w], |a, o| {
        m.third_derivative(x, p, a[0], a[1], a[2], o)
    })
}

/// Fourth and fifth directional derivatives, needed by the second Lyapunov coefficient.
///
/// Models that know them implement this trait; [`FiniteDifferenceHigher`] provides them for any
/// [`VectorField`] by differencing its third derivative.
pub trait HigherDerivatives {
    /// `D(u, v, w, z)_i = Σ ∂⁴f_i/∂x_j∂x_k∂x_l∂x_m u_j v_k w_l z_m` for the directions
    /// `[u, v, w, z]`.
    fn fourth_derivative(&self, x: &[f64], p: &[f64], directions: [&[f64]; 4], out: &mut [f64]);
    /// `E(u, v, w, y, z)`, the fifth directional derivative, for the directions
    /// `[u, v, w, y, z]`.
    fn fifth_derivative(&self, x: &[f64], p: &[f64], directions: [&[f64]; 5], out: &mut [f64]);
}

/// D and E of a [`VectorField`] by central differences of its third derivative:
/// `D(u,v,w,z) = [C(x + hẑ) − C(x − hẑ)](u,v,w) ‖z‖∞/(2h)` with `h = ε^{1/3}·max(1, ‖x‖∞)` and
/// the four-point mixed difference of C for E with `h = ε^{1/4}·max(1, ‖x‖∞)`. With an analytic
/// C the errors are about 1e-10 (D) and 1e-8 (E) relative.
#[derive(Debug, Clone, Copy)]
pub struct FiniteDifferenceHigher<'a, M: ?Sized>(pub &'a M);

impl<M: VectorField + ?Sized> HigherDerivatives for FiniteDifferenceHigher<'_, M> {
    fn fourth_derivative(&self, x: &[f64], p: &[f64], [u, v, w, z]: [&[f64]; 4], out: &mut [f64]) {
        mixed_derivative(
            |y, o| self.0.third_derivative(y, p, u, v, w, o),
            x,
            &[z],
            out,
        );
    }

    fn fifth_derivative(
        &self,
        x: &[f64],
        p: &[f64],
        [u, v, w, a, b]: [&[f64]; 5],
        out: &mut [f64],
    ) {
        mixed_derivative(
            |y, o| self.0.third_derivative(y, p, u, v, w, o),
            x,
            &[a, b],
            out,
        );
    }
}

/// D and E of a [`VectorField`] directly from its right-hand side, by the 2^k-point mixed central
/// difference `Σ_{s ∈ {±1}^k} s₁⋯s_k f(x + h Σ s_i û_i) / (2h)^k · Π‖u_i‖∞` with the step
/// `h = ε^{1/(k+2)} · max(1, ‖x‖∞)` that balances its O(h²) truncation against rounding. Use it
/// when the third derivative is itself a finite difference (differencing a difference loses too
/// much); with an analytic C prefer [`FiniteDifferenceHigher`]. The large steps make it
/// truncation-limited: measured l2 errors are 1e-9 relative on the Bautin normal form (a quintic,
/// for which the stencils are exact) but 1.4e-3 at the valve's Bautin point (against exact
/// derivatives), where differencing the analytic C gives 3e-7.
#[derive(Debug, Clone, Copy)]
pub struct RhsFiniteDifferenceHigher<'a, M: ?Sized>(pub &'a M);

impl<M: VectorField + ?Sized> HigherDerivatives for RhsFiniteDifferenceHigher<'_, M> {
    fn fourth_derivative(&self, x: &[f64], p: &[f64], [u, v, w, z]: [&[f64]; 4], out: &mut [f64]) {
        mixed_derivative(|y, o| self.0.rhs(y, p, o), x, &[u, v, w, z], out)
    }

    fn fifth_derivative(
        &self,
        x: &[f64],
        p: &[f64],
        [u, v, w, a, b]: [&[f64]; 5],
        out: &mut [f64],
    ) {
        mixed_derivative(|y, o| self.0.rhs(y, p, o), x, &[u, v, w, a, b], out)
    }
}

/// The critical eigenvectors at a (near-)Hopf equilibrium `x` of `model` at parameters `p`:
/// the eigenvalue with positive imaginary part closest to the imaginary axis.
pub fn hopf_eigenvectors<M: VectorField + ?Sized>(
    model: &M,
    x: &[f64],
    p: &[f64],
) -> Result<HopfEigenvectors, ContinuationError> {
    let n = model.dim();
    let mut a = vec![0.0; n * n];
    model.jacobian(x, p, &mut a);
    let (vals, vecs) = eigen(&a, n)?;
    let amax = vals.iter().fold(1e-300_f64, |m, z| m.max(z.norm()));
    let pick = vals
        .iter()
        .enumerate()
        .filter(|(_, z)| z.im > 1e-10 * amax)
        .min_by(|x, y| x.1.re.abs().total_cmp(&y.1.re.abs()));
    let (i, lam) = match pick {
        Some((i, z)) => (i, *z),
        None => {
            let z = vals
                .iter()
                .min_by(|x, y| x.re.abs().total_cmp(&y.re.abs()))
                .copied()
                .unwrap_or_default();
            return Err(ContinuationError::NotHopf { re: z.re, im: z.im });
        }
    };
    let mut q = vecs[i].clone();
    // transpose for the adjoint eigenvector
    let at: Vec<f64> = (0..n * n).map(|k| a[(k % n) * n + k / n]).collect();
    let (tvals, tvecs) = eigen(&at, n)?;
    let j = (0..n)
        .min_by(|&x, &y| {
            (tvals[x] - lam.conj())
                .norm()
                .total_cmp(&(tvals[y] - lam.conj()).norm())
        })
        .ok_or(ContinuationError::EigenFailed { size: n })?;
    let mut pv = tvecs[j].clone();
    let nq = cdot(&q, &q).re.sqrt();
    q.iter_mut().for_each(|z| *z /= nq);
    let pq = cdot(&pv, &q);
    if pq.norm() < 1e-12 {
        return Err(ContinuationError::SingularMatrix {
            what: "⟨p, q⟩ of the Hopf eigenvectors",
            size: n,
            pivot_ratio: pq.norm(),
        });
    }
    let c = Complex64::new(1.0, 0.0) / pq.conj();
    pv.iter_mut().for_each(|z| *z *= c);
    Ok(HopfEigenvectors {
        omega: lam.im,
        real_part: lam.re,
        q,
        p: pv,
        jacobian: a,
    })
}

fn real_solve(
    a: &[f64],
    n: usize,
    b: &[Complex64],
    what: &'static str,
) -> Result<Vec<Complex64>, ContinuationError> {
    let lu = Lu::new(a, n, what)?;
    let re = lu.solve(&b.iter().map(|z| z.re).collect::<Vec<_>>());
    let im = lu.solve(&b.iter().map(|z| z.im).collect::<Vec<_>>());
    Ok(re
        .into_iter()
        .zip(im)
        .map(|(r, i)| Complex64::new(r, i))
        .collect())
}

fn conj(v: &[Complex64]) -> Vec<Complex64> {
    v.iter().map(|z| z.conj()).collect()
}

/// The first Lyapunov coefficient at the Hopf equilibrium `x` of `model` at parameters `p`,
/// by Kuznetsov's invariant formula with the model's second and third derivatives.
pub fn first_lyapunov<M: VectorField + ?Sized>(
    model: &M,
    x: &[f64],
    p: &[f64],
) -> Result<HopfNormalForm, ContinuationError> {
    let eig = hopf_eigenvectors(model, x, p)?;
    let n = model.dim();
    let (q, pv, w) = (&eig.q, &eig.p, eig.omega);
    let qb = conj(q);
    let bqq = complex_b(model, x, p, q, q);
    let bqqb = complex_b(model, x, p, q, &qb);
    let h20 = solve_shifted(
        &eig.jacobian,
        n,
        Complex64::new(0.0, 2.0 * w),
        &bqq,
        "A − 2iωI",
    )?
    .into_iter()
    .map(|z| -z)
    .collect::<Vec<_>>();
    let h11: Vec<Complex64> = real_solve(&eig.jacobian, n, &bqqb, "Jacobian at the Hopf point")?
        .into_iter()
        .map(|z| -z)
        .collect();
    let cqqqb = complex_c(model, x, p, q, q, &qb);
    let b1 = complex_b(model, x, p, &qb, &h20);
    let b2 = complex_b(model, x, p, q, &h11);
    let rhs: Vec<Complex64> = (0..n).map(|i| cqqqb[i] + b1[i] + 2.0 * b2[i]).collect();
    let g21 = cdot(pv, &rhs);
    let l1 = g21.re / (2.0 * w);
    if !l1.is_finite() {
        return Err(ContinuationError::NonFinite {
            quantity: "first Lyapunov coefficient",
            at: x.to_vec(),
        });
    }
    let tol = 1e-14 * (1.0 + g21.norm() / w);
    Ok(HopfNormalForm {
        eig,
        g21,
        l1,
        kind: HopfKind::from_l1(l1, tol),
        h20,
        h11,
    })
}

/// The second Lyapunov coefficient and its diagnostics.
#[derive(Debug, Clone, PartialEq)]
pub struct SecondLyapunov {
    /// The first-order normal form at the point (its l1 should be ≈ 0).
    pub first: HopfNormalForm,
    /// G32 (so that `c₂ = G32/12`).
    pub g32: Complex64,
    /// `l2 = Re G32 / (12ω)`.
    pub l2: f64,
}

/// The second Lyapunov coefficient at a Bautin point (l1 = 0), with D and E from `higher`.
pub fn second_lyapunov<M: VectorField + ?Sized, H: HigherDerivatives + ?Sized>(
    model: &M,
    higher: &H,
    x: &[f64],
    p: &[f64],
) -> Result<SecondLyapunov, ContinuationError> {
    let first = first_lyapunov(model, x, p)?;
    let n = model.dim();
    let a = &first.eig.jacobian;
    let (q, pv, w) = (&first.eig.q, &first.eig.p, first.eig.omega);
    let qb = conj(q);
    let (h20, h11, g21) = (&first.h20, &first.h11, first.g21);
    let h02 = conj(h20);
    let b = |u: &[Complex64], v: &[Complex64]| complex_b(model, x, p, u, v);
    let c = |u: &[Complex64], v: &[Complex64], z: &[Complex64]| complex_c(model, x, p, u, v, z);
    let d = |u: &[Complex64], v: &[Complex64], y: &[Complex64], z: &[Complex64]| {
        complex_form(n, &[u, v, y, z], |r, o| {
            higher.fourth_derivative(x, p, [r[0], r[1], r[2], r[3]], o)
        })
    };
    let e =
        |u: &[Complex64], v: &[Complex64], y: &[Complex64], z: &[Complex64], s: &[Complex64]| {
            complex_form(n, &[u, v, y, z, s], |r, o| {
                higher.fifth_derivative(x, p, [r[0], r[1], r[2], r[3], r[4]], o)
            })
        };
    let comb = |terms: &[(f64, Vec<Complex64>)]| -> Vec<Complex64> {
        (0..n)
            .map(|i| terms.iter().map(|(k, v)| *k * v[i]).sum())
            .collect()
    };
    // h30 = (3iω − A)⁻¹ [C(q,q,q) + 3B(q,h20)]
    let r30 = comb(&[(1.0, c(q, q, q)), (3.0, b(q, h20))]);
    let h30: Vec<Complex64> = solve_shifted(a, n, Complex64::new(0.0, 3.0 * w), &r30, "A − 3iωI")?
        .into_iter()
        .map(|z| -z)
        .collect();
    // h21: bordered solve of (iω − A) h = r − G21 q, ⟨p, h⟩ = 0
    let r21: Vec<Complex64> = {
        let base = comb(&[(1.0, c(q, q, &qb)), (1.0, b(&qb, h20)), (2.0, b(q, h11))]);
        (0..n).map(|i| base[i] - g21 * q[i]).collect()
    };
    let nb = n + 1;
    let mut m = vec![Complex64::new(0.0, 0.0); nb * nb];
    for i in 0..n {
        for j in 0..n {
            m[i * nb + j] = Complex64::new(-a[i * n + j], 0.0);
        }
        m[i * nb + i] += Complex64::new(0.0, w);
        m[i * nb + n] = q[i];
        m[n * nb + i] = pv[i].conj();
    }
    let mut rb = r21.clone();
    rb.push(Complex64::new(0.0, 0.0));
    let sol = Lu::new_complex(&m, nb, "bordered iω − A")?.solve_complex(&rb);
    let h21: Vec<Complex64> = sol[..n].to_vec();
    let h12 = conj(&h21);
    // h31 = (2iω − A)⁻¹ [...]
    let r31 = comb(&[
        (1.0, d(q, q, q, &qb)),
        (3.0, c(q, q, h11)),
        (3.0, c(q, &qb, h20)),
        (3.0, b(h20, h11)),
        (1.0, b(&qb, &h30)),
        (3.0, b(q, &h21)),
    ]);
    let r31: Vec<Complex64> = (0..n).map(|i| r31[i] - 3.0 * g21 * h20[i]).collect();
    let h31: Vec<Complex64> = solve_shifted(a, n, Complex64::new(0.0, 2.0 * w), &r31, "A − 2iωI")?
        .into_iter()
        .map(|z| -z)
        .collect();
    // h22 = −A⁻¹ [...]
    let r22 = comb(&[
        (1.0, d(q, q, &qb, &qb)),
        (4.0, c(q, &qb, h11)),
        (1.0, c(&qb, &qb, h20)),
        (1.0, c(q, q, &h02)),
        (2.0, b(h11, h11)),
        (2.0, b(q, &h12)),
        (2.0, b(&qb, &h21)),
        (1.0, b(&h02, h20)),
    ]);
    let corr = 2.0 * (g21 + g21.conj());
    let r22: Vec<Complex64> = (0..n).map(|i| r22[i] - corr * h11[i]).collect();
    let h22: Vec<Complex64> = real_solve(a, n, &r22, "Jacobian at the Bautin point")?
        .into_iter()
        .map(|z| -z)
        .collect();
    let r32 = comb(&[
        (1.0, e(q, q, q, &qb, &qb)),
        (1.0, d(q, q, q, &h02)),
        (3.0, d(q, &qb, &qb, h20)),
        (6.0, d(q, q, &qb, h11)),
        (1.0, c(&qb, &qb, &h30)),
        (3.0, c(q, q, &h12)),
        (6.0, c(q, &qb, &h21)),
        (3.0, c(q, &h02, h20)),
        (6.0, c(q, h11, h11)),
        (6.0, c(&qb, h20, h11)),
        (2.0, b(&qb, &h31)),
        (3.0, b(q, &h22)),
        (1.0, b(&h02, &h30)),
        (3.0, b(&h12, h20)),
        (6.0, b(h11, &h21)),
    ]);
    let g32 = cdot(pv, &r32);
    let l2 = g32.re / (12.0 * w);
    if !l2.is_finite() {
        return Err(ContinuationError::NonFinite {
            quantity: "second Lyapunov coefficient",
            at: x.to_vec(),
        });
    }
    Ok(SecondLyapunov { first, g32, l2 })
}

/// Derivative `dλ/dα` of the critical eigenvalue along the equilibrium branch in parameter
/// `index`: `λ' = ⟨p, (A_x ẋ + A_α) q⟩ = ⟨p, B(q, ẋ) + A_α q⟩` with `ẋ = −F_x⁻¹ F_α`
/// (the eigenvalue derivative with ⟨p, q⟩ = 1). `A_α` by central differences of the Jacobian.
pub fn eigenvalue_derivative<M: VectorField + ?Sized>(
    model: &M,
    x: &[f64],
    p: &[f64],
    index: usize,
    eig: &HopfEigenvectors,
) -> Result<Complex64, ContinuationError> {
    let n = model.dim();
    let np = p.len();
    if index >= np {
        return Err(ContinuationError::InvalidInput(format!(
            "parameter index {index} ≥ {np}"
        )));
    }
    let mut fp = vec![0.0; n * np];
    model.param_jacobian(x, p, &mut fp);
    let fa: Vec<f64> = (0..n).map(|i| -fp[i * np + index]).collect();
    let xdot = Lu::new(&eig.jacobian, n, "Jacobian at the Hopf point")?.solve(&fa);
    let xdc: Vec<Complex64> = xdot.iter().map(|v| Complex64::new(*v, 0.0)).collect();
    let bq = complex_b(model, x, p, &eig.q, &xdc);
    let h = f64::EPSILON.cbrt() * p[index].abs().max(1.0);
    let (mut jp, mut jm) = (vec![0.0; n * n], vec![0.0; n * n]);
    let mut pp = p.to_vec();
    pp[index] = p[index] + h;
    model.jacobian(x, &pp, &mut jp);
    pp[index] = p[index] - h;
    model.jacobian(x, &pp, &mut jm);
    let aq: Vec<Complex64> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| eig.q[j] * ((jp[i * n + j] - jm[i * n + j]) / (2.0 * h)))
                .sum()
        })
        .collect();
    let v: Vec<Complex64> = (0..n).map(|i| bq[i] + aq[i]).collect();
    Ok(cdot(&eig.p, &v))
}

/// The Hopf normal form along a one-parameter family, with the predicted cycle amplitude.
#[derive(Debug, Clone, PartialEq)]
pub struct HopfAnalysis {
    /// The normal form at the point.
    pub normal_form: HopfNormalForm,
    /// `dλ/dα` of the critical eigenvalue along the equilibrium branch.
    pub eigenvalue_derivative: Complex64,
    /// `κ = sqrt(|μ'(α₀) / (ω l1)|)`: the radius `r ≈ κ sqrt(|α − α₀|)` of the cycle of
    /// `x(t) ≈ x₀ + 2 r Re(q e^{iωt})` on the side where it exists.
    pub amplitude_coefficient: f64,
    /// The side `sign(α − α₀)` on which the cycle exists: `sign(−μ'/l1)`.
    pub cycle_side: f64,
}

/// l1, λ' and the amplitude coefficient of Eq 21 at a Hopf point of the family in parameter
/// `index`.
pub fn hopf_analysis<M: VectorField + ?Sized>(
    model: &M,
    x: &[f64],
    p: &[f64],
    index: usize,
) -> Result<HopfAnalysis, ContinuationError> {
    let normal_form = first_lyapunov(model, x, p)?;
    let d = eigenvalue_derivative(model, x, p, index, &normal_form.eig)?;
    let rc1 = normal_form.eig.omega * normal_form.l1;
    let amplitude_coefficient = (d.re / rc1).abs().sqrt();
    let cycle_side = (-d.re / normal_form.l1).signum();
    Ok(HopfAnalysis {
        normal_form,
        eigenvalue_derivative: d,
        amplitude_coefficient,
        cycle_side,
    })
}
