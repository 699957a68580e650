//! The test functions shared by the cycle problems (ODE and delay): fold of cycles (LPC), period
//! doubling (PD), Neimark–Sacker (NS) and grazing (GR), and the shared cycle trait
//! [`CycleCollocation`] whose default methods make a cycle discretisation a
//! [`ContinuationProblem`].

use super::orbit::{Mesh, PeriodicOrbit};
use super::problem::GrazingFn;
use crate::core::error::ContinuationError;
use crate::core::palc::ContinuationProblem;
use num_complex::Complex64;

/// The non-trivial multipliers.
pub fn nontrivial(ev: &[Complex64], trivial: usize) -> Vec<Complex64> {
    ev.iter()
        .enumerate()
        .filter(|(i, _)| *i != trivial)
        .map(|(_, z)| *z)
        .collect()
}

/// The period-doubling test function of the non-trivial multipliers, `Re ∏ (μᵢ + 1)` (zero
/// where a multiplier passes through −1).
pub fn period_doubling_test(nz: &[Complex64]) -> f64 {
    nz.iter()
        .fold(Complex64::new(1.0, 0.0), |acc, z| acc * (z + 1.0))
        .re
}

/// The Neimark–Sacker test function, `Re ∏_{i<j} (μᵢ μⱼ − 1)` (zero where a pair's product
/// is 1, i.e. a complex pair on the unit circle — or a neutral saddle, see
/// [`has_unit_circle_pair`]).
pub fn neimark_sacker_test(nz: &[Complex64]) -> f64 {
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
pub fn has_unit_circle_pair(nz: &[Complex64]) -> bool {
    nz.iter()
        .any(|z| z.im.abs() > 1e-8 && (z.norm() - 1.0).abs() < 1e-4)
}

/// A collocation discretisation of periodic orbits with the period and one parameter free
/// ([`crate::CycleProblem`], [`crate::DelayCycleProblem`]): the shared cycle trait. Its required
/// methods are the discretisation (residual, Jacobian, structured bordered solve, packing, Floquet
/// multipliers); its default methods are what the cycle problems share — the free components
/// `(α, T)`, the equation count and the cycle test functions — and through them every
/// `CycleCollocation` is a [`ContinuationProblem`] (the blanket impl below) that the segmented
/// branch driver of [`crate::cycles::branch`] continues.
///
/// Unknowns `u = (c·x, T, α)`: the scaled states, then T at [`CycleCollocation::period_index`],
/// then α. Test functions (Kuznetsov, *Elements*, §10.3.2; Doedel's AUTO notes):
/// * `LPC`: the α-component of the unit tangent (a fold of cycles);
/// * `PD`: `Re Π (μ_i + 1)` over the non-trivial multipliers ([`period_doubling_test`]);
/// * `NS`: `Re Π_{i<j} (μ_i μ_j − 1)` over the non-trivial multipliers
///   ([`neimark_sacker_test`]; real neutral saddles are rejected by [`has_unit_circle_pair`]);
/// * `GR` (with a grazing function g): `min_t g(x(t))`.
pub trait CycleCollocation: Sync + Sized {
    /// The same problem (system, parameters, free parameter, grazing function, nodes) on the mesh
    /// of `reference`, which becomes the phase reference.
    fn with_reference(&self, reference: &PeriodicOrbit) -> Result<Self, ContinuationError>;

    /// [`CycleCollocation::with_reference`] for a problem no longer needed, which may hand its
    /// workspaces on (the default builds new ones).
    fn into_reference(self, reference: &PeriodicOrbit) -> Result<Self, ContinuationError> {
        self.with_reference(reference)
    }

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

    /// `G(u)`: the collocation, periodicity and phase rows (length `period_index() + 1`).
    fn collocation_residual(&self, u: &[f64], out: &mut [f64]) -> Result<(), ContinuationError>;

    /// The dense Jacobian `G_u(u)` (row-major, `period_index() + 1` rows of length
    /// `period_index() + 2`), for small problems and tests.
    fn collocation_jacobian(&self, u: &[f64], out: &mut [f64]) -> Result<(), ContinuationError>;

    /// Solves the bordered Newton system `[G_u(v); borderᵀ] x = rhs` with the problem's
    /// structured solver (condensation, sparse LU).
    fn structured_solve(
        &self,
        v: &[f64],
        border: &[f64],
        rhs: &[f64],
    ) -> Result<Vec<f64>, ContinuationError>;

    /// A chord step: `[G_u(v); borderᵀ] x = rhs` solved with the factors kept by the last
    /// [`CycleCollocation::structured_solve`], if that was at `(v, border)`. `None` (the
    /// default: no factors kept) makes the corrector factor again.
    fn structured_resolve(
        &self,
        _v: &[f64],
        _border: &[f64],
        _rhs: &[f64],
    ) -> Option<Result<Vec<f64>, ContinuationError>> {
        None
    }

    /// The weights of the arclength inner product
    /// ([`ContinuationProblem::arclength_weights`]); `None` (the default) is the Euclidean
    /// product of the unknowns.
    fn cycle_arclength_weights(&self) -> Option<&[f64]> {
        None
    }

    /// Number of equations: the states, the phase condition (`period_index() + 1`).
    fn cycle_equations(&self) -> usize {
        self.period_index() + 1
    }

    /// The free components `(α, T)` of u (α first: reported and bounded).
    fn cycle_parameter_components(&self) -> Vec<usize> {
        let nx = self.period_index();
        vec![nx + 1, nx]
    }

    /// The names of the cycle test functions: `LPC`, `PD`, `NS`, and `GR` with a grazing
    /// function.
    fn cycle_test_names(&self) -> Vec<&'static str> {
        let mut v = vec!["LPC", "PD", "NS"];
        if self.grazing_fn().is_some() {
            v.push("GR");
        }
        v
    }

    /// The cycle test functions at u with unit tangent t: the α-component of t,
    /// [`period_doubling_test`] and [`neimark_sacker_test`] of the non-trivial multipliers and
    /// `min_t g(x(t))` with a grazing function g.
    fn cycle_test_functions(
        &self,
        u: &[f64],
        t: &[f64],
        out: &mut [f64],
    ) -> Result<(), ContinuationError> {
        out[0] = t[self.period_index() + 1];
        let (ev, tr) = self.floquet(u)?;
        let nz = nontrivial(&ev, tr);
        out[1] = period_doubling_test(&nz);
        out[2] = neimark_sacker_test(&nz);
        if let Some(g) = self.grazing_fn() {
            out[3] = self.unpack_orbit(u).minimum(g).0;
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
    fn cycle_accept_zero(&self, k: usize, u: &[f64]) -> bool {
        if k != 2 {
            return true;
        }
        match self.floquet(u) {
            Ok((ev, tr)) => has_unit_circle_pair(&nontrivial(&ev, tr)),
            Err(_) => false,
        }
    }
}

/// Every cycle discretisation is a continuation problem: the residual, Jacobian and bordered
/// solve of the discretisation, the shared free components and test functions.
impl<P: CycleCollocation> ContinuationProblem for P {
    fn equations(&self) -> usize {
        self.cycle_equations()
    }

    fn residual(&self, u: &[f64], out: &mut [f64]) -> Result<(), ContinuationError> {
        self.collocation_residual(u, out)
    }

    fn jacobian(&self, u: &[f64], out: &mut [f64]) -> Result<(), ContinuationError> {
        self.collocation_jacobian(u, out)
    }

    fn parameter_components(&self) -> Vec<usize> {
        self.cycle_parameter_components()
    }

    fn test_names(&self) -> Vec<&'static str> {
        self.cycle_test_names()
    }

    fn test_functions(
        &self,
        u: &[f64],
        t: &[f64],
        out: &mut [f64],
    ) -> Result<(), ContinuationError> {
        self.cycle_test_functions(u, t, out)
    }

    fn solve_bordered(
        &self,
        v: &[f64],
        border: &[f64],
        rhs: &[f64],
    ) -> Option<Result<Vec<f64>, ContinuationError>> {
        Some(self.structured_solve(v, border, rhs))
    }

    fn solve_bordered_again(
        &self,
        v: &[f64],
        border: &[f64],
        rhs: &[f64],
    ) -> Option<Result<Vec<f64>, ContinuationError>> {
        self.structured_resolve(v, border, rhs)
    }

    fn accept_zero(&self, k: usize, u: &[f64], _t: &[f64]) -> bool {
        self.cycle_accept_zero(k, u)
    }

    fn arclength_weights(&self) -> Option<&[f64]> {
        self.cycle_arclength_weights()
    }
}
