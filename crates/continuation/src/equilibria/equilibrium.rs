//! Continuation of equilibria `F(x, α) = 0` of a [`VectorField`] in one named parameter α, with
//! detection and location of folds (LP), Hopf points (HB) and branch points (BP).
//!
//! The unknowns are `u = (x, α)` ∈ R^{n+1}; the curve is followed by [`crate::core::palc`]. Test
//! functions (Kuznetsov, *Elements*, §10.2.2; Govaerts 2000):
//!
//! * LP: `ψ_LP = t_α`, the α-component of the unit tangent (zero at a fold, where the branch
//!   turns back in α);
//! * BP: `ψ_BP = det [F_x F_α; tᵀ]`, the determinant of the bordered Jacobian (changes sign at a
//!   simple branch point, not at a fold);
//! * HB: `ψ_HB = Π_{i<j} (λ_i + λ_j)`, the determinant of the bialternate product `2A ⊙ I`
//!   computed from the eigenvalues: zero when a pair `λ_i + λ_j = 0`, i.e. at a Hopf point
//!   `±iω` — or at a neutral saddle `±κ`, which is rejected after location.
//!
//! Each zero is located to the tolerance of [`ContinuationSettings::location_tol`] on the
//! arclength (in practice |Δα| ≲ 1e-12) and reported as a [`SpecialPoint`]; Hopf points come with
//! their first Lyapunov coefficient, eigenvalue derivative and amplitude coefficient
//! ([`crate::equilibria::normal_form::hopf_analysis`]).

use crate::core::error::ContinuationError;
use crate::core::linalg::eigenvalues;
use crate::core::palc::{
    continue_curve_observed, initial_point, keep_going, ContinuationLog, ContinuationObserver,
    ContinuationProblem, ContinuationSettings, CurvePoint,
};
use crate::equilibria::normal_form::{hopf_analysis, HopfAnalysis, HopfKind};
use num_complex::Complex64;
use prv_model::VectorField;

/// The equilibrium problem `F(x, α) = 0` of `model` with all parameters but `index` frozen.
pub struct EquilibriumProblem<'a, M: ?Sized> {
    model: &'a M,
    params: Vec<f64>,
    index: usize,
}

impl<'a, M: VectorField + ?Sized> EquilibriumProblem<'a, M> {
    /// The problem for `model` at parameters `params`, free parameter `name`.
    pub fn new(model: &'a M, params: &[f64], name: &str) -> Result<Self, ContinuationError> {
        model.check_parameters(params)?;
        let index = model.parameter_index(name)?;
        Ok(EquilibriumProblem {
            model,
            params: params.to_vec(),
            index,
        })
    }

    /// The index of the free parameter.
    pub fn index(&self) -> usize {
        self.index
    }

    /// The full parameter vector at the point `u = (x, α)`.
    pub fn params_at(&self, u: &[f64]) -> Vec<f64> {
        let mut p = self.params.clone();
        p[self.index] = u[self.model.dim()];
        p
    }

    /// The Jacobian `F_x` at `u`.
    pub fn state_jacobian(&self, u: &[f64]) -> Vec<f64> {
        let n = self.model.dim();
        let mut a = vec![0.0; n * n];
        self.model.jacobian(&u[..n], &self.params_at(u), &mut a);
        a
    }
}

impl<M: VectorField + ?Sized> ContinuationProblem for EquilibriumProblem<'_, M> {
    fn equations(&self) -> usize {
        self.model.dim()
    }

    fn residual(&self, u: &[f64], out: &mut [f64]) -> Result<(), ContinuationError> {
        let n = self.model.dim();
        self.model.rhs(&u[..n], &self.params_at(u), out);
        Ok(())
    }

    fn jacobian(&self, u: &[f64], out: &mut [f64]) -> Result<(), ContinuationError> {
        let n = self.model.dim();
        let np = self.params.len();
        let p = self.params_at(u);
        let mut a = vec![0.0; n * n];
        self.model.jacobian(&u[..n], &p, &mut a);
        let mut fp = vec![0.0; n * np];
        self.model.param_jacobian(&u[..n], &p, &mut fp);
        for i in 0..n {
            out[i * (n + 1)..i * (n + 1) + n].copy_from_slice(&a[i * n..(i + 1) * n]);
            out[i * (n + 1) + n] = fp[i * np + self.index];
        }
        Ok(())
    }

    fn parameter_components(&self) -> Vec<usize> {
        vec![self.model.dim()]
    }

    fn test_names(&self) -> Vec<&'static str> {
        vec!["LP", "BP", "HB"]
    }

    fn test_functions(
        &self,
        u: &[f64],
        t: &[f64],
        out: &mut [f64],
    ) -> Result<(), ContinuationError> {
        let n = self.model.dim();
        out[0] = t[n];
        let mut bj = vec![0.0; (n + 1) * (n + 1)];
        self.jacobian(u, &mut bj[..n * (n + 1)])?;
        bj[n * (n + 1)..].copy_from_slice(t);
        out[1] = crate::core::linalg::determinant(&bj, n + 1);
        let ev = eigenvalues(&self.state_jacobian(u), n)?;
        out[2] = bialternate_test(&ev);
        Ok(())
    }

    fn accept_zero(&self, k: usize, u: &[f64], _t: &[f64]) -> bool {
        if k != 2 {
            return true;
        }
        let n = self.model.dim();
        match eigenvalues(&self.state_jacobian(u), n) {
            Ok(ev) => is_hopf_spectrum(&ev),
            Err(_) => false,
        }
    }
}

/// `Π_{i<j} Re(λ_i + λ_j)`-free form: the real number `Π_{i<j} (λ_i + λ_j)` (real for a real
/// matrix, as the factors come in conjugate pairs).
pub fn bialternate_test(ev: &[Complex64]) -> f64 {
    let mut prod = Complex64::new(1.0, 0.0);
    for i in 0..ev.len() {
        for j in i + 1..ev.len() {
            prod *= ev[i] + ev[j];
        }
    }
    prod.re
}

/// Whether a spectrum has a pair ±iω, ω > 0, on the imaginary axis to working precision.
pub fn is_hopf_spectrum(ev: &[Complex64]) -> bool {
    let scale = ev.iter().fold(1.0_f64, |m, z| m.max(z.norm()));
    ev.iter()
        .any(|z| z.im > 1e-8 * scale && z.re.abs() <= 1e-7 * scale)
}

/// A point of an equilibrium branch.
#[derive(Debug, Clone, PartialEq)]
pub struct EquilibriumPoint {
    /// The state x.
    pub state: Vec<f64>,
    /// The free parameter α.
    pub parameter: f64,
    /// Eigenvalues of `F_x`, by decreasing real part.
    pub eigenvalues: Vec<Complex64>,
    /// Number of eigenvalues with positive real part.
    pub unstable: usize,
    /// Asymptotically stable (all real parts negative).
    pub stable: bool,
    /// ‖F‖∞ at the point.
    pub residual: f64,
}

/// A fold (limit point) of the branch.
#[derive(Debug, Clone, PartialEq)]
pub struct FoldPoint {
    /// The equilibrium there.
    pub point: EquilibriumPoint,
}

/// A Hopf point of the branch.
#[derive(Debug, Clone, PartialEq)]
pub struct HopfPoint {
    /// The equilibrium there.
    pub point: EquilibriumPoint,
    /// The critical frequency ω.
    pub omega: f64,
    /// The first Lyapunov coefficient and amplitude prediction (an error if the normal form could
    /// not be computed, e.g. a singular A at a zero-Hopf point).
    pub analysis: Result<HopfAnalysis, ContinuationError>,
}

impl HopfPoint {
    /// l1, if the normal form was computed.
    pub fn l1(&self) -> Option<f64> {
        self.analysis.as_ref().ok().map(|a| a.normal_form.l1)
    }

    /// Super/subcritical, if the normal form was computed.
    pub fn kind(&self) -> Option<HopfKind> {
        self.analysis.as_ref().ok().map(|a| a.normal_form.kind)
    }
}

/// A simple branch point.
#[derive(Debug, Clone, PartialEq)]
pub struct BranchPoint {
    /// The equilibrium there.
    pub point: EquilibriumPoint,
}

/// A special point of an equilibrium branch.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum SpecialPoint {
    /// Fold (LP).
    Fold(FoldPoint),
    /// Hopf (HB), boxed: it carries its normal form.
    Hopf(Box<HopfPoint>),
    /// Branch point (BP).
    BranchPoint(BranchPoint),
}

impl SpecialPoint {
    /// "LP", "HB" or "BP".
    pub fn label(&self) -> &'static str {
        match self {
            SpecialPoint::Fold(_) => "LP",
            SpecialPoint::Hopf(_) => "HB",
            SpecialPoint::BranchPoint(_) => "BP",
        }
    }

    /// The equilibrium at the special point.
    pub fn point(&self) -> &EquilibriumPoint {
        match self {
            SpecialPoint::Fold(f) => &f.point,
            SpecialPoint::Hopf(h) => &h.point,
            SpecialPoint::BranchPoint(b) => &b.point,
        }
    }
}

/// An equilibrium branch: points, special points and the log of the run.
#[derive(Debug, Clone, PartialEq)]
pub struct Branch {
    /// The name of the free parameter.
    pub parameter: String,
    /// The parameter vector with the free parameter at its initial value.
    pub params: Vec<f64>,
    /// The accepted points.
    pub points: Vec<EquilibriumPoint>,
    /// Special points in order of arclength, each with the index of the point before it.
    pub special: Vec<(usize, SpecialPoint)>,
    /// What happened.
    pub log: ContinuationLog,
}

impl Branch {
    /// The Hopf points of the branch.
    pub fn hopf_points(&self) -> impl Iterator<Item = &HopfPoint> {
        self.special.iter().filter_map(|(_, s)| match s {
            SpecialPoint::Hopf(h) => Some(h.as_ref()),
            _ => None,
        })
    }

    /// The folds of the branch.
    pub fn folds(&self) -> impl Iterator<Item = &FoldPoint> {
        self.special.iter().filter_map(|(_, s)| match s {
            SpecialPoint::Fold(f) => Some(f),
            _ => None,
        })
    }
}

fn equilibrium_point<M: VectorField + ?Sized>(
    pr: &EquilibriumProblem<'_, M>,
    c: &CurvePoint,
) -> Result<EquilibriumPoint, ContinuationError> {
    let n = pr.model.dim();
    let ev = eigenvalues(&pr.state_jacobian(&c.u), n)?;
    let unstable = ev.iter().filter(|z| z.re > 0.0).count();
    let stable = ev.iter().all(|z| z.re < 0.0);
    Ok(EquilibriumPoint {
        state: c.u[..n].to_vec(),
        parameter: c.u[n],
        eigenvalues: ev,
        unstable,
        stable,
        residual: c.residual,
    })
}

/// Continues the equilibria of `model` from the guess `x0` at parameters `params` in the parameter
/// called `parameter`, in the direction of `sign(settings.ds)`.
///
/// The guess is first corrected by Newton's method at fixed parameters. Special points are
/// located and, for Hopf points, the normal form is computed with the model's derivatives.
pub fn continue_equilibria<M: VectorField + ?Sized>(
    model: &M,
    x0: &[f64],
    params: &[f64],
    parameter: &str,
    settings: &ContinuationSettings,
) -> Result<Branch, ContinuationError> {
    continue_equilibria_observed(model, x0, params, parameter, settings, &mut keep_going)
}

/// [`continue_equilibria`] with an observer called after every accepted step; `Break` ends the
/// branch there with [`ContinuationTermination::Stopped`](crate::ContinuationTermination::Stopped).
pub fn continue_equilibria_observed<M: VectorField + ?Sized>(
    model: &M,
    x0: &[f64],
    params: &[f64],
    parameter: &str,
    settings: &ContinuationSettings,
    observer: &mut dyn ContinuationObserver,
) -> Result<Branch, ContinuationError> {
    let pr = EquilibriumProblem::new(model, params, parameter)?;
    let n = model.dim();
    if x0.len() != n {
        return Err(ContinuationError::InvalidInput(format!(
            "x0 has length {}, the model has dimension {n}",
            x0.len()
        )));
    }
    let mut u0 = x0.to_vec();
    u0.push(params[pr.index]);
    let start = initial_point(&pr, &u0, settings)?;
    let curve = continue_curve_observed(&pr, start, settings, observer)?;
    let points = curve
        .points
        .iter()
        .map(|c| equilibrium_point(&pr, c))
        .collect::<Result<Vec<_>, _>>()?;
    let mut special = Vec::new();
    for z in &curve.zeros {
        let point = equilibrium_point(&pr, &z.point)?;
        let sp = match z.test {
            0 => SpecialPoint::Fold(FoldPoint { point }),
            1 => SpecialPoint::BranchPoint(BranchPoint { point }),
            _ => {
                let p = pr.params_at(&z.point.u);
                let analysis = hopf_analysis(model, &point.state, &p, pr.index);
                let omega = match &analysis {
                    Ok(a) => a.normal_form.eig.omega,
                    Err(_) => point.eigenvalues.iter().map(|z| z.im).fold(0.0, f64::max),
                };
                SpecialPoint::Hopf(Box::new(HopfPoint {
                    point,
                    omega,
                    analysis,
                }))
            }
        };
        special.push((z.after, sp));
    }
    Ok(Branch {
        parameter: parameter.to_string(),
        params: params.to_vec(),
        points,
        special,
        log: curve.log,
    })
}
